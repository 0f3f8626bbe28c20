//! The force-chain pass (shaders/render/force_chains.wgsl): each particle-particle contact
//! as a segment between the centres, its width and colour by the normal force, drawn over
//! the faded spheres of the `force_chains` view.

use super::renderer::{Renderer, COLOUR, MSAA};
use super::shaders::{module, Module};
use super::target::PassFn;
use super::view::{Stats, Style};
use crate::gpu::context::GpuContext;
use crate::gpu::layout::K_SLOTS;

/// The fade of the spheres under the chains (towards white).
pub(super) const SPHERE_FADE: f32 = 0.8;

/// Chain widths from 6% to 40% of the largest particle's diameter at `m_per_px`, at least
/// 1 and 2 px.
pub(super) fn set_widths(style: &mut Style, st: &Stats, m_per_px: f64) {
    let d_px = 2.0 * st.radius_max_m.unwrap_or(0.0) as f64 / m_per_px;
    style.chain_lo_px = (0.06 * d_px).max(1.0) as f32;
    style.chain_hi_px = (0.4 * d_px).max(2.0) as f32;
}

impl Renderer {
    /// The chains of `n` particles: a quad for each of their contact slots (the empty ones
    /// are dropped by the vertex shader).
    pub(super) fn chain_pass(&self, ctx: &GpuContext, n: u32) -> PassFn<'_> {
        let chains = self.chains.get_or_init(|| {
            let m = module(ctx, "force_chains", Module::ForceChains);
            self.pipeline(ctx, &m, "chain_vs", "chain_fs", COLOUR, true, MSAA)
        });
        Box::new(move |pass: &mut wgpu::RenderPass<'_>| {
            pass.set_pipeline(chains);
            pass.draw(0..6, 0..n * K_SLOTS);
        })
    }
}
