//! A drum's series of frames (docs/drum.md): each frame's free surface or why it has none,
//! the series as `drum_frames.csv`, and the dynamic angle over its steady window. The run's
//! own frames (`run::drum`) and another code's (`repose measure-drum`) go through it alike.

use std::fmt::Write as _;

use super::drum::{self, DrumMeasureError, DynamicAngle, SurfaceFit};
use super::Silhouette;

/// The frames so far: time (s) and surface, or why the frame has none.
#[derive(Clone, Debug, Default)]
pub struct DrumSeries {
    pub frames: Vec<(f64, Result<SurfaceFit, String>)>,
}

/// The CSV's header: one row a frame.
pub const FRAMES_CSV_HEADER: &str =
    "time_s,angle_deg,tilt_deg,height_at_axis_m,residual_rms_m,curvature_per_m,why_none";

impl DrumSeries {
    /// Add the frame at `time_s` (s): the surface of `sil`, bridging gaps under `gap_m` (m,
    /// one particle diameter).
    pub fn push(&mut self, time_s: f64, sil: &Silhouette, gap_m: f64) {
        let fit = drum::surface(sil, gap_m).map_err(|e| e.to_string());
        self.frames.push((time_s, fit));
    }

    /// Frames without a surface.
    pub fn without_surface(&self) -> usize {
        self.frames.iter().filter(|(_, f)| f.is_err()).count()
    }

    /// The series as CSV, a row a frame (an empty angle and the reason for a frame with no
    /// surface).
    pub fn csv(&self) -> String {
        let mut csv = format!("{FRAMES_CSV_HEADER}\n");
        for (t, f) in &self.frames {
            let _ = match f {
                Ok(f) => writeln!(
                    csv,
                    "{t},{},{},{},{},{},",
                    f.angle_deg,
                    f.tilt_deg,
                    f.height_at_axis_m,
                    f.residual_rms_m,
                    f.curvature_per_m
                ),
                Err(e) => writeln!(csv, "{t},,,,,,\"{}\"", e.replace('"', "'")),
            };
        }
        csv
    }

    /// The dynamic angle over the frames with a surface, in a drum of radius `radius_m` (m).
    pub fn dynamic_angle(&self, radius_m: f64) -> Result<DynamicAngle, DrumMeasureError> {
        let (times, fits): (Vec<f64>, Vec<SurfaceFit>) = self
            .frames
            .iter()
            .filter_map(|(t, f)| f.as_ref().ok().map(|f| (*t, f.clone())))
            .unzip();
        drum::dynamic_angle(&fits, &times, radius_m)
    }
}
