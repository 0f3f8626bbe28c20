//! `repose calibrate`: the value of a scene field (or two) whose seed-mean result meets a
//! target (an angle, given or measured off a photo; any number of result.json). Each probe
//! is a value run over the fill seeds, each run a folder `runs/<key>/` as in a sweep
//! (`sweep::run_runs`), so a killed calibration resumes with nothing redone: the search
//! ([`search`] for one parameter, [`plane`] for two) is a function of the probes so far.
//! Writes `calibration.json` (the question, every probe, the answer), `probes.csv` (a row
//! per run) and `calibration.png` (the chart, [`chart`]).

pub mod chart;
pub mod confirm_at;
pub mod fit;
mod folder;
pub mod plane;
pub mod predict;
pub mod probe;
pub mod search;

use std::path::{Path, PathBuf};

use anyhow::{bail, ensure, Context as _};
use serde::Serialize;

use crate::output;
use crate::run::{ANGLE_TARGETS, TARGETS};
use crate::sweep::{self, RunSpec, SweepOptions};
use folder::{check_folder, check_question, read_result, write_question};
pub use probe::Probe;
pub use search::{Answer, Step};

/// A varied scene field and its range.
#[derive(Clone, Debug, Serialize)]
pub struct Varied {
    /// The field, as for `--set`.
    pub path: String,
    /// Fields tied to it, set to the same value in every run (a sweep's `also`: the wall's
    /// friction with the particle's, when the user's material is one material).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub also: Vec<String>,
    pub lo: f64,
    pub hi: f64,
}

/// A result field and the value its seed mean should take.
#[derive(Clone, Debug, Serialize)]
pub struct Target {
    /// A number of result.json (`angle_deg`, `angle_profile_deg`, `particles_final`, ...).
    pub field: String,
    pub value: f64,
    /// The target's own variance (`--target-sd` squared; 0 without it).
    pub var: f64,
    /// Where it came from (`given`, or the photo measured).
    pub from: String,
    /// The test it is measured on, when not the calibration's scene (a second test: the
    /// drum beside the heap).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<PathBuf>,
}

/// The question.
#[derive(Clone, Debug, Serialize)]
pub struct Calibration {
    pub scene: PathBuf,
    /// Overrides of every run (`--set`).
    pub sets: Vec<String>,
    pub vary: Vec<Varied>,
    pub targets: Vec<Target>,
    /// Fill seeds; every probe runs once with each.
    pub seeds: Vec<u64>,
    pub max_runs: usize,
    /// Keep the scene's stills and video (off by default: a calibration needs the angle).
    pub pictures: bool,
}

/// What a calibration found.
#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    pub answer: Answer,
    pub probes: Vec<Probe>,
    /// Runs in the calibration, and those this process ran (the rest were done before).
    pub runs: usize,
    pub ran: usize,
}

/// `calibration.json`.
#[derive(Serialize)]
struct Record<'a> {
    calibration: &'a Calibration,
    status: &'a str,
    probes: &'a [Probe],
    answer: Option<&'a Answer>,
    /// Why the target was out of reach.
    #[serde(skip_serializing_if = "Option::is_none")]
    unreachable: Option<&'a str>,
}

impl Calibration {
    /// The tests a probe runs: the calibration's scene, then each other scene a target is
    /// measured on, in order.
    pub fn tests(&self) -> Vec<PathBuf> {
        let mut v = vec![self.scene.clone()];
        for s in self.targets.iter().filter_map(|t| t.scene.clone()) {
            if !v.contains(&s) {
                v.push(s);
            }
        }
        v
    }

    /// The test target `t` is measured on (an index of [`Calibration::tests`]).
    fn test_of(&self, t: &Target) -> usize {
        t.scene
            .as_ref()
            .and_then(|s| self.tests().iter().position(|x| x == s))
            .unwrap_or(0)
    }

    /// One target per varied field (one or two), ranges lo < hi, two seeds or more, room for
    /// the probes a search needs.
    pub fn check(&self) -> anyhow::Result<()> {
        match (self.vary.len(), self.targets.len()) {
            (1, 1) | (2, 2) => {}
            (2, 1) => bail!(
                "two varied fields against one target: every point of a curve meets it, so \
                 there is no one answer; give a second --target (e.g. --target \
                 particles_final=140) or vary one field"
            ),
            (1, 2) => bail!(
                "one varied field against two targets: they are met together only by \
                 chance; vary a second field (--vary B --range LO..HI) or drop a target"
            ),
            (0, _) => bail!("nothing to vary: give --vary PATH --range LO..HI"),
            (_, 0) => bail!("no target: give --target-angle DEG, --photo IMG or --target FIELD=VALUE"),
            (v, t) => bail!("{v} varied fields against {t} targets: one or two of each, as many targets as fields"),
        }
        for v in &self.vary {
            ensure!(
                v.lo.is_finite() && v.hi.is_finite() && v.lo < v.hi,
                "--range {}..{} for {}: LO and HI finite, LO < HI",
                v.lo,
                v.hi,
                v.path
            );
        }
        let mut all: Vec<&str> = Vec::new();
        for path in self
            .vary
            .iter()
            .flat_map(|v| std::iter::once(&v.path).chain(&v.also))
        {
            ensure!(
                !all.contains(&path.as_str()),
                "--vary {path} given twice (a field is varied, or tied to one, once)"
            );
            all.push(path);
        }
        if self.targets.len() == 2
            && self.targets[0].field == self.targets[1].field
            && self.test_of(&self.targets[0]) == self.test_of(&self.targets[1])
        {
            bail!(
                "two targets of one field ({}: {} and {}): give one, or two different fields",
                self.targets[0].field,
                self.targets[0].from,
                self.targets[1].from
            );
        }
        for t in &self.targets {
            ensure!(
                t.value.is_finite(),
                "target {} = {}: not a finite number",
                t.field,
                t.value
            );
            ensure!(
                TARGETS.contains(&t.field.as_str()),
                "target {} ({}): not a number of result.json a calibration can aim at; those \
                 are {}",
                t.field,
                t.from,
                TARGETS.join(", ")
            );
            ensure!(
                !ANGLE_TARGETS.contains(&t.field.as_str()) || (t.value > 0.0 && t.value < 90.0),
                "target {} = {} deg ({}): an angle of repose lies between 0 and 90 deg",
                t.field,
                t.value,
                t.from
            );
            ensure!(
                ANGLE_TARGETS.contains(&t.field.as_str()) || t.value >= 0.0,
                "target {} = {} ({}): must be >= 0",
                t.field,
                t.value,
                t.from
            );
        }
        let mut s = self.seeds.clone();
        s.sort();
        s.dedup();
        ensure!(
            s.len() >= 2 && s.len() == self.seeds.len(),
            "--seeds {}: at least 2 seeds (their spread is the noise the search stops at)",
            self.seeds.len()
        );
        let least = 4 * self.seeds.len();
        ensure!(
            self.max_runs >= least,
            "--max-runs {}: a search needs at least 4 probes of {} seeds ({least} runs)",
            self.max_runs,
            self.seeds.len()
        );
        Ok(())
    }

    /// The runs of one probe at `at` on test `test` (of [`Calibration::tests`]), numbered
    /// from `index`; a second test's keys begin with its scene's name.
    pub fn runs_at(&self, at: &[f64], index: usize, test: usize) -> Vec<RunSpec> {
        let prefix = if test == 0 {
            String::new()
        } else {
            let s = &self.tests()[test];
            format!("{}_", s.file_stem().unwrap_or_default().to_string_lossy())
        };
        self.runs_keyed(at, index, &prefix)
    }

    /// The `--set`s of the varied fields at `at`, each tied field with its field's value.
    pub fn varied_sets(&self, at: &[f64]) -> Vec<String> {
        let mut sets = Vec::new();
        for (v, x) in self.vary.iter().zip(at) {
            for path in std::iter::once(&v.path).chain(&v.also) {
                sets.push(format!("{path}={}", sweep::toml_number(*x)));
            }
        }
        sets
    }

    /// The runs of one probe at `at`, numbered from `index`, their keys beginning with
    /// `prefix`.
    pub fn runs_keyed(&self, at: &[f64], index: usize, prefix: &str) -> Vec<RunSpec> {
        let paths: Vec<&str> = self.vary.iter().map(|v| v.path.as_str()).collect();
        let short = sweep::short_names(&paths);
        let mut sets = self.sets.clone();
        if !self.pictures {
            sets.extend([
                "render.stills=[]".to_string(),
                "render.video=[]".to_string(),
            ]);
        }
        sets.extend(self.varied_sets(at));
        self.seeds
            .iter()
            .enumerate()
            .map(|(i, &seed)| {
                let mut sets = sets.clone();
                sets.push(format!("simulation.seed={seed}"));
                RunSpec {
                    index: index + i,
                    key: format!("{prefix}{}", sweep::run_key(&short, at, seed)),
                    values: at.to_vec(),
                    seed,
                    sets,
                }
            })
            .collect()
    }

    fn step(&self, probes: &[Probe]) -> Step {
        let runs = self.max_runs;
        let seeds = self.seeds.len();
        match self.vary.as_slice() {
            [v] => search::step(
                &search::Search1 {
                    lo: v.lo,
                    hi: v.hi,
                    target: self.targets[0].value,
                    target_var: self.targets[0].var,
                    seeds,
                    max_runs: runs,
                },
                probes,
            ),
            [a, b] => plane::step(
                &plane::Search2 {
                    lo: [a.lo, b.lo],
                    hi: [a.hi, b.hi],
                    target: [self.targets[0].value, self.targets[1].value],
                    target_var: [self.targets[0].var, self.targets[1].var],
                    seeds,
                    max_runs: runs,
                },
                probes,
            ),
            _ => Step::Unreachable("one or two varied fields".into()),
        }
    }
}

/// Run (or resume) the calibration into `opts.out_dir`; `say` gets a line per probe.
pub fn calibrate(
    c: &Calibration,
    opts: &SweepOptions,
    say: &mut dyn FnMut(String),
) -> anyhow::Result<Outcome> {
    prepare(c, opts)?;
    let out = &opts.out_dir;
    output::remove_stale_temporaries(out)
        .with_context(|| format!("cannot read {}", out.display()))?;
    let mut probes: Vec<Probe> = Vec::new();
    let (mut runs, mut ran) = (0, 0);
    loop {
        match c.step(&probes) {
            Step::Probe(points) => {
                // Each test's runs of every point, one test after the other.
                let mut by_test = Vec::new();
                for (k, scene) in c.tests().iter().enumerate() {
                    let specs: Vec<RunSpec> = points
                        .iter()
                        .enumerate()
                        .flat_map(|(i, at)| c.runs_at(at, runs + i * c.seeds.len(), k))
                        .collect();
                    check_folder(out, &specs)?;
                    sweep::check_runs(scene, &specs, opts)?;
                    let done = sweep::run_runs(scene, &specs, opts)?;
                    ensure!(
                        done.held.is_empty(),
                        "runs held by another live process: {} (is this calibration running \
                         elsewhere? remove runs/<key>/running.lock if that process is gone)",
                        done.held.join(", ")
                    );
                    runs += specs.len();
                    ran += done.ran;
                    by_test.push(specs);
                }
                for (i, at) in points.iter().enumerate() {
                    let n = c.seeds.len();
                    let chunks: Vec<&[RunSpec]> =
                        by_test.iter().map(|s| &s[i * n..(i + 1) * n]).collect();
                    let p = read_probe(c, out, at, &chunks)?;
                    say(probe_line(c, probes.len() + 1, &p));
                    probes.push(p);
                }
                write_record(out, c, "running", &probes, None, None)?;
            }
            Step::Done(answer) => {
                write_record(out, c, "done", &probes, Some(&answer), None)?;
                write_probes_csv(out, c, &probes)?;
                chart::chart(&out.join("calibration.png"), c, &probes, Some(&answer))?;
                return Ok(Outcome {
                    answer,
                    probes,
                    runs,
                    ran,
                });
            }
            Step::Unreachable(why) => {
                write_record(out, c, "unreachable", &probes, None, Some(&why))?;
                write_probes_csv(out, c, &probes)?;
                if !probes.is_empty() {
                    chart::chart(&out.join("calibration.png"), c, &probes, None)?;
                }
                bail!(
                    "no answer: {why} (every probe is in {})",
                    out.join("calibration.json").display()
                );
            }
        }
    }
}

/// Before any run: the question checked, every corner of the ranges a scene that loads and
/// may run, the folder free of another question's work; then the folder made with the
/// question written in it. [`calibrate`] begins with it; a caller that writes into the
/// folder first (a photo's overlay) calls it before.
pub fn prepare(c: &Calibration, opts: &SweepOptions) -> anyhow::Result<()> {
    c.check()?;
    for (k, scene) in c.tests().iter().enumerate() {
        for corner in corners(&c.vary) {
            sweep::check_runs(scene, &c.runs_at(&corner, 0, k), opts)?;
        }
    }
    let out = &opts.out_dir;
    check_question(out, c)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    write_question(out, c)
}

/// The corners of the varied ranges (two values for one field, four for two).
fn corners(vary: &[Varied]) -> Vec<Vec<f64>> {
    vary.iter().fold(vec![Vec::new()], |acc, v| {
        acc.iter()
            .flat_map(|c| {
                [v.lo, v.hi].map(|x| {
                    let mut c = c.clone();
                    c.push(x);
                    c
                })
            })
            .collect()
    })
}

/// The probe at `at` from its runs' result.json, `runs[k]` those on test k.
fn read_probe(
    c: &Calibration,
    out: &Path,
    at: &[f64],
    runs: &[&[RunSpec]],
) -> anyhow::Result<Probe> {
    let mut values = vec![Vec::new(); c.targets.len()];
    for r in runs.iter().flat_map(|s| s.iter()) {
        let v = read_result(out, r)?;
        let test = runs.iter().position(|s| s.iter().any(|x| x.key == r.key));
        for (t, target) in c.targets.iter().enumerate() {
            if test != Some(c.test_of(target)) {
                continue;
            }
            let x = v
                .get(&target.field)
                .and_then(|x| x.as_f64())
                .with_context(|| {
                    format!(
                    "run {}: result.json has no number `{}` (is the measurement on? the fields \
                     are result.json's, e.g. angle_deg, angle_profile_deg, particles_final)",
                    r.key, target.field
                )
                })?;
            values[t].push(x);
        }
    }
    Ok(Probe {
        at: at.to_vec(),
        values,
    })
}

fn probe_line(c: &Calibration, n: usize, p: &Probe) -> String {
    let at: Vec<String> = c
        .vary
        .iter()
        .zip(&p.at)
        .map(|(v, x)| format!("{} = {}", v.path, sweep::toml_number(*x)))
        .collect();
    let got: Vec<String> = c
        .targets
        .iter()
        .enumerate()
        .map(|(t, target)| {
            format!(
                "{} {:.3} +- {:.3} (target {})",
                target.field,
                p.mean(t),
                p.se(t),
                target.value
            )
        })
        .collect();
    format!("probe {n:>2}  {}: {}", at.join(", "), got.join(", "))
}

fn write_record(
    out: &Path,
    c: &Calibration,
    status: &str,
    probes: &[Probe],
    answer: Option<&Answer>,
    unreachable: Option<&str>,
) -> anyhow::Result<()> {
    output::write_json(
        &out.join("calibration.json"),
        &Record {
            calibration: c,
            status,
            probes,
            answer,
            unreachable,
        },
    )?;
    Ok(())
}

/// `probes.csv`: a row per run, the probe's number, the varied values, the seed and each
/// target's value.
fn write_probes_csv(out: &Path, c: &Calibration, probes: &[Probe]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head = vec!["probe".to_string()];
    head.extend(c.vary.iter().map(|v| v.path.clone()));
    head.push("seed".into());
    head.extend(c.targets.iter().map(|t| t.field.clone()));
    w.write_record(&head)?;
    for (n, p) in probes.iter().enumerate() {
        for (i, seed) in c.seeds.iter().enumerate() {
            let mut row = vec![(n + 1).to_string()];
            row.extend(p.at.iter().map(|x| sweep::toml_number(*x)));
            row.push(seed.to_string());
            row.extend(p.values.iter().map(|v| v[i].to_string()));
            w.write_record(&row)?;
        }
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    output::write_atomic(&out.join("probes.csv"), &bytes)?;
    Ok(())
}
