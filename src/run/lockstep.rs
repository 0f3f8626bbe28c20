//! A batch on the GPU: the heaps of K runs in one solver's domain (`gpu::heaps`), stepped
//! together. Each run goes through its stages on a thread of its own, as it would alone,
//! but its solver is a [`GpuHeap`]: a view of one heap of the shared solver. Its `advance`
//! waits until no heap of the batch is busy on the host, then the batch takes the fewest
//! steps any heap asked for, every heap that asked stepping and the rest frozen; a heap
//! that has ended a stage waits frozen at [`Lockstep::stage_end`] until every heap has
//! ended it, so its state when the batch moves on is the one it had when it ended the
//! stage, and its clock and result record that time. A heap that stops (a blow-up) is
//! frozen for good and its run fails alone; a device error stops every run. Once every
//! run has ended its stages ([`Lockstep::end_stepping`]) the solver is read-only, and each
//! run's pictures and measurement are drawn from its heap in the shared buffers.

use std::sync::{Arc, Condvar, Mutex, MutexGuard, OnceLock};

use crate::gpu::{GpuContext, GpuSolver};

use super::gpu_heap::GpuHeap;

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

pub(super) struct Shared {
    /// None once stepping has ended (the solver is then `Lockstep::ended`'s).
    pub(super) solver: Option<GpuSolver>,
    phase: Vec<Phase>,
    /// Why a heap's last `advance` stopped it, until that call takes it.
    stopped: Vec<Option<anyhow::Error>>,
    /// A device error: every run stops with it.
    device: Option<String>,
}

/// The heaps of one GPU solver and where each heap's thread is.
pub struct Lockstep {
    /// The solver's device (a clone: the same device), for each run's renderer.
    pub(super) ctx: GpuContext,
    shared: Mutex<Shared>,
    /// The solver after the last step: read without a lock, drawn from by the renderer.
    pub(super) ended: OnceLock<GpuSolver>,
    cv: Condvar,
    pub(super) backend: String,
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

    pub(super) fn lock(&self) -> MutexGuard<'_, Shared> {
        self.shared.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// `f` of the solver: under the lock while stepping, without one after.
    pub(super) fn with<R>(&self, f: impl FnOnce(&GpuSolver) -> R) -> R {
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
    pub fn heap(self: &Arc<Self>, h: usize) -> GpuHeap {
        GpuHeap::of_batch(self.clone(), h)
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
    pub(super) fn advance(&self, h: usize, steps: u64) -> anyhow::Result<()> {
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
