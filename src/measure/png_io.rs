//! PNG output of silhouettes (the file through `image/`).

use std::path::Path;

use super::{BinaryImage, MeasureError};
use crate::image::atomic::write_atomic;
use crate::image::png_io;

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
