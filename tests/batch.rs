//! `repose sweep --batch K` (run::batch): the runs of a batch, each heap stepped stage by
//! stage beside the others, give the same bits as the runs alone (checkpoints, silhouettes
//! and every result field but the timings), each result says its share of its batch, runs
//! that cannot share stages go to different batches. The GPU's batch: tests/batch_gpu.rs.

use std::path::{Path, PathBuf};

mod common;
use common::files::{result_json as result, show, sweep_into, temp_dir, text};

/// A sweep of the tiny heap (settle stages: each heap ends them at its own step) over
/// sliding friction and `max_s` (the run-off stage's cap, part of the stage list), seeds
/// 1-3, no pictures.
fn sweep_file(dir: &Path, caps: &[f64]) -> PathBuf {
    let text = format!(
        r#"scene = "{}"
set = ["render.stills=[]", "render.video=[]"]
seeds = [1, 2, 3]
[[parameters]]
path = "materials.particle.sliding_friction"
values = [0.2, 0.5]
[[parameters]]
path = "stages.2.max_time_s"
values = {caps:?}
"#,
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/tiny-heap.toml")
            .display()
    );
    let p = dir.join("batch.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn sweep(file: &Path, out: &Path, extra: &[&str]) {
    let o = common::files::sweep_into(file, out, extra);
    assert!(o.status.success(), "{}", show(&o));
}

#[test]
fn a_batch_gives_the_bits_of_its_runs_alone() {
    let d = temp_dir("batch");
    let file = sweep_file(&d, &[0.3]);
    let (alone, batched) = (d.join("alone"), d.join("batched"));
    sweep(&file, &alone, &["--jobs", "2"]);
    sweep(&file, &batched, &["--batch", "4", "--jobs", "1"]);
    let mut sizes = Vec::new();
    let mut shares = 0.0;
    for entry in std::fs::read_dir(alone.join("runs")).unwrap() {
        let key = entry.unwrap().file_name();
        let (a, b) = (
            alone.join("runs").join(&key),
            batched.join("runs").join(&key),
        );
        for f in [
            "checkpoint_fill.json",
            "checkpoint_run_off.json",
            "silhouette_az000.png",
        ] {
            assert_eq!(
                std::fs::read(a.join(f)).unwrap(),
                std::fs::read(b.join(f)).unwrap(),
                "{key:?} {f}"
            );
        }
        let (mut ra, mut rb) = (result(&a), result(&b));
        let share = rb["batch"].clone();
        sizes.push(share["runs"].as_u64().unwrap());
        shares += share["share"].as_f64().unwrap();
        for r in [&mut ra, &mut rb] {
            let m = r.as_object_mut().unwrap();
            for timing in ["wall_s", "particle_steps_per_s", "threads", "batch"] {
                m.remove(timing);
            }
        }
        assert_eq!(ra, rb, "{key:?}");
        assert!(ra["angle_deg"].as_f64().unwrap() > 20.0);
    }
    // Six runs in batches of four: one of 4, one of 2; each batch's shares sum to 1.
    sizes.sort();
    assert_eq!(sizes, [2, 2, 4, 4, 4, 4]);
    assert!((shares - 2.0).abs() < 1e-9, "shares {shares}");
    // Again: nothing runs.
    let o = sweep_into(&file, &batched, &["--batch", "4"]);
    assert!(
        text(&o.stdout).contains("6 done before, 0 run now"),
        "{}",
        show(&o)
    );
}

#[test]
fn runs_with_other_stages_go_to_other_batches() {
    let d = temp_dir("batch-keys");
    let file = sweep_file(&d, &[0.2, 0.3]);
    let out = d.join("out");
    sweep(&file, &out, &["--batch", "8"]);
    // 12 runs: 6 with each run-off cap; at most 8 a batch, never two caps in one.
    for entry in std::fs::read_dir(out.join("runs")).unwrap() {
        let dir = entry.unwrap().path();
        let r = result(&dir);
        assert_eq!(r["batch"]["runs"], 6, "{}", dir.display());
    }
}
