//! PNG output of silhouettes and measurement of binarised PNG pictures (the files through
//! `image/`, the binarising and the base and centre detection here).

use std::path::Path;

use super::{
    aggregate, check_diameter, check_pixel, measure_silhouette, BinaryImage, HeapMeasurement,
    MeasureError, Silhouette,
};
use crate::image::atomic::write_atomic;
use crate::image::png_io::{self, ReadError};

/// Memory the PNG decoder may allocate, bytes (1 GiB; the png crate's default is 64 MiB,
/// too little for a 16-bit RGBA photograph).
const DECODE_LIMIT_BYTES: usize = 1 << 30;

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
    /// Pixel edge length in the object plane, m (finite, > 0).
    pub pixel_m: f64,
    /// Base diameter D, m (finite, > 0).
    pub base_diameter_m: f64,
    /// `false`: foreground = luminance > `threshold` (bright heap on a dark background, as
    /// [`write_png`] writes); `true`: foreground = luminance <= `threshold` (dark heap).
    pub invert: bool,
    /// Luminance threshold on the 0-255 scale (16-bit samples are divided by 257).
    pub threshold: u8,
    /// Base surface = bottom edge of row `base_row - 1`; `None`: detect (the bottom edge of
    /// the lowest row that holds foreground).
    pub base_row: Option<usize>,
    /// Base centre, pixel units from the left edge of column 0; `None`: detect (see
    /// [`measure_png`]).
    pub centre_col: Option<f64>,
}

/// Read a PNG and binarise it: `true` where the pixel is foreground.
///
/// Any PNG colour type and bit depth is accepted: palette and sub-8-bit grey are expanded to
/// 8 bits, 16-bit samples are scaled to 0-255 by dividing by 257. Luminance is the Rec. 601
/// luma `(299 R + 587 G + 114 B) / 1000` of the stored (gamma-encoded) values, or the grey
/// value itself; alpha is ignored. Only the first frame of an animated PNG is read.
fn read_binary_png(path: &Path, threshold: u8, invert: bool) -> Result<BinaryImage, MeasureError> {
    let info = png_io::read_samples(path, DECODE_LIMIT_BYTES).map_err(|e| match e {
        ReadError::Io(cause) => MeasureError::Io {
            path: path.to_path_buf(),
            cause,
        },
        ReadError::Decode(cause) => MeasureError::PngDecode {
            path: path.to_path_buf(),
            cause,
        },
        e @ ReadError::TooLarge { .. } => MeasureError::UnsupportedPng {
            path: path.to_path_buf(),
            what: e.to_string(),
        },
    })?;
    let (width, height) = (info.width, info.height);
    let samples = info.color_type.samples();
    let bytes_per_sample = match info.bit_depth {
        png::BitDepth::Eight => 1,
        png::BitDepth::Sixteen => 2,
        other => {
            return Err(MeasureError::UnsupportedPng {
                path: path.to_path_buf(),
                what: format!("bit depth {other:?} after expansion"),
            })
        }
    };
    // Sample `i` of a pixel on the 0-255 scale.
    let sample = |px: &[u8], i: usize| -> f64 {
        if bytes_per_sample == 1 {
            px[i] as f64
        } else {
            u16::from_be_bytes([px[2 * i], px[2 * i + 1]]) as f64 / 257.0
        }
    };
    let is_rgb = matches!(info.color_type, png::ColorType::Rgb | png::ColorType::Rgba);
    if !is_rgb
        && !matches!(
            info.color_type,
            png::ColorType::Grayscale | png::ColorType::GrayscaleAlpha
        )
    {
        return Err(MeasureError::UnsupportedPng {
            path: path.to_path_buf(),
            what: format!("colour type {:?} after expansion", info.color_type),
        });
    }
    let px_bytes = samples * bytes_per_sample;
    let t = threshold as f64;
    let mut img = BinaryImage::new(width, height);
    for row in 0..height {
        let line = &info.data[row * info.line_size..row * info.line_size + width * px_bytes];
        for col in 0..width {
            let px = &line[col * px_bytes..(col + 1) * px_bytes];
            let lum = if is_rgb {
                (299.0 * sample(px, 0) + 587.0 * sample(px, 1) + 114.0 * sample(px, 2)) / 1000.0
            } else {
                sample(px, 0)
            };
            let fg = if invert { lum <= t } else { lum > t };
            img.pixels[row * width + col] = fg;
        }
    }
    Ok(img)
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
    check_pixel(opts.pixel_m)?;
    check_diameter(opts.base_diameter_m)?;
    let img = read_binary_png(path, opts.threshold, opts.invert)?;
    let in_file = |e: MeasureError| MeasureError::InFile {
        path: path.to_path_buf(),
        cause: Box::new(e),
    };
    img.validate().map_err(in_file)?;
    let no_fg = || MeasureError::NoForeground {
        path: path.to_path_buf(),
        threshold: opts.threshold,
        invert: opts.invert,
    };
    let w = img.width;
    let row_has_fg = |row: usize| img.pixels[row * w..(row + 1) * w].iter().any(|&v| v);

    let base_row = match opts.base_row {
        Some(b) => b,
        None => {
            (0..img.height)
                .rev()
                .find(|&r| row_has_fg(r))
                .ok_or_else(no_fg)?
                + 1
        }
    };
    if base_row == 0 || base_row > img.height {
        return Err(in_file(MeasureError::BadBaseRow {
            base_row,
            height: img.height,
        }));
    }
    let centre_col = match opts.centre_col {
        Some(c) => c,
        None => {
            let fg_rows: Vec<usize> = (0..base_row).rev().filter(|&r| row_has_fg(r)).collect();
            if fg_rows.is_empty() {
                return Err(no_fg());
            }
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
            (left + right + 1) as f64 / 2.0
        }
    };
    let sil = Silhouette {
        image: img,
        pixel_m: opts.pixel_m,
        base_row,
        centre_col,
    };
    let m = measure_silhouette(&sil, opts.base_diameter_m, 0.0).map_err(in_file)?;
    Ok(aggregate(vec![m], opts.pixel_m, opts.base_diameter_m))
}
