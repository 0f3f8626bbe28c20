//! A tradeoff's outputs: `results.json` and `results.csv` (a row per variant), the charts
//! (wall time against each estimate's error, one series per knob, the reference's noise as
//! a band; each knob's angles against its value) and `index.md`, which names the cheapest
//! method within the noise. Every file is written whole or not at all.

use std::fmt::Write as _;
use std::path::Path;

use super::analysis::{Estimate, Variant, Verdict};
use super::{Knob, Reference, REFERENCE};
use crate::output;
use crate::study::charts::{self, Series, Style};

/// What `write` produced, relative to the folder.
pub struct Written {
    pub files: Vec<String>,
    /// The cheapest variant judged accurate (the reference when none is cheaper).
    pub cheapest: Option<Variant>,
}

fn estimate_cells(e: &Estimate) -> String {
    format!(
        "{:.2} +- {:.2} | {:+.2} +- {:.2}",
        e.mean, e.sd, e.error, e.standard_error
    )
}

/// The knobs of `vars` in their order, the reference first.
fn knob_names(vars: &[Variant]) -> Vec<&str> {
    let mut knobs: Vec<&str> = Vec::new();
    for v in vars {
        if !knobs.contains(&v.knob.as_str()) {
            knobs.push(&v.knob);
        }
    }
    knobs
}

/// Write every output of the tradeoff `r` analysed as `vars` into `dir`.
pub fn write(dir: &Path, r: &Reference, vars: &[Variant]) -> anyhow::Result<Written> {
    let (scene, seeds) = (r.scene.display().to_string(), r.seeds);
    let mut files = Vec::new();
    output::write_json(&dir.join("results.json"), &vars)?;
    files.push("results.json".to_string());
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "knob",
        "value",
        "runs_done",
        "runs_failed",
        "wall_s",
        "particle_steps",
        "speedup",
        "angle_mean_deg",
        "angle_sd_deg",
        "angle_error_deg",
        "angle_standard_error_deg",
        "profile_mean_deg",
        "profile_sd_deg",
        "profile_error_deg",
        "profile_standard_error_deg",
        "peak_overlap_ratio",
        "verdict",
        "failure",
    ])?;
    for v in vars {
        let f = |x: f64| format!("{x}");
        w.write_record([
            v.knob.clone(),
            f(v.value),
            v.runs_done.to_string(),
            v.runs_failed.to_string(),
            f(v.wall_s),
            f(v.particle_steps),
            f(v.speedup),
            f(v.equal_area.mean),
            f(v.equal_area.sd),
            f(v.equal_area.error),
            f(v.equal_area.standard_error),
            f(v.profile.mean),
            f(v.profile.sd),
            f(v.profile.error),
            f(v.profile.standard_error),
            f(v.peak_overlap_ratio),
            format!("{:?}", v.verdict).to_lowercase(),
            v.failure.clone().unwrap_or_default(),
        ])?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    output::write_atomic(&dir.join("results.csv"), &bytes)?;
    files.push("results.csv".to_string());

    // Wall time against each estimate's error, a series per knob.
    let reference = vars.iter().find(|v| v.knob == REFERENCE);
    for (name, title, pick) in [
        (
            "tradeoff_equal_area.png",
            "Equal-area angle: error against cost",
            (|v: &Variant| v.equal_area) as fn(&Variant) -> Estimate,
        ),
        (
            "tradeoff_profile.png",
            "Profile angle: error against cost",
            |v: &Variant| v.profile,
        ),
    ] {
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
            &dir.join(name),
            title,
            "wall time per run (s, one thread)",
            "error of the seed mean against the reference (deg)",
            &series,
            true,
        )?;
        files.push(name.to_string());
    }
    // Each knob's angles against its value, the reference among them (at its own value of
    // the knob), the failed variants as dots.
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
        let series = [
            Series {
                label: "equal-area (mean +- sd)".into(),
                style: Style::ErrorBars,
                points: of(|v| v.equal_area, false),
            },
            Series {
                label: "profile (mean +- sd)".into(),
                style: Style::ErrorBars,
                points: of(|v| v.profile, false),
            },
            Series {
                label: "failed (equal-area)".into(),
                style: Style::Dots,
                points: of(|v| v.equal_area, true),
            },
            Series {
                label: "failed (profile)".into(),
                style: Style::Dots,
                points: of(|v| v.profile, true),
            },
        ];
        let name = format!("knob_{k}.png");
        let unit = knob.unit();
        charts::xy_chart(
            &dir.join(&name),
            &format!("Angles against the {k} knob"),
            unit,
            "angle (deg)",
            &series,
            knob == Knob::Modulus,
        )?;
        files.push(name);
    }

    let cheapest = vars
        .iter()
        .filter(|v| v.verdict == Verdict::Accurate || v.knob == REFERENCE)
        .min_by(|a, b| a.wall_s.total_cmp(&b.wall_s))
        .cloned();
    let mut md = String::new();
    let _ = writeln!(md, "# Speed against accuracy: {scene}\n");
    let _ = writeln!(
        md,
        "`repose tradeoff` over {seeds} fill seeds a variant. Each variant changes one knob from the \
         reference (the scene as given); its error is its seed mean minus the reference's, with \
         the standard error sqrt(sd_ref^2/N_ref + sd^2/N). Verdicts: **accurate** within {} \
         standard errors on both estimates, **biased** beyond, **failed** when a run stopped or \
         an overlap passed {}% of a radius. Wall time per run on one thread.\n",
        super::analysis::ACCURATE_WITHIN_SE,
        100.0 * super::analysis::FAILED_OVERLAP
    );
    let _ = writeln!(
        md,
        "| knob | value | runs | wall s | speed-up | equal-area mean +- sd | error +- se | profile mean +- sd | error +- se | peak overlap | verdict |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|");
    for v in vars {
        let _ = writeln!(
            md,
            "| {} | {:.4} | {}{} | {:.1} | {:.2} | {} | {} | {:.4} | {:?}{} |",
            v.knob,
            v.value,
            v.runs_done,
            if v.runs_failed > 0 {
                format!(" ({} failed)", v.runs_failed)
            } else {
                String::new()
            },
            v.wall_s,
            v.speedup,
            estimate_cells(&v.equal_area),
            estimate_cells(&v.profile),
            v.peak_overlap_ratio,
            v.verdict,
            v.failure
                .as_ref()
                .map_or(String::new(), |f| format!(": {}", f.replace('|', "/")))
        );
    }
    if let Some(r) = reference {
        let _ = writeln!(
            md,
            "\nWith {} reference seeds the smallest bias this detects is {:.2} deg (equal-area) \
             and {:.2} deg (profile); detecting 0.5 deg takes about {} and {} seeds a variant.",
            r.runs_done,
            r.equal_area.detectable,
            r.profile.detectable,
            r.equal_area.seeds_for_half_degree,
            r.profile.seeds_for_half_degree
        );
    }
    if let Some(c) = &cheapest {
        let _ = writeln!(
            md,
            "\nThe cheapest method within the noise: **{} = {:.4}**, {:.1} s a run, {:.2} times the \
             reference's speed.",
            c.knob, c.value, c.wall_s, c.speedup
        );
    }
    let _ = writeln!(
        md,
        "\n![equal-area](tradeoff_equal_area.png)\n![profile](tradeoff_profile.png)"
    );
    output::write_atomic(&dir.join("index.md"), md.as_bytes())?;
    files.push("index.md".to_string());
    Ok(Written { files, cheapest })
}
