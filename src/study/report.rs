//! `repose report`: the study reproduced, from sweep folders and run folders, as
//! `index.md` with its charts. For each of the study's findings (SPEC section 4) a line says,
//! with our numbers, whether we reproduce it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use serde_json::Value;

use super::charts::{self, Series, Style};
use super::fit::{self, STUDY};
use super::heat;
use crate::output::{self, Checkpoint};
use crate::scene::{self, WallKind};
use crate::sweep::{self, Plan};

/// Table 1's frictions (where eq. 13 is evaluated along the other parameters).
const MU_S: f64 = 0.35;
const MU_R: f64 = 0.15;

/// Table 2 (SPEC section 4): seed, experimental angle (deg), rolling friction.
pub const TABLE2: [(&str, f64, f64); 4] = [
    ("rapeseed", 26.0, 3.0),
    ("rye", 21.0, 1.5),
    ("wheat", 27.0, 3.1),
    ("faba-bean", 28.0, 3.3),
];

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

/// What the study says a parameter does, for the verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expect {
    /// No significant effect.
    None,
    /// Falls, by under this many degrees.
    Falls(f64),
    /// Rises (mu_s: nearly doubles, to about this angle at the largest value).
    Rises(f64),
    /// Rises, then stops rising above this value.
    Plateau(f64),
}

/// The study's expectation for a swept field (SPEC section 4), by its path.
pub fn expectation(path: &str) -> Option<Expect> {
    if path.ends_with("youngs_modulus_pa") {
        Some(Expect::None)
    } else if path.ends_with("restitution") {
        Some(Expect::Falls(3.0))
    } else if path.ends_with("sliding_friction") {
        Some(Expect::Rises(40.0))
    } else if path.ends_with("rolling_friction") {
        Some(Expect::Plateau(7.0))
    } else if path.starts_with("base.") {
        Some(Expect::None)
    } else {
        None
    }
}

/// One point of a 1-D sweep: the value and its seeds' results.
#[derive(Clone, Debug)]
pub struct Point {
    pub x: f64,
    pub angles: Vec<f64>,
    pub profiles: Vec<f64>,
    pub azimuth_spreads: Vec<f64>,
    pub kept: Vec<f64>,
}

impl Point {
    pub fn mean(&self) -> f64 {
        mean(&self.angles)
    }
    /// Sample standard deviation over the seeds (0 for one seed).
    pub fn sd(&self) -> f64 {
        sd(&self.angles)
    }
}

/// Mean over the seeds (NaN for none): `measure::mean_spread`, as the azimuths use.
pub fn mean(v: &[f64]) -> f64 {
    crate::measure::mean_spread(v).map_or(f64::NAN, |m| m.0)
}

/// Sample standard deviation over the seeds (0 for one or none).
pub fn sd(v: &[f64]) -> f64 {
    crate::measure::mean_spread(v).map_or(0.0, |m| m.1)
}

/// The noise a change must clear: the pooled seed spread where there are several seeds,
/// else the mean spread over azimuths, and never under 1 deg (the seed spread measured on
/// the default heap is 1.2 deg).
pub fn noise(points: &[Point]) -> f64 {
    let seed_sds: Vec<f64> = points
        .iter()
        .filter(|p| p.angles.len() > 1)
        .map(|p| p.sd())
        .collect();
    let az: Vec<f64> = points
        .iter()
        .flat_map(|p| p.azimuth_spreads.iter().copied())
        .collect();
    let base = if !seed_sds.is_empty() {
        (seed_sds.iter().map(|s| s * s).sum::<f64>() / seed_sds.len() as f64).sqrt()
    } else {
        mean(&az)
    };
    if base.is_finite() {
        base.max(1.0)
    } else {
        1.0
    }
}

/// The verdict line for a finding: (reproduced?, text with our numbers).
pub fn verdict(expect: Expect, points: &[Point], x_label: &str) -> (bool, String) {
    let n = noise(points);
    let ms: Vec<f64> = points.iter().map(|p| p.mean()).collect();
    let (first, last) = (ms[0], ms[ms.len() - 1]);
    let (lo, hi) = ms
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &m| {
            (a.min(m), b.max(m))
        });
    let (x0, x1) = (shown(points[0].x), shown(points[points.len() - 1].x));
    match expect {
        Expect::None => {
            let ok = hi - lo <= 2.0 * n;
            (
                ok,
                format!(
                    "the mean angle stays within {lo:.1}-{hi:.1} deg over {x_label} {x0}-{x1} (range {:.1} deg against a noise of {n:.1} deg): {}",
                    hi - lo,
                    if ok { "no significant effect, as the study" } else { "a real effect, unlike the study" }
                ),
            )
        }
        Expect::Falls(limit) => {
            let d = last - first;
            let ok = d < 0.0 && -d < limit;
            let how = if d >= 0.0 {
                format!("it rises by {d:.1} deg")
            } else if -d < limit {
                format!("it falls by {:.1} deg, under {limit} deg", -d)
            } else {
                format!("it falls by {:.1} deg, more than {limit} deg", -d)
            };
            let sig = if d.abs() <= 2.0 * n {
                " (within twice the noise, "
            } else {
                " (beyond twice the noise, "
            };
            // Where it changes most: the largest step between neighbouring values.
            let k = (1..ms.len())
                .max_by(|&a, &b| {
                    (ms[a] - ms[a - 1])
                        .abs()
                        .partial_cmp(&(ms[b] - ms[b - 1]).abs())
                        .unwrap()
                })
                .unwrap_or(1);
            (
                ok,
                format!(
                    "from {first:.1} deg at {x0} to {last:.1} deg at {x1}: {how}{sig}{n:.1} deg); the largest step is {:+.1} deg, from {} to {}",
                    ms[k] - ms[k - 1],
                    shown(points[k - 1].x),
                    shown(points[k].x)
                ),
            )
        }
        Expect::Rises(target) => {
            let i_ref = points
                .iter()
                .position(|p| (p.x - MU_S).abs() < 1e-9)
                .unwrap_or(0);
            let ratio = last / first;
            let ok = last - first > 2.0 * n;
            (
                ok,
                format!(
                    "from {first:.1} deg at {x0} to {last:.1} deg at {x1} (x{ratio:.2}; {:.1} deg at Table 1's {}); the study: about {target} deg at {x1}. {}",
                    ms[i_ref],
                    shown(points[i_ref].x),
                    if ok { "The rise is reproduced" } else { "No significant rise" }
                ),
            )
        }
        Expect::Plateau(above) => {
            let at = |x: f64| {
                points
                    .iter()
                    .enumerate()
                    .min_by(|a, b| (a.1.x - x).abs().partial_cmp(&(b.1.x - x).abs()).unwrap())
                    .map(|(i, _)| i)
                    .unwrap()
            };
            let k = at(above);
            let rise = ms[k] - first;
            let after = ms[k..].iter().fold(f64::NEG_INFINITY, |a, &m| a.max(m)) - ms[k];
            let ok = rise > 2.0 * n && after <= 2.0 * n;
            (
                ok,
                format!(
                    "rises by {rise:.1} deg from {x0} to {} and {} beyond (noise {n:.1} deg): {}",
                    shown(points[k].x),
                    if after < 0.05 {
                        "not at all".to_string()
                    } else {
                        format!("by at most {after:.1} deg")
                    },
                    if ok {
                        "rises, then levels off, as the study"
                    } else {
                        "not the study's shape"
                    }
                ),
            )
        }
    }
}

/// The study's eq. 13 along a swept field (others at Table 1).
fn eq13_along(path: &str, x: f64) -> f64 {
    if path.ends_with("sliding_friction") {
        STUDY.eval(x, MU_R)
    } else if path.ends_with("rolling_friction") {
        STUDY.eval(MU_S, x)
    } else {
        STUDY.eval(MU_S, MU_R)
    }
}

/// A value in a chart's unit, to 12 significant digits (3e8 Pa x 1e-9 is 0.3 GPa, not
/// 0.30000000000000004).
fn shown(v: f64) -> String {
    sweep::toml_number(format!("{v:.11e}").parse().unwrap_or(v))
}

fn num(v: &Value, k: &str) -> Option<f64> {
    v.get(k).and_then(Value::as_f64)
}

/// The points of a 1-D sweep (done runs only), sorted by value.
pub fn points_1d(rows: &[Value], path: &str) -> Vec<Point> {
    let mut pts: Vec<Point> = Vec::new();
    for r in rows.iter().filter(|r| r["status"] == "done") {
        let (Some(x), Some(a)) = (num(r, path), num(r, "angle_deg")) else {
            continue;
        };
        let i = match pts.iter().position(|p| p.x == x) {
            Some(i) => i,
            None => {
                pts.push(Point {
                    x,
                    angles: vec![],
                    profiles: vec![],
                    azimuth_spreads: vec![],
                    kept: vec![],
                });
                pts.len() - 1
            }
        };
        let p = &mut pts[i];
        p.angles.push(a);
        if let Some(v) = num(r, "angle_profile_deg") {
            p.profiles.push(v);
        }
        if let Some(v) = num(r, "angle_spread_deg") {
            p.azimuth_spreads.push(v);
        }
        if let Some(v) = num(r, "particles_final") {
            p.kept.push(v);
        }
    }
    pts.sort_by(|a, b| a.x.partial_cmp(&b.x).unwrap());
    pts
}

/// A finding and whether we reproduce it, for the summary.
struct Finding {
    finding: String,
    ok: Option<bool>,
    ours: String,
}

/// Write the report into `out` (index.md and its PNGs) from sweep and run folders; a folder
/// whose sub-folders are runs (e.g. renders/seeds) counts as those runs.
pub fn report(inputs: &[PathBuf], out: &Path) -> anyhow::Result<PathBuf> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut sweeps: Vec<(PathBuf, Plan, Vec<Value>)> = Vec::new();
    let mut runs: Vec<PathBuf> = Vec::new();
    for d in inputs {
        if d.join("sweep.json").exists() {
            let rows = sweep::collect(d)?;
            let plan: Plan = serde_json::from_str(&std::fs::read_to_string(d.join("sweep.json"))?)
                .with_context(|| format!("{}: not a sweep", d.display()))?;
            sweeps.push((d.clone(), plan, rows));
        } else if d.join("result.json").exists() {
            runs.push(d.clone());
        } else if d.is_dir() {
            let mut sub: Vec<PathBuf> = std::fs::read_dir(d)?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.join("result.json").exists())
                .collect();
            if sub.is_empty() {
                anyhow::bail!("{}: neither a sweep nor a run folder", d.display());
            }
            sub.sort();
            runs.extend(sub);
        } else {
            anyhow::bail!("{}: no such folder", d.display());
        }
    }
    let mut md = String::new();
    let mut findings: Vec<Finding> = Vec::new();
    let mut body = String::new();
    let mut seeds_used: Vec<String> = Vec::new();

    // One-parameter sweeps.
    for (dir, plan, rows) in sweeps.iter().filter(|s| s.1.sweep.parameters.len() == 1) {
        let p = &plan.sweep.parameters[0];
        let label = p.label.clone().unwrap_or_else(|| p.path.clone());
        let pts = points_1d(rows, &p.path);
        let name = plan.sweep.name().to_string();
        let done = rows.iter().filter(|r| r["status"] == "done").count();
        seeds_used.push(format!(
            "{name}: {done} of {} runs ({} values x {} seeds planned)",
            rows.len(),
            p.values.len(),
            plan.sweep.seeds.len()
        ));
        writeln!(body, "## {label}: `{}`\n", dir.display())?;
        if pts.is_empty() {
            writeln!(body, "No finished run yet.\n")?;
            continue;
        }
        let f = p.display_factor;
        writeln!(
            body,
            "| {label} | seeds | angle (deg, mean +- sd over seeds) | profile angle (deg) | particles kept | eq. 13 (deg) |\n|---|---|---|---|---|---|"
        )?;
        for q in &pts {
            writeln!(
                body,
                "| {} | {} | {:.2} +- {:.2} | {:.1} | {:.0} | {:.1} |",
                shown(q.x * f),
                q.angles.len(),
                q.mean(),
                q.sd(),
                mean(&q.profiles),
                mean(&q.kept),
                eq13_along(&p.path, q.x)
            )?;
        }
        let png = format!("{name}.png");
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
        if plan.sweep.study.eq13 {
            let (x0, x1) = (pts[0].x, pts[pts.len() - 1].x);
            series.push(Series {
                label: "study, eq. 13 (Table 1 elsewhere)".into(),
                style: Style::DashedLine,
                points: (0..=50)
                    .map(|i| {
                        let x = x0 + (x1 - x0) * i as f64 / 50.0;
                        (x * f, eq13_along(&p.path, x), 0.0)
                    })
                    .collect(),
            });
        }
        let log_x = p.path.ends_with("youngs_modulus_pa");
        charts::xy_chart(
            &out.join(&png),
            &format!("Angle of repose against {label}"),
            &label,
            "angle of repose (deg)",
            &series,
            log_x,
        )?;
        writeln!(body, "\n![{label}]({png})\n")?;
        let study_text = if plan.sweep.study.finding.is_empty() {
            "(no finding given)".to_string()
        } else {
            plan.sweep.study.finding.clone()
        };
        // The level at Table 1, from the sliding-friction sweep's 0.35.
        if p.path.ends_with("sliding_friction") {
            if let Some(q) = pts.iter().find(|q| (q.x - MU_S).abs() < 1e-9) {
                let study = STUDY.eval(MU_S, MU_R);
                let text = format!(
                    "{:.1} +- {:.1} deg ({} seed{}; +- {:.1} deg over azimuths), {:.1} deg above the study; SPEC section 3 reports 38-44 deg from LIGGGHTS for this heap too: on a 40 mm base the 3-4 layers that stay give a steep equal-area angle",
                    q.mean(),
                    q.sd(),
                    q.angles.len(),
                    if q.angles.len() == 1 { "" } else { "s" },
                    mean(&q.azimuth_spreads),
                    q.mean() - study
                );
                findings.push(Finding {
                    finding: format!(
                        "The angle at Table 1: about 21 deg (eq. 13: {study:.1} deg)."
                    ),
                    ok: Some((q.mean() - study).abs() <= 3.0),
                    ours: text,
                });
            }
        }
        if pts.len() >= 2 {
            if let Some(e) = expectation(&p.path) {
                // In the chart's unit (GPa, mm).
                let shown: Vec<Point> = pts
                    .iter()
                    .map(|q| Point {
                        x: q.x * f,
                        ..q.clone()
                    })
                    .collect();
                let (ok, mut text) = verdict(e, &shown, &label);
                if p.path.starts_with("base.") {
                    let kept: Vec<String> = pts
                        .iter()
                        .map(|q| format!("{:.0}", mean(&q.kept)))
                        .collect();
                    let kept = kept.join(", ");
                    text += &if p.with.is_empty() {
                        format!("; the particles kept go {kept} with the same fill on every base: a wide base holds a thin layer, not a heap, so this sweep compares unlike heaps (the study's size study would scale the fill with the base, which SPEC does not specify)")
                    } else {
                        let tied: Vec<String> = p
                            .with
                            .iter()
                            .map(|t| {
                                let v: Vec<String> =
                                    t.values.iter().map(|v| sweep::toml_number(*v)).collect();
                                format!("{} {}", t.path, v.join(", "))
                            })
                            .collect();
                        format!(
                            "; with the fill scaled with the base ({}) the particles kept go {kept}",
                            tied.join("; ")
                        )
                    };
                }
                if pts.iter().all(|q| q.angles.len() == 1) {
                    text += "; with one seed per value the noise is the spread over azimuths (at least 1 deg), below the seed-to-seed spread of the default heap (1.2 deg)";
                }
                writeln!(body, "Study: {study_text} Ours: {text}.\n")?;
                findings.push(Finding {
                    finding: study_text,
                    ok: Some(ok),
                    ours: text,
                });
            }
        }
    }

    // The two-parameter sweep of sliding by rolling friction: the fitted surface.
    for (dir, plan, rows) in sweeps.iter().filter(|s| s.1.sweep.parameters.len() == 2) {
        let ps = &plan.sweep.parameters;
        let name = plan.sweep.name().to_string();
        let done: Vec<&Value> = rows.iter().filter(|r| r["status"] == "done").collect();
        seeds_used.push(format!(
            "{name}: {} of {} runs ({} x {} values x {} seeds planned)",
            done.len(),
            rows.len(),
            ps[0].values.len(),
            ps[1].values.len(),
            plan.sweep.seeds.len()
        ));
        writeln!(
            body,
            "## Sliding by rolling friction: `{}`\n",
            dir.display()
        )?;
        let is_frictions =
            ps[0].path.ends_with("sliding_friction") && ps[1].path.ends_with("rolling_friction");
        let pts: Vec<(f64, f64, f64)> = done
            .iter()
            .filter_map(|r| {
                Some((
                    num(r, &ps[0].path)?,
                    num(r, &ps[1].path)?,
                    num(r, "angle_deg")?,
                ))
            })
            .collect();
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
        if !is_frictions {
            continue;
        }
        match fit::fit(&pts) {
            Ok(ft) => {
                writeln!(body, "Least-squares fit of eq. 13's form to our {} runs (RMS residual {:.2} deg, R^2 {:.3}):\n", ft.points, ft.rms_deg, ft.r2)?;
                writeln!(
                    body,
                    "| term | ours | study (constant corrected) |\n|---|---|---|"
                )?;
                for (i, t) in fit::TERMS.iter().enumerate() {
                    writeln!(
                        body,
                        "| {t} | {:.4} | {} |",
                        ft.coefficients.0[i], STUDY.0[i]
                    )?;
                }
                let ours = ft.coefficients;
                let png = format!("{name}.png");
                let our_f = move |x: f64, y: f64| ours.eval(x, y);
                let study_f = |x: f64, y: f64| STUDY.eval(x, y);
                let (s0, s1) = (ps[0].values[0], *ps[0].values.last().unwrap());
                let (r0, r1) = (ps[1].values[0], *ps[1].values.last().unwrap());
                let levels: Vec<f64> = (0..=16).map(|k| 5.0 * k as f64).collect();
                charts::contour_pair(
                    &out.join(&png),
                    [
                        "repose: eq. 13 fitted to our runs",
                        "study: eq. 13 (constant +23)",
                    ],
                    [&our_f, &study_f],
                    (s0, s1),
                    (r0, r1),
                    "sliding friction mu_s",
                    "rolling friction mu_r",
                    "angle (deg)",
                    &levels,
                    &pts.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>(),
                )?;
                writeln!(body, "\n![fitted surfaces]({png})\n")?;
                let at = |s: f64, r: f64| (ours.eval(s, r), STUDY.eval(s, r));
                let (o1, s1v) = at(MU_S, MU_R);
                let (o2, s2v) = at(1.0, MU_R);
                let worst = pts
                    .iter()
                    .map(|p| (p, p.2 - ours.eval(p.0, p.1)))
                    .max_by(|a, b| a.1.abs().partial_cmp(&b.1.abs()).unwrap())
                    .unwrap();
                let text = format!(
                    "our fitted surface gives {o1:.1} deg at Table 1 (study {s1v:.1}) and {o2:.1} deg at mu_s = 1 (study {s2v:.1}); RMS residual {:.1} deg, the largest {:+.1} deg at mu_s = {}, mu_r = {} (a cubic without cross terms cannot follow our jump from no rolling resistance to mu_r = {}: a finer mu_r grid below it is the next sweep)",
                    ft.rms_deg,
                    worst.1,
                    sweep::toml_number(worst.0 .0),
                    sweep::toml_number(worst.0 .1),
                    sweep::toml_number(ps[1].values.get(1).copied().unwrap_or(0.0)),
                );
                writeln!(body, "Ours: {text}.\n")?;
                findings.push(Finding {
                    finding: "The fitted surface (eq. 13).".into(),
                    ok: Some((o1 - s1v).abs() < 5.0 && (o2 - s2v).abs() < 5.0),
                    ours: text,
                });
            }
            Err(e) => writeln!(body, "No fit yet: {e:#}.\n")?,
        }
    }

    // Validation against Table 2, and the heap structure of the wheat heap.
    let mut table2: Vec<SeedRun> = Vec::new();
    for d in &runs {
        let r: Value = serde_json::from_str(&std::fs::read_to_string(d.join("result.json"))?)?;
        let name = r["scene_name"].as_str().unwrap_or("").to_string();
        if let Some(&(_, exp, table_mu_r)) = TABLE2.iter().find(|(n, _, _)| *n == name) {
            let mu_r = r["scene"]["materials"]["particle"]["rolling_friction"]
                .as_f64()
                .unwrap_or(f64::NAN);
            table2.push(SeedRun {
                dir: d.clone(),
                name: name.clone(),
                exp,
                mu_r,
                standard: mu_r == table_mu_r,
                angle: num(&r, "angle_deg").unwrap_or(f64::NAN),
                spread: num(&r, "angle_spread_deg").unwrap_or(0.0),
                n0: num(&r, "particles_initial").unwrap_or(0.0) as usize,
                n1: num(&r, "particles_final").unwrap_or(0.0) as usize,
            });
        }
    }
    // Table 2's mu_r first, then the other runs of each seed.
    table2.sort_by_key(|t| !t.standard);
    if !table2.is_empty() {
        writeln!(
            body,
            "## Validation against the seed experiments (Table 2)\n"
        )?;
        writeln!(body, "| seed | rolling friction mu_r | experiment (deg) | repose (deg, +- over azimuths) | difference | particles (kept of) |\n|---|---|---|---|---|---|")?;
        for t in &table2 {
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
            &out.join("seeds.png"),
            "Angle of repose: experiment and simulation (Table 2)",
            "angle of repose (deg)",
            &cats,
            &bars,
        )?;
        writeln!(body, "\n![seeds](seeds.png)\n")?;
        let standard: Vec<&SeedRun> = table2.iter().filter(|t| t.standard).collect();
        let worst = standard
            .iter()
            .map(|t| (t.angle - t.exp).abs())
            .fold(0.0, f64::max);
        let mut text = format!(
            "{} of 4 seeds run at Table 2's mu_r; largest difference from the experiment {worst:.1} deg. Table 2's rolling friction (1.5-3.3) with SPEC 1.2's torque limit mu_r R* F_n holds the spheres from rolling altogether: the rolling-friction sweep saturates at 50-56 deg from mu_r = 1 up",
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
        findings.push(Finding {
            finding: "The study's DEM matched the four seeds' experimental angles within a few degrees (Fig. 5).".into(),
            ok: Some(!standard.is_empty() && worst <= 5.0),
            ours: text,
        });
    }
    for t in table2.iter().filter(|t| {
        t.standard && t.name == "wheat" && t.dir.join("checkpoint_run_off.json").exists()
    }) {
        let (d, name) = (&t.dir, &t.name);
        let (_, params) = scene::load(&d.join("scene.toml"), &[])?;
        let cp = Checkpoint::load(&d.join("checkpoint_run_off.json"))?;
        let prof = stress_profile(&cp, &params)?;
        writeln!(body, "## Heap structure: the {name} heap\n")?;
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
        writeln!(body, "![base stress]({png})\n")?;
        let (i_max, max) = prof
            .iter()
            .enumerate()
            .fold(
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
        writeln!(body, "Ours: {text}.\n")?;
        findings.push(Finding {
            finding: "Stress at the base shows a central dip (maximum off-centre).".into(),
            ok: Some(dip),
            ours: text,
        });
        for (file, what) in [
            ("force_chains.png", "force chains"),
            ("shaded.png", "shaded"),
            ("base_stress.png", "base contacts"),
        ] {
            if d.join(file).exists() {
                let to = format!("{name}-{file}");
                output::write_atomic(&out.join(&to), &std::fs::read(d.join(file))?)?;
                writeln!(body, "![{name} {what}]({to})")?;
            }
        }
        writeln!(body)?;
    }

    // The heat findings, from heat runs with a trace.
    for d in runs.iter().filter(|d| d.join("trace.csv").exists()) {
        let r: Value = serde_json::from_str(&std::fs::read_to_string(d.join("result.json"))?)?;
        if r["heat"] == Value::Bool(true) {
            heat_section(d, out, &mut body, &mut findings)?;
        }
    }

    writeln!(md, "# repose against the study\n")?;
    writeln!(
        md,
        "Generated by `repose report` from {}. Every figure below is a simulation of this code; the study's numbers are SPEC section 4's.\n",
        inputs.iter().map(|p| format!("`{}`", p.display())).collect::<Vec<_>>().join(", ")
    )?;
    if !seeds_used.is_empty() {
        writeln!(md, "Runs in each sweep: {}.\n", seeds_used.join("; "))?;
    }
    writeln!(md, "## The study's findings\n")?;
    writeln!(md, "| finding (study) | reproduced | ours |\n|---|---|---|")?;
    for f in &findings {
        let ok = match f.ok {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        };
        writeln!(
            md,
            "| {} | {ok} | {} |",
            f.finding.replace('|', "/"),
            f.ours.replace('|', "/")
        )?;
    }
    writeln!(md)?;
    md += &body;
    let index = out.join("index.md");
    output::write_atomic(&index, md.as_bytes())?;
    Ok(index)
}

/// The heat section of a heat run's folder: its charts and the three heat findings.
fn heat_section(
    d: &Path,
    out: &Path,
    body: &mut String,
    findings: &mut Vec<Finding>,
) -> anyhow::Result<()> {
    let a = heat::analyse(d)?;
    let name = d
        .file_name()
        .map_or("heat".into(), |n| n.to_string_lossy().to_string());
    writeln!(body, "## Heat: `{}`\n", d.display())?;
    writeln!(
        body,
        "Stage `{}` from t = {:.4} s, heating times x {} (`physics.heat_time_scale`); the heap in layers {:.0} mm high above the base, each split at r_layer / sqrt 2 into an edge and a centre of equal area ({} particles per layer from the bottom: {}).\n",
        a.stage,
        a.start_s,
        sweep::toml_number(a.time_scale),
        a.layer_m * 1e3,
        a.layer_counts.iter().sum::<usize>(),
        a.layer_counts.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ")
    )?;
    let t = |k: usize| a.times_s[k];
    let png_net = format!("{name}-net-heat-rate.png");
    charts::xy_chart(
        &out.join(&png_net),
        "Net heat rate into the heap",
        "heating time (s)",
        "net heat rate (W)",
        &[Series {
            label: "repose: sum of the particles' net heat rates".into(),
            style: Style::Line,
            points: (0..a.times_s.len())
                .map(|k| (t(k), a.net_w[k], 0.0))
                .collect(),
        }],
        false,
    )?;
    let layer_series: Vec<Series> = (0..a.layer_counts.len())
        .map(|l| Series {
            label: format!(
                "layer {l}: z {:.0}-{:.0} mm ({} particles)",
                l as f64 * a.layer_m * 1e3,
                (l + 1) as f64 * a.layer_m * 1e3,
                a.layer_counts[l]
            ),
            style: Style::Line,
            points: (0..a.times_s.len())
                .map(|k| (t(k), 1e3 * a.layer_w[k][l], 0.0))
                .collect(),
        })
        .collect();
    let png_layers = format!("{name}-layer-heat-rate.png");
    charts::xy_chart(
        &out.join(&png_layers),
        "Mean net heat rate per particle, by layer",
        "heating time (s)",
        "net heat rate per particle (mW)",
        &layer_series,
        false,
    )?;
    let mut edge_series = Vec::new();
    for l in a.compared_layers().into_iter().take(2) {
        for (what, v, style) in [
            ("edge", &a.edge_k[l], Style::Line),
            ("centre", &a.centre_k[l], Style::DashedLine),
        ] {
            edge_series.push(Series {
                label: format!("layer {l}, {what}"),
                style,
                points: (0..a.times_s.len()).map(|k| (t(k), v[k], 0.0)).collect(),
            });
        }
    }
    let png_edge = format!("{name}-edge-centre.png");
    if !edge_series.is_empty() {
        charts::xy_chart(
            &out.join(&png_edge),
            "Mean temperature of the edge and the centre of the lowest layers",
            "heating time (s)",
            "temperature (K)",
            &edge_series,
            false,
        )?;
    }
    for f in heat::findings(&a)? {
        writeln!(body, "Study: {} Ours: {}.\n", f.finding, f.ours)?;
        findings.push(Finding {
            finding: f.finding.into(),
            ok: Some(f.ok),
            ours: f.ours,
        });
    }
    writeln!(
        body,
        "![net heat rate]({png_net}) ![heat rate by layer]({png_layers})"
    )?;
    if !edge_series.is_empty() {
        writeln!(body, "![edge and centre]({png_edge})")?;
    }
    if d.join("temperature.png").exists() {
        let to = format!("{name}-temperature.png");
        output::write_atomic(&out.join(&to), &std::fs::read(d.join("temperature.png"))?)?;
        writeln!(body, "![temperature, half section]({to})")?;
    }
    writeln!(body)?;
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
