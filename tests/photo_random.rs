//! `repose measure` on photographs drawn at random from wider ranges than the corpus
//! (tests/photo_corpus.rs) was made in: heap size 60-260 px of radius, anywhere in the frame,
//! any two levels 30 apart or more, tables, texture, noise, vignetting, grains, shadows of
//! any strength, reach, height and softness, blur, tilt, rounded tops, JPEG 50-95. The corpus is the case list the
//! segmentation was built against; these are not, and they find what the corpus hid. A
//! picture is measured right when its equal-area angle lies within half a degree of the
//! truth or within the true heap's error bar (a base line one row off: a heap too few pixels
//! across for half a degree, warned of; the bar the measurement gives is checked against
//! it), and its profile within 1.5 deg. Of 720 (six blocks, [`BLOCKS`]; plates under one
//! untilted heap in five), 640 are measured right, 76 refused and **4 measured wrong with
//! exit 0**, each with a warning (docs/photos.md; issue 24 asks for a warning where only a
//! soft check fails). They are listed in [`KNOWN_WRONG`] and [`KNOWN_SILENT`] until the
//! segmentation mends them: the test fails on any other picture measured wrong, or wrong
//! without a warning, and on a listed one no longer wrong (take it off the list).

use rayon::prelude::*;
use repose::measure::checks::base_row_error_deg;
use repose::measure::{measure_picture, PngOptions};

mod common;
use common::heap_photo::{save_jpeg, save_png, PIXEL_M};
use common::random_photo::{describe, draw};

/// The pictures: six blocks of 120 seeds. The segmentation's limits were first set looking
/// at the first block; the next three were drawn after (2026-12-24) and the second pass of
/// mends looked at them and the fifth; the sixth (5000-5119) was first drawn after all of
/// it but two changes (seed 5020's table lighting, the tilted centre line's fraction), and
/// measures how well it holds on pictures nothing was fitted to (98 right, 6 wrong, 16
/// refused before those).
const BLOCKS: [u64; 6] = [0, 1000, 2000, 3000, 4000, 5000];
const PER_BLOCK: u64 = 120;

/// The seeds measured wrong with exit 0 today (docs/photos.md), to be emptied.
const KNOWN_WRONG: &[u64] = &[78, 3108, 4042, 4092];
/// Of those, the ones measured wrong without a warning (confidence "high"): none. (r3003, a
/// camera 3 deg above the base, r3046, a heap lit from a side, r5050, a foot's noise fringe
/// under blur 3 taken as heap, and r5037, a soft shadow's dark core beside the lower flank
/// taken with the heap, 0.88 deg high for a bar of 0.40, were mended: the last by
/// `shadow::BUMP_SHARE`.)
const KNOWN_SILENT: &[u64] = &[];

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
    let seeds: Vec<u64> = BLOCKS.iter().flat_map(|&b| b..b + PER_BLOCK).collect();
    let out: Vec<Measured> = seeds
        .par_iter()
        .map(|&k| {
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
                    bar: m.verdict.angle_uncertainty_deg.unwrap_or(f64::NAN),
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
    let (mut right, mut refused) = (Vec::new(), Vec::new());
    let (mut wrong, mut silent, mut lines, mut bars) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (k, got, ea, pr) in &out {
        let (ph, _) = draw(*k);
        // The error bar of the true heap: a base line one row off (its radius is known here,
        // so the bar the measurement gives is checked, not trusted).
        let true_bar = base_row_error_deg(*ea, 0.5 * ph.base_diameter_px());
        match got {
            // (The bar follows the angle measured, cos^2: checked where that is near the truth.)
            Ok(g) if (g.ea - ea).abs() < 2.0 && (g.bar / true_bar - 1.0).abs() > 0.2 => {
                bars.push(format!("r{k}: bar {:.3} for {true_bar:.3}", g.bar))
            }
            // Right: within half a degree, or within the true heap's error bar (a heap too
            // few pixels across for half a degree, warned of).
            Ok(g) if (g.ea - ea).abs() <= true_bar.max(0.5) && (g.profile - pr).abs() <= 1.5 => {
                right.push(*k)
            }
            Ok(g) => {
                wrong.push(*k);
                if g.warned.is_empty() {
                    silent.push(*k);
                }
                let (e, p, bar, warned) = (g.ea, g.profile, g.bar, &g.warned);
                lines.push(format!(
                    "r{k}: {e:.2} +- {bar:.2} / {p:.2} for {ea:.2} / {pr:.2}, warned {warned:?} ({})",
                    describe(&ph)
                ))
            }
            Err(why) => refused.push(format!("r{k}: {why} ({})", describe(&ph))),
        }
    }
    let in_block = |v: &[u64], b: u64| v.iter().filter(|&&k| k >= b && k < b + PER_BLOCK).count();
    let blocks: Vec<String> = BLOCKS
        .iter()
        .map(|&b| {
            let n_ref = out
                .iter()
                .filter(|(k, g, ..)| *k >= b && *k < b + PER_BLOCK && g.is_err())
                .count();
            format!(
                "seeds {b}-{}: {} right, {} wrong ({} without a warning), {n_ref} refused",
                b + PER_BLOCK - 1,
                in_block(&right, b),
                in_block(&wrong, b),
                in_block(&silent, b)
            )
        })
        .collect();
    eprintln!(
        "{} random pictures: {} right, {} wrong ({} without a warning), {} refused\n  {}\n  wrong: {}\n  refused: {}",
        out.len(),
        right.len(),
        wrong.len(),
        silent.len(),
        refused.len(),
        blocks.join("\n  "),
        lines.join("\n    "),
        refused.join("\n    ")
    );
    assert!(bars.is_empty(), "an error bar not the heap's: {bars:?}");
    for (list, known, what) in [
        (&wrong, KNOWN_WRONG, "measured wrong with exit 0"),
        (
            &silent,
            KNOWN_SILENT,
            "measured wrong with exit 0 and no warning",
        ),
    ] {
        let new: Vec<&u64> = list.iter().filter(|k| !known.contains(k)).collect();
        assert!(new.is_empty(), "{what}, not known: {new:?}");
        let mended: Vec<&u64> = known.iter().filter(|k| !list.contains(k)).collect();
        assert!(
            mended.is_empty(),
            "no longer {what}: {mended:?}; take them off the list"
        );
    }
}
