//! `repose measure`: a picture of a heap measured, its overlay written; and the measuring
//! `repose calibrate --photo` shares.

use std::path::Path;

use super::{MeasureArgs, PictureArgs};
use crate::{measure, scene};

/// Measure the picture at `path`, the measurement's own refusals named by the flags they
/// came from (`--pixel-mm`, `--base-mm`).
pub fn measure_picture(
    path: &Path,
    p: &PictureArgs,
    base_mm: f64,
    base_row: Option<usize>,
    centre_col: Option<f64>,
) -> anyhow::Result<measure::MeasuredPicture> {
    measure::measure_picture(
        path,
        &measure::PngOptions {
            pixel_m: p.pixel_mm.map(scene::mm_to_m),
            base_diameter_m: scene::mm_to_m(base_mm),
            invert: p.invert,
            threshold: p.threshold,
            base_row,
            centre_col,
        },
    )
    .map_err(|e| match e {
        measure::MeasureError::BadPixelSize(_) => anyhow::anyhow!(
            "--pixel-mm {}: must be a length in mm, finite and > 0",
            p.pixel_mm.unwrap_or(f64::NAN)
        ),
        measure::MeasureError::BadBaseDiameter(_) => {
            anyhow::anyhow!("--base-mm {base_mm}: must be a length in mm, finite and > 0")
        }
        e => e.into(),
    })
}

pub fn measure_cmd(a: MeasureArgs) -> anyhow::Result<()> {
    let measured = measure_picture(&a.image, &a.picture, a.base_mm, a.base_row, a.centre_col)?;
    let m = &measured.measurement;
    if let Some(p) = measured.plate {
        eprintln!(
            "base             the plate under the heap: rows {} to {}, {} px wide (D across it)",
            p.top_row,
            p.top_row + p.rows - 1,
            p.right + 1 - p.left
        );
    }
    let overlay = a.overlay.clone().unwrap_or_else(|| {
        let stem = a.image.file_stem().unwrap_or_default().to_string_lossy();
        a.image.with_file_name(format!("{stem}.measured.png"))
    });
    let img = measure::overlay::overlay(&measured.picture, &measured.silhouette, m)?;
    match crate::image::write_png(&overlay, &img) {
        Ok(()) => eprintln!("overlay          {}", overlay.display()),
        // Asked for by name, it must be written; beside the image, a read-only folder only
        // costs the picture, not the measurement.
        Err(e) if a.overlay.is_none() => eprintln!("warning: no overlay: {e:#}"),
        Err(e) => return Err(e),
    }
    println!("{}", serde_json::to_string_pretty(m)?);
    Ok(())
}
