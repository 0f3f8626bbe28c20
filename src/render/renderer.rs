//! The render passes: pipelines over the solver's buffers, the readback of the finished
//! picture (never of the state), and the labels drawn on the host.

use std::cell::OnceCell;

use anyhow::{bail, Context as _};
use glam::{DVec3, Vec3};

use super::camera::Camera;
use super::canvas::Rgba;
use super::colormap::{self, ColourMap};
use super::labels;
use super::source::Source;
use super::view::{self, slot, Stats, View, STAT_COUNT};
use crate::gpu::context::GpuContext;
use crate::gpu::layout::K_SLOTS;
use crate::measure::{BinaryImage, Silhouette};
use crate::scene::{ColourBy, ForceScale, Render, SimParams, ViewKind, WallKind};

const LAYOUT: &str = include_str!("../../shaders/shared/layout.wgsl");
const VIEW: &str = include_str!("../../shaders/render/view.wgsl");
const BINDINGS: &str = include_str!("../../shaders/render/bindings.wgsl");
const PREPARE: &str = include_str!("../../shaders/render/prepare.wgsl");
const SPHERES: &str = include_str!("../../shaders/render/spheres.wgsl");
const SHADED: &str = include_str!("../../shaders/render/shaded.wgsl");
const TEMPERATURE: &str = include_str!("../../shaders/render/temperature.wgsl");
const FORCE_CHAINS: &str = include_str!("../../shaders/render/force_chains.wgsl");
const SILHOUETTE: &str = include_str!("../../shaders/render/silhouette.wgsl");
const BASE_STRESS: &str = include_str!("../../shaders/render/base_stress.wgsl");

/// Colour format of figures (sRGB: the shaders work in linear light).
const COLOUR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
const MSAA: u32 = 4;

/// The WGSL module of each pass: shared structs, view, colour maps, bindings, pass files.
pub fn module_source(kind: Module) -> String {
    let parts: &[&str] = match kind {
        Module::Prepare => &[LAYOUT, VIEW, PREPARE],
        Module::Shaded => &[LAYOUT, VIEW, colormap::WGSL, BINDINGS, SPHERES, SHADED],
        Module::Temperature => &[LAYOUT, VIEW, colormap::WGSL, BINDINGS, SPHERES, TEMPERATURE],
        Module::ForceChains => &[LAYOUT, VIEW, colormap::WGSL, BINDINGS, FORCE_CHAINS],
        Module::Silhouette => &[LAYOUT, VIEW, colormap::WGSL, BINDINGS, SILHOUETTE],
        Module::BaseStress => &[LAYOUT, VIEW, colormap::WGSL, BINDINGS, BASE_STRESS],
    };
    parts.join("\n")
}

/// One render pass's draw calls (the passes of a picture share its target).
type PassFn<'r> = Box<dyn FnOnce(&mut wgpu::RenderPass<'_>) + 'r>;

/// The shader modules of the renderer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Module {
    Prepare,
    Shaded,
    Temperature,
    ForceChains,
    Silhouette,
    BaseStress,
}

impl Module {
    pub const ALL: [Module; 6] = [
        Module::Prepare,
        Module::Shaded,
        Module::Temperature,
        Module::ForceChains,
        Module::Silhouette,
        Module::BaseStress,
    ];
}

/// Sphere and base pipelines of one colouring module.
struct SpherePipes {
    spheres: wgpu::RenderPipeline,
    base: wgpu::RenderPipeline,
    cylinder: wgpu::RenderPipeline,
}

/// Pipelines, made when first needed (nothing is compiled for a view nobody asked for).
pub struct Renderer {
    render_bgl: wgpu::BindGroupLayout,
    prepare_bgl: wgpu::BindGroupLayout,
    render_layout: wgpu::PipelineLayout,
    prepare: wgpu::ComputePipeline,
    shaded: OnceCell<SpherePipes>,
    temperature: OnceCell<SpherePipes>,
    chains: OnceCell<wgpu::RenderPipeline>,
    silhouette: OnceCell<wgpu::RenderPipeline>,
    stress: OnceCell<wgpu::RenderPipeline>,
    uniform: wgpu::Buffer,
}

/// A state ready to render: the id map and the stats of one `prepare` pass.
pub struct Prepared<'a> {
    src: Source<'a>,
    _id_map: wgpu::Buffer,
    group: wgpu::BindGroup,
    /// The view's anchor: the base's top centre (or the state's centre without a base), m.
    pub anchor: DVec3,
    base: Option<(usize, f64)>,
    /// The active cylinder: radius, bottom and top z from the anchor, 1.
    cylinder: Option<[f32; 4]>,
    n_walls: u32,
    pub stats: Stats,
}

/// What one picture shows and how (from the scene's `[render]` and the command line).
#[derive(Clone, Debug)]
pub struct Picture {
    pub view: ViewKind,
    pub width: u32,
    pub height: u32,
    /// A fixed camera (video frames keep the first frame's); `None`: framed on the state.
    pub camera: Option<Camera>,
    /// The silhouette's azimuth (deg) and pixel (m).
    pub azimuth_deg: f64,
    pub pixel_m: f64,
    /// Caption lines above the view name and time (e.g. the scene name).
    pub title: String,
}

fn module(ctx: &GpuContext, label: &str, m: Module) -> wgpu::ShaderModule {
    ctx.device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(module_source(m).into()),
        })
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

const READ_SLOTS: [u32; 7] = [
    slot::POS,
    slot::VEL,
    slot::PROPS,
    slot::FLAGS,
    slot::TEMP,
    slot::SLOTS,
    slot::WALL_SLOTS,
];

impl Renderer {
    pub fn new(ctx: &GpuContext) -> anyhow::Result<Renderer> {
        let dev = &ctx.device;
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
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

    #[allow(clippy::too_many_arguments)]
    fn pipeline(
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

    fn sphere_pipes(&self, ctx: &GpuContext, kind: Module) -> &SpherePipes {
        let cell = if kind == Module::Temperature {
            &self.temperature
        } else {
            &self.shaded
        };
        cell.get_or_init(|| {
            let m = module(ctx, "spheres", kind);
            SpherePipes {
                spheres: self.pipeline(ctx, &m, "sphere_vs", "sphere_fs", COLOUR, true, MSAA),
                base: self.pipeline(ctx, &m, "base_vs", "base_fs", COLOUR, true, MSAA),
                cylinder: self.pipeline(ctx, &m, "cylinder_vs", "cylinder_fs", COLOUR, true, MSAA),
            }
        })
    }

    /// Build the id map and reduce the stats of a state (one small compute pass; 64 bytes
    /// come back).
    pub fn prepare<'a>(
        &self,
        ctx: &GpuContext,
        src: Source<'a>,
        params: &SimParams,
    ) -> anyhow::Result<Prepared<'a>> {
        let dev = &ctx.device;
        let base = params.base_wall.and_then(|w| match params.walls[w].kind {
            WallKind::Disk { centre, radius } => Some((w, centre, radius)),
            _ => None,
        });
        let anchor = match base {
            Some((_, c, _)) => DVec3::from(c),
            None => src.origin,
        };
        let n_walls = src.wall_slots_per_particle;
        let cylinder = params
            .cylinder_wall
            .and_then(|w| match params.walls[w].kind {
                WallKind::Cylinder {
                    centre,
                    radius,
                    z_top,
                    ..
                } if src.wall_active.get(w).copied().unwrap_or(false) => {
                    let z0 = centre[2] + src.lift_m - anchor.z;
                    Some([
                        radius as f32,
                        z0 as f32,
                        (z_top + src.lift_m - anchor.z) as f32,
                        1.0,
                    ])
                }
                _ => None,
            });
        let mut v = anchor_view(&src, anchor);
        v.counts = [
            src.n,
            0,
            n_walls,
            base.map_or(u32::MAX, |(w, _, _)| w as u32),
        ];
        if let Some((_, _, r)) = base {
            v.base = [0.0, 0.0, 0.0, r as f32];
        }
        ctx.queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&v));
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        use wgpu::util::DeviceExt;
        let id_map = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("id_map"),
            size: 4 * src.id_count.max(1) as u64,
            usage: storage,
            mapped_at_creation: false,
        });
        let stats = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("stats"),
            contents: bytemuck::cast_slice(&Stats::initial()),
            usage: storage,
        });
        let bufs = [
            src.pos,
            src.vel,
            src.props,
            src.flags,
            src.temp,
            src.slots,
            src.wall_slots,
        ];
        let mut entries: Vec<wgpu::BindGroupEntry> = vec![wgpu::BindGroupEntry {
            binding: slot::VIEW,
            resource: self.uniform.as_entire_binding(),
        }];
        for (s, b) in READ_SLOTS.iter().zip(bufs) {
            entries.push(wgpu::BindGroupEntry {
                binding: *s,
                resource: b.as_entire_binding(),
            });
        }
        // The render group and the prepare group differ only in the stats buffer (and in
        // the id map being writable, which the layouts say).
        entries.push(wgpu::BindGroupEntry {
            binding: slot::ID_MAP,
            resource: id_map.as_entire_binding(),
        });
        let group = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render"),
            layout: &self.render_bgl,
            entries: &entries,
        });
        entries.push(wgpu::BindGroupEntry {
            binding: slot::STATS,
            resource: stats.as_entire_binding(),
        });
        let prep_group = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("prepare"),
            layout: &self.prepare_bgl,
            entries: &entries,
        });
        let mut enc = dev.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.prepare);
            pass.set_bind_group(0, &prep_group, &[]);
            pass.dispatch_workgroups(src.n.div_ceil(64), 1, 1);
        }
        ctx.queue.submit([enc.finish()]);
        let raw = ctx.read_buffer(&stats, (4 * STAT_COUNT) as u64)?;
        let stats = Stats::decode(bytemuck::cast_slice(&raw));
        if let Some(e) = ctx.take_error() {
            bail!("render preparation failed on the GPU: {e}");
        }
        Ok(Prepared {
            src,
            _id_map: id_map,
            group,
            anchor,
            base: base.map(|(w, _, r)| (w, r)),
            cylinder,
            n_walls,
            stats,
        })
    }

    /// The binary silhouette at `azimuth_deg` with pixel `pixel_m` (m): the frame of the
    /// exact CPU raster (`measure::frame`) and its coverage rule.
    pub fn silhouette(
        &self,
        ctx: &GpuContext,
        p: &Prepared,
        azimuth_deg: f64,
        pixel_m: f64,
    ) -> anyhow::Result<Silhouette> {
        let Some((_, radius)) = p.base else {
            bail!("the silhouette needs a base disk");
        };
        // The f32 extents as the shortest decimals that give the same f32 (a radius of
        // 0.002 m, not 0.0020000000949), so the frame is the CPU raster's, whose size steps
        // at whole pixels of these lengths.
        let snap = |x: Option<f32>| -> f64 { x.unwrap_or(0.0).to_string().parse().unwrap_or(0.0) };
        let top = snap(p.stats.top_m);
        let r_max = snap(p.stats.radius_max_m);
        let f = crate::measure::frame(r_max, top, 2.0 * radius, pixel_m)?;
        if f.width > ctx.limits.max_texture_dimension_2d as usize
            || f.height > ctx.limits.max_texture_dimension_2d as usize
        {
            bail!(
                "a silhouette of {} x {} pixels exceeds this GPU's texture limit ({}); use a larger measure.pixel_mm",
                f.width,
                f.height,
                ctx.limits.max_texture_dimension_2d
            );
        }
        let mut v = self.base_view(p, f.width as u32, f.height as u32);
        let (s, c) = azimuth_deg.to_radians().sin_cos();
        v.sil = [c as f32, s as f32, (1.0 / pixel_m) as f32, 0.0];
        v.viewport[2] = f.centre_col as f32;
        let pipe = self.silhouette.get_or_init(|| {
            let m = module(ctx, "silhouette", Module::Silhouette);
            self.pipeline(
                ctx,
                &m,
                "sil_vs",
                "sil_fs",
                wgpu::TextureFormat::R8Unorm,
                false,
                1,
            )
        });
        let bytes = self.draw(ctx, p, &v, wgpu::TextureFormat::R8Unorm, 1, false, |pass| {
            pass.set_pipeline(pipe);
            pass.draw(0..6, 0..p.src.n);
        })?;
        let mut image = BinaryImage::new(f.width, f.height);
        for (px, b) in image.pixels.iter_mut().zip(&bytes) {
            *px = *b >= 128;
        }
        Ok(Silhouette {
            image,
            pixel_m,
            base_row: f.height,
            centre_col: f.centre_col,
        })
    }

    /// The uniform with the anchor, counts and viewport set.
    fn base_view(&self, p: &Prepared, width: u32, height: u32) -> View {
        let mut v = anchor_view(&p.src, p.anchor);
        v.counts = [
            p.src.n,
            0,
            p.n_walls,
            p.base.map_or(u32::MAX, |(w, _)| w as u32),
        ];
        v.base = [0.0, 0.0, 0.0, p.base.map_or(0.0, |(_, r)| r as f32)];
        v.viewport = [width as f32, height as f32, 0.0, 0.0];
        v.light = {
            let l = Vec3::new(-0.4, -0.6, 0.8).normalize();
            [l.x, l.y, l.z, 0.3]
        };
        v
    }

    /// Encode `record` into one render pass over a fresh target (MSAA when `samples` > 1,
    /// resolved), submit, read the picture back (rows unpadded).
    #[allow(clippy::too_many_arguments)]
    fn draw(
        &self,
        ctx: &GpuContext,
        p: &Prepared,
        v: &View,
        format: wgpu::TextureFormat,
        samples: u32,
        depth: bool,
        record: impl FnOnce(&mut wgpu::RenderPass<'_>),
    ) -> anyhow::Result<Vec<u8>> {
        self.draw_passes(ctx, p, v, format, samples, depth, vec![Box::new(record)])
    }

    #[allow(clippy::too_many_arguments)]
    fn draw_passes<'r>(
        &self,
        ctx: &GpuContext,
        p: &Prepared,
        v: &View,
        format: wgpu::TextureFormat,
        samples: u32,
        depth: bool,
        passes: Vec<PassFn<'r>>,
    ) -> anyhow::Result<Vec<u8>> {
        let dev = &ctx.device;
        let (w, h) = (v.viewport[0] as u32, v.viewport[1] as u32);
        ctx.queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(v));
        let size = wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        };
        let tex = |label, format, samples, usage| {
            dev.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let att = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let out = tex("picture", format, 1, att | wgpu::TextureUsages::COPY_SRC);
        let out_view = out.create_view(&Default::default());
        let ms = (samples > 1).then(|| tex("msaa", format, samples, att));
        let ms_view = ms.as_ref().map(|t| t.create_view(&Default::default()));
        let dt = depth.then(|| tex("depth", DEPTH, samples, att));
        let dt_view = dt.as_ref().map(|t| t.create_view(&Default::default()));
        let background = if format == wgpu::TextureFormat::R8Unorm {
            wgpu::Color::BLACK
        } else {
            wgpu::Color::WHITE
        };
        let mut enc = dev.create_command_encoder(&Default::default());
        let count = passes.len();
        for (k, record) in passes.into_iter().enumerate() {
            let last = k + 1 == count;
            let (view, resolve) = match &ms_view {
                Some(m) => (m, last.then_some(&out_view)),
                None => (&out_view, None),
            };
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("picture"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: resolve,
                    ops: wgpu::Operations {
                        load: if k == 0 {
                            wgpu::LoadOp::Clear(background)
                        } else {
                            wgpu::LoadOp::Load
                        },
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: dt_view.as_ref().map(|d| {
                    wgpu::RenderPassDepthStencilAttachment {
                        view: d,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    }
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &p.group, &[]);
            record(&mut pass);
        }
        let texel = if format == wgpu::TextureFormat::R8Unorm {
            1
        } else {
            4
        };
        let row = (w * texel).div_ceil(256) * 256;
        let staging = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("picture readback"),
            size: (row * h) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &out,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &staging,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(h),
                },
            },
            size,
        );
        ctx.queue.submit([enc.finish()]);
        let raw = ctx.read_buffer(&staging, (row * h) as u64)?;
        if let Some(e) = ctx.take_error() {
            bail!("rendering failed on the GPU: {e}");
        }
        let mut px = Vec::with_capacity((w * h * texel) as usize);
        for r in 0..h as usize {
            let start = r * row as usize;
            px.extend_from_slice(&raw[start..start + (w * texel) as usize]);
        }
        Ok(px)
    }

    /// A figure of one view, labelled (caption, scale bar, colour bar) when `labels`.
    pub fn picture(
        &self,
        ctx: &GpuContext,
        p: &Prepared,
        pic: &Picture,
        cfg: &Render,
    ) -> anyhow::Result<Rgba> {
        let (w, h) = (pic.width, pic.height);
        let max_dim = ctx.limits.max_texture_dimension_2d;
        if w > max_dim || h > max_dim {
            bail!("a {w} x {h} picture exceeds this GPU's texture limit ({max_dim})");
        }
        if pic.view == ViewKind::Silhouette {
            let sil = self.silhouette(ctx, p, pic.azimuth_deg, pic.pixel_m)?;
            let (sw, sh) = (sil.image.width as u32, sil.image.height as u32);
            let data = sil
                .image
                .pixels
                .iter()
                .flat_map(|&b| if b { [255u8; 4] } else { [0, 0, 0, 255] })
                .collect();
            return Rgba::from_raw(sw, sh, data);
        }
        let st = &p.stats;
        let mut v = self.base_view(p, w, h);
        // The colour scale of the view: (map, lo, hi, log, label).
        let bar: Option<(ColourMap, f64, f64, bool, &str)> = match pic.view {
            ViewKind::BaseStress => {
                let (_, hi) = st.stress_pa.unwrap_or((0.0, 1.0));
                Some((
                    ColourMap::Viridis,
                    0.0,
                    hi as f64,
                    false,
                    "base normal stress (Pa)",
                ))
            }
            ViewKind::Temperature => {
                v.counts[1] = view::MODE_TEMPERATURE;
                let (lo, hi) = st.temp_k.unwrap_or((0.0, 0.0));
                Some((
                    ColourMap::Inferno,
                    lo as f64,
                    hi as f64,
                    false,
                    "temperature (K)",
                ))
            }
            ViewKind::ForceChains => {
                v.style[0] = 0.8;
                let (lo, hi) = st.force_n.unwrap_or((0.0, 1.0));
                let log = cfg.force_scale == ForceScale::Log;
                let lo = if log {
                    (lo as f64).max(hi as f64 * 1e-4)
                } else {
                    0.0
                };
                Some((ColourMap::Viridis, lo, hi as f64, log, "normal force (N)"))
            }
            _ => match cfg.colour_by {
                ColourBy::Material => None,
                ColourBy::Speed => {
                    v.counts[1] = view::MODE_SPEED;
                    let hi = st.speed_max_m_s.unwrap_or(0.0) as f64;
                    Some((ColourMap::Viridis, 0.0, hi, false, "speed (m/s)"))
                }
                ColourBy::Height => {
                    v.counts[1] = view::MODE_HEIGHT;
                    let hi = st.top_m.unwrap_or(0.0) as f64;
                    Some((ColourMap::Viridis, 0.0, hi, false, "height (mm)"))
                }
            },
        };
        let bar = bar.map(|(map, lo, hi, log, label)| {
            let (lo, hi) = if hi > lo {
                (lo, hi)
            } else {
                (lo - 0.5, lo + 0.5)
            };
            v.range = [
                lo as f32,
                hi as f32,
                if log { 1.0 } else { 0.0 },
                map.shader_index() as f32,
            ];
            // The shader works in SI units; the bar may show another (mm for heights).
            let show = if label.ends_with("(mm)") { 1e3 } else { 1.0 };
            (map, lo * show, hi * show, log, label)
        });
        let mut lines = Vec::new();
        if !pic.title.is_empty() {
            lines.push(pic.title.clone());
        }
        lines.push(format!(
            "{}  t = {:.3} s",
            pic.view.name().replace('_', " "),
            p.src.time_s
        ));
        let lay = Layout::new(w, h, cfg.labels, lines.len(), bar.map(|b| (b.1, b.2, b.4)));
        v.content = [lay.centre.0, lay.centre.1, lay.size.0, lay.size.1];
        let scale_m_per_px;
        let bytes = if pic.view == ViewKind::BaseStress {
            let Some((_, radius)) = p.base else {
                bail!("the base_stress view needs a base disk");
            };
            // Top view: the base disk and a margin of a particle diameter.
            let extent = 2.0 * (radius + 2.0 * st.radius_max_m.unwrap_or(0.0) as f64);
            let m_per_px = extent / (lay.size.0.min(lay.size.1) as f64 * 0.95);
            v.viewport[3] = m_per_px as f32;
            scale_m_per_px = m_per_px;
            let pipe = self.stress.get_or_init(|| {
                let m = module(ctx, "base_stress", Module::BaseStress);
                self.pipeline(ctx, &m, "stress_vs", "stress_fs", COLOUR, false, MSAA)
            });
            let n = p.src.n;
            self.draw(ctx, p, &v, COLOUR, MSAA, false, |pass| {
                pass.set_pipeline(pipe);
                pass.draw(0..6, 0..n + 1);
            })?
        } else {
            let aspect = lay.size.0 / lay.size.1;
            let cam = pic
                .camera
                .unwrap_or_else(|| self.frame_camera(p, cfg, aspect));
            set_camera(&mut v, &cam, aspect, &lay, w, h);
            scale_m_per_px = cam.metres_per_pixel(lay.size.1.round() as u32);
            if pic.view == ViewKind::Temperature && cfg.section_cut {
                // Remove the half nearer the camera: the cut face looks at it.
                let n = Vec3::new(-cam.forward.x, -cam.forward.y, 0.0).normalize_or_zero();
                v.cut = [n.x, n.y, n.z, 1.0];
            }
            if pic.view == ViewKind::ForceChains {
                // Width from 6% to 40% of a particle diameter.
                let d_px = 2.0 * st.radius_max_m.unwrap_or(0.0) as f64 / scale_m_per_px;
                v.style[1] = (0.06 * d_px).max(1.0) as f32;
                v.style[2] = (0.4 * d_px).max(2.0) as f32;
            }
            let module_kind = if pic.view == ViewKind::Temperature {
                Module::Temperature
            } else {
                Module::Shaded
            };
            let pipes = self.sphere_pipes(ctx, module_kind);
            let n = p.src.n;
            let has_base = p.base.is_some();
            let has_cylinder = p.cylinder.is_some();
            if let Some(mut c) = p.cylinder {
                // Drawn up to a little above the particles, not its whole height.
                let top = st.top_m.unwrap_or(c[1]) + 2.0 * st.radius_max_m.unwrap_or(0.0);
                c[2] = c[2].min(top.max(c[1]));
                v.cylinder = c;
            }
            let mut passes: Vec<PassFn> = vec![Box::new(move |pass: &mut wgpu::RenderPass<'_>| {
                if has_base {
                    pass.set_pipeline(&pipes.base);
                    pass.draw(0..192, 0..1);
                }
                if has_cylinder {
                    pass.set_pipeline(&pipes.cylinder);
                    pass.draw(0..6 * 64, 0..1);
                }
                pass.set_pipeline(&pipes.spheres);
                pass.draw(0..6, 0..n);
            })];
            if pic.view == ViewKind::ForceChains {
                let chains = self.chains.get_or_init(|| {
                    let m = module(ctx, "force_chains", Module::ForceChains);
                    self.pipeline(ctx, &m, "chain_vs", "chain_fs", COLOUR, true, MSAA)
                });
                passes.push(Box::new(move |pass: &mut wgpu::RenderPass<'_>| {
                    pass.set_pipeline(chains);
                    pass.draw(0..6, 0..n * K_SLOTS);
                }));
            }
            self.draw_passes(ctx, p, &v, COLOUR, MSAA, true, passes)?
        };
        let mut img = Rgba::from_raw(w, h, bytes)?;
        if cfg.labels {
            labels::caption(&mut img, &lines);
            let m = lay.margin as i32;
            labels::scale_bar(&mut img, m, h as i32 - m, scale_m_per_px, w / 4);
            if let Some((map, lo, hi, log, label)) = bar {
                let (x, y, bw, bh) = lay.bar;
                labels::colour_bar(&mut img, x, y, bw, bh, map, lo, hi, log, label);
            }
        }
        Ok(img)
    }

    /// The camera framed on the state: the base (or the particles' reach, if wider) and the
    /// particles' height.
    pub fn frame_camera(&self, p: &Prepared, cfg: &Render, aspect: f32) -> Camera {
        let st = &p.stats;
        let rho = st
            .rho_m
            .unwrap_or(0.0)
            .max(p.base.map_or(0.0, |(_, r)| r as f32));
        let top = st.top_m.unwrap_or(0.0);
        let bottom = if p.base.is_some() {
            0.0
        } else {
            st.bottom_m.unwrap_or(0.0)
        };
        Camera::framing(cfg, rho, bottom, top, aspect)
    }
}

/// Where the picture goes in the target, clear of the labels: the caption above, the scale
/// bar below, the colour bar to the right.
struct Layout {
    /// Centre and size of the picture's area (px).
    centre: (f32, f32),
    size: (f32, f32),
    margin: u32,
    /// The colour bar: x, y, width, height (px).
    bar: (i32, i32, u32, u32),
}

impl Layout {
    /// `bar`: the colour bar's lo, hi and label.
    fn new(w: u32, h: u32, labels: bool, lines: usize, bar: Option<(f64, f64, &str)>) -> Layout {
        let margin = (h / 40).max(8);
        let (wf, hf) = (w as f32, h as f32);
        if !labels {
            return Layout {
                centre: (0.5 * wf, 0.5 * hf),
                size: (wf, hf),
                margin,
                bar: (0, 0, 0, 0),
            };
        }
        let px = labels::label_px(h);
        let top = margin as f32 + 1.2 * px * lines as f32;
        let bottom = margin as f32 + 1.6 * px;
        let (mut right, mut bar_rect) = (0.0, (0, 0, 0, 0));
        if let Some((lo, hi, label)) = bar {
            let bw = (w / 40).max(10);
            let bh = h / 2;
            // Room for the label above and the tick labels to the right.
            let ticks = [lo, hi, 0.5 * (lo + hi)]
                .iter()
                .map(|v| labels::text_size(&labels::format_value(*v), px).0)
                .max()
                .unwrap_or(0);
            let need = labels::text_size(label, px).0.max(bw + ticks + px as u32);
            let x = w as i32 - need as i32 - margin as i32;
            bar_rect = (x, (h / 4) as i32, bw, bh);
            right = (need + 2 * margin) as f32;
        }
        let size = ((wf - right).max(1.0), (hf - top - bottom).max(1.0));
        Layout {
            centre: (0.5 * size.0, top + 0.5 * size.1),
            size,
            margin,
            bar: bar_rect,
        }
    }
}

/// The camera into the uniform; the projection maps onto the layout's area of the
/// `w` x `h` target.
fn set_camera(v: &mut View, cam: &Camera, aspect: f32, lay: &Layout, w: u32, h: u32) {
    let (wf, hf) = (w as f32, h as f32);
    let to_area = glam::Mat4::from_cols(
        glam::Vec4::new(lay.size.0 / wf, 0.0, 0.0, 0.0),
        glam::Vec4::new(0.0, lay.size.1 / hf, 0.0, 0.0),
        glam::Vec4::Z,
        glam::Vec4::new(
            2.0 * lay.centre.0 / wf - 1.0,
            1.0 - 2.0 * lay.centre.1 / hf,
            0.0,
            1.0,
        ),
    );
    v.view_proj = (to_area * cam.view_proj(aspect)).to_cols_array_2d();
    v.eye = [
        cam.eye.x,
        cam.eye.y,
        cam.eye.z,
        if cam.perspective { 1.0 } else { 0.0 },
    ];
    v.forward = [cam.forward.x, cam.forward.y, cam.forward.z, 0.0];
    v.right = [cam.right.x, cam.right.y, cam.right.z, 0.0];
    v.up = [cam.up.x, cam.up.y, cam.up.z, 0.0];
}

/// A zeroed uniform with the anchor in the source's units.
fn anchor_view(src: &Source, anchor: DVec3) -> View {
    let q = ((anchor - src.origin) / src.unit_m).round();
    let rem = anchor - (src.origin + q * src.unit_m);
    let mut v: View = bytemuck::Zeroable::zeroed();
    v.anchor = [q.x as i32, q.y as i32, q.z as i32, 0];
    v.anchor_frac = [rem.x as f32, rem.y as f32, rem.z as f32, src.unit_m as f32];
    v
}

/// Open a context and renderer for a scene's pictures, with the install hint when there is
/// no adapter.
pub fn open() -> anyhow::Result<(GpuContext, Renderer)> {
    let ctx = GpuContext::new().context("the renderer needs a GPU adapter")?;
    let r = Renderer::new(&ctx)?;
    Ok((ctx, r))
}
