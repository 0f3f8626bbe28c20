//! The step's compute pipelines: one module (`kernels::compute_source`), one bind group
//! layout for every kernel (`kernels::Binding`), a pipeline per entry point in the order of
//! `kernels::Kernel`, and the two bind groups of the slot parities (old and new swapped).

use super::buffers::Buffers;
use super::kernels::{self, Binding, Kernel};

pub struct Pipelines {
    /// One per `Kernel`, in its order.
    pub pipelines: Vec<wgpu::ComputePipeline>,
    /// Bind groups for the two slot parities (old/new swapped).
    pub groups: [wgpu::BindGroup; 2],
}

/// The step's bind group layout: the parameters uniform, every other slot read-write storage.
fn layout(dev: &wgpu::Device) -> wgpu::BindGroupLayout {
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
    dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("step"),
        entries: &entries,
    })
}

/// The layout of a pipeline of one bind group, `bgl`.
pub fn pipeline_layout(
    dev: &wgpu::Device,
    label: &str,
    bgl: &wgpu::BindGroupLayout,
) -> wgpu::PipelineLayout {
    dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(bgl)],
        immediate_size: 0,
    })
}

/// A compute pipeline of `module`'s entry point `name`.
pub fn pipeline(
    dev: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    name: &str,
) -> wgpu::ComputePipeline {
    dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(name),
        layout: Some(layout),
        module,
        entry_point: Some(name),
        compilation_options: Default::default(),
        cache: None,
    })
}

impl Pipelines {
    pub fn new(dev: &wgpu::Device, bufs: &Buffers) -> Self {
        let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("repose compute"),
            source: wgpu::ShaderSource::Wgsl(kernels::compute_source().into()),
        });
        let bgl = layout(dev);
        let pl = pipeline_layout(dev, "step", &bgl);
        let pipelines = Kernel::ALL
            .iter()
            .map(|k| pipeline(dev, &module, &pl, k.name()))
            .collect();
        let group = |old: &wgpu::Buffer, new: &wgpu::Buffer| {
            let entries: Vec<wgpu::BindGroupEntry> = Binding::ALL
                .iter()
                .map(|&b| wgpu::BindGroupEntry {
                    binding: b as u32,
                    resource: bufs.binding(b, old, new).as_entire_binding(),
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
        Pipelines { pipelines, groups }
    }
}
