//! PNG output of silhouettes and measurement of binarised PNG pictures (the files through
//! `image/`, the binarising and the base and centre detection here).

use std::path::Path;

use super::{
    aggregate, check_diameter, check_pixel, measure_silhouette, BinaryImage, HeapMeasurement,
    MeasureError, Silhouette,
};
use crate::image::atomic::write_atomic;
use crate::image::png_io;

/// Fraction of the foreground rows (the lowest ones) whose horizontal extent gives the
/// auto-detected base centre.
const CENTRE_ROWS_FRACTION: f64 = 0.05;

/// Write a silhouette as an 8-bit grayscale PNG (covered = 255 white, empty = 0 black),
/// atomically (`image::atomic`: a temporary file in the same folder, `.<name>.<pid>.<n>.tmp`,
/// flushed, synced and renamed onto `path`, removed on failure). The folder must exist.
///
/// Errors: an empty or malformed image, an image over `u32::MAX` pixels on a side, a path
/// without a file name, and I/O or encoding errors, each naming the path.
pub fn write_png(sil: &BinaryImage, path: &Path) -> Result<(), MeasureError> {
    sil.validate()?;
    let (w, h) = match (u32::try_from(sil.width), u32::try_from(sil.height)) {
        (Ok(w), Ok(h)) => (w, h),
        _ => {
            return Err(MeasureError::UnsupportedPng {
                path: path.to_path_buf(),
                what: format!("{} x {} pixels is too large for PNG", sil.width, sil.height),
            })
        }
    };
    let data: Vec<u8> = sil
        .pixels
        .iter()
        .map(|&v| if v { 255 } else { 0 })
        .collect();
    let bytes = png_io::encode_grey(w, h, &data).map_err(|cause| MeasureError::PngEncode {
        path: path.to_path_buf(),
        cause,
    })?;
    write_atomic(path, &bytes).map_err(|e| MeasureError::Io {
        path: e.path,
        cause: e.cause,
    })
}

/// Options for measuring any binarised image (a photograph of a real heap included).
#[derive(Clone, Debug)]
pub struct PngOptions {
    /// Pixel edge length in the object plane, m (finite, > 0). None: the base diameter over
    /// the width of the heap's foot (a heap that covers its base).
    pub pixel_m: Option<f64>,
    /// Base diameter D, m (finite, > 0).
    pub base_diameter_m: f64,
    /// `true`: the heap is dark, foreground = luminance <= the threshold; `false`: the
    /// heap's side is found from the frame's edges (a bright heap on a dark ground, as
    /// [`write_png`] writes, is foreground = luminance > the threshold).
    pub invert: bool,
    /// Luminance threshold on the 0-255 scale (16-bit samples are divided by 257). None:
    /// 127 for a two-valued picture, Otsu's for a photograph (`photo::binarise`).
    pub threshold: Option<u8>,
    /// Base surface = bottom edge of row `base_row - 1`; `None`: detect (the bottom edge of
    /// the lowest row that holds foreground).
    pub base_row: Option<usize>,
    /// Base centre, pixel units from the left edge of column 0; `None`: detect (see
    /// [`measure_png`]).
    pub centre_col: Option<f64>,
}

/// Measure one binarised picture: read a PNG, binarise, find base and centre, measure.
///
/// Reading: grayscale, RGB, RGBA, grey+alpha or palette, 1 to 16 bits, converted to luminance
/// on the 0-255 scale (Rec. 601 luma of the stored values; 16-bit samples / 257; alpha
/// ignored). Foreground = luminance > `threshold`, or <= `threshold` when `invert`.
///
/// Base surface: `opts.base_row` if given, else the bottom edge of the lowest row that holds
/// foreground (a picture whose bottom rows show the base plate itself needs `base_row`).
///
/// Centre, unless `opts.centre_col` is given: among the rows above the base that hold
/// foreground, take the lowest `k = max(1, ceil(0.05 n))` of them (n = the number of such
/// rows); the centre is the midpoint of their combined horizontal extent, from the left edge
/// of the leftmost foreground pixel to the right edge of the rightmost one,
/// `(left + right + 1) / 2` in pixel units. This is the middle of the heap's foot, which for a
/// heap that covers its base is the base centre.
///
/// Returns the measurement of that one view (`azimuths` has one entry, azimuth 0).
///
/// Errors: bad `pixel_m` or `base_diameter_m` (reported as such, before the file is opened);
/// then, each naming the path: the file cannot be opened or decoded
/// ([`MeasureError::Io`], [`MeasureError::PngDecode`]), no foreground where detection is
/// needed ([`MeasureError::NoForeground`]), and any [`super::measure_silhouette`] error
/// (base row out of range, base wider than the image, ...) wrapped in
/// [`MeasureError::InFile`].
pub fn measure_png(path: &Path, opts: &PngOptions) -> Result<HeapMeasurement, MeasureError> {
    Ok(measure_picture(path, opts)?.measurement)
}

/// A picture measured: the measurement, the silhouette it was taken on and the picture.
pub struct MeasuredPicture {
    pub measurement: HeapMeasurement,
    pub silhouette: Silhouette,
    pub picture: super::photo::Grey,
    /// The plate under the heap, when the base was found as one (a photograph's band of
    /// rows of one extent; `--base-row` turns the search off).
    pub plate: Option<super::plate::Plate>,
}

/// As [`measure_png`], keeping the silhouette and the picture (for the overlay).
pub fn measure_picture(path: &Path, opts: &PngOptions) -> Result<MeasuredPicture, MeasureError> {
    if let Some(p) = opts.pixel_m {
        check_pixel(p)?;
    }
    check_diameter(opts.base_diameter_m)?;
    let grey = super::photo::read_grey(path)?;
    let (img, how) = super::photo::binarise(&grey, opts.threshold, opts.invert.then_some(true))
        .map_err(|why| MeasureError::NotAHeap {
            path: path.to_path_buf(),
            why,
        })?;
    let in_file = |e: MeasureError| MeasureError::InFile {
        path: path.to_path_buf(),
        cause: Box::new(e),
    };
    img.validate().map_err(in_file)?;
    let no_fg = || MeasureError::NoForeground {
        path: path.to_path_buf(),
        threshold: how.threshold,
        invert: how.dark_heap,
    };
    let w = img.width;
    let row_has_fg = |row: usize| img.pixels[row * w..(row + 1) * w].iter().any(|&v| v);

    let lowest = (0..img.height)
        .rev()
        .find(|&r| row_has_fg(r))
        .ok_or_else(no_fg)?;
    // A photograph's plate under the heap is its base (two-valued pictures, the run's own
    // silhouettes, keep their foot).
    let plate = match opts.base_row {
        None if how.photo => super::plate::find_plate(&img, lowest),
        _ => None,
    };
    let base_row = match (opts.base_row, plate) {
        (Some(b), _) => b,
        (None, Some(p)) => p.top_row,
        (None, None) => lowest + 1,
    };
    if base_row == 0 || base_row > img.height {
        return Err(in_file(MeasureError::BadBaseRow {
            base_row,
            height: img.height,
        }));
    }
    // The heap's foot: the combined extent of its lowest rows; or the plate.
    let fg_rows: Vec<usize> = (0..base_row).rev().filter(|&r| row_has_fg(r)).collect();
    let foot = match plate {
        Some(p) => Some((p.left, p.right)),
        None => (!fg_rows.is_empty()).then(|| {
            let k = ((CENTRE_ROWS_FRACTION * fg_rows.len() as f64).ceil() as usize).max(1);
            let (mut left, mut right) = (usize::MAX, 0usize);
            for &r in &fg_rows[..k] {
                let line = &img.pixels[r * w..(r + 1) * w];
                if let Some(l) = line.iter().position(|&v| v) {
                    left = left.min(l);
                }
                if let Some(rt) = line.iter().rposition(|&v| v) {
                    right = right.max(rt);
                }
            }
            (left, right)
        }),
    };
    let centre_col = match (opts.centre_col, foot) {
        (Some(c), _) => c,
        (None, Some((left, right))) => (left + right + 1) as f64 / 2.0,
        (None, None) => return Err(no_fg()),
    };
    // Without a pixel size, the heap's foot is the base: D across its width.
    let pixel_m = match (opts.pixel_m, foot) {
        (Some(p), _) => p,
        (None, Some((left, right))) => opts.base_diameter_m / (right + 1 - left) as f64,
        (None, None) => return Err(no_fg()),
    };
    let sil = Silhouette {
        image: img,
        pixel_m,
        base_row,
        centre_col,
    };
    let m = measure_silhouette(&sil, opts.base_diameter_m, 0.0).map_err(in_file)?;
    Ok(MeasuredPicture {
        measurement: aggregate(vec![m], pixel_m, opts.base_diameter_m),
        silhouette: sil,
        picture: grey,
        plate,
    })
}
