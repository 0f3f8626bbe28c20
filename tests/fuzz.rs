//! Issue 13's fuzz harness (proptest): mutated scene files (their TOML trees and their raw
//! bytes), `--set` overrides, PNGs and checkpoints go through the readers and the
//! validator. No input may panic; every scene the validator accepts goes through `repose
//! check`'s whole path (`run::check`, the scene's identity), and each that check lets run
//! builds a solver and takes steps; an error names its field.
//!
//! The suite runs a fixed number of seeded cases (the same each time, a few seconds). A
//! longer run, the time split over the targets, prints each target's count:
//! `REPOSE_FUZZ_SECONDS=600 cargo test --release --test fuzz -- --nocapture --test-threads 1`
//! (docs/reliability.md gives its figure).

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use repose::output::vtk::VtkSeries;
use repose::output::Checkpoint;
use repose::physics::Solver;
use repose::scene::{self, SimParams};

mod common;
use common::files::temp_dir;
use common::fuzzing::{fuzz, Seen};

/// The largest accepted scene that is built and stepped (larger ones are only checked).
const STEPPED_PARTICLES: usize = 3000;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

// ---- values

/// Factors that move a number across a validator's range (or past it).
fn factor() -> impl Strategy<Value = f64> {
    prop::sample::select(vec![
        0.0, -1.0, 0.5, 0.9, 1.1, 2.0, 10.0, 100.0, 1e3, 1e-3, 1e6, 1e-6, 1e12,
    ])
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![
            0.0,
            -0.0,
            -1.0,
            1.0,
            0.5,
            2.0,
            3.0,
            100.0,
            1e4,
            1e-300,
            1e-12,
            2e-7,
            1e-6,
            0.004,
            0.02,
            1e6,
            1e12,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ]),
        any::<f64>(),
        -10.0..10.0f64,
    ]
}

fn toml_value() -> impl Strategy<Value = toml::Value> {
    let words = vec![
        "",
        "x",
        "hertz",
        "geometric",
        "loose",
        "dense",
        "settle",
        "run",
        "release",
        "shaded",
        "silhouette",
        "force_chains",
        "particle",
        "wall",
        "log",
        "speed",
        "fill",
        "run_off",
    ];
    let leaf = prop_oneof![
        4 => number().prop_map(toml::Value::Float),
        2 => prop::sample::select(vec![0i64, 1, -1, 2, 3, 4, 360, 361, 1 << 40, i64::MAX, i64::MIN])
            .prop_map(toml::Value::Integer),
        1 => any::<bool>().prop_map(toml::Value::Boolean),
        2 => prop::sample::select(words).prop_map(|s| toml::Value::String(s.into())),
    ];
    leaf.prop_recursive(2, 12, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(toml::Value::Array),
            prop::collection::vec(
                (
                    prop::sample::select(vec!["kind", "name", "duration_s", "max_time_s", "x"]),
                    inner
                ),
                0..3
            )
            .prop_map(|kv| toml::Value::Table(
                kv.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
            )),
        ]
    })
}

// ---- scene trees

/// One step of a path into a TOML tree.
#[derive(Clone, Debug)]
enum Key {
    Field(String),
    Index(usize),
}

/// Every path into `v` (tables and arrays too, not only leaves).
fn paths(v: &toml::Value, prefix: &mut Vec<Key>, out: &mut Vec<Vec<Key>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                prefix.push(Key::Field(k.clone()));
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(Key::Index(i));
                out.push(prefix.clone());
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(v: &'a mut toml::Value, path: &[Key]) -> Option<&'a mut toml::Value> {
    path.iter().try_fold(v, |v, k| match (k, v) {
        (Key::Field(f), toml::Value::Table(t)) => t.get_mut(f),
        (Key::Index(i), toml::Value::Array(a)) => a.get_mut(*i),
        _ => None,
    })
}

/// A change to a scene tree: the path is picked by index (modulo the paths there are).
#[derive(Clone, Debug)]
enum Edit {
    /// A number times a factor (keeps its type, so the validator's ranges are reached).
    Scale(usize, f64),
    Set(usize, toml::Value),
    Remove(usize),
    /// A new key in the table that holds the path (or the root).
    Add(usize, String, toml::Value),
}

fn edit() -> impl Strategy<Value = Edit> {
    let names = prop::sample::select(vec![
        "count",
        "radius_m",
        "height_m",
        "kind",
        "seed",
        "dt_s",
        "temperature_k",
        "material",
        "enabled",
        "stills",
        "typo_field",
    ]);
    prop_oneof![
        8 => (any::<usize>(), factor()).prop_map(|(i, f)| Edit::Scale(i, f)),
        4 => (any::<usize>(), toml_value()).prop_map(|(i, v)| Edit::Set(i, v)),
        2 => any::<usize>().prop_map(Edit::Remove),
        1 => (any::<usize>(), names, toml_value()).prop_map(|(i, k, v)| Edit::Add(i, k.into(), v)),
    ]
}

fn apply(tree: &mut toml::Value, e: &Edit) {
    let mut all = Vec::new();
    paths(tree, &mut Vec::new(), &mut all);
    if all.is_empty() {
        return;
    }
    let pick = |i: usize| all[i % all.len()].clone();
    match e {
        Edit::Scale(i, f) => {
            // The i-th number, whatever else is there.
            let numbers: Vec<&Vec<Key>> = all
                .iter()
                .filter(|p| {
                    let mut t = tree.clone();
                    matches!(
                        at(&mut t, p),
                        Some(toml::Value::Float(_) | toml::Value::Integer(_))
                    )
                })
                .collect();
            if numbers.is_empty() {
                return;
            }
            let p = numbers[*i % numbers.len()].clone();
            match at(tree, &p) {
                Some(toml::Value::Float(x)) => *x *= f,
                Some(v @ toml::Value::Integer(_)) => {
                    let x = v.as_integer().unwrap() as f64 * f;
                    *v = toml::Value::Integer(x as i64);
                }
                _ => {}
            }
        }
        Edit::Set(i, v) => {
            if let Some(x) = at(tree, &pick(*i)) {
                *x = v.clone();
            }
        }
        Edit::Remove(i) => {
            let p = pick(*i);
            let (last, parent) = p.split_last().unwrap();
            match (at(tree, parent), last) {
                (Some(toml::Value::Table(t)), Key::Field(f)) => {
                    t.remove(f);
                }
                (Some(toml::Value::Array(a)), Key::Index(k)) => {
                    a.remove(*k);
                }
                _ => {}
            }
        }
        Edit::Add(i, k, v) => {
            let p = pick(*i);
            if let Some(toml::Value::Table(t)) = at(tree, &p[..p.len() - 1]) {
                t.insert(k.clone(), v.clone());
            }
        }
    }
}

/// The scenes the mutations start from: the shipped ones and the tests' tiny heap.
fn seed_scenes() -> Vec<(String, String)> {
    let mut files: Vec<PathBuf> = ["scenes", "scenes/verify", "scenes/seeds", "tests/data"]
        .iter()
        .flat_map(|d| std::fs::read_dir(root().join(d)).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect()
}

// ---- the properties

/// A scene the validator accepted: `repose check`'s path must not panic, and one that check
/// lets run (and is small) builds a solver and steps without a panic.
fn accepted(p: &SimParams) -> Result<Seen, TestCaseError> {
    // The property is that these do not panic (their values are checked elsewhere).
    let c = repose::run::check(p, 1);
    let _ = p.identity();
    if c.refusal.is_none() && c.cost.refusal().is_none() && c.cost.particles <= STEPPED_PARTICLES {
        if let Ok(mut s) = Solver::new(p.clone()) {
            let _ = s.advance(3);
            return Ok(Seen::Stepped);
        }
    }
    Ok(Seen::Read)
}

/// A scene's text: an error names a field and says something; an accepted scene passes
/// [`accepted`].
fn scene_text(text: &str) -> Result<Seen, TestCaseError> {
    match scene::load_str(text, "fuzz.toml", &[]) {
        Err(e) => {
            prop_assert!(!e.field.is_empty() && !e.message.is_empty(), "{e}");
            Ok(Seen::Refused)
        }
        Ok((_, p)) => accepted(&p),
    }
}

#[test]
fn fuzz_scene_trees() {
    let seeds = seed_scenes();
    let trees: Vec<toml::Value> = seeds
        .iter()
        .map(|(_, t)| toml::from_str(t).unwrap())
        .collect();
    let strategy = (0..trees.len(), prop::collection::vec(edit(), 1..3));
    fuzz("scene trees", 0.3, strategy, |(k, edits)| {
        let mut tree = trees[k].clone();
        for e in &edits {
            apply(&mut tree, e);
        }
        let Ok(text) = toml::to_string(&tree) else {
            return Ok(Seen::Refused);
        };
        scene_text(&text)
    });
}

#[test]
fn fuzz_scene_bytes() {
    let seeds = seed_scenes();
    let strategy = (
        0..seeds.len(),
        prop::collection::vec(
            (
                any::<usize>(),
                any::<u8>(),
                prop::sample::select(vec![0u8, 0, 0, 1, 1, 2]),
            ),
            1..3,
        ),
    );
    fuzz("scene bytes", 0.15, strategy, |(k, changes)| {
        let mut bytes = seeds[k].1.clone().into_bytes();
        for (i, b, how) in changes {
            let i = i % (bytes.len() + 1);
            match how {
                0 if i < bytes.len() => bytes[i] = b,
                1 => bytes.insert(i, b),
                _ => bytes.truncate(i),
            }
        }
        match String::from_utf8(bytes) {
            Ok(text) => scene_text(&text),
            Err(_) => Ok(Seen::Refused),
        }
    });
}

#[test]
fn fuzz_set_overrides() {
    let seeds = seed_scenes();
    // Each scene's own leaves (a table or list replaced by a number is only a type error).
    let known: Vec<Vec<String>> = seeds
        .iter()
        .map(|(_, text)| {
            let tree: toml::Value = toml::from_str(text).unwrap();
            let mut all = Vec::new();
            paths(&tree, &mut Vec::new(), &mut all);
            all.into_iter()
                .filter(|p| {
                    let mut t = tree.clone();
                    !matches!(
                        at(&mut t, p),
                        Some(toml::Value::Table(_) | toml::Value::Array(_))
                    )
                })
                .map(|p| {
                    let dotted: Vec<String> = p
                        .iter()
                        .map(|k| match k {
                            Key::Field(f) => f.clone(),
                            Key::Index(i) => i.to_string(),
                        })
                        .collect();
                    dotted.join(".")
                })
                .collect()
        })
        .collect();
    let garbage = [
        "",
        "fill.-5",
        "a..b",
        ".",
        "stages.99.kind",
        "materials",
        "render.stills.7",
        "x=y",
        "simulation.gravity_m_s2.1",
        "particles.0.velocity_m_s.2",
        "fill.count",
        "cylinder.lift_speed_m_s",
        "physics.heat",
    ];
    let raw = prop::sample::select(vec![
        "", "[", "'", "\"x", "1e", "nan", "inf", "-inf", "{a=1}", "[1,", "true", "=", "[[]]",
        "0x10",
    ])
    .prop_map(String::from);
    let value = prop_oneof![
        6 => number().prop_map(|x| toml::Value::Float(x).to_string()),
        3 => toml_value().prop_map(|v| v.to_string()),
        1 => raw,
    ];
    let set = (any::<usize>(), prop::bool::weighted(0.15), value);
    let strategy = (0..seeds.len(), prop::collection::vec(set, 1..3));
    fuzz("--set", 0.2, strategy, |(k, picks)| {
        let sets: Vec<String> = picks
            .into_iter()
            .map(|(i, odd, v)| {
                let path = if odd || known[k].is_empty() {
                    garbage[i % garbage.len()]
                } else {
                    &known[k][i % known[k].len()]
                };
                format!("{path}={v}")
            })
            .collect();
        match scene::load_str(&seeds[k].1, "fuzz.toml", &sets) {
            Err(e) => {
                // Never the bare "(scene)" of a type error: the field, the value and the type.
                prop_assert!(e.field != "(scene)" && !e.field.is_empty(), "{sets:?}: {e}");
                Ok(Seen::Refused)
            }
            Ok((_, p)) => accepted(&p),
        }
    });
}

#[test]
fn fuzz_png_reader() {
    let dir = temp_dir("fuzz-png");
    let grey = repose::image::png_io::encode_grey(24, 16, &[200u8; 24 * 16]).unwrap();
    let rgba =
        repose::image::encode_png(&repose::image::Rgba::new(20, 12, [90, 40, 200, 255])).unwrap();
    // A JPEG too: `repose measure` reads photographs through the `image` crate.
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 80)
        .encode_image(&image::GrayImage::from_fn(32, 24, |x, y| {
            image::Luma([if y > 12 && x > 8 && x < 24 { 60 } else { 200 }])
        }))
        .unwrap();
    let seeds = [grey, rgba, jpeg];
    let big = prop::sample::select(vec![0u32, 1, 16, 8193, 1 << 13, 1 << 16, 1 << 31, u32::MAX]);
    let strategy = (
        0..seeds.len(),
        prop::option::of((big.clone(), big)),
        prop::collection::vec((any::<usize>(), any::<u8>(), 0..3u8), 0..6),
    );
    let n = std::sync::atomic::AtomicUsize::new(0);
    fuzz("png", 0.15, strategy, |(k, size, changes)| {
        let mut bytes = seeds[k].clone();
        if let Some((w, h)) = size {
            bytes = common::pixels::png_with_size(&bytes, w, h);
        }
        for (i, b, how) in changes {
            let i = i % (bytes.len() + 1);
            match how {
                0 if i < bytes.len() => bytes[i] = b,
                1 => bytes.insert(i, b),
                _ => bytes.truncate(i.max(8)),
            }
        }
        let path = dir.join(format!(
            "{}.png",
            n.fetch_add(1, std::sync::atomic::Ordering::Relaxed) % 4
        ));
        std::fs::write(&path, &bytes).unwrap();
        let read = repose::image::read_png(&path);
        if let Ok(img) = &read {
            prop_assert!(
                img.width as u64 * img.height as u64 <= repose::image::png_io::MAX_DECODE_PIXELS
            );
        }
        let opts = repose::measure::PngOptions {
            pixel_m: Some(1e-4),
            base_diameter_m: 1e-3,
            invert: false,
            threshold: Some(128),
            base_row: None,
            centre_col: None,
            ..Default::default()
        };
        let measured = repose::measure::measure_png(&path, &opts);
        // And segmented, as a photograph is (no threshold, no pixel: the foot is the base).
        let segmented = repose::measure::measure_png(
            &path,
            &repose::measure::PngOptions {
                pixel_m: None,
                threshold: None,
                ..opts
            },
        );
        Ok(if read.is_ok() || measured.is_ok() || segmented.is_ok() {
            Seen::Read
        } else {
            Seen::Refused
        })
    });
}

/// A change to a checkpoint's JSON tree.
#[derive(Clone, Debug)]
enum JsonEdit {
    Scale(usize, f64),
    Set(usize, serde_json::Value),
    Remove(usize),
}

fn json_value() -> impl Strategy<Value = serde_json::Value> {
    prop_oneof![
        number().prop_map(|x| serde_json::json!(x)),
        prop::sample::select(vec![0i64, 1, -1, 3, 1 << 33, i64::MAX])
            .prop_map(|x| serde_json::json!(x)),
        Just(serde_json::Value::Null),
        Just(serde_json::json!("x")),
        Just(serde_json::json!([])),
        Just(serde_json::json!([0.0, 0.0])),
        Just(serde_json::json!({})),
        any::<bool>().prop_map(|b| serde_json::json!(b)),
    ]
}

fn json_paths(v: &serde_json::Value, prefix: &mut Vec<Key>, out: &mut Vec<Vec<Key>>) {
    let mut visit = |k: Key, x: &serde_json::Value, out: &mut Vec<Vec<Key>>| {
        prefix.push(k);
        out.push(prefix.clone());
        json_paths(x, prefix, out);
        prefix.pop();
    };
    match v {
        serde_json::Value::Object(m) => m
            .iter()
            .for_each(|(k, x)| visit(Key::Field(k.clone()), x, out)),
        // The first few particles and contacts are enough to reach every field.
        serde_json::Value::Array(a) => a
            .iter()
            .take(3)
            .enumerate()
            .for_each(|(i, x)| visit(Key::Index(i), x, out)),
        _ => {}
    }
}

fn json_at<'a>(v: &'a mut serde_json::Value, path: &[Key]) -> Option<&'a mut serde_json::Value> {
    path.iter().try_fold(v, |v, k| match k {
        Key::Field(f) => v.get_mut(f.as_str()),
        Key::Index(i) => v.get_mut(*i),
    })
}

#[test]
fn fuzz_checkpoint_reader() {
    let dir = temp_dir("fuzz-checkpoint");
    let data = root().join("tests/data/heap");
    let text = std::fs::read_to_string(data.join("checkpoint.json")).unwrap();
    let tree: serde_json::Value = serde_json::from_str(&text).unwrap();
    let (_, params) = scene::load(&data.join("scene.toml"), &[]).unwrap();
    let mut all = Vec::new();
    json_paths(&tree, &mut Vec::new(), &mut all);
    let numbers: Vec<Vec<Key>> = all
        .iter()
        .filter(|p| {
            let mut t = tree.clone();
            json_at(&mut t, p).is_some_and(|v| v.is_number())
        })
        .cloned()
        .collect();
    let edit = prop_oneof![
        6 => (any::<usize>(), factor()).prop_map(|(i, f)| JsonEdit::Scale(i, f)),
        3 => (any::<usize>(), json_value()).prop_map(|(i, v)| JsonEdit::Set(i, v)),
        1 => any::<usize>().prop_map(JsonEdit::Remove),
    ];
    let strategy = (
        prop::collection::vec(edit, 1..4),
        prop::option::of(any::<usize>()),
    );
    let n = std::sync::atomic::AtomicUsize::new(0);
    fuzz("checkpoint", 0.2, strategy, |(edits, cut)| {
        let mut t = tree.clone();
        for e in &edits {
            match e {
                JsonEdit::Scale(i, f) => {
                    if let Some(x) = json_at(&mut t, &numbers[i % numbers.len()]) {
                        if let Some(v) = x.as_i64() {
                            *x = serde_json::json!((v as f64 * f) as i64);
                        } else if let Some(v) = x.as_f64() {
                            *x = serde_json::json!(v * f);
                        }
                    }
                }
                JsonEdit::Set(i, v) => {
                    if let Some(x) = json_at(&mut t, &all[i % all.len()]) {
                        *x = v.clone();
                    }
                }
                JsonEdit::Remove(i) => {
                    let p = &all[i % all.len()];
                    if let (Some(serde_json::Value::Object(m)), Some(Key::Field(f))) =
                        (json_at(&mut t, &p[..p.len() - 1]), p.last())
                    {
                        m.remove(f);
                    }
                }
            }
        }
        let mut bytes = t.to_string().into_bytes();
        if let Some(c) = cut {
            bytes.truncate(c % (bytes.len() + 1));
        }
        let path = dir.join(format!(
            "{}.json",
            n.fetch_add(1, std::sync::atomic::Ordering::Relaxed) % 4
        ));
        std::fs::write(&path, &bytes).unwrap();
        restored(&path, &params)
    });
}

/// A checkpoint that reads is checked against its scene, exported when whole (`repose
/// export`: a whole one is written whole), restored and stepped: no panic.
fn restored(path: &Path, params: &SimParams) -> Result<Seen, TestCaseError> {
    let Ok(cp) = Checkpoint::load(path) else {
        return Ok(Seen::Refused);
    };
    let _ = cp.check_scene(params);
    if cp.check_whole(params).is_ok() {
        let dir = path.with_extension("vtk");
        let _ = std::fs::remove_dir_all(&dir);
        let mut series = VtkSeries::create(&dir).map_err(|e| TestCaseError::fail(e.to_string()))?;
        series
            .frame(&cp, params)
            .map_err(|e| TestCaseError::fail(format!("a whole checkpoint not exported: {e}")))?;
    }
    let mut s = Solver::new(params.clone()).map_err(TestCaseError::fail)?;
    if cp.restore_into(&mut s).is_err() {
        return Ok(Seen::Read);
    }
    let _ = s.advance(3);
    Ok(Seen::Stepped)
}
