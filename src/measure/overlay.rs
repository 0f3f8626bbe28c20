//! What a measured picture was measured on, drawn over it: the heap's outline (red), the
//! base surface across the base diameter (green), the foot's ends (magenta ticks), the
//! equal-area triangle on it (blue) and the two flanks' profile fits over their windows
//! (yellow), so a person sees at a glance what the angles are of. Every line is clipped to
//! the picture (a base of a kilometre draws the picture's width, not a loop of 2^64).

use std::path::{Path, PathBuf};

use super::photo::Grey;
use super::{HeapMeasurement, Silhouette};
use crate::image::Rgba;

const OUTLINE: [u8; 4] = [230, 40, 40, 255];
const BASE: [u8; 4] = [40, 200, 60, 255];
const TRIANGLE: [u8; 4] = [50, 110, 255, 255];
const PROFILE: [u8; 4] = [250, 210, 30, 255];
const FOOT: [u8; 4] = [230, 40, 230, 255];
/// The most steps one drawn line takes (a line longer than this is drawn coarser).
const MAX_LINE_STEPS: usize = 1 << 16;

/// The picture in grey with the outline, the base line, the foot and the equal-area
/// triangle; a refused picture (no silhouette) is the picture alone.
pub fn overlay(
    picture: &Grey,
    sil: Option<&Silhouette>,
    m: Option<&HeapMeasurement>,
    foot: Option<(usize, usize)>,
) -> anyhow::Result<Rgba> {
    let (w, h) = (picture.width, picture.height);
    let mut data = Vec::with_capacity(w * h * 4);
    for &v in &picture.luma {
        let g = v.clamp(0.0, 255.0) as u8;
        data.extend([g, g, g, 255]);
    }
    let mut put = |x: i64, y: i64, c: [u8; 4]| {
        if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
            let i = 4 * (y as usize * w + x as usize);
            data[i..i + 4].copy_from_slice(&c);
        }
    };
    let (Some(sil), Some(m)) = (sil, m) else {
        return Rgba::from_raw(w as u32, h as u32, data);
    };
    let img = &sil.image;
    let fg = |x: usize, y: usize| img.pixels[y * w + x];
    for y in 0..h {
        for x in 0..w {
            let edge = fg(x, y)
                && (x == 0
                    || y == 0
                    || x + 1 == w
                    || y + 1 == h
                    || !fg(x - 1, y)
                    || !fg(x + 1, y)
                    || !fg(x, y - 1)
                    || !fg(x, y + 1));
            if edge {
                put(x as i64, y as i64, OUTLINE);
            }
        }
    }
    // The base surface is the bottom edge of row base_row - 1: drawn on that row, 2 px.
    let r = 0.5 * m.base_diameter_m / m.pixel_m;
    let (left, right) = (sil.centre_col - r, sil.centre_col + r);
    let base_y = sil.base_row as f64;
    let clip = |x: f64| x.clamp(-1.0, w as f64) as i64;
    for x in clip(left.floor())..=clip(right.ceil()) {
        put(x, sil.base_row as i64 - 1, BASE);
        put(x, sil.base_row as i64, BASE);
    }
    if let Some((l, r)) = foot {
        let tick = (h / 40).max(4) as i64;
        for x in [l as i64 - 1, l as i64, r as i64, r as i64 + 1] {
            for y in sil.base_row as i64 - tick..sil.base_row as i64 + tick {
                put(x, y, FOOT);
            }
        }
    }
    if let Some(a) = m.azimuths.first() {
        let apex = (sil.centre_col, base_y - a.height_m / m.pixel_m);
        for end in [(left, base_y), (right, base_y)] {
            line(&mut put, end, apex, TRIANGLE);
        }
    }
    let p = m.pixel_m;
    let fits = super::flank_lines(sil, m.base_diameter_m)?;
    for (side, fit) in [(-1.0, fits[0]), (1.0, fits[1])] {
        if let Some(f) = fit {
            let at = |u: f64| {
                (
                    sil.centre_col + side * u / p,
                    base_y - (f.a_m + f.b * u) / p,
                )
            };
            line(&mut put, at(f.from_m), at(f.to_m), PROFILE);
        }
    }
    Rgba::from_raw(w as u32, h as u32, data)
}

/// A 2 px line from `a` to `b` (pixel coordinates, y down), at most [`MAX_LINE_STEPS`]
/// steps; nothing for an end that is not finite.
fn line(put: &mut impl FnMut(i64, i64, [u8; 4]), a: (f64, f64), b: (f64, f64), c: [u8; 4]) {
    if ![a.0, a.1, b.0, b.1].iter().all(|v| v.is_finite()) {
        return;
    }
    let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).clamp(1, MAX_LINE_STEPS);
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
        put(x.floor() as i64, y.floor() as i64, c);
        put(x.floor() as i64 + 1, y.floor() as i64, c);
    }
}

/// The overlay's default path beside `image`, and the refusal of one that would overwrite
/// the input.
pub fn overlay_path(image: &Path, asked: Option<&Path>) -> Result<PathBuf, String> {
    let path = asked.map(Path::to_path_buf).unwrap_or_else(|| {
        let stem = image.file_stem().unwrap_or_default().to_string_lossy();
        image.with_file_name(format!("{stem}.measured.png"))
    });
    let same = match (std::fs::canonicalize(image), std::fs::canonicalize(&path)) {
        (Ok(a), Ok(b)) => a == b,
        _ => path == image,
    };
    if same {
        return Err(format!(
            "--overlay {}: that is the input picture; the overlay never overwrites it",
            path.display()
        ));
    }
    Ok(path)
}
