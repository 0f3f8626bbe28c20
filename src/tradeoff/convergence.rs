//! How big a heap must be: the size knobs' variants (`heap_size`, `particle_size`) and the
//! reference, each by the particles its heaps keep, with both estimates' seed mean and seed
//! sd and the cost of a run; the answer, the smallest heap whose one run is within
//! [`SD_GOAL_DEG`] on both estimates; and the charts `size_convergence.png` (mean +- sd
//! against the particles kept) and `size_sd.png` (the seed sd, with the goal). A size
//! variant is another heap, not an approximation of the reference's, so it is judged by
//! its own spread here, not by its error against the reference (nor is it a cheaper method
//! in the report's other sections).

use std::fmt::Write as _;
use std::path::Path;

use super::analysis::{Estimate, Variant, Verdict};
use super::{Knob, REFERENCE};
use crate::study::charts::{self, Series, Style};

/// The seed sd, deg, at which one run gives one honest number: a single heap then lies
/// within a degree of its seed mean 19 times in 20.
pub const SD_GOAL_DEG: f64 = 0.5;

/// The finished runs a spread is read from before it can answer (two seeds give a sample
/// sd of a factor of three either way).
pub const MIN_RUNS: usize = 3;

/// A heap's name in the table: the reference, or its knob and factor (`heap_size x1.5`).
fn name(v: &Variant) -> String {
    if v.knob == REFERENCE {
        REFERENCE.to_string()
    } else {
        format!("{} x{}", v.knob, (v.value * 1e4).round() / 1e4)
    }
}

fn is_size(v: &Variant) -> bool {
    Knob::from_name(&v.knob).is_some_and(Knob::sizes)
}

/// The reference and the size variants that finished, fewest particles kept first.
fn rows(vars: &[Variant]) -> Vec<&Variant> {
    let mut out: Vec<&Variant> = vars
        .iter()
        .filter(|v| (v.knob == REFERENCE || is_size(v)) && v.runs_done > 0)
        .filter(|v| v.particles_final.is_some())
        .collect();
    out.sort_by(|a, b| {
        let n = |v: &Variant| v.particles_final.unwrap_or(f64::NAN);
        n(a).total_cmp(&n(b))
    });
    out
}

/// The smallest heap whose seed sd meets the goal on both estimates, over at least
/// [`MIN_RUNS`] finished runs.
pub fn smallest_honest(vars: &[Variant]) -> Option<&Variant> {
    rows(vars).into_iter().find(|v| {
        v.runs_done >= MIN_RUNS
            && v.verdict != Verdict::Failed
            && v.equal_area.sd <= SD_GOAL_DEG
            && v.profile.sd <= SD_GOAL_DEG
    })
}

/// The section of `index.md`, when the tradeoff has a size knob.
pub fn section(md: &mut String, vars: &[Variant]) {
    if !vars.iter().any(is_size) {
        return;
    }
    let _ = writeln!(
        md,
        "\n## How big a heap must be\n\nThe reference and the size knobs' heaps by the \
         particles they keep (heap_size: base and cylinder x the value, the count with the \
         base's area; particle_size: the diameter x the value, the count over its cube), each \
         with its own seed mean and seed sd: a size variant is another heap, judged by its \
         spread, not by its difference from the reference.\n\n\
         | heap | particles kept | runs | equal-area mean +- sd | profile mean +- sd | wall s a run |\n\
         |---|---:|---:|---|---|---:|"
    );
    for v in rows(vars) {
        let _ = writeln!(
            md,
            "| {} | {:.0} | {} | {:.2} +- {:.2} | {:.2} +- {:.2} | {:.1} |",
            name(v),
            v.particles_final.unwrap_or(f64::NAN),
            v.runs_done,
            v.equal_area.mean,
            v.equal_area.sd,
            v.profile.mean,
            v.profile.sd,
            v.wall_s
        );
    }
    let answer = match smallest_honest(vars) {
        Some(v) => format!(
            "The smallest heap whose one run lies within {SD_GOAL_DEG} deg (seed sd) on both \
             estimates: **{} ({:.0} particles kept, {:.1} s a run)**.",
            name(v),
            v.particles_final.unwrap_or(f64::NAN),
            v.wall_s
        ),
        None => format!(
            "No heap here has a seed sd of at most {SD_GOAL_DEG} deg on both estimates over \
             {MIN_RUNS} runs or more: see the trend in size_sd.png."
        ),
    };
    let _ = writeln!(
        md,
        "\n{answer}\n\n![seed mean and sd against the particles kept](size_convergence.png)\n\
         ![seed sd against the particles kept](size_sd.png)"
    );
}

/// The two charts, when the tradeoff has a size knob; returns the file names.
pub fn charts(dir: &Path, vars: &[Variant]) -> anyhow::Result<Vec<String>> {
    if !vars.iter().any(is_size) {
        return Ok(vec![]);
    }
    let rows = rows(vars);
    let by = |knob: &str, pick: fn(&Variant) -> Estimate, sd_only: bool| -> Vec<(f64, f64, f64)> {
        rows.iter()
            .filter(|v| v.knob == knob || v.knob == REFERENCE)
            .map(|v| {
                let (e, n) = (pick(v), v.particles_final.unwrap_or(f64::NAN));
                if sd_only {
                    (n, e.sd, 0.0)
                } else {
                    (n, e.mean, e.sd)
                }
            })
            .collect()
    };
    let knobs: Vec<&str> = [Knob::HeapSize, Knob::ParticleSize]
        .map(Knob::name)
        .into_iter()
        .filter(|k| vars.iter().any(|v| v.knob == *k))
        .collect();
    let series = |sd_only: bool| -> Vec<Series> {
        let style = || {
            if sd_only {
                Style::Line
            } else {
                Style::ErrorBars
            }
        };
        let mut out = Vec::new();
        for k in &knobs {
            out.push(Series {
                label: format!("{k}: equal-area"),
                style: style(),
                points: by(k, |v| v.equal_area, sd_only),
            });
            out.push(Series {
                label: format!("{k}: profile"),
                style: style(),
                points: by(k, |v| v.profile, sd_only),
            });
        }
        out
    };
    let mut sd = series(true);
    let (lo, hi) = rows
        .iter()
        .filter_map(|v| v.particles_final)
        .fold((f64::INFINITY, 0.0f64), |(a, b), n| (a.min(n), b.max(n)));
    sd.push(Series {
        label: format!("the goal, {SD_GOAL_DEG} deg"),
        style: Style::DashedLine,
        points: vec![(lo, SD_GOAL_DEG, 0.0), (hi, SD_GOAL_DEG, 0.0)],
    });
    charts::xy_chart(
        &dir.join("size_convergence.png"),
        "Both estimates against the heap's size",
        "particles kept",
        "angle (deg), seed mean +- sd",
        &series(false),
        true,
    )?;
    charts::xy_chart(
        &dir.join("size_sd.png"),
        "One run's spread against the heap's size",
        "particles kept",
        "seed sd (deg)",
        &sd,
        true,
    )?;
    Ok(vec!["size_convergence.png".into(), "size_sd.png".into()])
}
