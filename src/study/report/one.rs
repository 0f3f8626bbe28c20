//! The report's section on a one-parameter sweep: the table of angles per value, the chart
//! (means +- sd, each seed, eq. 13 when the sweep's `[study]` table asks for it), the angle
//! at Table 1 (on a sliding-friction sweep) and the verdict on the study's trend.

use std::fmt::Write as _;
use std::path::Path;

use super::super::charts::{self, Series, Style};
use super::super::fit::STUDY;
use super::super::results::SweepResults;
use super::super::tables::table1_frictions;
use super::super::trend::{mean, points_1d, shown, verdict, Expect, Field, Point};
use super::Report;
use crate::sweep::{self, Parameter};

/// The section of the one-parameter sweep `s`, its chart into `out`.
pub(super) fn section(s: &SweepResults, out: &Path, rep: &mut Report) -> anyhow::Result<()> {
    let plan = &s.plan;
    let p = &plan.sweep.parameters[0];
    let label = p.label.clone().unwrap_or_else(|| p.path.clone());
    let field = Field::of(&p.path);
    let pts = points_1d(s);
    let name = plan.sweep.name().to_string();
    let done = s.done().count();
    rep.runs_used.push(format!(
        "{name}: {done} of {} runs ({} values x {} seeds planned{})",
        s.runs.len(),
        p.values.len(),
        plan.sweep.seeds.len(),
        super::at_steps(s)
    ));
    writeln!(rep.body, "## {label}: `{}`\n", s.dir.display())?;
    if pts.is_empty() {
        writeln!(rep.body, "No finished run yet.\n")?;
        return Ok(());
    }
    table(&mut rep.body, &label, p.display_factor, field, &pts)?;
    let png = format!("{name}.png");
    chart(
        &out.join(&png),
        &label,
        p.display_factor,
        field,
        plan.sweep.study.eq13,
        &pts,
    )?;
    writeln!(rep.body, "\n![{label}]({png})\n")?;
    let study_text = if plan.sweep.study.finding.is_empty() {
        "(no finding given)".to_string()
    } else {
        plan.sweep.study.finding.clone()
    };
    if field == Field::SlidingFriction {
        table1_level(&pts, rep);
    }
    if pts.len() >= 2 {
        // The sweep's own `[study] trend`, else the study's for the field.
        let expect = plan.sweep.study.trend.map(Expect::from);
        if let Some(e) = expect.or(field.expectation()) {
            // In the chart's unit (GPa, mm).
            let shown: Vec<Point> = pts
                .iter()
                .map(|q| Point {
                    x: q.x * p.display_factor,
                    ..q.clone()
                })
                .collect();
            let (ok, mut text) = verdict(e, &shown, &label);
            if field == Field::Base {
                text += &base_note(p, &pts);
            }
            if pts.iter().all(|q| q.angles.len() == 1) {
                text += "; with one seed per value the noise is the spread over azimuths (at least 1 deg), below the seed-to-seed spread of the default heap (1.2 deg)";
            }
            writeln!(rep.body, "Study: {study_text} Ours: {text}.\n")?;
            rep.finding(study_text, ok, text);
        }
    }
    Ok(())
}

/// The table: a row per value (in the chart's unit) with its seeds' angles and eq. 13.
fn table(
    body: &mut String,
    label: &str,
    f: f64,
    field: Field,
    pts: &[Point],
) -> anyhow::Result<()> {
    writeln!(
        body,
        "| {label} | seeds | angle (deg, mean +- sd over seeds) | profile angle (deg) | particles kept | eq. 13 (deg) |\n|---|---|---|---|---|---|"
    )?;
    for q in pts {
        writeln!(
            body,
            "| {} | {} | {:.2} +- {:.2} | {:.1} | {:.0} | {:.1} |",
            shown(q.x * f),
            q.angles.len(),
            q.mean(),
            q.sd(),
            mean(&q.profiles),
            mean(&q.kept),
            field.eq13_at(q.x)
        )?;
    }
    Ok(())
}

/// The chart: means +- sd over seeds, each seed, and eq. 13 along the sweep when `eq13`.
fn chart(
    path: &Path,
    label: &str,
    f: f64,
    field: Field,
    eq13: bool,
    pts: &[Point],
) -> anyhow::Result<()> {
    let mut series = vec![
        Series {
            label: "repose: mean +- sd over seeds".into(),
            style: Style::ErrorBars,
            points: pts.iter().map(|q| (q.x * f, q.mean(), q.sd())).collect(),
        },
        Series {
            label: "repose: each seed".into(),
            style: Style::Dots,
            points: pts
                .iter()
                .flat_map(|q| q.angles.iter().map(move |a| (q.x * f, *a, 0.0)))
                .collect(),
        },
    ];
    if eq13 {
        let (x0, x1) = (pts[0].x, pts[pts.len() - 1].x);
        series.push(Series {
            label: "study, eq. 13 (Table 1 elsewhere)".into(),
            style: Style::DashedLine,
            points: (0..=50)
                .map(|i| {
                    let x = x0 + (x1 - x0) * i as f64 / 50.0;
                    (x * f, field.eq13_at(x), 0.0)
                })
                .collect(),
        });
    }
    charts::xy_chart(
        path,
        &format!("Angle of repose against {label}"),
        label,
        "angle of repose (deg)",
        &series,
        field.log_axis(),
    )
}

/// The finding on the angle at Table 1, from the sliding-friction sweep's point there.
fn table1_level(pts: &[Point], rep: &mut Report) {
    let (mu_s, mu_r) = table1_frictions();
    let Some(q) = pts.iter().find(|q| (q.x - mu_s).abs() < 1e-9) else {
        return;
    };
    let study = STUDY.eval(mu_s, mu_r);
    let text = format!(
        "{:.1} +- {:.1} deg ({} seed{}; +- {:.1} deg over azimuths), {:.1} deg above the study; docs/procedure.md 2 reports 38-44 deg from LIGGGHTS for this heap too: on a 40 mm base the 3-4 layers that stay give a steep equal-area angle",
        q.mean(),
        q.sd(),
        q.angles.len(),
        if q.angles.len() == 1 { "" } else { "s" },
        mean(&q.azimuth_spreads),
        q.mean() - study
    );
    rep.finding(
        format!("The angle at Table 1: about 21 deg (eq. 13: {study:.1} deg)."),
        (q.mean() - study).abs() <= 3.0,
        text,
    );
}

/// What a base-diameter sweep compares: the particles kept, and whether the fill went with
/// the base.
fn base_note(p: &Parameter, pts: &[Point]) -> String {
    let kept: Vec<String> = pts
        .iter()
        .map(|q| format!("{:.0}", mean(&q.kept)))
        .collect();
    let kept = kept.join(", ");
    if p.with.is_empty() {
        return format!("; the particles kept go {kept} with the same fill on every base: a wide base holds a thin layer, not a heap, so this sweep compares unlike heaps (the study's size study would scale the fill with the base, which the study does not specify)");
    }
    let tied: Vec<String> = p
        .with
        .iter()
        .map(|t| {
            let v: Vec<String> = t.values.iter().map(|v| sweep::toml_number(*v)).collect();
            format!("{} {}", t.path, v.join(", "))
        })
        .collect();
    format!(
        "; with the fill scaled with the base ({}) the particles kept go {kept}",
        tied.join("; ")
    )
}
