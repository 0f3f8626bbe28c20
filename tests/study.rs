//! The study's tools on synthetic data with known answers: the eq. 13 fit, the verdicts on
//! the study's findings, the radial base-stress profile, and a report written from a real
//! (tiny) sweep.

use std::path::Path;

use repose::physics::{Contact, Load, Particle};
use repose::study::fit::{self, Eq13, STUDY};
use repose::study::report::{self, Expect, Point};

mod common;
use common::files::temp_dir;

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
    // docs/procedure.md 3: +23 gives 21.3 deg at Table 1 and 40.1 deg at mu_s = 1.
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
    let (ok, text) = report::verdict(Expect::Plateau(7.0), &plateau, "mu_r");
    assert!(
        ok && text.contains("rises by 20.0 deg from 0 to 7 and by at most 0.5 deg beyond"),
        "{text}"
    );
    // A fall past 7 is no further rise, said as such.
    let falls = [pt(0.0, &[20.0]), pt(7.0, &[40.0]), pt(10.0, &[39.0])];
    let (ok, text) = report::verdict(Expect::Plateau(7.0), &falls, "mu_r");
    assert!(ok && text.contains("and not at all beyond"), "{text}");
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
        scene: None,
        non_finite: Vec::new(),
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
            no_cost_limit: false,
            batch: 1,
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

/// Particles of a synthetic heat trace: (id, x, z) with y = 0; three layers of 4 mm above a
/// base at z = 0: layer 0 four at r = 2 mm (centre) and four at 16 mm (edge), layer 1 two at
/// 1 mm and two at 10 mm, layer 2 one on the axis.
const HEAT_HEAP: [(u32, f64, f64); 13] = [
    (0, 0.002, 0.002),
    (1, -0.002, 0.002),
    (2, 0.0, 0.002),
    (3, 0.0, 0.002),
    (4, 0.016, 0.002),
    (5, -0.016, 0.002),
    (6, 0.0, 0.002),
    (7, 0.0, 0.002),
    (8, 0.001, 0.0055),
    (9, -0.001, 0.0055),
    (10, 0.01, 0.0055),
    (11, -0.01, 0.0055),
    (12, 0.0, 0.009),
];

/// y of the synthetic particles (ids 2, 3 and 6, 7 sit on the y axis).
fn heat_y(id: u32) -> f64 {
    match id {
        2 => 0.002,
        3 => -0.002,
        6 => 0.016,
        7 => -0.016,
        _ => 0.0,
    }
}

/// A heat run's folder with a synthetic trace: records at t = 1.00, 1.01, 1.02, 1.03 s of a
/// stage `heat` scaled x 100 (heating times 0, 1, 2, 3 s); the first record has no rates (as
/// at a stage's first step). Edge temperatures rise by `edge_k` per second, centre ones by
/// `centre_k`; the layers' net heat rates per particle are `rates[record - 1]`.
fn heat_run(dir: &Path, edge_k: f64, centre_k: f64, rates: [[f64; 3]; 3]) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(
        dir.join("scene.toml"),
        "name = \"synthetic-heat\"\n[materials.particle]\ndiameter_m = 0.004\n[base]\nradius_m = 0.02\n[cylinder]\nradius_m = 0.02\nheight_m = 0.1\n[fill]\ncount = 13\n\
         [[stages]]\nkind = \"settle\"\nname = \"fill\"\n[[stages]]\nkind = \"release\"\n\
         [[stages]]\nkind = \"run\"\nname = \"heat\"\nduration_s = 0.03\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("result.json"),
        r#"{"scene_name": "synthetic-heat", "heat": true, "heat_time_scale": 100.0,
            "stages": [{"name": "fill", "kind": "settle", "start_s": 0.0, "end_s": 1.0, "heat": false},
                       {"name": "heat", "kind": "run", "start_s": 1.0, "end_s": 1.03, "heat": true}]}"#,
    )
    .unwrap();
    let mut csv = String::from(repose::output::trace::HEADER);
    csv.push('\n');
    for k in 0..4 {
        let t = 1.0 + 0.01 * k as f64;
        for &(id, x, z) in &HEAT_HEAP {
            let y = heat_y(id);
            let layer = (z / 0.004) as usize;
            let edge = (x * x + y * y).sqrt() > 0.005 || layer == 2;
            let temp = 300.0 + k as f64 * if edge { edge_k } else { centre_k };
            let q = if k == 0 { 0.0 } else { rates[k - 1][layer] };
            csv += &format!(
                "{t:.9e},particle,{id},,{x:e},{y:e},{z:e},0,0,0,0,0,0,0,0,0,0,0,0,{temp:e},{q:e},0,,,\n"
            );
        }
    }
    std::fs::write(dir.join("trace.csv"), csv).unwrap();
}

/// The heat analysis on a synthetic trace with known answers: layers and parts, the net rate,
/// the layer of the maximum, and each finding's verdict both ways.
#[test]
fn heat_findings_on_a_synthetic_trace() {
    use repose::study::heat;
    let dir = temp_dir("heat");
    let rising = [[3.0, 1.0, 0.5], [1.0, 2.0, 0.5], [0.2, 0.5, 1.0]];
    heat_run(&dir.join("edge"), 10.0, 5.0, rising);
    let a = heat::analyse(&dir.join("edge")).unwrap();
    assert_eq!(a.stage, "heat");
    assert_eq!(a.layer_counts, [8, 4, 1]);
    assert_eq!(a.edge_counts, [(4, 4), (2, 2), (1, 0)]);
    assert_eq!(a.compared_layers(), [0, 1]);
    for (got, want) in a.times_s.iter().zip([0.0, 1.0, 2.0, 3.0]) {
        assert!((got - want).abs() < 1e-9, "{:?}", a.times_s);
    }
    assert!(a.net_w[0].is_nan(), "the first record has no rates");
    for (got, want) in a.net_w[1..].iter().zip([28.5, 16.5, 4.6]) {
        assert!((got - want).abs() < 1e-12, "{:?}", a.net_w);
    }
    assert_eq!((a.max_layer(1), a.max_layer(2), a.max_layer(3)), (0, 1, 2));
    assert_eq!(a.rises(0, 2), (20.0, 10.0));
    let f = heat::findings(&a).unwrap();
    assert_eq!(f.len(), 3);
    assert!(f.iter().all(|f| f.ok), "{f:#?}");
    // The edge's lead: 0, 5, 10, 15 K at the four records, in both compared layers.
    assert!(
        f[0].ours
            .contains("+7.5 K against the centre's on average, +15.0 K at most (after 3 s)"),
        "{}",
        f[0].ours
    );
    assert!(
        f[0].ours.contains("leads in 2 of 2 layers"),
        "{}",
        f[0].ours
    );
    assert!(
        f[1].ours.contains("28.500 W") && f[1].ours.contains("4.600 W"),
        "{}",
        f[1].ours
    );
    assert!(
        f[2].ours
            .contains("layer 0 from 1 s, layer 1 from 2 s, layer 2 from 3 s"),
        "{}",
        f[2].ours
    );

    // The centre ahead, a rate that does not fall and a maximum that stays at the bottom.
    let flat = [[3.0, 1.0, 0.5], [3.0, 1.0, 0.5], [3.1, 1.0, 0.5]];
    heat_run(&dir.join("centre"), 5.0, 10.0, flat);
    let f = heat::findings(&heat::analyse(&dir.join("centre")).unwrap()).unwrap();
    assert!(f.iter().all(|f| !f.ok), "{f:#?}");

    // No trace, or a run without heat: named errors.
    std::fs::remove_file(dir.join("centre/trace.csv")).unwrap();
    let e = format!("{:#}", heat::analyse(&dir.join("centre")).unwrap_err());
    assert!(e.contains("trace_every_steps"), "{e}");
}

/// A real heat run of the tiny heap: conduction only in the stage `heat_stages` names (the
/// temperatures are the fill's, bit for bit, before it), the trace only in that stage from its
/// first step, and the report's heat section with its three findings.
#[test]
fn heat_stages_trace_stages_and_the_heat_report() {
    let dir = temp_dir("heat-run");
    let tiny = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny-heap.toml");
    let sets: Vec<String> = [
        "physics.heat=true",
        "physics.heat_time_scale=1000",
        "physics.heat_stages=[\"heat\"]",
        "base.temperature_k=800",
        "fill.temperature_k=300",
        "stages=[{kind=\"settle\",name=\"fill\",min_time_s=0.02,max_time_s=0.04},{kind=\"release\"},{kind=\"settle\",name=\"run_off\",max_time_s=0.05},{kind=\"run\",name=\"heat\",duration_s=0.01}]",
        "output.trace_every_steps=100",
        "output.trace_contacts=false",
        "output.trace_stages=[\"heat\"]",
        "render.stills=[]",
        "render.video=[]",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let (scene, params) = repose::scene::load(&tiny, &sets).unwrap();
    let out = dir.join("run");
    let res = repose::run::run(
        &scene,
        params,
        &repose::run::RunOptions {
            out_dir: out.clone(),
            backend: repose::run::Backend::Cpu,
            progress: false,
            stage_lines: false,
            control: None,
        },
    )
    .unwrap();
    assert!(res.heat && res.heat_time_scale == 1000.0);
    let st = &res.stages;
    assert_eq!(st.len(), 4);
    for s in &st[..3] {
        assert!(!s.heat, "{}", s.name);
        assert_eq!(
            s.mean_temperature_k,
            Some(300.0),
            "{}: no conduction",
            s.name
        );
    }
    assert!(st[3].heat);
    let heated = st[3].mean_temperature_k.unwrap();
    assert!(heated > 300.5 && heated < 800.0, "{heated}");
    // The trace: records only in the heat stage, the first at its first step.
    let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let times: std::collections::BTreeSet<String> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().to_string())
        .collect();
    let t: Vec<f64> = times.iter().map(|s| s.parse().unwrap()).collect();
    let t0 = t.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(
        (t0 - st[3].start_s).abs() < 1e-9,
        "{t0} vs {}",
        st[3].start_s
    );
    assert!(t.iter().all(|&x| x <= st[3].end_s + 1e-9));
    assert!(t.len() >= 3, "{} records", t.len());
    let rep = dir.join("report");
    let index = report::report(std::slice::from_ref(&out), &rep).unwrap();
    let md = std::fs::read_to_string(index).unwrap();
    for f in [
        "Edge particles heat faster",
        "The net heat rate falls",
        "moves from the bottom of the heap to the top",
    ] {
        assert!(md.contains(f), "no finding `{f}` in\n{md}");
    }
    for png in ["run-net-heat-rate.png", "run-layer-heat-rate.png"] {
        assert!(rep.join(png).exists(), "{png}");
    }
}

/// The Table 2 validation takes each seed's runs at Table 2's rolling friction for the
/// finding, and lists runs of the same seed at another mu_r beside them.
#[test]
fn table2_validation_separates_other_rolling_friction() {
    let dir = temp_dir("table2");
    let seed = |sub: &str, name: &str, mu_r: f64, angle: f64| {
        let d = dir.join("seeds").join(sub);
        std::fs::create_dir_all(&d).unwrap();
        let r = serde_json::json!({
            "scene_name": name, "angle_deg": angle, "angle_spread_deg": 0.5,
            "particles_initial": 1000, "particles_final": 300, "heat": false,
            "scene": {"materials": {"particle": {"rolling_friction": mu_r}}}
        });
        std::fs::write(d.join("result.json"), r.to_string()).unwrap();
    };
    seed("wheat", "wheat", 3.1, 29.0);
    seed("wheat-low", "wheat", 0.031, 20.0);
    seed("rye", "rye", 1.5, 24.0);
    let rep = dir.join("report");
    let index = report::report(&[dir.join("seeds")], &rep).unwrap();
    let md = std::fs::read_to_string(index).unwrap();
    assert!(
        md.contains("| wheat | 3.1 (Table 2) | 27 | 29.0 +- 0.5 | +2.0 | 300 of 1000 |"),
        "{md}"
    );
    assert!(
        md.contains("| wheat | 0.031 | 27 | 20.0 +- 0.5 | -7.0 |"),
        "{md}"
    );
    // The finding: the Table 2 runs only (largest difference 3.0, rye), within a few degrees;
    // the other run is named with its own difference.
    let line = md
        .lines()
        .find(|l| l.contains("four seeds' experimental angles"))
        .unwrap();
    assert!(line.contains("| yes |") && line.contains("2 of 4 seeds run at Table 2's mu_r; largest difference from the experiment 3.0 deg"), "{line}");
    assert!(
        line.contains("wheat at mu_r = 0.031: 20.0 deg (-7.0)"),
        "{line}"
    );
    assert!(rep.join("seeds.png").exists());
}

/// Values in the verdicts are shown to 12 significant digits: 3e8 Pa in GPa is 0.3.
#[test]
fn verdict_values_are_shown_without_float_noise() {
    let (_, text) = report::verdict(
        Expect::None,
        &[pt(3e8 * 1e-9, &[40.0, 41.0]), pt(1.0, &[40.5, 40.0])],
        "E (GPa)",
    );
    assert!(text.contains("E (GPa) 0.3-1 "), "{text}");
}

/// The forms beside eq. 13 (`study::forms`) on the study's own friction grids, every
/// planned run (docs/study/data/friction-surface.csv and rolling-friction-fine.csv, 144
/// runs): eq. 13's cubic in mu_r cannot follow the jump from no rolling resistance to a heap
/// and predicts held-out cells badly (13.4 deg); a form that levels off in mu_r predicts
/// them about three times better (4.7), and is chosen.
#[test]
fn a_saturating_form_predicts_the_friction_surface_better_than_eq13() {
    use repose::study::forms::{self, Form};
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/study/data");
    let mut pts: Vec<(f64, f64, f64)> = Vec::new();
    for grid in ["friction-surface.csv", "rolling-friction-fine.csv"] {
        let mut r = csv::Reader::from_path(data.join(grid)).unwrap();
        let h = r.headers().unwrap().clone();
        let col = |n: &str| h.iter().position(|c| c == n).unwrap();
        let (s, m, st, a) = (
            col("materials.particle.sliding_friction"),
            col("materials.particle.rolling_friction"),
            col("status"),
            col("angle_deg"),
        );
        pts.extend(
            r.records()
                .map(|x| x.unwrap())
                .filter(|x| &x[st] == "done")
                .map(|x| {
                    (
                        x[s].parse().unwrap(),
                        x[m].parse().unwrap(),
                        x[a].parse().unwrap(),
                    )
                }),
        );
    }
    assert_eq!(pts.len(), 144, "the two grids' 72 runs each");
    let (fits, best) = forms::choose(&pts).unwrap();
    for f in &fits {
        eprintln!(
            "{:<24} {:>2} terms  rms {:6.2}  held-out {:6.2}  AIC {:7.1}",
            f.form.name(),
            f.form.terms().len(),
            f.rms_deg,
            f.held_out_rms_deg,
            f.aic
        );
    }
    assert_eq!(fits[0].form, Form::Eq13);
    assert!(
        matches!(fits[best].form, Form::Saturating(_)),
        "{:?}",
        fits[best].form
    );
    assert!(
        fits[best].held_out_rms_deg < 0.4 * fits[0].held_out_rms_deg,
        "{} against eq. 13's {}",
        fits[best].held_out_rms_deg,
        fits[0].held_out_rms_deg
    );
}

/// The report's friction-surface section on a forged sweep of the shipped grid (4 x 6
/// cells, 2 seeds) whose angles level off in mu_r: eq. 13's fit and coefficients as
/// before, then every form with its held-out error, a saturating one chosen, and each
/// cell's residuals under both.
#[test]
fn the_surface_section_chooses_a_form_by_its_held_out_error() {
    let dir = temp_dir("surface-forms");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut s =
        repose::sweep::Sweep::load(&root.join("scenes/sweeps/friction-surface.toml")).unwrap();
    s.seeds = vec![1, 2];
    let out = dir.join("friction-surface");
    let plan = repose::sweep::Plan {
        runs: s.expand(),
        sweep: s,
    };
    std::fs::create_dir_all(out.join("runs")).unwrap();
    std::fs::write(
        out.join("sweep.json"),
        serde_json::to_string(&plan).unwrap(),
    )
    .unwrap();
    for r in &plan.runs {
        let (mu_s, mu_r) = (r.values[0], r.values[1]);
        let u = mu_r / (mu_r + 0.1);
        let angle = 4.0 + 30.0 * u + 8.0 * mu_s * u + 0.3 * jitter(r.index);
        let d = out.join("runs").join(&r.key);
        std::fs::create_dir_all(&d).unwrap();
        // The steps as the sweep zips them: 0.5 T_R, 1e-6 s (0.0274 T_R) from mu_r = 5.
        let (dt, tr) = if mu_r >= 5.0 {
            (1e-6, 0.0274)
        } else {
            (1.826e-5, 0.5)
        };
        let v = serde_json::json!({
            "angle_deg": angle, "angle_profile_deg": angle,
            "particles_initial": 1500, "particles_final": 140,
            "dt_s": dt, "dt_over_rayleigh": tr,
        });
        std::fs::write(d.join("result.json"), v.to_string()).unwrap();
    }
    let index = report::report(std::slice::from_ref(&out), &dir.join("report")).unwrap();
    let md = std::fs::read_to_string(&index).unwrap();
    assert!(
        md.contains(
            "friction-surface: 48 of 48 runs (4 x 6 values x 2 seeds planned, at dt \
             1.000e-6-1.826e-5 s (0.03-0.50 T_R))"
        ),
        "{md}"
    );
    assert!(md.contains("| form | terms | RMS residual (deg) | held-out RMS (deg) | AIC |"));
    let chosen = md
        .lines()
        .find(|l| l.contains("**(chosen)**"))
        .unwrap_or_else(|| panic!("no form chosen:\n{md}"));
    // (Which knee from 0.05 up, the grid hardly tells: 0.26-0.28 deg held out.)
    assert!(chosen.starts_with("| saturating, knee "), "{chosen}");
    let name = chosen[2..].split(" **").next().unwrap();
    assert!(
        md.contains(&format!("| mu_s | mu_r | runs | eq. 13 | {name} |")),
        "{md}"
    );
    // eq. 13 misses its cells by degrees where the response bends.
    assert!(md.contains("| 1 | 0 | 2 | -12.6 |"), "{md}");
    assert!(dir.join("report/fitted-surface.png").exists());
    assert!(dir.join("report/fitted-surface-low.png").exists());
}
