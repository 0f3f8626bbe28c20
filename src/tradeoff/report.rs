//! A tradeoff's outputs: `results.json` and `results.csv` (a row per variant), the charts
//! ([`super::charts`]) and `index.md`, which names the cheapest method within the noise and
//! the Pareto front. Every file is written whole or not at all.

use std::fmt::Write as _;
use std::path::Path;

use super::analysis::{Estimate, Variant, Verdict};
use super::{charts, convergence, estimates, Knob, Reference, SeKind, REFERENCE};
use crate::output;

/// What `write` produced, relative to the folder.
pub struct Written {
    pub files: Vec<String>,
    /// The cheapest variant judged accurate (the reference when none is cheaper).
    pub cheapest: Option<Variant>,
}

fn estimate_cells(e: &Estimate) -> String {
    // A paired standard error can be a few thousandths of a degree: a third decimal then,
    // so that it does not read as 0.
    let d = if e.standard_error > 0.0 && e.standard_error < 0.05 {
        3
    } else {
        2
    };
    format!(
        "{:.2} +- {:.2} | {:+.d$} +- {:.d$}",
        e.mean, e.sd, e.error, e.standard_error
    )
}

/// `energy_gain` in the table: unknown (a result.json that does not record it) as "-".
fn energy_cell(g: Option<bool>) -> &'static str {
    match g {
        Some(true) => "yes",
        Some(false) => "no",
        None => "-",
    }
}

fn lost_cell(n: Option<u64>) -> String {
    n.map_or("-".into(), |n| n.to_string())
}

/// Which knobs' standard errors are paired and why, and the formula of the others.
fn se_note(vars: &[Variant]) -> String {
    let paired: Vec<&str> = charts::knob_names(vars)
        .into_iter()
        .filter(|k| Knob::from_name(k).is_some_and(|k| k.se_kind() == SeKind::Paired))
        .collect();
    let independent = "the standard error sqrt(sd_ref^2/N_ref + sd^2/N), the two sets of heaps \
                       independent";
    if paired.is_empty() {
        return format!("It has {independent}.");
    }
    format!(
        "Paired standard errors (se column `paired`) for {}: these variants' seed-s heap is the \
         reference's seed-s heap (the pixel and azimuths knobs measure the very same final states \
         again; the skin's runs are the reference's to the bit), so the heap-to-heap spread is \
         common to both and cancels: the error is the mean of the per-seed differences (variant \
         minus reference, same seed) and its standard error their sample sd over sqrt N (0 when \
         every difference is 0). The knobs that simulate anew end, from the same fill, in \
         another heap (a heap is chaotic) and have {independent}.",
        paired.join(", ")
    )
}

/// What the values of the knobs in `vars` mean where the unit alone does not say it.
fn values_note(vars: &[Variant]) -> String {
    let has = |k: Knob| vars.iter().any(|v| v.knob == k.name());
    let mut out = String::new();
    if has(Knob::Pixel) || has(Knob::Azimuths) {
        out += " The pixel and azimuths knobs measure the reference's final states again (its \
                wall time less its own measuring plus the new measuring).";
    }
    if has(Knob::Settle) || has(Knob::Hold) {
        out += " The settle and hold knobs' values are factors on every settle stage's own \
                still speed and hold time (the reference at 1).";
    }
    if has(Knob::Backend) {
        out += " The backend knob's 1 is the GPU (the reference, 0, runs on the CPU).";
    }
    out
}

/// A variant by name and value, e.g. `dt = 0.5000`.
fn named(v: &Variant) -> String {
    format!("{} = {:.4}", v.knob, v.value)
}

/// Write every output of the tradeoff `r` analysed as `vars` into `dir`.
pub fn write(dir: &Path, r: &Reference, vars: &[Variant]) -> anyhow::Result<Written> {
    let mut files = Vec::new();
    output::write_json(&dir.join("results.json"), &vars)?;
    files.push("results.json".to_string());
    write_csv(&dir.join("results.csv"), vars)?;
    files.push("results.csv".to_string());
    files.extend(charts::error_charts(dir, r, vars)?);
    files.extend(charts::knob_charts(dir, r, vars)?);
    files.extend(convergence::charts(dir, vars)?);
    // (A size knob's heap is another heap, not a cheaper method: `convergence`.)
    let cheapest = vars
        .iter()
        .filter(|v| v.verdict == Verdict::Accurate || v.knob == REFERENCE)
        .filter(|v| !Knob::from_name(&v.knob).is_some_and(Knob::sizes))
        .min_by(|a, b| a.wall_s.total_cmp(&b.wall_s))
        .cloned();
    let mut md = String::new();
    let kinds = estimates::of(r);
    intro(&mut md, r, vars);
    table(&mut md, kinds, vars);
    if let Some(reference) = vars.iter().find(|v| v.knob == REFERENCE) {
        seeds_note(
            &mut md,
            kinds,
            r.azimuths.unwrap_or(0) as f64,
            reference,
            vars,
        );
    }
    measuring_note(&mut md, vars);
    if let Some(c) = &cheapest {
        let _ = writeln!(
            md,
            "\nThe cheapest method within the noise: **{} = {:.4}**, {:.1} s a run, {:.2} times the \
             reference's speed.",
            c.knob, c.value, c.wall_s, c.speedup
        );
    }
    fronts(&mut md, kinds, vars);
    convergence::section(&mut md, vars);
    let _ = writeln!(md);
    for k in kinds {
        let _ = writeln!(md, "![{}]({})", k.name, estimates::chart_file(k));
    }
    output::write_atomic(&dir.join("index.md"), md.as_bytes())?;
    files.push("index.md".to_string());
    Ok(Written { files, cheapest })
}

/// `results.csv`: a row per variant, every field.
fn write_csv(path: &Path, vars: &[Variant]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "knob",
        "value",
        "runs_done",
        "runs_failed",
        "wall_s",
        "measure_s",
        "reference_measure_s",
        "particle_steps",
        "particles_final",
        "speedup",
        "angle_mean_deg",
        "angle_sd_deg",
        "angle_error_deg",
        "angle_standard_error_deg",
        "profile_mean_deg",
        "profile_sd_deg",
        "profile_error_deg",
        "profile_standard_error_deg",
        "standard_error_kind",
        "peak_overlap_ratio",
        "energy_gain",
        "lost_through_walls",
        "verdict",
        "failure",
        "pareto_equal_area",
        "pareto_profile",
    ])?;
    for v in vars {
        let f = |x: f64| format!("{x}");
        w.write_record([
            v.knob.clone(),
            f(v.value),
            v.runs_done.to_string(),
            v.runs_failed.to_string(),
            f(v.wall_s),
            v.measure_s.map_or(String::new(), f),
            v.reference_measure_s.map_or(String::new(), f),
            f(v.particle_steps),
            v.particles_final.map_or(String::new(), f),
            f(v.speedup),
            f(v.equal_area.mean),
            f(v.equal_area.sd),
            f(v.equal_area.error),
            f(v.equal_area.standard_error),
            f(v.profile.mean),
            f(v.profile.sd),
            f(v.profile.error),
            f(v.profile.standard_error),
            v.standard_error_kind.name().to_string(),
            f(v.peak_overlap_ratio),
            // Unknown (not in the runs' result.json): an empty cell.
            v.energy_gain.map_or(String::new(), |g| g.to_string()),
            v.lost_through_walls
                .map_or(String::new(), |n| n.to_string()),
            format!("{:?}", v.verdict).to_lowercase(),
            v.failure.clone().unwrap_or_default(),
            v.pareto_equal_area.to_string(),
            v.pareto_profile.to_string(),
        ])?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    Ok(output::write_atomic(path, &bytes)?)
}

/// The title and what the table holds: the estimates, their standard errors, the verdicts.
fn intro(md: &mut String, r: &Reference, vars: &[Variant]) {
    let (scene, seeds) = (r.scene.display().to_string(), r.seeds);
    let _ = writeln!(md, "# Speed against accuracy: {scene}\n");
    if !r.sets.is_empty() {
        let sets: Vec<String> = r.sets.iter().map(|s| format!("`{s}`")).collect();
        let _ = writeln!(md, "With {} (`--set`).\n", sets.join(", "));
    }
    let _ = writeln!(
        md,
        "`repose tradeoff` over {seeds} fill seeds a variant. Each variant changes one knob from the \
         reference (the scene as given); its error is its seed mean minus the reference's. {} \
         Verdicts: **accurate** within {} \
         standard errors on {}, **biased** beyond, **failed** when a run stopped, \
         an overlap passed {}% of a radius, mechanical energy rose or a particle went through a \
         wall (\"-\": the runs do not record it). Wall time per run on one thread.{}\n",
        se_note(vars),
        super::analysis::ACCURATE_WITHIN_SE,
        if r.drum {
            "the drum's dynamic angle (its one estimate)"
        } else {
            "both estimates (equal-area and profile)"
        },
        100.0 * super::analysis::FAILED_OVERLAP,
        values_note(vars)
    );
}

/// The table: a row per variant, two columns per estimate.
fn table(md: &mut String, kinds: &[estimates::Kind], vars: &[Variant]) {
    let mut head = "| knob | value | runs | wall s | speed-up |".to_string();
    for k in kinds {
        head += &format!(" {} mean +- sd | error +- se |", k.name);
    }
    head += " se | peak overlap | energy gain | lost through a wall | verdict |";
    let columns = head.matches('|').count() - 1;
    let _ = writeln!(md, "{head}\n{}|", "|---".repeat(columns));
    for v in vars {
        let cells: Vec<String> = kinds.iter().map(|k| estimate_cells(&(k.pick)(v))).collect();
        let _ = writeln!(
            md,
            "| {} | {:.4} | {}{} | {:.1} | {:.2} | {} | {} | {:.4} | {} | {} | {:?}{} |",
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
            cells.join(" | "),
            v.standard_error_kind.name(),
            v.peak_overlap_ratio,
            energy_cell(v.energy_gain),
            lost_cell(v.lost_through_walls),
            v.verdict,
            v.failure
                .as_ref()
                .map_or(String::new(), |f| format!(": {}", f.replace('|', "/")))
        );
    }
}

/// What the reference's seeds detect, and what more views leave of the seeds a variant
/// takes.
/// `r` is the reference's variant, `ref_views` its number of views.
fn seeds_note(
    md: &mut String,
    kinds: &[estimates::Kind],
    ref_views: f64,
    r: &Variant,
    vars: &[Variant],
) {
    let each = |f: &dyn Fn(Estimate) -> String| -> String {
        let parts: Vec<String> = kinds
            .iter()
            .map(|k| format!("{} ({})", f((k.pick)(r)), k.name))
            .collect();
        parts.join(" and ")
    };
    let _ = writeln!(
        md,
        "\nWith {} reference seeds the smallest bias this detects is {}; detecting 0.5 deg takes \
         about {} seeds a variant.",
        r.runs_done,
        each(&|e| format!("{:.2} deg", e.detectable)),
        each(&|e| e.seeds_for_half_degree.to_string()),
    );
    // Views against seeds: the most views the azimuths knob measured, and what their
    // seed spread leaves of the seeds 0.5 deg takes (two independent sets, as above:
    // N = (2 sqrt(2 sd^2) / 0.5)^2).
    let most = vars
        .iter()
        .filter(|v| v.knob == "azimuths" && v.runs_done >= 2)
        .max_by(|a, b| a.value.total_cmp(&b.value));
    if let Some(v) = most.filter(|v| v.value > ref_views) {
        let seeds = |sd: f64| (32.0 * sd * sd).ceil();
        let _ = writeln!(
                md,
                "More views do not replace seeds: at {:.0} views a heap's seed-to-seed sd is \
                 {:.2} deg (equal-area) and {:.2} deg (profile), against {:.2} and {:.2} at the \
                 reference's {:.0}, so 0.5 deg still takes about {} and {} seeds a variant: the spread \
                 is the heaps', not the views'.",
                v.value,
                v.equal_area.sd,
                v.profile.sd,
                r.equal_area.sd,
                r.profile.sd,
                ref_views,
                seeds(v.equal_area.sd),
                seeds(v.profile.sd)
            );
    }
}

/// The measuring times of the re-measures against the reference's own.
fn measuring_note(md: &mut String, vars: &[Variant]) {
    let remeasured: Vec<String> = vars
        .iter()
        .filter_map(|v| {
            let (m, o) = v.measure_s.zip(v.reference_measure_s)?;
            Some(format!(
                "{} {:.2} ms (the reference's {:.2})",
                named(v),
                1e3 * m,
                1e3 * o
            ))
        })
        .collect();
    if !remeasured.is_empty() {
        let _ = writeln!(
            md,
            "\nMeasuring a run (the best of three calls) in the re-measures, against the \
             reference's own measuring of the same state: {}.",
            remeasured.join("; ")
        );
    }
}

/// The Pareto fronts, one per estimate, cheapest first.
fn fronts(md: &mut String, kinds: &[estimates::Kind], vars: &[Variant]) {
    for &estimates::Kind {
        name: estimate,
        pick,
        on_front: on,
        ..
    } in kinds
    {
        let mut front: Vec<&Variant> = vars.iter().filter(|v| on(v)).collect();
        front.sort_by(|a, b| a.wall_s.total_cmp(&b.wall_s));
        let list: Vec<String> = front
            .iter()
            .map(|v| {
                format!(
                    "{} ({:.1} s, {:+.2} +- {:.2} deg)",
                    named(v),
                    v.wall_s,
                    pick(v).error,
                    pick(v).standard_error
                )
            })
            .collect();
        let _ = writeln!(
            md,
            "\nThe Pareto front of wall time against |error|, {estimate} (the variants that did \
             not fail and that no other is both as cheap and as close as, cheapest first): {}.",
            list.join("; ")
        );
    }
}
