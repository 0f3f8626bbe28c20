//! `repose sweep`: a base scene, one or two scene fields over lists of values, each
//! combination repeated over fill seeds. Runs go in parallel on the cores, each into its
//! own folder `runs/<key>/`; a run is done when its result.json is there (written last and
//! whole), so a killed sweep resumes where it stopped with nothing redone or lost.
//! `--shard K/N` runs every N-th run (for a scheduler's array job); `repose merge` joins the
//! shards' folders. `results.csv` and `results.json` hold every run's swept values, seed and
//! result.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use anyhow::{bail, ensure, Context as _};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;

mod batch;
mod lock;
mod plan;
mod results;

pub use plan::{
    parse_shard, run_key, shard, short_names, toml_number, Parameter, Plan, RunSpec, StudyTrend,
    Sweep, Tied, Trend, MAX_SEEDS,
};
pub use results::{collect, merge, write_results, MergeSummary};

use crate::output;
use crate::physics::limits::{StepConcern, ROLLING_ACCURATE};
use crate::run::{self, Backend};
use crate::scene;
use lock::RunLock;

/// How to run a sweep.
pub struct SweepOptions {
    pub out_dir: PathBuf,
    pub backend: Backend,
    /// Runs at once.
    pub jobs: usize,
    /// Threads of each run's solver.
    pub threads_per_job: usize,
    pub shard: Option<(usize, usize)>,
    pub progress: bool,
    /// Run again the runs that failed before (a failure is otherwise kept as a result).
    pub retry_failed: bool,
    /// Start runs whose estimated cost passes the limits (`physics::cost`).
    pub no_cost_limit: bool,
    /// Runs per batch (`run::batch`; 1: each run alone).
    pub batch: usize,
}

/// What a sweep did.
#[derive(Clone, Debug, Serialize)]
pub struct SweepSummary {
    pub runs_total: usize,
    pub runs_in_shard: usize,
    pub already_done: usize,
    /// Runs this process ran itself (a failed one counts; one held by or finished by
    /// another process does not).
    pub ran: usize,
    pub failed: usize,
    /// Runs left to another live process that holds their lock (`runs/<key>/running.lock`).
    pub held: Vec<String>,
}

/// A run is done when this file is in its folder (written last and whole).
pub const RESULT: &str = "result.json";
/// A failed run keeps its reason here.
pub const FAILED: &str = "failed.txt";
const LOCK: &str = "running.lock";

/// How one run of this process went.
enum Outcome {
    /// Finished: its angle (None when not measured).
    Done(Option<f64>),
    /// Finished by another process between this one's plan and its lock.
    DoneElsewhere,
    /// Another process holds the run's lock (the holder, as `host pid N`).
    Held(String),
}

/// Run (or resume) a sweep into `opts.out_dir`.
pub fn run_sweep(s: &Sweep, opts: &SweepOptions) -> anyhow::Result<SweepSummary> {
    let out = &opts.out_dir;
    std::fs::create_dir_all(out.join("runs"))
        .with_context(|| format!("cannot create {}", out.display()))?;
    // A killed sweep's half-written sweep.json or results (each run's own go at its start).
    output::remove_stale_temporaries(out)
        .with_context(|| format!("cannot read {}", out.display()))?;
    let all = s.expand();
    // The sweep as run: a resumed or merged sweep must be the same sweep.
    let plan = Plan {
        sweep: s.clone(),
        runs: all.clone(),
    };
    let plan = check_plan(out, plan)?;
    output::write_json(&out.join("sweep.json"), &plan)?;
    check_runs(&s.scene, &all, opts)?;
    let mine = shard(&all, opts.shard);
    let done = run_runs(&s.scene, &mine, opts)?;
    write_results(out)?;
    Ok(SweepSummary {
        runs_total: all.len(),
        runs_in_shard: mine.len(),
        already_done: done.already_done,
        ran: done.ran,
        failed: done.failed,
        held: done.held,
    })
}

/// What [`run_runs`] did.
#[derive(Clone, Debug, Default)]
pub struct RunsDone {
    /// Runs with a result (or, unless retried, a failure) before this call.
    pub already_done: usize,
    /// Runs this process ran itself (a failed one counts).
    pub ran: usize,
    pub failed: usize,
    /// Runs left to another live process (`key (host pid N)`).
    pub held: Vec<String>,
}

/// Run (or resume) `runs` of the scene at `scene`, each into `opts.out_dir/runs/<key>/`,
/// `opts.jobs` at once: the runs with a result are skipped, each run goes under its lock,
/// a failed run is kept as `failed.txt`, an output failure stops them all. Used by a sweep
/// and by `repose calibrate`, whose runs are its probes.
pub fn run_runs(scene: &Path, runs: &[RunSpec], opts: &SweepOptions) -> anyhow::Result<RunsDone> {
    let out = &opts.out_dir;
    std::fs::create_dir_all(out.join("runs"))
        .with_context(|| format!("cannot create {}", out.display()))?;
    let done = |r: &RunSpec| {
        let d = out.join("runs").join(&r.key);
        d.join(RESULT).exists() || (!opts.retry_failed && d.join(FAILED).exists())
    };
    let todo: Vec<RunSpec> = runs.iter().filter(|r| !done(r)).cloned().collect();
    let already = runs.len() - todo.len();
    // What the workers take one at a time: a run, or a batch of up to `opts.batch`.
    let items: Vec<Vec<RunSpec>> = if opts.batch > 1 {
        batch::group(scene, &todo, opts.batch, opts.backend)
    } else {
        todo.iter().map(|r| vec![r.clone()]).collect()
    };
    let pb = if opts.progress {
        ProgressBar::with_draw_target(
            Some(todo.len() as u64),
            ProgressDrawTarget::stderr_with_hz(2),
        )
    } else {
        ProgressBar::hidden()
    };
    pb.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} runs | {elapsed_precise} elapsed, ~{eta_precise} left | {msg}",
        )
        .unwrap(),
    );
    if already > 0 {
        pb.println(format!(
            "{already} runs already done; {} to run",
            todo.len()
        ));
    }
    let next = AtomicUsize::new(0);
    let failed = AtomicUsize::new(0);
    // Runs this process ran itself (not left to, or finished by, another).
    let ran = AtomicUsize::new(0);
    let held: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let first_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let jobs = opts.jobs.clamp(1, items.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                let pool = match rayon::ThreadPoolBuilder::new()
                    .num_threads(opts.threads_per_job.max(1))
                    .build()
                {
                    Ok(p) => p,
                    Err(e) => {
                        first_error.lock().unwrap().get_or_insert(e.into());
                        return;
                    }
                };
                loop {
                    if first_error.lock().unwrap().is_some() || run::stopping_all() {
                        return;
                    }
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(item) = items.get(i) else { return };
                    let outcomes = if opts.batch > 1 {
                        batch::one_batch(scene, item, out, opts.backend)
                    } else {
                        vec![pool.install(|| one_run(scene, &item[0], out, opts.backend))]
                    };
                    for (r, res) in item.iter().zip(outcomes) {
                        match res {
                            Ok(Ok(Outcome::Done(angle))) => {
                                ran.fetch_add(1, Ordering::SeqCst);
                                pb.set_message(format!(
                                    "{}: {}",
                                    r.key,
                                    angle.map_or("no angle".into(), |a| format!("{a:.2} deg"))
                                ))
                            }
                            Ok(Ok(Outcome::DoneElsewhere)) => {}
                            Ok(Ok(Outcome::Held(by))) => {
                                pb.println(format!(
                                    "run {} is being run by {by}: left to it",
                                    r.key
                                ));
                                held.lock().unwrap().push(format!("{} ({by})", r.key));
                            }
                            Ok(Err(e)) => {
                                ran.fetch_add(1, Ordering::SeqCst);
                                failed.fetch_add(1, Ordering::SeqCst);
                                pb.println(format!("run {} failed: {e:#}", r.key));
                            }
                            // Output errors (disk full, permissions) stop the sweep.
                            Err(e) => {
                                first_error.lock().unwrap().get_or_insert(e);
                                return;
                            }
                        }
                        pb.inc(1);
                    }
                }
            });
        }
    });
    pb.finish_and_clear();
    if let Some(e) = first_error.into_inner().unwrap() {
        return Err(e);
    }
    Ok(RunsDone {
        already_done: already,
        ran: ran.into_inner(),
        failed: failed.into_inner(),
        held: held.into_inner().unwrap(),
    })
}

/// Check every run's scene before starting any (a typo in a value fails at once), and its
/// cost: one run past the limits is refused before any starts.
/// Runs past the contact's Verlet limit, and runs inside it whose step is past
/// `ROLLING_ACCURATE` of the rolling spring's (`Margins::concern`), are warned of, a line each.
pub fn check_runs(scene: &Path, all: &[RunSpec], opts: &SweepOptions) -> anyhow::Result<()> {
    let mut past: Vec<(f64, &str, &'static str)> = Vec::new();
    let mut biased: Vec<(f64, &str)> = Vec::new();
    for r in all {
        let (_, p) = scene::load(scene, &r.sets).with_context(|| format!("run {}", r.key))?;
        let cost = crate::physics::cost::Cost::of(&p, opts.threads_per_job);
        if let Some(why) = cost.refusal().filter(|_| !opts.no_cost_limit) {
            bail!("run {}: {why}", r.key);
        }
        match crate::physics::limits::Margins::of(&p).and_then(|m| m.concern()) {
            Some(StepConcern::PastLimit { fraction, mode, .. }) => {
                past.push((fraction, &r.key, mode))
            }
            Some(StepConcern::RollingBiased { fraction, .. }) => biased.push((fraction, &r.key)),
            None => {}
        }
    }
    if let Some((f, key)) = biased.iter().copied().max_by(|a, b| a.0.total_cmp(&b.0)) {
        eprintln!(
            "warning: {} of {} runs step past {ROLLING_ACCURATE} of the rolling spring's Verlet \
             limit (the worst, {key}: {f:.2} of it): stable, but their angles may come out \
             biased (repose check with the run's overrides says the step to use)",
            biased.len(),
            all.len()
        );
    }
    if let Some((v, key, mode)) = past.iter().copied().max_by(|a, b| a.0.total_cmp(&b.0)) {
        eprintln!(
            "warning: {} of {} runs are past the contact's Verlet limit (the worst, {key}: {v:.2} \
             of the {mode} mode's): their angles may come out wrong with nothing else to say so \
             (repose check with the run's overrides says the step to use)",
            past.len(),
            all.len()
        );
    }
    Ok(())
}

/// A folder may take the sweep it holds again, with values or seeds added or left out: the
/// same name, scene, overrides and swept fields, and each key's overrides the same (so only
/// the new runs run). The plan it keeps lists every run of both (a sweep of fewer values
/// leaves the others in the listing). Any other sweep is refused: its runs would be listed
/// with another sweep's folders.
fn check_plan(out: &Path, plan: Plan) -> anyhow::Result<Plan> {
    let path = out.join("sweep.json");
    if !path.exists() {
        return Ok(plan);
    }
    let old: Plan = serde_json::from_str(&std::fs::read_to_string(&path)?)
        .with_context(|| format!("{}: not a sweep plan", path.display()))?;
    let fields = |s: &Sweep| -> Vec<(String, Vec<String>)> {
        s.parameters
            .iter()
            .map(|p| (p.path.clone(), p.also.clone()))
            .collect()
    };
    let (a, b) = (&old.sweep, &plan.sweep);
    let differs = [
        (a.name != b.name).then_some("name"),
        (a.scene != b.scene).then_some("scene"),
        (a.set != b.set).then_some("overrides (set)"),
        (fields(a) != fields(b)).then_some("swept fields"),
    ];
    let differs: Vec<&str> = differs.into_iter().flatten().collect();
    ensure!(
        differs.is_empty(),
        "{} holds another sweep (its {} differ: {} of {} sweeping {}); give this one another \
         --out or name",
        out.display(),
        differs.join(", "),
        a.name.as_deref().unwrap_or("(unnamed)"),
        a.scene.display(),
        a.parameters
            .iter()
            .map(|p| p.path.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    for r in &plan.runs {
        if let Some(o) = old.runs.iter().find(|o| o.key == r.key) {
            if o.sets != r.sets {
                bail!(
                    "{} holds another sweep: run {} was made with other settings; give this one another --out or name",
                    out.display(),
                    r.key
                );
            }
        }
    }
    let mut runs = plan.runs;
    let extra: Vec<RunSpec> = old
        .runs
        .into_iter()
        .filter(|o| !runs.iter().any(|r| r.key == o.key))
        .collect();
    runs.extend(extra);
    Ok(Plan {
        sweep: plan.sweep,
        runs,
    })
}

/// One run into `runs/<key>/`, under its lock. Outer error: an output failure (stops the
/// sweep); inner: the run failed (kept as `failed.txt`).
fn one_run(scene: &Path, r: &RunSpec, out: &Path, backend: Backend) -> RunOutcome {
    let (dir, _lock) = match claim(r, out)? {
        Ok(claimed) => claimed,
        Err(o) => return Ok(Ok(o)),
    };
    let res = scene::load(scene, &r.sets)
        .map_err(anyhow::Error::from)
        .and_then(|(sc, params)| run::run(&sc, params, &run_options(dir.clone(), backend)));
    outcome(r, &dir, res.map(|res| res.angle_deg))
}

/// Take run `r`'s folder for this process: made, locked, its earlier failure cleared and
/// its `run.json` written; or why it is not to be run here (held by another process, or
/// finished by one between the plan and the lock). The error: an output failure.
fn claim(r: &RunSpec, out: &Path) -> anyhow::Result<Result<(PathBuf, RunLock), Outcome>> {
    let dir = out.join("runs").join(&r.key);
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let lock = match RunLock::claim(&dir)? {
        Ok(l) => l,
        Err(holder) => return Ok(Err(Outcome::Held(holder))),
    };
    if dir.join(RESULT).exists() {
        return Ok(Err(Outcome::DoneElsewhere));
    }
    let _ = std::fs::remove_file(dir.join(FAILED));
    output::write_json(&dir.join("run.json"), r)?;
    Ok(Ok((dir, lock)))
}

/// A sweep's run options: into its folder, no progress bar or stage lines.
fn run_options(out_dir: PathBuf, backend: Backend) -> run::RunOptions {
    run::RunOptions {
        out_dir,
        backend,
        progress: false,
        stage_lines: false,
        control: None,
    }
}

/// How a run that ran went: done with its angle, failed (kept as `failed.txt`), or an
/// output failure (the outer error, which stops the sweep).
type RunOutcome = anyhow::Result<anyhow::Result<Outcome>>;

fn outcome(r: &RunSpec, dir: &Path, res: anyhow::Result<Option<f64>>) -> RunOutcome {
    match res {
        Ok(angle) => Ok(Ok(Outcome::Done(angle))),
        // The run is not at fault, and another run would fail as it did: stop the sweep
        // (resumed, it runs again) with the cause, which failed.txt could not hold anyway.
        Err(e) if is_output_failure(&e) => {
            Err(e.context(format!("run {}: its outputs could not be written", r.key)))
        }
        // Stopped (`run::stop_all`): not the run's failure; the sweep stops, and resumed
        // runs it again.
        Err(e) if e.chain().any(|c| c.is::<run::Interrupted>()) => {
            Err(e.context(format!("run {}", r.key)))
        }
        Err(e) => match output::write_atomic(&dir.join(FAILED), format!("{e:#}\n").as_bytes()) {
            Ok(()) => Ok(Err(e)),
            Err(w) => Err(anyhow::Error::new(w).context(format!(
                "run {} failed ({e:#}), and its {FAILED} could not be written",
                r.key
            ))),
        },
    }
}

/// Whether a run stopped because a file could not be written or read (a full disk, a
/// permission), not because of its scene or its physics.
fn is_output_failure(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<output::WriteError>().is_some()
            || c.downcast_ref::<std::io::Error>().is_some()
    })
}
