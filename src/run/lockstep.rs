//! A batch on the GPU: the heaps of K runs in one solver's domain (`gpu::heaps`), stepped
//! together. Each run goes through its stages on a thread of its own, as it would alone,
//! but its solver is a [`HeapDem`]: a view of one heap of the shared solver. Its `advance`
//! waits until no heap of the batch is busy on the host, then the batch takes the fewest
//! steps any heap asked for, every heap that asked stepping and the rest frozen; a heap
//! that has ended a stage waits frozen at [`Lockstep::stage_end`] until every heap has
//! ended it, so its state when the batch moves on is the one it had when it ended the
//! stage, and its clock and result record that time. A heap that stops (a blow-up) is
//! frozen for good and its run fails alone; a device error stops every run. Once every
//! run has ended its stages ([`Lockstep::end_stepping`]) the solver is read-only, and each
//! run's pictures and measurement are drawn from its heap in the shared buffers.

use std::sync::{Arc, Condvar, Mutex, MutexGuard, OnceLock};

use crate::gpu::{GpuContext, GpuSolver, StateBuffers};
use crate::output::Checkpoint;
use crate::scene::SimParams;

use super::Dem;

/// Where a heap's thread is.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// On the host (its log, its checks): the batch does not step.
    Busy,
    /// Waiting in `advance` for this many more steps.
    Wants(u64),
    /// Waiting, frozen, for every heap to end the stage.
    AtStageEnd,
    /// Its run has ended its stages (or stopped): frozen for good.
    Done,
}

struct Shared {
    /// None once stepping has ended (the solver is then `Lockstep::ended`'s).
    solver: Option<GpuSolver>,
    phase: Vec<Phase>,
    /// Why a heap's last `advance` stopped it, until that call takes it.
    stopped: Vec<Option<anyhow::Error>>,
    /// A device error: every run stops with it.
    device: Option<String>,
}

/// The heaps of one GPU solver and where each heap's thread is.
pub struct Lockstep {
    /// The solver's device (a clone: the same device), for each run's renderer.
    ctx: GpuContext,
    shared: Mutex<Shared>,
    /// The solver after the last step: read without a lock, drawn from by the renderer.
    ended: OnceLock<GpuSolver>,
    cv: Condvar,
    backend: String,
}

impl Lockstep {
    pub fn new(solver: GpuSolver) -> Arc<Self> {
        let k = solver.heaps.len();
        Arc::new(Lockstep {
            backend: format!("gpu ({})", solver.ctx.info.name),
            ctx: solver.ctx.clone(),
            ended: OnceLock::new(),
            shared: Mutex::new(Shared {
                solver: Some(solver),
                phase: vec![Phase::Busy; k],
                stopped: (0..k).map(|_| None).collect(),
                device: None,
            }),
            cv: Condvar::new(),
        })
    }

    fn lock(&self) -> MutexGuard<'_, Shared> {
        self.shared.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// `f` of the solver: under the lock while stepping, without one after.
    fn with<R>(&self, f: impl FnOnce(&GpuSolver) -> R) -> R {
        match self.ended.get() {
            Some(s) => f(s),
            None => f(self.lock().solver.as_ref().expect("stepping")),
        }
    }

    /// Every run has ended its stages: the solver becomes read-only (no more steps).
    pub fn end_stepping(&self) {
        if let Some(s) = self.lock().solver.take() {
            let _ = self.ended.set(s);
        }
    }

    /// Heap `h`'s view, a solver for its run.
    pub fn heap(self: &Arc<Self>, h: usize) -> HeapDem {
        let params = self.with(|s| s.heaps[h].params.clone());
        HeapDem {
            h,
            params,
            batch: self.clone(),
        }
    }

    /// Heap `h` has ended a stage: wait, frozen, until every heap has.
    pub fn stage_end(&self, h: usize) {
        let mut g = self.lock();
        g.phase[h] = Phase::AtStageEnd;
        drop(self.wait_until(g, h, |p| p == Phase::Busy));
    }

    /// Heap `h`'s run has ended (or could not start): frozen for good.
    pub fn done(&self, h: usize) {
        let mut g = self.lock();
        g.phase[h] = Phase::Done;
        if let Some(s) = g.solver.as_mut() {
            s.set_frozen(h, true);
        }
        Self::progress(&mut g);
        self.cv.notify_all();
    }

    /// Step heap `h` (and whichever heaps ask too) `steps` steps.
    fn advance(&self, h: usize, steps: u64) -> anyhow::Result<()> {
        let mut g = self.lock();
        if let Some(e) = &g.device {
            anyhow::bail!("{e}");
        }
        anyhow::ensure!(g.solver.is_some(), "the batch has ended its steps");
        g.phase[h] = Phase::Wants(steps);
        let mut g = self.wait_until(g, h, |p| p == Phase::Busy);
        if let Some(e) = g.stopped[h].take() {
            return Err(e);
        }
        if let Some(e) = &g.device {
            anyhow::bail!("{e}");
        }
        Ok(())
    }

    /// Make what progress the phases allow, waking the others, until heap `h`'s phase
    /// passes `until`.
    fn wait_until<'a>(
        &'a self,
        mut g: MutexGuard<'a, Shared>,
        h: usize,
        until: impl Fn(Phase) -> bool,
    ) -> MutexGuard<'a, Shared> {
        loop {
            if Self::progress(&mut g) {
                self.cv.notify_all();
            }
            if until(g.phase[h]) {
                return g;
            }
            g = self.cv.wait(g).unwrap_or_else(|e| e.into_inner());
        }
    }

    /// One move of the batch, if its phases allow one: every heap at a stage's end (or
    /// done) goes on to the next stage; or, no heap busy, the heaps that want steps take
    /// the fewest any wants. Whether anything moved.
    fn progress(g: &mut Shared) -> bool {
        let waiting = |p: &Phase| matches!(p, Phase::AtStageEnd | Phase::Done);
        if g.phase.contains(&Phase::AtStageEnd) && g.phase.iter().all(waiting) {
            for p in g.phase.iter_mut().filter(|p| **p == Phase::AtStageEnd) {
                *p = Phase::Busy;
            }
            return true;
        }
        if g.phase.contains(&Phase::Busy) {
            return false;
        }
        let wanted = |p: &Phase| match p {
            Phase::Wants(n) => Some(*n),
            _ => None,
        };
        let (Some(m), Some(solver)) = (g.phase.iter().filter_map(wanted).min(), g.solver.as_mut())
        else {
            return false;
        };
        for (h, p) in g.phase.iter().enumerate() {
            solver.set_frozen(h, wanted(p).is_none());
        }
        match solver.advance_heaps(m) {
            Ok(stopped) => {
                for (h, e) in stopped {
                    g.stopped[h] = Some(e);
                    g.phase[h] = Phase::Busy;
                }
            }
            Err(e) => g.device = Some(format!("{e:#}")),
        }
        let device = g.device.is_some();
        for p in g.phase.iter_mut() {
            if let Phase::Wants(n) = *p {
                *p = if n <= m || device {
                    Phase::Busy
                } else {
                    Phase::Wants(n - m)
                };
            }
        }
        true
    }
}

/// One heap of a batch's GPU solver, as the solver of its run.
pub struct HeapDem {
    h: usize,
    params: SimParams,
    batch: Arc<Lockstep>,
}

impl HeapDem {
    fn with<R>(&self, f: impl FnOnce(&GpuSolver, usize) -> R) -> R {
        self.batch.with(|s| f(s, self.h))
    }

    /// `f` of the solver while stepping (stage changes).
    fn stepping(&self, f: impl FnOnce(&mut GpuSolver, usize)) {
        if let Some(s) = self.batch.lock().solver.as_mut() {
            f(s, self.h)
        }
    }
}

impl Dem for HeapDem {
    fn params(&self) -> &SimParams {
        &self.params
    }
    fn backend(&self) -> String {
        self.batch.backend.clone()
    }
    fn advance(&mut self, steps: u64) -> anyhow::Result<()> {
        self.batch.advance(self.h, steps)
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
    fn release_cylinder(&mut self) {
        self.stepping(|s, h| s.release_cylinder(h))
    }
    /// Heat is the batch's switch: every heap is at the same stage when it changes.
    fn set_heat(&mut self, on: bool) {
        self.params.heat = on;
        self.stepping(|s, _| s.set_heat(on))
    }
    fn checkpoint(&self, stage: &str) -> anyhow::Result<Checkpoint> {
        self.with(|s, h| s.heap_checkpoint(h, stage))
    }
    fn spheres(&self) -> anyhow::Result<Vec<[f64; 4]>> {
        self.with(|s, h| s.spheres(h))
    }
    fn mean_temperature_k(&self) -> anyhow::Result<f64> {
        let c = self.checkpoint("temperature")?;
        Ok(c.particles.iter().map(|q| q.temp).sum::<f64>() / c.particles.len().max(1) as f64)
    }
    fn mean_particle_mass(&self) -> f64 {
        self.with(|s, h| s.mean_particle_mass(h))
    }
    /// Once the batch has ended its steps, the renderer draws this heap from the shared
    /// buffers (before, a picture is drawn from the heap's checkpoint).
    fn render_state(&self) -> Option<(&GpuContext, StateBuffers<'_>)> {
        let s = self.batch.ended.get()?;
        Some((&s.ctx, s.heap_render_source(self.h)))
    }
    fn gpu_context(&self) -> Option<&GpuContext> {
        Some(&self.batch.ctx)
    }
}
