//! The GPU run's solver: one heap of a GPU solver, the one way a run steps on the GPU. A run
//! alone is a batch of one that owns its solver ([`GpuHeap::alone`]), stepped when it asks
//! and drawn from its own buffers at any time; a batch's run shares the solver with the
//! batch's other runs through a [`Lockstep`] ([`GpuHeap::of_batch`]).

use std::sync::Arc;

use crate::gpu::{GpuContext, GpuSolver, StateBuffers};
use crate::output::Checkpoint;
use crate::scene::SimParams;

use super::lockstep::Lockstep;
use super::Dem;

/// Who holds the solver.
enum Holder {
    /// A run alone: the solver is its own, heap 0 its heap.
    Alone(Box<GpuSolver>),
    /// A batch's run: heap `h` of the batch's shared solver.
    Batch(Arc<Lockstep>),
}

/// One heap of a GPU solver, as the solver of its run.
pub struct GpuHeap {
    h: usize,
    params: SimParams,
    backend: String,
    holder: Holder,
}

impl GpuHeap {
    /// A run alone on its own solver (of one heap).
    pub fn alone(solver: GpuSolver) -> GpuHeap {
        GpuHeap {
            h: 0,
            params: solver.heaps[0].params.clone(),
            backend: format!("gpu ({})", solver.ctx.info.name),
            holder: Holder::Alone(Box::new(solver)),
        }
    }

    /// Heap `h` of a batch.
    pub(super) fn of_batch(batch: Arc<Lockstep>, h: usize) -> GpuHeap {
        GpuHeap {
            h,
            params: batch.with(|s| s.heaps[h].params.clone()),
            backend: batch.backend.clone(),
            holder: Holder::Batch(batch),
        }
    }

    fn with<R>(&self, f: impl FnOnce(&GpuSolver, usize) -> R) -> R {
        match &self.holder {
            Holder::Alone(s) => f(s, self.h),
            Holder::Batch(b) => b.with(|s| f(s, self.h)),
        }
    }

    /// `f` of the solver while it steps (stage changes; a batch's ended solver is left).
    fn stepping(&mut self, f: impl FnOnce(&mut GpuSolver, usize)) {
        match &mut self.holder {
            Holder::Alone(s) => f(s, self.h),
            Holder::Batch(b) => {
                if let Some(s) = b.lock().solver.as_mut() {
                    f(s, self.h)
                }
            }
        }
    }
}

impl Dem for GpuHeap {
    fn params(&self) -> &SimParams {
        &self.params
    }
    fn backend(&self) -> String {
        self.backend.clone()
    }
    fn advance(&mut self, steps: u64) -> anyhow::Result<()> {
        match &mut self.holder {
            Holder::Alone(s) => s.advance(steps),
            Holder::Batch(b) => b.advance(self.h, steps),
        }
    }
    fn time_s(&self) -> f64 {
        self.with(|s, h| s.heaps[h].time_s)
    }
    fn steps(&self) -> u64 {
        self.with(|s, h| s.heaps[h].steps)
    }
    fn particle_count(&self) -> usize {
        self.with(|s, h| s.active_count(h))
    }
    fn removed(&self) -> usize {
        self.with(|s, h| s.removed(h))
    }
    fn kinetic_energy(&self) -> f64 {
        self.with(|s, h| s.kinetic_energy(h))
    }
    fn translational_kinetic_energy(&self) -> f64 {
        self.with(|s, h| s.translational_kinetic_energy(h))
    }
    fn max_overlap_ratio(&self) -> f64 {
        self.with(|s, h| s.max_overlap_ratio(h))
    }
    fn peak_overlap_ratio(&self) -> f64 {
        self.with(|s, h| s.heaps[h].peak_overlap_ratio)
    }
    fn hertz_time_s(&self, v: f64) -> f64 {
        self.with(|s, h| s.hertz_time_s(h, v))
    }
    fn release(&mut self) {
        self.stepping(|s, h| s.release(h))
    }
    /// Heat is the solver's switch: in a batch every heap is at the same stage when it
    /// changes.
    fn set_heat(&mut self, on: bool) {
        self.params.heat = on;
        self.stepping(|s, _| s.set_heat(on))
    }
    fn checkpoint(&self, stage: &str) -> anyhow::Result<Checkpoint> {
        self.with(|s, h| s.checkpoint(h, stage))
    }
    fn spheres(&self) -> anyhow::Result<Vec<[f64; 4]>> {
        self.with(|s, h| s.spheres(h))
    }
    fn mean_particle_mass(&self) -> f64 {
        self.with(|s, h| s.mean_particle_mass(h))
    }
    /// A run alone is drawn from its solver's buffers at any time; a batch's heap once the
    /// batch has ended its steps (before, a picture is drawn from the heap's checkpoint).
    fn render_state(&self) -> Option<(&GpuContext, StateBuffers<'_>)> {
        let s = match &self.holder {
            Holder::Alone(s) => s,
            Holder::Batch(b) => b.ended.get()?,
        };
        Some((&s.ctx, s.render_source(self.h)))
    }
    fn gpu_context(&self) -> Option<&GpuContext> {
        Some(match &self.holder {
            Holder::Alone(s) => &s.ctx,
            Holder::Batch(b) => &b.ctx,
        })
    }
}
