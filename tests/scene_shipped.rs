//! Tests of the shipped scenes (scenes/): every one loads and validates, and the study's
//! heaps are what docs/procedure.md and the study's tables say (the default heap, the LIGGGHTS
//! twin, the heat heap, the seed scenes of Table 2). The scene format's errors and overrides
//! are in tests/scene.rs.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use repose::scene::{self, load, SimParams, Stage, ViewKind};

fn mat(p: &SimParams, name: &str) -> usize {
    p.materials
        .iter()
        .position(|m| m.name == name)
        .unwrap_or_else(|| panic!("no material {name}"))
}

fn toml_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            toml_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "toml") {
            out.push(p);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Shipped scenes

#[test]
fn every_shipped_scene_loads_and_validates() {
    let mut files = Vec::new();
    toml_files(&scene::shipped("scenes"), &mut files);
    // Sweep files are not scenes (tests/sweep.rs checks them and the scenes they make).
    files.retain(|f| !f.components().any(|c| c.as_os_str() == "sweeps"));
    files.sort();
    assert!(
        files.len() >= 7,
        "expected the shipped scenes, found {files:?}"
    );
    for f in &files {
        let (_, p) = load(f, &[]).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(
            p.dt_s > 0.0 && p.dt_s < p.rayleigh_time_s,
            "{}",
            f.display()
        );
        let n = p.explicit.len() + p.fill.as_ref().map_or(0, |f| f.count);
        assert!(n > 0, "{}: no particles", f.display());
    }
    for must in [
        "paper-default.toml",
        "paper-heat.toml",
        "seeds/rapeseed.toml",
        "seeds/rye.toml",
        "seeds/wheat.toml",
        "seeds/faba-bean.toml",
    ] {
        assert!(
            files.iter().any(|f| f.ends_with(must)),
            "scenes/{must} is missing"
        );
    }
}

#[test]
fn paper_default_is_the_studys_heap() {
    let (_, p) = load(&scene::shipped("scenes/paper-default.toml"), &[]).unwrap();
    assert_eq!(p.fill.as_ref().unwrap().count, 1500);
    assert_eq!(p.dt_s, 1e-6);
    // docs/model.md 1.5: about 3.6e-5 s for Table 1 (the study prints 2.9e-5 s, from a formula
    // with E in place of G that gives 2.3e-5 s).
    assert!(
        p.rayleigh_time_s > 3.4e-5 && p.rayleigh_time_s < 3.8e-5,
        "T_R = {}",
        p.rayleigh_time_s
    );
    let m = &p.materials[mat(&p, "particle")];
    assert_eq!(m.diameter_m, [0.004, 0.004]);
    assert_eq!(m.youngs_modulus_pa, 1e8);
    assert_eq!(m.sliding_friction, 0.35);
    assert_eq!(m.rolling_friction, 0.15);
    assert!(!p.heat);
}

/// The LIGGGHTS benchmark's twin (bench/liggghts/heap.toml) is the study's heap as the deck
/// runs it: paper-default's particles and materials, the deck's dt (5e-6 s), fixed stage
/// times (70,000 and 140,000 steps), the deck's floor 10 mm below the base, and nothing
/// measured or written that the deck does not do.
#[test]
fn liggghts_twin_is_the_decks_heap() {
    let (_, p) = load(&scene::shipped("bench/liggghts/heap.toml"), &[]).unwrap();
    let (_, d) = load(&scene::shipped("scenes/paper-default.toml"), &[]).unwrap();
    assert_eq!(p.dt_s, 5e-6);
    assert_eq!(
        p.fill.as_ref().unwrap().count,
        d.fill.as_ref().unwrap().count
    );
    for name in ["particle", "wall"] {
        let (a, b) = (&p.materials[mat(&p, name)], &d.materials[mat(&d, name)]);
        assert_eq!(
            (
                a.diameter_m,
                a.youngs_modulus_pa,
                a.poisson_ratio,
                a.restitution
            ),
            (
                b.diameter_m,
                b.youngs_modulus_pa,
                b.poisson_ratio,
                b.restitution
            )
        );
        assert_eq!(
            (
                a.density_kg_m3,
                a.sliding_friction,
                a.rolling_friction,
                a.rolling_damping
            ),
            (
                b.density_kg_m3,
                b.sliding_friction,
                b.rolling_friction,
                b.rolling_damping
            )
        );
    }
    let steps: Vec<u64> = p
        .stages
        .iter()
        .filter_map(|s| match s {
            scene::Stage::Run { duration_s, .. } => Some((duration_s / p.dt_s).round() as u64),
            _ => None,
        })
        .collect();
    assert_eq!(steps, [70_000, 140_000]);
    assert!(matches!(p.stages[1], scene::Stage::Release {}));
    assert!((p.removal_z_m.unwrap() + 0.01).abs() < 1e-12);
    assert!(!p.measure.enabled && !p.output.checkpoints && !p.heat);
}

#[test]
fn paper_heat_is_paper_default_with_heat() {
    let (sc, p) = load(&scene::shipped("scenes/paper-heat.toml"), &[]).unwrap();
    let (_, d) = load(&scene::shipped("scenes/paper-default.toml"), &[]).unwrap();
    assert_eq!(p.name, "paper-heat");
    assert!(p.heat);
    assert_eq!(sc.base.as_ref().unwrap().temperature_k, Some(800.0));
    assert_eq!(p.walls[p.base_wall.unwrap()].temperature_k, Some(800.0));
    let f = p.fill.as_ref().unwrap();
    assert_eq!(f.temperature_k, 300.0);
    assert_eq!(f.count, d.fill.as_ref().unwrap().count);
    assert_eq!(p.dt_s, d.dt_s);
    assert_eq!(p.stages.len(), d.stages.len() + 1);
    // Conduction and the trace in the heat stage only, its heating scaled x 1e4.
    assert_eq!(p.heat_stages, Some(vec!["heat".to_string()]));
    assert_eq!(p.output.trace_stages, Some(vec!["heat".to_string()]));
    assert_eq!(p.heat_time_scale, 1e3);
    assert!(p.output.trace_every_steps > 0 && !p.output.trace_contacts);
    match p.stages.last().unwrap() {
        Stage::Run { name, duration_s } => {
            assert_eq!(name, "heat");
            assert_eq!(*duration_s, 1.0);
        }
        s => panic!("the last stage should be the heat run, is {s:?}"),
    }
    // The stage before it is the run-off settle, after the release.
    assert!(
        matches!(&p.stages[p.stages.len() - 2], Stage::Settle { name, .. } if name == "run_off")
    );
    assert!(matches!(&p.stages[p.stages.len() - 3], Stage::Release {}));
    // Same material as the default.
    let (a, b) = (
        &p.materials[mat(&p, "particle")],
        &d.materials[mat(&d, "particle")],
    );
    assert_eq!(a.density_kg_m3, b.density_kg_m3);
    assert_eq!(a.conductivity_w_m_k, b.conductivity_w_m_k);
    assert_eq!(a.heat_capacity_j_kg_k, b.heat_capacity_j_kg_k);
}

#[test]
fn seed_scenes_follow_table_2() {
    // seed, density, diameter, mu_r, base radius
    let table = [
        ("rapeseed", 1230.0, 1.8e-3, 3.0, 0.02),
        ("rye", 1210.0, 2.5e-3, 1.5, 0.02),
        ("wheat", 1300.0, 3.4e-3, 3.1, 0.02),
        ("faba-bean", 1130.0, 8.6e-3, 3.3, 0.043),
    ];
    for (seed, rho, d, mur, r) in table {
        let path = scene::shipped(&format!("scenes/seeds/{seed}.toml"));
        let (sc, p) = load(&path, &[]).unwrap_or_else(|e| panic!("{seed}: {e}"));
        let m = &p.materials[mat(&p, "particle")];
        assert_eq!(m.density_kg_m3, rho, "{seed}");
        assert_eq!(m.diameter_m, [d, d], "{seed}");
        assert_eq!(m.rolling_friction, mur, "{seed}");
        // Every other value is Table 1.
        assert_eq!(m.youngs_modulus_pa, 1e8, "{seed}");
        assert_eq!(m.poisson_ratio, 0.25, "{seed}");
        assert_eq!(m.restitution, 0.3, "{seed}");
        assert_eq!(m.sliding_friction, 0.35, "{seed}");
        let w = &p.materials[mat(&p, "wall")];
        assert_eq!(w.density_kg_m3, 1137.0, "{seed}");
        assert_eq!(w.rolling_friction, 0.15, "{seed}");
        assert_eq!(p.walls[p.base_wall.unwrap()].material, mat(&p, "wall"));
        assert_eq!(p.walls[p.cylinder_wall.unwrap()].material, mat(&p, "wall"));
        assert_eq!(sc.base.as_ref().unwrap().radius_m, r, "{seed}");
        assert_eq!(sc.cylinder.as_ref().unwrap().radius_m, Some(r), "{seed}");
        // The count from the column height (docs/procedure.md 1), not a given count.
        let f = sc.fill.as_ref().unwrap();
        assert_eq!(f.count, None, "{seed}");
        assert_eq!(f.column_height_m, Some(0.07), "{seed}");
        let want = (0.6 * PI * r * r * 0.07 / (PI / 6.0 * d * d * d)).round() as usize;
        assert_eq!(p.fill.as_ref().unwrap().count, want, "{seed}");
        // The wheat heap draws the report's heap structure (force chains, base contacts).
        if seed == "wheat" {
            for v in [
                ViewKind::Shaded,
                ViewKind::ForceChains,
                ViewKind::BaseStress,
            ] {
                assert!(sc.render.stills.contains(&v), "wheat renders {v:?}");
            }
        }
        // The file comment quotes the count `repose check` prints.
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains(&format!("{want} particles")),
            "{seed}: the comment should give the count {want}"
        );
        assert_eq!(p.dt_s, 1e-6, "{seed}");
        assert!(p.dt_s < 0.1 * p.rayleigh_time_s, "{seed}");
    }
}

// ---------------------------------------------------------------------------------------
// Bad fields: dotted path, allowed range, line
