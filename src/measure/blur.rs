//! How blurred a photograph is, from its heap's straight flanks (the slanted-edge method of
//! ISO 12233): the pixels near a flank's fitted line, binned by their distance from it to a
//! quarter pixel, give the edge's profile; its 25-75% rise is 1.349 sigma for a Gaussian
//! blur of sd sigma (and a pixel's own width, variance 1/12, taken off).

use super::photo::Grey;
use super::Silhouette;

/// Bins a pixel, and how far either side of the line the profile is read, pixels.
const BIN_PX: f64 = 0.25;
const REACH_PX: f64 = 8.0;
/// The levels either side are the profile's means this far out and beyond, pixels.
const LEVEL_FROM_PX: f64 = 5.0;
/// The share of the base radius over which the flanks are read (the profile fit's window).
const WINDOW: [f64; 2] = [0.2, 0.8];

/// The blur's sd, pixels, from the flank lines `z = a + b |u|` (pixels above the base line,
/// `u` from the base centre; left, right) of a heap of base radius `r_px`: the mean of the
/// flanks it could be read on. None where neither shows a clean rise.
pub fn edge_blur_px(
    grey: &Grey,
    sil: &Silhouette,
    lines: [Option<(f64, f64)>; 2],
    r_px: f64,
) -> Option<f64> {
    let n_bins = (2.0 * REACH_PX / BIN_PX) as usize;
    let mut got = Vec::new();
    for (side, line) in lines.iter().enumerate() {
        let Some(&(a, b)) = line.as_ref() else {
            continue;
        };
        let norm = (1.0 + b * b).sqrt();
        let (mut sum, mut n) = (vec![0.0f64; n_bins], vec![0usize; n_bins]);
        for c in 0..grey.width {
            let u = c as f64 + 0.5 - sil.centre_col;
            if (u < 0.0) != (side == 0) || u.abs() < WINDOW[0] * r_px || u.abs() > WINDOW[1] * r_px
            {
                continue;
            }
            let z_line = a + b * u.abs();
            let r_mid = sil.base_row as f64 - z_line;
            let span = (REACH_PX * norm).ceil() as i64 + 1;
            for r in (r_mid as i64 - span)..=(r_mid as i64 + span) {
                if r < 0 || r as usize >= grey.height.min(sil.base_row) {
                    continue;
                }
                let z = sil.base_row as f64 - (r as f64 + 0.5);
                let d = (z - z_line) / norm;
                let k = ((d + REACH_PX) / BIN_PX).floor();
                if k >= 0.0 && (k as usize) < n_bins {
                    sum[k as usize] += grey.luma[r as usize * grey.width + c] as f64;
                    n[k as usize] += 1;
                }
            }
        }
        if let Some(s) = rise_sd(&sum, &n) {
            got.push(s);
        }
    }
    (!got.is_empty()).then(|| got.iter().sum::<f64>() / got.len() as f64)
}

/// The sd of a binned edge profile's rise (bins from `-REACH_PX`, inside the heap, out).
fn rise_sd(sum: &[f64], n: &[usize]) -> Option<f64> {
    let d = |k: usize| -REACH_PX + (k as f64 + 0.5) * BIN_PX;
    let prof: Vec<Option<f64>> = (0..sum.len())
        .map(|k| (n[k] > 0).then(|| sum[k] / n[k] as f64))
        .collect();
    let level = |inside: bool| {
        let v: Vec<f64> = (0..prof.len())
            .filter(|&k| {
                if inside {
                    d(k) <= -LEVEL_FROM_PX
                } else {
                    d(k) >= LEVEL_FROM_PX
                }
            })
            .filter_map(|k| prof[k])
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let (inner, outer) = (level(true)?, level(false)?);
    if (outer - inner).abs() < 1.0 {
        return None;
    }
    // The share of the way from the heap's level to the ground's, and where it first
    // passes 1/4 and 3/4 (linearly between bins).
    let share: Vec<(f64, f64)> = (0..prof.len())
        .filter_map(|k| prof[k].map(|v| (d(k), (v - inner) / (outer - inner))))
        .collect();
    let cross = |q: f64| {
        share
            .windows(2)
            .find(|w| w[0].1 < q && w[1].1 >= q)
            .map(|w| w[0].0 + (q - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
    };
    let width = cross(0.75)? - cross(0.25)?;
    let var = (width / 1.349).powi(2) - 1.0 / 12.0;
    Some(var.max(0.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::BinaryImage;
    use imageproc::filter::gaussian_blur_f32;

    /// A 35 deg cone of base radius 120 px, light (200) on dark (40), blurred by `sigma`,
    /// with its silhouette and flank lines.
    fn cone(sigma: f32) -> (Grey, Silhouette, [Option<(f64, f64)>; 2]) {
        let (w, h, base, centre, r) = (400usize, 200usize, 180usize, 200.0, 120.0);
        let s = 35f64.to_radians().tan();
        let inside = |x: f64, y: f64| {
            let z = base as f64 - y;
            z > 0.0 && z < s * (r - (x - centre).abs())
        };
        // 4 x 4 sub-samples a pixel.
        let img = ::image::ImageBuffer::from_fn(w as u32, h as u32, |c, rr| {
            let k = (0..16)
                .filter(|i| {
                    let x = c as f64 + (i % 4) as f64 / 4.0 + 0.125;
                    let y = rr as f64 + (i / 4) as f64 / 4.0 + 0.125;
                    inside(x, y)
                })
                .count() as f32;
            ::image::Luma([40.0 + 160.0 * k / 16.0])
        });
        let img = if sigma > 0.0 {
            gaussian_blur_f32(&img, sigma)
        } else {
            img
        };
        let mut mask = BinaryImage::new(w, h);
        for (i, v) in img.as_raw().iter().enumerate() {
            mask.pixels[i] = *v > 120.0;
        }
        let grey = Grey {
            width: w,
            height: h,
            luma: img.into_raw(),
        };
        let sil = Silhouette {
            image: mask,
            pixel_m: 1e-4,
            base_row: base,
            centre_col: centre,
        };
        let line = Some((s * r, -s));
        (grey, sil, [line, line])
    }

    #[test]
    fn the_blur_is_read_off_the_flanks_to_a_few_tenths_of_a_pixel() {
        for sigma in [0.0f32, 1.0, 2.0, 3.0] {
            let (g, sil, lines) = cone(sigma);
            let got = edge_blur_px(&g, &sil, lines, 120.0).expect("a clean edge");
            // A sharp edge's own pixel rounding reads as a few tenths.
            assert!((got - sigma as f64).abs() < 0.3, "sigma {sigma}: {got}");
        }
    }
}
