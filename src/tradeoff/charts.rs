//! A tradeoff's charts: wall time against each estimate's error (`super::estimates`) (a series per knob, the
//! reference's noise as a band, the Pareto front as a line), and each knob's angles against
//! its value with the failed variants as dots.

use std::path::Path;

use super::analysis::{Estimate, Variant, Verdict};
use super::{estimates, Knob, Reference, REFERENCE};
use crate::study::charts::{self, Series, Style};

/// The knobs of `vars` in their order, the reference first.
pub fn knob_names(vars: &[Variant]) -> Vec<&str> {
    let mut knobs: Vec<&str> = Vec::new();
    for v in vars {
        if !knobs.contains(&v.knob.as_str()) {
            knobs.push(&v.knob);
        }
    }
    knobs
}

/// The error charts, one per estimate of the tradeoff `r`; returns the file names.
pub fn error_charts(dir: &Path, r: &Reference, vars: &[Variant]) -> anyhow::Result<Vec<String>> {
    let reference = vars.iter().find(|v| v.knob == REFERENCE);
    let mut files = Vec::new();
    for kind in estimates::of(r) {
        let (pick, on_front) = (kind.pick, kind.on_front);
        let name = estimates::chart_file(kind);
        let title = format!("{} angle: error against cost", capitalised(kind.name));
        let mut series = Vec::new();
        for k in knob_names(vars) {
            let points = vars
                .iter()
                .filter(|v| v.knob == k && v.verdict != Verdict::Failed)
                .map(|v| (v.wall_s, pick(v).error, pick(v).standard_error))
                .collect();
            series.push(Series {
                label: k.to_string(),
                style: Style::ErrorBars,
                points,
            });
        }
        // The front through the variants on it, cheapest first, at their (signed) errors.
        let mut front: Vec<(f64, f64, f64)> = vars
            .iter()
            .filter(|v| on_front(v))
            .map(|v| (v.wall_s, pick(v).error, 0.0))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        series.push(Series {
            label: "Pareto front in (wall time, |error|)".into(),
            style: Style::Line,
            points: front,
        });
        if let Some(r) = reference {
            // The reference's own noise: +- sd / sqrt(N) of its mean.
            let noise = pick(r).sd / (r.runs_done as f64).sqrt();
            let xs: Vec<f64> = vars
                .iter()
                .map(|v| v.wall_s)
                .filter(|x| x.is_finite())
                .collect();
            let (lo, hi) = xs
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
            series.push(Series {
                label: "reference noise, +- sd / sqrt N".into(),
                style: Style::DashedLine,
                points: vec![
                    (lo, noise, 0.0),
                    (hi, noise, 0.0),
                    (hi, -noise, 0.0),
                    (lo, -noise, 0.0),
                ],
            });
        }
        charts::xy_chart(
            &dir.join(&name),
            &title,
            "wall time per run (s, one thread)",
            "error of the seed mean against the reference (deg)",
            &series,
            true,
        )?;
        files.push(name);
    }
    Ok(files)
}

/// "equal-area" as a title begins it.
fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map_or(String::new(), |f| f.to_uppercase().chain(c).collect())
}

/// Each knob's angles against its value, the reference among them (at its own value of the
/// knob), the failed variants as dots; returns the file names.
pub fn knob_charts(dir: &Path, r: &Reference, vars: &[Variant]) -> anyhow::Result<Vec<String>> {
    let mut files = Vec::new();
    for k in knob_names(vars) {
        let Some(knob) = Knob::from_name(k) else {
            continue;
        };
        let of = |pick: fn(&Variant) -> Estimate, failed: bool| -> Vec<(f64, f64, f64)> {
            vars.iter()
                .filter(|v| {
                    (v.knob == k || v.knob == REFERENCE) && (v.verdict == Verdict::Failed) == failed
                })
                .map(|v| {
                    let x = if v.knob == REFERENCE {
                        r.on_axis(knob)
                    } else {
                        v.value
                    };
                    (x, pick(v).mean, if failed { 0.0 } else { pick(v).sd })
                })
                .collect()
        };
        let kinds = estimates::of(r);
        let mut series: Vec<Series> = kinds
            .iter()
            .map(|e| Series {
                label: format!("{} (mean +- sd)", e.name),
                style: Style::ErrorBars,
                points: of(e.pick, false),
            })
            .collect();
        series.extend(kinds.iter().map(|e| Series {
            label: format!("failed ({})", e.name),
            style: Style::Dots,
            points: of(e.pick, true),
        }));
        let name = format!("knob_{k}.png");
        // Factors and counts spread over decades: a log axis.
        let log_x = knob.log_axis();
        charts::xy_chart(
            &dir.join(&name),
            &format!("Angles against the {k} knob"),
            knob.unit(),
            "angle (deg)",
            &series,
            log_x,
        )?;
        files.push(name);
    }
    Ok(files)
}
