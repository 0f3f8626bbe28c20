//! The offscreen target of a picture: a fresh texture (multisampled and resolved when asked,
//! with a depth buffer when asked), the render passes recorded into it, and the finished
//! picture read back, rows unpadded (never the state).

use anyhow::bail;

use super::prepare::Prepared;
use super::renderer::{Renderer, DEPTH};
use super::view::View;
use crate::gpu::context::GpuContext;

/// One render pass's draw calls (the passes of a picture share its target).
pub(super) type PassFn<'r> = Box<dyn FnOnce(&mut wgpu::RenderPass<'_>) + 'r>;

/// What a picture is drawn into: its format, samples per pixel and whether it has depth.
#[derive(Clone, Copy)]
pub(super) struct Format {
    pub texture: wgpu::TextureFormat,
    pub samples: u32,
    pub depth: bool,
}

/// The textures of one picture.
struct Target {
    size: wgpu::Extent3d,
    out: wgpu::Texture,
    out_view: wgpu::TextureView,
    ms_view: Option<wgpu::TextureView>,
    depth_view: Option<wgpu::TextureView>,
}

impl Target {
    fn new(dev: &wgpu::Device, f: Format, w: u32, h: u32) -> Target {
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
        let out = tex("picture", f.texture, 1, att | wgpu::TextureUsages::COPY_SRC);
        let out_view = out.create_view(&Default::default());
        let ms = (f.samples > 1).then(|| tex("msaa", f.texture, f.samples, att));
        let ms_view = ms.as_ref().map(|t| t.create_view(&Default::default()));
        let dt = f.depth.then(|| tex("depth", DEPTH, f.samples, att));
        let depth_view = dt.as_ref().map(|t| t.create_view(&Default::default()));
        Target {
            size,
            out,
            out_view,
            ms_view,
            depth_view,
        }
    }

    /// Record `passes` in order: the first clears to `background`, the last resolves the
    /// multisampled texture into the output.
    fn record(
        &self,
        enc: &mut wgpu::CommandEncoder,
        group: &wgpu::BindGroup,
        background: wgpu::Color,
        passes: Vec<PassFn<'_>>,
    ) {
        let count = passes.len();
        for (k, record) in passes.into_iter().enumerate() {
            let last = k + 1 == count;
            let (view, resolve) = match &self.ms_view {
                Some(m) => (m, last.then_some(&self.out_view)),
                None => (&self.out_view, None),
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
                depth_stencil_attachment: self.depth_view.as_ref().map(|d| {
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
            pass.set_bind_group(0, group, &[]);
            record(&mut pass);
        }
    }

    /// Copy the output into a buffer, submit `enc`, and read the rows back unpadded
    /// (`texel` bytes a pixel).
    fn read_back(
        &self,
        ctx: &GpuContext,
        mut enc: wgpu::CommandEncoder,
        texel: u32,
    ) -> anyhow::Result<Vec<u8>> {
        let (w, h) = (self.size.width, self.size.height);
        let row = (w * texel).div_ceil(256) * 256;
        let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("picture readback"),
            size: (row * h) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.out,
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
            self.size,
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
}

impl Renderer {
    /// Encode `record` into one render pass over a fresh target, submit, read the picture
    /// back (rows unpadded).
    pub(super) fn draw(
        &self,
        ctx: &GpuContext,
        p: &Prepared,
        v: &View,
        f: Format,
        record: impl FnOnce(&mut wgpu::RenderPass<'_>),
    ) -> anyhow::Result<Vec<u8>> {
        self.draw_passes(ctx, p, v, f, vec![Box::new(record)])
    }

    /// [`Renderer::draw`] with several passes into the one target, in order. The target's
    /// size is the uniform's viewport; a grey target (`R8Unorm`) clears to black, a colour
    /// one to white.
    pub(super) fn draw_passes(
        &self,
        ctx: &GpuContext,
        p: &Prepared,
        v: &View,
        f: Format,
        passes: Vec<PassFn<'_>>,
    ) -> anyhow::Result<Vec<u8>> {
        let (w, h) = (v.viewport.width_px as u32, v.viewport.height_px as u32);
        ctx.queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(v));
        let target = Target::new(&ctx.device, f, w, h);
        let grey = f.texture == wgpu::TextureFormat::R8Unorm;
        let background = if grey {
            wgpu::Color::BLACK
        } else {
            wgpu::Color::WHITE
        };
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        target.record(&mut enc, &p.group, background, passes);
        target.read_back(ctx, enc, if grey { 1 } else { 4 })
    }
}
