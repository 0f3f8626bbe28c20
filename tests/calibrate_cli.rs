//! `repose calibrate` on the 60-particle heap (tests/data/tiny-heap.toml, 0.3 s a run): the
//! angle a known sliding friction gives over the seeds is calibrated back to that friction,
//! within the reported 95% interval; the calibration resumes with nothing run again and the
//! same answer; its folder refuses another calibration; a target out of reach stops after
//! the range's ends; one target with two fields is refused before any run.

use std::path::Path;

use serde_json::Value;

mod common;
use common::files::{repose, show, temp_dir, text};

const SCENE: &str = "tests/data/tiny-heap.toml";
const FRICTION: &str = "materials.particle.sliding_friction";

/// The seed-mean equal-area angle of the tiny heap at sliding friction `mu`, seeds 1-3.
fn angle_at(mu: f64, dir: &Path) -> f64 {
    let mut sum = 0.0;
    for seed in 1..=3 {
        let out = dir.join(format!("known-{seed}"));
        let o = repose(&[
            "run",
            SCENE,
            "--set",
            &format!("{FRICTION}={mu}"),
            "--set",
            &format!("simulation.seed={seed}"),
            "--set",
            "render.stills=[]",
            "--set",
            "render.video=[]",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", show(&o));
        let r: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap())
                .unwrap();
        sum += r["angle_deg"].as_f64().unwrap();
    }
    sum / 3.0
}

fn calibrate(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "calibrate",
        SCENE,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    repose(&args)
}

fn record(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap()).unwrap()
}

#[test]
fn a_known_friction_is_found_again_from_the_angle_it_gives() {
    let dir = temp_dir("calibrate");
    // 0.2: on the rising part of the tiny heap's response (37 deg at 0.05, 47 past 0.3).
    let target = angle_at(0.2, &dir);
    let out = dir.join("cal");
    let t = format!("{target}");
    let args = [
        "--target-angle",
        &t,
        "--vary",
        FRICTION,
        "--range",
        "0.05..0.5",
    ];
    let o = calibrate(&out, &args);
    assert!(o.status.success(), "{}", show(&o));
    let rec = record(&out);
    assert_eq!(rec["status"], "done");
    let a = &rec["answer"];
    let [lo, hi] = [0, 1].map(|k| a["interval_95"][0][k].as_f64().unwrap());
    assert!(
        lo <= 0.2 && 0.2 <= hi,
        "0.2 outside the 95% interval {lo}..{hi}: {a}"
    );
    assert!(hi - lo < 0.2, "an interval of {lo}..{hi} says nothing");
    assert_eq!(a["converged"], true, "{a}");
    // Every probe's runs are kept, one row each in probes.csv.
    let probes = rec["probes"].as_array().unwrap().len();
    let csv = std::fs::read_to_string(out.join("probes.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 * probes, "{csv}");
    let png = image::open(out.join("calibration.png")).unwrap();
    assert_eq!((png.width(), png.height()), (800, 520));
    // No pictures but the silhouettes the angle is measured on.
    let run = out.join("runs").join("sliding_friction=0.05_seed=1");
    assert!(run.join("silhouette_az000.png").exists());
    assert!(!run.join("shaded.png").exists());

    // Again: every run is there, none runs, and the answer is the same to the bit.
    let again = calibrate(&out, &args);
    assert!(again.status.success(), "{}", show(&again));
    assert!(
        text(&again.stdout).contains("(0 run now)"),
        "{}",
        show(&again)
    );
    assert_eq!(record(&out)["answer"], rec["answer"]);

    // Another scene setting into the same folder is another calibration.
    let mut other = args.to_vec();
    other.extend(["--set", "fill.count=50"]);
    let o = calibrate(&out, &other);
    assert!(!o.status.success());
    assert!(
        text(&o.stderr).contains("holds another calibration"),
        "{}",
        show(&o)
    );
}

#[test]
fn a_target_out_of_reach_stops_after_the_ranges_ends() {
    let out = temp_dir("calibrate-reach").join("cal");
    let o = calibrate(
        &out,
        &[
            "--target-angle",
            "80",
            "--vary",
            FRICTION,
            "--range",
            "0.1..0.6",
        ],
    );
    assert!(!o.status.success());
    assert!(
        text(&o.stderr).contains("the target 80 is not between them"),
        "{}",
        show(&o)
    );
    let rec = record(&out);
    assert_eq!(rec["status"], "unreachable");
    assert_eq!(rec["probes"].as_array().unwrap().len(), 2);
}

#[test]
fn one_target_with_two_fields_is_refused_before_any_run() {
    let out = temp_dir("calibrate-curve").join("cal");
    let o = calibrate(
        &out,
        &[
            "--target-angle",
            "40",
            "--vary",
            FRICTION,
            "--range",
            "0.1..0.6",
            "--vary",
            "materials.particle.rolling_friction",
            "--range",
            "0.05..0.3",
        ],
    );
    assert!(!o.status.success());
    assert!(
        text(&o.stderr).contains("every point of a curve meets it"),
        "{}",
        show(&o)
    );
    assert!(!out.join("runs").exists());
}
