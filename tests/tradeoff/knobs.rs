//! The settle, hold and backend knobs of `repose tradeoff`: the sweeps they plan (every
//! settle stage scaled from its own value, the backend's runs the reference's), and end to
//! end on the tiny heap (earlier stops; the GPU's runs, or a stop with the adapter's message
//! before anything runs).

use std::path::Path;
use std::process::Command;

use repose::run::Backend;
use repose::scene::{self, Stage};
use repose::tradeoff::{self, backend, Knob};

use super::common::files::{repose, show, temp_dir, text};
use super::json;

const TINY: &str = "tests/data/tiny-heap.toml";

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= 1e-12 * y.abs())
}

/// (still speed, hold) of each settle stage of a run's overrides, by stage index.
fn criteria(sets: &[String]) -> Vec<(usize, f64, f64, Option<f64>)> {
    let (_, p) = scene::load(Path::new(TINY), sets).unwrap();
    p.stages
        .iter()
        .enumerate()
        .filter_map(|(i, s)| match s {
            Stage::Settle {
                still_speed_m_s,
                hold_s,
                ke_per_particle_j,
                ..
            } => Some((i, *still_speed_m_s, *hold_s, *ke_per_particle_j)),
            _ => None,
        })
        .collect()
}

/// The tiny heap's settle stages 0 and 2 take the defaults (0.005 m/s, 0.02 s): `settle`
/// multiplies both still speeds by 2, 5, 10 and leaves the holds, `hold` both holds by 0.5,
/// 0.25 and leaves the speeds; a stage with an energy threshold has it scaled by the
/// factor squared; the backend's runs are the reference's, on the GPU.
#[test]
fn settle_hold_and_backend_knobs_plan_their_sweeps() {
    let knobs = [Knob::Settle, Knob::Hold, Knob::Backend];
    let plan = tradeoff::plan(Path::new(TINY), &[], 2, &knobs).unwrap();
    let names: Vec<&str> = plan.sweeps.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["reference", "settle", "hold", "backend"]);
    assert_eq!(plan.reference.still_speed_m_s, Some(0.005));
    assert_eq!(plan.reference.hold_s, Some(0.02));
    let r = &plan.reference;
    assert!((r.value_of(Some(Knob::Settle), 0.025) - 5.0).abs() < 1e-12);
    assert!((r.value_of(Some(Knob::Hold), 0.005) - 0.25).abs() < 1e-12);
    assert_eq!(r.value_of(Some(Knob::Backend), 1e-6), 1.0);
    assert_eq!(
        (r.on_axis(Knob::Settle), r.on_axis(Knob::Backend)),
        (1.0, 0.0)
    );

    let settle = &plan.sweeps[1].1.parameters[0];
    assert_eq!(settle.path, "stages.0.still_speed_m_s");
    assert!(close(&settle.values, &[0.01, 0.025, 0.05]), "{settle:?}");
    assert_eq!(settle.with.len(), 1, "{settle:?}");
    assert_eq!(settle.with[0].path, "stages.2.still_speed_m_s");
    assert!(close(&settle.with[0].values, &[0.01, 0.025, 0.05]));
    for (run, f) in plan.sweeps[1]
        .1
        .expand()
        .iter()
        .zip([2.0, 2.0, 5.0, 5.0, 10.0, 10.0])
    {
        for (i, v, hold, _) in criteria(&run.sets) {
            assert!(close(&[v], &[0.005 * f]), "stage {i} of {}: {v}", run.key);
            assert_eq!(hold, 0.02, "stage {i} of {}", run.key);
        }
    }
    let hold = &plan.sweeps[2].1.parameters[0];
    assert_eq!(hold.path, "stages.0.hold_s");
    assert!(close(&hold.values, &[0.01, 0.005]), "{hold:?}");
    for (run, f) in plan.sweeps[2].1.expand().iter().zip([0.5, 0.5, 0.25, 0.25]) {
        let c = criteria(&run.sets);
        assert_eq!(c.len(), 2);
        for (i, v, h, _) in c {
            assert!(close(&[h], &[0.02 * f]), "stage {i} of {}: {h}", run.key);
            assert_eq!(v, 0.005, "stage {i} of {}", run.key);
        }
    }

    // The backend: the reference's runs, override for override; only the backend differs.
    let runs = |i: usize| -> Vec<Vec<String>> {
        plan.sweeps[i]
            .1
            .expand()
            .into_iter()
            .map(|r| r.sets)
            .collect()
    };
    assert_eq!(runs(3), runs(0));
    assert_eq!(backend::of("backend", Backend::Cpu), Backend::Gpu);
    for other in ["reference", "settle", "hold", "dt"] {
        assert_eq!(backend::of(other, Backend::Cpu), Backend::Cpu);
    }

    // An energy threshold goes as the speed squared.
    let ke = ["stages.2.ke_per_particle_j=1e-9".to_string()];
    let plan = tradeoff::plan(Path::new(TINY), &ke, 2, &[Knob::Settle]).unwrap();
    let with = &plan.sweeps[1].1.parameters[0].with;
    let tied = with
        .iter()
        .find(|t| t.path == "stages.2.ke_per_particle_j")
        .unwrap_or_else(|| panic!("{with:?}"));
    assert!(close(&tied.values, &[4e-9, 2.5e-8, 1e-7]), "{tied:?}");
    // No settle stage: nothing to loosen, said so.
    // (A release still, since issue 13 refuses a measured cylinder that never lifts.)
    let none = ["stages=[{kind=\"release\"}, {kind=\"run\", duration_s=0.01}]".to_string()];
    let e = tradeoff::plan(Path::new(TINY), &none, 2, &[Knob::Settle]).err();
    let e = format!(
        "{:#}",
        e.expect("a scene without a settle stage is refused")
    );
    assert!(e.contains("no settle stage"), "{e}");
}

/// Each settle and hold variant on the tiny heap (2 seeds): its value is the factor, its
/// runs loosened both stages, and its fill stage ends no later than the reference's of the
/// same seed (the same trajectory until a looser criterion is met), at x10 earlier.
#[test]
fn settle_and_hold_variants_stop_no_later_on_the_tiny_heap() {
    let dir = temp_dir("tradeoff-settle");
    let out = dir.join("t");
    let o = repose(&[
        "tradeoff",
        TINY,
        "--seeds",
        "2",
        "--knobs",
        "settle,hold",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", show(&o));
    for f in ["knob_settle.png", "knob_hold.png", "index.md"] {
        assert!(out.join(f).exists(), "{f} missing: {}", show(&o));
    }
    let rows = json(&out.join("results.json"));
    let rows = rows.as_array().unwrap();
    let values = |knob: &str| -> Vec<f64> {
        rows.iter()
            .filter(|r| r["knob"] == knob)
            .map(|r| r["value"].as_f64().unwrap())
            .collect()
    };
    assert!(close(&values("settle"), &[2.0, 5.0, 10.0]), "{rows:?}");
    assert!(close(&values("hold"), &[0.5, 0.25]), "{rows:?}");
    for r in rows.iter().filter(|r| r["knob"] != "reference") {
        assert_eq!(r["runs_done"], 2, "{r}");
        assert_eq!(r["standard_error_kind"], "independent", "{r}");
    }
    let fill_end = |row: &serde_json::Value| row["stages"][0]["end_s"].as_f64().unwrap();
    let reference = json(&out.join("reference/results.json"));
    let ref_end = |seed: &serde_json::Value| {
        let r = reference.as_array().unwrap();
        fill_end(r.iter().find(|r| &r["seed"] == seed).unwrap())
    };
    for (knob, path, fastest) in [
        ("settle", "stages.0.still_speed_m_s", 0.05),
        ("hold", "stages.0.hold_s", 0.005),
    ] {
        let runs = json(&out.join(knob).join("results.json"));
        let runs = runs.as_array().unwrap();
        assert_eq!(runs.len(), 2 * values(knob).len());
        let mut earlier = 0;
        for run in runs {
            assert_eq!(run["status"], "done", "{run}");
            let (end, before) = (fill_end(run), ref_end(&run["seed"]));
            assert!(
                end <= before,
                "{knob} {}: fill ends at {end}, the reference's at {before}",
                run["run"]
            );
            if (run[path].as_f64().unwrap() - fastest).abs() < 1e-12 && end < before {
                earlier += 1;
            }
        }
        assert!(
            earlier >= 1,
            "{knob}: the loosest variant never stopped earlier"
        );
    }
}

fn tradeoff_cmd(out: &Path, extra: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    // Short stages: a lavapipe GPU step costs ~1 ms, and the test wants a few seconds a run.
    let mut args = vec![
        "tradeoff",
        TINY,
        "--seeds",
        "2",
        "--knobs",
        "backend",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    for s in [
        "stages.0.min_time_s=0.01",
        "stages.0.max_time_s=0.02",
        "stages.2.min_time_s=0.01",
        "stages.2.max_time_s=0.03",
    ] {
        args.extend(["--set", s]);
    }
    args.extend(extra);
    let mut c = Command::new(env!("CARGO_BIN_EXE_repose"));
    c.args(&args).current_dir(env!("CARGO_MANIFEST_DIR"));
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("cannot start the repose binary")
}

/// The backend knob: without an adapter (the Vulkan loader pointed at no driver) the
/// tradeoff stops with the adapter's message before any run; with a GPU reference it is
/// refused; with the adapter here (lavapipe) its two runs go to the GPU, the reference's
/// to the CPU, and the variant sits at 1 on its axis.
#[test]
fn backend_knob_runs_on_the_gpu_or_stops_with_the_adapter_message() {
    let dir = temp_dir("tradeoff-backend");
    let out = dir.join("t");
    let nothing = "/nonexistent/no-driver.json";
    let o = tradeoff_cmd(
        &out,
        &[],
        &[("VK_ICD_FILENAMES", nothing), ("VK_DRIVER_FILES", nothing)],
    );
    assert!(!o.status.success(), "{}", show(&o));
    let err = text(&o.stderr);
    assert!(
        err.contains("--knobs backend: no GPU adapter found"),
        "{err}"
    );
    assert!(!out.join("reference").exists(), "a run started: {err}");

    let o = tradeoff_cmd(&out, &["--backend", "gpu"], &[]);
    assert!(!o.status.success(), "{}", show(&o));
    assert!(text(&o.stderr).contains("--backend cpu"), "{}", show(&o));

    let o = tradeoff_cmd(&out, &[], &[]);
    assert!(o.status.success(), "{}", show(&o));
    assert!(out.join("knob_backend.png").exists(), "{}", show(&o));
    let rows = json(&out.join("results.json"));
    let gpu = rows
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["knob"] == "backend")
        .unwrap_or_else(|| panic!("{rows}"));
    assert_eq!(gpu["value"].as_f64(), Some(1.0), "{gpu}");
    assert_eq!(gpu["runs_done"], 2, "{gpu}");
    for (folder, want) in [("reference", "cpu"), ("backend", "gpu")] {
        let runs = json(&out.join(folder).join("results.json"));
        for r in runs.as_array().unwrap() {
            let b = r["backend"].as_str().unwrap_or_default();
            assert!(b.starts_with(want), "{folder}: {} ran on {b}", r["run"]);
        }
    }
}
