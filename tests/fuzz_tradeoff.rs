//! The fuzz harness's tradeoff target (issue 25): `repose tradeoff`'s plan from any scene,
//! overrides, seed count and `--knobs` list. No input may panic; a plan is made only for
//! a sound question (2 to `MAX_SEEDS` seeds, each knob once, a known scene), and then its
//! reference comes first, each knob has one sweep that the sweep validator takes, every
//! sweep runs seeds 1..=N, and each knob's values go the way it says from the reference
//! (a longer time step, a softer modulus, a positive skin). The same seeded cases each time;
//! `REPOSE_FUZZ_SECONDS=60 cargo test --release --test fuzz_tradeoff -- --nocapture` runs
//! longer.

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use repose::scene;
use repose::sweep::MAX_SEEDS;
use repose::tradeoff::{self, Knob, REFERENCE};

mod common;
use common::fuzzing::{fuzz, Seen};

/// Scenes a user would name, and one that is not there.
const SCENES: [&str; 4] = [
    "tests/data/tiny-heap.toml",
    "scenes/paper-fast.toml",
    "scenes/paper-default.toml",
    "scenes/no-such-scene.toml",
];

/// An override, sound or not: a time step near and past the dt knob's fractions, a
/// modulus of any size, a skin, a misspelt table, a field that is not there.
fn set() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => prop_oneof![0.01..1.5f64, Just(0.9), Just(0.95), -1.0..0.0f64]
            .prop_map(|f| format!("simulation.dt_rayleigh={f:?}")),
        2 => prop_oneof![1e3..1e12f64, Just(0.0), -1e8..0.0f64]
            .prop_map(|e| format!("materials.particle.youngs_modulus_pa={e:e}")),
        2 => prop_oneof![0.0..1e-2f64, Just(-1.0)]
            .prop_map(|s| format!("simulation.neighbour_skin_m={s:e}")),
        1 => Just("materials.partcle.sliding_friction=0.5".to_string()),
        1 => Just("simulation.no_such_field=1".to_string()),
        2 => (1u64..5000).prop_map(|n| format!("fill.count={n}")),
    ]
}

/// A `--knobs` list: known names, repeats, junk, empty items, spaces.
fn knobs() -> impl Strategy<Value = String> {
    let name = prop_oneof![
        8 => proptest::sample::select(Knob::ALL.map(Knob::name).to_vec()).prop_map(String::from),
        1 => Just("dtt".to_string()),
        1 => Just(" ".to_string()),
        1 => Just("".to_string()),
    ];
    proptest::collection::vec(name, 0..4).prop_map(|v| v.join(","))
}

fn seeds() -> impl Strategy<Value = u64> {
    prop_oneof![4 => 2u64..6, 1 => 0u64..2 * MAX_SEEDS, 1 => any::<u64>()]
}

fn plan_of(
    scene_rel: &str,
    sets: &[String],
    seeds: u64,
    list: &str,
) -> Result<Seen, TestCaseError> {
    let path = scene::shipped(scene_rel);
    let parsed = Knob::parse_list(list);
    let plan = parsed
        .as_ref()
        .map_err(|e| format!("{e:#}"))
        .and_then(|k| tradeoff::plan(&path, sets, seeds, k).map_err(|e| format!("{e:#}")));
    let plan = match plan {
        Err(why) => {
            prop_assert!(!why.trim().is_empty(), "a refusal without a message");
            return Ok(Seen::Refused);
        }
        Ok(p) => p,
    };
    let knobs = parsed.unwrap();
    // A plan only for a sound question.
    prop_assert!((2..=MAX_SEEDS).contains(&seeds), "--seeds {seeds} accepted");
    for (i, k) in knobs.iter().enumerate() {
        prop_assert!(!knobs[..i].contains(k), "{list}: {} twice", k.name());
    }
    prop_assert!(!scene_rel.contains("no-such"), "a scene that is not there");
    // Its sweeps: the reference first, then one per simulation knob, in order.
    let names: Vec<&str> = plan.sweeps.iter().map(|(n, _)| n.as_str()).collect();
    let mut want = vec![REFERENCE];
    want.extend(knobs.iter().filter(|k| !k.remeasures()).map(|k| k.name()));
    prop_assert_eq!(&names, &want);
    let remeasured: Vec<Knob> = knobs.iter().copied().filter(|k| k.remeasures()).collect();
    prop_assert_eq!(&plan.remeasures, &remeasured);
    let fraction = plan.reference.dt_over_rayleigh;
    let e0 = plan.reference.youngs_modulus_pa;
    for (name, s) in &plan.sweeps {
        prop_assert!(s.check().is_ok(), "{name}: {:?}", s.check());
        prop_assert_eq!(&s.seeds, &(1..=seeds).collect::<Vec<u64>>());
        let p = &s.parameters[0];
        prop_assert!(
            !p.values.is_empty() && p.values.iter().all(|v| v.is_finite() && *v > 0.0),
            "{name}: values {:?}",
            p.values
        );
        prop_assert_eq!(s.expand().len(), p.values.len() * seeds as usize);
        match Knob::from_name(name) {
            Some(Knob::Dt) => prop_assert!(
                p.values.iter().all(|&f| f > fraction && f < 1.0),
                "dt fractions {:?} for a reference at {fraction}",
                p.values
            ),
            Some(Knob::Modulus) => prop_assert!(
                p.values.iter().all(|&e| e < e0),
                "moduli {:?} not softer than {e0}",
                p.values
            ),
            _ => {}
        }
    }
    Ok(Seen::Read)
}

#[test]
fn fuzz_tradeoff_plans() {
    fuzz(
        "tradeoff-plan",
        1.0,
        (
            proptest::sample::select(SCENES.to_vec()),
            proptest::collection::vec(set(), 0..3),
            seeds(),
            knobs(),
        ),
        |(scene_rel, sets, seeds, list)| plan_of(scene_rel, &sets, seeds, &list),
    );
}
