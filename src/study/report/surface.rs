//! The report's section on a two-parameter sweep (the table of mean angles over the grid),
//! and after every such section the fitted surface over all the sliding-by-rolling-friction
//! grids' runs together: eq. 13 fitted to them beside the study's surface (coefficients, the
//! finding), the other forms (`study::forms`) with the one chosen by its held-out error, each
//! cell's residuals, and the chart of the chosen form beside the study's.

use std::fmt::Write as _;
use std::path::Path;

use super::super::charts;
use super::super::fit::{self, Eq13, STUDY};
use super::super::forms::{self, FormFit};
use super::super::results::SweepResults;
use super::super::tables::table1_frictions;
use super::super::trend::{mean, Field};
use super::Report;
use crate::sweep::{self, Parameter};

/// The rolling friction up to which the second chart shows the surfaces.
const LOW_MU_R: f64 = 0.5;

/// The section of the two-parameter sweep `s`; a friction grid's runs kept for `fitted`.
pub(super) fn section(s: &SweepResults, rep: &mut Report) -> anyhow::Result<()> {
    let plan = &s.plan;
    let ps = &plan.sweep.parameters;
    let name = plan.sweep.name().to_string();
    let done = s.done().count();
    rep.runs_used.push(format!(
        "{name}: {} of {} runs ({} x {} values x {} seeds planned{})",
        done,
        s.runs.len(),
        ps[0].values.len(),
        ps[1].values.len(),
        plan.sweep.seeds.len(),
        super::at_steps(s)
    ));
    let label = |i: usize| ps[i].label.clone().unwrap_or_else(|| ps[i].path.clone());
    writeln!(
        rep.body,
        "## {} by {}: `{}`\n",
        label(0),
        label(1),
        s.dir.display()
    )?;
    let is_frictions = Field::of(&ps[0].path) == Field::SlidingFriction
        && Field::of(&ps[1].path) == Field::RollingFriction;
    // (first value, second value, angle) of every finished run.
    let pts: Vec<(f64, f64, f64)> = s
        .done()
        .filter_map(|(v, r)| Some((v[0]?, v[1]?, r.angle_deg?)))
        .collect();
    grid_table(&mut rep.body, ps, &pts)?;
    if is_frictions {
        rep.friction_grids.push(format!("`{}`", s.dir.display()));
        rep.friction_runs.extend(pts);
    }
    Ok(())
}

/// The fitted surface over every friction grid's runs together (the sections above): eq. 13
/// fitted beside the study's, the other forms with the one chosen, the residuals and the chart.
pub(super) fn fitted(out: &Path, rep: &mut Report) -> anyhow::Result<()> {
    if rep.friction_grids.is_empty() {
        return Ok(());
    }
    let pts = std::mem::take(&mut rep.friction_runs);
    writeln!(
        rep.body,
        "## The fitted surface\n\nOver the {} runs of {} together.\n",
        pts.len(),
        rep.friction_grids.join(" and ")
    )?;
    match fit::fit(&pts) {
        Ok(ft) => {
            writeln!(rep.body, "Least-squares fit of eq. 13's form to our {} runs (RMS residual {:.2} deg, R^2 {:.3}):\n", ft.points, ft.rms_deg, ft.r2)?;
            writeln!(
                rep.body,
                "| term | ours | study (constant corrected) |\n|---|---|---|"
            )?;
            for (i, t) in fit::TERMS.iter().enumerate() {
                writeln!(
                    rep.body,
                    "| {t} | {:.4} | {} |",
                    ft.coefficients.0[i], STUDY.0[i]
                )?;
            }
            let png = "fitted-surface.png";
            let low = "fitted-surface-low.png";
            let (mut text, ok) = finding(ft.coefficients, ft.rms_deg, &pts);
            match forms::choose(&pts) {
                Ok((fits, best)) => {
                    forms_table(&mut rep.body, &fits, best, &pts)?;
                    chart(&out.join(png), &fits[best], &pts, f64::INFINITY)?;
                    chart(&out.join(low), &fits[best], &pts, LOW_MU_R)?;
                    write!(
                        text,
                        "; by the held-out cells {} follows our runs best (held-out RMS {:.1} deg against eq. 13's form's {:.1})",
                        fits[best].form.name(),
                        fits[best].held_out_rms_deg,
                        fits[0].held_out_rms_deg
                    )?;
                    writeln!(
                        rep.body,
                        "\n![fitted surfaces]({png})\n\nThe same below mu_r = {LOW_MU_R}, where \
                         the angle rises from no rolling resistance to a heap:\n\n\
                         ![fitted surfaces, low mu_r]({low})\n"
                    )?;
                }
                Err(e) => writeln!(rep.body, "\nNo other form fitted: {e:#}.\n")?,
            }
            writeln!(rep.body, "Ours: {text}.\n")?;
            rep.finding("The fitted surface (eq. 13).", ok, text);
        }
        Err(e) => writeln!(rep.body, "No fit yet: {e:#}.\n")?,
    }
    Ok(())
}

/// The mean angle at each combination: a row per value of the first parameter.
fn grid_table(body: &mut String, ps: &[Parameter], pts: &[(f64, f64, f64)]) -> anyhow::Result<()> {
    writeln!(
        body,
        "| mu_s \\ mu_r | {} |",
        ps[1]
            .values
            .iter()
            .map(|v| sweep::toml_number(*v))
            .collect::<Vec<_>>()
            .join(" | ")
    )?;
    writeln!(body, "|---|{}", "---|".repeat(ps[1].values.len()))?;
    for a in &ps[0].values {
        let cells: Vec<String> = ps[1]
            .values
            .iter()
            .map(|b| {
                let v: Vec<f64> = pts
                    .iter()
                    .filter(|p| p.0 == *a && p.1 == *b)
                    .map(|p| p.2)
                    .collect();
                if v.is_empty() {
                    "-".into()
                } else {
                    format!("{:.1}", mean(&v))
                }
            })
            .collect();
        writeln!(
            body,
            "| {} | {} |",
            sweep::toml_number(*a),
            cells.join(" | ")
        )?;
    }
    writeln!(body)?;
    Ok(())
}

/// Every form beside eq. 13 (`study::forms`): its fit, its held-out error and AIC, the one
/// chosen; then each cell's mean residual under eq. 13 and the chosen form.
fn forms_table(
    body: &mut String,
    fits: &[FormFit],
    best: usize,
    pts: &[(f64, f64, f64)],
) -> anyhow::Result<()> {
    writeln!(
        body,
        "\nThe forms beside it (`study::forms`), chosen by the RMS error of each grid cell's \
         runs predicted by the form fitted to every other cell:\n\n\
         | form | terms | RMS residual (deg) | held-out RMS (deg) | AIC |\n|---|---:|---:|---:|---:|"
    )?;
    for (i, f) in fits.iter().enumerate() {
        let mark = if i == best { " **(chosen)**" } else { "" };
        writeln!(
            body,
            "| {}{mark} | {} | {:.2} | {:.2} | {:.1} |",
            f.form.name(),
            f.form.terms().len(),
            f.rms_deg,
            f.held_out_rms_deg,
            f.aic
        )?;
    }
    let (eq13, chosen) = (&fits[0], &fits[best]);
    writeln!(
        body,
        "\nEach cell's mean residual (run minus surface, deg), eq. 13 / {}:\n\n\
         | mu_s | mu_r | runs | eq. 13 | {} |\n|---|---|---:|---:|---:|",
        chosen.form.name(),
        chosen.form.name()
    )?;
    let mut cells = forms::cells(pts);
    cells.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    for (s, r) in cells {
        let here: Vec<&(f64, f64, f64)> = pts.iter().filter(|p| (p.0, p.1) == (s, r)).collect();
        let resid =
            |f: &FormFit| mean(&here.iter().map(|p| p.2 - f.eval(s, r)).collect::<Vec<_>>());
        writeln!(
            body,
            "| {} | {} | {} | {:+.1} | {:+.1} |",
            sweep::toml_number(s),
            sweep::toml_number(r),
            here.len(),
            resid(eq13),
            resid(chosen)
        )?;
    }
    Ok(())
}

/// The chosen form's surface beside the study's eq. 13, with the runs marked, over the
/// runs' span of sliding friction and rolling friction up to `mu_r_max` (the whole span
/// when that is past it).
fn chart(
    path: &Path,
    ours: &FormFit,
    pts: &[(f64, f64, f64)],
    mu_r_max: f64,
) -> anyhow::Result<()> {
    let our_f = move |x: f64, y: f64| ours.eval(x, y);
    let study_f = |x: f64, y: f64| STUDY.eval(x, y);
    let title = format!("repose: {}", ours.form.name());
    let span = |f: fn(&(f64, f64, f64)) -> f64| {
        let lo = pts.iter().map(f).fold(f64::INFINITY, f64::min);
        let hi = pts.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let (r0, r1) = span(|p| p.1);
    let levels: Vec<f64> = (0..=16).map(|k| 5.0 * k as f64).collect();
    charts::contour_pair(
        path,
        [title.as_str(), "study: eq. 13 (constant +23)"],
        [&our_f, &study_f],
        span(|p| p.0),
        (r0, r1.min(mu_r_max)),
        "sliding friction mu_s",
        "rolling friction mu_r",
        "angle (deg)",
        &levels,
        &pts.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>(),
    )
}

/// The finding on the fitted surface: (text, reproduced?) from its values at Table 1 and
/// at mu_s = 1 against the study's, and its worst residual.
fn finding(ours: Eq13, rms_deg: f64, pts: &[(f64, f64, f64)]) -> (String, bool) {
    let (mu_s, mu_r) = table1_frictions();
    let at = |s: f64, r: f64| (ours.eval(s, r), STUDY.eval(s, r));
    let (o1, s1v) = at(mu_s, mu_r);
    let (o2, s2v) = at(1.0, mu_r);
    let worst = pts
        .iter()
        .map(|p| (p, p.2 - ours.eval(p.0, p.1)))
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .expect("a fit has points");
    let text = format!(
        "eq. 13's form fitted to our runs gives {o1:.1} deg at Table 1 (study {s1v:.1}) and {o2:.1} deg at mu_s = 1 (study {s2v:.1}); RMS residual {:.1} deg, the largest {:+.1} deg at mu_s = {}, mu_r = {} (a cubic in each friction without cross terms cannot follow our jump from no rolling resistance to a heap)",
        rms_deg,
        worst.1,
        sweep::toml_number(worst.0 .0),
        sweep::toml_number(worst.0 .1),
    );
    let ok = (o1 - s1v).abs() < 5.0 && (o2 - s2v).abs() < 5.0;
    (text, ok)
}
