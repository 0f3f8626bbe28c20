//! The results the study reads, typed: a run's result.json (the fields the report uses) and
//! a sweep folder (its plan and, run by run, the swept values and the result once done), and
//! the report's inputs sorted into sweeps and runs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use serde::Deserialize;

use crate::sweep::{self, Plan};

/// A run's result.json as the study reads it: the fields it uses, as `run::RunResult`
/// writes them. Every field may be absent (a result.json of an older version, or a test's).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct RunRecord {
    pub scene_name: Option<String>,
    /// The equal-area angle and its spread over azimuths, deg.
    pub angle_deg: Option<f64>,
    pub angle_spread_deg: Option<f64>,
    /// The profile angle, deg.
    pub angle_profile_deg: Option<f64>,
    /// The time step, s, and as a fraction of the Rayleigh time.
    pub dt_s: Option<f64>,
    pub dt_over_rayleigh: Option<f64>,
    pub particles_initial: Option<u64>,
    pub particles_final: Option<u64>,
    /// Heat was on in the scene.
    pub heat: Option<bool>,
    /// `physics.heat_time_scale`.
    pub heat_time_scale: Option<f64>,
    pub stages: Vec<StageRecord>,
    /// The scene as run.
    pub scene: SceneRecord,
}

/// One stage of a result.json (`run::StageSummary`).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct StageRecord {
    pub name: Option<String>,
    pub kind: Option<String>,
    /// Start and end, s of simulated time.
    pub start_s: Option<f64>,
    pub end_s: Option<f64>,
    /// Heat was conducted in this stage (absent in a result.json before `heat_stages`).
    pub heat: Option<bool>,
}

/// The part of the scene in a result.json the study reads: the materials' rolling friction.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct SceneRecord {
    pub materials: BTreeMap<String, MaterialRecord>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct MaterialRecord {
    pub rolling_friction: Option<f64>,
}

impl RunRecord {
    /// Read `dir/result.json`.
    pub fn read(dir: &Path) -> anyhow::Result<RunRecord> {
        let path = dir.join("result.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("{}: no result.json", dir.display()))?;
        serde_json::from_str(&text).with_context(|| format!("{}: not a result", path.display()))
    }

    /// Heat was on.
    pub fn heat_on(&self) -> bool {
        self.heat == Some(true)
    }

    /// The particle material's rolling friction (NaN when the result does not say).
    pub fn particle_rolling_friction(&self) -> f64 {
        self.scene
            .materials
            .get("particle")
            .and_then(|m| m.rolling_friction)
            .unwrap_or(f64::NAN)
    }
}

/// One run of a sweep: its swept values (in the parameters' order; None where not finite)
/// and its result once done.
#[derive(Clone, Debug)]
pub struct SweepRun {
    pub values: Vec<Option<f64>>,
    pub result: Option<RunRecord>,
}

/// A sweep folder read whole: where it is, its plan and its runs in the plan's order.
#[derive(Clone, Debug)]
pub struct SweepResults {
    pub dir: PathBuf,
    pub plan: Plan,
    pub runs: Vec<SweepRun>,
}

/// A row of `sweep::collect`: the run's status and, when done, its result's fields.
#[derive(Deserialize)]
struct Row {
    status: String,
    #[serde(flatten)]
    result: RunRecord,
}

impl SweepResults {
    /// Read the sweep folder `dir` (sweep.json and its runs' results, through
    /// `sweep::collect`).
    pub fn read(dir: &Path) -> anyhow::Result<SweepResults> {
        let rows = sweep::collect(dir)?;
        let plan: Plan = serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json"))?)
            .with_context(|| format!("{}: not a sweep", dir.display()))?;
        let mut runs = Vec::with_capacity(rows.len());
        for (spec, row) in plan.runs.iter().zip(rows) {
            let row: Row = serde_json::from_value(row)
                .with_context(|| format!("{}: run {}: not a result", dir.display(), spec.key))?;
            runs.push(SweepRun {
                values: spec
                    .values
                    .iter()
                    .map(|v| v.is_finite().then_some(*v))
                    .collect(),
                result: (row.status == "done").then_some(row.result),
            });
        }
        Ok(SweepResults {
            dir: dir.to_path_buf(),
            plan,
            runs,
        })
    }

    /// The time steps its finished runs took, in words: "dt 1.826e-5 s (0.50 T_R)", or the
    /// range when they differ ("dt 3.286e-6-1.826e-5 s (0.09-0.50 T_R)"); None before a run.
    pub fn steps(&self) -> Option<String> {
        let range = |f: fn(&RunRecord) -> Option<f64>, show: fn(f64) -> String| {
            let v: Vec<f64> = self.done().filter_map(|(_, r)| f(r)).collect();
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            match v.is_empty() {
                true => None,
                false if hi <= lo * 1.001 => Some(show(lo)),
                false => Some(format!("{}-{}", show(lo), show(hi))),
            }
        };
        let dt = range(|r| r.dt_s, |x| format!("{x:.3e}"))?;
        let tr = range(|r| r.dt_over_rayleigh, |x| format!("{x:.2}"));
        Some(match tr {
            Some(tr) => format!("dt {dt} s ({tr} T_R)"),
            None => format!("dt {dt} s"),
        })
    }

    /// The finished runs' results with their swept values.
    pub fn done(&self) -> impl Iterator<Item = (&[Option<f64>], &RunRecord)> {
        self.runs
            .iter()
            .filter_map(|r| Some((r.values.as_slice(), r.result.as_ref()?)))
    }
}

/// A run folder and its result.
#[derive(Clone, Debug)]
pub struct RunFolder {
    pub dir: PathBuf,
    pub result: RunRecord,
}

/// The report's inputs: sweep folders and run folders, in the order given.
pub struct Inputs {
    pub sweeps: Vec<SweepResults>,
    pub runs: Vec<RunFolder>,
}

impl Inputs {
    /// Sort `inputs` into sweeps and runs; a folder whose sub-folders are runs (e.g.
    /// renders/seeds) counts as those runs, in name order.
    pub fn read(inputs: &[PathBuf]) -> anyhow::Result<Inputs> {
        let mut sweeps = Vec::new();
        let mut dirs: Vec<PathBuf> = Vec::new();
        for d in inputs {
            if d.join("sweep.json").exists() {
                sweeps.push(SweepResults::read(d)?);
            } else if d.join("result.json").exists() {
                dirs.push(d.clone());
            } else if d.is_dir() {
                let mut sub: Vec<PathBuf> = std::fs::read_dir(d)?
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.join("result.json").exists())
                    .collect();
                if sub.is_empty() {
                    anyhow::bail!("{}: neither a sweep nor a run folder", d.display());
                }
                sub.sort();
                dirs.extend(sub);
            } else {
                anyhow::bail!("{}: no such folder", d.display());
            }
        }
        let runs = dirs
            .into_iter()
            .map(|dir| {
                let result = RunRecord::read(&dir)?;
                Ok(RunFolder { dir, result })
            })
            .collect::<anyhow::Result<_>>()?;
        Ok(Inputs { sweeps, runs })
    }
}
