//! A batch: several runs that share their stages, time step and backend, run as one unit
//! (`repose sweep --batch K`). On the CPU each run goes through its stages on one solver
//! thread, as many runs at once as there are cores (so no pass of any heap waits on another
//! thread: the per-pass synchronisation a small heap loses half its time to is gone, not
//! shared). A heap that has ended a stage would be frozen, not stepped, until every heap
//! has: on the CPU that wait costs nothing and buys nothing, so none waits, and a heap's
//! state at each stage's end is the one it had there either way. Each run's physics is its
//! own solver's, so it has the same bits as the run alone (a run's bits do not depend on
//! its thread count). Outputs, removal, measurement and result.json stay per run, in its own
//! folder; result.json's `batch` says the run's share.
//!
//! On the GPU a batch would have to be one solver over one domain to pay (its dispatches,
//! not its passes, are the fixed cost); that solver is not built, and a batch is refused
//! there.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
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
    let going: Vec<anyhow::Result<Running>> = runs
        .into_iter()
        .map(|r| Running::start(&r.scene, r.params, &r.opts))
        .collect();
    let stages = going
        .iter()
        .find_map(|r| r.as_ref().ok().map(|r| r.stage_list.len()))
        .unwrap_or(0);
    // Each run through its stages on one solver thread, as many at once as there are
    // cores, the next run taken as a worker frees: on the CPU a heap that has ended a stage
    // costs nothing while it waits, so none waits (a wait would only idle a core), and its
    // state at each stage's end is the one it had there either way.
    let t0 = Instant::now();
    let slots: Vec<Mutex<anyhow::Result<Running>>> = going.into_iter().map(Mutex::new).collect();
    in_workers(n, |i| {
        let mut slot = slots[i].lock().unwrap();
        let Ok(r) = &mut *slot else { return };
        let stepped = one_thread(|| {
            for k in 0..stages {
                if !r.stage(k)? {
                    break;
                }
            }
            Ok(())
        });
        // An output failure (a full disk) ends that run with it.
        if let Err(e) = stepped {
            *slot = Err(e);
        }
    });
    let stepping_s = t0.elapsed().as_secs_f64();
    let batch_wall = wall.elapsed().as_secs_f64();
    let total: f64 = slots
        .iter()
        .filter_map(|r| r.lock().unwrap().as_ref().ok().map(|r| r.particle_steps()))
        .sum();
    // The pictures, measurements and result.json of the runs, as many at once again.
    let results: Vec<Mutex<Option<anyhow::Result<RunResult>>>> =
        (0..n).map(|_| Mutex::new(None)).collect();
    in_workers(n, |i| {
        let taken = std::mem::replace(
            &mut *slots[i].lock().unwrap(),
            Err(anyhow::anyhow!("taken")),
        );
        let res = taken.and_then(|r| {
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
        });
        *results[i].lock().unwrap() = Some(res);
    });
    Ok(results
        .into_iter()
        .map(|r| {
            r.into_inner()
                .unwrap()
                .unwrap_or_else(|| Err(anyhow::anyhow!("a run of the batch was not finished")))
        })
        .collect())
}

/// `f(0..n)` on as many threads as there are cores (at most `n`), each taking the next
/// index as it frees.
fn in_workers(n: usize, f: impl Fn(usize) + Sync) {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let next = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..cores.min(n) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= n {
                    return;
                }
                f(i);
            });
        }
    });
}

/// `f` on a pool of one thread: the run's solver steps without handing work to another.
fn one_thread<R: Send>(f: impl FnOnce() -> anyhow::Result<R> + Send) -> anyhow::Result<R> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()?
        .install(f)
}
