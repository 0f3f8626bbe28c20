//! The measurement knobs, `pixel` and `azimuths`: the reference's kept final states
//! measured again at another silhouette pixel or view count, with no new simulation. Each
//! reference run's last checkpoint (the state its own measurement saw) goes through the
//! run's own measurement, `run::measure_spheres`, with `[measure]` changed, on as many
//! threads as the run had.
//!
//! Files, in `DIR/<knob>/`: `reference.json` (the reference runs re-measured at their own
//! settings: the time the runs' own measurement took, and the check that it gives their
//! angles to the bit) and `<knob>=<value>.json` per variant, each written whole when all its
//! runs are measured, and reused by a later call while it covers the same reference runs.
//!
//! A variant's wall time per run is the reference run's wall time minus its own measuring
//! time plus the re-measure's. result.json does not record the measuring time apart, so
//! the reference's own is timed here, by the same re-measure at the reference's settings in
//! the same process. Both sides time `measure_spheres` alone (the angle and the coarse one at
//! twice the pixel every run measures), the best of three calls; a run's silhouette PNGs
//! are left out on both sides.

mod rows;

use std::path::Path;
use std::time::Instant;

use anyhow::Context as _;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::{Knob, Reference, REFERENCE};
use crate::output::{self, Checkpoint};
use crate::run;
use crate::scene::{self, SimParams, Stage};
use crate::sweep::{self, SweepSummary};

pub use rows::variant_rows;

/// Silhouette pixels of the `pixel` knob, mm (the reference's own is left out).
pub const PIXEL_MM: [f64; 6] = [0.025, 0.05, 0.1, 0.2, 0.5, 1.0];

/// View counts of the `azimuths` knob (the reference's own is left out).
pub const AZIMUTH_COUNTS: [usize; 5] = [1, 2, 4, 8, 16];

/// Why a scene's runs cannot be re-measured, if they cannot.
pub fn check_scene(p: &SimParams) -> Result<(), String> {
    if !p.measure.enabled {
        return Err("the scene does not measure (measure.enabled = false)".into());
    }
    if p.drum.is_some() {
        return Err(
            "a drum's dynamic angle is measured over the frames of its turn while it \
                    runs, and a re-measure has only a run's last state: for the drum's pixel, \
                    sweep measure.pixel_mm with `repose sweep` (each value a run)"
                .into(),
        );
    }
    if p.base_disk().is_none() {
        return Err("the scene has no base to measure the heap on".into());
    }
    if !p.output.checkpoints {
        return Err(
            "a re-measure reads the runs' final checkpoints: the scene sets output.checkpoints = false"
                .into(),
        );
    }
    match p.stages.last() {
        None | Some(Stage::Release {}) => Err(
            "a re-measure reads the last stage's checkpoint: the scene must end with a settle or run stage"
                .into(),
        ),
        Some(_) => Ok(()),
    }
}

/// The knob's values, the reference's own left out.
pub fn values(knob: Knob, r: &Reference) -> Vec<f64> {
    match knob {
        Knob::Pixel => {
            let own = r.pixel_mm.unwrap_or(f64::NAN);
            PIXEL_MM
                .into_iter()
                .filter(|v| (v - own).abs() > 1e-9 * v)
                .collect()
        }
        Knob::Azimuths => AZIMUTH_COUNTS
            .into_iter()
            .filter(|&n| Some(n) != r.azimuths)
            .map(|n| n as f64)
            .collect(),
        _ => vec![],
    }
}

/// The reference's measurement (pixel mm, azimuths).
fn own_settings(r: &Reference) -> anyhow::Result<(f64, usize)> {
    r.pixel_mm
        .zip(r.azimuths)
        .context("the tradeoff does not name the reference's measurement")
}

/// The measurement (pixel mm, azimuths) of a knob's value.
fn settings(knob: Knob, value: f64, r: &Reference) -> anyhow::Result<(f64, usize)> {
    let (px, az) = own_settings(r)?;
    Ok(match knob {
        Knob::Pixel => (value, az),
        Knob::Azimuths => (px, value as usize),
        _ => (px, az),
    })
}

/// One reference run measured again.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Remeasured {
    /// The reference run's key (`runs/<key>/`) and fill seed.
    pub run: String,
    pub seed: u64,
    /// Time of `run::measure_spheres`, s (the best of three calls).
    pub measure_s: f64,
    pub angle_deg: Option<f64>,
    pub angle_spread_deg: Option<f64>,
    pub angle_profile_deg: Option<f64>,
    pub angle_profile_spread_deg: Option<f64>,
    pub angle_pixel_sensitivity_deg: Option<f64>,
    /// Why the measurement failed.
    pub error: Option<String>,
    /// At the reference's own settings: whether both angles equal its result.json's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reproduces_result: Option<bool>,
}

/// A file of re-measured runs: one variant, or the reference at its own settings.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Remeasure {
    pub knob: String,
    pub pixel_mm: f64,
    pub azimuths: usize,
    pub runs: Vec<Remeasured>,
}

impl Remeasure {
    /// The re-measure of the reference run `key`.
    pub fn run(&self, key: &str) -> Option<&Remeasured> {
        self.runs.iter().find(|m| m.run == key)
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The run in `run_dir` (a `repose run` folder) measured again at `pixel_mm` and
/// `azimuths` from its last stage's checkpoint, with its own scene (`scene.toml`), on as
/// many threads as its result.json names. Errors: the run's files; a measurement that fails
/// is a result (`error`).
pub fn measure_run(run_dir: &Path, pixel_mm: f64, azimuths: usize) -> anyhow::Result<Remeasured> {
    let (_, mut p) = scene::load(&run_dir.join("scene.toml"), &[])?;
    check_scene(&p).map_err(|e| anyhow::anyhow!("{}: {e}", run_dir.display()))?;
    let last = p
        .stages
        .last()
        .map(|s| s.name().to_string())
        .unwrap_or_default();
    let cp = Checkpoint::load(&run_dir.join(format!("checkpoint_{last}.json")))?;
    // The spheres as `Dem::spheres` gives them to the run's measurement.
    let spheres: Vec<[f64; 4]> = cp
        .particles
        .iter()
        .map(|q| [q.pos.x, q.pos.y, q.pos.z, q.radius])
        .collect();
    let result: Value = read(&run_dir.join("result.json"))?;
    let threads = result["threads"].as_u64().unwrap_or(1).max(1) as usize;
    p.measure.pixel_mm = pixel_mm;
    p.measure.azimuths = azimuths;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the measuring threads")?;
    // The best of three: the first, cold call takes up to several times as long (it is
    // milliseconds against the run's tens of seconds, but the same rule on both sides).
    let (measured, measure_s) = pool.install(|| {
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..3 {
            let t = Instant::now();
            last = Some(run::measure_spheres(&p, &spheres));
            best = best.min(t.elapsed().as_secs_f64());
        }
        (last.expect("measured three times"), best)
    });
    let mut out = Remeasured {
        run: run_dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        seed: p.seed,
        measure_s,
        angle_deg: None,
        angle_spread_deg: None,
        angle_profile_deg: None,
        angle_profile_spread_deg: None,
        angle_pixel_sensitivity_deg: None,
        error: None,
        reproduces_result: None,
    };
    match measured {
        Ok(Some((m, _, coarse))) => {
            out.angle_deg = finite(m.angle_deg);
            out.angle_spread_deg = finite(m.angle_spread_deg);
            out.angle_profile_deg = m.angle_profile_deg;
            out.angle_profile_spread_deg = m.angle_profile_spread_deg;
            out.angle_pixel_sensitivity_deg = Some((m.angle_deg - coarse.angle_deg).abs());
        }
        Ok(None) => out.error = Some("the scene does not measure".into()),
        Err(e) => out.error = Some(format!("{e:#}")),
    }
    Ok(out)
}

/// A JSON file: a run's result.json, a re-measure.
fn read<T: serde::de::DeserializeOwned>(path: &Path) -> anyhow::Result<T> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{}: not the JSON expected there", path.display()))
}

/// The file at `path` for these settings over the finished reference runs `runs` (their
/// keys): reused when it covers the same runs at the same settings (true), else measured
/// and written (false).
fn ensure(
    path: &Path,
    knob: Knob,
    (pixel_mm, azimuths): (f64, usize),
    runs_dir: &Path,
    runs: &[String],
) -> anyhow::Result<(Remeasure, bool)> {
    if let Ok(f) = read::<Remeasure>(path) {
        let keys: Vec<&str> = f.runs.iter().map(|m| m.run.as_str()).collect();
        if f.pixel_mm == pixel_mm && f.azimuths == azimuths && keys == runs {
            return Ok((f, true));
        }
    }
    let mut out = Vec::new();
    for key in runs {
        out.push(measure_run(&runs_dir.join(key), pixel_mm, azimuths)?);
    }
    let f = Remeasure {
        knob: knob.name().to_string(),
        pixel_mm,
        azimuths,
        runs: out,
    };
    output::write_json(path, &f)?;
    Ok((f, false))
}

/// The variant file of a knob's value.
fn variant_path(dir: &Path, knob: Knob, value: f64) -> std::path::PathBuf {
    dir.join(knob.name())
        .join(format!("{}={value}.json", knob.name()))
}

/// Re-measure (or reuse) every variant of `knob` on the reference's finished runs in `dir`;
/// nothing while a reference run is unfinished (another shard's, a killed one).
pub fn run(dir: &Path, r: &Reference, knob: Knob, progress: bool) -> anyhow::Result<SweepSummary> {
    let ref_dir = dir.join(REFERENCE);
    let rows = sweep::collect(&ref_dir)?;
    let done: Vec<String> = rows
        .iter()
        .filter(|row| row["status"] == "done")
        .filter_map(|row| row["run"].as_str().map(String::from))
        .collect();
    let missing = rows.iter().filter(|row| row["status"] == "missing").count();
    let values = values(knob, r);
    // The variants' runs are the reference's finished ones; a failed one fails every variant.
    let mut sum = SweepSummary {
        runs_total: values.len() * done.len(),
        runs_in_shard: values.len() * done.len(),
        already_done: 0,
        ran: 0,
        failed: 0,
        held: vec![],
    };
    if missing > 0 {
        eprintln!(
            "tradeoff {}: waits for the reference ({missing} of its runs unfinished)",
            knob.name()
        );
        return Ok(sum);
    }
    let kdir = dir.join(knob.name());
    std::fs::create_dir_all(&kdir).with_context(|| format!("cannot create {}", kdir.display()))?;
    let runs_dir = ref_dir.join("runs");
    let own = own_settings(r)?;
    let (own_file, reused) = ensure(&kdir.join("reference.json"), knob, own, &runs_dir, &done)?;
    if !reused {
        check_reproduces(&kdir.join("reference.json"), own_file, &runs_dir)?;
    }
    for v in values {
        let path = variant_path(dir, knob, v);
        let (f, reused) = ensure(&path, knob, settings(knob, v, r)?, &runs_dir, &done)?;
        if reused {
            sum.already_done += done.len();
        } else {
            sum.ran += done.len();
            sum.failed += f.runs.iter().filter(|m| m.error.is_some()).count();
            if progress {
                eprintln!(
                    "tradeoff {}: {} = {v}, {} runs re-measured",
                    knob.name(),
                    knob.unit(),
                    done.len()
                );
            }
        }
    }
    Ok(sum)
}

/// Mark, in the reference's own re-measure, whether each run's angles come back to the bit,
/// and name on stderr those that do not (their checkpoint is not what they measured).
fn check_reproduces(path: &Path, mut f: Remeasure, runs_dir: &Path) -> anyhow::Result<()> {
    for m in &mut f.runs {
        let result: Value = read(&runs_dir.join(&m.run).join("result.json"))?;
        let same = m.angle_deg == result["angle_deg"].as_f64()
            && m.angle_profile_deg == result["angle_profile_deg"].as_f64();
        m.reproduces_result = Some(same);
        if !same {
            eprintln!(
                "note: tradeoff {}: {} re-measured at its own settings gives {:?} / {:?} deg, its \
                 result.json {} / {} (backend {})",
                f.knob,
                m.run,
                m.angle_deg,
                m.angle_profile_deg,
                result["angle_deg"],
                result["angle_profile_deg"],
                result["backend"]
            );
        }
    }
    output::write_json(path, &f)
}
