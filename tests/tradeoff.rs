//! `repose tradeoff` end to end on the tiny heap (reference runs that are the scene's to the
//! bit, every output written, resume, a changed tradeoff refused, a knob added later; the
//! measurement knobs re-measuring the reference's final states to the bit, their errors
//! paired); the statistics in `tradeoff/stats.rs`, the settle, hold and backend knobs in
//! `tradeoff/knobs.rs`, the size knobs in `tradeoff/size.rs`, a drum's in `tradeoff/drum.rs`.

mod common;
#[path = "tradeoff/drum.rs"]
mod drum;
#[path = "tradeoff/knobs.rs"]
mod knobs;
#[path = "tradeoff/size.rs"]
mod size;
#[path = "tradeoff/stats.rs"]
mod stats;

use common::files::{repose, show, temp_dir, text};
use repose::tradeoff::remeasure;

pub fn json(path: &std::path::Path) -> serde_json::Value {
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
        // The same bits, paired seed by seed: error 0 with a standard error of 0, accurate.
        assert_eq!(r["standard_error_kind"], "paired", "{r}");
        for e in ["equal_area", "profile"] {
            assert_eq!(r[e]["error"].as_f64(), Some(0.0), "{r}");
            assert_eq!(r[e]["standard_error"].as_f64(), Some(0.0), "{r}");
        }
        assert_eq!(r["verdict"], "accurate", "{r}");
    }
    // The dt variants simulate anew: independent.
    assert_eq!(
        rows.as_array().unwrap()[1]["standard_error_kind"],
        "independent"
    );
}

fn rewrite(
    path: &std::path::Path,
    f: impl FnOnce(&mut serde_json::Map<String, serde_json::Value>),
) {
    let mut v = json(path);
    f(v.as_object_mut().unwrap());
    std::fs::write(path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

/// The measurement knobs on the tiny heap (pixel 0.2 mm, 4 views): the reference's final
/// states measured again, no new runs. At the reference's own settings the re-measure gives
/// its angles to the bit; at twice the pixel it gives the run's own pixel sensitivity; at 2
/// views the mean of its views at 0 and 90 deg. The variants' wall times are the reference's
/// less its measuring plus theirs; a second call measures nothing; the energy and wall
/// columns come from the runs' result.json, "-" when absent, and fail a variant.
#[test]
fn measurement_knobs_remeasure_the_reference_states() {
    let dir = temp_dir("tradeoff-remeasure");
    let out = dir.join("t");
    let args = [
        "tradeoff",
        "tests/data/tiny-heap.toml",
        "--seeds",
        "2",
        "--knobs",
        "pixel,azimuths",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    // Half the reference (a shard): the re-measures wait for the rest.
    let mut half = args.to_vec();
    half.extend(["--shard", "1/2"]);
    // One reference run is no spread: the shard's report waits for the rest, and the shard
    // succeeds (issue 25: it failed with exit 1, though --help says the report is written
    // from the runs finished so far).
    let o = repose(&half);
    assert!(o.status.success(), "{}", show(&o));
    assert!(
        text(&o.stdout).contains("report           not yet: the reference has 1 finished runs"),
        "{}",
        show(&o)
    );
    let stderr = text(&o.stderr);
    assert!(
        stderr.contains("tradeoff pixel: waits for the reference"),
        "{stderr}"
    );
    assert!(!out.join("pixel/reference.json").exists());
    let o = repose(&args);
    assert!(o.status.success(), "{}", show(&o));
    for f in [
        "knob_pixel.png",
        "knob_azimuths.png",
        "tradeoff_profile.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing: {}", show(&o));
    }
    let rows = json(&out.join("results.json"));
    let rows = rows.as_array().unwrap();
    let of = |knob: &str| -> Vec<&serde_json::Value> {
        rows.iter().filter(|r| r["knob"] == knob).collect()
    };
    let values = |knob: &str| -> Vec<f64> {
        of(knob)
            .iter()
            .map(|r| r["value"].as_f64().unwrap())
            .collect()
    };
    // The reference's own 0.2 mm and 4 views are left out.
    assert_eq!(values("pixel"), vec![0.025, 0.05, 0.1, 0.5, 1.0]);
    assert_eq!(values("azimuths"), vec![1.0, 2.0, 8.0, 16.0]);
    for r in of("pixel").into_iter().chain(of("azimuths")) {
        assert_eq!(r["runs_done"], 2, "{r}");
        // The same simulations: the reference's cost.
        assert_eq!(r["particle_steps"], rows[0]["particle_steps"], "{r}");
    }
    // Views against seeds: the 16-view heaps' seed sd gives the seeds that 0.5 deg takes,
    // (2 sqrt(2 sd^2) / 0.5)^2 = 32 sd^2.
    let sixteen = of("azimuths")[3];
    let md = std::fs::read_to_string(out.join("index.md")).unwrap();
    let sd = sixteen["equal_area"]["sd"].as_f64().unwrap();
    let line = md
        .lines()
        .find(|l| l.starts_with("More views do not replace seeds: at 16 views"))
        .unwrap_or_else(|| panic!("{md}"));
    assert!(
        line.contains(&format!(
            "still takes about {} and",
            (32.0 * sd * sd).ceil()
        )),
        "{line} (sd {sd})"
    );

    let runs = out.join("reference/runs");
    let mut keys: Vec<String> = std::fs::read_dir(&runs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    keys.sort();
    assert_eq!(keys.len(), 2);
    let own = json(&out.join("pixel/reference.json"));
    let fine = json(&out.join("pixel/pixel=0.025.json"));
    let two = json(&out.join("azimuths/azimuths=2.json"));
    let mut walls = (0.0, 0.0);
    // Per seed, the 0.025 mm re-measure's equal-area angle minus the run's own.
    let mut diffs = Vec::new();
    for key in &keys {
        let run = runs.join(key);
        let result = json(&run.join("result.json"));
        let angle = result["angle_deg"].as_f64().unwrap();
        let profile = result["angle_profile_deg"].as_f64();
        let same = remeasure::measure_run(&run, 0.2, 4).unwrap();
        assert_eq!(same.angle_deg, Some(angle), "{key}");
        assert_eq!(same.angle_profile_deg, profile, "{key}");
        let coarse = remeasure::measure_run(&run, 0.4, 4).unwrap();
        assert_eq!(
            (angle - coarse.angle_deg.unwrap()).abs(),
            result["angle_pixel_sensitivity_deg"].as_f64().unwrap(),
            "{key}"
        );
        let views = result["azimuths"].as_array().unwrap();
        let at = |deg: f64| {
            views
                .iter()
                .find(|v| v["azimuth_deg"].as_f64() == Some(deg))
                .unwrap()["angle_deg"]
                .as_f64()
                .unwrap()
        };
        let by_key = |f: &serde_json::Value| {
            f["runs"]
                .as_array()
                .unwrap()
                .iter()
                .find(|m| m["run"] == key.as_str())
                .unwrap()
                .clone()
        };
        let m2 = by_key(&two);
        let mean2 = m2["angle_deg"].as_f64().unwrap();
        assert!(
            (mean2 - 0.5 * (at(0.0) + at(90.0))).abs() < 1e-12,
            "{key}: {m2}"
        );
        let o = by_key(&own);
        assert_eq!(o["reproduces_result"], true, "{o}");
        assert_eq!(o["angle_deg"].as_f64(), Some(angle));
        let m = by_key(&fine);
        let (ms, os) = (
            m["measure_s"].as_f64().unwrap(),
            o["measure_s"].as_f64().unwrap(),
        );
        assert!(ms > 0.0 && os > 0.0, "{m} {o}");
        diffs.push(m["angle_deg"].as_f64().unwrap() - angle);
        walls.0 += result["wall_s"].as_f64().unwrap() - os + ms;
        walls.1 += ms;
    }
    let p025 = of("pixel")[0];
    // Paired: the same states, so the se is the sd of the two differences over sqrt 2,
    // i.e. |d1 - d2| / 2, not the seed spread of the heaps.
    assert_eq!(p025["standard_error_kind"], "paired", "{p025}");
    let se = p025["equal_area"]["standard_error"].as_f64().unwrap();
    assert!(
        (se - 0.5 * (diffs[0] - diffs[1]).abs()).abs() < 1e-9,
        "{se} from {diffs:?}"
    );
    let error = p025["equal_area"]["error"].as_f64().unwrap();
    assert!(
        (error - 0.5 * (diffs[0] + diffs[1])).abs() < 1e-9,
        "{error} from {diffs:?}"
    );
    assert_eq!(rows[0]["standard_error_kind"], "independent");
    assert!(
        (p025["wall_s"].as_f64().unwrap() - walls.0 / 2.0).abs() < 1e-9,
        "{p025} against {}",
        walls.0 / 2.0
    );

    // Again: the re-measures are reused (the files stay as they were).
    let stamp = |p: &str| std::fs::metadata(out.join(p)).unwrap().modified().unwrap();
    let before = stamp("pixel/pixel=0.025.json");
    let o2 = repose(&args);
    assert!(o2.status.success(), "{}", show(&o2));
    let stdout = text(&o2.stdout);
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("pixel ") && l.contains("0 run now")),
        "{stdout}"
    );
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("azimuths ") && l.contains("0 run now")),
        "{stdout}"
    );
    assert_eq!(stamp("pixel/pixel=0.025.json"), before);

    // The health columns, read from the runs' result.json tolerantly.
    let report = |edit: &dyn Fn(usize, &mut serde_json::Map<String, serde_json::Value>)| {
        for (i, key) in keys.iter().enumerate() {
            rewrite(&runs.join(key).join("result.json"), |m| {
                m.remove("energy_gain");
                m.remove("lost_through_walls");
                edit(i, m);
            });
        }
        let o = repose(&args);
        assert!(o.status.success(), "{}", show(&o));
        (
            json(&out.join("results.json")),
            std::fs::read_to_string(out.join("index.md")).unwrap(),
            std::fs::read_to_string(out.join("results.csv")).unwrap(),
        )
    };
    let (rows, md, csv) = report(&|_, _| {});
    let reference = &rows[0];
    assert_eq!(reference["energy_gain"], serde_json::Value::Null);
    assert_eq!(reference["lost_through_walls"], serde_json::Value::Null);
    assert_eq!(reference["verdict"], "accurate");
    let ref_line = md.lines().find(|l| l.starts_with("| reference ")).unwrap();
    assert!(ref_line.contains("| - | - | Accurate"), "{ref_line}");
    assert!(md.contains("The Pareto front"), "{md}");
    let header = csv.lines().next().unwrap();
    assert!(
        header.contains("energy_gain,lost_through_walls"),
        "{header}"
    );
    assert!(
        header.contains("profile_standard_error_deg,standard_error_kind,"),
        "{header}"
    );
    assert!(
        csv.lines().nth(1).unwrap().contains(",independent,"),
        "{csv}"
    );
    assert!(csv.lines().nth(2).unwrap().contains(",paired,"), "{csv}");
    assert!(md.contains("Paired standard errors"), "{md}");

    let (rows, md, _) = report(&|i, m| {
        m.insert("energy_gain".into(), (i == 0).into());
        m.insert("lost_through_walls".into(), 0.into());
    });
    for r in rows.as_array().unwrap() {
        // Every variant re-measures the same runs: the gain fails them all.
        assert_eq!(r["energy_gain"], true, "{r}");
        assert_eq!(r["verdict"], "failed", "{r}");
        assert_eq!(r["failure"], "mechanical energy rose", "{r}");
    }
    assert!(md.contains("| yes | 0 | Failed"), "{md}");

    let (rows, md, _) = report(&|i, m| {
        m.insert("energy_gain".into(), false.into());
        m.insert("lost_through_walls".into(), (3 * i).into());
    });
    assert_eq!(rows[0]["energy_gain"], false);
    assert_eq!(rows[0]["lost_through_walls"], 3);
    assert_eq!(rows[0]["verdict"], "failed");
    assert_eq!(rows[0]["failure"], "3 particles lost through a wall");
    assert!(md.contains("| no | 3 | Failed"), "{md}");

    // One run that does not say leaves a clean tally unknown, not clean.
    let (rows, _, _) = report(&|i, m| {
        if i == 0 {
            m.insert("energy_gain".into(), false.into());
            m.insert("lost_through_walls".into(), 0.into());
        }
    });
    assert_eq!(rows[0]["energy_gain"], serde_json::Value::Null);
    assert_eq!(rows[0]["lost_through_walls"], serde_json::Value::Null);
    assert_eq!(rows[0]["verdict"], "accurate");
}
