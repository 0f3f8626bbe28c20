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
//! On the GPU a batch is one solver over one domain (its dispatches, not its passes, are
//! the fixed cost): the runs' heaps side by side (`gpu::heaps`), stepped in lockstep, a heap
//! that ends a stage frozen until every heap has (`lockstep.rs`). Each heap keeps its own
//! frame, walls, materials, fill and clock; it shares the domain's position unit and grid,
//! so its bits differ from the run alone's on the GPU (the guarantee there: the same
//! seed-mean angle within the seed noise, tests/batch_gpu.rs).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::bail;

use super::lockstep::Lockstep;
use super::{Backend, BatchShare, RunOptions, RunResult, Running};
use crate::gpu::{GpuContext, GpuSolver};
use crate::physics::Solver;
use crate::scene::{Scene, SimParams};

/// One run of a batch.
pub struct BatchRun {
    pub scene: Scene,
    pub params: SimParams,
    pub opts: RunOptions,
}

/// What runs of one batch must share: the stage list (kinds, names, limits) and heat's
/// stages, what one GPU domain's heaps share (`gpu::heaps::shared_key`: the time step,
/// gravity, physics switches, removal height, walls and materials), and the backend. Runs
/// whose keys differ go to different batches.
pub fn batch_key(p: &SimParams, backend: Backend) -> String {
    format!(
        "{:?}|{:?}|{}|{}",
        p.stages,
        p.heat_stages,
        crate::gpu::heaps::shared_key(p),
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
            "{} cannot share a batch with {}: their stages, time step, physics switches, \
             walls or backend differ",
            r.params.name,
            first.params.name
        );
    }
    let wall = Instant::now();
    let n = runs.len();
    let gpu = match first.opts.backend {
        Backend::Cpu => None,
        Backend::Gpu => Some(GpuContext::new()?),
        Backend::Auto => GpuContext::new().ok(),
    };
    let t0 = Instant::now();
    let slots: Vec<Mutex<anyhow::Result<Running>>> = match gpu {
        Some(ctx) => on_gpu(ctx, runs),
        None => on_cpu(runs),
    }
    .into_iter()
    .map(Mutex::new)
    .collect();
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

/// The runs through their stages on the CPU: each on one solver thread, as many at once as
/// there are cores, the next run taken as a worker frees. A heap that has ended a stage
/// costs nothing while it waits, so none waits (a wait would only idle a core), and its
/// state at each stage's end is the one it had there either way.
fn on_cpu(runs: Vec<BatchRun>) -> Vec<anyhow::Result<Running>> {
    let n = runs.len();
    let slots: Vec<Mutex<anyhow::Result<Running>>> = runs
        .into_iter()
        .map(|r| Mutex::new(Running::start(&r.scene, r.params, &r.opts)))
        .collect();
    in_workers(n, |i| {
        let mut slot = slots[i].lock().unwrap();
        let Ok(r) = &mut *slot else { return };
        let stepped = one_thread(|| {
            for k in 0..r.stage_list.len() {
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
    slots.into_iter().map(|m| m.into_inner().unwrap()).collect()
}

/// The runs through their stages on the GPU: their fills made on the CPU, put side by side
/// in one solver's domain, each run on a thread of its own stepping its heap in lockstep
/// with the rest ([`Lockstep`]): a heap that ends a stage waits frozen for the others.
fn on_gpu(ctx: GpuContext, runs: Vec<BatchRun>) -> Vec<anyhow::Result<Running>> {
    use rayon::prelude::*;
    // The fills at once (each its own seed's: the same whatever the order).
    let fills: Vec<anyhow::Result<Solver>> = runs
        .par_iter()
        .map(|r| Solver::new(r.params.clone()).map_err(|e| anyhow::anyhow!("fill: {e}")))
        .collect();
    let made: Vec<&Solver> = fills.iter().filter_map(|f| f.as_ref().ok()).collect();
    let batch = match GpuSolver::from_states(ctx, &made) {
        Ok(s) => Lockstep::new(s),
        Err(e) => {
            let why = format!("{e:#}");
            return runs.iter().map(|_| Err(anyhow::anyhow!("{why}"))).collect();
        }
    };
    // Heap h is the h-th run whose fill was made (its CPU state, now on the GPU, dropped).
    let mut next = 0;
    let (heap_of, going): (Vec<Option<usize>>, Vec<Mutex<anyhow::Result<Running>>>) = runs
        .iter()
        .zip(fills)
        .map(|(r, fill)| match fill {
            Err(e) => (None, Mutex::new(Err(e))),
            Ok(_) => {
                let h = next;
                next += 1;
                let started = Running::start_with(&r.scene, r.params.clone(), &r.opts, |_| {
                    Ok(Box::new(batch.heap(h)) as Box<dyn super::Dem>)
                });
                if started.is_err() {
                    batch.done(h);
                }
                (Some(h), Mutex::new(started))
            }
        })
        .unzip();
    std::thread::scope(|scope| {
        for (slot, heap) in going.iter().zip(&heap_of) {
            let (Some(h), batch) = (*heap, &batch) else {
                continue;
            };
            scope.spawn(move || {
                // Whatever happens to this run, the batch does not wait for it again.
                let _done = Done(batch, h);
                let mut slot = slot.lock().unwrap();
                let Ok(r) = &mut *slot else { return };
                for k in 0..r.stage_list.len() {
                    match r.stage(k) {
                        Ok(true) => batch.stage_end(h),
                        Ok(false) => break,
                        Err(e) => {
                            *slot = Err(e);
                            break;
                        }
                    }
                }
            });
        }
    });
    // The pictures and measurements draw each heap from the solver's buffers.
    batch.end_stepping();
    going.into_iter().map(|m| m.into_inner().unwrap()).collect()
}

/// Marks a heap's run ended when dropped (its thread's end, a panic included).
struct Done<'a>(&'a Lockstep, usize);

impl Drop for Done<'_> {
    fn drop(&mut self) {
        self.0.done(self.1);
    }
}

/// `f(0..n)` on as many threads as there are cores (at most `n`), each taking the next
/// index as it frees.
pub(crate) fn in_workers(n: usize, f: impl Fn(usize) + Sync) {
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
pub(crate) fn one_thread<R: Send>(
    f: impl FnOnce() -> anyhow::Result<R> + Send,
) -> anyhow::Result<R> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()?
        .install(f)
}
