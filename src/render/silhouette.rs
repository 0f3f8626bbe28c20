//! The silhouette pass (shaders/render/silhouette.wgsl): the binary orthographic silhouette
//! the angle is measured on, in the frame of the exact CPU raster (`measure::frame`) and with
//! its coverage rule; and the silhouette as a picture.

use anyhow::bail;

use super::prepare::Prepared;
use super::renderer::Renderer;
use super::shaders::{module, Module};
use super::target::Format;
use super::view::SilhouetteAxis;
use crate::gpu::context::GpuContext;
use crate::image::Rgba;
use crate::measure::{BinaryImage, Silhouette};

/// One byte a pixel, one sample, no depth: coverage only.
const GREY: Format = Format {
    texture: wgpu::TextureFormat::R8Unorm,
    samples: 1,
    depth: false,
};

impl Renderer {
    /// The binary silhouette at `azimuth_deg` with pixel `pixel_m` (m): the frame of the
    /// exact CPU raster (`measure::frame`) and its coverage rule, from the base's top centre
    /// (a heap) or the drum's lowest inner point (a drum's axial view, at azimuth 0).
    pub fn silhouette(
        &self,
        ctx: &GpuContext,
        p: &Prepared,
        azimuth_deg: f64,
        pixel_m: f64,
    ) -> anyhow::Result<Silhouette> {
        let Some(radius) = p.frame_radius else {
            bail!("the silhouette needs a base disk or a drum");
        };
        // The f32 extents as the shortest decimals that give the same f32 (a radius of
        // 0.002 m, not 0.0020000000949), so the frame is the CPU raster's, whose size steps
        // at whole pixels of these lengths.
        let snap = |x: Option<f32>| -> f64 { x.unwrap_or(0.0).to_string().parse().unwrap_or(0.0) };
        let top = snap(p.stats.top_m);
        let r_max = snap(p.stats.radius_max_m);
        let f = crate::measure::frame(r_max, top, 2.0 * radius, pixel_m)?;
        let max_dim = ctx.limits.max_texture_dimension_2d;
        if f.width > max_dim as usize || f.height > max_dim as usize {
            bail!(
                "a silhouette of {} x {} pixels exceeds this GPU's texture limit ({}); use a larger measure.pixel_mm",
                f.width,
                f.height,
                max_dim
            );
        }
        let mut v = p.view(f.width as u32, f.height as u32);
        let (s, c) = azimuth_deg.to_radians().sin_cos();
        v.sil = SilhouetteAxis {
            cos_az: c as f32,
            sin_az: s as f32,
            per_pixel_m: (1.0 / pixel_m) as f32,
            unused: 0.0,
        };
        v.viewport.centre_col = f.centre_col as f32;
        let pipe = self.silhouette.get_or_init(|| {
            let m = module(ctx, "silhouette", Module::Silhouette);
            self.pipeline(ctx, &m, "sil_vs", "sil_fs", GREY.texture, false, 1)
        });
        let bytes = self.draw(ctx, p, &v, GREY, |pass| {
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

    /// The silhouette as an opaque picture: covered white, empty black, at the silhouette's
    /// own size.
    pub(super) fn silhouette_picture(
        &self,
        ctx: &GpuContext,
        p: &Prepared,
        azimuth_deg: f64,
        pixel_m: f64,
    ) -> anyhow::Result<Rgba> {
        let sil = self.silhouette(ctx, p, azimuth_deg, pixel_m)?;
        let (sw, sh) = (sil.image.width as u32, sil.image.height as u32);
        let data = sil
            .image
            .pixels
            .iter()
            .flat_map(|&b| if b { [255u8; 4] } else { [0, 0, 0, 255] })
            .collect();
        Rgba::from_raw(sw, sh, data)
    }
}
