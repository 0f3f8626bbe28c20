//! Equal-area angle and flank profile fits of one silhouette (docs/procedure.md 2).

use super::{check_diameter, check_pixel, AzimuthMeasurement, MeasureError, Silhouette};

/// Tolerance, in pixels, of the `|u| <= limit` comparisons (footprint and fit window), so a
/// pixel centre that lies exactly on a limit by construction is not lost to rounding.
const EDGE_TOL_PX: f64 = 1e-9;

/// Inner and outer limits of the profile-fit window, as fractions of the base radius.
const FIT_INNER: f64 = 0.2;
const FIT_OUTER: f64 = 0.8;

/// Equal-area angle and profile fits of one silhouette (docs/procedure.md 2).
///
/// `base_diameter_m` is D (m), `azimuth_deg` (degrees) is only copied into the result.
///
/// * Area A (m^2): covered pixels in rows `0..base_row` (above the base) whose column centre
///   satisfies `|u| <= D/2`, with `u = (col + 0.5 - centre_col) * pixel_m`, times `pixel_m^2`.
///   Then `height_m = 2A/D` and `angle_deg = atan(4A/D^2)`.
/// * Profile fit: the columns whose centre has `0.2 R <= |u| <= 0.8 R` (R = D/2), on each
///   flank separately (left `u < 0`, right `u > 0`). The upper edge of a column is the height
///   above the base of the top edge of its highest covered pixel above the base,
///   `(base_row - row) * pixel_m`; columns without a covered pixel above the base are skipped.
///   A least-squares line `z = a + b |u|` per flank gives the flank angle `atan(-b)` in
///   degrees (positive for a heap that falls off outward); a flank with fewer than 3 such
///   columns gives `None`. `profile_angle_deg` is the mean of the available flank angles.
///
/// An image with nothing covered is valid: area 0, angle 0, no profile angles.
///
/// Errors: bad pixel size or diameter, an empty or malformed image, `base_row` outside
/// `1..=height`, a non-finite `centre_col`, or a base footprint `centre_col +- R / pixel_m`
/// that leaves the image (more than 1e-6 pixel beyond its left or right edge).
pub fn measure_silhouette(
    sil: &Silhouette,
    base_diameter_m: f64,
    azimuth_deg: f64,
) -> Result<AzimuthMeasurement, MeasureError> {
    let r_px = checked(sil, base_diameter_m)?;
    let p = sil.pixel_m;
    let (count, top_row) = survey(sil, r_px);
    let area_m2 = count as f64 * p * p;
    let d = base_diameter_m;
    let height_m = 2.0 * area_m2 / d;
    let angle_deg = (4.0 * area_m2 / (d * d)).atan().to_degrees();
    let [left, right] = flanks(sil, r_px, &top_row);
    let profile_left_deg = left.map(|l| l.angle_deg());
    let profile_right_deg = right.map(|l| l.angle_deg());
    let profile_angle_deg = match (profile_left_deg, profile_right_deg) {
        (Some(l), Some(r)) => Some(0.5 * (l + r)),
        (Some(x), None) | (None, Some(x)) => Some(x),
        (None, None) => None,
    };
    Ok(AzimuthMeasurement {
        azimuth_deg,
        area_m2,
        height_m,
        angle_deg,
        profile_angle_deg,
        profile_left_deg,
        profile_right_deg,
    })
}

/// A flank's least-squares line `z = a + b |u|` (m) over its fit window `from..to` of `|u|`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlankLine {
    pub a_m: f64,
    pub b: f64,
    pub from_m: f64,
    pub to_m: f64,
}

impl FlankLine {
    /// The flank angle `atan(-b)`, degrees.
    pub fn angle_deg(&self) -> f64 {
        (-self.b).atan().to_degrees()
    }
}

/// The profile fits of [`measure_silhouette`] as lines (left flank, right flank), to draw.
pub fn flank_lines(
    sil: &Silhouette,
    base_diameter_m: f64,
) -> Result<[Option<FlankLine>; 2], MeasureError> {
    let r_px = checked(sil, base_diameter_m)?;
    let (_, top_row) = survey(sil, r_px);
    Ok(flanks(sil, r_px, &top_row))
}

/// The checks of [`measure_silhouette`]; the base radius in pixels.
fn checked(sil: &Silhouette, base_diameter_m: f64) -> Result<f64, MeasureError> {
    check_pixel(sil.pixel_m)?;
    check_diameter(base_diameter_m)?;
    let img = &sil.image;
    img.validate()?;
    if sil.base_row == 0 || sil.base_row > img.height {
        return Err(MeasureError::BadBaseRow {
            base_row: sil.base_row,
            height: img.height,
        });
    }
    if !sil.centre_col.is_finite() {
        return Err(MeasureError::BadCentre(sil.centre_col));
    }
    if sil.centre_col < 0.0 || sil.centre_col > img.width as f64 {
        return Err(MeasureError::CentreOutside {
            centre_col: sil.centre_col,
            width: img.width,
        });
    }
    let r_px = 0.5 * base_diameter_m / sil.pixel_m;
    if sil.centre_col - r_px < -1e-6 || sil.centre_col + r_px > img.width as f64 + 1e-6 {
        return Err(MeasureError::BaseWiderThanImage {
            base_diameter_m,
            base_px: 2.0 * r_px,
            centre_col: sil.centre_col,
            width: img.width,
        });
    }
    Ok(r_px)
}

/// One pass over the rows above the base: the covered pixels over the base (the area's
/// count) and the highest covered row of each column.
fn survey(sil: &Silhouette, r_px: f64) -> (usize, Vec<Option<usize>>) {
    let img = &sil.image;
    let w = img.width;
    let in_base: Vec<bool> = (0..w)
        .map(|c| offset(sil, c).abs() <= r_px + EDGE_TOL_PX)
        .collect();
    let mut count: usize = 0;
    let mut top_row: Vec<Option<usize>> = vec![None; w];
    for row in 0..sil.base_row {
        let line = &img.pixels[row * w..(row + 1) * w];
        for (col, &v) in line.iter().enumerate() {
            if v {
                if in_base[col] {
                    count += 1;
                }
                if top_row[col].is_none() {
                    top_row[col] = Some(row);
                }
            }
        }
    }
    (count, top_row)
}

/// Signed horizontal offset of column `col`'s centre from the base centre, pixels.
fn offset(sil: &Silhouette, col: usize) -> f64 {
    col as f64 + 0.5 - sil.centre_col
}

/// The flank fits over the window `[FIT_INNER, FIT_OUTER] R` (left, right).
fn flanks(sil: &Silhouette, r_px: f64, top_row: &[Option<usize>]) -> [Option<FlankLine>; 2] {
    let p = sil.pixel_m;
    let (lo, hi) = (
        FIT_INNER * r_px - EDGE_TOL_PX,
        FIT_OUTER * r_px + EDGE_TOL_PX,
    );
    let mut left: Vec<(f64, f64)> = Vec::new();
    let mut right: Vec<(f64, f64)> = Vec::new();
    for (col, top) in top_row.iter().enumerate() {
        let Some(row) = *top else { continue };
        let off = offset(sil, col);
        let a = off.abs();
        if a < lo || a > hi {
            continue;
        }
        let sample = (a * p, (sil.base_row - row) as f64 * p);
        if off < 0.0 {
            left.push(sample);
        } else if off > 0.0 {
            right.push(sample);
        }
    }
    let window = (FIT_INNER * r_px * p, FIT_OUTER * r_px * p);
    [flank_line(&left, window), flank_line(&right, window)]
}

/// Least-squares line `z = a + b x` through `(x, z)` samples, `None` for fewer than 3
/// samples or no spread in x.
fn flank_line(samples: &[(f64, f64)], (from_m, to_m): (f64, f64)) -> Option<FlankLine> {
    if samples.len() < 3 {
        return None;
    }
    let n = samples.len() as f64;
    let mx = samples.iter().map(|s| s.0).sum::<f64>() / n;
    let mz = samples.iter().map(|s| s.1).sum::<f64>() / n;
    let (mut sxx, mut sxz) = (0.0, 0.0);
    for &(x, z) in samples {
        sxx += (x - mx) * (x - mx);
        sxz += (x - mx) * (z - mz);
    }
    if sxx <= 0.0 {
        return None;
    }
    let b = sxz / sxx;
    Some(FlankLine {
        a_m: mz - b * mx,
        b,
        from_m,
        to_m,
    })
}
