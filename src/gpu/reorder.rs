//! The reorder: now and then between batches, every per-particle buffer is permuted on the
//! GPU into the grid's cell order and the removed particles are dropped (`shaders/reorder.wgsl`,
//! `gather`), so that neighbours sit near each other in memory and removed particles cost
//! nothing. Histories name partners by id, so they move with their owners unchanged.

use super::buffers::{zeroed, BufferSizes, STALE_FLAG_OFFSET};
use super::kernels::{self, reorder_binding::*};
use super::layout::ReorderParams;
use super::pipelines::{pipeline, pipeline_layout};
use super::solver::GpuSolver;

/// Reorder (and compact) after this many steps, or when more particles than
/// `REORDER_GONE`, and than one in `REORDER_GONE_SHARE` of the entries, were removed.
const REORDER_STEPS: u64 = 50_000;
const REORDER_GONE: usize = 64;
const REORDER_GONE_SHARE: usize = 20;

/// Per-particle buffers the reorder permutes (`Buffers::per_particle`): one uniform each.
const FIELDS: usize = 11;

/// Threads a workgroup of `gather` (as reorder.wgsl declares).
const WORKGROUP: u32 = 64;

/// Workgroups a dispatch row may hold (WebGPU's limit on one dimension).
const MAX_ROW_GROUPS: u32 = 65_535;

/// The reorder kernel and its per-field uniforms.
pub struct Reorder {
    pipeline: wgpu::ComputePipeline,
    bgl: wgpu::BindGroupLayout,
    uniforms: Vec<wgpu::Buffer>,
    /// One field at a time is gathered here, then copied back.
    scratch: wgpu::Buffer,
}

fn bind(binding: u32, b: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry {
        binding,
        resource: b.as_entire_binding(),
    }
}

impl Reorder {
    pub fn new(dev: &wgpu::Device, sizes: &BufferSizes) -> Self {
        let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("repose reorder"),
            source: wgpu::ShaderSource::Wgsl(kernels::reorder_source().into()),
        });
        let entry = |binding: u32, ty: wgpu::BufferBindingType| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let ro = wgpu::BufferBindingType::Storage { read_only: true };
        let bgl = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("reorder"),
            entries: &[
                entry(PARAMS, wgpu::BufferBindingType::Uniform),
                entry(PERM, ro),
                entry(SRC, ro),
                entry(DST, wgpu::BufferBindingType::Storage { read_only: false }),
            ],
        });
        let layout = pipeline_layout(dev, "reorder", &bgl);
        let uniforms = (0..FIELDS)
            .map(|_| {
                dev.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("reorder params"),
                    size: sizes.reorder_params,
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })
            .collect();
        Reorder {
            pipeline: pipeline(dev, &module, &layout, "gather"),
            bgl,
            uniforms,
            scratch: zeroed(dev, "reorder scratch", sizes.reorder_scratch),
        }
    }

    /// Encode the gather of `count` entries of `buf` (`stride` words each) by the
    /// permutation `perm`, through field `k`'s uniform, and the copy back.
    #[allow(clippy::too_many_arguments)]
    fn encode_field(
        &self,
        ctx: &super::GpuContext,
        enc: &mut wgpu::CommandEncoder,
        k: usize,
        perm: &wgpu::Buffer,
        buf: &wgpu::Buffer,
        stride: u32,
        count: u32,
    ) {
        let groups = (count * stride).div_ceil(WORKGROUP);
        let x = groups.min(MAX_ROW_GROUPS);
        let y = groups.div_ceil(x);
        let rp = ReorderParams {
            count,
            stride,
            row: x * WORKGROUP,
            pad0: 0,
        };
        ctx.queue
            .write_buffer(&self.uniforms[k], 0, bytemuck::bytes_of(&rp));
        let bg = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("reorder"),
            layout: &self.bgl,
            entries: &[
                bind(PARAMS, &self.uniforms[k]),
                bind(PERM, perm),
                bind(SRC, buf),
                bind(DST, &self.scratch),
            ],
        });
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bg, &[]);
            pass.dispatch_workgroups(x, y, 1);
        }
        let bytes = count as u64 * stride as u64 * std::mem::size_of::<u32>() as u64;
        enc.copy_buffer_to_buffer(&self.scratch, 0, buf, 0, bytes);
    }
}

impl GpuSolver {
    /// Whether a reorder is due (checked at a batch's end).
    pub(super) fn reorder_due(&self) -> bool {
        let n = self.gp.n as usize;
        let gone = n - self.active_total();
        gone > REORDER_GONE.max(n / REORDER_GONE_SHARE)
            || self.steps - self.last_reorder_step >= REORDER_STEPS
    }

    /// Sort the particles by cell (memory locality) and drop the removed ones: every
    /// per-particle buffer is permuted on the GPU by the grid's cell order; histories name
    /// partners by id, so they move with their owners unchanged. Deterministic (the order
    /// is the grid's, sorted by index within a cell).
    pub fn reorder(&mut self) -> anyhow::Result<()> {
        let active = self.active_total() as u32;
        if active == 0 {
            return Ok(());
        }
        // A fresh grid of the active particles.
        self.ctx.queue.write_buffer(
            &self.bufs.status,
            STALE_FLAG_OFFSET,
            bytemuck::bytes_of(&1u32),
        );
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &self.pipes.groups[self.parity], &[]);
            self.encode_grid(&mut pass);
        }
        let b = &self.bufs;
        for (k, (buf, stride)) in b.per_particle(self.parity).into_iter().enumerate() {
            self.reorder
                .encode_field(&self.ctx, &mut enc, k, &b.sorted, buf, stride, active);
        }
        self.ctx.queue.submit([enc.finish()]);
        let perm: Vec<u32> = self.read(&self.bufs.sorted, active as usize)?;
        self.props = perm.iter().map(|&k| self.props[k as usize]).collect();
        self.gp.n = active;
        self.write_params();
        // status[2] stays set: the next step rebuilds the grid and the list in the new order.
        self.last_reorder_step = self.steps;
        self.reorders += 1;
        self.read_scalars()
    }
}
