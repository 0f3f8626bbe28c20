//! A calibration's prediction of a test it was not fitted to (`repose calibrate --predict
//! drum.toml`): the test run at the answer over the calibration's seeds, and a step either
//! side of it along each varied field for the test's local slope; the predicted angle is the
//! seed mean at the answer, its standard uncertainty the answer's uncertainty carried through
//! those slopes (the delta method, with the slopes' own uncertainty) beside the seeds' own:
//!
//! u^2 = g' C g + sum_i se(g_i)^2 C_ii + se(mean)^2
//!
//! (g the slopes, C the answer's covariance: its uncertainties squared for one field).

use std::path::{Path, PathBuf};

use anyhow::{ensure, Context as _};
use serde::Serialize;

use super::fit::fit_line;
use super::probe::Grid;
use super::{check_folder, read_result, Answer, Calibration, Probe};
use crate::sweep::{self, RunSpec, SweepOptions};

/// The step either side of the answer for a predicted test's slope, as a fraction of each
/// varied field's range: wide enough that the angle's change stands above a few runs' seed
/// noise, narrow enough to stay local (a calibration's confirming pairs reach a quarter of
/// the range at most).
pub const PREDICT_STEP_OF_RANGE: f64 = 0.1;

/// The result a prediction reads: a run's angle (a heap's equal-area angle, a drum's
/// dynamic angle).
pub const PREDICTED: &str = "angle_deg";

/// The two-sided 95% factor of the prediction's interval (normal: its uncertainty mixes the
/// answer's, the slopes' and the seeds', with no one count of degrees of freedom).
const Z95: f64 = 1.959964;

/// A predicted test's local slope along one varied field.
#[derive(Clone, Debug, Serialize)]
pub struct Slope {
    pub field: String,
    /// The field's values either side of the answer it was run at.
    pub at: [f64; 2],
    /// Angle per unit of the field, and its standard error (least squares, every seed a
    /// point, the runs at the answer with them).
    pub per_unit: f64,
    pub se: f64,
}

/// A test predicted at a calibration's answer.
#[derive(Clone, Debug, Serialize)]
pub struct Prediction {
    pub scene: PathBuf,
    /// The result predicted ([`PREDICTED`]).
    pub field: String,
    /// The answer the test was run at (on the varied fields' grids).
    pub at: Vec<f64>,
    /// Each seed's value there, their mean and its standard error.
    pub values: Vec<f64>,
    pub value: f64,
    pub seed_se: f64,
    pub slopes: Vec<Slope>,
    /// The answer's uncertainty carried through the slopes, in the result's units.
    pub from_answer: f64,
    pub standard_uncertainty: f64,
    pub interval_95: [f64; 2],
}

/// The points a prediction runs: the answer, then for each field the answer moved a step
/// down and up it (held inside the range; a side that would leave it is the answer itself
/// and is not run twice).
pub fn points(c: &Calibration, answer: &Answer) -> Vec<Vec<f64>> {
    let grids: Vec<Grid> = c.vary.iter().map(|v| Grid::of(v.lo, v.hi)).collect();
    let centre: Vec<f64> = answer
        .value
        .iter()
        .zip(&c.vary)
        .zip(&grids)
        .map(|((&x, v), g)| g.round(x.clamp(v.lo, v.hi)))
        .collect();
    let mut pts = vec![centre.clone()];
    for (i, v) in c.vary.iter().enumerate() {
        let h = PREDICT_STEP_OF_RANGE * (v.hi - v.lo);
        for x in [centre[i] - h, centre[i] + h] {
            let x = grids[i].round(x.clamp(v.lo, v.hi));
            if x != centre[i] {
                let mut p = centre.clone();
                p[i] = x;
                pts.push(p);
            }
        }
    }
    pts
}

/// Before any run of the calibration: the test to predict is a scene that loads and may run
/// at every corner of the ranges (found wrong after the calibration's hours, it would waste
/// them).
pub fn check(c: &Calibration, scene: &Path, opts: &SweepOptions) -> anyhow::Result<()> {
    for corner in super::corners(&c.vary) {
        sweep::check_runs(scene, &c.runs_keyed(&corner, 0, "predict-"), opts)
            .with_context(|| format!("--predict {}", scene.display()))?;
    }
    Ok(())
}

/// Run (or resume) the prediction of `scene` at `answer` into the calibration's folder
/// (runs keyed `predict-<stem>_...`); `say` gets a line when its runs start.
pub fn predict(
    c: &Calibration,
    answer: &Answer,
    scene: &Path,
    opts: &SweepOptions,
    say: &mut dyn FnMut(String),
) -> anyhow::Result<Prediction> {
    let out = &opts.out_dir;
    let stem = scene.file_stem().unwrap_or_default().to_string_lossy();
    let prefix = format!("predict-{stem}_");
    let pts = points(c, answer);
    let n = c.seeds.len();
    let specs: Vec<RunSpec> = pts
        .iter()
        .enumerate()
        .flat_map(|(i, at)| c.runs_keyed(at, i * n, &prefix))
        .collect();
    check_folder(out, &specs)?;
    sweep::check_runs(scene, &specs, opts)?;
    say(format!(
        "predict          {}: {} runs ({} points of {n} seeds)",
        scene.display(),
        specs.len(),
        pts.len()
    ));
    let done = sweep::run_runs(scene, &specs, opts)?;
    ensure!(
        done.held.is_empty(),
        "runs held by another live process: {}",
        done.held.join(", ")
    );
    let mut probes = Vec::with_capacity(pts.len());
    for (at, chunk) in pts.iter().zip(specs.chunks(n)) {
        let mut v = Vec::with_capacity(n);
        for r in chunk {
            let x = read_result(out, r)?
                .get(PREDICTED)
                .and_then(|x| x.as_f64())
                .with_context(|| {
                    format!("run {}: result.json has no number `{PREDICTED}`", r.key)
                })?;
            v.push(x);
        }
        probes.push(Probe {
            at: at.clone(),
            values: vec![v],
        });
    }
    Ok(combine(c, answer, scene, &probes))
}

/// The prediction from the probes of [`points`] (one result each: the predicted angle), the
/// first at the answer.
fn combine(c: &Calibration, answer: &Answer, scene: &Path, probes: &[Probe]) -> Prediction {
    let here = &probes[0];
    let (value, seed_se) = (here.mean(0), here.se(0));
    let mut slopes = Vec::new();
    for (i, v) in c.vary.iter().enumerate() {
        // The answer and the probes that moved field i.
        let along: Vec<&Probe> = probes
            .iter()
            .enumerate()
            .filter(|(k, p)| *k == 0 || p.at[i] != here.at[i])
            .map(|(_, p)| p)
            .collect();
        let xy: Vec<(f64, f64)> = along.iter().flat_map(|p| p.points(i, 0)).collect();
        let line = fit_line(&xy);
        let xs: Vec<f64> = along.iter().map(|p| p.at[i]).collect();
        let lo = xs.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        slopes.push(Slope {
            field: v.path.clone(),
            at: [lo, hi],
            per_unit: line.map_or(f64::NAN, |l| l.slope),
            se: line.map_or(f64::NAN, |l| l.slope_se()),
        });
    }
    let cov = |i: usize, j: usize| match answer.covariance.get(i) {
        Some(row) => row[j],
        None if i == j => answer.standard_uncertainty[i].powi(2),
        None => 0.0,
    };
    let mut through = 0.0;
    for (i, a) in slopes.iter().enumerate() {
        through += a.se.powi(2) * cov(i, i);
        for (j, b) in slopes.iter().enumerate() {
            through += a.per_unit * b.per_unit * cov(i, j);
        }
    }
    let u = (through + seed_se.powi(2)).sqrt();
    Prediction {
        scene: scene.to_path_buf(),
        field: PREDICTED.into(),
        at: here.at.clone(),
        values: here.values[0].clone(),
        value,
        seed_se,
        slopes,
        from_answer: through.sqrt(),
        standard_uncertainty: u,
        interval_95: [value - Z95 * u, value + Z95 * u],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::Varied;

    fn cal() -> Calibration {
        Calibration {
            scene: "heap.toml".into(),
            sets: vec![],
            vary: vec![Varied {
                path: "materials.particle.rolling_friction".into(),
                also: vec![],
                lo: 0.05,
                hi: 0.35,
            }],
            targets: vec![],
            seeds: vec![1, 2, 3],
            max_runs: 60,
            pictures: false,
        }
    }

    fn answer(x: f64, u: f64) -> Answer {
        Answer {
            value: vec![x],
            standard_uncertainty: vec![u],
            interval_95: vec![[x - 2.0 * u, x + 2.0 * u]],
            converged: true,
            stop: String::new(),
            covariance: Vec::new(),
            line: None,
        }
    }

    /// A probe at each point: `f` there with seed offsets -1, 0, +1.
    fn probes_of(pts: &[Vec<f64>], f: impl Fn(&[f64]) -> f64) -> Vec<Probe> {
        pts.iter()
            .map(|p| Probe {
                at: p.clone(),
                values: vec![[-1.0, 0.0, 1.0].map(|e| f(p) + e).to_vec()],
            })
            .collect()
    }

    #[test]
    fn points_step_a_tenth_of_the_range_and_stay_inside_it() {
        let c = cal();
        let p = points(&c, &answer(0.15012, 0.01));
        assert_eq!(p, vec![vec![0.1501], vec![0.1201], vec![0.1801]]);
        // At the range's edge the side past it is not run.
        let p = points(&c, &answer(0.34, 0.01));
        assert_eq!(p, vec![vec![0.34], vec![0.31], vec![0.35]]);
        let p = points(&c, &answer(0.35, 0.01));
        assert_eq!(p, vec![vec![0.35], vec![0.32]]);
    }

    /// A response 40 + 50 (x - 0.15) with seed offsets -1, 0, +1: the slope is read back,
    /// and the uncertainty is the answer's carried through it beside the seeds'.
    #[test]
    fn the_answers_uncertainty_is_carried_through_the_slope() {
        let c = cal();
        let a = answer(0.15, 0.01);
        let pts = points(&c, &a);
        let probes = probes_of(&pts, |p| 40.0 + 50.0 * (p[0] - 0.15));
        let p = combine(&c, &a, Path::new("drum.toml"), &probes);
        assert!((p.value - 40.0).abs() < 1e-9, "{}", p.value);
        assert!((p.slopes[0].per_unit - 50.0).abs() < 1e-6, "{:?}", p.slopes);
        let seed_se = (1.0f64 / 3.0).sqrt();
        assert!((p.seed_se - seed_se).abs() < 1e-12);
        // 50 per unit x 0.01 = 0.5 deg from the answer, with the slope's own se.
        let se_g = p.slopes[0].se;
        // sqrt((6 / 7) / 0.0054): the offsets scatter about the line.
        assert!(
            (se_g - (6.0f64 / 7.0 / 0.0054).sqrt()).abs() < 1e-6,
            "{se_g}"
        );
        let through = (50.0f64.powi(2) + se_g.powi(2)) * 1e-4;
        assert!((p.from_answer - through.sqrt()).abs() < 1e-9);
        let u = (through + seed_se.powi(2)).sqrt();
        assert!((p.standard_uncertainty - u).abs() < 1e-9);
        assert!((p.interval_95[1] - p.value - Z95 * u).abs() < 1e-9);
    }

    /// Two fields: the covariance's off-diagonal counts (negatively correlated answers on
    /// slopes of one sign cancel).
    #[test]
    fn two_fields_use_the_answers_covariance() {
        let mut c = cal();
        c.vary.push(Varied {
            path: "materials.particle.sliding_friction".into(),
            also: vec![],
            lo: 0.2,
            hi: 0.6,
        });
        let mut a = answer(0.15, 0.01);
        a.value.push(0.4);
        a.standard_uncertainty.push(0.02);
        a.covariance = vec![[1e-4, -1.8e-4], [-1.8e-4, 4e-4]];
        let pts = points(&c, &a);
        assert_eq!(pts.len(), 5);
        let probes = probes_of(&pts, |p| 40.0 + 50.0 * (p[0] - 0.15) + 25.0 * (p[1] - 0.4));
        let p = combine(&c, &a, Path::new("drum.toml"), &probes);
        assert!((p.slopes[1].per_unit - 25.0).abs() < 1e-6, "{:?}", p.slopes);
        let g = [50.0, 25.0];
        let m = &a.covariance;
        let mut want = 0.0;
        for i in 0..2 {
            want += p.slopes[i].se.powi(2) * m[i][i];
            for j in 0..2 {
                want += g[i] * g[j] * m[i][j];
            }
        }
        assert!((p.from_answer - want.sqrt()).abs() < 1e-6);
        // Without the correlation it would be larger.
        let indep = (g[0] * g[0] * m[0][0] + g[1] * g[1] * m[1][1]).sqrt();
        assert!(p.from_answer < indep, "{} vs {indep}", p.from_answer);
    }
}
