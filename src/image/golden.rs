//! The golden-image comparison of the figure tests: a per-pixel difference with a threshold
//! and a share of pixels allowed over it; a failure leaves the actual and a difference image
//! for review, and `UPDATE_GOLDEN=1` rewrites the golden instead.

use std::path::{Path, PathBuf};

use anyhow::{bail, ensure, Context};

use super::png_io::{read_png, write_png};
use super::rgba::Rgba;

/// Summary of a per-pixel comparison. The difference of a pixel is its largest absolute
/// channel difference (R, G, B or A), 0..=255.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDiff {
    /// Largest pixel difference.
    pub max: u8,
    /// Mean pixel difference over all pixels.
    pub mean: f64,
    /// Pixels whose difference exceeds the threshold.
    pub over: usize,
    /// Pixels compared.
    pub pixels: usize,
}

/// Grey level of the golden pixel dimmed to 25 % for the diff image (Rec. 709 luma of the
/// sRGB-encoded values, then x 0.25).
fn dimmed(c: [u8; 4]) -> [u8; 4] {
    let l = 0.2126 * c[0] as f32 + 0.7152 * c[1] as f32 + 0.0722 * c[2] as f32;
    let g = (l * 0.25).round() as u8;
    [g, g, g, 255]
}

/// Red for a pixel that differs by `d` (> threshold): brighter the larger the difference, and
/// never darker than 96 so that small differences still show against the dimmed golden.
fn red(d: u8) -> [u8; 4] {
    [96 + (d as u16 * 159 / 255) as u8, 0, 0, 255]
}

fn pixel_difference(a: [u8; 4], b: [u8; 4]) -> u8 {
    (0..4).map(|k| a[k].abs_diff(b[k])).max().unwrap_or(0)
}

/// Compare `actual` with `golden` pixel by pixel. A pixel counts in `over` when its largest
/// channel difference exceeds `threshold`. The returned image (the golden's size) shows the
/// golden as grey dimmed to 25 % with the pixels over the threshold in red, brighter for larger
/// differences. Errors when the sizes differ.
pub fn diff(actual: &Rgba, golden: &Rgba, threshold: u8) -> anyhow::Result<(ImageDiff, Rgba)> {
    ensure!(
        (actual.width, actual.height) == (golden.width, golden.height),
        "image sizes differ: {}x{} against golden {}x{}",
        actual.width,
        actual.height,
        golden.width,
        golden.height
    );
    Ok(diff_any_size(actual, golden, threshold))
}

/// Like [`diff`], but images of different sizes are compared on the golden's canvas: golden
/// pixels the actual image does not cover count as differing by 255.
fn diff_any_size(actual: &Rgba, golden: &Rgba, threshold: u8) -> (ImageDiff, Rgba) {
    let mut img = Rgba::new(golden.width, golden.height, [0, 0, 0, 255]);
    let (mut max, mut sum, mut over) = (0u8, 0u64, 0usize);
    for y in 0..golden.height {
        for x in 0..golden.width {
            let g = golden.get(x, y);
            let d = if x < actual.width && y < actual.height {
                pixel_difference(actual.get(x, y), g)
            } else {
                255
            };
            max = max.max(d);
            sum += d as u64;
            if d > threshold {
                over += 1;
                img.put(x, y, red(d));
            } else {
                img.put(x, y, dimmed(g));
            }
        }
    }
    let pixels = golden.pixels();
    let mean = if pixels == 0 {
        0.0
    } else {
        sum as f64 / pixels as f64
    };
    (
        ImageDiff {
            max,
            mean,
            over,
            pixels,
        },
        img,
    )
}

/// Whether the environment asks for golden images to be rewritten: `UPDATE_GOLDEN=1`.
pub fn update_requested() -> bool {
    std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v == "1")
}

/// Where failed golden comparisons leave their images: `target/golden-failures/` under the
/// `CARGO_MANIFEST_DIR` environment variable read at run time (cargo sets it for tests), or
/// under the current folder when it is unset.
pub fn golden_failure_dir() -> PathBuf {
    let root = std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."));
    root.join("target").join("golden-failures")
}

/// [`check_golden_with`] with the update flag taken from [`update_requested`].
pub fn check_golden(
    actual: &Rgba,
    golden: &Path,
    threshold: u8,
    max_fraction: f64,
) -> anyhow::Result<ImageDiff> {
    check_golden_with(actual, golden, threshold, max_fraction, update_requested())
}

/// Compare `actual` with the golden PNG at `golden`.
///
/// - `update`: write `actual` as the new golden (creating its folder) and return a zero diff.
/// - golden missing: error telling to rerun with `UPDATE_GOLDEN=1`.
/// - otherwise pass when at most `max_fraction * pixels` pixels differ by more than `threshold`
///   in some channel. On failure (or when the sizes differ) `<stem>.actual.png` and
///   `<stem>.diff.png` are written to [`golden_failure_dir`] and the error names both files,
///   the numbers and the tolerance.
pub fn check_golden_with(
    actual: &Rgba,
    golden: &Path,
    threshold: u8,
    max_fraction: f64,
    update: bool,
) -> anyhow::Result<ImageDiff> {
    if update {
        if let Some(dir) = golden.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
        }
        write_png(golden, actual)?;
        return Ok(ImageDiff {
            max: 0,
            mean: 0.0,
            over: 0,
            pixels: actual.pixels(),
        });
    }
    if !golden.exists() {
        bail!(
            "golden image {} is missing; run with UPDATE_GOLDEN=1 to create it",
            golden.display()
        );
    }
    let expected = read_png(golden)?;
    let same_size = (actual.width, actual.height) == (expected.width, expected.height);
    let (d, diff_img) = diff_any_size(actual, &expected, threshold);
    let allowed = max_fraction * d.pixels as f64;
    if same_size && d.over as f64 <= allowed {
        return Ok(d);
    }
    let dir = golden_failure_dir();
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let stem = golden
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "golden".into());
    let actual_path = dir.join(format!("{stem}.actual.png"));
    let diff_path = dir.join(format!("{stem}.diff.png"));
    write_png(&actual_path, actual)?;
    write_png(&diff_path, &diff_img)?;
    if !same_size {
        bail!(
            "{}: image is {}x{} but the golden is {}x{}; wrote {} and {}",
            golden.display(),
            actual.width,
            actual.height,
            expected.width,
            expected.height,
            actual_path.display(),
            diff_path.display()
        );
    }
    bail!(
        "{}: {} of {} pixels ({:.3} %) differ by more than {threshold} (largest {}, mean {:.3}); \
         tolerance is {:.3} % ({} pixels); wrote {} and {}",
        golden.display(),
        d.over,
        d.pixels,
        100.0 * d.over as f64 / d.pixels.max(1) as f64,
        d.max,
        d.mean,
        100.0 * max_fraction,
        allowed.floor() as usize,
        actual_path.display(),
        diff_path.display()
    )
}
