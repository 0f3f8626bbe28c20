//! The size knobs of `repose tradeoff` (issue 26): the runs `heap_size` and
//! `particle_size` plan, resolved as the sweep runs them, are the reference's heap scaled
//! as each says, and a scene neither can scale is refused by name; the report answers how
//! big a heap must be, and takes no size variant for a cheaper method.

use repose::scene;
use repose::tradeoff::analysis::{Estimate, Variant, Verdict};
use repose::tradeoff::size::{HEAP_SIZE_FACTORS, PARTICLE_SIZE_FACTORS};
use repose::tradeoff::{self, convergence, Knob, SeKind};

const DEFAULT: &str = "scenes/paper-default.toml";

fn near(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs()
}

/// On the study's heap (40 mm base and cylinder, 1,500 spheres of 4 mm, dt = 1e-6 s,
/// removal 12 mm below the base): `heap_size` x1.5-x4 scales the base and the cylinder and
/// the count with the base's area, the particles and the step as they were; `particle_size`
/// x0.5-x2 scales the diameter, the count over its cube, the step with the Rayleigh time
/// (its fraction kept), the removal depth and, coarser, the cylinder's height, the base as
/// it was.
#[test]
fn size_knobs_scale_the_heap_and_coarse_grain_its_particles() {
    let path = scene::shipped(DEFAULT);
    let plan = tradeoff::plan(&path, &[], 2, &[Knob::HeapSize, Knob::ParticleSize]).unwrap();
    let names: Vec<&str> = plan.sweeps.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["reference", "heap_size", "particle_size"]);
    let r = &plan.reference;
    assert_eq!(r.base_radius_m, Some(0.02));
    let (_, p0) = scene::load(&path, &[]).unwrap();
    let f0 = p0.dt_over_rayleigh();
    for (name, sweep) in &plan.sweeps[1..] {
        let runs = sweep.expand();
        assert_eq!(runs.len(), 4 * 2, "{name}");
        for run in runs {
            let (sc, p) = scene::load(&path, &run.sets).unwrap();
            let k = r.value_of(Knob::from_name(name), run.values[0]);
            let base = sc.base.as_ref().unwrap().radius_m;
            let cyl = sc.cylinder.as_ref().unwrap().radius_m.unwrap();
            let count = p.fill.as_ref().unwrap().count as f64;
            let removal = sc.removal.below_base_m.unwrap();
            let height = sc.cylinder.as_ref().unwrap().height_m;
            if *name == "heap_size" {
                assert!(HEAP_SIZE_FACTORS.iter().any(|&f| near(f, k)), "{k}");
                assert!(near(base, 0.02 * k) && near(cyl, 0.02 * k), "{base} {cyl}");
                assert_eq!(count, (1500.0 * k * k).round());
                assert!(
                    near(p.max_diameter(), 0.004) && near(p.dt_s, 1e-6),
                    "{run:?}"
                );
                assert!(near(removal, 0.012) && near(height, 0.2));
            } else {
                assert!(PARTICLE_SIZE_FACTORS.iter().any(|&f| near(f, k)), "{k}");
                assert!(near(p.max_diameter(), 0.004 * k), "{}", p.max_diameter());
                assert_eq!(count, (1500.0 / k.powi(3)).round());
                assert!(near(p.dt_over_rayleigh(), f0), "{}", p.dt_over_rayleigh());
                assert!(near(p.dt_s, 1e-6 * k), "{}", p.dt_s);
                assert!(near(removal, 0.012 * k) && near(base, 0.02) && near(cyl, 0.02));
                assert!(near(height, 0.2 * k.max(1.0)), "{height}");
            }
        }
    }
    assert_eq!(
        (r.on_axis(Knob::HeapSize), r.on_axis(Knob::ParticleSize)),
        (1.0, 1.0)
    );
}

#[test]
fn a_scene_the_size_knobs_cannot_scale_is_refused_by_name() {
    let path = scene::shipped(DEFAULT);
    let plan = |sets: &[&str], k: Knob| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        format!(
            "{:#}",
            tradeoff::plan(&path, &sets, 2, &[k])
                .err()
                .expect("refused")
        )
    };
    // A size distribution (the scene's diameter as a range).
    let dir = super::common::files::temp_dir("size-knobs");
    let ranged = dir.join("ranged.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("diameter_m = 0.004"));
    std::fs::write(
        &ranged,
        text.replace("diameter_m = 0.004", "diameter_range_m = [0.003, 0.005]"),
    )
    .unwrap();
    let e = tradeoff::plan(&ranged, &[], 2, &[Knob::ParticleSize]).err();
    let e = format!("{:#}", e.expect("a size distribution is refused"));
    assert!(e.contains("diameter_range_m"), "{e}");
    let e = plan(
        &["fill.box_m=[[-0.02, -0.02, 0.0], [0.02, 0.02, 0.1]]"],
        Knob::HeapSize,
    );
    assert!(e.contains("fill.box_m"), "{e}");
}

/// A variant of `knob` at `value` keeping `kept` particles over `runs` finished runs, both
/// estimates with seed sd `sd`, `wall_s` a run.
fn variant(knob: &str, value: f64, kept: f64, runs: usize, sd: f64, wall_s: f64) -> Variant {
    let e = Estimate {
        mean: 38.0,
        sd,
        ..Default::default()
    };
    Variant {
        knob: knob.into(),
        value,
        swept: value,
        runs_done: runs,
        runs_failed: 0,
        wall_s,
        measure_s: None,
        reference_measure_s: None,
        particle_steps: 0.0,
        particles_final: Some(kept),
        speedup: 1.0,
        equal_area: e,
        profile: e,
        standard_error_kind: SeKind::Independent,
        peak_overlap_ratio: 0.01,
        energy_gain: Some(false),
        lost_through_walls: Some(0),
        verdict: Verdict::Accurate,
        failure: None,
        pareto_equal_area: false,
        pareto_profile: false,
    }
}

/// The answer is the heap keeping the fewest particles whose seed sd is within 0.5 deg on
/// both estimates over 3 runs or more (not a heap of 2 runs, nor the reference when it
/// spreads more); the size variants, though faster and "accurate", are no cheaper method.
#[test]
fn the_smallest_honest_heap_is_answered_and_sizes_are_no_cheaper_method() {
    let vars = vec![
        variant("reference", 0.03, 140.0, 5, 0.96, 33.0),
        variant("heap_size", 2.0, 600.0, 2, 0.30, 130.0),
        variant("heap_size", 3.0, 1400.0, 5, 0.45, 300.0),
        variant("heap_size", 4.0, 2500.0, 5, 0.30, 600.0),
        variant("particle_size", 2.0, 18.0, 5, 0.2, 2.0),
        variant("dt", 0.05, 140.0, 5, 0.9, 20.0),
    ];
    let mut vars = vars;
    // (The coarse heap meets the sd goal on one estimate only.)
    vars[4].profile.sd = 4.0;
    let best = convergence::smallest_honest(&vars).expect("an answer");
    assert_eq!((best.knob.as_str(), best.value), ("heap_size", 3.0));
    let dir = super::common::files::temp_dir("size-report");
    let r = tradeoff::plan(&scene::shipped(DEFAULT), &[], 5, &[Knob::HeapSize])
        .unwrap()
        .reference;
    let w = tradeoff::report::write(&dir, &r, &vars).unwrap();
    let cheapest = w.cheapest.expect("a cheapest");
    assert_eq!(cheapest.knob, "dt", "a size variant is no cheaper method");
    let md = std::fs::read_to_string(dir.join("index.md")).unwrap();
    assert!(
        md.contains("**heap_size x3 (1400 particles kept, 300.0 s a run)**"),
        "{md}"
    );
    for f in ["size_convergence.png", "size_sd.png"] {
        assert!(
            w.files.iter().any(|x| x == f) && dir.join(f).exists(),
            "{f}"
        );
    }
}
