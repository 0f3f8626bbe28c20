//! `repose measure`: a picture of a heap measured and checked, its overlay written; and the
//! measuring `repose calibrate --photo` shares.

use std::path::Path;

use serde::Serialize;

use super::{MeasureArgs, PictureArgs};
use crate::render::labels;
use crate::{measure, scene};

/// The measurement options of the picture flags, the base `base_mm` (mm).
fn options(p: &PictureArgs, base_mm: f64) -> measure::PngOptions {
    measure::PngOptions {
        pixel_m: p.pixel_mm.map(scene::mm_to_m),
        base_diameter_m: scene::mm_to_m(base_mm),
        invert: p.invert,
        threshold: p.threshold,
        base_row: p.base_row,
        centre_col: p.centre_col,
        roi: p.roi,
        heap_point: p.heap_point.map(|[x, y]| (x, y)),
    }
}

/// A value as the user may have written it: plain, or in exponent form past 1e9 (not the
/// 309 digits of 1e308).
fn shown(v: f64) -> String {
    if v.is_finite() && v.abs() >= 1e9 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Look at the picture at `path`, the measurement's own refusals of its options named by
/// the flags they came from (`--pixel-mm`, `--base-mm`).
pub fn inspect(path: &Path, p: &PictureArgs, base_mm: f64) -> anyhow::Result<measure::Inspection> {
    let max_px_mm = measure::picture::MAX_PIXEL_M * 1e3;
    let max_base_mm = measure::picture::MAX_BASE_M * 1e3;
    measure::inspect_picture(path, &options(p, base_mm)).map_err(|e| match e {
        measure::MeasureError::BadPixelSize(_) => anyhow::anyhow!(
            "--pixel-mm {}: must be a length in mm, finite, > 0 and at most {max_px_mm}",
            shown(p.pixel_mm.unwrap_or(f64::NAN))
        ),
        measure::MeasureError::BadBaseDiameter(_) => anyhow::anyhow!(
            "--base-mm {}: must be a length in mm, finite, > 0 and at most {max_base_mm}",
            shown(base_mm)
        ),
        e => e.into(),
    })
}

/// The picture measured, or its refusal as the error (for `calibrate --photo`).
pub fn measure_picture(
    path: &Path,
    p: &PictureArgs,
    base_mm: f64,
) -> anyhow::Result<measure::Inspection> {
    let i = inspect(path, p, base_mm)?;
    refusal(path, &i)?;
    for w in &i.verdict.warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok(i)
}

/// The overlay of an inspection, the verdict written on it.
pub fn overlay(i: &measure::Inspection) -> anyhow::Result<crate::image::Rgba> {
    let mut img = measure::overlay::overlay(
        &i.picture,
        i.silhouette.as_ref(),
        i.measurement.as_ref(),
        i.foot,
    )?;
    let v = &i.verdict;
    let mut lines = vec![match (&i.measurement, v.reason.as_deref()) {
        (_, Some(why)) => format!("refused: {why}"),
        (Some(m), None) => format!(
            "{}: equal-area {:.2} deg, profile {}",
            v.status,
            m.angle_deg,
            m.angle_profile_deg
                .map_or("none".into(), |p| format!("{p:.2} deg"))
        ),
        (None, None) => v.status.to_string(),
    }];
    lines.extend(v.checks.iter().map(|c| c.line()));
    let px = labels::label_px(img.height).min(16.0);
    let step = (px * 1.25).ceil() as i32;
    // A dark band behind the text, so it reads on a light ground too.
    let wide = lines
        .iter()
        .map(|l| labels::text_size(l, px).0)
        .max()
        .unwrap_or(0);
    for y in 0..(2 + lines.len() as i32 * step).min(img.height as i32) {
        for x in 0..(wide as i32 + 8).min(img.width as i32) {
            img.blend(x, y, [0, 0, 0, 255], 0.55);
        }
    }
    for (k, l) in lines.iter().enumerate() {
        let ink = if k == 0 && v.reason.is_some() {
            [255, 80, 80, 255]
        } else {
            [255, 255, 255, 255]
        };
        labels::draw_text(&mut img, 4, 2 + k as i32 * step, px, ink, l);
    }
    Ok(img)
}

/// What `repose measure` prints: the measurement (when there is one) and its verdict.
#[derive(Serialize)]
pub struct Printed<'a> {
    #[serde(flatten)]
    measurement: Option<&'a measure::HeapMeasurement>,
    #[serde(flatten)]
    verdict: &'a measure::Verdict,
}

impl<'a> Printed<'a> {
    /// The measurement of `i` when it was not refused, and its verdict.
    pub fn of(i: &'a measure::Inspection) -> Self {
        Printed {
            measurement: i
                .measurement
                .as_ref()
                .filter(|_| i.verdict.reason.is_none()),
            verdict: &i.verdict,
        }
    }
}

/// The refusal of `i` as `repose measure` ends with it.
pub fn refusal(image: &Path, i: &measure::Inspection) -> anyhow::Result<()> {
    match &i.verdict.reason {
        Some(why) => anyhow::bail!("{}: not a heap to measure: {why}", image.display()),
        None => Ok(()),
    }
}

pub fn measure_cmd(a: MeasureArgs) -> anyhow::Result<()> {
    let overlay_path = measure::overlay::overlay_path(&a.image, a.overlay.as_deref())
        .map_err(anyhow::Error::msg)?;
    let i = inspect(&a.image, &a.picture, a.base_mm)?;
    if let Some(p) = i.plate {
        eprintln!(
            "base             the plate under the heap: rows {} to {}, {} px wide (D across it)",
            p.top_row,
            p.top_row + p.rows - 1,
            p.right + 1 - p.left
        );
    }
    if let Some(t) = i.verdict.camera_tilt_deg {
        eprintln!("camera           {t:.2} deg above the base plane (the angles are corrected)");
    }
    let img = overlay(&i)?;
    match crate::image::write_png(&overlay_path, &img) {
        Ok(()) => eprintln!("overlay          {}", overlay_path.display()),
        // Asked for by name, it must be written; beside the image, a read-only folder only
        // costs the picture, not the measurement.
        Err(e) if a.overlay.is_none() => eprintln!("warning: no overlay: {e:#}"),
        Err(e) => return Err(e),
    }
    for w in &i.verdict.warnings {
        eprintln!("warning: {w}");
    }
    println!("{}", serde_json::to_string_pretty(&Printed::of(&i))?);
    refusal(&a.image, &i)
}
