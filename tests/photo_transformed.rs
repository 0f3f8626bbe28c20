//! `repose measure` on the random photographs of tests/photo_random.rs made again as other
//! cameras would give them, the heap's truth unchanged: resampled to 1.6x and 0.7x the
//! resolution (Lanczos, the pixel scaled to match), through a tone curve (gamma 0.5 and
//! 2.0) and mirrored. The segmentation's limits were set on the generator's own pixel grid,
//! levels and handedness; these are not it, and count the wrong answers with exit 0 that
//! they bring (docs/photos.md). The seeds (6000-6059) were drawn for this test only. Today,
//! of 360 (60 seeds x 6 cameras, the first the generator's own picture): 321 right, 6
//! wrong with exit 0 (each with a warning), 33 refused; the originals alone 55 / 1 / 4,
//! the other cameras 266 / 5 / 29. The test fails on any picture measured wrong not in
//! [`KNOWN_WRONG`] and on a listed one no longer wrong.

use image::imageops::{self, FilterType};
use image::GrayImage;
use rayon::prelude::*;
use repose::measure::checks::base_row_error_deg;
use repose::measure::{measure_picture, PngOptions};

mod common;
use common::heap_photo::{save_jpeg, save_png, PIXEL_M};
use common::random_photo::{describe, draw};

const SEEDS: std::ops::Range<u64> = 6000..6060;

/// A transform of a picture and the factor it scales the pixel grid by.
#[derive(Clone, Copy, Debug)]
enum Camera {
    /// The generator's own picture (the baseline the others are compared to).
    Original,
    Resampled(f64),
    Gamma(f64),
    Mirrored,
}

impl Camera {
    fn apply(self, img: &GrayImage) -> GrayImage {
        match self {
            Camera::Original => img.clone(),
            Camera::Resampled(f) => {
                let (w, h) = (img.width() as f64 * f, img.height() as f64 * f);
                imageops::resize(
                    img,
                    w.round() as u32,
                    h.round() as u32,
                    FilterType::Lanczos3,
                )
            }
            Camera::Gamma(g) => {
                let mut out = img.clone();
                for p in out.pixels_mut() {
                    p.0[0] = (255.0 * (p.0[0] as f64 / 255.0).powf(g)).round() as u8;
                }
                out
            }
            Camera::Mirrored => imageops::flip_horizontal(img),
        }
    }

    fn scale(self) -> f64 {
        match self {
            Camera::Resampled(f) => f,
            _ => 1.0,
        }
    }
}

const CAMERAS: [Camera; 6] = [
    Camera::Original,
    Camera::Resampled(1.6),
    Camera::Resampled(0.7),
    Camera::Gamma(0.5),
    Camera::Gamma(2.0),
    Camera::Mirrored,
];

/// The pictures measured wrong with exit 0 today, (seed, camera index), to be emptied; each
/// has a warning. (r6047 at 1.6x, a light heap on a plate whose end a shadow eats over its
/// last 6 rows, read as heap, 42.2 deg for 39.2 and no warning, was mended:
/// `plate::find_plate` passes over a corner eaten on one side; r6050 at 1.6x, a plate's
/// rounded bottom read as the foot, 41.1 deg for 37.0, by `plate::PLATE_ROUNDED_ROWS`; the
/// shadows' new shapes moved r6037 and r6055 under gamma off the list.)
const KNOWN_WRONG: &[(u64, usize)] = &[
    (6043, 2),
    (6046, 3),
    (6050, 2),
    (6050, 4),
    (6055, 0),
    (6055, 5),
];

/// None: measured right; Some(warned): measured wrong, with a warning or not; Err: refused.
type Outcome = Result<Option<bool>, String>;

#[test]
fn photographs_from_other_cameras_are_measured_right_or_refused() {
    let dir = common::files::temp_dir("photo-transformed");
    let cases: Vec<(u64, usize)> = SEEDS
        .flat_map(|k| (0..CAMERAS.len()).map(move |c| (k, c)))
        .collect();
    let out: Vec<(u64, usize, Outcome)> = cases
        .par_iter()
        .map(|&(k, c)| {
            let (p, q) = draw(k);
            let cam = CAMERAS[c];
            let img = cam.apply(&p.render());
            let path = dir.join(format!(
                "r{k}-c{c}.{}",
                if q.is_some() { "jpg" } else { "png" }
            ));
            match q {
                Some(q) => save_jpeg(&img, &path, q),
                None => save_png(&img, &path),
            }
            let opts = PngOptions {
                pixel_m: Some(PIXEL_M / cam.scale()),
                base_diameter_m: p.base_diameter_m(),
                ..Default::default()
            };
            let (ea, pr) = (p.true_equal_area_deg(), p.true_profile_deg());
            let bar = base_row_error_deg(ea, 0.5 * p.base_diameter_px() * cam.scale());
            let got = measure_picture(&path, &opts)
                .map(|m| {
                    let e = m.measurement.angle_deg - ea;
                    let pe = m.measurement.angle_profile_deg.unwrap_or(f64::NAN) - pr;
                    let right = e.abs() <= bar.max(0.5) && pe.abs() <= 1.5;
                    if !right {
                        eprintln!(
                            "  r{k} {cam:?}: {:.2} / {:.2} for {ea:.2} / {pr:.2} (bar {bar:.2}), \
                             warned {:?} ({})",
                            m.measurement.angle_deg,
                            m.measurement.angle_profile_deg.unwrap_or(f64::NAN),
                            m.verdict.warnings,
                            describe(&p)
                        );
                    }
                    (!right).then_some(!m.verdict.warnings.is_empty())
                })
                .map_err(|e| e.to_string());
            (k, c, got)
        })
        .collect();
    let count = |c: usize, f: &dyn Fn(&Outcome) -> bool| {
        out.iter().filter(|(_, ci, g)| *ci == c && f(g)).count()
    };
    let lines: Vec<String> = (0..CAMERAS.len())
        .map(|c| {
            format!(
                "{:?}: {} right, {} wrong ({} without a warning), {} refused",
                CAMERAS[c],
                count(c, &|g| matches!(g, Ok(None))),
                count(c, &|g| matches!(g, Ok(Some(_)))),
                count(c, &|g| matches!(g, Ok(Some(false)))),
                count(c, &|g| g.is_err())
            )
        })
        .collect();
    let wrong: Vec<(u64, usize)> = out
        .iter()
        .filter(|(_, _, g)| matches!(g, Ok(Some(_))))
        .map(|&(k, c, _)| (k, c))
        .collect();
    eprintln!(
        "{} pictures ({} seeds x {} cameras):\n  {}\n  wrong: {wrong:?}",
        out.len(),
        SEEDS.end - SEEDS.start,
        CAMERAS.len(),
        lines.join("\n  ")
    );
    let new: Vec<_> = wrong.iter().filter(|w| !KNOWN_WRONG.contains(w)).collect();
    assert!(
        new.is_empty(),
        "measured wrong with exit 0, not known: {new:?}"
    );
    let mended: Vec<_> = KNOWN_WRONG.iter().filter(|w| !wrong.contains(w)).collect();
    assert!(
        mended.is_empty(),
        "no longer wrong: {mended:?}; take them off the list"
    );
}
