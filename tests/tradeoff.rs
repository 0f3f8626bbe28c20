//! `repose tradeoff`: the statistics and verdicts against hand-computed values, and the
//! command end to end on the tiny heap (reference runs that are the scene's to the bit,
//! every output written, resume, a changed tradeoff refused, a knob added later).

mod common;
use common::files::{repose, show, temp_dir, text};
use repose::tradeoff::analysis::{estimate, verdict, Verdict};

/// Reference 40, 41, 42 (mean 41, sd 1): a variant shifted by 3 has error 3 with standard
/// error sqrt(1/3 + 1/3) = 0.8165, beyond two of them: biased; shifted by 0.5, accurate.
#[test]
fn errors_and_verdicts_from_the_seed_spread() {
    let r = [40.0, 41.0, 42.0];
    let far = estimate(&[43.0, 44.0, 45.0], &r);
    assert!((far.error - 3.0).abs() < 1e-12);
    assert!((far.standard_error - (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
    assert!((far.detectable - 2.0 * (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
    // 0.5 deg at two standard errors: N = (2 sqrt(1 + 1) / 0.5)^2 = 32.
    assert_eq!(far.seeds_for_half_degree, 32.0);
    let near = estimate(&[40.5, 41.5, 42.5], &r);
    let same = estimate(&r, &r);
    assert_eq!(verdict(&far, &same, false, 0.01), Verdict::Biased);
    assert_eq!(verdict(&near, &same, false, 0.01), Verdict::Accurate);
    assert_eq!(verdict(&near, &far, false, 0.01), Verdict::Biased);
    assert_eq!(verdict(&near, &same, true, 0.01), Verdict::Failed);
    assert_eq!(verdict(&near, &same, false, 0.06), Verdict::Failed);
}

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn tradeoff_runs_resumes_and_reports_on_the_tiny_heap() {
    let dir = temp_dir("tradeoff");
    let out = dir.join("t");
    let out_s = out.to_str().unwrap();
    let args = [
        "tradeoff",
        "tests/data/tiny-heap.toml",
        "--seeds",
        "2",
        "--knobs",
        "dt",
        "--quiet",
        "--out",
        out_s,
    ];
    let o = repose(&args);
    assert!(o.status.success(), "{}", show(&o));
    for f in [
        "index.md",
        "results.csv",
        "results.json",
        "tradeoff.json",
        "tradeoff_equal_area.png",
        "tradeoff_profile.png",
        "knob_dt.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing: {}", show(&o));
    }
    let rows = json(&out.join("results.json"));
    let rows = rows.as_array().unwrap();
    // The reference, then the dt fractions above the scene's 0.2: 0.3, 0.5, 0.7, 0.9.
    let knobs: Vec<(&str, f64)> = rows
        .iter()
        .map(|r| (r["knob"].as_str().unwrap(), r["value"].as_f64().unwrap()))
        .collect();
    assert_eq!(knobs[0].0, "reference");
    assert!((knobs[0].1 - 0.2).abs() < 1e-9, "{knobs:?}");
    let dts: Vec<f64> = knobs[1..].iter().map(|k| k.1).collect();
    assert_eq!(dts, vec![0.3, 0.5, 0.7, 0.9]);
    assert_eq!(rows[0]["equal_area"]["error"].as_f64().unwrap(), 0.0);
    // A larger step runs fewer steps: cheaper per run.
    let steps = |r: &serde_json::Value| r["particle_steps"].as_f64().unwrap();
    assert!(steps(&rows[4]) < 0.5 * steps(&rows[0]), "{rows:?}");

    // The reference's seed 1 is the scene itself at seed 1, to the bit.
    let one = dir.join("one");
    let o1 = repose(&[
        "run",
        "tests/data/tiny-heap.toml",
        "--set",
        "simulation.seed=1",
        "--set",
        "render.stills=[]",
        "--set",
        "render.video=[]",
        "--out",
        one.to_str().unwrap(),
    ]);
    assert!(o1.status.success(), "{}", show(&o1));
    let refs = json(&out.join("reference/results.json"));
    let seed1 = refs
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["seed"] == 1)
        .unwrap();
    let alone = json(&one.join("result.json"));
    assert_eq!(seed1["angle_deg"], alone["angle_deg"]);
    assert_eq!(seed1["steps"], alone["steps"]);

    // Again: nothing is run twice.
    let o2 = repose(&args);
    assert!(o2.status.success(), "{}", show(&o2));
    let stdout = text(&o2.stdout);
    assert!(stdout.contains("0 run now"), "{stdout}");
    assert!(
        !stdout.contains("1 run now") && !stdout.contains("2 run now"),
        "{stdout}"
    );
    // Another tradeoff into the same folder is refused.
    let mut three = args;
    three[3] = "3";
    let o3 = repose(&three);
    assert!(!o3.status.success(), "{}", show(&o3));
    assert!(
        text(&o3.stderr).contains("another tradeoff"),
        "{}",
        show(&o3)
    );
    // The same tradeoff may gain a knob: the skin, which moves no result.
    let mut skin = args;
    skin[5] = "skin";
    let o4 = repose(&skin);
    assert!(o4.status.success(), "{}", show(&o4));
    let kept = json(&out.join("tradeoff.json"));
    assert_eq!(kept["knobs"], serde_json::json!(["dt", "skin"]));
    let rows = json(&out.join("results.json"));
    let skins: Vec<&serde_json::Value> = rows
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["knob"] == "skin")
        .collect();
    assert_eq!(skins.len(), 4);
    for r in skins {
        assert_eq!(r["equal_area"]["error"].as_f64(), Some(0.0), "{r}");
        assert_eq!(r["profile"]["error"].as_f64(), Some(0.0), "{r}");
    }
}
