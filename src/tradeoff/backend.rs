//! The `backend` knob: the reference's scene, its runs' overrides unchanged, on the GPU
//! backend, into `DIR/backend/`. Its one variant sits at 1 on the knob's axis, the CPU
//! reference at 0. Without a GPU adapter the tradeoff stops before it runs anything, with
//! the adapter's own message (`gpu::context::INSTALL_HINT`): the knob is never skipped,
//! and no run is left recorded as failed for want of a driver installed later.

use super::{Knob, Plan};
use crate::gpu::GpuContext;
use crate::run::Backend;

/// The backend a sweep of the tradeoff (by its folder name) runs on: the backend knob's on
/// the GPU, every other on the tradeoff's own.
pub fn of(sweep: &str, tradeoff: Backend) -> Backend {
    if sweep == Knob::Backend.name() {
        Backend::Gpu
    } else {
        tradeoff
    }
}

/// Refuse a plan with the backend knob whose reference is not on the CPU (the GPU against
/// itself compares nothing; `auto` would leave it to chance), or where no adapter opens.
pub fn check(plan: &Plan, tradeoff: Backend) -> anyhow::Result<()> {
    if !plan
        .sweeps
        .iter()
        .any(|(name, _)| name == Knob::Backend.name())
    {
        return Ok(());
    }
    anyhow::ensure!(
        tradeoff == Backend::Cpu,
        "--knobs backend sets the GPU against the reference on the CPU: run the tradeoff with \
         --backend cpu (it was given {})",
        format!("{tradeoff:?}").to_lowercase()
    );
    GpuContext::new()
        .map(drop)
        .map_err(|e| anyhow::anyhow!("--knobs backend: {e:#}"))
}
