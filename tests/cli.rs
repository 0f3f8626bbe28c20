//! End-to-end tests of the `repose` binary: run, check and measure on tiny scenes, the
//! outputs they write (result.json, silhouettes, checkpoints, trace.csv) and how errors and
//! blow-ups are reported.

use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::OnceLock;

use serde_json::Value;

mod common;
use common::files::{repose, show, temp_dir, text};

/// `repose run SCENE --out OUT --quiet --threads 1 EXTRA...`
fn run_quiet(scene: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--threads",
        "1",
    ];
    args.extend_from_slice(extra);
    repose(&args)
}

fn write(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

fn read_json(p: &Path) -> Value {
    let s = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&s).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` should be a number, is {}", v[key]))
}

fn int(v: &Value, key: &str) -> u64 {
    v[key]
        .as_u64()
        .unwrap_or_else(|| panic!("`{key}` should be a count, is {}", v[key]))
}

/// Files in `dir` whose name ends in `.tmp` (the atomic writes' temporaries).
fn tmp_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

/// 60 spheres of 4 mm in a 12 mm-radius cylinder on a 12 mm base: loose fill, settle,
/// release, run off, settle (about 60,000 steps, under 2 s on one core).
const TINY_HEAP: &str = include_str!("data/tiny-heap.toml");

/// A short free fall of a few spheres onto a plane (no base: nothing to measure).
fn drop_scene(extra: &str) -> String {
    format!(
        r#"name = "drop"

[simulation]
dt_rayleigh = 0.2

[materials.particle]
diameter_m = 0.004

[[planes]]
point_m = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]

[[particles]]
position_m = [0.0, 0.0, 0.0025]

[[particles]]
position_m = [0.01, 0.0, 0.003]

[[particles]]
position_m = [0.0, 0.0, 0.0065]

[[stages]]
kind = "run"
duration_s = 0.01
{extra}"#
    )
}

struct HeapRun {
    dir: PathBuf,
    out: Output,
}

/// The tiny heap, run once and shared by the tests that read its outputs.
fn tiny_heap() -> &'static HeapRun {
    static RUN: OnceLock<HeapRun> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = temp_dir("heap");
        let scene = write(&dir, "tiny-heap.toml", TINY_HEAP);
        let out_dir = dir.join("out");
        let out = run_quiet(&scene, &out_dir, &[]);
        HeapRun { dir: out_dir, out }
    })
}

#[test]
fn run_tiny_heap_writes_a_complete_result() {
    let h = tiny_heap();
    assert!(h.out.status.success(), "{}", show(&h.out));
    let stdout = text(&h.out.stdout);
    assert!(stdout.contains("angle of repose"), "{stdout}");
    let stderr = text(&h.out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");

    let r = read_json(&h.dir.join("result.json"));
    // The fields a calibration may aim at are result.json's numbers (null where the run
    // has none, as a mean temperature without heat).
    for key in repose::run::TARGETS {
        assert!(
            r[key].is_number() || r.get(key).is_some_and(|v| v.is_null()),
            "calibration target {key} is no field of result.json"
        );
    }
    for key in [
        "angle_deg",
        "angle_spread_deg",
        "angle_profile_deg",
        "azimuths",
        "pixel_mm",
        "particles_initial",
        "particles_final",
        "particles_removed",
        "steps",
        "dt_s",
        "rayleigh_time_s",
        "sim_time_s",
        "wall_s",
        "particle_steps_per_s",
        "max_overlap_ratio",
        "kinetic_energy_j",
        "backend",
        "scene",
    ] {
        assert!(r.get(key).is_some(), "result.json has no `{key}`");
    }
    let angle = num(&r, "angle_deg");
    assert!(angle > 5.0 && angle < 80.0, "angle {angle}");
    assert!(num(&r, "angle_spread_deg") >= 0.0);
    let profile = num(&r, "angle_profile_deg");
    assert!(
        profile.is_finite() && profile > -90.0 && profile < 90.0,
        "{profile}"
    );
    let az = r["azimuths"].as_array().expect("azimuths is an array");
    assert_eq!(az.len(), 4);
    // The mean of the per-azimuth angles is the reported angle.
    let mean = az.iter().map(|a| num(a, "angle_deg")).sum::<f64>() / 4.0;
    assert!((mean - angle).abs() < 1e-9, "{mean} vs {angle}");
    assert_eq!(num(&r, "pixel_mm"), 0.2);

    let (n0, n1, nr) = (
        int(&r, "particles_initial"),
        int(&r, "particles_final"),
        int(&r, "particles_removed"),
    );
    assert_eq!(n0, 60);
    assert_eq!(n1 + nr, n0, "final {n1} + removed {nr} != initial {n0}");
    assert!(n1 > 0);
    // Issue 11: none came through the base, and the energy never rose (a stable run's rise
    // is Verlet's fluctuation, orders below the 1e-3 that counts as a gain).
    assert_eq!(int(&r, "lost_through_walls"), 0);
    assert_eq!(r["energy_gain"], Value::Bool(false));
    let rise = num(&r, "energy_rise_ratio");
    assert!((0.0..1e-5).contains(&rise), "{rise}");

    let steps = int(&r, "steps");
    assert!(steps > 0);
    let (dt, tr) = (num(&r, "dt_s"), num(&r, "rayleigh_time_s"));
    assert!((dt / tr - 0.2).abs() < 1e-9, "dt {dt}, T_R {tr}");
    assert!(tr > 3.4e-5 && tr < 3.8e-5, "T_R {tr}");
    let t = num(&r, "sim_time_s");
    assert!(
        (t - steps as f64 * dt).abs() < 1e-6 * t.max(1.0),
        "t {t}, {steps} x {dt}"
    );
    // Stages: fill settle 0.05-0.15 s, release, run-off settle at most 0.3 s.
    assert!(t >= 0.1 - 1e-9 && t <= 0.45 + 2.0 * dt, "t {t}");
    assert!(num(&r, "wall_s") > 0.0);
    assert!(num(&r, "particle_steps_per_s") > 0.0);
    let ov = num(&r, "max_overlap_ratio");
    assert!((0.0..0.1).contains(&ov), "max overlap ratio {ov}");
    let ke = num(&r, "kinetic_energy_j");
    assert!(ke.is_finite() && ke >= 0.0, "{ke}");
    assert_eq!(r["backend"], "cpu");
    assert!(r["scene"].is_object());
    assert_eq!(r["scene"]["fill"]["count"], 60);
    let stages = r["stages"].as_array().expect("stages");
    assert_eq!(stages.len(), 3);

    for a in ["000", "045", "090", "135"] {
        let p = h.dir.join(format!("silhouette_az{a}.png"));
        let b = std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(
            b.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{} is not a PNG",
            p.display()
        );
    }
    // The instant `release` stage writes no checkpoint (it would repeat the fill's).
    assert!(!h.dir.join("checkpoint_release.json").exists());
    for s in ["fill", "run_off"] {
        let c = read_json(&h.dir.join(format!("checkpoint_{s}.json")));
        assert_eq!(c["stage"], s);
        assert!(c["particles"].is_array());
    }
    let last = read_json(&h.dir.join("checkpoint_run_off.json"));
    assert_eq!(last["particles"].as_array().unwrap().len() as u64, n1);
    assert!(!h.dir.join("checkpoint_failed.json").exists());
    assert!(
        tmp_files(&h.dir).is_empty(),
        "left over: {:?}",
        tmp_files(&h.dir)
    );
}

/// PNG size and, for an animated PNG, its frame count.
fn png_info(p: &Path) -> (u32, u32, Option<u32>) {
    let f = std::fs::File::open(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let r = png::Decoder::new(std::io::BufReader::new(f))
        .read_info()
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let i = r.info();
    (i.width, i.height, i.animation_control.map(|a| a.num_frames))
}

#[test]
fn run_writes_the_stills_frames_and_animations_the_scene_asks_for() {
    let h = tiny_heap();
    assert!(h.out.status.success(), "{}", show(&h.out));
    let r = read_json(&h.dir.join("result.json"));
    assert_eq!(r["silhouettes_from"], "cpu");
    let renders: Vec<&str> = r["renders"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    for v in ["shaded", "force_chains", "temperature", "base_stress"] {
        let f = format!("{v}.png");
        assert!(renders.contains(&f.as_str()), "{renders:?}");
        assert_eq!(png_info(&h.dir.join(&f)), (200, 150, None), "{f}");
    }
    // The silhouette still is the binary raster at the measurement's pixel (0.2 mm): the
    // 12 mm base radius and a margin of twice the particle radius, 4 mm, each side make 160
    // columns; it is the measured silhouette at azimuth 0, byte for byte.
    let (sw, _, anim) = png_info(&h.dir.join("silhouette.png"));
    assert_eq!((sw, anim), (160, None));
    assert_eq!(
        std::fs::read(h.dir.join("silhouette.png")).unwrap(),
        std::fs::read(h.dir.join("silhouette_az000.png")).unwrap()
    );
    // Frames at 0, every 20,000 steps, and the final state; one APNG per video view with
    // every frame.
    let steps = int(&r, "steps");
    let frames = int(&r, "video_frames") as u32;
    let want = 1 + steps / 20000 + u64::from(!steps.is_multiple_of(20000));
    assert_eq!(frames as u64, want, "{steps} steps");
    for v in ["shaded", "force_chains"] {
        let n = std::fs::read_dir(h.dir.join(v)).unwrap().count() as u32;
        assert_eq!(n, frames, "{v} frames");
        assert_eq!(
            png_info(&h.dir.join(v).join("frame_00000.png")),
            (160, 120, None)
        );
        let f = format!("{v}_animation.png");
        assert!(renders.contains(&f.as_str()), "{renders:?}");
        assert_eq!(png_info(&h.dir.join(&f)), (160, 120, Some(frames)));
    }
    assert!(tmp_files(&h.dir).is_empty());
}

#[test]
fn render_a_checkpoint_of_a_run() {
    let h = tiny_heap();
    assert!(h.out.status.success(), "{}", show(&h.out));
    let cp = h.dir.join("checkpoint_run_off.json");
    let render = |out: &Path| {
        repose(&[
            "render",
            cp.to_str().unwrap(),
            "--view",
            "force_chains",
            "--size",
            "240x180",
            "--azimuth",
            "60",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let out = h.dir.join("again.png");
    let o = render(&out);
    assert!(o.status.success(), "{}", show(&o));
    assert_eq!(png_info(&out), (240, 180, None));
    // The same request twice gives the same bytes.
    let again = h.dir.join("again2.png");
    let o = render(&again);
    assert!(o.status.success(), "{}", show(&o));
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&again).unwrap());

    // Bad requests: the view's name, the size, a checkpoint with no scene beside it.
    let o = repose(&[
        "render",
        cp.to_str().unwrap(),
        "--view",
        "xray",
        "--out",
        "x.png",
    ]);
    assert!(!o.status.success());
    let e = text(&o.stderr);
    assert!(e.contains("xray") && e.contains("force_chains"), "{e}");
    let o = repose(&[
        "render",
        cp.to_str().unwrap(),
        "--size",
        "9x9",
        "--out",
        "x.png",
    ]);
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("[16, 8192]"), "{}", show(&o));
    let lone = temp_dir("lone");
    let moved = lone.join("checkpoint.json");
    std::fs::copy(&cp, &moved).unwrap();
    let o = repose(&["render", moved.to_str().unwrap(), "--out", "x.png"]);
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("--scene"), "{}", show(&o));
    assert!(!Path::new("x.png").exists());
}

#[test]
fn bad_render_settings_name_the_field() {
    let dir = temp_dir("bad-render");
    let scene = write(
        &dir,
        "bad-render.toml",
        &drop_scene("\n[render]\nwidth = 5\n"),
    );
    let o = repose(&["check", scene.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = text(&o.stderr);
    assert!(
        e.contains("render.width") && e.contains("[16, 8192]"),
        "{e}"
    );
    // A silhouette needs a base; the drop scene has a plane only.
    let scene = write(
        &dir,
        "no-base.toml",
        &drop_scene("\n[render]\nstills = [\"silhouette\"]\n"),
    );
    let o = repose(&["check", scene.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("needs a base"), "{}", show(&o));
    let scene = write(
        &dir,
        "bad-view.toml",
        &drop_scene("\n[render]\nstills = [\"xray\"]\n"),
    );
    let o = repose(&["check", scene.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("render"), "{}", show(&o));
}

#[test]
fn measure_a_silhouette_written_by_a_run() {
    let h = tiny_heap();
    assert!(h.out.status.success(), "{}", show(&h.out));
    let r = read_json(&h.dir.join("result.json"));
    let png = h.dir.join("silhouette_az000.png");
    let o = repose(&[
        "measure",
        png.to_str().unwrap(),
        "--pixel-mm",
        "0.2",
        "--base-mm",
        "24",
    ]);
    assert!(o.status.success(), "{}", show(&o));
    let m: Value = serde_json::from_str(&text(&o.stdout))
        .unwrap_or_else(|e| panic!("measure should print JSON: {e}\n{}", show(&o)));
    let a = num(&m, "angle_deg");
    assert!(a > 5.0 && a < 80.0, "{a}");
    // The PNG holds the run's own silhouette: the same equal-area angle.
    let want = num(&r["azimuths"][0], "angle_deg");
    assert!((a - want).abs() < 0.5, "measure {a} vs run {want}");

    // A missing file: exit 1, the path named, no panic.
    let missing = h.dir.join("no-such-silhouette.png");
    let o = repose(&[
        "measure",
        missing.to_str().unwrap(),
        "--pixel-mm",
        "0.2",
        "--base-mm",
        "24",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", show(&o));
    let err = text(&o.stderr);
    assert!(err.contains("Error:"), "{err}");
    assert!(err.contains("no-such-silhouette.png"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn trace_has_the_columns_and_only_the_chosen_particles() {
    let dir = temp_dir("trace");
    let every = 100u64;
    let scene = write(
        &dir,
        "trace.toml",
        &drop_scene(&format!(
            "\n[output]\ntrace_every_steps = {every}\ntrace_particles = [0, 1]\n"
        )),
    );
    let out = dir.join("out");
    let o = run_quiet(&scene, &out, &[]);
    assert!(o.status.success(), "{}", show(&o));
    let csv = std::fs::read_to_string(out.join("trace.csv")).expect("trace.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..3], ["t_s", "kind", "id"]);
    assert_eq!(
        &header[header.len() - 3..],
        ["overlap_m", "normal_force_n", "tangential_force_n"]
    );
    for c in ["x_m", "z_m", "vz_m_s", "fz_n", "temperature_k"] {
        assert!(header.contains(&c), "no column {c}: {header:?}");
    }
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (ck, ci) = (col("kind"), col("id"));
    let mut ids = std::collections::BTreeSet::new();
    let mut times = std::collections::BTreeSet::new();
    let mut rows = 0;
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(
            f.len(),
            header.len(),
            "row with the wrong column count: {l}"
        );
        assert!(f[ck] == "particle" || f[ck] == "contact", "{l}");
        // Contact rows belong to a traced particle too.
        assert!(f[ci] == "0" || f[ci] == "1", "untraced particle in {l}");
        if f[ck] == "particle" {
            ids.insert(f[ci].to_string());
            times.insert(f[0].to_string());
            rows += 1;
        }
    }
    assert_eq!(ids.into_iter().collect::<Vec<_>>(), ["0", "1"]);
    // One record at t = 0 and one every `every` steps.
    let r = read_json(&out.join("result.json"));
    let steps = int(&r, "steps");
    assert_eq!(times.len() as u64, steps / every + 1, "{steps} steps");
    assert_eq!(rows, 2 * times.len());
    assert!(tmp_files(&out).is_empty(), "{:?}", tmp_files(&out));
}

#[test]
fn set_reaches_the_result() {
    let dir = temp_dir("set");
    let scene = write(&dir, "drop.toml", &drop_scene(""));
    let out = dir.join("out");
    let o = repose(&[
        "run",
        scene.to_str().unwrap(),
        "--set",
        "materials.particle.sliding_friction=1.0",
        "--set",
        "stages.0.duration_s=0.002",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--threads",
        "1",
    ]);
    assert!(o.status.success(), "{}", show(&o));
    let r = read_json(&out.join("result.json"));
    assert_eq!(r["scene"]["materials"]["particle"]["sliding_friction"], 1.0);
    assert_eq!(r["scene"]["stages"][0]["duration_s"], 0.002);
    let t = num(&r, "sim_time_s");
    assert!((t - 0.002).abs() < num(&r, "dt_s"), "{t}");
    // No base: no angle, and the summary says so.
    assert!(r["angle_deg"].is_null());
    assert!(text(&o.stdout).contains("not measured"), "{}", show(&o));
    // Nothing was asked to render: no picture, no frame folder.
    assert_eq!(r["renders"].as_array().map(|a| a.len()), Some(0));
    assert_eq!(r["video_frames"], 0);
    assert!(r["silhouettes_from"].is_null());
    let files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        files
            .iter()
            .all(|f| f.ends_with(".json") || f == "scene.toml"),
        "{files:?}"
    );
}

#[test]
fn bad_field_exits_1_with_file_and_field() {
    let dir = temp_dir("bad");
    let scene = write(
        &dir,
        "bad-scene.toml",
        &drop_scene("").replace(
            "diameter_m = 0.004",
            "diameter_m = 0.004\nrestitution = 1.5",
        ),
    );
    let out = dir.join("out");
    let o = repose(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", show(&o));
    let err = text(&o.stderr);
    assert!(err.contains("Error:"), "{err}");
    assert!(err.contains("bad-scene.toml:"), "{err}");
    assert!(err.contains("materials.particle.restitution"), "{err}");
    assert!(err.contains("[0, 1]"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // Nothing was run.
    assert!(!out.join("result.json").exists());

    // Same through `check`, and for a bad --set.
    let o = repose(&["check", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", show(&o));
    let o = repose(&[
        "check",
        "scenes/paper-default.toml",
        "--set",
        "stages.9.x=1",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", show(&o));
    let err = text(&o.stderr);
    assert!(
        err.contains("stages.9.x") && !err.contains("panicked"),
        "{err}"
    );
    // A missing scene file.
    let o = repose(&["check", dir.join("missing.toml").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", show(&o));
    assert!(text(&o.stderr).contains("missing.toml"), "{}", show(&o));
}

#[test]
fn blow_up_names_the_rayleigh_time_and_keeps_a_checkpoint() {
    // Two spheres meeting head-on at 100 m/s with dt = 0.9 T_R (allowed: below T_R): one
    // step moves each 1.6 mm, 0.8 of a radius. The move check stops that before the
    // overlap can jump past half a radius, naming the speed and the step that resolves it.
    let dir = temp_dir("blowup");
    let scene = write(
        &dir,
        "blowup.toml",
        r#"name = "blowup"

[simulation]
gravity_m_s2 = [0.0, 0.0, 0.0]
dt_rayleigh = 0.9

[materials.particle]
diameter_m = 0.004

[[particles]]
position_m = [-0.003, 0.0, 0.0]
velocity_m_s = [50.0, 0.0, 0.0]

[[particles]]
position_m = [0.003, 0.0, 0.0]
velocity_m_s = [-50.0, 0.0, 0.0]

[[stages]]
kind = "run"
duration_s = 0.001
"#,
    );
    let out = dir.join("out");
    let o = run_quiet(&scene, &out, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", show(&o));
    let err = text(&o.stderr);
    assert!(err.contains("Error:") && !err.contains("panicked"), "{err}");
    assert!(
        err.contains("particle") && err.contains("5.000e1 m/s"),
        "{err}"
    );
    assert!(
        err.contains("dt <= 4.000e-6 s"),
        "the fix should be named: {err}"
    );
    let c = read_json(&out.join("checkpoint_failed.json"));
    assert_eq!(c["stage"], "failed");
    assert!(!out.join("result.json").exists());

    // Head-on at 150 m/s each at 1e-6 s: a step moves each 0.075 of a radius (under the
    // move check), and the Hertz overlap of a 300 m/s impact would pass the radius: a
    // blow-up at 59% of a radius, with the time step against the Rayleigh and Hertz times
    // and the fix. (Until issue 13 this case placed the spheres 55% into each other; that
    // scene is now refused before a step, tests/reliability.rs.)
    let out1 = dir.join("out-overlap");
    let o = run_quiet(
        &scene,
        &out1,
        &[
            "--set",
            "simulation.dt_s=1e-6",
            "--set",
            "particles.0.velocity_m_s=[150.0, 0.0, 0.0]",
            "--set",
            "particles.1.velocity_m_s=[-150.0, 0.0, 0.0]",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", show(&o));
    let err = text(&o.stderr);
    assert!(err.contains("Error:"), "{err}");
    assert!(err.contains("blow-up"), "{err}");
    assert!(err.contains("Rayleigh time"), "{err}");
    assert!(
        err.contains("dt_rayleigh"),
        "the fix should be named: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let c = read_json(&out1.join("checkpoint_failed.json"));
    assert_eq!(c["stage"], "failed");
    assert_eq!(c["particles"].as_array().unwrap().len(), 2);
    assert!(!out1.join("result.json").exists());
    assert!(tmp_files(&out1).is_empty(), "{:?}", tmp_files(&out1));

    // The same collision at dt = 0.1 T_R and a sane 1 m/s runs through.
    let out2 = dir.join("out-ok");
    let o = repose(&[
        "run",
        scene.to_str().unwrap(),
        "--set",
        "simulation.dt_rayleigh=0.1",
        "--set",
        "particles.0.velocity_m_s=[1.0, 0.0, 0.0]",
        "--set",
        "particles.1.velocity_m_s=[-1.0, 0.0, 0.0]",
        "--set",
        "stages.0.duration_s=0.004",
        "--out",
        out2.to_str().unwrap(),
        "--quiet",
        "--threads",
        "1",
    ]);
    assert!(o.status.success(), "{}", show(&o));
    assert!(!out2.join("checkpoint_failed.json").exists());
}

#[test]
fn check_paper_default_prints_the_rayleigh_time() {
    let o = repose(&["check", "scenes/paper-default.toml"]);
    assert!(o.status.success(), "{}", show(&o));
    let s = text(&o.stdout);
    assert!(s.contains("Rayleigh time"), "{s}");
    // "Rayleigh time = 3.652e-5 s": the number is about 3.6e-5 (docs/model.md 1.5).
    let after = s
        .split("Rayleigh time = ")
        .nth(1)
        .expect("Rayleigh time = <value>");
    let v: f64 = after
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap_or_else(|e| panic!("{e}: {s}"));
    assert!(v > 3.4e-5 && v < 3.8e-5, "{v}");
    assert!(s.contains("1500 particles"), "{s}");
}

/// Issue 11: a time step above the charted 0.7 T_R runs, with a note that names the bias
/// the tradeoff found and the fix; at 0.7 T_R and below there is no note.
#[test]
fn check_notes_a_time_step_beyond_the_charted_one() {
    let note = |f: &str| {
        let o = repose(&[
            "check",
            "scenes/paper-default.toml",
            "--set",
            &format!("simulation.dt_rayleigh={f}"),
        ]);
        assert!(o.status.success(), "{}", show(&o));
        text(&o.stdout)
    };
    let s = note("0.9");
    assert!(s.contains("note: dt = 0.900 T_R is above 0.7 T_R"), "{s}");
    assert!(s.contains("dt_rayleigh=0.7"), "{s}");
    assert!(!note("0.7").contains("note:"));
}

/// Issue 11: `repose check` prints the margins against every limit of the stability envelope
/// (the study's step is 0.032 of the tangential Verlet limit at the fill's 1.62 m/s fall).
#[test]
fn check_prints_the_margins() {
    let o = repose(&["check", "scenes/paper-heat.toml"]);
    assert!(o.status.success(), "{}", show(&o));
    let s = text(&o.stdout);
    assert!(
        s.contains("time step: 0.032 of the Verlet limit at 1.617 m/s"),
        "{s}"
    );
    assert!(
        s.contains("move per step: 0.008 of the allowed 0.1 radius"),
        "{s}"
    );
    assert!(
        s.contains("heat: the explicit update uses 9.397e-4 of its limit"),
        "{s}"
    );
    assert!(s.contains("pixel: 0.025 of the smallest diameter"), "{s}");
    // Two given spheres at 0.5 m/s each close head-on at 1 m/s.
    let o = repose(&["check", "scenes/verify/hertz-impact.toml"]);
    let s = text(&o.stdout);
    assert!(s.contains("Verlet limit at 1.000 m/s"), "{s}");
}

/// Issue 11: a heat_time_scale past the explicit limit's bound is refused by `check` and
/// `run` before a step, naming the largest stable scale: the study's heat heap with a heat
/// capacity of 0.5 J/(kg K) (2,520 times less) at its scale 1e3 uses 2.37 of the bound, so
/// 1e3 / 2.37 = 422 is the largest.
#[test]
fn heat_scale_past_the_explicit_limit_is_refused() {
    for cmd in ["check", "run"] {
        let dir = temp_dir(&format!("heat-refused-{cmd}"));
        let out = dir.join("out");
        let mut args = vec![
            cmd,
            "scenes/paper-heat.toml",
            "--set",
            "materials.particle.heat_capacity_j_kg_k=0.5",
        ];
        if cmd == "run" {
            args.extend(["--out", out.to_str().unwrap(), "--quiet"]);
        }
        let o = repose(&args);
        assert!(!o.status.success(), "{}", show(&o));
        let e = text(&o.stderr);
        assert!(e.contains("physics.heat_time_scale"), "{e}");
        assert!(e.contains("allowed: heat_time_scale <= 4.223e2"), "{e}");
        assert!(!out.join("result.json").exists());
    }
}
