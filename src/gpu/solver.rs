//! `GpuSolver`: the DEM step as a list of labelled compute passes over GPU-resident state.
//!
//! One step: `kick_drift` (which marks the neighbour list stale when a particle moved half
//! the skin), `count_cells`, `scan_cells`, `scatter`, `sort_cells`, `build_list` (these five
//! return at once unless the list is stale), `forces`, `kick_heat`: the same passes as the
//! CPU `Solver::step`, with a full (not half) neighbour list and each pair evaluated by both
//! of its particles. Hundreds of steps are encoded per
//! submission; after a batch only `Scalars` (32 bytes) come back. Stage changes (releasing
//! the cylinder) rewrite the small wall buffer between batches.
//!
//! Positions are 32-bit fixed point around the domain centre, `unit_m` = L / 2^30 with L the
//! domain half-size rounded up to a power of two (0.5 m gives 0.47 nm): differences of
//! positions are exact integers, and `v dt` is rounded to the nearest unit, so a creep far
//! below an f32 ulp of the coordinate is kept. Everything else is f32.

use anyhow::{anyhow, bail, Context as _};
use glam::DVec3;
use wgpu::util::DeviceExt;

use super::context::GpuContext;
use super::kernels::{self, Binding, Kernel};
use super::layout::*;
use crate::output::Checkpoint;
use crate::physics::{Contact, Load, Particle, Solver, StepError};
use crate::scene::{SimParams, WallKind};

/// Steps encoded per submission.
const BATCH: u64 = 200;

struct Buffers {
    params: wgpu::Buffer,
    pos: wgpu::Buffer,
    vel: wgpu::Buffer,
    omega: wgpu::Buffer,
    force: wgpu::Buffer,
    torque: wgpu::Buffer,
    props: wgpu::Buffer,
    flags: wgpu::Buffer,
    temp: wgpu::Buffer,
    slots: [wgpu::Buffer; 2],
    wall_slots: wgpu::Buffer,
    cell_count: wgpu::Buffer,
    cell_start: wgpu::Buffer,
    sorted: wgpu::Buffer,
    pairs: wgpu::Buffer,
    walls: wgpu::Buffer,
    scalars: wgpu::Buffer,
    status: wgpu::Buffer,
    pos_frac: wgpu::Buffer,
    nbr: wgpu::Buffer,
    ref_pos: wgpu::Buffer,
}

/// The reorder kernel and its per-field uniforms.
struct Reorder {
    pipeline: wgpu::ComputePipeline,
    bgl: wgpu::BindGroupLayout,
    uniforms: Vec<wgpu::Buffer>,
    scratch: wgpu::Buffer,
}

/// Reorder (and compact) after this many steps, or when this many particles left.
const REORDER_STEPS: u64 = 50_000;

pub struct GpuSolver {
    pub ctx: GpuContext,
    pub params: SimParams,
    gp: Params,
    origin: DVec3,
    pub unit_m: f64,
    bufs: Buffers,
    pipelines: Vec<wgpu::ComputePipeline>,
    /// Bind groups for the two slot parities (old/new swapped).
    groups: [wgpu::BindGroup; 2],
    parity: usize,
    walls: Vec<WallGpu>,
    props: Vec<Props>,
    pub time_s: f64,
    pub steps: u64,
    pub last: Scalars,
    /// Particles at the start.
    n0: usize,
    /// One more than the largest particle id (compaction removes ids, never adds them).
    id_count: u32,
    removed_before: usize,
    reorder: Reorder,
    last_reorder_step: u64,
    /// When the cylinder started lifting.
    lift_start_s: Option<f64>,
    /// Reorders done (each drops the removed particles and sorts the rest by cell).
    pub reorders: u64,
    /// The largest overlap ratio read back at a batch's end.
    pub peak_overlap_ratio: f64,
}

impl GpuSolver {
    /// Build on `ctx` from a scene: the initial state is the CPU solver's (same fill).
    pub fn new(ctx: GpuContext, params: SimParams) -> anyhow::Result<Self> {
        let cpu = Solver::new(params.clone()).map_err(|e| anyhow!("fill: {e}"))?;
        Self::from_state(ctx, &cpu)
    }

    /// Upload the state of a CPU solver (particles, clock, walls, contact histories).
    pub fn from_state(ctx: GpuContext, cpu: &Solver) -> anyhow::Result<Self> {
        let params = cpu.params.clone();
        let parts = &cpu.particles;
        let n = parts.len();
        if n == 0 {
            bail!("no particles");
        }
        // Domain: particles and walls, with room to run off and fall to the removal height.
        let d_max = parts.iter().map(|p| 2.0 * p.radius).fold(0.0, f64::max);
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in parts {
            lo = lo.min(p.pos);
            hi = hi.max(p.pos);
        }
        for w in &params.walls {
            match w.kind {
                WallKind::Disk { centre, radius } | WallKind::Cylinder { centre, radius, .. } => {
                    let c = DVec3::from(centre);
                    let r = radius + 10.0 * d_max;
                    lo = lo.min(c - DVec3::new(r, r, 0.0));
                    hi = hi.max(c + DVec3::new(r, r, 0.0));
                }
                WallKind::Plane { .. } => {}
            }
        }
        if let Some(z) = params.removal_z_m {
            lo.z = lo.z.min(z - d_max);
        }
        lo -= DVec3::splat(2.0 * d_max);
        hi += DVec3::splat(2.0 * d_max);
        let centre = 0.5 * (lo + hi);
        let half = 0.5 * (hi - lo).max_element();
        // Room for particles that leave the grid box (they land in edge cells).
        let fixed = FixedPoint::new(centre, half);
        let unit_m = fixed.unit_m;
        let to_units = |x: DVec3| fixed.to_units(x);
        // Neighbour skin: the scene's (as the CPU's Verlet list).
        let skin_units = (params.skin_m(d_max) / unit_m).ceil().max(1.0) as i32;
        let cell_units = (d_max / unit_m).ceil().max(1.0) as i32 + skin_units;
        let ext = hi - lo;
        let dims = [
            ((ext.x / unit_m) as i64 / cell_units as i64 + 1) as u32,
            ((ext.y / unit_m) as i64 / cell_units as i64 + 1) as u32,
            ((ext.z / unit_m) as i64 / cell_units as i64 + 1) as u32,
        ];
        let ncell = dims[0] as u64 * dims[1] as u64 * dims[2] as u64;
        if ncell > 16_000_000 {
            bail!("the GPU grid would need {ncell} cells; the domain is too large for the particle size");
        }
        let ncell = ncell as u32;
        // At least one unit: a step below a unit is no move at all.
        let max_step_units = (cpu.max_step_m() / unit_m)
            .floor()
            .clamp(1.0, i32::MAX as f64) as i32;
        let removal = params
            .removal_z_m
            .map(|z| to_units(DVec3::new(centre.x, centre.y, z))[2])
            .unwrap_or(i32::MIN);
        let mut flags = 0;
        if params.rolling {
            flags |= FLAG_ROLLING;
        }
        if params.heat {
            flags |= FLAG_HEAT;
        }
        if params.clamp_normal {
            flags |= FLAG_CLAMP;
        }
        let gp = Params {
            n: n as u32,
            n_walls: params.walls.len() as u32,
            n_materials: params.materials.len() as u32,
            flags,
            dt: params.dt_s as f32,
            unit_m: unit_m as f32,
            inv_unit: (1.0 / unit_m) as f32,
            heat_area: match params.heat_area {
                crate::scene::HeatArea::Hertz => 0,
                crate::scene::HeatArea::Geometric => 1,
                crate::scene::HeatArea::Radius => 2,
            },
            gravity: [
                params.gravity[0] as f32,
                params.gravity[1] as f32,
                params.gravity[2] as f32,
                0.0,
            ],
            grid_origin: to_units(lo),
            grid_dims: [dims[0], dims[1], dims[2], ncell],
            cell_and_removal: [cell_units, removal, skin_units, max_step_units],
        };
        let pairs: Vec<PairGpu> = params
            .pairs
            .iter()
            .map(|p| PairGpu {
                e_star: p.e_star as f32,
                g_star: p.g_star as f32,
                beta: p.beta as f32,
                mu_s: p.mu_s as f32,
                mu_r: p.mu_r as f32,
                eta_r: p.eta_r as f32,
                k_heat: p.k_heat as f32,
                area_correction: p.area_correction as f32,
                shear_damping_ratio: p.shear_damping_ratio as f32,
                pad0: 0.0,
                pad1: 0.0,
                pad2: 0.0,
            })
            .collect();
        let walls: Vec<WallGpu> = params
            .walls
            .iter()
            .zip(&cpu.wall_active)
            .map(|(w, &active)| {
                let mut flags = if active { W_ACTIVE } else { 0 };
                if w.temperature_k.is_some() {
                    flags |= W_FIXED_T;
                }
                let t = w.temperature_k.unwrap_or(0.0) as f32;
                let (kind, point, normal, dims) = match w.kind {
                    WallKind::Disk { centre, radius } => {
                        (WALL_DISK, centre, [0.0; 4], [radius as f32, 0.0, t, 0.0])
                    }
                    WallKind::Cylinder {
                        centre,
                        radius,
                        z_top,
                        lift_speed,
                    } => {
                        // Lifting already (a restored state): where its bottom is now.
                        let raised = cpu
                            .lift_start_s
                            .map_or(0.0, |t0| lift_speed * (cpu.time_s - t0));
                        if cpu.lift_start_s.is_some() {
                            flags |= W_LIFTING;
                        }
                        (
                            WALL_CYLINDER,
                            centre,
                            [0.0, 0.0, 0.0, lift_speed as f32],
                            [radius as f32, (z_top - centre[2]) as f32, t, raised as f32],
                        )
                    }
                    WallKind::Plane { point, normal } => (
                        WALL_PLANE,
                        point,
                        [normal[0] as f32, normal[1] as f32, normal[2] as f32, 0.0],
                        [0.0, 0.0, t, 0.0],
                    ),
                };
                WallGpu {
                    kind,
                    material: w.material as u32,
                    flags,
                    pad0: 0,
                    point: to_units(DVec3::from(point)),
                    normal,
                    dims,
                }
            })
            .collect();
        let cp = &params.materials;
        let props: Vec<Props> = parts
            .iter()
            .map(|p| Props {
                radius: p.radius as f32,
                mass: p.mass as f32,
                inertia: p.inertia as f32,
                material: p.material,
                heat_capacity: (cp[p.material as usize].heat_capacity_j_kg_k * p.mass
                    / params.heat_time_scale) as f32,
                id: p.id,
                pad0: 0,
                pad1: 0,
            })
            .collect();
        let v4 = |v: DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
        let pos: Vec<[i32; 4]> = parts.iter().map(|p| to_units(p.pos)).collect();
        let vel: Vec<[f32; 4]> = parts.iter().map(|p| v4(p.vel, 0.0)).collect();
        let omega: Vec<[f32; 4]> = parts.iter().map(|p| v4(p.omega, 0.0)).collect();
        let pflags: Vec<u32> = parts
            .iter()
            .map(|p| P_ACTIVE | if p.fixed { P_FIXED } else { 0 })
            .collect();
        let temp: Vec<f32> = parts.iter().map(|p| p.temp as f32).collect();
        // Contact histories of the CPU state, in the canonical springs of each pair.
        let k = K_SLOTS as usize;
        let empty = Slot {
            xi: [0.0; 3],
            partner: u32::MAX,
            mk: [0.0; 3],
            normal_n: 0.0,
        };
        let mut slots = vec![empty; n * k];
        let mut used = vec![0usize; n];
        let slot_of = |c: &Contact, partner: u32| Slot {
            xi: [c.xi.x as f32, c.xi.y as f32, c.xi.z as f32],
            partner,
            mk: [c.mk.x as f32, c.mk.y as f32, c.mk.z as f32],
            normal_n: c.normal_n as f32,
        };
        for (a, b, c) in cpu.nb.pairs(parts) {
            for (me, other) in [(a, b), (b, a)] {
                let i = cpu.index_of(me).unwrap();
                if used[i] < k {
                    slots[i * k + used[i]] = slot_of(&c, other);
                    used[i] += 1;
                }
            }
        }
        let nw = params.walls.len().max(1);
        let mut wall_slots = vec![empty; n * nw];
        for (i, ws) in cpu.wall_contacts.iter().enumerate() {
            for c in ws {
                wall_slots[i * nw + c.partner as usize] = slot_of(c, c.partner);
            }
        }
        let loads = &cpu.loads;
        let force: Vec<[f32; 4]> = loads.iter().map(|l| v4(l.force, l.heat_w)).collect();
        let torque: Vec<[f32; 4]> = loads
            .iter()
            .map(|l| v4(l.torque, l.max_overlap_ratio))
            .collect();

        let dev = &ctx.device;
        // Errors in the setup (a limit this adapter lacks, memory) come back as errors,
        // not as wgpu's default panic.
        let oom_scope = dev.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation_scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        let storage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST;
        let init = |label: &str, bytes: &[u8]| {
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage: storage,
            })
        };
        let zeroed = |label: &str, size: u64| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16),
                usage: storage,
                mapped_at_creation: false,
            })
        };
        let max_bind = ctx.limits.max_storage_buffer_binding_size;
        let slot_bytes = (n * k * std::mem::size_of::<Slot>()) as u64;
        if slot_bytes > max_bind {
            bail!(
                "{n} particles need {slot_bytes} bytes of contact slots, above this adapter's {max_bind}-byte storage binding limit"
            );
        }
        let bufs = Buffers {
            params: dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("params"),
                contents: bytemuck::bytes_of(&gp),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            }),
            pos: init("pos", bytemuck::cast_slice(&pos)),
            vel: init("vel", bytemuck::cast_slice(&vel)),
            omega: init("omega", bytemuck::cast_slice(&omega)),
            force: init("force", bytemuck::cast_slice(&force)),
            torque: init("torque", bytemuck::cast_slice(&torque)),
            props: init("props", bytemuck::cast_slice(&props)),
            flags: init("flags", bytemuck::cast_slice(&pflags)),
            temp: init("temp", bytemuck::cast_slice(&temp)),
            slots: [
                init("slots_a", bytemuck::cast_slice(&slots)),
                init("slots_b", bytemuck::cast_slice(&slots)),
            ],
            wall_slots: init("wall_slots", bytemuck::cast_slice(&wall_slots)),
            cell_count: zeroed("cell_count", 4 * ncell as u64),
            cell_start: zeroed("cell_start", 4 * (ncell as u64 + 1)),
            sorted: zeroed("sorted", 4 * n as u64),
            pairs: init("pairs", bytemuck::cast_slice(&pairs)),
            walls: if walls.is_empty() {
                zeroed("walls", std::mem::size_of::<WallGpu>() as u64)
            } else {
                init("walls", bytemuck::cast_slice(&walls))
            },
            scalars: zeroed("scalars", std::mem::size_of::<Scalars>() as u64),
            status: zeroed("status", 16),
            pos_frac: zeroed("pos_frac", 16 * n as u64),
            nbr: zeroed("nbr", 4 * NB_SLOTS as u64 * n as u64),
            ref_pos: zeroed("ref_pos", 16 * n as u64),
        };
        // The neighbour list starts stale.
        ctx.queue
            .write_buffer(&bufs.status, 0, bytemuck::cast_slice(&[0u32, 0, 1, 0]));

        let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("repose compute"),
            source: wgpu::ShaderSource::Wgsl(kernels::compute_source().into()),
        });
        let entries: Vec<wgpu::BindGroupLayoutEntry> = Binding::ALL
            .iter()
            .map(|&b| wgpu::BindGroupLayoutEntry {
                binding: b as u32,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: if b == Binding::Params {
                        wgpu::BufferBindingType::Uniform
                    } else {
                        wgpu::BufferBindingType::Storage { read_only: false }
                    },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            })
            .collect();
        let bgl = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("step"),
            entries: &entries,
        });
        let layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("step"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let pipelines = Kernel::ALL
            .iter()
            .map(|k| k.name())
            .map(|name| {
                dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(name),
                    layout: Some(&layout),
                    module: &module,
                    entry_point: Some(name),
                    compilation_options: Default::default(),
                    cache: None,
                })
            })
            .collect();
        let group = |old: &wgpu::Buffer, new: &wgpu::Buffer| {
            let buf = |b: Binding| -> &wgpu::Buffer {
                match b {
                    Binding::Params => &bufs.params,
                    Binding::Pos => &bufs.pos,
                    Binding::Vel => &bufs.vel,
                    Binding::Omega => &bufs.omega,
                    Binding::Force => &bufs.force,
                    Binding::Torque => &bufs.torque,
                    Binding::Props => &bufs.props,
                    Binding::Flags => &bufs.flags,
                    Binding::Temp => &bufs.temp,
                    Binding::SlotsOld => old,
                    Binding::SlotsNew => new,
                    Binding::WallSlots => &bufs.wall_slots,
                    Binding::CellCount => &bufs.cell_count,
                    Binding::CellStart => &bufs.cell_start,
                    Binding::Sorted => &bufs.sorted,
                    Binding::Pairs => &bufs.pairs,
                    Binding::Walls => &bufs.walls,
                    Binding::Scalars => &bufs.scalars,
                    Binding::Status => &bufs.status,
                    Binding::PosFrac => &bufs.pos_frac,
                    Binding::Nbr => &bufs.nbr,
                    Binding::RefPos => &bufs.ref_pos,
                }
            };
            let entries: Vec<wgpu::BindGroupEntry> = Binding::ALL
                .iter()
                .map(|&b| wgpu::BindGroupEntry {
                    binding: b as u32,
                    resource: buf(b).as_entire_binding(),
                })
                .collect();
            dev.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("step"),
                layout: &bgl,
                entries: &entries,
            })
        };
        let groups = [
            group(&bufs.slots[0], &bufs.slots[1]),
            group(&bufs.slots[1], &bufs.slots[0]),
        ];
        let reorder = {
            let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("repose reorder"),
                source: wgpu::ShaderSource::Wgsl(kernels::reorder_source().into()),
            });
            use kernels::reorder_binding::*;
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
            let layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("reorder"),
                bind_group_layouts: &[Some(&bgl)],
                immediate_size: 0,
            });
            let pipeline = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("gather"),
                layout: Some(&layout),
                module: &module,
                entry_point: Some("gather"),
                compilation_options: Default::default(),
                cache: None,
            });
            let uniforms = (0..16)
                .map(|_| {
                    dev.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("reorder params"),
                        size: std::mem::size_of::<ReorderParams>() as u64,
                        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    })
                })
                .collect();
            let biggest = slot_bytes.max((n * nw * std::mem::size_of::<Slot>()) as u64);
            Reorder {
                pipeline,
                bgl,
                uniforms,
                scratch: zeroed("reorder scratch", biggest),
            }
        };
        if let Some(e) = pollster::block_on(validation_scope.pop()) {
            bail!(
                "the GPU rejected the solver's setup on {}: {e}",
                ctx.info.name
            );
        }
        if let Some(e) = pollster::block_on(oom_scope.pop()) {
            bail!("the GPU ran out of memory for {n} particles: {e}");
        }
        // cell_count starts zeroed (a new buffer); sort_cells zeroes it after every rebuild.
        let mut s = GpuSolver {
            ctx,
            params,
            gp,
            origin: centre,
            unit_m,
            bufs,
            pipelines,
            groups,
            parity: 0,
            walls,
            props,
            time_s: cpu.time_s,
            steps: cpu.steps,
            last: Scalars::default(),
            n0: n,
            id_count: parts.iter().map(|p| p.id + 1).max().unwrap_or(1),
            removed_before: cpu.removed,
            reorder,
            last_reorder_step: cpu.steps,
            lift_start_s: cpu.lift_start_s,
            reorders: 0,
            peak_overlap_ratio: 0.0,
        };
        s.read_scalars()?;
        Ok(s)
    }

    /// Work items of a kernel: particles, cells, or one workgroup.
    fn items(&self, k: Kernel) -> u32 {
        match k {
            Kernel::SortCells => self.gp.grid_dims[3],
            Kernel::ScanCells | Kernel::Reduce => 1,
            _ => self.gp.n,
        }
    }

    fn dispatch(&self, pass: &mut wgpu::ComputePass<'_>, k: Kernel) {
        pass.set_pipeline(&self.pipelines[k as usize]);
        pass.dispatch_workgroups(kernels::groups(self.items(k), k.workgroup_size()), 1, 1);
    }

    /// The counting-sort grid of the active particles (no work unless the list is stale).
    fn encode_grid(&self, pass: &mut wgpu::ComputePass<'_>) {
        for k in [
            Kernel::CountCells,
            Kernel::ScanCells,
            Kernel::Scatter,
            Kernel::SortCells,
        ] {
            self.dispatch(pass, k);
        }
    }

    /// Encode `count` steps into one compute pass.
    fn encode_steps(&mut self, pass: &mut wgpu::ComputePass<'_>, count: u64) {
        for _ in 0..count {
            pass.set_bind_group(0, &self.groups[self.parity], &[]);
            self.dispatch(pass, Kernel::KickDrift);
            // The grid and the list: no work unless kick_drift marked the list stale.
            self.encode_grid(pass);
            self.dispatch(pass, Kernel::BuildList);
            self.dispatch(pass, Kernel::Forces);
            self.dispatch(pass, Kernel::KickHeat);
            self.parity ^= 1;
        }
    }

    /// Seconds per dispatch of one kernel, `count` times in one pass (profiling aid for
    /// `repose bench`; the state is left inconsistent: use a throwaway solver).
    #[doc(hidden)]
    pub fn time_kernel(&mut self, k: Kernel, count: u32) -> anyhow::Result<f64> {
        let t = std::time::Instant::now();
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &self.groups[self.parity], &[]);
            for _ in 0..count {
                self.dispatch(&mut pass, k);
            }
        }
        self.ctx.queue.submit([enc.finish()]);
        self.ctx
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow!("{e}"))?;
        Ok(t.elapsed().as_secs_f64() / count as f64)
    }

    /// Advance `steps` steps; only the scalars come back. Stops with the blow-up message
    /// (as the CPU solver's) or on a contact slot overflow.
    pub fn advance(&mut self, steps: u64) -> anyhow::Result<()> {
        let mut left = steps;
        while left > 0 {
            let count = left.min(BATCH);
            let mut enc = self.ctx.device.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("steps"),
                    timestamp_writes: None,
                });
                self.encode_steps(&mut pass, count);
            }
            self.ctx.queue.submit([enc.finish()]);
            left -= count;
            self.steps += count;
            self.time_s += count as f64 * self.params.dt_s;
        }
        self.read_scalars()?;
        self.peak_overlap_ratio = self
            .peak_overlap_ratio
            .max(self.last.max_overlap_ratio as f64);
        self.check()?;
        let n = self.gp.n as usize;
        let gone = n - self.active_count();
        if gone > 64.max(n / 20) || self.steps - self.last_reorder_step >= REORDER_STEPS {
            self.reorder()?;
        }
        Ok(())
    }

    /// Sort the particles by cell (memory locality) and drop the removed ones: every
    /// per-particle buffer is permuted on the GPU by the grid's cell order; histories name
    /// partners by id, so they move with their owners unchanged. Deterministic (the order
    /// is the grid's, sorted by index within a cell).
    pub fn reorder(&mut self) -> anyhow::Result<()> {
        let active = self.last.active_count;
        if active == 0 {
            return Ok(());
        }
        // A fresh grid of the active particles.
        self.ctx
            .queue
            .write_buffer(&self.bufs.status, 8, bytemuck::bytes_of(&1u32));
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &self.groups[self.parity], &[]);
            self.encode_grid(&mut pass);
        }
        let nw = self.params.walls.len().max(1) as u32;
        let b = &self.bufs;
        let fields: [(&wgpu::Buffer, u32); 11] = [
            (&b.pos, 4),
            (&b.vel, 4),
            (&b.omega, 4),
            (&b.force, 4),
            (&b.torque, 4),
            (&b.props, 8),
            (&b.flags, 1),
            (&b.temp, 1),
            (&b.pos_frac, 4),
            (&b.slots[self.parity], K_SLOTS * 8),
            (&b.wall_slots, nw * 8),
        ];
        let r = &self.reorder;
        use kernels::reorder_binding::*;
        for (k, (buf, stride)) in fields.iter().enumerate() {
            let groups = (active * stride).div_ceil(64);
            let x = groups.min(65_535);
            let y = groups.div_ceil(x);
            let rp = ReorderParams {
                count: active,
                stride: *stride,
                row: x * 64,
                pad0: 0,
            };
            self.ctx
                .queue
                .write_buffer(&r.uniforms[k], 0, bytemuck::bytes_of(&rp));
            let bg = self
                .ctx
                .device
                .create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("reorder"),
                    layout: &r.bgl,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: PARAMS,
                            resource: r.uniforms[k].as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: PERM,
                            resource: b.sorted.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: SRC,
                            resource: buf.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: DST,
                            resource: r.scratch.as_entire_binding(),
                        },
                    ],
                });
            {
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_pipeline(&r.pipeline);
                pass.set_bind_group(0, &bg, &[]);
                pass.dispatch_workgroups(x, y, 1);
            }
            enc.copy_buffer_to_buffer(&r.scratch, 0, buf, 0, (active * stride * 4) as u64);
        }
        self.ctx.queue.submit([enc.finish()]);
        let perm: Vec<u32> = self.read(&self.bufs.sorted, active as usize)?;
        self.props = perm.iter().map(|&k| self.props[k as usize]).collect();
        self.gp.n = active;
        self.ctx
            .queue
            .write_buffer(&self.bufs.params, 0, bytemuck::bytes_of(&self.gp));
        // status[2] stays set: the next step rebuilds the grid and the list in the new order.
        self.last_reorder_step = self.steps;
        self.reorders += 1;
        self.read_scalars()
    }

    fn read_scalars(&mut self) -> anyhow::Result<()> {
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &self.groups[self.parity], &[]);
            self.dispatch(&mut pass, Kernel::Reduce);
        }
        self.ctx.queue.submit([enc.finish()]);
        let bytes = self
            .ctx
            .read_buffer(&self.bufs.scalars, std::mem::size_of::<Scalars>() as u64)?;
        self.last = *bytemuck::from_bytes(&bytes);
        Ok(())
    }

    fn check(&self) -> anyhow::Result<()> {
        if let Some(e) = self.ctx.take_error() {
            bail!("the GPU reported an error at t = {:.6} s: {e}", self.time_s);
        }
        let s = &self.last;
        if s.status & STATUS_NB_OVERFLOW != 0 {
            bail!(
                "a particle had more than {NB_SLOTS} neighbours within the skin at t = {:.6} s: the GPU neighbour \
                 list overflowed; this happens with wide size distributions",
                self.time_s
            );
        }
        if s.status & STATUS_OVERFLOW != 0 {
            bail!(
                "a particle had more than {K_SLOTS} contacts (most: {}) at t = {:.6} s: the GPU contact slots overflowed; \
                 this happens with wide size distributions or large overlaps (check the time step)",
                s.max_contacts,
                self.time_s
            );
        }
        if s.status & STATUS_TOO_FAST != 0 {
            let limit = self.gp.cell_and_removal[3] as f64 * self.unit_m;
            let speed = s.too_fast_speed as f64;
            return Err(StepError::too_fast(
                &self.params,
                self.time_s,
                self.steps,
                None,
                speed,
                limit,
            )
            .into());
        }
        let bad =
            s.status & STATUS_NONFINITE != 0 || !s.ke_trans.is_finite() || !s.ke_rot.is_finite();
        if bad || f64::from(s.max_overlap_ratio) > crate::physics::BLOW_UP_OVERLAP {
            let what = if bad {
                "a force or velocity is not finite".to_string()
            } else {
                format!(
                    "an overlap reached {:.0}% of a radius",
                    100.0 * s.max_overlap_ratio
                )
            };
            return Err(StepError::blow_up(
                &self.params,
                self.time_s,
                self.steps,
                what,
                self.hertz_time_s(1.0),
            )
            .into());
        }
        Ok(())
    }

    /// Hertz contact duration of two of the smallest particles at `v` m/s.
    pub fn hertz_time_s(&self, v: f64) -> f64 {
        let Some(p) = self
            .props
            .iter()
            .min_by(|a, b| a.radius.total_cmp(&b.radius))
        else {
            return f64::INFINITY;
        };
        let pp = self.params.pair(p.material as usize, p.material as usize);
        crate::physics::contact::hertz_impact(
            0.5 * p.mass as f64,
            0.5 * p.radius as f64,
            pp.e_star,
            v,
        )
        .2
    }

    /// Conduct heat from now on, or stop (`physics.heat_stages`): the heat flag of the
    /// parameters uniform; off, the kernels skip the conductance and the temperature update.
    pub fn set_heat(&mut self, on: bool) {
        self.params.heat = on;
        if on {
            self.gp.flags |= FLAG_HEAT;
        } else {
            self.gp.flags &= !FLAG_HEAT;
        }
        self.ctx
            .queue
            .write_buffer(&self.bufs.params, 0, bytemuck::bytes_of(&self.gp));
    }

    /// Remove the cylinder, or start lifting it (a wall flag; the buffer is 64 bytes a wall;
    /// while lifting, the GPU raises it each step).
    pub fn release_cylinder(&mut self) {
        if let Some(c) = self.params.cylinder_wall {
            let w = &mut self.walls[c];
            if w.normal[3] > 0.0 {
                w.flags |= W_LIFTING;
                self.lift_start_s = Some(self.time_s);
            } else {
                w.flags &= !W_ACTIVE;
            }
            let off = (c * std::mem::size_of::<WallGpu>()) as u64;
            self.ctx
                .queue
                .write_buffer(&self.bufs.walls, off, bytemuck::bytes_of(&self.walls[c]));
        }
    }

    /// Mean mass over all particles created (the host keeps their constants), kg.
    pub fn mean_particle_mass(&self) -> f64 {
        self.props.iter().map(|p| p.mass as f64).sum::<f64>() / self.props.len().max(1) as f64
    }

    pub fn active_count(&self) -> usize {
        self.last.active_count as usize
    }

    pub fn removed(&self) -> usize {
        self.removed_before + self.n0 - self.active_count()
    }

    /// Particles the buffers hold (active or flagged removed since the last reorder).
    pub fn slots_in_use(&self) -> usize {
        self.gp.n as usize
    }

    pub fn kinetic_energy(&self) -> f64 {
        self.last.ke_trans as f64 + self.last.ke_rot as f64
    }

    pub fn translational_kinetic_energy(&self) -> f64 {
        self.last.ke_trans as f64
    }

    pub fn max_overlap_ratio(&self) -> f64 {
        self.last.max_overlap_ratio as f64
    }

    fn read<T: bytemuck::Pod>(&self, b: &wgpu::Buffer, count: usize) -> anyhow::Result<Vec<T>> {
        let bytes = self
            .ctx
            .read_buffer(b, (count * std::mem::size_of::<T>()) as u64)?;
        Ok(bytemuck::cast_slice(&bytes).to_vec())
    }

    /// The state on the host (active particles, in id order), as a checkpoint.
    pub fn checkpoint(&self, stage: &str) -> anyhow::Result<Checkpoint> {
        let n = self.gp.n as usize;
        let pos: Vec<[i32; 4]> = self.read(&self.bufs.pos, n)?;
        let frac: Vec<[f32; 4]> = self.read(&self.bufs.pos_frac, n)?;
        let vel: Vec<[f32; 4]> = self.read(&self.bufs.vel, n)?;
        let omega: Vec<[f32; 4]> = self.read(&self.bufs.omega, n)?;
        let force: Vec<[f32; 4]> = self.read(&self.bufs.force, n)?;
        let torque: Vec<[f32; 4]> = self.read(&self.bufs.torque, n)?;
        let flags: Vec<u32> = self.read(&self.bufs.flags, n)?;
        let temp: Vec<f32> = self.read(&self.bufs.temp, n)?;
        let k = K_SLOTS as usize;
        let slots: Vec<Slot> = self.read(&self.bufs.slots[self.parity], n * k)?;
        let nw = self.params.walls.len().max(1);
        let wall_slots: Vec<Slot> = self.read(&self.bufs.wall_slots, n * nw)?;
        let d = |v: [f32; 4]| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
        let mut particles = Vec::new();
        let mut loads = Vec::new();
        let mut contacts = Vec::new();
        let mut wall_contacts: Vec<Vec<Contact>> = Vec::new();
        let contact = |s: &Slot, partner: u32| Contact {
            partner,
            xi: DVec3::new(s.xi[0] as f64, s.xi[1] as f64, s.xi[2] as f64),
            mk: DVec3::new(s.mk[0] as f64, s.mk[1] as f64, s.mk[2] as f64),
            overlap_m: 0.0,
            normal_n: s.normal_n as f64,
            tangential_n: 0.0,
        };
        // Active particles in id order (the buffers are in cell order after a reorder).
        let mut order: Vec<usize> = (0..n).filter(|&i| flags[i] & P_ACTIVE != 0).collect();
        order.sort_by_key(|&i| self.props[i].id);
        for i in order {
            let pr = &self.props[i];
            let p = pos[i];
            particles.push(Particle {
                id: pr.id,
                material: pr.material,
                fixed: flags[i] & P_FIXED != 0,
                radius: pr.radius as f64,
                mass: pr.mass as f64,
                inertia: pr.inertia as f64,
                pos: self.origin
                    + (DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) + d(frac[i]))
                        * self.unit_m,
                vel: d(vel[i]),
                omega: d(omega[i]),
                temp: temp[i] as f64,
            });
            loads.push(Load {
                force: d(force[i]),
                torque: d(torque[i]),
                heat_w: force[i][3] as f64,
                max_overlap_ratio: torque[i][3] as f64,
            });
            for s in &slots[i * k..(i + 1) * k] {
                if s.partner == u32::MAX {
                    break;
                }
                if pr.id < s.partner {
                    contacts.push((pr.id, s.partner, contact(s, s.partner)));
                }
            }
            wall_contacts.push(
                wall_slots[i * nw..i * nw + self.params.walls.len()]
                    .iter()
                    .filter(|s| s.partner != u32::MAX)
                    .map(|s| contact(s, s.partner))
                    .collect(),
            );
        }
        // The slots keep the springs and the normal force; the overlap comes from the
        // positions and the tangential force from the spring, S_t |xi| (its damping part,
        // which acts only while sticking, is not kept).
        let index: std::collections::HashMap<u32, usize> = particles
            .iter()
            .enumerate()
            .map(|(k, p)| (p.id, k))
            .collect();
        let shear = |pa: &Particle, mat_b: usize, r_star: f64, delta: f64, xi: DVec3| {
            let pp = self.params.pair(pa.material as usize, mat_b);
            8.0 * pp.g_star * (r_star * delta.max(0.0)).sqrt() * xi.length()
        };
        for (a, b, c) in contacts.iter_mut() {
            if let (Some(&i), Some(&j)) = (index.get(a), index.get(b)) {
                let (p, q) = (&particles[i], &particles[j]);
                c.overlap_m = p.radius + q.radius - (p.pos - q.pos).length();
                let r_star = p.radius * q.radius / (p.radius + q.radius);
                c.tangential_n = shear(p, q.material as usize, r_star, c.overlap_m, c.xi);
            }
        }
        for (p, ws) in particles.iter().zip(wall_contacts.iter_mut()) {
            for c in ws.iter_mut() {
                let w = &self.params.walls[c.partner as usize];
                if let Some(hit) =
                    crate::physics::walls::wall_contact(&w.kind, p.pos, p.radius, None)
                {
                    c.overlap_m = hit.delta;
                    c.tangential_n = shear(p, w.material, p.radius, hit.delta, c.xi);
                }
            }
        }
        let wall_active = self.walls.iter().map(|w| w.flags & W_ACTIVE != 0).collect();
        Ok(Checkpoint {
            scene_name: self.params.name.clone(),
            stage: stage.to_string(),
            time_s: self.time_s,
            steps: self.steps,
            removed: self.removed(),
            wall_active,
            lift_start_s: self.lift_start_s,
            particles,
            loads,
            contacts,
            wall_contacts,
        })
    }

    /// The solver's own buffers for the renderer (nothing is copied).
    pub fn render_source(&self) -> crate::render::Source<'_> {
        crate::render::Source {
            pos: &self.bufs.pos,
            vel: &self.bufs.vel,
            props: &self.bufs.props,
            flags: &self.bufs.flags,
            temp: &self.bufs.temp,
            slots: &self.bufs.slots[self.parity],
            wall_slots: &self.bufs.wall_slots,
            n: self.gp.n,
            id_count: self.id_count,
            unit_m: self.unit_m,
            origin: self.origin,
            wall_slots_per_particle: self.params.walls.len().max(1) as u32,
            time_s: self.time_s,
            wall_active: self.walls.iter().map(|w| w.flags & W_ACTIVE != 0).collect(),
            lift_m: crate::render::source::lift_m(&self.params, self.lift_start_s, self.time_s),
        }
    }

    /// Spheres [x, y, z, r] of the active particles (for the measurement).
    pub fn spheres(&self) -> anyhow::Result<Vec<[f64; 4]>> {
        let c = self
            .checkpoint("measure")
            .context("reading the state back")?;
        Ok(c.particles
            .iter()
            .map(|p| [p.pos.x, p.pos.y, p.pos.z, p.radius])
            .collect())
    }
}
