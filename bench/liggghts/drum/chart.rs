//! The drum's dynamic angle against its speed, both codes, each friction: the seed mean +-
//! its standard error at each speed of the side-by-side runs (`compare`), from repose's
//! result.json and LIGGGHTS's measured frames (renders/, else results/).
//!
//!     cargo run --release --example drum_chart [out.png]   (default docs/drum/speed.png)

use std::path::{Path, PathBuf};

use repose::study::charts::{xy_chart, Series, Style};

const SPEEDS: [u32; 2] = [10, 20];
const FRICTIONS: [&str; 2] = ["0.35", "0.7"];
const SEEDS: u32 = 5;

/// The dynamic angle a run's JSON holds (repose's result.json or measure-drum's).
fn angle(path: &Path) -> Option<f64> {
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    v["drum"]["dynamic"]["angle_deg"]
        .as_f64()
        .or_else(|| v["dynamic"]["angle_deg"].as_f64())
}

/// Mean and standard error of `v` (at least two values).
fn mean_se(v: &[f64]) -> Option<(f64, f64)> {
    if v.len() < 2 {
        return None;
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    Some((m, (var / n).sqrt()))
}

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("docs/drum/speed.png"));
    let mut series = Vec::new();
    for (code, offset) in [("repose", -0.25), ("LIGGGHTS", 0.25)] {
        for mu in FRICTIONS {
            let mut pts = Vec::new();
            for rpm in SPEEDS {
                let v: Vec<f64> = (1..=SEEDS)
                    .filter_map(|s| {
                        let tag = format!("s{s}-rpm{rpm}-mu{mu}");
                        match code {
                            "repose" => angle(
                                &Path::new("renders/bench/repose-drum")
                                    .join(&tag)
                                    .join("result.json"),
                            ),
                            _ => angle(
                                &Path::new("renders/bench/liggghts-drum")
                                    .join(&tag)
                                    .join("frames.json"),
                            )
                            .or_else(|| {
                                angle(
                                    &Path::new("bench/liggghts/drum/results")
                                        .join(format!("{tag}.json")),
                                )
                            }),
                        }
                    })
                    .collect();
                if let Some((m, se)) = mean_se(&v) {
                    println!(
                        "{code:<9} mu_s {mu:<4} {rpm} rpm: {m:.2} +- {se:.2} deg ({} seeds)",
                        v.len()
                    );
                    pts.push((rpm as f64 + offset, m, se));
                }
            }
            series.push(Series {
                label: format!("{code}, mu_s = {mu} (mean +- standard error over seeds)"),
                style: Style::ErrorBars,
                points: pts,
            });
        }
    }
    xy_chart(
        &out,
        "The drum's dynamic angle against its speed (R 40 mm, 756 spheres)",
        "drum speed (rpm)",
        "dynamic angle (deg)",
        &series,
        false,
    )?;
    println!("chart {}", out.display());
    Ok(())
}
