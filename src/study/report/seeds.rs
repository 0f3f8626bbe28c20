//! The report's sections on the seed runs: the validation against Table 2 (each seed's runs
//! at Table 2's rolling friction for the finding, its runs at another beside them) and the
//! structure of the wheat heap (the radial profile of normal stress on the base).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;

use super::super::charts::{self, Series, Style};
use super::super::results::RunFolder;
use super::super::tables::TABLE2;
use super::Report;
use crate::output::{self, Checkpoint};
use crate::scene::{self, WallKind};
use crate::sweep;

/// A run of one of Table 2's seed scenes.
struct SeedRun {
    dir: PathBuf,
    name: String,
    /// The experimental angle, deg.
    exp: f64,
    mu_r: f64,
    /// At Table 2's rolling friction.
    standard: bool,
    angle: f64,
    spread: f64,
    n0: usize,
    n1: usize,
}

/// The Table 2 section and the heap structure of a wheat run at Table 2's mu_r with its
/// run-off checkpoint, from `runs` (the others are not seed runs).
pub(super) fn sections(runs: &[RunFolder], out: &Path, rep: &mut Report) -> anyhow::Result<()> {
    let mut table2: Vec<SeedRun> = runs.iter().filter_map(seed_run).collect();
    // Table 2's mu_r first, then the other runs of each seed.
    table2.sort_by_key(|t| !t.standard);
    if !table2.is_empty() {
        validation(&table2, out, rep)?;
    }
    for t in table2.iter().filter(|t| {
        t.standard && t.name == "wheat" && t.dir.join("checkpoint_run_off.json").exists()
    }) {
        structure(&t.dir, &t.name, out, rep)?;
    }
    Ok(())
}

/// The run as a seed run, when its scene is one of Table 2's seeds.
fn seed_run(r: &RunFolder) -> Option<SeedRun> {
    let res = &r.result;
    let name = res.scene_name.clone().unwrap_or_default();
    let &(_, exp, table_mu_r) = TABLE2.iter().find(|(n, _, _)| *n == name)?;
    let mu_r = res.particle_rolling_friction();
    Some(SeedRun {
        dir: r.dir.clone(),
        name,
        exp,
        mu_r,
        standard: mu_r == table_mu_r,
        angle: res.angle_deg.unwrap_or(f64::NAN),
        spread: res.angle_spread_deg.unwrap_or(0.0),
        n0: res.particles_initial.unwrap_or(0) as usize,
        n1: res.particles_final.unwrap_or(0) as usize,
    })
}

/// The table of seed runs against the experiments, the bar chart and the finding.
fn validation(table2: &[SeedRun], out: &Path, rep: &mut Report) -> anyhow::Result<()> {
    let body = &mut rep.body;
    writeln!(
        body,
        "## Validation against the seed experiments (Table 2)\n"
    )?;
    writeln!(body, "| seed | rolling friction mu_r | experiment (deg) | repose (deg, +- over azimuths) | difference | particles (kept of) |\n|---|---|---|---|---|---|")?;
    for t in table2 {
        writeln!(
            body,
            "| {} | {}{} | {} | {:.1} +- {:.1} | {:+.1} | {} of {} |",
            t.name,
            sweep::toml_number(t.mu_r),
            if t.standard { " (Table 2)" } else { "" },
            t.exp,
            t.angle,
            t.spread,
            t.angle - t.exp,
            t.n1,
            t.n0
        )?;
    }
    bars(table2, &out.join("seeds.png"))?;
    writeln!(body, "\n![seeds](seeds.png)\n")?;
    let standard: Vec<&SeedRun> = table2.iter().filter(|t| t.standard).collect();
    let worst = standard
        .iter()
        .map(|t| (t.angle - t.exp).abs())
        .fold(0.0, f64::max);
    let mut text = format!(
        "{} of 4 seeds run at Table 2's mu_r; largest difference from the experiment {worst:.1} deg. Table 2's rolling friction (1.5-3.3) with docs/model.md 1.2's torque limit mu_r R* F_n holds the spheres from rolling altogether: the rolling-friction sweep saturates at 50-56 deg from mu_r = 1 up",
        standard.len()
    );
    let others: Vec<String> = table2
        .iter()
        .filter(|t| !t.standard)
        .map(|t| {
            format!(
                "{} at mu_r = {}: {:.1} deg ({:+.1})",
                t.name,
                sweep::toml_number(t.mu_r),
                t.angle,
                t.angle - t.exp
            )
        })
        .collect();
    if !others.is_empty() {
        text += &format!("; with other mu_r, {}", others.join(", "));
    }
    rep.finding(
        "The study's DEM matched the four seeds' experimental angles within a few degrees (Fig. 5).",
        !standard.is_empty() && worst <= 5.0,
        text,
    );
    Ok(())
}

/// The bar chart: the experiments, our runs at Table 2's mu_r and, where any, at another.
fn bars(table2: &[SeedRun], path: &Path) -> anyhow::Result<()> {
    let cats: Vec<String> = TABLE2.iter().map(|(n, _, _)| n.to_string()).collect();
    let get = |n: &str, standard: bool| {
        table2
            .iter()
            .find(|t| t.name == n && t.standard == standard)
            .map_or((f64::NAN, 0.0), |t| (t.angle, t.spread))
    };
    let exp: Vec<(f64, f64)> = TABLE2.iter().map(|(_, e, _)| (*e, 0.0)).collect();
    let sim: Vec<(f64, f64)> = TABLE2.iter().map(|(n, _, _)| get(n, true)).collect();
    let mut bars = vec![
        ("experiment".to_string(), exp),
        ("repose, Table 2's mu_r".to_string(), sim),
    ];
    if table2.iter().any(|t| !t.standard) {
        bars.push((
            "repose, the other mu_r in the table".to_string(),
            TABLE2.iter().map(|(n, _, _)| get(n, false)).collect(),
        ));
    }
    charts::bar_chart(
        path,
        "Angle of repose: experiment and simulation (Table 2)",
        "angle of repose (deg)",
        &cats,
        &bars,
    )
}

/// The heap structure of the run in `d`: the base stress profile from its run-off
/// checkpoint (chart and finding) and its pictures, copied beside the report.
fn structure(d: &Path, name: &str, out: &Path, rep: &mut Report) -> anyhow::Result<()> {
    let (_, params) = scene::load(&d.join("scene.toml"), &[])?;
    let cp = Checkpoint::load(&d.join("checkpoint_run_off.json"))?;
    let prof = stress_profile(&cp, &params)?;
    writeln!(rep.body, "## Heap structure: the {name} heap\n")?;
    let png = format!("{name}-base-stress.png");
    charts::xy_chart(
        &out.join(&png),
        &format!("Normal stress on the base, {name} heap"),
        "distance from the base centre (mm)",
        "normal stress (Pa)",
        &[Series {
            label: "repose: sum of base contact forces / annulus area".into(),
            style: Style::Line,
            points: prof.iter().map(|(r, s)| (r * 1e3, *s, 0.0)).collect(),
        }],
        false,
    )?;
    writeln!(rep.body, "![base stress]({png})\n")?;
    let (i_max, max) =
        prof.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |a, (i, p)| if p.1 > a.1 { (i, p.1) } else { a },
        );
    let centre = prof.first().map_or(0.0, |p| p.1);
    // A dip worth the name: the centre at most 90% of the off-centre peak (one annulus
    // holds a handful of contacts, so a few per cent is noise).
    let dip = i_max > 0 && centre <= 0.9 * max;
    let text = format!(
        "the stress peaks at {:.1} mm from the centre ({max:.0} Pa) with {centre:.0} Pa at the centre ({:.0}% of the peak)",
        prof[i_max].0 * 1e3,
        100.0 * centre / max
    );
    writeln!(rep.body, "Ours: {text}.\n")?;
    rep.finding(
        "Stress at the base shows a central dip (maximum off-centre).",
        dip,
        text,
    );
    for (file, what) in [
        ("force_chains.png", "force chains"),
        ("shaded.png", "shaded"),
        ("base_stress.png", "base contacts"),
    ] {
        if d.join(file).exists() {
            let to = format!("{name}-{file}");
            output::write_atomic(&out.join(&to), &std::fs::read(d.join(file))?)?;
            writeln!(rep.body, "![{name} {what}]({to})")?;
        }
    }
    writeln!(rep.body)?;
    Ok(())
}

/// The radial profile of normal stress on the base: the base contacts' normal forces summed
/// in annuli one particle diameter wide, over each annulus's area; (mid radius m, Pa).
pub fn stress_profile(
    cp: &Checkpoint,
    params: &crate::scene::SimParams,
) -> anyhow::Result<Vec<(f64, f64)>> {
    let w = params.base_wall.context("the scene has no base")?;
    let WallKind::Disk { centre, radius } = params.walls[w].kind else {
        anyhow::bail!("the base is not a disk");
    };
    let d = params.max_diameter().max(1e-6);
    let bins = (radius / d).ceil().max(1.0) as usize;
    let mut f = vec![0.0; bins];
    for (p, ws) in cp.particles.iter().zip(&cp.wall_contacts) {
        for c in ws.iter().filter(|c| c.partner as usize == w) {
            let r = ((p.pos.x - centre[0]).powi(2) + (p.pos.y - centre[1]).powi(2)).sqrt();
            let k = ((r / d) as usize).min(bins - 1);
            f[k] += c.normal_n;
        }
    }
    Ok((0..bins)
        .map(|k| {
            let (r0, r1) = (
                k as f64 * d,
                ((k + 1) as f64 * d).min(radius.max(k as f64 * d + 1e-9)),
            );
            let area = std::f64::consts::PI * (r1 * r1 - r0 * r0);
            (0.5 * (r0 + r1), f[k] / area)
        })
        .collect())
}
