//! `repose envelope`: the stability envelope of a heap as regions of (dt / T_R, E softened),
//! from a two-parameter sweep (scenes/sweeps/envelope.toml: `simulation.dt_rayleigh` by the
//! materials' Young's modulus) set against a tradeoff's reference runs. Each cell takes the
//! tradeoff's verdict (accurate, biased, failed) on its seeds; the chart draws the cells
//! and the predicted Verlet limit of the scene's fastest impact (`physics::limits`) at each
//! softening.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use serde::Serialize;
use serde_json::Value;

use super::analysis::{health, seeded, verdict, Verdict};
use super::stats::{estimate, Estimate};
use crate::output;
use crate::physics::limits::Margins;
use crate::scene;
use crate::study::charts::{self, Series, Style};
use crate::sweep;

/// One cell of the grid: a time step fraction at a softening.
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    pub dt_over_rayleigh: f64,
    /// E over the scene's own.
    pub modulus_factor: f64,
    pub runs_done: usize,
    pub runs_failed: usize,
    pub equal_area: Estimate,
    pub profile: Estimate,
    pub peak_overlap_ratio: f64,
    pub verdict: Verdict,
    /// The first failed run's error, or what else failed the cell.
    pub failure: Option<String>,
    /// A run stopped, made energy or lost a particle through a wall: the method unstable
    /// (a cell can also fail stable, by the overlap alone).
    pub unstable: bool,
    /// The scene's predicted step limit at this softening (`Margins::step_limit_s`: the
    /// Verlet limit of its fastest impact, or a tenth of a radius a step at that speed), as a
    /// fraction of its Rayleigh time.
    pub predicted_limit: f64,
}

/// The cells and the predicted limit as (E factor, dt / T_R).
pub struct Envelope {
    pub cells: Vec<Cell>,
    pub predicted: Vec<(f64, f64)>,
}

/// Stiffer moduli (over the scene's) at which the predicted limit is drawn beyond the swept
/// ones: where the method's limit goes, and room above the cells for the legend.
pub const STIFFER: [f64; 2] = [3.1623, 10.0];

/// The cells of the sweep in `sweep_dir` against the reference runs in `reference_dir`,
/// and the predicted limit as (E factor, dt / T_R) at the swept moduli and [`STIFFER`].
/// The reference is one setting of the envelope sweep's own scene over seeds, and not the
/// sweep itself: another scene's reference, a sweep of several values (a friction sweep) or
/// the envelope sweep made every cell "biased" by 6.5-7.8 deg (issue 25).
fn check_reference(
    sweep_dir: &Path,
    reference_dir: &Path,
    plan: &sweep::Plan,
) -> anyhow::Result<()> {
    let same = |a: &Path, b: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    };
    anyhow::ensure!(
        !same(sweep_dir, reference_dir),
        "--reference {}: that is the envelope sweep itself; give the reference's folder (one \
         setting of its scene over seeds)",
        reference_dir.display()
    );
    let path = reference_dir.join("sweep.json");
    let r: sweep::Plan =
        serde_json::from_str(&std::fs::read_to_string(&path).with_context(|| {
            format!(
                "--reference {}: not a sweep folder",
                reference_dir.display()
            )
        })?)
        .with_context(|| {
            format!(
                "--reference {}: {} is not a sweep plan",
                reference_dir.display(),
                path.display()
            )
        })?;
    anyhow::ensure!(
        same(&r.sweep.scene, &plan.sweep.scene),
        "--reference {}: a reference of {}, not of the envelope sweep's scene {}",
        reference_dir.display(),
        r.sweep.scene.display(),
        plan.sweep.scene.display()
    );
    if let Some(p) = r.sweep.parameters.iter().find(|p| p.values.len() > 1) {
        anyhow::bail!(
            "--reference {}: sweeps {} over {} values; a reference is one setting over seeds",
            reference_dir.display(),
            p.path,
            p.values.len()
        );
    }
    Ok(())
}

pub fn cells(sweep_dir: &Path, reference_dir: &Path) -> anyhow::Result<Envelope> {
    let plan: sweep::Plan = serde_json::from_str(
        &std::fs::read_to_string(sweep_dir.join("sweep.json"))
            .with_context(|| format!("{}: not a sweep folder", sweep_dir.display()))?,
    )?;
    let params = &plan.sweep.parameters;
    anyhow::ensure!(
        params.len() == 2 && params[0].path == "simulation.dt_rayleigh",
        "{}: the envelope takes a sweep of simulation.dt_rayleigh by a Young's modulus",
        sweep_dir.display()
    );
    let (dt_path, e_path) = (&params[0].path, &params[1].path);
    let e0 = params[1]
        .values
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    check_reference(sweep_dir, reference_dir, &plan)?;
    let refs = sweep::collect(reference_dir)?;
    let (ref_eq, ref_pr) = (
        seeded(&refs, "angle_deg"),
        seeded(&refs, "angle_profile_deg"),
    );
    anyhow::ensure!(
        ref_eq.len() >= 2,
        "{}: the reference has {} finished runs; a spread needs two",
        reference_dir.display(),
        ref_eq.len()
    );
    let values = |v: &[(u64, f64)]| v.iter().map(|x| x.1).collect::<Vec<f64>>();
    let rows = sweep::collect(sweep_dir)?;
    let scene_path = plan.sweep.scene.clone();
    let mut out = Vec::new();
    for &dt in &params[0].values {
        for &e in &params[1].values {
            let g: Vec<Value> = rows
                .iter()
                .filter(|r| r[dt_path.as_str()].as_f64() == Some(dt))
                .filter(|r| r[e_path.as_str()].as_f64() == Some(e))
                .cloned()
                .collect();
            let failed: Vec<&Value> = g.iter().filter(|r| r["status"] == "failed").collect();
            let done = g.iter().filter(|r| r["status"] == "done").count();
            if done + failed.len() == 0 {
                continue;
            }
            let eq = estimate(&values(&seeded(&g, "angle_deg")), &values(&ref_eq));
            let pr = estimate(&values(&seeded(&g, "angle_profile_deg")), &values(&ref_pr));
            let h = health(&g, failed.len(), done);
            // The error's first clause: what stopped it, not the advice.
            let run_error = failed.first().and_then(|r| r["error"].as_str()).map(|s| {
                let line = s.lines().next().unwrap_or("");
                line.split(", so ").next().unwrap_or(line).to_string()
            });
            out.push(Cell {
                dt_over_rayleigh: dt,
                modulus_factor: e / e0,
                runs_done: done,
                runs_failed: failed.len(),
                equal_area: eq,
                profile: pr,
                peak_overlap_ratio: h.peak_overlap_ratio,
                verdict: verdict(&[eq, pr], &h),
                failure: run_error.or_else(|| h.failure()),
                unstable: !failed.is_empty()
                    || h.energy_gain == Some(true)
                    || h.lost_through_walls.is_some_and(|n| n > 0),
                predicted_limit: predicted_limit(
                    &scene_path,
                    &plan.sweep.set,
                    e_path,
                    &params[1].also,
                    e,
                )?,
            });
        }
    }
    let mut predicted = Vec::new();
    for f in params[1].values.iter().map(|e| e / e0).chain(STIFFER) {
        let limit = predicted_limit(
            &scene_path,
            &plan.sweep.set,
            e_path,
            &params[1].also,
            f * e0,
        )?;
        predicted.push((f, limit));
    }
    predicted.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(Envelope {
        cells: out,
        predicted,
    })
}

/// The scene's step limit (`Margins::step_limit_s`) over its Rayleigh time, with the
/// modulus fields set to `e`.
fn predicted_limit(
    scene_path: &Path,
    set: &[String],
    e_path: &str,
    also: &[String],
    e: f64,
) -> anyhow::Result<f64> {
    let mut sets = set.to_vec();
    for path in std::iter::once(e_path).chain(also.iter().map(String::as_str)) {
        sets.push(format!("{path}={e:e}"));
    }
    let (_, p) = scene::load(scene_path, &sets)?;
    let m = Margins::of(&p).context("the scene has no particles")?;
    Ok(m.step_limit_s() / p.rayleigh_time_s)
}

/// Write `envelope.json`, `envelope.csv`, `envelope.png` and `index.md` into `out`.
pub fn write(
    out: &Path,
    cells: &[Cell],
    predicted: &[(f64, f64)],
    sweep_dir: &Path,
    reference_dir: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    output::write_json(&out.join("envelope.json"), &cells)?;
    // The csv crate quotes what needs it (the failure's message has commas).
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "dt_over_rayleigh",
        "modulus_factor",
        "runs_done",
        "runs_failed",
        "equal_area_mean",
        "equal_area_error",
        "equal_area_se",
        "profile_mean",
        "profile_error",
        "profile_se",
        "peak_overlap_ratio",
        "verdict",
        "unstable",
        "predicted_limit",
        "failure",
    ])?;
    for c in cells {
        w.write_record([
            c.dt_over_rayleigh.to_string(),
            c.modulus_factor.to_string(),
            c.runs_done.to_string(),
            c.runs_failed.to_string(),
            format!("{:.4}", c.equal_area.mean),
            format!("{:.4}", c.equal_area.error),
            format!("{:.4}", c.equal_area.standard_error),
            format!("{:.4}", c.profile.mean),
            format!("{:.4}", c.profile.error),
            format!("{:.4}", c.profile.standard_error),
            format!("{:.5}", c.peak_overlap_ratio),
            format!("{:?}", c.verdict).to_lowercase(),
            c.unstable.to_string(),
            format!("{:.4}", c.predicted_limit),
            c.failure.clone().unwrap_or_default(),
        ])?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    output::write_atomic(&out.join("envelope.csv"), &bytes)?;
    let png = out.join("envelope.png");
    chart(&png, cells, predicted)?;
    output::write_atomic(
        &out.join("index.md"),
        index(cells, sweep_dir, reference_dir).as_bytes(),
    )?;
    Ok(vec![
        out.join("envelope.json"),
        out.join("envelope.csv"),
        png,
        out.join("index.md"),
    ])
}

/// The cells as dots by verdict, x = dt / T_R, y = log10 of the softening; the predicted
/// limit as a dashed line.
fn chart(path: &Path, cells: &[Cell], predicted: &[(f64, f64)]) -> anyhow::Result<()> {
    let by = |v: Verdict, stopped: bool, label: &str| Series {
        label: label.to_string(),
        style: Style::ErrorBars,
        points: cells
            .iter()
            .filter(|c| c.verdict == v && (v != Verdict::Failed || c.unstable == stopped))
            .map(|c| (c.dt_over_rayleigh, c.modulus_factor.log10(), 0.0))
            .collect(),
    };
    let limit: Vec<(f64, f64, f64)> = predicted
        .iter()
        .map(|&(f, dt)| (dt, f.log10(), 0.0))
        .collect();
    // Short labels keep the legend off the cells (index.md says what they mean); the
    // order gives the palette's blue, orange, green (the line) and red (failed).
    let series = [
        by(Verdict::Accurate, false, "accurate"),
        by(Verdict::Biased, false, "biased"),
        Series {
            label: "predicted limit".into(),
            style: Style::DashedLine,
            points: limit,
        },
        by(Verdict::Failed, true, "unstable"),
        by(Verdict::Failed, false, "stable, failed"),
    ];
    charts::xy_chart(
        path,
        "Stability envelope of the heap",
        "dt / T_R",
        "log10 (E / E_scene)",
        &series,
        false,
    )
}

fn index(cells: &[Cell], sweep_dir: &Path, reference_dir: &Path) -> String {
    let mut s = format!(
        "# Stability envelope\n\n`repose envelope {} --reference {}`: each cell is the sweep's \
         seeds at one time step (as a fraction of the Rayleigh time) and one softening of Young's \
         modulus (every material alike, the step at the same fraction of the longer Rayleigh \
         time), against the reference's seeds. Verdicts as `repose tradeoff`'s: **accurate** \
         within 2 standard errors on both estimates, **biased** beyond, **failed** when a run \
         stopped, an overlap passed 5% of a radius, the mechanical energy rose or a particle \
         went through a wall. On the chart a failed cell is **unstable** when a run stopped or \
         made energy, **stable, failed** when its runs finished but an overlap passed 5%. The predicted limit is `repose check`'s: the smaller of the Verlet \
         limit of the scene's fastest impact (its tangential mode) and the step that moves a \
         particle at that speed a tenth of the smallest radius (the move-per-step check): a \
         softer E lengthens T_R, so the same fraction is a longer step.\n\n\
         | dt / T_R | E factor | runs | equal-area error +- se | profile error +- se | peak overlap | predicted limit (dt / T_R) | verdict | why |\n\
         |---|---|---|---|---|---|---|---|---|\n",
        sweep_dir.display(),
        reference_dir.display()
    );
    let err = |e: &Estimate| {
        if e.error.is_finite() {
            format!("{:+.2} +- {:.2}", e.error, e.standard_error)
        } else {
            "-".into()
        }
    };
    for c in cells {
        s += &format!(
            "| {:.2} | {:.4} | {}/{} | {} | {} | {} | {:.2} | {:?} | {} |\n",
            c.dt_over_rayleigh,
            c.modulus_factor,
            c.runs_done,
            c.runs_done + c.runs_failed,
            err(&c.equal_area),
            err(&c.profile),
            if c.runs_done > 0 {
                format!("{:.4}", c.peak_overlap_ratio)
            } else {
                "-".into()
            },
            c.predicted_limit,
            c.verdict,
            c.failure.clone().unwrap_or_default()
        );
    }
    s += "\n![envelope](envelope.png)\n";
    s
}
