//! The renderer: its bind group layouts, the prepare pipeline and the uniform, the render
//! pipelines (each made when first needed: nothing is compiled for a view nobody asked for),
//! and the builder they share. The passes are in their own files: `prepare`, `spheres`,
//! `force_chains`, `silhouette`, `base_stress`; `picture` puts a figure together and
//! `target` draws into a fresh texture and reads it back.

use std::cell::OnceCell;

use anyhow::{bail, Context as _};

use super::shaders::module;
use super::spheres::SpherePipes;
use super::view::{slot, View};
use crate::gpu::context::GpuContext;

pub use super::picture::Picture;
pub use super::prepare::Prepared;
pub use super::shaders::{module_source, Module};

/// Colour format of figures (sRGB: the shaders work in linear light).
pub(super) const COLOUR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub(super) const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
pub(super) const MSAA: u32 = 4;

/// The state buffers every pass reads, in bind-slot order.
pub(super) const READ_SLOTS: [u32; 7] = [
    slot::POS,
    slot::VEL,
    slot::PROPS,
    slot::FLAGS,
    slot::TEMP,
    slot::SLOTS,
    slot::WALL_SLOTS,
];

/// Pipelines, made when first needed, over one uniform.
pub struct Renderer {
    pub(super) render_bgl: wgpu::BindGroupLayout,
    pub(super) prepare_bgl: wgpu::BindGroupLayout,
    render_layout: wgpu::PipelineLayout,
    pub(super) prepare: wgpu::ComputePipeline,
    pub(super) shaded: OnceCell<SpherePipes>,
    pub(super) temperature: OnceCell<SpherePipes>,
    pub(super) chains: OnceCell<wgpu::RenderPipeline>,
    pub(super) silhouette: OnceCell<wgpu::RenderPipeline>,
    pub(super) stress: OnceCell<wgpu::RenderPipeline>,
    pub(super) uniform: wgpu::Buffer,
}

fn storage_entry(
    binding: u32,
    read_only: bool,
    vis: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: vis,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn uniform_entry(vis: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding: slot::VIEW,
        visibility: vis,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// The render group's layout (the state and the id map, read-only) and the prepare group's
/// (the id map writable, and the stats).
fn group_layouts(dev: &wgpu::Device) -> (wgpu::BindGroupLayout, wgpu::BindGroupLayout) {
    let vf = wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT;
    let mut entries = vec![uniform_entry(vf)];
    for s in READ_SLOTS.into_iter().chain([slot::ID_MAP]) {
        entries.push(storage_entry(s, true, vf));
    }
    let render_bgl = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("render"),
        entries: &entries,
    });
    let cs = wgpu::ShaderStages::COMPUTE;
    let mut entries = vec![uniform_entry(cs)];
    for s in READ_SLOTS {
        entries.push(storage_entry(s, true, cs));
    }
    entries.push(storage_entry(slot::ID_MAP, false, cs));
    entries.push(storage_entry(slot::STATS, false, cs));
    let prepare_bgl = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("prepare"),
        entries: &entries,
    });
    (render_bgl, prepare_bgl)
}

impl Renderer {
    pub fn new(ctx: &GpuContext) -> anyhow::Result<Renderer> {
        let dev = &ctx.device;
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        let (render_bgl, prepare_bgl) = group_layouts(dev);
        let render_layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("render"),
            bind_group_layouts: &[Some(&render_bgl)],
            immediate_size: 0,
        });
        let prepare_layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("prepare"),
            bind_group_layouts: &[Some(&prepare_bgl)],
            immediate_size: 0,
        });
        let m = module(ctx, "prepare", Module::Prepare);
        let prepare = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("prepare"),
            layout: Some(&prepare_layout),
            module: &m,
            entry_point: Some("prepare"),
            compilation_options: Default::default(),
            cache: None,
        });
        let uniform = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("view"),
            size: std::mem::size_of::<View>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            bail!("cannot set up the renderer: {e}");
        }
        Ok(Renderer {
            render_bgl,
            prepare_bgl,
            render_layout,
            prepare,
            shaded: OnceCell::new(),
            temperature: OnceCell::new(),
            chains: OnceCell::new(),
            silhouette: OnceCell::new(),
            stress: OnceCell::new(),
            uniform,
        })
    }

    /// A render pipeline of entry points `vs` and `fs` of `m` onto one `format` target
    /// (with a depth test when `depth`), `samples` per pixel, no blending.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn pipeline(
        &self,
        ctx: &GpuContext,
        m: &wgpu::ShaderModule,
        vs: &str,
        fs: &str,
        format: wgpu::TextureFormat,
        depth: bool,
        samples: u32,
    ) -> wgpu::RenderPipeline {
        ctx.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(vs),
                layout: Some(&self.render_layout),
                vertex: wgpu::VertexState {
                    module: m,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: depth.then(|| wgpu::DepthStencilState {
                    format: DEPTH,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: samples,
                    ..Default::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: m,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }
}

/// Open a context and renderer for a scene's pictures, with the install hint when there is
/// no adapter.
pub fn open() -> anyhow::Result<(GpuContext, Renderer)> {
    let ctx = GpuContext::new().context("the renderer needs a GPU adapter")?;
    let r = Renderer::new(&ctx)?;
    Ok((ctx, r))
}
