//! Angle of repose from a heap's silhouette (docs/procedure.md 2).
//!
//! Pipeline: spheres -> [`rasterise`] (orthographic projection onto a vertical plane, exact
//! pixel-centre coverage) -> [`Silhouette`] -> [`measure_silhouette`] (equal-area angle and
//! flank profile fits) -> [`aggregate`] over several azimuths -> [`HeapMeasurement`].
//! [`measure_heap`] runs the whole chain; [`measure_png`] measures any binarised picture
//! (a photograph of a real heap included) and [`write_png`] stores a silhouette.
//!
//! # Conventions (all lengths in metres, all angles in degrees)
//!
//! * Images are row-major, row 0 at the top, column 0 at the left.
//! * Horizontal image coordinate: the centre of pixel column `col` lies at
//!   `u = (col + 0.5 - centre_col) * pixel_m`, where `centre_col` (pixel units, measured from
//!   the left edge of column 0) is where the base centre sits.
//! * Vertical coordinate: the base surface is the bottom edge of row `base_row - 1`; the centre
//!   of a row `row < base_row` lies at height `z = (base_row - row - 0.5) * pixel_m` above the
//!   base, and the top edge of that row at `(base_row - row) * pixel_m`.
//! * A pixel counts as "within the base footprint" when its centre satisfies `|u| <= D/2`
//!   (compared in pixel units with a tolerance of 1e-9 pixel, so a centre that falls exactly
//!   on the rim by construction is counted despite rounding).
//! * [`rasterise`] puts the base centre on a column boundary (`centre_col` is an integer and
//!   the image is symmetric about it), so pixel centres sit at `u = (k + 0.5) * pixel_m` and
//!   never on `u = 0`.

mod angle;
pub mod base;
pub mod blur;
pub mod body;
pub mod checks;
pub mod drum;
pub mod drum_series;
pub mod ground;
pub mod lammps_dump;
pub mod overlay;
pub mod photo;
pub mod picture;
pub mod plate;
mod png_io;
mod raster;
pub mod segment;
pub mod shading;
pub mod shadow;
pub mod tilt;

use std::path::PathBuf;

use rayon::prelude::*;
use serde::Serialize;

pub use angle::{flank_lines, measure_silhouette, FlankLine};
pub use picture::{
    inspect_picture, measure_picture, measure_png, Inspection, MeasuredPicture, PngOptions, Verdict,
};
pub use png_io::write_png;
pub use raster::{frame, rasterise, try_rasterise, Frame, MAX_PIXELS};

/// A binary image, row-major, row 0 at the top; `true` = covered by a particle.
///
/// `pixels[row * width + col]` is pixel (`col`, `row`); `pixels.len()` must equal
/// `width * height`.
#[derive(Clone, Debug, PartialEq)]
pub struct BinaryImage {
    /// Number of columns (pixels).
    pub width: usize,
    /// Number of rows (pixels).
    pub height: usize,
    /// Row-major pixel values, `true` = covered.
    pub pixels: Vec<bool>,
}

impl BinaryImage {
    /// An all-empty (`false`) image of `width` x `height` pixels.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            pixels: vec![false; width * height],
        }
    }

    /// Row `r`'s first and last covered columns; `None` where it is empty.
    pub fn row_extent(&self, r: usize) -> Option<(usize, usize)> {
        let line = &self.pixels[r * self.width..(r + 1) * self.width];
        Some((
            line.iter().position(|&v| v)?,
            line.iter().rposition(|&v| v)?,
        ))
    }

    /// Value of pixel (`col`, `row`). Panics when the pixel lies outside the image.
    #[inline]
    pub fn get(&self, col: usize, row: usize) -> bool {
        assert!(
            col < self.width && row < self.height,
            "pixel ({col}, {row}) outside {} x {} image",
            self.width,
            self.height
        );
        self.pixels[row * self.width + col]
    }

    /// Set pixel (`col`, `row`) to `v`. Panics when the pixel lies outside the image.
    #[inline]
    pub fn set(&mut self, col: usize, row: usize, v: bool) {
        assert!(
            col < self.width && row < self.height,
            "pixel ({col}, {row}) outside {} x {} image",
            self.width,
            self.height
        );
        self.pixels[row * self.width + col] = v;
    }

    /// Number of covered (`true`) pixels in the whole image.
    pub fn count(&self) -> usize {
        self.pixels.iter().filter(|&&p| p).count()
    }

    /// Check that the image is non-empty and its pixel vector has `width * height` entries.
    pub(crate) fn validate(&self) -> Result<(), MeasureError> {
        if self.width == 0 || self.height == 0 {
            return Err(MeasureError::EmptyImage {
                width: self.width,
                height: self.height,
            });
        }
        if self.width.checked_mul(self.height) != Some(self.pixels.len()) {
            return Err(MeasureError::MalformedImage {
                width: self.width,
                height: self.height,
                len: self.pixels.len(),
            });
        }
        Ok(())
    }
}

/// A silhouette with its geometry.
///
/// `pixel_m` is the pixel edge in metres; the base surface is the bottom edge of row
/// `base_row - 1` (rows `0..base_row` lie above the base; rows `>= base_row`, if any, below
/// it); `centre_col` is the horizontal pixel coordinate (pixel units, may be fractional,
/// measured from the left edge of column 0) of the base centre.
#[derive(Clone, Debug)]
pub struct Silhouette {
    /// The binarised picture (`true` = covered).
    pub image: BinaryImage,
    /// Pixel edge length, m.
    pub pixel_m: f64,
    /// The base surface is the bottom edge of row `base_row - 1` (must be in `1..=height`).
    pub base_row: usize,
    /// Horizontal position of the base centre, pixel units from the left edge of column 0.
    pub centre_col: f64,
}

/// Result of one view (one azimuth).
#[derive(Clone, Debug, Serialize)]
pub struct AzimuthMeasurement {
    /// View azimuth, degrees.
    pub azimuth_deg: f64,
    /// Covered pixels above the base with pixel centre `|u| <= D/2`, times the pixel area, m^2.
    pub area_m2: f64,
    /// Height of the isosceles triangle on base D with the same area, `h = 2A/D`, m.
    pub height_m: f64,
    /// Equal-area angle of repose `atan(4A/D^2)`, degrees.
    pub angle_deg: f64,
    /// Mean of the available flank fits, degrees (`None` when neither flank has >= 3 columns
    /// with material in the 20%-80% radius window).
    pub profile_angle_deg: Option<f64>,
    /// Left flank (`u < 0`) profile angle `atan(-b)`, degrees.
    pub profile_left_deg: Option<f64>,
    /// Right flank (`u > 0`) profile angle `atan(-b)`, degrees.
    pub profile_right_deg: Option<f64>,
}

/// Aggregate over all views of one heap.
#[derive(Clone, Debug, Serialize)]
pub struct HeapMeasurement {
    /// Pixel edge length, m.
    pub pixel_m: f64,
    /// Base diameter D, m.
    pub base_diameter_m: f64,
    /// Per-view results, in azimuth order.
    pub azimuths: Vec<AzimuthMeasurement>,
    /// Mean equal-area angle over the views, degrees (NaN, serialised as `null`, for no view).
    pub angle_deg: f64,
    /// Sample standard deviation (n - 1) of the equal-area angle, degrees; 0 for one view.
    pub angle_spread_deg: f64,
    /// Mean of the available per-view profile angles, degrees.
    pub angle_profile_deg: Option<f64>,
    /// Sample standard deviation (n - 1) of the available profile angles, degrees
    /// (`Some(0.0)` when exactly one view has a profile angle).
    pub angle_profile_spread_deg: Option<f64>,
}

/// Everything that can go wrong while measuring.
#[derive(Debug, thiserror::Error)]
pub enum MeasureError {
    /// The image has no pixels.
    #[error("empty image ({width} x {height} pixels)")]
    EmptyImage {
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
    },
    /// `pixels.len()` differs from `width * height`.
    #[error("malformed image: {len} pixel values for {width} x {height} pixels")]
    MalformedImage {
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
        /// Length of the pixel vector.
        len: usize,
    },
    /// Pixel size not finite or <= 0.
    #[error("pixel size must be finite and > 0 m, got {0}")]
    BadPixelSize(f64),
    /// Base diameter not finite or <= 0.
    #[error("base diameter must be finite and > 0 m, got {0}")]
    BadBaseDiameter(f64),
    /// The base footprint `centre_col +- D/(2 pixel_m)` leaves the image.
    #[error(
        "base of {base_diameter_m} m ({base_px:.2} px) centred at column {centre_col} \
         is wider than the image ({width} px)"
    )]
    BaseWiderThanImage {
        /// Base diameter, m.
        base_diameter_m: f64,
        /// Base diameter, pixels.
        base_px: f64,
        /// Base centre, pixel units.
        centre_col: f64,
        /// Image width, pixels.
        width: usize,
    },
    /// `base_row` outside `1..=height`.
    #[error("base row {base_row} outside 1..={height} (the base is the bottom edge of row base_row - 1)")]
    BadBaseRow {
        /// The offending base row.
        base_row: usize,
        /// Image height, pixels.
        height: usize,
    },
    /// A flag that names pixels the picture does not have (`--roi`, `--heap-point`,
    /// `--centre-col`, `--base-row`): the message names the flag, its value and the range.
    #[error("{path}: {why}")]
    BadFlag {
        /// The picture.
        path: PathBuf,
        /// The flag, its value and what is allowed.
        why: String,
    },
    /// The base centre lies outside the image.
    #[error("base centre at column {centre_col} lies outside the image (columns 0 to {width})")]
    CentreOutside {
        /// Base centre, pixel units.
        centre_col: f64,
        /// Image width, pixels.
        width: usize,
    },
    /// `centre_col` not finite.
    #[error("base centre column must be finite, got {0}")]
    BadCentre(f64),
    /// `measure_heap` asked for zero azimuths.
    #[error("the number of azimuths must be at least 1")]
    NoAzimuths,
    /// A sphere with a non-finite coordinate or a radius <= 0.
    #[error("sphere {index} is not finite or has radius <= 0: {sphere:?}")]
    BadSphere {
        /// Index in the sphere slice.
        index: usize,
        /// Its `[x, y, z, r]`, m.
        sphere: [f64; 4],
    },
    /// Azimuth not finite.
    #[error("azimuth must be finite, got {0} deg")]
    BadAzimuth(f64),
    /// Base centre not finite.
    #[error("base centre must be finite, got {0:?}")]
    BadBaseCentre([f64; 3]),
    /// The raster would exceed [`MAX_PIXELS`].
    #[error(
        "image of {width} x {height} pixels exceeds the limit of {limit} pixels \
         (pixel too small, or a sphere far above the base?)"
    )]
    ImageTooLarge {
        /// Columns.
        width: f64,
        /// Rows.
        height: f64,
        /// The limit, pixels.
        limit: usize,
    },
    /// No foreground pixel where the base row or centre had to be detected.
    #[error(
        "{path}: no heap pixel (threshold {threshold}, the heap taken as the {} side): a blank \
         picture? Cannot detect the base row / centre",
        if *invert { "dark" } else { "bright" }
    )]
    NoForeground {
        /// The PNG file.
        path: PathBuf,
        /// Luminance threshold used.
        threshold: u8,
        /// Whether the foreground was taken as the dark side.
        invert: bool,
    },
    /// A picture that shows no heap to measure (blank, inverted, cut off, two bodies).
    #[error("{path}: not a heap to measure: {why}")]
    NotAHeap {
        /// The picture.
        path: PathBuf,
        /// What is wrong with it.
        why: String,
    },
    /// File system error.
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause (shown in the message, not chained, so it prints once).
        cause: std::io::Error,
    },
    /// PNG encoding error.
    #[error("{path}: cannot encode PNG: {cause}")]
    PngEncode {
        /// The file.
        path: PathBuf,
        /// The cause.
        cause: png::EncodingError,
    },
    /// A picture this module cannot read (a format, a size), or an image too large for PNG.
    #[error("{path}: unsupported image: {what}")]
    UnsupportedPng {
        /// The file.
        path: PathBuf,
        /// What is unsupported.
        what: String,
    },
    /// A measurement error (bad base row, base wider than image, ...) about a given file.
    #[error("{path}: {cause}")]
    InFile {
        /// The file.
        path: PathBuf,
        /// The cause.
        cause: Box<MeasureError>,
    },
}

/// Check a pixel size (m): finite and > 0.
pub(crate) fn check_pixel(pixel_m: f64) -> Result<(), MeasureError> {
    if pixel_m.is_finite() && pixel_m > 0.0 {
        Ok(())
    } else {
        Err(MeasureError::BadPixelSize(pixel_m))
    }
}

/// Check a base diameter (m): finite and > 0.
pub(crate) fn check_diameter(d: f64) -> Result<(), MeasureError> {
    if d.is_finite() && d > 0.0 {
        Ok(())
    } else {
        Err(MeasureError::BadBaseDiameter(d))
    }
}

/// Check a measurement's setting: the pixel, the base diameter and at least one azimuth.
fn check_views(pixel_m: f64, base_diameter_m: f64, azimuths: usize) -> Result<(), MeasureError> {
    check_pixel(pixel_m)?;
    check_diameter(base_diameter_m)?;
    if azimuths == 0 {
        return Err(MeasureError::NoAzimuths);
    }
    Ok(())
}

/// Mean and sample standard deviation (n - 1; 0 for one value). `None` for no values.
pub fn mean_spread(v: &[f64]) -> Option<(f64, f64)> {
    if v.is_empty() {
        return None;
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let spread = if v.len() > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    Some((mean, spread))
}

/// Aggregate per-azimuth results into a [`HeapMeasurement`] (used by [`measure_heap`] and by
/// the PNG path). `pixel_m` and `base_diameter_m` (m) are copied into the result.
///
/// The equal-area angle is averaged over all views (sample standard deviation as the
/// spread, 0 for one view; NaN for an empty `per`); the profile angle over the views that have
/// one (`None` when none has).
pub fn aggregate(
    per: Vec<AzimuthMeasurement>,
    pixel_m: f64,
    base_diameter_m: f64,
) -> HeapMeasurement {
    let angles: Vec<f64> = per.iter().map(|m| m.angle_deg).collect();
    let (angle_deg, angle_spread_deg) = mean_spread(&angles).unwrap_or((f64::NAN, f64::NAN));
    let profiles: Vec<f64> = per.iter().filter_map(|m| m.profile_angle_deg).collect();
    let prof = mean_spread(&profiles);
    HeapMeasurement {
        pixel_m,
        base_diameter_m,
        azimuths: per,
        angle_deg,
        angle_spread_deg,
        angle_profile_deg: prof.map(|p| p.0),
        angle_profile_spread_deg: prof.map(|p| p.1),
    }
}

/// Rasterise at `azimuths` evenly spaced azimuths in [0, 180) degrees (`k * 180 / azimuths`,
/// k = 0..azimuths) and aggregate.
///
/// `spheres` are `[x, y, z, r]` (m), `base_centre` the centre of the base disk's top surface
/// (m), `base_diameter_m` the base diameter D (m), `pixel_m` the pixel edge (m). Returns also
/// the silhouettes (same order as `HeapMeasurement::azimuths`) so the caller can write them as
/// PNG. Views are computed in parallel (rayon).
///
/// Errors: bad pixel size or diameter, zero azimuths, a non-finite base centre, a sphere with
/// a non-finite value or a radius <= 0 (never skipped silently here), or an image larger than
/// [`MAX_PIXELS`].
pub fn measure_heap(
    spheres: &[[f64; 4]],
    base_centre: [f64; 3],
    base_diameter_m: f64,
    azimuths: usize,
    pixel_m: f64,
) -> Result<(HeapMeasurement, Vec<Silhouette>), MeasureError> {
    check_views(pixel_m, base_diameter_m, azimuths)?;
    let az = azimuths_deg(azimuths);
    let sils = rasterise_views(spheres, base_centre, base_diameter_m, &az, pixel_m)?;
    measure_views(&az, sils, pixel_m, base_diameter_m)
}

/// The exact silhouette at each of `azimuths_deg`, in parallel (rayon).
pub fn rasterise_views(
    spheres: &[[f64; 4]],
    base_centre: [f64; 3],
    base_diameter_m: f64,
    azimuths_deg: &[f64],
    pixel_m: f64,
) -> Result<Vec<Silhouette>, MeasureError> {
    azimuths_deg
        .par_iter()
        .map(|&a| try_rasterise(spheres, base_centre, base_diameter_m, a, pixel_m))
        .collect()
}

/// The azimuths of `n` views, evenly spaced in [0, 180) degrees: `k * 180 / n`.
pub fn azimuths_deg(n: usize) -> Vec<f64> {
    (0..n).map(|k| k as f64 * 180.0 / n as f64).collect()
}

/// Each view's silhouette measured (in parallel) and the views aggregated.
fn measure_views(
    azimuths_deg: &[f64],
    sils: Vec<Silhouette>,
    pixel_m: f64,
    base_diameter_m: f64,
) -> Result<(HeapMeasurement, Vec<Silhouette>), MeasureError> {
    let per = sils
        .par_iter()
        .zip(azimuths_deg.par_iter())
        .map(|(sil, &az)| measure_silhouette(sil, base_diameter_m, az))
        .collect::<Result<Vec<_>, MeasureError>>()?;
    Ok((aggregate(per, pixel_m, base_diameter_m), sils))
}

/// A heap measured at the scene's pixel (the measurement and its silhouettes) and at twice
/// the pixel (how far the pixel size still moves the angle).
pub type MeasuredTwice = (HeapMeasurement, Vec<Silhouette>, HeapMeasurement);

/// The one measurement driver (docs/procedure.md 2), whatever makes the silhouettes (the CPU
/// raster or the GPU's render pass): `silhouettes(azimuths_deg, pixel_m)` gives one per
/// azimuth, each is measured and the views aggregated, at `pixel_m` and at twice it.
pub fn measure_twice<E: From<MeasureError>>(
    base_diameter_m: f64,
    azimuths: usize,
    pixel_m: f64,
    mut silhouettes: impl FnMut(&[f64], f64) -> Result<Vec<Silhouette>, E>,
) -> Result<MeasuredTwice, E> {
    check_views(pixel_m, base_diameter_m, azimuths)?;
    let az = azimuths_deg(azimuths);
    let (m, sils) = measure_views(&az, silhouettes(&az, pixel_m)?, pixel_m, base_diameter_m)?;
    let coarse_px = 2.0 * pixel_m;
    let (coarse, _) = measure_views(
        &az,
        silhouettes(&az, coarse_px)?,
        coarse_px,
        base_diameter_m,
    )?;
    Ok((m, sils, coarse))
}
