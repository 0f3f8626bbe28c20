//! A batch: several runs taken through their stages together (`repose sweep --batch K`).
//! Each stage is stepped by every run still going at once, each run's solver on a thread of
//! its own with one solver thread (so no pass of any heap waits on another thread: the
//! per-pass synchronisation a small heap loses half its time to is gone, not shared); a run
//! that ends the stage first waits, not stepped, until every run has, so its state when the
//! batch moves on is the one it had when its stage ended, as for the run alone. Each run's
//! physics is its own solver's, so it has the same bits as the run alone (a run's bits do
//! not depend on its thread count). Outputs, removal, measurement and result.json stay per
//! run, in its own folder; result.json's `batch` says the run's share.
//!
//! On the GPU a batch would have to be one solver over one domain to pay (its dispatches,
//! not its passes, are the fixed cost); that solver is not built, and a batch is refused
//! there.

use std::time::Instant;

use anyhow::bail;

use super::{Backend, BatchShare, RunOptions, RunResult, Running};
use crate::scene::{Scene, SimParams};

/// One run of a batch.
pub struct BatchRun {
    pub scene: Scene,
    pub params: SimParams,
    pub opts: RunOptions,
}

/// What runs of one batch must share: the stage list (kinds, names, limits), the time step
/// and the backend. Runs whose keys differ go to different batches.
pub fn batch_key(p: &SimParams, backend: Backend) -> String {
    format!(
        "{:?}|dt={:e}|{}",
        p.stages,
        p.dt_s,
        match backend {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
            Backend::Auto => "auto",
        }
    )
}

/// Run `runs` as one batch; each run's result, or why it failed, in order. The outer error:
/// the batch could not be run at all (mixed keys, a backend that cannot batch).
pub fn run_batch(runs: Vec<BatchRun>) -> anyhow::Result<Vec<anyhow::Result<RunResult>>> {
    let Some(first) = runs.first() else {
        return Ok(Vec::new());
    };
    let key = batch_key(&first.params, first.opts.backend);
    if let Some(r) = runs
        .iter()
        .find(|r| batch_key(&r.params, r.opts.backend) != key)
    {
        bail!(
            "{} cannot share a batch with {}: their stages, time step or backend differ",
            r.params.name,
            first.params.name
        );
    }
    if first.opts.backend != Backend::Cpu {
        bail!("a batch runs on the CPU backend only (the GPU's one-domain batch is not built yet)");
    }
    let wall = Instant::now();
    let n = runs.len();
    let mut going: Vec<anyhow::Result<Running>> = runs
        .into_iter()
        .map(|r| Running::start(&r.scene, r.params, &r.opts))
        .collect();
    let stages = going
        .iter()
        .find_map(|r| r.as_ref().ok().map(|r| r.stage_list.len()))
        .unwrap_or(0);
    let mut stepping_s = 0.0;
    for k in 0..stages {
        let t0 = Instant::now();
        let failed: Vec<(usize, anyhow::Error)> = std::thread::scope(|scope| {
            let handles: Vec<_> = going
                .iter_mut()
                .enumerate()
                .filter_map(|(i, slot)| slot.as_mut().ok().map(|r| (i, r)))
                .filter(|(_, r)| !r.stopped())
                .map(|(i, r)| (i, scope.spawn(move || one_thread(|| r.stage(k)))))
                .collect();
            handles
                .into_iter()
                .filter_map(|(i, h)| match h.join() {
                    Ok(Ok(_)) => None,
                    Ok(Err(e)) => Some((i, e)),
                    Err(_) => Some((i, anyhow::anyhow!("stage {k} panicked"))),
                })
                .collect()
        });
        stepping_s += t0.elapsed().as_secs_f64();
        // An output failure (a full disk) ends that run with it.
        for (i, e) in failed {
            going[i] = Err(e);
        }
    }
    let total: f64 = going
        .iter()
        .filter_map(|r| r.as_ref().ok().map(|r| r.particle_steps()))
        .sum();
    let batch_wall = wall.elapsed().as_secs_f64();
    Ok(going
        .into_iter()
        .map(|r| {
            let r = r?;
            let share = if total > 0.0 {
                r.particle_steps() / total
            } else {
                1.0 / n as f64
            };
            r.finish(Some(BatchShare {
                runs: n,
                share,
                batch_wall_s: batch_wall,
                particle_steps_per_s: if stepping_s > 0.0 {
                    total / stepping_s
                } else {
                    0.0
                },
            }))
        })
        .collect())
}

/// `f` on a pool of one thread: the run's solver steps without handing work to another.
fn one_thread<R: Send>(f: impl FnOnce() -> anyhow::Result<R> + Send) -> anyhow::Result<R> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()?
        .install(f)
}
