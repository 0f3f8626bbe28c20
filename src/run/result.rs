//! result.json: what a run reports (`RunResult`), with a summary of each stage.

use serde::Serialize;

use super::log::Log;
use super::Dem;
use crate::measure;
use crate::scene::Scene;

/// How one stage ended.
#[derive(Clone, Debug, Serialize)]
pub struct StageSummary {
    pub name: String,
    pub kind: String,
    /// `still` (threshold held), `time_cap`, `duration` or `instant`.
    pub ended_by: String,
    pub start_s: f64,
    pub end_s: f64,
    pub steps: u64,
    pub particles: usize,
    pub kinetic_energy_j: f64,
    /// Heat was conducted in this stage.
    pub heat: bool,
    /// Mean particle temperature at the stage's end, K (heat on in the scene).
    pub mean_temperature_k: Option<f64>,
}

/// result.json.
#[derive(Clone, Debug, Serialize)]
pub struct RunResult {
    pub scene_name: String,
    pub backend: String,
    pub threads: usize,
    pub angle_deg: Option<f64>,
    pub angle_spread_deg: Option<f64>,
    pub angle_profile_deg: Option<f64>,
    pub angle_profile_spread_deg: Option<f64>,
    /// |angle at pixel_mm - angle at 2 pixel_mm|: how far the pixel size still moves it.
    pub angle_pixel_sensitivity_deg: Option<f64>,
    pub azimuths: Vec<measure::AzimuthMeasurement>,
    pub pixel_mm: f64,
    pub base_diameter_mm: Option<f64>,
    pub particles_initial: usize,
    pub particles_final: usize,
    pub particles_removed: usize,
    /// Of those, the ones that left with their centre over the base: through it (the
    /// move-per-step check should keep this 0). None: the backend does not tell (GPU).
    pub lost_through_walls: Option<usize>,
    pub steps: u64,
    pub dt_s: f64,
    pub rayleigh_time_s: f64,
    pub dt_over_rayleigh: f64,
    pub hertz_time_1m_s_s: f64,
    pub sim_time_s: f64,
    pub wall_s: f64,
    /// Particles stepped, summed over the steps (removals counted as they happen).
    pub particle_steps: f64,
    /// `particle_steps` over the time spent stepping (the stages, not the set-up, the
    /// pictures or the measurement), 1/s.
    pub particle_steps_per_s: f64,
    pub max_overlap_ratio: f64,
    /// The largest overlap ratio of the run (`Dem::peak_overlap_ratio`).
    pub peak_overlap_ratio: f64,
    pub kinetic_energy_j: f64,
    pub translational_kinetic_energy_j: f64,
    /// The largest rise of the mechanical energy above its running minimum, sampled every
    /// 100 steps or 0.1 ms of simulated time, whichever is longer, over the energy at the start (`physics::energy`). None: not
    /// known throughout (the GPU, a lifting cylinder).
    pub energy_rise_ratio: Option<f64>,
    /// `energy_rise_ratio` beyond `physics::energy::ENERGY_GAIN_TOLERANCE`: the integrator
    /// made energy.
    pub energy_gain: Option<bool>,
    pub normal_force_clamped: bool,
    pub rolling_resistance: bool,
    pub heat: bool,
    /// `physics.heat_time_scale`: heat times are simulated time x this.
    pub heat_time_scale: f64,
    pub mean_temperature_k: Option<f64>,
    pub stages: Vec<StageSummary>,
    /// Where the measured silhouettes came from: `gpu` (the render pass over the solver's
    /// buffers) or `cpu` (the exact raster).
    pub silhouettes_from: Option<String>,
    /// Pictures written (stills, animated PNGs), relative to the output folder.
    pub renders: Vec<String>,
    /// Video frames written per view.
    pub video_frames: usize,
    /// Run in a batch (`repose sweep --batch`): then `wall_s` is this run's share of the
    /// batch's wall time to the end of its stages plus its own pictures and measurement, and
    /// `particle_steps_per_s` the batch's rate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub batch: Option<BatchShare>,
    /// A drum's dynamic angle (docs/drum.md); then `angle_deg` is its angle and
    /// `angle_spread_deg` its standard deviation over the steady frames.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drum: Option<super::drum::DrumResult>,
    pub scene: Scene,
}

/// A run's part in its batch.
#[derive(Clone, Debug, Serialize)]
pub struct BatchShare {
    /// Runs in the batch.
    pub runs: usize,
    /// This run's share of the batch's particle-steps, by which its wall time is counted.
    pub share: f64,
    /// The batch's wall time from its first start to the end of its last run's stages, s.
    pub batch_wall_s: f64,
    /// The batch's particle-steps over its time stepping, 1/s.
    pub particle_steps_per_s: f64,
}

/// The measurement and where its silhouettes came from (`gpu` or `cpu`).
pub(super) type MeasuredFrom = Option<(measure::MeasuredTwice, &'static str)>;

/// The numbers of result.json a calibration may aim at (`repose calibrate --target
/// FIELD=VALUE`); tests/cli.rs holds them to a run's result.json.
pub const TARGETS: &[&str] = &[
    "angle_deg",
    "angle_spread_deg",
    "angle_profile_deg",
    "angle_profile_spread_deg",
    "angle_pixel_sensitivity_deg",
    "particles_final",
    "particles_removed",
    "kinetic_energy_j",
    "max_overlap_ratio",
    "peak_overlap_ratio",
    "mean_temperature_k",
];

/// The fields of [`TARGETS`] that are angles, degrees: a target of one lies in (0, 90).
pub const ANGLE_TARGETS: &[&str] = &["angle_deg", "angle_profile_deg"];

impl RunResult {
    /// The result of a run that has ended: the solver's final state, the stepping loop's
    /// tallies, the stages, the pictures and the measurement.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        scene: &Scene,
        s: &dyn Dem,
        log: &Log,
        stages: Vec<StageSummary>,
        particles_initial: usize,
        wall_s: f64,
        renders: Vec<String>,
        measured: MeasuredFrom,
    ) -> anyhow::Result<RunResult> {
        let p = s.params();
        let silhouettes_from = measured.as_ref().map(|(_, f)| f.to_string());
        let (heap, sensitivity) = match measured {
            Some(((m, _, coarse), _)) => {
                let sens = (m.angle_deg - coarse.angle_deg).abs();
                (Some(m), Some(sens))
            }
            None => (None, None),
        };
        let mean_temperature_k = if log.heat_scene {
            Some(s.mean_temperature_k()?)
        } else {
            None
        };
        Ok(RunResult {
            scene_name: p.name.clone(),
            backend: s.backend(),
            threads: rayon::current_num_threads(),
            angle_deg: heap.as_ref().map(|h| h.angle_deg),
            angle_spread_deg: heap.as_ref().map(|h| h.angle_spread_deg),
            angle_profile_deg: heap.as_ref().and_then(|h| h.angle_profile_deg),
            angle_profile_spread_deg: heap.as_ref().and_then(|h| h.angle_profile_spread_deg),
            angle_pixel_sensitivity_deg: sensitivity,
            azimuths: heap.map(|h| h.azimuths).unwrap_or_default(),
            pixel_mm: p.measure.pixel_mm,
            base_diameter_mm: p.base_disk().map(|(_, r)| 2e3 * r),
            particles_initial,
            particles_final: s.particle_count(),
            particles_removed: s.removed(),
            lost_through_walls: s.lost_through_walls(),
            steps: s.steps(),
            dt_s: p.dt_s,
            rayleigh_time_s: p.rayleigh_time_s,
            dt_over_rayleigh: p.dt_over_rayleigh(),
            hertz_time_1m_s_s: s.hertz_time_s(1.0),
            sim_time_s: s.time_s(),
            wall_s,
            particle_steps: log.particle_steps,
            particle_steps_per_s: if log.stepping_s > 0.0 {
                log.particle_steps / log.stepping_s
            } else {
                0.0
            },
            max_overlap_ratio: s.max_overlap_ratio(),
            peak_overlap_ratio: s.peak_overlap_ratio(),
            kinetic_energy_j: s.kinetic_energy(),
            translational_kinetic_energy_j: s.translational_kinetic_energy(),
            energy_rise_ratio: log.energy.rise_ratio(),
            energy_gain: log.energy.gained(),
            normal_force_clamped: p.clamp_normal,
            rolling_resistance: p.rolling,
            heat: log.heat_scene,
            heat_time_scale: p.heat_time_scale,
            mean_temperature_k,
            stages,
            silhouettes_from,
            renders,
            video_frames: log.frames,
            batch: None,
            drum: None,
            scene: scene.clone(),
        })
    }
}
