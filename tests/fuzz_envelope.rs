//! The fuzz harness's envelope target (issue 25): `repose envelope`'s cells from forged
//! folders: an envelope sweep of time steps by moduli whose runs finished, failed, are
//! missing or hold a result that is no JSON, against a reference that is one setting of the
//! sweep's scene or is not (the sweep itself, another scene's, one sweeping several
//! values, no sweep at all, a plan that does not parse), with 0 to 4 finished runs. No
//! input may panic; a reference that is not one setting of the sweep's scene is refused by
//! name (every cell came out "biased" against it), one with under two finished runs too,
//! and a sound one gives a cell for every setting with runs, counting them as written. The
//! same seeded cases each time; `REPOSE_FUZZ_SECONDS=60 cargo test --release --test
//! fuzz_envelope -- --nocapture` runs longer.

use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use repose::scene;
use repose::sweep::{Parameter, Plan, Sweep, FAILED, RESULT};
use repose::tradeoff::envelope;

mod common;
use common::fuzzing::{fuzz, Seen};

/// What a run folder holds.
#[derive(Clone, Copy, Debug)]
enum Run {
    Missing,
    /// result.json with these angles (None: no number there).
    Done(Option<f64>, Option<f64>),
    Failed,
    /// result.json that is no JSON.
    Garbled,
}

fn run() -> impl Strategy<Value = Run> {
    let angle =
        prop_oneof![8 => (0.0..90.0f64).prop_map(Some), 1 => Just(None), 1 => Just(Some(1e300))];
    prop_oneof![
        2 => Just(Run::Missing),
        6 => (angle.clone(), angle).prop_map(|(a, b)| Run::Done(a, b)),
        2 => Just(Run::Failed),
        1 => Just(Run::Garbled),
    ]
}

/// The reference given to `--reference`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Reference {
    /// One setting of the sweep's scene over seeds.
    Sound,
    /// The envelope sweep's own folder.
    Itself,
    /// One setting of another scene.
    OtherScene,
    /// A sweep of several values of the sweep's scene.
    Several,
    /// A folder without sweep.json.
    NoPlan,
    /// sweep.json that is no plan.
    BadPlan,
}

fn parameter(path: &str, values: Vec<f64>, also: &[&str]) -> Parameter {
    Parameter {
        path: path.into(),
        also: also.iter().map(|s| s.to_string()).collect(),
        values,
        with: vec![],
        label: None,
        display_factor: 1.0,
    }
}

fn sweep(scene: &Path, parameters: Vec<Parameter>, seeds: u64) -> Sweep {
    Sweep {
        name: Some("fuzz".into()),
        scene: scene.to_path_buf(),
        set: vec!["simulation.dt_past_rayleigh=true".into()],
        seeds: (1..=seeds).collect(),
        parameters,
        study: Default::default(),
    }
}

/// Write `s`'s plan into `dir` and each run's folder as `runs` says (cycled).
fn forge(dir: &Path, s: Sweep, runs: &[Run]) -> Vec<(Vec<f64>, Run)> {
    let plan = Plan {
        runs: s.expand(),
        sweep: s,
    };
    std::fs::create_dir_all(dir.join("runs")).unwrap();
    std::fs::write(
        dir.join("sweep.json"),
        serde_json::to_string(&plan).unwrap(),
    )
    .unwrap();
    let mut out = Vec::new();
    for (i, r) in plan.runs.iter().enumerate() {
        let what = runs[i % runs.len()];
        let d = dir.join("runs").join(&r.key);
        std::fs::create_dir_all(&d).unwrap();
        match what {
            Run::Missing => {}
            Run::Done(a, b) => {
                let v = serde_json::json!({ "angle_deg": a, "angle_profile_deg": b });
                std::fs::write(d.join(RESULT), v.to_string()).unwrap();
            }
            Run::Failed => std::fs::write(d.join(FAILED), "blew up, so stop").unwrap(),
            Run::Garbled => std::fs::write(d.join(RESULT), "{\"angle_deg\": ").unwrap(),
        }
        out.push((r.values.clone(), what));
    }
    out
}

type Case = (Vec<f64>, Vec<f64>, u64, Vec<Run>, Reference, Vec<Run>);

fn check(case: Case) -> Result<Seen, TestCaseError> {
    let (dts, moduli, seeds, runs, kind, ref_runs) = case;
    let root = common::files::temp_dir("fuzz-envelope");
    let tiny = scene::shipped("tests/data/tiny-heap.toml");
    let grid = root.join("grid");
    let written = forge(
        &grid,
        sweep(
            &tiny,
            vec![
                parameter("simulation.dt_rayleigh", dts.clone(), &[]),
                parameter(
                    "materials.particle.youngs_modulus_pa",
                    moduli.clone(),
                    &["materials.wall.youngs_modulus_pa"],
                ),
            ],
            seeds,
        ),
        &runs,
    );
    let one = |scene: &Path, values: Vec<f64>| {
        sweep(
            scene,
            vec![parameter("simulation.dt_rayleigh", values, &[])],
            4,
        )
    };
    let reference = match kind {
        Reference::Itself => grid.clone(),
        Reference::NoPlan => {
            std::fs::create_dir_all(root.join("empty")).unwrap();
            root.join("empty")
        }
        Reference::BadPlan => {
            std::fs::create_dir_all(root.join("bad")).unwrap();
            std::fs::write(root.join("bad/sweep.json"), "{\"sweep\": 3}").unwrap();
            root.join("bad")
        }
        _ => {
            let s = match kind {
                Reference::Sound => one(&tiny, vec![0.2]),
                Reference::OtherScene => one(&scene::shipped("scenes/paper-fast.toml"), vec![0.2]),
                _ => one(&tiny, vec![0.2, 0.3]),
            };
            forge(&root.join("reference"), s, &ref_runs);
            root.join("reference")
        }
    };
    let got = envelope::cells(&grid, &reference);
    std::fs::remove_dir_all(&root).ok();
    let garbled = |w: &[Run]| w.iter().any(|r| matches!(r, Run::Garbled));
    // (The reference's 4 seeds take `ref_runs` cycled: every one of its 1-4 is written.)
    let finite = |a: Option<f64>| a.is_some_and(f64::is_finite);
    // The reference's finished runs with an equal-area angle (4 seeds, `ref_runs` cycled).
    let ref_done = (0..4)
        .filter(|&i| matches!(ref_runs[i % ref_runs.len()], Run::Done(a, _) if finite(a)))
        .count();
    let cells = match got {
        Err(e) => {
            let why = format!("{e:#}");
            prop_assert!(!why.trim().is_empty(), "a refusal without a message");
            if kind != Reference::Sound {
                prop_assert!(why.contains("--reference"), "{kind:?}: {why}");
            }
            return Ok(Seen::Refused);
        }
        Ok(env) => env.cells,
    };
    prop_assert_eq!(kind, Reference::Sound, "a reference that is none accepted");
    prop_assert!(
        ref_done >= 2,
        "a reference of {} finished runs accepted",
        ref_done
    );
    let grid_runs: Vec<Run> = written.iter().map(|(_, r)| *r).collect();
    prop_assert!(
        !garbled(&grid_runs) && !garbled(&ref_runs),
        "a result that is no JSON read"
    );
    // A cell for every setting with runs that finished or failed, counting them.
    let e0 = moduli.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for &dt in &dts {
        for &e in &moduli {
            let here: Vec<Run> = written
                .iter()
                .filter(|(v, _)| v[0] == dt && v[1] == e)
                .map(|(_, r)| *r)
                .collect();
            let done = here.iter().filter(|r| matches!(r, Run::Done(..))).count();
            let failed = here.iter().filter(|r| matches!(r, Run::Failed)).count();
            let cell = cells
                .iter()
                .find(|c| c.dt_over_rayleigh == dt && c.modulus_factor == e / e0);
            match cell {
                None => prop_assert_eq!(done + failed, 0, "no cell for {} x {}", dt, e),
                Some(c) => {
                    prop_assert_eq!((c.runs_done, c.runs_failed), (done, failed));
                    prop_assert!(c.predicted_limit.is_finite() && c.predicted_limit > 0.0);
                    prop_assert!(failed == 0 || c.unstable, "failed runs, not unstable");
                }
            }
        }
    }
    Ok(Seen::Read)
}

fn distinct(v: Vec<f64>) -> Vec<f64> {
    let mut v = v;
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

#[test]
fn fuzz_envelope_references() {
    let kind = prop_oneof![
        5 => Just(Reference::Sound),
        1 => Just(Reference::Itself),
        1 => Just(Reference::OtherScene),
        1 => Just(Reference::Several),
        1 => Just(Reference::NoPlan),
        1 => Just(Reference::BadPlan),
    ];
    fuzz(
        "envelope-reference",
        1.0,
        (
            proptest::collection::vec(prop_oneof![Just(0.2), 0.05..3.0f64], 1..3)
                .prop_map(distinct),
            proptest::collection::vec(1e6..1e9f64, 1..3).prop_map(distinct),
            1u64..3,
            proptest::collection::vec(run(), 1..5),
            kind,
            proptest::collection::vec(run(), 1..5),
        ),
        check,
    );
}
