//! Issue 13's classes of quiet failure, each shown on the binary: a run folder holds one
//! run, never a mix of two.

mod common;
use common::files::{dir_names, repose, temp_dir, text};

#[test]
fn a_second_run_into_a_folder_moves_the_first_aside_and_never_mixes_them() {
    // Before issue 13 a run that stopped left the earlier run's result.json beside its own
    // scene.toml, and `repose render` used the mix.
    let dir = temp_dir("run-folder");
    let out = dir.to_str().unwrap();
    let scene = "scenes/verify/hertz-impact.toml";
    let first = repose(&["run", scene, "--out", out, "--quiet"]);
    assert!(first.status.success(), "{first:?}");
    assert_eq!(
        dir_names(&dir),
        ["checkpoint_run.json", "result.json", "scene.toml"]
    );
    // A second run that stops at its first step (5 m/s at dt = 1e-4 s is too fast).
    let fast = [
        "--set",
        "simulation.dt_past_rayleigh=true",
        "--set",
        "simulation.dt_s=1e-4",
        "--set",
        "particles.0.velocity_m_s=[5.0, 0.0, 0.0]",
    ];
    let second = repose(&[&["run", scene, "--out", out, "--quiet"][..], &fast].concat());
    assert!(!second.status.success(), "{second:?}");
    assert_eq!(
        dir_names(&dir),
        ["checkpoint_failed.json", "previous", "scene.toml"],
        "no result.json of the first run beside the second's scene"
    );
    let here = std::fs::read_to_string(dir.join("scene.toml")).unwrap();
    assert!(here.contains("dt_past_rayleigh = true"), "{here}");
    let prev = dir.join("previous");
    assert_eq!(
        dir_names(&prev),
        ["checkpoint_run.json", "result.json", "scene.toml"]
    );
    let before = std::fs::read_to_string(prev.join("scene.toml")).unwrap();
    assert!(!before.contains("dt_past_rayleigh = true"), "{before}");
    // A third run keeps only the run before it; files a run does not write stay put.
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let third = repose(&["run", scene, "--out", out, "--quiet"]);
    assert!(third.status.success(), "{third:?}");
    assert_eq!(
        dir_names(&dir),
        [
            "checkpoint_run.json",
            "notes.txt",
            "previous",
            "result.json",
            "scene.toml"
        ]
    );
    assert_eq!(dir_names(&prev), ["checkpoint_failed.json", "scene.toml"]);
}

#[test]
fn particles_placed_into_each_other_or_a_wall_are_refused_before_a_step() {
    // Before issue 13 these ran and stopped with time-step advice that did not apply.
    let dir = temp_dir("start-overlap");
    let out = dir.join("run");
    let cases = [
        (
            "scenes/verify/hertz-impact.toml",
            "particles.0.position_m=[-0.0005, 0.0, 0.0]",
            "particles.0 and particles.1 start overlapping by 1.490e-3 m, 74.5%",
        ),
        (
            "scenes/verify/wall-impact.toml",
            "particles.0.position_m=[0.0, 0.0, 0.001]",
            "particles.0 starts 1.000e-3 m into planes.0, 50.0%",
        ),
        (
            "scenes/verify/creep.toml",
            "particles.0.position_m=[0.05, 0.0, 0.0005]",
            "into the [base]",
        ),
    ];
    for (scene, set, want) in cases {
        for cmd in ["check", "run"] {
            let mut args = vec![cmd, scene, "--set", set];
            if cmd == "run" {
                args.extend(["--out", out.to_str().unwrap()]);
            }
            let o = repose(&args);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success(), "{cmd} {scene} --set {set}: {err}");
            assert!(err.contains(want), "`{err}` should contain `{want}`");
            assert!(err.contains("allowed: at most 5%"), "{err}");
            assert!(!err.contains("time step"), "{err}");
        }
        assert!(!out.join("scene.toml").exists(), "refused after writing");
    }
    // The shipped scenes, the verify ones at their static overlaps included, all start.
    for scene in std::fs::read_dir("scenes/verify").unwrap() {
        let path = scene.unwrap().path();
        let o = repose(&["check", path.to_str().unwrap()]);
        assert!(o.status.success(), "{}: {o:?}", path.display());
    }
}

#[test]
fn a_run_that_would_never_finish_is_refused_with_its_cost() {
    // Before issue 13 a dt of 1e-12 s started a run of 4.5e12 steps with no estimate.
    let dir = temp_dir("cost");
    let out = dir.join("run");
    let o = repose(&["check"]);
    let text = String::from_utf8_lossy(&o.stdout);
    // The default heap: (1.5 + 3.0) s of settle caps at 1e-6 s, 1,500 particles.
    assert!(
        text.contains("cost at most: 4.500e6 steps, 6.750e9 particle-steps"),
        "{text}"
    );
    assert!(!text.contains("refuses"), "{text}");
    let tiny = ["--set", "simulation.dt_s=1e-12"];
    let o = repose(&[&["check"][..], &tiny].concat());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{o:?}");
    assert!(text.contains("4.500e12 steps"), "{text}");
    assert!(
        text.contains("repose run refuses it without --no-cost-limit"),
        "{text}"
    );
    let o = repose(&[&["run", "--out", out.to_str().unwrap()][..], &tiny].concat());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("years on the CPU") && err.contains("7.0 days"),
        "{err}"
    );
    assert!(!out.join("scene.toml").exists(), "refused after writing");
    // The flag is there for a run that is meant to be long; a short one runs with it.
    let o = repose(&[
        "run",
        "scenes/verify/hertz-impact.toml",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--no-cost-limit",
    ]);
    assert!(o.status.success(), "{o:?}");
}

#[test]
fn a_sweep_with_a_run_that_would_never_finish_is_refused_before_any_run() {
    // Before issue 13 the sweep ran its first run and then started the endless one.
    let dir = temp_dir("sweep-cost");
    let file = dir.join("dt.toml");
    let scene =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/verify/hertz-impact.toml");
    std::fs::write(
        &file,
        format!(
            r#"scene = "{}"
seeds = [1]
set = ['stages=[{{kind="run",duration_s=1.0}}]']
[[parameters]]
path = "simulation.dt_s"
values = [2e-7, 1e-13]
"#,
            scene.display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let args = [
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    let o = repose(&[&args[..], &["--quiet"]].concat());
    let err = text(&o.stderr);
    assert!(!o.status.success(), "{err}");
    // 1e13 steps of 2 particles at 7e6 particle-steps/s on one thread: 33 days.
    assert!(
        err.contains("run dt_s=0.0000000000001_seed=1: the run could take up to 33.1 days"),
        "{err}"
    );
    assert!(err.contains("--no-cost-limit"), "{err}");
    assert_eq!(
        dir_names(&out.join("runs")),
        Vec::<String>::new(),
        "no run started"
    );
}

#[test]
fn a_checkpoint_renders_only_with_its_own_scene_and_says_what_differs() {
    // Before issue 13 a checkpoint rendered with another scene's file rendered silently.
    let dir = temp_dir("checkpoint-scene");
    let scene = "scenes/verify/hertz-impact.toml";
    let o = repose(&["run", scene, "--out", dir.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{o:?}");
    let cp = dir.join("checkpoint_run.json");
    let png = dir.join("x.png");
    let render = |extra: &[&str]| {
        let base = [
            "render",
            cp.to_str().unwrap(),
            "--out",
            png.to_str().unwrap(),
        ];
        repose(&[&base[..], extra].concat())
    };
    // How it is looked at is not the scene's identity: these render.
    for set in [
        "render.colour_by=speed",
        "measure.pixel_mm=0.2",
        "output.checkpoints=false",
        "name=\"renamed\"",
    ] {
        let o = render(&["--set", set]);
        assert!(o.status.success(), "--set {set}: {o:?}");
    }
    // Another material, or another scene file: refused, naming the fields and the fix.
    let o = render(&["--set", "materials.particle.youngs_modulus_pa=2e8"]);
    let err = text(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("was not made from this scene"), "{err}");
    assert!(
        err.contains("materials.0.youngs_modulus_pa: 100000000.0 against 200000000.0"),
        "{err}"
    );
    assert!(err.contains("--other-scene"), "{err}");
    let o = render(&["--scene", "scenes/verify/wall-impact.toml"]);
    assert!(!o.status.success(), "{o:?}");
    let err = text(&o.stderr);
    assert!(
        err.contains("explicit.0.position: [-0.00201,0.0,0.0] against [0.0,0.0,0.00201]"),
        "{err}"
    );
    // Asked for, it renders and still says what differs.
    let o = render(&["--set", "simulation.dt_s=1e-7", "--other-scene"]);
    assert!(o.status.success(), "{o:?}");
    assert!(text(&o.stderr).contains("dt_s: 2e-7 against 1e-7"), "{o:?}");
    // Checkpoints written before scenes were hashed still load, unchecked, and say so.
    let o = repose(&[
        "render",
        "tests/data/heap/checkpoint.json",
        "--scene",
        "tests/data/heap/scene.toml",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{o:?}");
    assert!(text(&o.stderr).contains("not checked"), "{o:?}");
}

#[test]
fn a_non_finite_state_is_written_so_that_it_reads_and_renders() {
    // Before issue 13 a blown-up state wrote NaN as JSON null, and the checkpoint could no
    // longer be read.
    use repose::output::Checkpoint;
    let dir = temp_dir("non-finite");
    let scene = "scenes/verify/hertz-impact.toml";
    let mut s = common::cpu(scene, &[]);
    s.particles[1].vel.x = f64::NAN;
    s.particles[1].pos.y = f64::NEG_INFINITY;
    let path = dir.join("checkpoint_failed.json");
    Checkpoint::of(&s, "failed")
        .save(&path, &s.params.identity())
        .unwrap();
    let back = Checkpoint::load(&path).unwrap();
    assert_eq!(back.particles.len(), 1);
    assert_eq!(back.particles[0].id, 0);
    assert_eq!(back.non_finite.len(), 1);
    let bad = &back.non_finite[0];
    assert_eq!(
        (bad.id, bad.vel[0].as_str(), bad.pos[1].as_str()),
        (1, "NaN", "-inf")
    );
    assert_eq!(bad.pos[0], s.particles[1].pos.x.to_string());
    assert!(back.check_scene(&s.params).unwrap());
    std::fs::copy(scene, dir.join("scene.toml")).unwrap();
    let png = dir.join("x.png");
    let o = repose(&[
        "render",
        path.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{o:?}");
    assert!(text(&o.stderr).contains("1 particles"), "{o:?}");
    assert!(text(&o.stdout).contains("(1 particles)"), "{o:?}");
}

#[test]
fn starting_speeds_and_temperatures_past_any_heap_are_refused() {
    // Before issue 13 a start at 1e300 m/s ran to "use dt <= 0.000e0 s", a spin of
    // 1e300 rad/s ran to exit 0 with an infinite energy written as null, and 1e308 K ran.
    let scene = "scenes/verify/hertz-impact.toml";
    for (set, want) in [
        (
            "particles.0.velocity_m_s=[1e300, 0.0, 0.0]",
            "particles.0.velocity_m_s: [1e300, 0.0, 0.0] m/s: a speed above 1000 m/s",
        ),
        (
            "particles.1.angular_velocity_rad_s=[0.0, 6e5, 0.0]",
            "a surface speed |omega| d/2 above 1000 m/s (at most 5.000e5 rad/s",
        ),
        (
            "particles.0.temperature_k=1e308",
            "particles.0.temperature_k: 1e308 K: must be in (0, 10000] K",
        ),
    ] {
        let o = repose(&["check", scene, "--set", set]);
        assert!(!o.status.success(), "{set}: {o:?}");
        assert!(text(&o.stderr).contains(want), "{}", text(&o.stderr));
    }
    let o = repose(&[
        "check",
        scene,
        "--set",
        "particles.0.velocity_m_s=[999.0, 0.0, 0.0]",
    ]);
    assert!(o.status.success(), "{o:?}");
}

#[test]
fn a_silhouette_pixel_too_fine_to_measure_is_refused_before_the_run() {
    // Before issue 13 a pixel of 1e-4 mm was accepted, and the run failed at its end, when
    // the measurement could not allocate 4e5 x 4e5 pixels.
    let o = repose(&["check", "--set", "measure.pixel_mm=0.0001"]);
    let err = text(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("measure.pixel_mm: 0.0001 mm puts 4.000e5 pixels across the base"),
        "{err}"
    );
    assert!(err.contains("pixel_mm >= 2.441e-3"), "{err}");
    let o = repose(&["check", "--set", "measure.pixel_mm=0.0025"]);
    assert!(o.status.success(), "{o:?}");
    // Not measured, it is not the measurement's pixel.
    let o = repose(&[
        "check",
        "--set",
        "measure.pixel_mm=0.0001",
        "--set",
        "measure.enabled=false",
    ]);
    assert!(o.status.success(), "{o:?}");
}

#[test]
fn an_infinite_speed_is_a_blow_up_not_a_smaller_time_step() {
    // Before issue 13 a particle that reached an infinite speed was "too fast" for the step,
    // with the advice "use dt <= 0.000e0 s".
    let mut p = common::thrown(1.0, 0.01);
    p.explicit[0].velocity = [0.0, 0.0, f64::NEG_INFINITY];
    let mut s = repose::physics::Solver::new(p).unwrap();
    let e = s.advance(10).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, repose::physics::StepError::BlowUp { .. }),
        "{msg}"
    );
    assert!(
        msg.contains("particle 0 has a non-finite velocity"),
        "{msg}"
    );
    assert!(
        msg.contains("Rayleigh time") && !msg.contains("0.000e0"),
        "{msg}"
    );
}
