//! The study's tools on synthetic data with known answers: the eq. 13 fit, the verdicts on
//! the study's findings, the radial base-stress profile, and a report written from a real
//! (tiny) sweep.

use std::path::{Path, PathBuf};

use repose::physics::{Contact, Load, Particle};
use repose::study::fit::{self, Eq13, STUDY};
use repose::study::report::{self, Expect, Point};

/// A deterministic pseudo-random sequence in [-1, 1] (no rand dependency needed here).
fn jitter(i: usize) -> f64 {
    let x = ((i as f64 + 1.0) * 12.9898).sin() * 43758.5453;
    2.0 * (x - x.floor()) - 1.0
}

#[test]
fn eq13_fit_recovers_known_coefficients() {
    let known = Eq13([-50.0, 0.004, 100.0, -0.05, -30.0, 0.9, 25.0]);
    let mu_s = [0.1, 0.35, 0.5, 0.65, 1.0];
    let mu_r = [0.0, 1.5, 3.0, 5.0, 10.0];
    let mut pts = Vec::new();
    for &s in &mu_s {
        for &r in &mu_r {
            pts.push((s, r, known.eval(s, r)));
        }
    }
    // Exact data: the coefficients come back to 1e-9 relative.
    let f = fit::fit(&pts).unwrap();
    for (got, want) in f.coefficients.0.iter().zip(&known.0) {
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1.0),
            "{got} vs {want}"
        );
    }
    assert!(f.rms_deg < 1e-9 && (f.r2 - 1.0).abs() < 1e-12);
    // With +-0.5 deg of noise the surface is recovered to within the noise everywhere on the
    // sampled box, and the RMS residual is below the noise amplitude.
    let noisy: Vec<(f64, f64, f64)> = pts
        .iter()
        .enumerate()
        .map(|(i, p)| (p.0, p.1, p.2 + 0.5 * jitter(i)))
        .collect();
    let g = fit::fit(&noisy).unwrap();
    assert!(g.rms_deg < 0.5, "rms {}", g.rms_deg);
    let mut worst: f64 = 0.0;
    for k in 0..=20 {
        for l in 0..=20 {
            let (s, r) = (0.1 + 0.9 * k as f64 / 20.0, 10.0 * l as f64 / 20.0);
            worst = worst.max((g.coefficients.eval(s, r) - known.eval(s, r)).abs());
        }
    }
    eprintln!(
        "noisy fit: rms {:.3} deg, worst surface error {worst:.3} deg",
        g.rms_deg
    );
    assert!(worst < 1.0, "{worst}");
    // Three values of a friction cannot fix a cubic: an error that says so.
    let few: Vec<(f64, f64, f64)> = pts
        .iter()
        .filter(|p| p.0 != 0.5 && p.0 != 0.65)
        .copied()
        .collect();
    let e = fit::fit(&few).unwrap_err();
    assert!(format!("{e}").contains("at least 4 values"), "{e}");
}

#[test]
fn study_surface_with_the_corrected_constant() {
    // SPEC section 4: +23 gives 21.4 deg at Table 1 and 40 deg at mu_s = 1.
    assert!(
        (STUDY.eval(0.35, 0.15) - 21.3).abs() < 0.1,
        "{}",
        STUDY.eval(0.35, 0.15)
    );
    assert!(
        (STUDY.eval(1.0, 0.15) - 40.1).abs() < 0.1,
        "{}",
        STUDY.eval(1.0, 0.15)
    );
}

fn pt(x: f64, angles: &[f64]) -> Point {
    Point {
        x,
        angles: angles.to_vec(),
        profiles: vec![],
        azimuth_spreads: vec![0.5; angles.len()],
        kept: vec![],
    }
}

#[test]
fn verdicts_follow_the_numbers() {
    // No effect: within twice the noise (seed sd 1 deg) -> reproduced; a 6 deg rise -> not.
    let flat = [
        pt(1.0, &[40.0, 41.0, 42.0]),
        pt(2.0, &[41.5, 40.5, 42.5]),
        pt(3.0, &[39.5, 40.5, 41.5]),
    ];
    assert!((report::noise(&flat) - 1.0).abs() < 1e-12);
    assert!(report::verdict(Expect::None, &flat, "x").0);
    let rising = [pt(1.0, &[40.0, 41.0, 42.0]), pt(3.0, &[46.0, 47.0, 48.0])];
    let (ok, text) = report::verdict(Expect::None, &rising, "x");
    assert!(!ok && text.contains("range 6.0"), "{text}");
    // Falls by under 3: a 2 deg fall is reproduced, a 4 deg fall or a rise is not.
    let fall2 = [pt(0.0, &[41.0]), pt(1.0, &[39.0])];
    assert!(report::verdict(Expect::Falls(3.0), &fall2, "e").0);
    let fall4 = [pt(0.0, &[43.0]), pt(1.0, &[39.0])];
    assert!(!report::verdict(Expect::Falls(3.0), &fall4, "e").0);
    assert!(
        !report::verdict(
            Expect::Falls(3.0),
            &[pt(0.0, &[39.0]), pt(1.0, &[40.0])],
            "e"
        )
        .0
    );
    // Rises: a doubling is, a flat line is not.
    let rises = [pt(0.1, &[20.0]), pt(0.35, &[30.0]), pt(1.0, &[40.0])];
    let (ok, text) = report::verdict(Expect::Rises(40.0), &rises, "mu_s");
    assert!(
        ok && text.contains("x2.00") && text.contains("30.0 deg at Table 1"),
        "{text}"
    );
    assert!(!report::verdict(Expect::Rises(40.0), &flat, "mu_s").0);
    // Plateau above 7: a rise then a level is, a steady rise past 7 is not.
    let plateau = [
        pt(0.0, &[20.0]),
        pt(3.0, &[35.0]),
        pt(7.0, &[40.0]),
        pt(10.0, &[40.5]),
    ];
    assert!(report::verdict(Expect::Plateau(7.0), &plateau, "mu_r").0);
    let steady = [
        pt(0.0, &[20.0]),
        pt(3.0, &[30.0]),
        pt(7.0, &[40.0]),
        pt(10.0, &[48.0]),
    ];
    assert!(!report::verdict(Expect::Plateau(7.0), &steady, "mu_r").0);
}

fn sphere(id: u32, x: f64, y: f64) -> Particle {
    Particle {
        id,
        material: 0,
        fixed: false,
        radius: 0.002,
        mass: 1e-4,
        inertia: 1e-10,
        pos: glam::DVec3::new(x, y, 0.002),
        vel: glam::DVec3::ZERO,
        omega: glam::DVec3::ZERO,
        temp: 300.0,
    }
}

#[test]
fn base_stress_profile_sums_forces_over_annuli() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (_, p) = repose::scene::load(&root.join("scenes/paper-default.toml"), &[]).unwrap();
    let w = p.base_wall.unwrap() as u32;
    // 4 mm bins on the 20 mm base: a particle at the centre with 1 mN, two at 6 mm (bin 1)
    // with 2 mN each, one at 10 mm (bin 2) touching the cylinder only (not counted).
    let parts = vec![
        sphere(0, 0.0, 0.0),
        sphere(1, 0.006, 0.0),
        sphere(2, 0.0, -0.006),
        sphere(3, 0.01, 0.0),
    ];
    let contact = |partner: u32, f: f64| Contact {
        partner,
        xi: glam::DVec3::ZERO,
        mk: glam::DVec3::ZERO,
        overlap_m: 1e-6,
        normal_n: f,
        tangential_n: 0.0,
    };
    let cp = repose::output::Checkpoint {
        scene_name: "synthetic".into(),
        stage: "test".into(),
        time_s: 0.0,
        steps: 0,
        removed: 0,
        wall_active: vec![true; p.walls.len()],
        lift_start_s: None,
        loads: vec![Load::default(); 4],
        contacts: vec![],
        wall_contacts: vec![
            vec![contact(w, 1e-3)],
            vec![contact(w, 2e-3)],
            vec![contact(w, 2e-3)],
            vec![contact(w + 1, 5e-3)],
        ],
        particles: parts,
    };
    let prof = report::stress_profile(&cp, &p).unwrap();
    assert_eq!(prof.len(), 5);
    let pi = std::f64::consts::PI;
    let a0 = pi * 0.004f64.powi(2);
    let a1 = pi * (0.008f64.powi(2) - 0.004f64.powi(2));
    assert!((prof[0].1 - 1e-3 / a0).abs() < 1e-9, "{:?}", prof[0]);
    assert!((prof[1].1 - 4e-3 / a1).abs() < 1e-9, "{:?}", prof[1]);
    assert_eq!(prof[2].1, 0.0);
    assert!((prof[1].0 - 0.006).abs() < 1e-12);
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("repose-study-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A real sweep of the tiny heap over sliding friction, then the report on it: the table
/// lists every value with its angle, the chart is written, the finding has a verdict.
#[test]
fn report_from_a_tiny_sweep() {
    let dir = temp_dir("report");
    let tiny = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny-heap.toml");
    let text = format!(
        r#"name = "tiny-friction"
scene = "{}"
set = [
  'stages=[{{kind="settle",name="fill",min_time_s=0.005,max_time_s=0.01}},{{kind="release"}},{{kind="run",name="spread",duration_s=0.01}}]',
  "render.stills=[]",
  "render.video=[]",
]
seeds = [1, 2]
[[parameters]]
path = "materials.particle.sliding_friction"
also = ["materials.wall.sliding_friction"]
values = [0.2, 0.6]
label = "sliding friction mu_s"
[study]
finding = "mu_s up to 1: the angle nearly doubles."
eq13 = true
"#,
        tiny.display()
    );
    let f = dir.join("tiny-friction.toml");
    std::fs::write(&f, text).unwrap();
    let s = repose::sweep::Sweep::load(&f).unwrap();
    let out = dir.join("sweep");
    repose::sweep::run_sweep(
        &s,
        &repose::sweep::SweepOptions {
            out_dir: out.clone(),
            backend: repose::run::Backend::Cpu,
            jobs: 2,
            threads_per_job: 1,
            shard: None,
            progress: false,
            retry_failed: false,
        },
    )
    .unwrap();
    let rep = dir.join("report");
    let index = report::report(std::slice::from_ref(&out), &rep).unwrap();
    let md = std::fs::read_to_string(&index).unwrap();
    let rows = repose::sweep::collect(&out).unwrap();
    for v in ["0.2", "0.6"] {
        let angles: Vec<f64> = rows
            .iter()
            .filter(|r| {
                r["materials.particle.sliding_friction"].as_f64() == Some(v.parse().unwrap())
            })
            .map(|r| r["angle_deg"].as_f64().unwrap())
            .collect();
        assert_eq!(angles.len(), 2);
        let m = report::mean(&angles);
        let line = format!("| {v} | 2 | {m:.2} +- {:.2} |", report::sd(&angles));
        assert!(md.contains(&line), "{line} not in\n{md}");
    }
    assert!(
        md.contains("| mu_s up to 1: the angle nearly doubles. |"),
        "{md}"
    );
    assert!(md.contains("![sliding friction mu_s](tiny-friction.png)"));
    let png = std::fs::read(rep.join("tiny-friction.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    // A folder that is neither a sweep nor runs is an error naming it.
    let e = report::report(&[dir.join("nothing")], &rep).unwrap_err();
    assert!(format!("{e:#}").contains("nothing"), "{e:#}");
}
