//! `repose measure` on photographs (issue 14): synthetic photographs made here (a heap of
//! known angle, shaded, on a textured and noisy ground, saved as JPEG at several qualities)
//! measure within 0.5 deg without a threshold or `--invert`; blank pictures, two heaps and a
//! heap cut off by the frame are refused with the reason.

use std::path::{Path, PathBuf};

use image::{codecs::jpeg::JpegEncoder, GrayImage, Luma};
use repose::measure::{measure_png, MeasureError, PngOptions};

mod common;
use common::files::temp_dir;

/// Pixel edge, m, and the base diameter, m (400 pixels).
const PIXEL_M: f64 = 1e-4;
const BASE_M: f64 = 0.04;
const W: u32 = 640;
const H: u32 = 360;
/// The base surface: the bottom edge of row BASE_ROW - 1.
const BASE_ROW: u32 = 300;

/// A small deterministic noise in [-1, 1] (a hash of the pixel).
fn noise(x: u32, y: u32, salt: u32) -> f64 {
    let mut h = x.wrapping_mul(374_761_393)
        ^ y.wrapping_mul(668_265_263)
        ^ salt.wrapping_mul(2_246_822_519);
    h = (h ^ (h >> 13)).wrapping_mul(1_274_126_177);
    (h ^ (h >> 16)) as f64 / u32::MAX as f64 * 2.0 - 1.0
}

/// A cone of `angle_deg` on the base, seen from the side, as a photograph: the heap shaded
/// (lit from the left, grain noise), the ground textured (stripes and noise); `dark`: a dark
/// heap on a light ground, else a light heap on a dark one. `heaps` centres (pixels).
fn photo(angle_deg: f64, dark: bool, centres: &[f64]) -> GrayImage {
    photo_w(W, angle_deg, dark, centres)
}

fn photo_w(width: u32, angle_deg: f64, dark: bool, centres: &[f64]) -> GrayImage {
    let half = 0.5 * BASE_M / PIXEL_M;
    let height = half * angle_deg.to_radians().tan();
    GrayImage::from_fn(width, H, |x, y| {
        let px = x as f64 + 0.5;
        let up = BASE_ROW as f64 - (y as f64 + 0.5);
        let inside = centres
            .iter()
            .any(|&c| up > 0.0 && (px - c).abs() <= half * (1.0 - up / height));
        let (heap, ground) = if dark { (70.0, 185.0) } else { (185.0, 70.0) };
        let v = if inside {
            let shade = 18.0 * ((px - centres[0]) / half).clamp(-1.0, 1.0);
            heap - shade + 22.0 * noise(x, y, 1)
        } else {
            ground + 15.0 * (px / 23.0).sin() * (y as f64 / 31.0).cos() + 20.0 * noise(x, y, 2)
        };
        Luma([v.clamp(0.0, 255.0) as u8])
    })
}

fn save_jpeg(img: &GrayImage, path: &Path, quality: u8) {
    let mut bytes = Vec::new();
    JpegEncoder::new_with_quality(&mut bytes, quality)
        .encode_image(img)
        .unwrap();
    std::fs::write(path, bytes).unwrap();
}

fn opts() -> PngOptions {
    PngOptions {
        pixel_m: Some(PIXEL_M),
        base_diameter_m: BASE_M,
        invert: false,
        threshold: None,
        base_row: None,
        centre_col: None,
        ..Default::default()
    }
}

fn dir() -> PathBuf {
    temp_dir("photo")
}

#[test]
fn a_photograph_of_a_heap_measures_within_half_a_degree_at_any_jpeg_quality() {
    let d = dir();
    for angle in [26.57, 35.0] {
        for dark in [false, true] {
            let img = photo(angle, dark, &[W as f64 / 2.0]);
            for quality in [60, 80, 95] {
                let path = d.join(format!("heap-{angle}-{dark}-{quality}.jpg"));
                save_jpeg(&img, &path, quality);
                let m = measure_png(&path, &opts()).unwrap_or_else(|e| panic!("{e}"));
                assert!(
                    (m.angle_deg - angle).abs() < 0.5,
                    "{angle} deg, dark {dark}, quality {quality}: measured {:.2}",
                    m.angle_deg
                );
            }
        }
    }
    // PNG, TIFF and BMP read the same picture the same way.
    let img = photo(30.0, true, &[W as f64 / 2.0]);
    let mut angles = Vec::new();
    for ext in ["png", "tiff", "bmp"] {
        let path = d.join(format!("heap.{ext}"));
        img.save(&path).unwrap();
        angles.push(measure_png(&path, &opts()).unwrap().angle_deg);
    }
    assert!(
        angles
            .iter()
            .all(|a| *a == angles[0] && (a - 30.0).abs() < 0.5),
        "{angles:?}"
    );
}

#[test]
fn what_is_no_heap_is_refused_with_the_reason() {
    let d = dir();
    let refused = |img: &GrayImage, name: &str, o: &PngOptions, want: &str| {
        let path = d.join(name);
        img.save(&path).unwrap();
        let e = measure_png(&path, o).unwrap_err();
        assert!(
            matches!(
                e,
                MeasureError::NotAHeap { .. } | MeasureError::NoForeground { .. }
            ),
            "{name}: {e}"
        );
        assert!(e.to_string().contains(want), "{name}: {e}");
    };
    // A blank white picture measured 63.4 deg before issue 14: its white edges make it the
    // ground, and no heap is left; taken as a dark heap, black covers the frame.
    let white = GrayImage::from_pixel(W, H, Luma([255]));
    let want = "no heap pixel (threshold 127, the heap taken as the dark side)";
    refused(&white, "white.png", &opts(), want);
    let mut dark = opts();
    dark.invert = true;
    let black = GrayImage::from_pixel(W, H, Luma([0]));
    refused(&black, "black.png", &dark, "would cover 100% of the frame");
    let two = photo_w(1100, 30.0, true, &[275.0, 825.0]);
    refused(&two, "two.png", &opts(), "two large bodies");
    let cut = photo(70.0, false, &[W as f64 / 2.0]);
    refused(&cut, "cut.png", &opts(), "touches the top edge");
    // A plate (8 rows, the base's width) with a sliver of 2 rows on it, all a picture's
    // heap was found as (a heap too faint against its wall) measured 0.47 deg with exit 0
    // before a heap had to have a height.
    let band = GrayImage::from_fn(W, H, |x, y| {
        let plate = (BASE_ROW..BASE_ROW + 8).contains(&y) && (120..520).contains(&x);
        let sliver = (BASE_ROW - 2..BASE_ROW).contains(&y) && (170..470).contains(&x);
        let on = plate || sliver;
        Luma([((if on { 185.0 } else { 70.0 }) + 20.0 * noise(x, y, 3)) as u8])
    });
    refused(&band, "band.png", &opts(), "has_height");
}

#[test]
fn a_dark_drawn_heap_on_white_needs_no_invert() {
    // A dark-on-light triangle of 26.6 deg measured 56.3 deg without --invert before
    // issue 14 (the white ground was taken for the heap).
    let d = dir();
    let half = 0.5 * BASE_M / PIXEL_M;
    let img = GrayImage::from_fn(W, H, |x, y| {
        let up = BASE_ROW as f64 - (y as f64 + 0.5);
        let inside = up > 0.0 && (x as f64 + 0.5 - W as f64 / 2.0).abs() <= half - 2.0 * up;
        Luma([if inside { 0 } else { 255 }])
    });
    let path = d.join("drawn.png");
    img.save(&path).unwrap();
    let m = measure_png(&path, &opts()).unwrap();
    assert!((m.angle_deg - 26.57).abs() < 0.5, "{}", m.angle_deg);
}

#[test]
fn repose_measure_writes_its_overlay_beside_the_photograph() {
    let d = dir();
    let path = d.join("heap.jpg");
    save_jpeg(&photo(30.0, true, &[W as f64 / 2.0]), &path, 80);
    let o = common::files::repose(&[
        "measure",
        path.to_str().unwrap(),
        "--pixel-mm",
        "0.1",
        "--base-mm",
        "40",
    ]);
    assert!(o.status.success(), "{}", common::files::show(&o));
    let out: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        (out["angle_deg"].as_f64().unwrap() - 30.0).abs() < 0.5,
        "{out}"
    );
    let img = image::open(d.join("heap.measured.png")).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (W, H));
    let count = |c: [u8; 4]| img.pixels().filter(|p| p.0 == c).count();
    // The base line across 400 pixels, 2 rows; the triangle's two flanks; the outline.
    assert!(
        count([40, 200, 60, 255]) >= 700,
        "{}",
        count([40, 200, 60, 255])
    );
    // The triangle's two flanks, the profile fits drawn over them in their windows: the two
    // colours together still cover both flanks.
    let flanks = count([50, 110, 255, 255]) + count([250, 210, 30, 255]);
    assert!(flanks >= 400, "{flanks}");
    assert!(
        count([230, 40, 40, 255]) >= 100,
        "{}",
        count([230, 40, 40, 255])
    );
    // The profile fits over their windows, 0.2-0.8 R on each flank.
    let yellow = count([250, 210, 30, 255]);
    assert!(yellow >= 200, "{yellow}");
}

#[test]
fn without_a_pixel_size_the_heaps_foot_is_the_base() {
    // `--base-mm` alone: the pixel is D over the width of the heap's foot.
    let d = dir();
    let path = d.join("unscaled.jpg");
    save_jpeg(&photo(32.0, false, &[W as f64 / 2.0]), &path, 90);
    let mut o = opts();
    o.pixel_m = None;
    let m = measure_png(&path, &o).unwrap();
    assert!(
        (m.pixel_m / PIXEL_M - 1.0).abs() < 0.01,
        "pixel {} m",
        m.pixel_m
    );
    assert!((m.angle_deg - 32.0).abs() < 0.5, "{}", m.angle_deg);
}

/// A bright heap whose foot (`foot_px` wide) does not cover its plate: the plate, `PLATE_PX`
/// wide and 8 rows thick, as bright as the heap, under it from row BASE_ROW down.
fn photo_on_plate(angle_deg: f64, foot_px: f64) -> GrayImage {
    let half = 0.5 * foot_px;
    let height = half * angle_deg.to_radians().tan();
    let c = W as f64 / 2.0;
    GrayImage::from_fn(W, H, |x, y| {
        let px = x as f64 + 0.5;
        let up = BASE_ROW as f64 - (y as f64 + 0.5);
        let heap = up > 0.0 && (px - c).abs() <= half * (1.0 - up / height);
        let plate = up < 0.0 && up > -8.0 && (px - c).abs() <= PLATE_PX / 2.0;
        let v = if heap || plate {
            185.0 + 22.0 * noise(x, y, 1)
        } else {
            70.0 + 15.0 * (px / 23.0).sin() * (y as f64 / 31.0).cos() + 20.0 * noise(x, y, 2)
        };
        Luma([v.clamp(0.0, 255.0) as u8])
    })
}

/// The plate of [`photo_on_plate`], pixels (the base, BASE_M across).
const PLATE_PX: f64 = 400.0;

#[test]
fn a_plate_wider_than_the_heaps_foot_is_the_base() {
    // The heap's foot covers 80% of its plate: the plate is the base (its width D, the heap
    // measured above it), where the foot would make the pixel 25% too small.
    let d = dir();
    let path = d.join("plate.jpg");
    save_jpeg(&photo_on_plate(30.0, 0.8 * PLATE_PX), &path, 90);
    let mut o = opts();
    o.pixel_m = None;
    let got = repose::measure::measure_picture(&path, &o).unwrap();
    let plate = got.plate.expect("the plate is found");
    assert_eq!(plate.top_row, BASE_ROW as usize);
    assert_eq!(plate.rows, 8);
    // The JSON says what the heap stands on.
    let base = got.verdict.base.expect("a base line");
    assert_eq!(
        (base.kind, base.y_px, base.plate_rows),
        ("plate", BASE_ROW as f64, Some(8))
    );
    assert_eq!((base.left_col, base.right_col), (plate.left, plate.right));
    let m = &got.measurement;
    assert!(
        (m.pixel_m / PIXEL_M - 1.0).abs() < 0.01,
        "pixel {} m",
        m.pixel_m
    );
    // The equal-area triangle stands on the whole base: a 30 deg cone on 80% of it has
    // area 0.64 R^2 tan 30, so tan = 0.64 tan 30 (20.28 deg); the flanks' fits see 30 deg.
    // Had the plate's 8 rows been taken for heap, both would be larger.
    let equal_area = (0.64 * 30f64.to_radians().tan()).atan().to_degrees();
    assert!(
        (m.angle_deg - equal_area).abs() < 0.5,
        "equal-area {} against {equal_area}",
        m.angle_deg
    );
    let profile = m.angle_profile_deg.unwrap();
    assert!((profile - 30.0).abs() < 0.5, "profile {profile}");
}

#[test]
fn a_steep_heaps_own_foot_is_no_plate() {
    // At 55 deg an edge moves in 0.7 px a row: over 2 rows it may stay within a pixel, over
    // the plate's 4 it cannot. The foot stays the base.
    for (k, angle) in [45.0, 52.0, 56.0].into_iter().enumerate() {
        let path = dir().join(format!("steep-{k}.png"));
        photo(angle, false, &[W as f64 / 2.0 + 0.37 * k as f64])
            .save(&path)
            .unwrap();
        let mut o = opts();
        o.pixel_m = None;
        let got = repose::measure::measure_picture(&path, &o).unwrap();
        assert_eq!(got.plate, None, "{angle} deg");
        let base = got.verdict.base.expect("a base line");
        assert_eq!((base.kind, base.plate_rows), ("foot", None), "{angle} deg");
        let m = &got.measurement;
        assert!(
            (m.pixel_m / PIXEL_M - 1.0).abs() < 0.01,
            "{angle} deg: pixel {} m",
            m.pixel_m
        );
        assert!(
            (m.angle_deg - angle).abs() < 0.5,
            "{angle} deg: {}",
            m.angle_deg
        );
    }
}
