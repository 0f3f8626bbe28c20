//! `repose.measure`: a picture of a heap measured and checked as `repose measure` does it,
//! with the same options (`--pixel-mm` as `pixel_mm`, ...), its overlay written when asked
//! for; the printed JSON as the result, a refusal as `MeasureError` with the command line's
//! message.

use std::path::PathBuf;

use pyo3::prelude::*;

use repose::cli::measure::{inspect, overlay, refusal, Printed};
use repose::cli::PictureArgs;

use crate::errors;

/// Measure the picture at `image`; the measurement and its verdict as JSON text, and the
/// warnings.
#[pyfunction]
#[pyo3(signature = (image, base_mm, pixel_mm = None, invert = false, threshold = None, base_row = None, centre_col = None, roi = None, heap_point = None, overlay_path = None))]
#[allow(clippy::too_many_arguments)]
pub fn measure(
    py: Python<'_>,
    image: PathBuf,
    base_mm: f64,
    pixel_mm: Option<f64>,
    invert: bool,
    threshold: Option<u8>,
    base_row: Option<usize>,
    centre_col: Option<f64>,
    roi: Option<[usize; 4]>,
    heap_point: Option<[usize; 2]>,
    overlay_path: Option<PathBuf>,
) -> PyResult<(String, Vec<String>)> {
    let args = PictureArgs {
        pixel_mm,
        invert,
        threshold,
        base_row,
        centre_col,
        roi,
        heap_point,
    };
    py.detach(|| -> anyhow::Result<(String, Vec<String>)> {
        let i = inspect(&image, &args, base_mm)?;
        if let Some(path) = &overlay_path {
            repose::image::write_png(path, &overlay(&i)?)?;
        }
        refusal(&image, &i)?;
        Ok((
            serde_json::to_string(&Printed::of(&i))?,
            i.verdict.warnings.clone(),
        ))
    })
    // Every failure here (the file, an option, the picture refused) is the measurement's.
    .map_err(|e| errors::MeasureError::new_err(format!("{e:#}")))
}
