//! The rotating drum's dynamic angle as the run goes (docs/drum.md): once the drum has spun
//! up, an axial silhouette every `drum.frame_every_s` (on the GPU backend the silhouette
//! pass over the solver's own buffers, on the CPU the exact raster), its free surface fitted
//! (`measure::drum::surface`); at the end the steady window's angle, the regime from the
//! Froude number, `drum_frames.csv` and result.json's `drum`.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::log::with_state;
use super::Dem;
use crate::measure::drum_series::DrumSeries;
use crate::measure::{self, drum as dm, Silhouette};
use crate::output;
use crate::render::Studio;
use crate::scene::DrumParams;

/// The axial silhouettes of a turning drum and their free surfaces so far.
pub(super) struct DrumLog {
    drum: DrumParams,
    /// Steps between silhouettes.
    pub every: u64,
    /// When the release started the drum turning, s.
    turning_since: Option<f64>,
    /// Each frame's time (s) and its surface, or why it has none.
    series: DrumSeries,
    /// Where the silhouettes go (`output.silhouettes`), numbered from 0.
    dir: Option<PathBuf>,
    /// One particle diameter, m: the gap bridged under particles in flight.
    gap_m: f64,
    pixel_m: f64,
    /// Where the silhouettes came from: `gpu` or `cpu`.
    from: &'static str,
}

/// result.json's `drum`: the dynamic angle and what it was measured on.
#[derive(Clone, Debug, Serialize)]
pub struct DrumResult {
    pub rpm: f64,
    /// omega^2 R / g.
    pub froude: f64,
    /// The regime the Froude number puts the drum in (`measure::drum::regime`).
    pub regime: dm::Regime,
    /// The steady window's angle, spreads and interface fluctuation.
    pub dynamic: dm::DynamicAngle,
    /// Silhouettes taken after the spin-up, and of them those with no surface to fit.
    pub frames_taken: usize,
    pub frames_without_surface: usize,
    /// `gpu` (the silhouette pass over the solver's buffers) or `cpu` (the exact raster).
    pub silhouettes_from: String,
    /// The frames' surfaces, relative to the output folder.
    pub frames_csv: String,
}

/// The frames' table, beside result.json.
pub const FRAMES_CSV: &str = "drum_frames.csv";
/// The axial silhouettes' folder (`output.silhouettes`).
pub const SILHOUETTES_DIR: &str = "drum_silhouettes";

impl DrumLog {
    /// The drum's log for a run into `out` on `s`, or None without a drum or measuring.
    pub fn open(s: &dyn Dem, out: &Path) -> anyhow::Result<Option<DrumLog>> {
        let p = s.params();
        let Some(drum) = p.drum.filter(|_| p.measure.enabled) else {
            return Ok(None);
        };
        let dir = if p.output.silhouettes {
            let d = out.join(SILHOUETTES_DIR);
            std::fs::create_dir_all(&d)?;
            Some(d)
        } else {
            None
        };
        Ok(Some(DrumLog {
            drum,
            every: ((drum.frame_every_s / p.dt_s).round() as u64).max(1),
            turning_since: None,
            series: DrumSeries::default(),
            dir,
            gap_m: p.max_diameter(),
            pixel_m: p.measure.pixel_m(),
            from: if s.render_state().is_some() {
                "gpu"
            } else {
                "cpu"
            },
        }))
    }

    /// The release: the drum turns from `time_s` on.
    pub fn released(&mut self, time_s: f64) {
        self.turning_since.get_or_insert(time_s);
    }

    /// Take a frame when one is due: the drum spun up and the step on the cadence.
    pub fn frame(&mut self, s: &dyn Dem, studio: Option<&Studio>) -> anyhow::Result<()> {
        let Some(t0) = self.turning_since else {
            return Ok(());
        };
        if !s.steps().is_multiple_of(self.every) || s.time_s() < t0 + self.drum.spin_up_s {
            return Ok(());
        }
        let sil = self.silhouette(s, studio)?;
        if let Some(d) = &self.dir {
            let path = d.join(format!("drum_{:04}.png", self.series.frames.len()));
            measure::write_png(&sil.image, &path)?;
        }
        self.series.push(s.time_s(), &sil, self.gap_m);
        Ok(())
    }

    /// The axial silhouette of the state now: the GPU's pass over its own buffers, or the
    /// exact raster of the CPU's spheres.
    fn silhouette(&self, s: &dyn Dem, studio: Option<&Studio>) -> anyhow::Result<Silhouette> {
        let d = &self.drum;
        match (studio, s.render_state().is_some()) {
            (Some(st), true) => with_state(s, |state| {
                st.drum_silhouette(state, s.params(), self.pixel_m)
            })?,
            _ => Ok(measure::try_rasterise(
                &s.spheres()?,
                d.bottom(),
                2.0 * d.radius_m,
                0.0,
                self.pixel_m,
            )?),
        }
    }

    /// The dynamic angle over the steady frames, with `drum_frames.csv` written into `out`
    /// first (whole), so a run whose angle did not settle leaves its series to look at.
    pub fn finish(&self, out: &Path, gravity: [f64; 3]) -> anyhow::Result<DrumResult> {
        output::write_atomic(&out.join(FRAMES_CSV), self.series.csv().as_bytes())?;
        let d = &self.drum;
        let (taken, none) = (self.series.frames.len(), self.series.without_surface());
        let dynamic = self.series.dynamic_angle(d.radius_m).map_err(|e| {
            anyhow::anyhow!(
                "the drum's dynamic angle: {e} ({taken} frames taken after the spin-up, {none} \
                 without a surface; the series is in {FRAMES_CSV})"
            )
        })?;
        let g = glam::DVec3::from(gravity).length();
        let froude = dm::froude(d.omega_rad_s, d.radius_m, g);
        Ok(DrumResult {
            rpm: d.omega_rad_s * 60.0 / std::f64::consts::TAU,
            froude,
            regime: dm::regime(froude),
            dynamic,
            frames_taken: taken,
            frames_without_surface: none,
            silhouettes_from: self.from.to_string(),
            frames_csv: FRAMES_CSV.to_string(),
        })
    }
}
