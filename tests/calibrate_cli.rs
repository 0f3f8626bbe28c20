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

/// The seed means (seeds 1-3) of the tiny heap's result `fields` with `sets`.
fn means_at(sets: &[String], fields: &[&str], dir: &Path) -> Vec<f64> {
    let mut sum = vec![0.0; fields.len()];
    for seed in 1..=3 {
        let out = dir.join(format!("known-{seed}"));
        let seed_set = format!("simulation.seed={seed}");
        let mut args = vec!["run", SCENE, "--out", out.to_str().unwrap(), "--quiet"];
        for s in sets.iter().chain([&seed_set]) {
            args.extend(["--set", s.as_str()]);
        }
        args.extend(["--set", "render.stills=[]", "--set", "render.video=[]"]);
        let o = repose(&args);
        assert!(o.status.success(), "{}", show(&o));
        let r: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap())
                .unwrap();
        for (s, f) in sum.iter_mut().zip(fields) {
            *s += r[*f].as_f64().unwrap();
        }
    }
    sum.iter().map(|s| s / 3.0).collect()
}

/// The seed-mean equal-area angle of the tiny heap at sliding friction `mu`.
fn angle_at(mu: f64, dir: &Path) -> f64 {
    means_at(&[format!("{FRICTION}={mu}")], &["angle_deg"], dir)[0]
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

/// `--emit toml` and `--emit liggghts` wrote the scene's materials at the answer `mu`: the
/// particle's sliding friction in material.toml, and in material.liggghts the friction
/// matrix of the LIGGGHTS block over the scene's types (particle-particle mu, a mixed pair
/// the mean with the other material's).
fn emitted_the_answer(out: &Path, mu: f64) {
    let t: toml::Value =
        toml::from_str(&std::fs::read_to_string(out.join("material.toml")).unwrap()).unwrap();
    let got = t["materials"]["particle"]["sliding_friction"]
        .as_float()
        .unwrap();
    assert_eq!(got, mu, "material.toml: {t}");
    let (_, p) = repose::scene::load(Path::new(SCENE), &[format!("{FRICTION}={mu}")]).unwrap();
    let block = std::fs::read_to_string(out.join("material.liggghts")).unwrap();
    let line = block
        .lines()
        .find(|l| l.contains(" coefficientFriction peratomtypepair "))
        .unwrap_or_else(|| panic!("no friction in {block}"));
    let n = p.materials.len();
    let values: Vec<f64> = line
        .split_whitespace()
        .skip(7)
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(values.len(), n * n, "{line}");
    let k = p
        .materials
        .iter()
        .position(|m| m.name == "particle")
        .unwrap();
    for (j, m) in p.materials.iter().enumerate() {
        let want = 0.5 * (mu + m.sliding_friction);
        assert_eq!(values[k * n + j], want, "{line}");
    }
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
        "--emit",
        "toml",
        "--emit",
        "liggghts",
    ];
    let o = calibrate(&out, &args);
    assert!(o.status.success(), "{}", show(&o));
    let rec = record(&out);
    assert_eq!(rec["status"], "done");
    emitted_the_answer(&out, rec["answer"]["value"][0].as_f64().unwrap());
    let a = &rec["answer"];
    let [lo, hi] = [0, 1].map(|k| a["interval_95"][0][k].as_f64().unwrap());
    assert!(
        lo <= 0.2 && 0.2 <= hi,
        "0.2 outside the 95% interval {lo}..{hi}: {a}"
    );
    // One heap strays some 1.4 deg, 0.07 of friction: three seeds give about +-0.08.
    assert!(hi - lo < 0.25, "an interval of {lo}..{hi} says nothing");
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
    // Another field, or another target of the same field, into the same folder: refused
    // before any run, the first answer kept (issue 25: both ran and replaced it).
    let rolling = [
        "--target-angle",
        &t,
        "--vary",
        "materials.particle.rolling_friction",
        "--range",
        "0.01..0.3",
    ];
    let other_target = format!("{}", target + 2.0);
    let retarget = [
        "--target-angle",
        &other_target,
        "--vary",
        FRICTION,
        "--range",
        "0.05..0.5",
    ];
    for question in [&rolling, &retarget] {
        let o = calibrate(&out, question);
        assert_eq!(o.status.code(), Some(1), "{}", show(&o));
        assert!(
            text(&o.stderr).contains("holds another calibration"),
            "{}",
            show(&o)
        );
        assert!(!text(&o.stderr).contains("probe"), "{}", show(&o));
        assert_eq!(record(&out)["answer"], rec["answer"]);
    }
}

#[test]
fn an_impossible_question_is_refused_before_anything_is_written() {
    // Issue 25: a target of 95 or -5 deg and an unknown --target field were refused only
    // after 6 runs, a negative --range end did not parse, and a refusal left an empty folder.
    let dir = temp_dir("calibrate-impossible");
    let out = dir.join("cal");
    let friction = ["--vary", FRICTION, "--range", "0.1..1"];
    let cases: &[(&[&str], &str)] = &[
        (
            &["--target-angle", "95"],
            "an angle of repose lies between 0 and 90 deg",
        ),
        (
            &["--target-angle=-5"],
            "an angle of repose lies between 0 and 90 deg",
        ),
        (
            &["--target", "angle_dg=35"],
            "angle_dg (given): not a number of result.json",
        ),
        (
            &[
                "--target-angle",
                "35",
                "--vary",
                FRICTION,
                "--range",
                "-0.5..0.5",
            ],
            "sliding_friction: -0.5 must be >= 0",
        ),
    ];
    for (args, want) in cases {
        let mut all = args.to_vec();
        if !args.contains(&"--vary") {
            all.extend(friction);
        }
        let o = calibrate(&out, &all);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", show(&o));
        assert!(text(&o.stderr).contains(want), "{args:?}: {}", show(&o));
        assert!(!out.exists(), "{args:?}: {} was made", out.display());
    }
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

/// Two fields against two targets: the angle and the particles kept that a known friction
/// and base radius give are calibrated back to both, each inside its 95% interval.
#[test]
fn a_known_friction_and_base_are_found_again_from_the_angle_and_the_heap_they_give() {
    let dir = temp_dir("calibrate-two");
    let known = [0.4, 0.0142];
    let t = means_at(
        &[
            format!("{FRICTION}={}", known[0]),
            format!("base.radius_m={}", known[1]),
        ],
        &["angle_deg", "particles_final"],
        &dir,
    );
    let out = dir.join("cal");
    let (a, b) = (
        format!("angle_deg={}", t[0]),
        format!("particles_final={}", t[1]),
    );
    let o = calibrate(
        &out,
        &[
            "--target",
            &a,
            "--target",
            &b,
            "--vary",
            FRICTION,
            "--range",
            "0.1..0.6",
            "--vary",
            "base.radius_m",
            "--range",
            "0.012..0.016",
        ],
    );
    assert!(o.status.success(), "{}", show(&o));
    let rec = record(&out);
    let ans = &rec["answer"];
    assert_eq!(ans["converged"], true, "{ans}");
    for (i, k) in known.iter().enumerate() {
        let [lo, hi] = [0, 1].map(|j| ans["interval_95"][i][j].as_f64().unwrap());
        assert!(
            lo <= *k && *k <= hi,
            "field {i}: {k} outside {lo}..{hi}: {}",
            show(&o)
        );
    }
    let png = image::open(out.join("calibration.png")).unwrap();
    assert_eq!((png.width(), png.height()), (800, 520));
}

/// A photo as the target: a drawn heap of 44 deg (a two-valued picture, 400 pixels across
/// its 40 mm base) is measured, its overlay written beside the runs, and calibrated to.
#[test]
fn a_photos_measured_angle_is_the_target() {
    let dir = temp_dir("calibrate-photo");
    let (w, h, base_row, half) = (600u32, 300u32, 260.0, 200.0);
    let top = half * 44f64.to_radians().tan();
    let img = image::GrayImage::from_fn(w, h, |x, y| {
        let (px, up) = (x as f64 + 0.5 - w as f64 / 2.0, base_row - (y as f64 + 0.5));
        let inside = up > 0.0 && px.abs() <= half * (1.0 - up / top);
        image::Luma([if inside { 255 } else { 0 }])
    });
    let photo = dir.join("lab-heap.png");
    img.save(&photo).unwrap();
    let out = dir.join("cal");
    let question = [
        "--photo",
        photo.to_str().unwrap(),
        "--base-mm",
        "40",
        "--vary",
        FRICTION,
        "--range",
        "0.05..0.5",
    ];
    let o = calibrate(&out, &question);
    assert!(o.status.success(), "{}", show(&o));
    let rec = record(&out);
    let t = &rec["calibration"]["targets"][0];
    assert!((t["value"].as_f64().unwrap() - 44.0).abs() < 0.5, "{t}");
    assert!(t["from"].as_str().unwrap().starts_with("photo "), "{t}");
    assert!(out.join("lab-heap.measured.png").exists());
    assert_eq!(rec["status"], "done");
    // The photo as the target of a --test: the same question, so nothing runs again.
    let mut as_test = vec![
        "calibrate",
        "--test",
        SCENE,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    as_test.extend(question);
    let o = repose(&as_test);
    assert!(o.status.success(), "{}", show(&o));
    assert!(text(&o.stdout).contains("(0 run now)"), "{}", show(&o));
    assert_eq!(record(&out)["answer"], rec["answer"]);
    // The photo's own flags without a photo are refused.
    let o = calibrate(
        &out,
        &[
            "--target-angle",
            "40",
            "--base-mm",
            "40",
            "--vary",
            FRICTION,
            "--range",
            "0.1..0.5",
        ],
    );
    assert!(text(&o.stderr).contains("give --photo IMG"), "{}", show(&o));
}

/// The `fix property/global` values of a LIGGGHTS deck by property name (the numbers after
/// `peratomtype`, `peratomtypepair N` or `scalar`); a `${VAR}` is left out.
fn liggghts_properties(deck: &str) -> std::collections::BTreeMap<String, Vec<f64>> {
    let mut out = std::collections::BTreeMap::new();
    for l in deck.lines().filter(|l| l.starts_with("fix ")) {
        let w: Vec<&str> = l.split_whitespace().collect();
        if w.len() < 6 || w[3] != "property/global" {
            continue;
        }
        let skip = if w[5] == "peratomtypepair" { 7 } else { 6 };
        let v: Option<Vec<f64>> = w.iter().skip(skip).map(|x| x.parse().ok()).collect();
        if let Some(v) = v {
            out.insert(w[4].to_string(), v);
        }
    }
    out
}

/// `--emit liggghts`'s block for the default heap (one material for particles and walls
/// there, two types here of equal values) carries the values the hand-written LIGGGHTS deck
/// of the same heap (bench/liggghts/in.heap) gives its one type: modulus, Poisson ratio,
/// restitution, rolling friction, rolling damping and the EPSD stiffness.
#[test]
fn the_liggghts_block_carries_the_decks_values() {
    let (_, p) = repose::scene::load(Path::new("scenes/paper-default.toml"), &[]).unwrap();
    let ours = liggghts_properties(&repose::output::liggghts::property_block(&p, "test"));
    let deck = liggghts_properties(&std::fs::read_to_string("bench/liggghts/in.heap").unwrap());
    let mut compared = 0;
    for (name, theirs) in &deck {
        let Some(mine) = ours.get(name) else {
            continue;
        };
        for v in mine {
            assert_eq!(
                *v, theirs[0],
                "{name}: {mine:?} against the deck's {theirs:?}"
            );
        }
        compared += 1;
    }
    assert_eq!(compared, 6, "compared {compared} of {ours:?} with {deck:?}");
    assert_eq!(ours["coefficientFriction"], vec![0.35; 4]);
}

/// Two tests in one calibration (`--test SCENE --target-angle DEG`, twice, two fields): each
/// probe runs both scenes over the seeds (the second test's runs keyed by its scene's
/// name), each target is read off its own test's runs, the question records the tests, and
/// a resumed calibration runs nothing again. The tiny drum is too noisy for the 8-run budget
/// to converge; this holds the machinery, not an answer. Unequal counts of --test and
/// --target-angle are refused.
#[test]
fn two_tests_run_both_scenes_and_read_each_target_off_its_own() {
    let dir = temp_dir("calibrate-two-tests");
    let out = dir.join("cal");
    let args = |out: &Path| -> Vec<String> {
        [
            "calibrate",
            "--test",
            SCENE,
            "--target-angle",
            "44",
            "--test",
            "tests/data/tiny-drum.toml",
            "--target-angle",
            "30",
            "--vary",
            FRICTION,
            "--range",
            "0.1..0.5",
            "--vary",
            "materials.particle.rolling_friction",
            "--range",
            "0.05..0.3",
            "--seeds",
            "2",
            "--max-runs",
            "8",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]
        .map(String::from)
        .to_vec()
    };
    let a = args(&out);
    let o = repose(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", show(&o));
    let rec = record(&out);
    let targets = rec["calibration"]["targets"].as_array().unwrap();
    assert_eq!(targets[1]["scene"], "tests/data/tiny-drum.toml", "{rec}");
    let q: Value = serde_json::from_str(&text_of(&out.join("question.json"))).unwrap();
    assert_eq!(q["tests"][1], "tests/data/tiny-drum.toml", "{q}");
    let runs: Vec<String> = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let drum = runs.iter().filter(|k| k.starts_with("tiny-drum_")).count();
    assert_eq!((runs.len(), drum), (16, 8), "{runs:?}");
    // Each target's column is its own test's angle.
    let csv = text_of(&out.join("probes.csv"));
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let key = format!(
        "sliding_friction={}_rolling_friction={}_seed={}",
        row[1], row[2], row[3]
    );
    let angle = |k: &str| -> f64 {
        let r: Value =
            serde_json::from_str(&text_of(&out.join("runs").join(k).join("result.json"))).unwrap();
        r["angle_deg"].as_f64().unwrap()
    };
    assert_eq!(row[4].parse::<f64>().unwrap(), angle(&key), "{csv}");
    assert_eq!(
        row[5].parse::<f64>().unwrap(),
        angle(&format!("tiny-drum_{key}")),
        "{csv}"
    );
    assert!(angle(&format!("tiny-drum_{key}")) != angle(&key));
    // Again: nothing runs.
    let o = repose(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("(0 run now)"),
        "{}",
        show(&o)
    );
    // A test without its angle.
    let mut b = args(&dir.join("other"));
    let at = b.iter().position(|x| x == "30").unwrap();
    b.drain(at - 1..=at);
    let o = repose(&b.iter().map(String::as_str).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("2 --test and 1 target angles"),
        "{err}"
    );
    // A photo is the first test's angle: with two --target-angle it is one too many.
    let mut c = args(&dir.join("other"));
    c.extend(["--photo", "lab.png", "--base-mm", "40"].map(String::from));
    let o = repose(&c.iter().map(String::as_str).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("2 --test and 3 target angles"),
        "{err}"
    );
    assert!(!dir.join("other").exists());
}

const WALL: &str = "materials.wall.sliding_friction";

/// `--vary A,B` sets B to A's value in every run (the wall's friction with the particle's,
/// one material), and `--predict` runs a test at the converged answer: the heap predicted
/// from its own calibration meets the target it was calibrated to within the prediction's
/// 95% interval, through a slope of the response's sign (the angle rises with friction).
#[test]
fn a_tied_field_moves_with_its_own_and_the_answer_predicts_a_test() {
    let dir = temp_dir("calibrate-predict");
    let at = |mu: f64| vec![format!("{FRICTION}={mu}"), format!("{WALL}={mu}")];
    let target = means_at(&at(0.2), &["angle_deg"], &dir)[0];
    let out = dir.join("cal");
    let (t, tied) = (format!("{target}"), format!("{FRICTION},{WALL}"));
    let args = [
        "--target-angle",
        &t,
        "--vary",
        &tied,
        "--range",
        "0.05..0.5",
        "--predict",
        SCENE,
    ];
    let o = calibrate(&out, &args);
    assert!(o.status.success(), "{}", show(&o));
    let rec = record(&out);
    assert_eq!(rec["calibration"]["vary"][0]["also"][0], WALL, "{rec}");
    let a = &rec["answer"];
    assert_eq!(a["converged"], true, "{a}");
    // Every run set the wall's friction to the particle's.
    let mut runs = 0;
    for e in std::fs::read_dir(out.join("runs")).unwrap() {
        let spec: Value =
            serde_json::from_str(&text_of(&e.unwrap().path().join("run.json"))).unwrap();
        let sets: Vec<&str> = spec["sets"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap())
            .collect();
        let value = |f: &str| {
            sets.iter()
                .find_map(|s| s.strip_prefix(&format!("{f}=")))
                .unwrap_or_else(|| panic!("no {f} in {sets:?}"))
                .to_string()
        };
        assert_eq!(value(FRICTION), value(WALL), "{sets:?}");
        runs += 1;
    }
    let p: Value = serde_json::from_str(&text_of(&out.join("prediction.json"))).unwrap();
    let p = &p[0];
    let num = |v: &Value| v.as_f64().unwrap_or_else(|| panic!("{p}"));
    let (value, u) = (num(&p["value"]), num(&p["standard_uncertainty"]));
    assert_eq!(num(&p["at"][0]), {
        let x = num(&a["value"][0]);
        (x * 1e4).round() / 1e4
    });
    assert!(
        (value - target).abs() <= 1.96 * u,
        "predicted {value} +- {u} for the target {target}: {p}"
    );
    assert!(num(&p["slopes"][0]["per_unit"]) > 0.0, "{p}");
    assert!(
        num(&p["from_answer"]) > 0.0 && u > num(&p["seed_se"]),
        "{p}"
    );
    // The answer, a tenth of the range either side: three points of three seeds.
    let predicted = std::fs::read_dir(out.join("runs"))
        .unwrap()
        .filter(|e| {
            let name = e.as_ref().unwrap().file_name();
            name.to_string_lossy().starts_with("predict-tiny-heap_")
        })
        .count();
    assert_eq!(predicted, 9);
    assert!(runs > 9);
    assert!(text(&o.stdout).contains("predicted "), "{}", show(&o));
}

fn text_of(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}
