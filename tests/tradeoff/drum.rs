//! `repose tradeoff` on a drum: its one estimate, the dynamic angle, judged alone (no
//! profile angle that a drum never measures), its charts and table by that name, and the
//! re-measure knobs refused with the reason.

use super::common::files::{repose, show, temp_dir};
use super::json;

#[test]
fn a_drum_tradeoff_judges_its_dynamic_angle_alone() {
    let dir = temp_dir("tradeoff-drum");
    let out = dir.join("t");
    let out_s = out.to_str().unwrap();
    // The tiny drum at half its Rayleigh time: the dt knob's 0.7 and 0.9 beside it.
    let o = repose(&[
        "tradeoff",
        "tests/data/tiny-drum.toml",
        "--set",
        "simulation.dt_rayleigh=0.5",
        "--seeds",
        "2",
        "--knobs",
        "dt",
        "--jobs",
        "2",
        "--quiet",
        "--out",
        out_s,
    ]);
    assert!(o.status.success(), "{}", show(&o));
    for f in [
        "index.md",
        "results.csv",
        "tradeoff_dynamic.png",
        "knob_dt.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing: {}", show(&o));
    }
    for f in ["tradeoff_equal_area.png", "tradeoff_profile.png"] {
        assert!(!out.join(f).exists(), "{f} drawn for a drum");
    }
    let md = std::fs::read_to_string(out.join("index.md")).unwrap();
    assert!(md.contains("| dynamic mean +- sd | error +- se |"), "{md}");
    assert!(!md.contains("profile"), "{md}");
    let rows = json(&out.join("results.json"));
    let rows = rows.as_array().unwrap();
    let values: Vec<f64> = rows.iter().map(|r| r["value"].as_f64().unwrap()).collect();
    assert_eq!(values.len(), 3, "{rows:?}");
    assert!((values[0] - 0.5).abs() < 1e-9 && (values[2] - 0.9).abs() < 1e-9);
    for r in rows {
        let angle = r["equal_area"]["mean"].as_f64().unwrap();
        // The dynamic angle of a bed of 100 spheres turning at 30 rpm: tens of degrees.
        assert!((10.0..60.0).contains(&angle), "{r}");
        // No profile angle to judge it on: NaN, serialised as null.
        assert!(r["profile"]["mean"].is_null(), "{r}");
    }
    // Judged on the profile angle it lacks, the reference (its own error 0) would be biased.
    assert_eq!(rows[0]["verdict"], "accurate", "{:?}", rows[0]);
    // A re-measure needs a last state that holds the angle; a drum's is over its frames.
    let o = repose(&[
        "tradeoff",
        "tests/data/tiny-drum.toml",
        "--knobs",
        "pixel",
        "--out",
        dir.join("p").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", show(&o));
    assert!(
        show(&o).contains("--knobs pixel: a drum's dynamic angle is measured over the frames"),
        "{}",
        show(&o)
    );
}
