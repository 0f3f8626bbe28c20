//! A tradeoff's variants set against its reference: per variant and angle estimate the
//! mean and sample sd over the seeds, the error of the mean against the reference's with
//! its standard error ([`super::stats`]: independent, or paired by seed for the knobs whose
//! heaps are the reference's, [`Knob::se_kind`]), the cost (wall time and
//! particle-steps per run), what went wrong in its runs (a stop, the peak overlap, energy
//! gained, particles lost through a wall), a verdict, and its place on the Pareto front.

use std::path::Path;

use serde::Serialize;
use serde_json::Value;

use super::stats::{estimate_of, mean_sd};
use super::{estimates, pareto, remeasure, Knob, SeKind, REFERENCE};
use crate::sweep;

pub use super::stats::{estimate, paired_estimate, Estimate};

/// A variant is `Failed` when a run failed or its overlap passed this share of a radius.
pub const FAILED_OVERLAP: f64 = crate::physics::limits::OVERLAP_LIMIT;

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
    /// A run blew up or stopped, an overlap passed [`FAILED_OVERLAP`], mechanical energy
    /// rose, or a particle went through a wall.
    Failed,
}

/// What went wrong in a variant's runs, whatever their angles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Health {
    /// A run stopped (or none finished).
    pub runs_failed: bool,
    /// The largest overlap ratio of any run.
    pub peak_overlap_ratio: f64,
    /// Mechanical energy rose in a run (result.json `energy_gain`); None: a run does not say.
    pub energy_gain: Option<bool>,
    /// Particles lost through a wall, summed over the runs (`lost_through_walls`); None: a
    /// run does not say.
    pub lost_through_walls: Option<u64>,
}

impl Health {
    /// Why the variant failed, if it did (a run's own stop is named by its error).
    pub fn failure(&self) -> Option<String> {
        if self.runs_failed {
            Some("a run stopped".into())
        } else if self.energy_gain == Some(true) {
            Some("mechanical energy rose".into())
        } else if let Some(n) = self.lost_through_walls.filter(|&n| n > 0) {
            Some(format!("{n} particles lost through a wall"))
        } else if self.peak_overlap_ratio > FAILED_OVERLAP {
            Some(format!(
                "peak overlap {:.3} of a radius, beyond {FAILED_OVERLAP}",
                self.peak_overlap_ratio
            ))
        } else {
            None
        }
    }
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
    /// The pixel and azimuths knobs: the re-measure's measuring time and the reference's own,
    /// mean s a run (the difference is all that moves `wall_s`); None for the others.
    pub measure_s: Option<f64>,
    pub reference_measure_s: Option<f64>,
    pub particle_steps: f64,
    /// The particles a heap keeps (result.json `particles_final`), mean over the finished
    /// runs; None where no run says.
    pub particles_final: Option<f64>,
    pub speedup: f64,
    pub equal_area: Estimate,
    pub profile: Estimate,
    /// How both estimates' standard errors were formed ([`Knob::se_kind`]; the reference
    /// row: independent, two sets of its own seeds).
    pub standard_error_kind: SeKind,
    /// The largest overlap ratio of any run.
    pub peak_overlap_ratio: f64,
    /// Mechanical energy rose in a run; None when a run does not record it.
    pub energy_gain: Option<bool>,
    /// Particles lost through a wall, summed over the runs; None when a run does not record it.
    pub lost_through_walls: Option<u64>,
    pub verdict: Verdict,
    /// Why it failed: the first failed run's error, else what else failed it.
    pub failure: Option<String>,
    /// On the Pareto front of (wall time, |error|) of the variants that did not fail, for
    /// each estimate.
    pub pareto_equal_area: bool,
    pub pareto_profile: bool,
}

/// The verdict from the scene's estimates (a heap's two, a drum's one) and what went wrong.
pub fn verdict(estimates: &[Estimate], health: &Health) -> Verdict {
    let within = |e: &Estimate| e.error.abs() <= ACCURATE_WITHIN_SE * e.standard_error;
    if health.failure().is_some() {
        Verdict::Failed
    } else if estimates.iter().all(within) {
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

/// Group rows by the value of the swept scene field `path`.
fn group_by(rows: Vec<Value>, path: &str) -> Vec<Group> {
    let mut out: Vec<Group> = Vec::new();
    for r in rows {
        let v = r[path].as_f64().unwrap_or(f64::NAN);
        match out.iter_mut().find(|g| g.value == v) {
            Some(g) => g.rows.push(r),
            None => out.push(Group {
                value: v,
                rows: vec![r],
            }),
        }
    }
    out
}

fn groups(dir: &Path) -> anyhow::Result<Vec<Group>> {
    let rows = sweep::collect(dir)?;
    let plan: sweep::Plan =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json"))?)?;
    Ok(group_by(rows, &plan.sweep.parameters[0].path))
}

pub(super) fn field(rows: &[Value], name: &str) -> Vec<f64> {
    rows.iter()
        .filter(|r| r["status"] == "done")
        .filter_map(|r| r[name].as_f64())
        .collect()
}

/// A field of the finished runs with each run's fill seed.
pub(super) fn seeded(rows: &[Value], name: &str) -> Vec<(u64, f64)> {
    rows.iter()
        .filter(|r| r["status"] == "done")
        .filter_map(|r| Some((r["seed"].as_u64()?, r[name].as_f64()?)))
        .collect()
}

/// A field the finished runs may not record (an older result.json), read tolerantly: each
/// run's value or None, folded by `join`. A known bad value (`bad`) counts even when
/// another run does not say; otherwise one run that does not say makes the whole unknown.
fn tolerant<T: Copy>(
    rows: &[Value],
    read: impl Fn(&Value) -> Option<T>,
    join: impl Fn(T, T) -> T,
    bad: impl Fn(T) -> bool,
) -> Option<T> {
    let vals: Vec<Option<T>> = rows
        .iter()
        .filter(|r| r["status"] == "done")
        .map(&read)
        .collect();
    let known = vals.iter().flatten().copied().reduce(join)?;
    (bad(known) || vals.iter().all(Option::is_some)).then_some(known)
}

/// What went wrong in a group's runs.
pub(super) fn health(rows: &[Value], failed: usize, done: usize) -> Health {
    Health {
        runs_failed: failed > 0 || done == 0,
        peak_overlap_ratio: field(rows, "peak_overlap_ratio")
            .into_iter()
            .fold(0.0, f64::max),
        energy_gain: tolerant(rows, |r| r["energy_gain"].as_bool(), |a, b| a || b, |g| g),
        lost_through_walls: tolerant(
            rows,
            |r| r["lost_through_walls"].as_u64(),
            |a, b| a + b,
            |n| n > 0,
        ),
    }
}

/// Mark the Pareto front of each estimate among the variants that did not fail.
fn mark_fronts(vars: &mut [Variant], kinds: &[estimates::Kind]) {
    // (A size knob's variants are other heaps, not other methods: off the fronts.)
    let alive: Vec<usize> = (0..vars.len())
        .filter(|&i| vars[i].verdict != Verdict::Failed)
        .filter(|&i| !Knob::from_name(&vars[i].knob).is_some_and(Knob::sizes))
        .collect();
    for kind in kinds {
        let points: Vec<(f64, f64)> = alive
            .iter()
            .map(|&i| (vars[i].wall_s, (kind.pick)(&vars[i]).error))
            .collect();
        for k in pareto::front(&points) {
            (kind.mark_front)(&mut vars[alive[k]]);
        }
    }
}

/// The reference's finished runs so far (a report needs two: a spread needs two).
pub fn reference_runs(dir: &Path) -> anyhow::Result<usize> {
    let reference = groups(&dir.join(REFERENCE))?;
    let rows: Vec<Value> = reference.into_iter().flat_map(|g| g.rows).collect();
    Ok(seeded(&rows, "angle_deg").len())
}

/// Every variant of the tradeoff in `dir` (the reference first), from the runs finished so
/// far.
pub fn analyse(dir: &Path) -> anyhow::Result<Vec<Variant>> {
    let r = super::read_reference(dir)?;
    let knobs = &r.knobs;
    let kinds = estimates::of(&r);
    let reference = groups(&dir.join(REFERENCE))?;
    let ref_rows: Vec<Value> = reference.into_iter().flat_map(|g| g.rows).collect();
    let ref_eq = seeded(&ref_rows, "angle_deg");
    let ref_pr = seeded(&ref_rows, "angle_profile_deg");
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
        let groups = match Knob::from_name(&knob) {
            Some(k) if k.remeasures() => remeasure::variant_rows(dir, &r, k, &ref_rows)?
                .into_iter()
                .map(|(value, rows)| Group { value, rows })
                .collect(),
            _ if kdir.join("sweep.json").exists() => groups(&kdir)?,
            _ => continue,
        };
        for g in groups {
            let failed: Vec<&Value> = g.rows.iter().filter(|r| r["status"] == "failed").collect();
            let done = g.rows.iter().filter(|r| r["status"] == "done").count();
            if done + failed.len() == 0 {
                continue;
            }
            let kind = Knob::from_name(&knob).map_or(SeKind::Independent, Knob::se_kind);
            let eq = estimate_of(kind, &seeded(&g.rows, "angle_deg"), &ref_eq);
            let pr = estimate_of(kind, &seeded(&g.rows, "angle_profile_deg"), &ref_pr);
            let h = health(&g.rows, failed.len(), done);
            let wall = mean_sd(&field(&g.rows, "wall_s")).0;
            let mean_of = |name: &str| {
                let v = field(&g.rows, name);
                (!v.is_empty()).then(|| mean_sd(&v).0)
            };
            let run_error = failed
                .first()
                .and_then(|r| r["error"].as_str())
                .map(|s| s.lines().next().unwrap_or("").to_string());
            let mut v = Variant {
                knob: knob.clone(),
                value: r.value_of(Knob::from_name(&knob), g.value),
                swept: g.value,
                runs_done: done,
                runs_failed: failed.len(),
                wall_s: wall,
                measure_s: mean_of("measure_s"),
                reference_measure_s: mean_of("reference_measure_s"),
                particle_steps: mean_sd(&field(&g.rows, "particle_steps")).0,
                particles_final: mean_of("particles_final"),
                speedup: ref_wall / wall,
                equal_area: eq,
                profile: pr,
                standard_error_kind: kind,
                peak_overlap_ratio: h.peak_overlap_ratio,
                energy_gain: h.energy_gain,
                lost_through_walls: h.lost_through_walls,
                verdict: Verdict::Failed,
                failure: run_error.or_else(|| h.failure()),
                pareto_equal_area: false,
                pareto_profile: false,
            };
            let es: Vec<Estimate> = kinds.iter().map(|k| (k.pick)(&v)).collect();
            v.verdict = verdict(&es, &h);
            out.push(v);
        }
    }
    mark_fronts(&mut out, kinds);
    Ok(out)
}
