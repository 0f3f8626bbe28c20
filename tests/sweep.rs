//! `repose sweep` and `repose merge`: the expansion of a sweep file, sharding (every run in
//! exactly one shard), merging shards (every run exactly once), and the resume of a killed
//! sweep (nothing redone, nothing lost). The runs are the 60-particle heap of tests/cli.rs,
//! cut to a few thousand steps.

use std::path::{Path, PathBuf};
use std::process::Command;

use repose::sweep::{self, Parameter, Sweep};
use serde_json::Value;

mod common;
use common::files::{files_with_ext, repose, show, temp_dir};

fn sweep(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    common::files::sweep_into(file, out, extra)
}

fn tiny_heap() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny-heap.toml")
}

/// A sweep of sliding friction over `values` and `seeds` on the tiny heap, each run
/// `duration_s` after a short fill.
fn sweep_file(dir: &Path, values: &[f64], seeds: &[u64], duration_s: f64) -> PathBuf {
    let text = format!(
        r#"name = "friction"
scene = "{}"
set = [
  'stages=[{{kind="settle",name="fill",min_time_s=0.005,max_time_s=0.01}},{{kind="release"}},{{kind="run",name="spread",duration_s={duration_s}}}]',
  "render.stills=[]",
  "render.video=[]",
]
seeds = {seeds:?}

[[parameters]]
path = "materials.particle.sliding_friction"
also = ["materials.wall.sliding_friction"]
values = {values:?}
label = "sliding friction"
"#,
        tiny_heap().display()
    );
    let p = dir.join("friction.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn param(path: &str, values: &[f64]) -> Parameter {
    Parameter {
        path: path.into(),
        also: vec![],
        values: values.to_vec(),
        with: vec![],
        label: None,
        display_factor: 1.0,
    }
}

fn two_d() -> Sweep {
    Sweep {
        name: Some("surface".into()),
        scene: tiny_heap(),
        set: vec!["render.video=[]".into()],
        seeds: vec![4, 5],
        parameters: vec![
            Parameter {
                also: vec!["materials.wall.sliding_friction".into()],
                ..param("materials.particle.sliding_friction", &[0.2, 0.5])
            },
            param("materials.particle.rolling_friction", &[0.0, 1.5, 10.0]),
        ],
        study: Default::default(),
    }
}

#[test]
fn expansion_orders_runs_and_names_them() {
    let s = two_d();
    let runs = s.expand();
    assert_eq!(runs.len(), 2 * 3 * 2);
    for (i, r) in runs.iter().enumerate() {
        assert_eq!(r.index, i);
    }
    // First parameter outermost, seeds innermost.
    let order: Vec<(f64, f64, u64)> = runs
        .iter()
        .map(|r| (r.values[0], r.values[1], r.seed))
        .collect();
    assert_eq!(order[0], (0.2, 0.0, 4));
    assert_eq!(order[1], (0.2, 0.0, 5));
    assert_eq!(order[2], (0.2, 1.5, 4));
    assert_eq!(order[11], (0.5, 10.0, 5));
    assert_eq!(
        runs[3].key,
        "sliding_friction=0.2_rolling_friction=1.5_seed=5"
    );
    assert_eq!(
        runs[3].sets,
        vec![
            "render.video=[]",
            "materials.particle.sliding_friction=0.2",
            "materials.wall.sliding_friction=0.2",
            "materials.particle.rolling_friction=1.5",
            "simulation.seed=5",
        ]
    );
    let mut keys: Vec<&str> = runs.iter().map(|r| r.key.as_str()).collect();
    keys.sort();
    keys.dedup();
    assert_eq!(keys.len(), runs.len(), "keys are unique");
    // Every run's overrides make a valid scene with the swept values in it.
    let (_, p) = repose::scene::load(&s.scene, &runs[11].sets).unwrap();
    assert_eq!(p.seed, 5);
    assert_eq!(
        p.materials[p.fill.as_ref().unwrap().material].sliding_friction,
        0.5
    );

    // The same last segment in two paths: the keys use the whole paths.
    let clash = Sweep {
        parameters: vec![
            param("materials.particle.sliding_friction", &[0.2]),
            param("materials.wall.sliding_friction", &[0.4]),
        ],
        ..two_d()
    };
    assert_eq!(
        clash.expand()[0].key,
        "materials-particle-sliding_friction=0.2_materials-wall-sliding_friction=0.4_seed=4"
    );
    // A tied field takes the value at the same position; the keys do not change.
    let tied = Sweep {
        parameters: vec![Parameter {
            with: vec![sweep::Tied {
                path: "fill.count".into(),
                values: vec![100.0, 225.0],
            }],
            ..param("base.radius_m", &[0.02, 0.03])
        }],
        ..two_d()
    };
    let runs = tied.expand();
    assert_eq!(runs.len(), 4);
    assert_eq!(runs[2].key, "radius_m=0.03_seed=4");
    assert_eq!(
        runs[2].sets[1..],
        ["base.radius_m=0.03", "fill.count=225", "simulation.seed=4"]
    );
    assert_eq!(sweep::toml_number(5e-3), "0.005");
    assert_eq!(sweep::toml_number(1e9), "1000000000");
}

#[test]
fn bad_sweeps_name_the_field() {
    let three = Sweep {
        parameters: vec![param("a", &[1.0]), param("b", &[1.0]), param("c", &[1.0])],
        ..two_d()
    };
    assert_eq!(three.check().unwrap_err().0, "parameters");
    let repeat = Sweep {
        parameters: vec![param("a", &[1.0, 2.0, 1.0])],
        ..two_d()
    };
    assert_eq!(repeat.check().unwrap_err().0, "parameters.0.values");
    let none = Sweep {
        seeds: vec![],
        ..two_d()
    };
    assert_eq!(none.check().unwrap_err().0, "seeds");
    let short = Sweep {
        parameters: vec![Parameter {
            with: vec![sweep::Tied {
                path: "fill.count".into(),
                values: vec![100.0],
            }],
            ..param("base.radius_m", &[0.02, 0.03])
        }],
        ..two_d()
    };
    let e = short.check().unwrap_err();
    assert_eq!(e.0, "parameters.0.with.0.values");
    assert!(
        e.1.contains("1 values given") && e.1.contains("2 values"),
        "{}",
        e.1
    );
    for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
        assert!(sweep::parse_shard(bad).is_err(), "{bad}");
    }
    assert_eq!(sweep::parse_shard("2/8").unwrap(), (2, 8));
    // A value the scene rejects stops the sweep before any run, naming the run and field.
    let dir = temp_dir("bad");
    let f = sweep_file(&dir, &[0.3, -1.0], &[1], 0.001);
    let o = sweep(&f, &dir.join("out"), &[]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("sliding_friction=-1") && e.contains("sliding_friction"),
        "{e}"
    );
    assert!(!dir
        .join("out/runs/sliding_friction=0.3_seed=1/result.json")
        .exists());
}

#[test]
fn shards_partition_the_runs() {
    let runs = two_d().expand();
    for n in 1..=5 {
        let mut seen = vec![0; runs.len()];
        for k in 1..=n {
            for r in sweep::shard(&runs, Some((k, n))) {
                seen[r.index] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1), "N = {n}: {seen:?}");
    }
    assert_eq!(sweep::shard(&runs, None).len(), runs.len());
}

fn results(dir: &Path) -> Vec<Value> {
    serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap()
}

#[test]
fn sharded_runs_merge_to_the_whole_sweep() {
    let dir = temp_dir("shards");
    let f = sweep_file(&dir, &[0.3, 0.9], &[1, 2], 0.002);
    let (a, b, whole, merged) = (
        dir.join("a"),
        dir.join("b"),
        dir.join("whole"),
        dir.join("merged"),
    );
    for (shard, out) in [("1/2", &a), ("2/2", &b)] {
        let o = sweep(&f, out, &["--shard", shard]);
        assert!(o.status.success(), "{}", show(&o));
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            stdout.contains("4 in the sweep, 2 in this shard"),
            "{stdout}"
        );
    }
    // Each shard's results list all four runs, two of them missing.
    let ra = results(&a);
    assert_eq!(ra.len(), 4);
    assert_eq!(ra.iter().filter(|r| r["status"] == "done").count(), 2);
    let o = repose(&[
        "merge",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", show(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("4 of 4 runs done, 0 failed, 0 missing"),
        "{}",
        show(&o)
    );
    let rm = results(&merged);
    assert_eq!(rm.len(), 4);
    assert!(rm.iter().all(|r| r["status"] == "done"));
    // The CSV has a header and one line per run, with the swept value and seed.
    let csv = std::fs::read_to_string(merged.join("results.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5);
    assert!(
        lines[0].starts_with("run,index,seed,materials.particle.sliding_friction,status,"),
        "{}",
        lines[0]
    );
    assert!(lines[0].contains("angle_deg"));
    // The same sweep unsharded gives the same angles (a run's bits do not depend on where
    // or beside what it ran).
    let o = sweep(&f, &whole, &["--jobs", "2"]);
    assert!(o.status.success(), "{}", show(&o));
    let rw = results(&whole);
    for (x, y) in rm.iter().zip(&rw) {
        assert_eq!(x["run"], y["run"]);
        assert_eq!(x["angle_deg"], y["angle_deg"], "{}", x["run"]);
        assert_eq!(x["particles_final"], y["particles_final"]);
    }
    // Merging a shard with itself changes nothing; a conflicting copy of a run is refused.
    let o = repose(&[
        "merge",
        a.to_str().unwrap(),
        a.to_str().unwrap(),
        "--out",
        dir.join("self").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", show(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("2 of 4 runs done, 0 failed, 2 missing"),
        "{}",
        show(&o)
    );
    let key = rw[0]["run"].as_str().unwrap();
    let tampered = dir.join("tampered");
    std::fs::create_dir_all(tampered.join("runs").join(key)).unwrap();
    std::fs::copy(whole.join("sweep.json"), tampered.join("sweep.json")).unwrap();
    std::fs::write(
        tampered.join("runs").join(key).join("result.json"),
        "{\"angle_deg\": 1.0}",
    )
    .unwrap();
    let o = repose(&[
        "merge",
        whole.to_str().unwrap(),
        tampered.to_str().unwrap(),
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("different results"),
        "{}",
        show(&o)
    );
    // A sweep with other settings for the same runs is refused in the same folder; adding a
    // value runs only the new runs.
    let text = std::fs::read_to_string(&f)
        .unwrap()
        .replace("duration_s=0.002", "duration_s=0.003");
    let g = dir.join("other.toml");
    std::fs::write(&g, text).unwrap();
    let o = sweep(&g, &whole, &[]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("another sweep"),
        "{}",
        show(&o)
    );
    let wider = sweep_file(&dir, &[0.3, 0.6, 0.9], &[1, 2], 0.002);
    let o = sweep(&wider, &whole, &[]);
    assert!(o.status.success(), "{}", show(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("6 in the sweep, 6 in this shard: 4 done before, 2 run now"),
        "{stdout}"
    );
    assert_eq!(results(&whole).len(), 6);
    // Issue 25: a sweep of fewer values into the folder dropped the others from its
    // listing; now they stay listed, and nothing runs.
    let fewer = sweep_file(&dir, &[0.3], &[1, 2], 0.002);
    let o = sweep(&fewer, &whole, &[]);
    assert!(o.status.success(), "{}", show(&o));
    assert_eq!(results(&whole).len(), 6);
    let csv = std::fs::read_to_string(whole.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6, "{csv}");
    // ... and another sweep (another field, or another name) into it was accepted and
    // listed its own runs beside the folder's: refused before any run.
    let text = std::fs::read_to_string(&fewer).unwrap();
    for (what, other) in [
        (
            "swept fields",
            text.replace(
                "materials.particle.sliding_friction",
                "materials.particle.rolling_friction",
            ),
        ),
        (
            "name",
            text.replace("name = \"friction\"", "name = \"other\""),
        ),
    ] {
        let g = dir.join("different.toml");
        std::fs::write(&g, other).unwrap();
        let o = sweep(&g, &whole, &[]);
        assert_eq!(o.status.code(), Some(1), "{what}: {}", show(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("holds another sweep") && err.contains(what),
            "{what}: {}",
            show(&o)
        );
        assert_eq!(results(&whole).len(), 6, "{what}");
    }
}

#[test]
fn a_killed_sweep_resumes_without_redoing_runs() {
    let dir = temp_dir("resume");
    // Runs of ~0.5 s each, one at a time, so the kill lands between results.
    let f = sweep_file(&dir, &[0.3, 0.5, 0.7, 0.9], &[1], 0.5);
    let out = dir.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_repose"))
        .args([
            "sweep",
            f.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--jobs",
            "1",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .spawn()
        .unwrap();
    let first = out.join("runs/sliding_friction=0.3_seed=1/result.json");
    let t0 = std::time::Instant::now();
    while !first.exists() {
        assert!(t0.elapsed().as_secs() < 120, "no run finished in 2 minutes");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before the kill"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done_before: Vec<(PathBuf, Vec<u8>, std::time::SystemTime)> =
        std::fs::read_dir(out.join("runs"))
            .unwrap()
            .map(|e| e.unwrap().path().join("result.json"))
            .filter(|p| p.exists())
            .map(|p| {
                let m = std::fs::metadata(&p).unwrap().modified().unwrap();
                (p.clone(), std::fs::read(&p).unwrap(), m)
            })
            .collect();
    assert!(
        !done_before.is_empty() && done_before.len() < 4,
        "{} done at the kill",
        done_before.len()
    );
    let o = sweep(&f, &out, &[]);
    assert!(o.status.success(), "{}", show(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let want = format!(
        "{} done before, {} run now",
        done_before.len(),
        4 - done_before.len()
    );
    assert!(stdout.contains(&want), "{stdout}");
    for (p, bytes, m) in &done_before {
        assert_eq!(
            &std::fs::read(p).unwrap(),
            bytes,
            "{} rewritten",
            p.display()
        );
        assert_eq!(&std::fs::metadata(p).unwrap().modified().unwrap(), m);
    }
    let r = results(&out);
    assert_eq!(r.len(), 4);
    assert!(r.iter().all(|x| x["status"] == "done"), "{r:?}");
    // No temporary file was left behind by the kill.
    for e in walk(&out) {
        assert!(!e.to_string_lossy().ends_with(".tmp"), "{}", e.display());
    }
}

fn walk(d: &Path) -> Vec<PathBuf> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(d).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(walk(&p));
        } else {
            v.push(p);
        }
    }
    v
}

/// Every shipped sweep loads, has at least 3 seeds, and every run it makes is a valid scene
/// whose swept fields hold the run's values.
#[test]
fn shipped_sweeps_make_valid_scenes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/sweeps");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let f = e.unwrap().path();
        if f.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let s = Sweep::load(&f).unwrap_or_else(|e| panic!("{e:#}"));
        assert!(s.seeds.len() >= 3, "{}", f.display());
        for r in s.expand() {
            let (sc, _) = repose::scene::load(&s.scene, &r.sets)
                .unwrap_or_else(|e| panic!("{}: {}: {e}", f.display(), r.key));
            let v = toml::Value::try_from(&sc).unwrap();
            let field = |path: &str| {
                path.split('.')
                    .try_fold(&v, |t, k| t.get(k))
                    .and_then(|t| t.as_float().or(t.as_integer().map(|i| i as f64)))
            };
            for (p, x) in s.parameters.iter().zip(&r.values) {
                for path in std::iter::once(&p.path).chain(&p.also) {
                    assert_eq!(field(path), Some(*x), "{}: {} {path}", f.display(), r.key);
                }
                // Tied fields hold the value at the same position.
                let k = p.values.iter().position(|y| y == x).unwrap();
                for t in &p.with {
                    assert_eq!(
                        field(&t.path),
                        Some(t.values[k]),
                        "{}: {}",
                        f.display(),
                        r.key
                    );
                }
            }
            assert!(sc.render.stills.is_empty() && sc.render.video.is_empty());
        }
        n += 1;
    }
    assert!(n >= 7, "{n} sweeps shipped");
}

/// Two processes never run one run: a run whose lock a live process of this machine holds is
/// left to it and named in the summary; a lock left by a dead process is taken over.
#[test]
fn a_run_locked_by_a_live_process_is_left_to_it() {
    let dir = temp_dir("lock");
    let f = sweep_file(&dir, &[0.3, 0.5], &[1], 0.002);
    let out = dir.join("out");
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .unwrap()
        .trim()
        .to_string();
    let live = out.join("runs/sliding_friction=0.3_seed=1");
    let dead = out.join("runs/sliding_friction=0.5_seed=1");
    for (d, pid) in [(&live, std::process::id()), (&dead, u32::MAX)] {
        std::fs::create_dir_all(d).unwrap();
        std::fs::write(d.join("running.lock"), format!("{host} pid {pid}\n")).unwrap();
    }
    let o = sweep(&f, &out, &[]);
    assert!(o.status.success(), "{}", show(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("1 runs held by another live process: sliding_friction=0.3_seed=1"),
        "{stdout}"
    );
    // Issue 13: the summary counted the held run as run by this process ("2 run now").
    assert!(
        stdout.contains("0 done before, 1 run now, 0 failed"),
        "{stdout}"
    );
    assert!(!live.join("result.json").exists(), "the held run was run");
    assert!(
        live.join("running.lock").exists(),
        "the live holder's lock was touched"
    );
    assert!(
        dead.join("result.json").exists(),
        "the stale lock was not taken over"
    );
    assert!(
        !dead.join("running.lock").exists(),
        "the lock outlived its run"
    );
}

/// A sweep that cannot write (here a file-size limit, which write(2) reports as it reports a
/// full disk) stops with the cause and the file it was writing, leaves no temporary file
/// and marks no run failed; resumed with room, it runs them. Before issue 13 each run was
/// marked failed with "cannot write .../.checkpoint_fill.json.tmp", and the sweep went on.
#[test]
fn a_sweep_that_cannot_write_stops_with_the_cause_and_leaves_no_temporary() {
    let dir = temp_dir("sweep-full");
    let file = sweep_file(&dir, &[0.3, 0.5], &[1], 0.005);
    let out = dir.join("out");
    // SIGXFSZ ignored, a write past the limit fails with EFBIG instead of killing.
    let o = Command::new("bash")
        .arg("-c")
        .arg(r#"trap '' XFSZ; ulimit -f 24; exec "$0" sweep "$1" --out "$2" --quiet"#)
        .arg(env!("CARGO_BIN_EXE_repose"))
        .arg(&file)
        .arg(&out)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{}", show(&o));
    assert!(err.contains("its outputs could not be written"), "{err}");
    assert!(
        err.contains("checkpoint_fill.json (writing): File too large"),
        "{err}"
    );
    assert!(!err.contains(".tmp"), "{err}");
    assert!(!err.contains("runs failed"), "{err}");
    assert_eq!(files_with_ext(&out, "tmp"), Vec::<PathBuf>::new());
    assert_eq!(
        files_with_ext(&out, "txt"),
        Vec::<PathBuf>::new(),
        "no failed.txt"
    );
    let o = sweep(&file, &out, &[]);
    assert!(o.status.success(), "{}", show(&o));
    for r in ["sliding_friction=0.3_seed=1", "sliding_friction=0.5_seed=1"] {
        assert!(out.join("runs").join(r).join("result.json").exists(), "{r}");
    }
}
