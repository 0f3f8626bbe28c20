//! `repose measure` on photographs drawn at random from wider ranges than the corpus
//! (tests/photo_corpus.rs) was made in: heap size 60-260 px of radius, anywhere in the frame,
//! any two levels 30 apart or more, tables, texture, noise, vignetting, grains, shadows of
//! any strength, blur, tilt, rounded tops, JPEG 50-95. The corpus is the case list the
//! segmentation was built against; these are not, and they find what the corpus hid. A
//! picture is measured right when its equal-area angle lies within half a degree of the
//! truth or within the error bar the measurement gives (a heap too few pixels across for
//! half a degree, warned of), and its profile within 1.5 deg. Of 120, 104 are measured
//! right, 13 refused and **3 measured wrong with exit 0**, each by 0.7-1.5 deg of equal-area
//! with the profile right, each warned of (`estimates_agree`): a foot corner of a shaded heap
//! lost (r4), a soft shadow lighter than the heap beside a blurred foot (r29), a blur of
//! 2.3 px over a table far lighter than the heap (r73).
//! Those are listed in [`KNOWN_WRONG`] until the segmentation mends them (issue 24 stays
//! open): the test fails on any picture measured wrong with confidence "high", on any other
//! picture measured wrong, and on a listed one no longer
//! wrong (take it off the list).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use repose::measure::{measure_picture, PngOptions};

mod common;
use common::heap_photo::{save_jpeg, save_png, HeapPhoto, Shadow, Side, HEIGHT, PIXEL_M, WIDTH};

/// One random picture of seed `k`, and its JPEG quality (None: PNG).
fn draw(k: u64) -> (HeapPhoto, Option<u8>) {
    let mut r = ChaCha8Rng::seed_from_u64(k);
    let angle: f64 = r.gen_range(18.0..58.0);
    let base_y: f64 = r.gen_range(300.0..(HEIGHT as f64 - 10.0));
    // The heap fits under the top with 20 px to spare, and beside the side strips.
    let room = (base_y - 20.0) / angle.to_radians().tan();
    let radius: f64 = r.gen_range(60.0..260.0f64.min(room).min(0.5 * WIDTH as f64 - 60.0));
    let margin = radius + 50.0;
    let centre_x = r.gen_range(margin..WIDTH as f64 - margin);
    let (a, b): (f64, f64) = loop {
        let (a, b): (f64, f64) = (r.gen_range(20.0..235.0), r.gen_range(20.0..235.0));
        if (a - b).abs() >= 30.0 {
            break (a, b);
        }
    };
    let contrast = (a - b).abs();
    let photo = HeapPhoto {
        angle_deg: angle,
        cap: r.gen_range(0.0..0.19),
        base_radius_px: radius,
        centre_x,
        base_y,
        tilt_deg: if r.gen_bool(0.25) {
            r.gen_range(2.0..10.0)
        } else {
            0.0
        },
        heap_level: a,
        wall_level: b,
        table: r.gen_bool(0.5).then(|| r.gen_range(10.0..245.0)),
        shading: r.gen_range(0.0..0.25) * contrast,
        wall_texture: r.gen_range(0.0..0.25) * contrast,
        noise: r.gen_range(0.0..0.25) * contrast,
        vignette: r.gen_range(0.0..0.5),
        grains: if r.gen_bool(0.3) {
            r.gen_range(0.0..1.0)
        } else {
            0.0
        },
        shadow: r.gen_bool(0.25).then(|| Shadow {
            strength: r.gen_range(0.15..0.45),
            ..Shadow::on(if r.gen_bool(0.5) {
                Side::Left
            } else {
                Side::Right
            })
        }),
        blur_sigma: if r.gen_bool(0.4) {
            r.gen_range(0.3..3.0)
        } else {
            0.0
        },
        seed: k as u32 + 1000,
        ..HeapPhoto::default()
    };
    let q = r.gen_bool(0.7).then(|| r.gen_range(50..96u8));
    (photo, q)
}

/// The seeds measured wrong with exit 0 today (docs/photos.md), to be emptied.
const KNOWN_WRONG: &[u64] = &[4, 29, 73];

/// A picture's measurement: the equal-area and profile angles, the equal-area's error bar
/// and the checks that warned.
struct Got {
    ea: f64,
    profile: f64,
    bar: f64,
    warned: Vec<&'static str>,
}

/// A picture's seed, its measurement or refusal, and its true angles.
type Measured = (u64, Result<Got, String>, f64, f64);

#[test]
fn random_photographs_are_measured_right_or_refused() {
    let dir = common::files::temp_dir("photo-random");
    let n = 120u64;
    let off: u64 = std::env::var("SEED_OFF")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    let out: Vec<Measured> = (off..off + n)
        .into_par_iter()
        .map(|k| {
            let (p, q) = draw(k);
            let img = p.render();
            let path = dir.join(format!("r{k}.{}", if q.is_some() { "jpg" } else { "png" }));
            match q {
                Some(q) => save_jpeg(&img, &path, q),
                None => save_png(&img, &path),
            }
            let opts = PngOptions {
                pixel_m: Some(PIXEL_M),
                base_diameter_m: p.base_diameter_m(),
                ..Default::default()
            };
            let got = measure_picture(&path, &opts)
                .map(|m| Got {
                    ea: m.measurement.angle_deg,
                    profile: m.measurement.angle_profile_deg.unwrap_or(f64::NAN),
                    bar: m.verdict.angle_uncertainty_deg.unwrap_or(0.0),
                    warned: m
                        .verdict
                        .checks
                        .iter()
                        .filter(|c| c.verdict == "warn")
                        .map(|c| c.name)
                        .collect(),
                })
                .map_err(|e| e.to_string());
            (k, got, p.true_equal_area_deg(), p.true_profile_deg())
        })
        .collect();
    let (mut right, mut wrong, mut refused) = (Vec::new(), Vec::new(), Vec::new());
    let (mut wrong_seeds, mut silent) = (Vec::new(), Vec::new());
    for (k, got, ea, pr) in &out {
        match got {
            // Right: within half a degree, or within the error bar the measurement gives
            // (a heap too few pixels across for half a degree, warned of).
            Ok(g) if (g.ea - ea).abs() <= g.bar.max(0.5) && (g.profile - pr).abs() <= 1.5 => {
                right.push(*k)
            }
            Ok(g) => {
                wrong_seeds.push(*k);
                if g.warned.is_empty() {
                    silent.push(*k);
                }
                let (ph, _) = draw(*k);
                let (e, p, bar, warned) = (g.ea, g.profile, g.bar, &g.warned);
                wrong.push(format!(
                    "r{k}: {e:.2} +- {bar:.2} / {p:.2} for {ea:.2} / {pr:.2}, warned {warned:?} (D {:.3} mm, base {:.1}, R {:.0} px, heap {:.0} on {:.0}, \
                     table {:?}, tilt {:.1}, blur {:.1}, shadow {}, grains {:.2}, noise {:.0})",
                    1e3 * ph.base_diameter_m(),
                    ph.base_y,
                    ph.base_radius_px,
                    ph.heap_level,
                    ph.wall_level,
                    ph.table.map(|t| t.round()),
                    ph.tilt_deg,
                    ph.blur_sigma,
                    ph.shadow.is_some(),
                    ph.grains,
                    ph.noise
                ))
            }
            Err(why) => refused.push(format!("r{k}: {why}")),
        }
    }
    eprintln!(
        "{n} random pictures: {} right, {} wrong, {} refused\n  wrong: {}\n  refused: {}",
        right.len(),
        wrong.len(),
        refused.len(),
        wrong.join("\n    "),
        refused.join("\n    ")
    );
    assert!(
        silent.is_empty(),
        "measured wrong with exit 0 and confidence high: {silent:?}"
    );
    let new: Vec<&u64> = wrong_seeds
        .iter()
        .filter(|k| !KNOWN_WRONG.contains(k))
        .collect();
    assert!(
        new.is_empty(),
        "measured wrong with exit 0, not known: {new:?}"
    );
    let mended: Vec<&u64> = KNOWN_WRONG
        .iter()
        .filter(|k| !wrong_seeds.contains(k))
        .collect();
    assert!(
        mended.is_empty(),
        "no longer measured wrong: {mended:?}; take them off KNOWN_WRONG"
    );
}
