//! `repose sweep`: a base scene, one or two scene fields over lists of values, each
//! combination repeated over fill seeds. Runs go in parallel on the cores, each into its
//! own folder `runs/<key>/`; a run is done when its result.json is there (written last and
//! whole), so a killed sweep resumes where it stopped with nothing redone or lost.
//! `--shard K/N` runs every N-th run (for a scheduler's array job); `repose merge` joins the
//! shards' folders. `results.csv` and `results.json` hold every run's swept values, seed and
//! result.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use anyhow::{bail, Context as _};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::output;
use crate::run::{self, Backend};
use crate::scene;

/// One swept scene field.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// The scene field, as for `--set` (e.g. `materials.particle.sliding_friction`).
    pub path: String,
    /// Other fields set to the same value (e.g. the wall's friction, the cylinder's radius).
    #[serde(default)]
    pub also: Vec<String>,
    /// The values, in the field's unit.
    pub values: Vec<f64>,
    /// Other fields that take their own value with each of this parameter's values (the
    /// same number of values), e.g. the fill count scaled with the base:
    /// `with = [{ path = "fill.count", values = [1500, 3375, 6000] }]`.
    #[serde(default)]
    pub with: Vec<Tied>,
    /// Axis label for charts. Default: the path.
    #[serde(default)]
    pub label: Option<String>,
    /// Charts show value x `display_factor` (e.g. 2000 for a radius in m shown as a diameter
    /// in mm). Default 1.
    #[serde(default = "one")]
    pub display_factor: f64,
}

fn one() -> f64 {
    1.0
}

/// A field set along a parameter, value by value (`Parameter::with`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Tied {
    pub path: String,
    pub values: Vec<f64>,
}

/// What the study reports for this sweep (for the report).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudyTrend {
    /// The study's finding in words (SPEC section 4).
    #[serde(default)]
    pub finding: String,
    /// Draw the study's fitted surface (eq. 13, corrected constant) along the parameter.
    #[serde(default)]
    pub eq13: bool,
    /// The study's angle at the parameter's values, where it gives numbers.
    #[serde(default)]
    pub angles_deg: Vec<f64>,
}

/// A sweep file (TOML).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Default: the file stem. Names the output folder `renders/<name>/`.
    #[serde(default)]
    pub name: Option<String>,
    /// The base scene, relative to the sweep file.
    pub scene: PathBuf,
    /// Overrides for every run (`path=value`, as `--set`).
    #[serde(default)]
    pub set: Vec<String>,
    /// Fill seeds (`simulation.seed`): every combination runs once per seed. Default [1, 2, 3].
    #[serde(default = "d_seeds")]
    pub seeds: Vec<u64>,
    /// One or two swept fields.
    pub parameters: Vec<Parameter>,
    #[serde(default)]
    pub study: StudyTrend,
}

fn d_seeds() -> Vec<u64> {
    vec![1, 2, 3]
}

/// One run of a sweep.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct RunSpec {
    /// Position in the sweep's order (values of the first parameter outermost, seeds
    /// innermost); shards take `index % N == K - 1`.
    pub index: usize,
    /// The run's folder name under `runs/`, from its values and seed.
    pub key: String,
    pub values: Vec<f64>,
    pub seed: u64,
    /// Every override of this run, in order: the sweep's, the parameters', the seed.
    pub sets: Vec<String>,
}

impl Sweep {
    /// Read and check a sweep file; the scene path is made relative to the current folder.
    pub fn load(path: &Path) -> anyhow::Result<Sweep> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let mut s: Sweep =
            toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e))?;
        if s.name.is_none() {
            s.name = path.file_stem().map(|n| n.to_string_lossy().into_owned());
        }
        if s.scene.is_relative() {
            s.scene = path.parent().unwrap_or(Path::new(".")).join(&s.scene);
        }
        s.check()
            .map_err(|(f, m)| anyhow::anyhow!("{}: {f}: {m}", path.display()))?;
        Ok(s)
    }

    /// Ranges: 1 or 2 parameters, each with values, at least one seed, no repeats.
    pub fn check(&self) -> Result<(), (String, String)> {
        if !(1..=2).contains(&self.parameters.len()) {
            return Err((
                "parameters".into(),
                format!("{} given; a sweep has 1 or 2", self.parameters.len()),
            ));
        }
        for (i, p) in self.parameters.iter().enumerate() {
            let f = format!("parameters.{i}.values");
            if p.values.is_empty() {
                return Err((f, "at least one value is needed".into()));
            }
            if let Some(v) = p.values.iter().find(|v| !v.is_finite()) {
                return Err((f, format!("{v} is not finite")));
            }
            let mut sorted = p.values.clone();
            sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
            if sorted.windows(2).any(|w| w[0] == w[1]) {
                return Err((f, "a value repeats".into()));
            }
            if p.path.trim().is_empty() || p.path.contains('=') {
                return Err((
                    format!("parameters.{i}.path"),
                    format!("`{}` is not a field path", p.path),
                ));
            }
            for (j, t) in p.with.iter().enumerate() {
                if t.path.trim().is_empty() || t.path.contains('=') {
                    return Err((
                        format!("parameters.{i}.with.{j}.path"),
                        format!("`{}` is not a field path", t.path),
                    ));
                }
                if t.values.len() != p.values.len() {
                    return Err((
                        format!("parameters.{i}.with.{j}.values"),
                        format!(
                            "{} values given; one for each of the parameter's {} values is needed",
                            t.values.len(),
                            p.values.len()
                        ),
                    ));
                }
                if let Some(v) = t.values.iter().find(|v| !v.is_finite()) {
                    return Err((
                        format!("parameters.{i}.with.{j}.values"),
                        format!("{v} is not finite"),
                    ));
                }
            }
        }
        if self.seeds.is_empty() {
            return Err(("seeds".into(), "at least one seed is needed".into()));
        }
        let mut s = self.seeds.clone();
        s.sort();
        if s.windows(2).any(|w| w[0] == w[1]) {
            return Err(("seeds".into(), "a seed repeats".into()));
        }
        Ok(())
    }

    pub fn name(&self) -> &str {
        self.name.as_deref().unwrap_or("sweep")
    }

    /// Every run, in the sweep's order.
    pub fn expand(&self) -> Vec<RunSpec> {
        let p0 = &self.parameters[0];
        // Value indices of each run, the first parameter outermost.
        let combos: Vec<Vec<usize>> = match self.parameters.get(1) {
            None => (0..p0.values.len()).map(|a| vec![a]).collect(),
            Some(p1) => (0..p0.values.len())
                .flat_map(|a| (0..p1.values.len()).map(move |b| vec![a, b]))
                .collect(),
        };
        let short = self.short_names();
        let mut runs = Vec::new();
        for at in combos {
            let values: Vec<f64> = self
                .parameters
                .iter()
                .zip(&at)
                .map(|(p, &k)| p.values[k])
                .collect();
            for &seed in &self.seeds {
                let mut sets = self.set.clone();
                let mut key = String::new();
                for ((p, &k), name) in self.parameters.iter().zip(&at).zip(&short) {
                    let v = p.values[k];
                    for path in std::iter::once(&p.path).chain(&p.also) {
                        sets.push(format!("{path}={}", toml_number(v)));
                    }
                    for t in &p.with {
                        sets.push(format!("{}={}", t.path, toml_number(t.values[k])));
                    }
                    key += &format!("{name}={}_", toml_number(v));
                }
                sets.push(format!("simulation.seed={seed}"));
                key += &format!("seed={seed}");
                runs.push(RunSpec {
                    index: runs.len(),
                    key,
                    values: values.clone(),
                    seed,
                    sets,
                });
            }
        }
        runs
    }

    /// The last segment of each parameter's path, or the whole path (dots as `-`) when two
    /// parameters share it.
    fn short_names(&self) -> Vec<String> {
        let last: Vec<&str> = self
            .parameters
            .iter()
            .map(|p| p.path.rsplit('.').next().unwrap_or(&p.path))
            .collect();
        let clash = last.len() == 2 && last[0] == last[1];
        self.parameters
            .iter()
            .zip(&last)
            .map(|(p, l)| {
                if clash {
                    p.path.replace('.', "-")
                } else {
                    l.to_string()
                }
            })
            .collect()
    }
}

/// A number as TOML writes it (integers keep a `.0` off: `3`, `0.35`, `0.005`, `1e-9`).
pub fn toml_number(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}

/// `K/N` with 1 <= K <= N.
pub fn parse_shard(s: &str) -> anyhow::Result<(usize, usize)> {
    let bad = || anyhow::anyhow!("--shard {s}: expected K/N with 1 <= K <= N (e.g. 2/8)");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if n == 0 || k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The runs of shard `K/N`: every N-th from the (K-1)-th.
pub fn shard(runs: &[RunSpec], shard: Option<(usize, usize)>) -> Vec<RunSpec> {
    match shard {
        None => runs.to_vec(),
        Some((k, n)) => runs
            .iter()
            .filter(|r| r.index % n == k - 1)
            .cloned()
            .collect(),
    }
}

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
}

/// What a sweep did.
#[derive(Clone, Debug, Serialize)]
pub struct SweepSummary {
    pub runs_total: usize,
    pub runs_in_shard: usize,
    pub already_done: usize,
    pub ran: usize,
    pub failed: usize,
    /// Runs left to another live process that holds their lock (`runs/<key>/running.lock`).
    pub held: Vec<String>,
}

const RESULT: &str = "result.json";
const FAILED: &str = "failed.txt";
const LOCK: &str = "running.lock";

/// How one run of this process went.
enum Outcome {
    /// Finished: its angle (None when not measured).
    Done(Option<f64>),
    /// Another process holds the run's lock (the holder, as `host pid N`).
    Held(String),
}

/// This machine's name (for run locks), or `unknown`.
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|h| h.trim().to_string())
        .ok()
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// A process of this machine is alive (Linux: /proc/PID; elsewhere every holder counts as
/// alive, so a stale lock is removed by hand).
fn alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// A run's lock, removed when dropped: two processes (two sweeps into one folder, shards
/// sharing it) never run the same run at once. A lock left by a killed process of this
/// machine is taken over.
struct RunLock(PathBuf);

impl RunLock {
    /// Ok(Ok(lock)): the run is ours; Ok(Err(holder)): a live process has it.
    fn claim(dir: &Path) -> anyhow::Result<Result<RunLock, String>> {
        let path = dir.join(LOCK);
        let me = format!("{} pid {}", host_name(), std::process::id());
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    use std::io::Write as _;
                    writeln!(f, "{me}")
                        .with_context(|| format!("cannot write {}", path.display()))?;
                    return Ok(Ok(RunLock(path)));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path).unwrap_or_default();
                    let holder = holder.trim().to_string();
                    let stale = holder
                        .rsplit_once(" pid ")
                        .filter(|(h, _)| *h == host_name())
                        .and_then(|(_, p)| p.parse::<u32>().ok())
                        .is_some_and(|p| !alive(p));
                    if !stale {
                        return Ok(Err(holder));
                    }
                    std::fs::remove_file(&path)
                        .with_context(|| format!("cannot remove {}", path.display()))?;
                }
                Err(e) => {
                    return Err(e).with_context(|| format!("cannot create {}", path.display()))
                }
            }
        }
        Ok(Err(format!("{} (lock taken over twice)", path.display())))
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Run (or resume) a sweep into `opts.out_dir`.
pub fn run_sweep(s: &Sweep, opts: &SweepOptions) -> anyhow::Result<SweepSummary> {
    let out = &opts.out_dir;
    std::fs::create_dir_all(out.join("runs"))
        .with_context(|| format!("cannot create {}", out.display()))?;
    let all = s.expand();
    // The sweep as run: a resumed or merged sweep must be the same sweep.
    let plan = Plan {
        sweep: s.clone(),
        runs: all.clone(),
    };
    check_plan(out, &plan)?;
    output::write_json(&out.join("sweep.json"), &plan)?;
    // Check every run's scene before starting any (a typo in a value fails at once).
    for r in &all {
        scene::load(&s.scene, &r.sets).with_context(|| format!("run {}", r.key))?;
    }
    let mine = shard(&all, opts.shard);
    let done = |r: &RunSpec| {
        let d = out.join("runs").join(&r.key);
        d.join(RESULT).exists() || (!opts.retry_failed && d.join(FAILED).exists())
    };
    let todo: Vec<RunSpec> = mine.iter().filter(|r| !done(r)).cloned().collect();
    let already = mine.len() - todo.len();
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
    let held: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let first_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let jobs = opts.jobs.clamp(1, todo.len().max(1));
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
                    if first_error.lock().unwrap().is_some() {
                        return;
                    }
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(r) = todo.get(i) else { return };
                    match pool.install(|| one_run(s, r, out, opts.backend)) {
                        Ok(Ok(Outcome::Done(angle))) => pb.set_message(format!(
                            "{}: {}",
                            r.key,
                            angle.map_or("no angle".into(), |a| format!("{a:.2} deg"))
                        )),
                        Ok(Ok(Outcome::Held(by))) => {
                            pb.println(format!("run {} is being run by {by}: left to it", r.key));
                            held.lock().unwrap().push(format!("{} ({by})", r.key));
                        }
                        Ok(Err(e)) => {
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
            });
        }
    });
    pb.finish_and_clear();
    if let Some(e) = first_error.into_inner().unwrap() {
        return Err(e);
    }
    write_results(out)?;
    Ok(SweepSummary {
        runs_total: all.len(),
        runs_in_shard: mine.len(),
        already_done: already,
        ran: todo.len(),
        failed: failed.into_inner(),
        held: held.into_inner().unwrap(),
    })
}

/// The expanded sweep, kept as `sweep.json` in the output folder.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct Plan {
    pub sweep: Sweep,
    pub runs: Vec<RunSpec>,
}

/// A folder may take a sweep whose runs agree with the ones it holds: the same key must
/// have the same overrides (so values or seeds can be added to a sweep and only the new
/// runs run), otherwise the folder holds another sweep and is refused.
fn check_plan(out: &Path, plan: &Plan) -> anyhow::Result<()> {
    let path = out.join("sweep.json");
    if !path.exists() {
        return Ok(());
    }
    let old: Plan = serde_json::from_str(&std::fs::read_to_string(&path)?)
        .with_context(|| format!("{}: not a sweep plan", path.display()))?;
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
    Ok(())
}

/// One run into `runs/<key>/`, under its lock. Outer error: an output failure (stops the
/// sweep); inner: the run failed (kept as `failed.txt`).
fn one_run(
    s: &Sweep,
    r: &RunSpec,
    out: &Path,
    backend: Backend,
) -> anyhow::Result<anyhow::Result<Outcome>> {
    let dir = out.join("runs").join(&r.key);
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let _lock = match RunLock::claim(&dir)? {
        Ok(l) => l,
        Err(holder) => return Ok(Ok(Outcome::Held(holder))),
    };
    // Finished by another process between the plan and the lock.
    if dir.join(RESULT).exists() {
        return Ok(Ok(Outcome::Done(None)));
    }
    let _ = std::fs::remove_file(dir.join(FAILED));
    output::write_json(&dir.join("run.json"), r)?;
    let res = scene::load(&s.scene, &r.sets)
        .map_err(anyhow::Error::from)
        .and_then(|(sc, params)| {
            run::run(
                &sc,
                params,
                &run::RunOptions {
                    out_dir: dir.clone(),
                    backend,
                    progress: false,
                    stage_lines: false,
                },
            )
        });
    match res {
        Ok(res) => Ok(Ok(Outcome::Done(res.angle_deg))),
        Err(e) => {
            output::write_atomic(&dir.join(FAILED), format!("{e:#}\n").as_bytes())?;
            Ok(Err(e))
        }
    }
}

/// One row of the results: the run, its status and every result field.
pub fn collect(out: &Path) -> anyhow::Result<Vec<Value>> {
    let plan_path = out.join("sweep.json");
    let plan: Plan = serde_json::from_str(
        &std::fs::read_to_string(&plan_path)
            .with_context(|| format!("cannot read {}", plan_path.display()))?,
    )
    .with_context(|| format!("{}: not a sweep plan", plan_path.display()))?;
    let names: Vec<String> = plan
        .sweep
        .parameters
        .iter()
        .map(|p| p.path.clone())
        .collect();
    let mut rows = Vec::new();
    for r in &plan.runs {
        let dir = out.join("runs").join(&r.key);
        let mut row = serde_json::Map::new();
        row.insert("run".into(), Value::from(r.key.clone()));
        row.insert("index".into(), Value::from(r.index));
        row.insert("seed".into(), Value::from(r.seed));
        for (n, v) in names.iter().zip(&r.values) {
            row.insert(n.clone(), Value::from(*v));
        }
        if dir.join(RESULT).exists() {
            let v: Value = serde_json::from_str(&std::fs::read_to_string(dir.join(RESULT))?)
                .with_context(|| format!("{}: not a result", dir.join(RESULT).display()))?;
            row.insert("status".into(), Value::from("done"));
            if let Value::Object(m) = v {
                for (k, val) in m {
                    row.entry(k).or_insert(val);
                }
            }
        } else if dir.join(FAILED).exists() {
            row.insert("status".into(), Value::from("failed"));
            let why = std::fs::read_to_string(dir.join(FAILED)).unwrap_or_default();
            row.insert("error".into(), Value::from(why.trim().to_string()));
        } else {
            row.insert("status".into(), Value::from("missing"));
        }
        rows.push(Value::Object(row));
    }
    Ok(rows)
}

/// Write `results.json` (every field) and `results.csv` (the scalar fields; `scene`,
/// `azimuths` and `stages` stay in the JSON) from the run folders.
pub fn write_results(out: &Path) -> anyhow::Result<(usize, usize)> {
    let rows = collect(out)?;
    output::write_json(&out.join("results.json"), &rows)?;
    // Columns: the run's own first (key, index, seed, swept values, status, error), then
    // every other scalar field (alphabetical, as result.json's keys come back).
    let mut cols: Vec<String> = ["run", "index", "seed"].map(String::from).to_vec();
    let plan: Plan = serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json"))?)?;
    cols.extend(plan.sweep.parameters.iter().map(|p| p.path.clone()));
    cols.extend(["status", "error"].map(String::from));
    for r in &rows {
        if let Value::Object(m) = r {
            for (k, v) in m {
                let scalar = !matches!(v, Value::Array(_) | Value::Object(_));
                if scalar && !cols.contains(k) {
                    cols.push(k.clone());
                }
            }
        }
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&cols)?;
    for r in &rows {
        let rec: Vec<String> = cols
            .iter()
            .map(|c| match r.get(c) {
                None | Some(Value::Null) => String::new(),
                Some(Value::String(s)) => s.clone(),
                Some(v) => v.to_string(),
            })
            .collect();
        w.write_record(&rec)?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    output::write_atomic(&out.join("results.csv"), &bytes)?;
    let done = rows.iter().filter(|r| r["status"] == "done").count();
    Ok((done, rows.len()))
}

/// What `merge` found.
#[derive(Clone, Debug, Serialize)]
pub struct MergeSummary {
    pub runs_total: usize,
    pub done: usize,
    pub failed: usize,
    /// Keys of runs no shard has.
    pub missing: Vec<String>,
}

/// Join the run folders of sweep shards (`sources`, each a sweep's output folder) into
/// `out`. The shards must be the same sweep; a run in two shards is an error unless their
/// results are the same bytes. Missing runs are listed, not fatal.
pub fn merge(sources: &[PathBuf], out: &Path) -> anyhow::Result<MergeSummary> {
    if sources.is_empty() {
        bail!("nothing to merge");
    }
    let mut plan: Option<(Plan, PathBuf)> = None;
    for src in sources {
        let p = src.join("sweep.json");
        let this: Plan = serde_json::from_str(
            &std::fs::read_to_string(&p).with_context(|| format!("cannot read {}", p.display()))?,
        )
        .with_context(|| format!("{}: not a sweep plan", p.display()))?;
        match &plan {
            None => plan = Some((this, src.clone())),
            Some((first, from)) => {
                if first.runs != this.runs {
                    bail!(
                        "{} and {} are not shards of the same sweep",
                        from.display(),
                        src.display()
                    );
                }
            }
        }
    }
    let (plan, _) = plan.unwrap();
    std::fs::create_dir_all(out.join("runs"))
        .with_context(|| format!("cannot create {}", out.display()))?;
    check_plan(out, &plan)?;
    output::write_json(&out.join("sweep.json"), &plan)?;
    // Where each run's result is.
    let mut found: BTreeMap<String, PathBuf> = BTreeMap::new();
    for src in sources {
        for r in &plan.runs {
            let d = src.join("runs").join(&r.key);
            if !(d.join(RESULT).exists() || d.join(FAILED).exists()) {
                continue;
            }
            let d_out = out.join("runs").join(&r.key);
            if d == d_out {
                found.insert(r.key.clone(), d);
                continue;
            }
            if let Some(prev) = found.get(&r.key) {
                let same =
                    std::fs::read(prev.join(RESULT)).ok() == std::fs::read(d.join(RESULT)).ok();
                if !same {
                    bail!(
                        "run {} is in {} and {} with different results",
                        r.key,
                        prev.display(),
                        d.display()
                    );
                }
                continue;
            }
            copy_dir(&d, &d_out)?;
            found.insert(r.key.clone(), d);
        }
    }
    let (done, _) = write_results(out)?;
    let rows = collect(out)?;
    Ok(MergeSummary {
        runs_total: plan.runs.len(),
        done,
        failed: rows.iter().filter(|r| r["status"] == "failed").count(),
        missing: rows
            .iter()
            .filter(|r| r["status"] == "missing")
            .map(|r| r["run"].as_str().unwrap_or("").to_string())
            .collect(),
    })
}

/// Copy a run folder (files and sub-folders), each file atomically, the result last.
fn copy_dir(from: &Path, to: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(to).with_context(|| format!("cannot create {}", to.display()))?;
    let mut entries: Vec<_> = std::fs::read_dir(from)
        .with_context(|| format!("cannot read {}", from.display()))?
        .collect::<Result<_, _>>()?;
    // result.json last: a merge killed midway leaves the run unfinished, not half-copied.
    entries.sort_by_key(|e| e.file_name() == RESULT);
    for e in entries {
        let p = e.path();
        let name = e.file_name();
        if name.to_string_lossy().starts_with('.') {
            continue;
        }
        if p.is_dir() {
            copy_dir(&p, &to.join(&name))?;
        } else {
            let bytes =
                std::fs::read(&p).with_context(|| format!("cannot read {}", p.display()))?;
            output::write_atomic(&to.join(&name), &bytes)?;
        }
    }
    Ok(())
}
