//! Issue 13's classes of quiet failure, each shown on the binary: a run folder holds one
//! run, never a mix of two.

mod common;
use common::files::{dir_names, repose, temp_dir};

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
