//! A tradeoff's variants set against its reference: per variant and angle estimate the
//! mean and sample sd over the seeds, the error of the mean against the reference's with
//! its standard error sqrt(sd_ref^2 / N_ref + sd^2 / N), the cost (wall time and
//! particle-steps per run) and a verdict.

use std::path::Path;

use serde::Serialize;
use serde_json::Value;

use super::REFERENCE;
use crate::sweep;

/// A variant is `Failed` when a run failed or its overlap passed this share of a radius.
pub const FAILED_OVERLAP: f64 = 0.05;

/// Standard errors within which a variant counts as accurate.
pub const ACCURATE_WITHIN_SE: f64 = 2.0;

/// What a variant's runs say.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Both estimates within two standard errors of the reference's.
    Accurate,
    /// An estimate further than that.
    Biased,
    /// A run blew up or stopped, or an overlap passed [`FAILED_OVERLAP`].
    Failed,
}

/// Mean and sample sd of one estimate over a variant's seeds, and its error against the
/// reference (deg).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Estimate {
    pub mean: f64,
    pub sd: f64,
    /// mean - the reference's mean.
    pub error: f64,
    /// sqrt(sd_ref^2 / N_ref + sd^2 / N).
    pub standard_error: f64,
    /// The smallest bias these seed counts detect (two standard errors).
    pub detectable: f64,
    /// Seeds per variant (with as many for the reference) that would detect 0.5 deg.
    pub seeds_for_half_degree: f64,
}

/// One variant: a knob at one value.
#[derive(Clone, Debug, Serialize)]
pub struct Variant {
    pub knob: String,
    /// The knob's value in its unit (`Knob::unit`; the reference: its dt / T_R).
    pub value: f64,
    /// The value as swept (the scene field's, e.g. Pa; the reference: dt in s).
    pub swept: f64,
    pub runs_done: usize,
    pub runs_failed: usize,
    /// Mean over the finished runs.
    pub wall_s: f64,
    pub particle_steps: f64,
    pub speedup: f64,
    pub equal_area: Estimate,
    pub profile: Estimate,
    /// The largest overlap ratio of any run.
    pub peak_overlap_ratio: f64,
    pub verdict: Verdict,
    /// Why a run failed (the first one).
    pub failure: Option<String>,
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        f64::NAN
    };
    (m, sd)
}

/// One estimate of a variant against the reference's values.
pub fn estimate(values: &[f64], reference: &[f64]) -> Estimate {
    let (m, sd) = mean_sd(values);
    let (mr, sdr) = mean_sd(reference);
    let (n, nr) = (values.len() as f64, reference.len() as f64);
    let se = (sdr * sdr / nr + sd * sd / n).sqrt();
    // Equal seed counts N on both sides: 2 sqrt(sd_ref^2 + sd^2) / sqrt(N) = 0.5 deg.
    let seeds = (ACCURATE_WITHIN_SE * (sdr * sdr + sd * sd).sqrt() / 0.5).powi(2);
    Estimate {
        mean: m,
        sd,
        error: m - mr,
        standard_error: se,
        detectable: ACCURATE_WITHIN_SE * se,
        // (Rounding up, but not past a whole number that rounding error only grazed.)
        seeds_for_half_degree: (seeds - 1e-9).ceil().max(2.0),
    }
}

/// The verdict from the estimates and the failures.
pub fn verdict(
    equal_area: &Estimate,
    profile: &Estimate,
    failed: bool,
    peak_overlap: f64,
) -> Verdict {
    let within = |e: &Estimate| e.error.abs() <= ACCURATE_WITHIN_SE * e.standard_error;
    if failed || peak_overlap > FAILED_OVERLAP {
        Verdict::Failed
    } else if within(equal_area) && within(profile) {
        Verdict::Accurate
    } else {
        Verdict::Biased
    }
}

/// A sweep's runs grouped by their swept value (rows of `sweep::collect`).
struct Group {
    value: f64,
    rows: Vec<Value>,
}

fn groups(dir: &Path) -> anyhow::Result<Vec<Group>> {
    let rows = sweep::collect(dir)?;
    let plan: sweep::Plan =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json"))?)?;
    let path = &plan.sweep.parameters[0].path;
    let mut out: Vec<Group> = Vec::new();
    for r in rows {
        let v = r[path.as_str()].as_f64().unwrap_or(f64::NAN);
        match out.iter_mut().find(|g| g.value == v) {
            Some(g) => g.rows.push(r),
            None => out.push(Group {
                value: v,
                rows: vec![r],
            }),
        }
    }
    Ok(out)
}

fn field(rows: &[Value], name: &str) -> Vec<f64> {
    rows.iter()
        .filter(|r| r["status"] == "done")
        .filter_map(|r| r[name].as_f64())
        .collect()
}

/// Every variant of the tradeoff in `dir` (the reference first), from the runs finished so
/// far.
pub fn analyse(dir: &Path) -> anyhow::Result<Vec<Variant>> {
    let r = super::read_reference(dir)?;
    let knobs = &r.knobs;
    let reference = groups(&dir.join(REFERENCE))?;
    let ref_rows: Vec<Value> = reference.into_iter().flat_map(|g| g.rows).collect();
    let ref_eq = field(&ref_rows, "angle_deg");
    let ref_pr = field(&ref_rows, "angle_profile_deg");
    anyhow::ensure!(
        ref_eq.len() >= 2,
        "{}: the reference has {} finished runs; a spread needs two",
        dir.join(REFERENCE).display(),
        ref_eq.len()
    );
    let ref_wall = mean_sd(&field(&ref_rows, "wall_s")).0;
    let mut out = Vec::new();
    let names = std::iter::once(REFERENCE.to_string()).chain(knobs.iter().cloned());
    for knob in names {
        let kdir = dir.join(&knob);
        if !kdir.join("sweep.json").exists() {
            continue;
        }
        for g in groups(&kdir)? {
            let failed: Vec<&Value> = g.rows.iter().filter(|r| r["status"] == "failed").collect();
            let done = g.rows.iter().filter(|r| r["status"] == "done").count();
            if done + failed.len() == 0 {
                continue;
            }
            let eq = estimate(&field(&g.rows, "angle_deg"), &ref_eq);
            let pr = estimate(&field(&g.rows, "angle_profile_deg"), &ref_pr);
            let peak = field(&g.rows, "peak_overlap_ratio")
                .into_iter()
                .fold(0.0, f64::max);
            let wall = mean_sd(&field(&g.rows, "wall_s")).0;
            out.push(Variant {
                knob: knob.clone(),
                value: r.value_of(super::Knob::from_name(&knob), g.value),
                swept: g.value,
                runs_done: done,
                runs_failed: failed.len(),
                wall_s: wall,
                particle_steps: mean_sd(&field(&g.rows, "particle_steps")).0,
                speedup: ref_wall / wall,
                equal_area: eq,
                profile: pr,
                peak_overlap_ratio: peak,
                verdict: verdict(&eq, &pr, !failed.is_empty() || done == 0, peak),
                failure: failed
                    .first()
                    .and_then(|r| r["error"].as_str())
                    .map(|s| s.lines().next().unwrap_or("").to_string()),
            });
        }
    }
    Ok(out)
}
