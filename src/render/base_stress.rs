//! The base-stress pass (shaders/render/base_stress.wgsl): the `base_stress` view, a top view
//! of the base disk with each base contact a disk coloured by its normal stress.

use anyhow::bail;

use super::area::Area;
use super::prepare::Prepared;
use super::renderer::{Renderer, COLOUR, MSAA};
use super::shaders::{module, Module};
use super::target::Format;
use super::view::View;
use crate::gpu::context::GpuContext;

/// Multisampled sRGB colour without depth: the disk is drawn first, the contacts over it.
const TOP_VIEW: Format = Format {
    texture: COLOUR,
    samples: MSAA,
    depth: false,
};

impl Renderer {
    /// The top view of the base into the layout's area: the base disk and a margin of a
    /// particle diameter. Returns the picture's bytes and its scale (m per px).
    pub(super) fn base_stress_picture(
        &self,
        ctx: &GpuContext,
        p: &Prepared,
        v: &mut View,
        area: &Area,
    ) -> anyhow::Result<(Vec<u8>, f64)> {
        let Some((_, radius)) = p.base else {
            bail!("the base_stress view needs a base disk");
        };
        let extent = 2.0 * (radius + 2.0 * p.stats.radius_max_m.unwrap_or(0.0) as f64);
        let m_per_px = extent / (area.size.0.min(area.size.1) as f64 * 0.95);
        v.viewport.m_per_px = m_per_px as f32;
        let pipe = self.stress.get_or_init(|| {
            let m = module(ctx, "base_stress", Module::BaseStress);
            self.pipeline(ctx, &m, "stress_vs", "stress_fs", COLOUR, false, MSAA)
        });
        let n = p.src.n;
        // Instance 0 is the disk, particle i is instance i + 1 (dropped when off the base).
        let bytes = self.draw(ctx, p, v, TOP_VIEW, |pass| {
            pass.set_pipeline(pipe);
            pass.draw(0..6, 0..n + 1);
        })?;
        Ok((bytes, m_per_px))
    }
}
