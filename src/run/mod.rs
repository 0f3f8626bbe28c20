//! `repose run`: the heap procedure as a stage machine (SPEC section 2) on a solver, then
//! the measurement (SPEC section 3) and result.json.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;

use crate::measure::{self, HeapMeasurement};
use crate::output::{self, trace::Trace};
use crate::physics::energy::EnergyWatch;
use crate::render::{State, Studio};
use crate::scene::{Scene, SimParams, Stage};
mod dem;
pub use dem::Dem;
pub use dem::{make_solver, Backend};

/// How to run.
pub struct RunOptions {
    pub out_dir: PathBuf,
    pub backend: Backend,
    /// Draw a progress bar on stderr (hidden when stderr is not a terminal).
    pub progress: bool,
    /// Print a line on stderr as each stage ends.
    pub stage_lines: bool,
}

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
    pub scene: Scene,
}

/// Run every stage, measure, write the outputs into `opts.out_dir`.
pub fn run(scene: &Scene, params: SimParams, opts: &RunOptions) -> anyhow::Result<RunResult> {
    std::fs::create_dir_all(&opts.out_dir)
        .with_context(|| format!("cannot create {}", opts.out_dir.display()))?;
    if let Some(why) = crate::physics::limits::Margins::of(&params).and_then(|m| m.refusal()) {
        anyhow::bail!("{}: {why}", params.name);
    }
    let wall = Instant::now();
    let mut s = make_solver(params, opts.backend)?;
    let n0 = s.particle_count();
    let out = &opts.out_dir;
    // The scene as run (overrides applied), for `repose render` of the checkpoints.
    let scene_toml = toml::to_string_pretty(scene).context("cannot write the scene as TOML")?;
    output::write_atomic(&out.join("scene.toml"), scene_toml.as_bytes())?;
    // The renderer, when anything is to be rendered or measured on the GPU: on the GPU
    // solver's device, or on one of its own for the CPU backend.
    let rc = &s.params().render;
    let gpu_measure = s.render_state().is_some()
        && s.params().base_disk().is_some()
        && s.params().measure.enabled;
    let studio = if !rc.stills.is_empty() || !rc.video.is_empty() || gpu_measure {
        Some(Studio::new(s.render_state().map(|(c, _)| c), s.params())?)
    } else {
        None
    };
    let frame_every = if rc.video.is_empty() {
        0
    } else {
        rc.frame_every_steps
    };
    let trace_every = s.params().output.trace_every_steps;
    let mut trace = if trace_every > 0 {
        Some(Trace::create(
            &out.join("trace.csv"),
            s.params().output.trace_particles.clone(),
            s.params().output.trace_contacts,
        )?)
    } else {
        None
    };
    let traced = |name: &str| {
        s.params()
            .output
            .trace_stages
            .as_ref()
            .is_none_or(|l| l.iter().any(|n| n == name))
    };
    let first_traced = s
        .params()
        .stages
        .first()
        .is_some_and(|st| traced(st.name()));
    if let Some(t) = trace.as_mut().filter(|_| first_traced) {
        t.record(&s.checkpoint("trace")?)?;
    }
    let pb = if opts.progress {
        let pb = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr_with_hz(4));
        pb.set_style(ProgressStyle::with_template("{spinner} {elapsed_precise} {msg}").unwrap());
        pb
    } else {
        ProgressBar::hidden()
    };
    let dt = s.params().dt_s;
    // Steps between stillness checks and progress updates: 0.1 ms of simulated time.
    let check_every = ((1e-4 / dt).round() as u64).max(1);
    let mut log = Log {
        trace,
        trace_on: first_traced,
        pb,
        last: Instant::now(),
        particle_steps: 0.0,
        studio,
        frame_every,
        out: out.clone(),
        frames: 0,
        energy: EnergyWatch::default(),
        energy_at: 0,
    };
    if s.steps() - log.energy_at >= ENERGY_EVERY_STEPS {
        log.energy.sample(s.mechanical_energy());
        log.energy_at = s.steps();
    }
    log.energy_at = s.steps();
    log.video_frame(s.as_ref())?;
    let mut stepping_s = 0.0;
    let mut stages = Vec::new();
    let stage_list = s.params().stages.clone();
    let mut result: anyhow::Result<()> = Ok(());
    // The scene's heat switch; `physics.heat_stages` turns conduction on only in the stages
    // it names.
    let heat_scene = s.params().heat;
    let heat_stages = s.params().heat_stages.clone();
    'stages: for (k, stage) in stage_list.iter().enumerate() {
        let heat_now = heat_scene
            && heat_stages
                .as_ref()
                .is_none_or(|l| l.iter().any(|n| n == stage.name()));
        if heat_scene {
            s.set_heat(heat_now);
        }
        // The trace records in the stages `output.trace_stages` names, each from its start.
        let trace_on = s
            .params()
            .output
            .trace_stages
            .as_ref()
            .is_none_or(|l| l.iter().any(|n| n == stage.name()));
        if trace_on && !log.trace_on && k > 0 {
            if let Some(t) = log.trace.as_mut() {
                t.record(&s.checkpoint("trace")?)?;
            }
        }
        log.trace_on = trace_on;
        if let Some(st) = log.studio.as_mut().filter(|_| k > 0) {
            st.reframe();
        }
        let start = s.time_s();
        let steps0 = s.steps();
        let t0 = Instant::now();
        let (name, kind, ended_by) = match stage {
            Stage::Release => {
                s.release_cylinder();
                ("release".to_string(), "release", "instant".to_string())
            }
            Stage::Run { name, duration_s } => {
                let total = (duration_s / dt).round() as u64;
                while s.steps() - steps0 < total {
                    let left = total - (s.steps() - steps0);
                    let chunk = next_chunk(
                        s.steps(),
                        left.min(check_every),
                        &[trace_every, frame_every],
                    );
                    if let Err(e) = advance_chunk(s.as_mut(), chunk, &mut log, name, t0, steps0)? {
                        result = Err(e);
                        break 'stages;
                    }
                }
                (name.clone(), "run", "duration".to_string())
            }
            Stage::Settle {
                name,
                max_time_s,
                min_time_s,
                hold_s,
                ke_per_particle_j,
                still_speed_m_s,
            } => {
                let mean_mass = s.mean_particle_mass();
                let threshold =
                    ke_per_particle_j.unwrap_or(0.5 * mean_mass * still_speed_m_s.powi(2));
                let mut still_since: Option<f64> = None;
                let mut since_check = 0;
                let cap_steps = (max_time_s / dt).ceil() as u64;
                let ended = loop {
                    let to_cap = cap_steps.saturating_sub(s.steps() - steps0).max(1);
                    let chunk = next_chunk(
                        s.steps(),
                        (check_every - since_check).min(to_cap),
                        &[trace_every, frame_every],
                    );
                    if let Err(e) = advance_chunk(s.as_mut(), chunk, &mut log, name, t0, steps0)? {
                        result = Err(e);
                        break 'stages;
                    }
                    since_check = (since_check + chunk) % check_every;
                    let elapsed = s.time_s() - start;
                    if since_check == 0 {
                        let ke =
                            s.translational_kinetic_energy() / s.particle_count().max(1) as f64;
                        if ke < threshold {
                            still_since.get_or_insert(s.time_s());
                        } else {
                            still_since = None;
                        }
                        if elapsed >= *min_time_s
                            && still_since.is_some_and(|t| s.time_s() - t >= *hold_s)
                        {
                            break "still";
                        }
                    }
                    if elapsed >= *max_time_s || s.steps() - steps0 >= cap_steps {
                        break "time_cap";
                    }
                };
                (name.clone(), "settle", ended.to_string())
            }
        };
        stepping_s += t0.elapsed().as_secs_f64();
        let summary = StageSummary {
            name: name.clone(),
            kind: kind.to_string(),
            ended_by,
            start_s: start,
            end_s: s.time_s(),
            steps: s.steps() - steps0,
            particles: s.particle_count(),
            kinetic_energy_j: s.kinetic_energy(),
            heat: heat_now,
            mean_temperature_k: if heat_scene {
                Some(s.mean_temperature_k()?)
            } else {
                None
            },
        };
        let line = format!(
            "stage {:<10} ended by {:<8} at t = {:.4} s ({} steps), {} particles, KE {:.3e} J",
            summary.name,
            summary.ended_by,
            summary.end_s,
            summary.steps,
            summary.particles,
            summary.kinetic_energy_j
        );
        if !opts.stage_lines {
        } else if log.pb.is_hidden() {
            eprintln!("{line}");
        } else {
            log.pb.println(line);
        }
        stages.push(summary);
        if s.params().output.checkpoints && kind != "release" {
            output::write_json(
                &out.join(format!("checkpoint_{name}.json")),
                &s.checkpoint(&name)?,
            )?;
        }
    }
    log.pb.finish_and_clear();
    if let Some(t) = log.trace.take() {
        t.finish()?;
    }
    if let Err(e) = result {
        // The video up to the blow-up and the state just before it are kept for diagnosis.
        if let Some(st) = &log.studio {
            st.finish_videos(s.params(), out)?;
        }
        output::write_json(
            &out.join("checkpoint_failed.json"),
            &s.checkpoint("failed")?,
        )?;
        return Err(e);
    }

    // Pictures of the final state, and the videos joined.
    let mut renders = Vec::new();
    // The last frame shows the final state, whatever the cadence.
    if frame_every > 0 && !s.steps().is_multiple_of(frame_every) {
        log.video_frame(s.as_ref())?;
    }
    let studio = log.studio.take();
    if let Some(st) = &studio {
        let p = s.params();
        renders.extend(with_state(s.as_ref(), |state| st.stills(state, p, out))??);
        renders.extend(st.finish_videos(p, out)?);
    }

    // Measurement (SPEC section 3): on the GPU silhouettes when the state is on the GPU,
    // else on the exact CPU raster.
    let measured = match (&studio, s.render_state().is_some()) {
        (Some(st), true) => {
            let p = s.params();
            with_state(s.as_ref(), |state| st.measure(state, p))??.map(|m| (m, "gpu"))
        }
        _ => measure_spheres(s.params(), &s.spheres()?)?.map(|m| (m, "cpu")),
    };
    let silhouettes_from = measured.as_ref().map(|(_, f)| f.to_string());
    let (heap, sensitivity) = match measured.map(|(m, _)| m) {
        Some((m, sils, coarse)) => {
            if s.params().output.silhouettes {
                for (a, sil) in m.azimuths.iter().zip(&sils) {
                    let path = out.join(format!("silhouette_az{:03.0}.png", a.azimuth_deg));
                    measure::write_png(&sil.image, &path)?;
                }
            }
            let sens = (m.angle_deg - coarse.angle_deg).abs();
            (Some(m), Some(sens))
        }
        None => (None, None),
    };
    let wall_s = wall.elapsed().as_secs_f64();
    let p = s.params();
    let res = RunResult {
        scene_name: p.name.clone(),
        backend: s.backend(),
        threads: rayon::current_num_threads(),
        angle_deg: heap.as_ref().map(|h| h.angle_deg),
        angle_spread_deg: heap.as_ref().map(|h| h.angle_spread_deg),
        angle_profile_deg: heap.as_ref().and_then(|h| h.angle_profile_deg),
        angle_profile_spread_deg: heap.as_ref().and_then(|h| h.angle_profile_spread_deg),
        angle_pixel_sensitivity_deg: sensitivity,
        azimuths: heap
            .as_ref()
            .map(|h| h.azimuths.clone())
            .unwrap_or_default(),
        pixel_mm: p.measure.pixel_mm,
        base_diameter_mm: p.base_disk().map(|(_, r)| 2e3 * r),
        particles_initial: n0,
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
        particle_steps_per_s: if stepping_s > 0.0 {
            log.particle_steps / stepping_s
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
        heat: heat_scene,
        heat_time_scale: p.heat_time_scale,
        mean_temperature_k: if heat_scene {
            Some(s.mean_temperature_k()?)
        } else {
            None
        },
        stages,
        silhouettes_from,
        renders: renders
            .iter()
            .map(|f| f.strip_prefix(out).unwrap_or(f).display().to_string())
            .collect(),
        video_frames: log.frames,
        scene: scene.clone(),
    };
    output::write_json(&out.join("result.json"), &res)?;
    Ok(res)
}

/// Steps between samples of the mechanical energy (at least; after the chunk that reaches
/// them): a sample walks every particle and contact, some 1-2 steps' work, so a step of
/// 0.5 T_R (chunks of 5 steps) would pay 6% for one a chunk and pays 0.3% for one in 100; an
/// energy that the step makes grows over far more steps than that.
const ENERGY_EVERY_STEPS: u64 = 100;

/// Steps to the next stop: at most `limit`, and not past the next record of any of the
/// cadences `every` (trace, video frames; 0: none).
fn next_chunk(steps: u64, limit: u64, every: &[u64]) -> u64 {
    every
        .iter()
        .filter(|&&e| e > 0)
        .fold(limit.max(1), |l, &e| l.min(e - steps % e))
}

/// Hand `f` the state for the renderer: the GPU solver's buffers, or a checkpoint of the
/// CPU solver.
fn with_state<R>(s: &dyn Dem, f: impl FnOnce(State<'_>) -> R) -> anyhow::Result<R> {
    match s.render_state() {
        Some((ctx, src)) => Ok(f(State::Gpu(ctx, src))),
        None => {
            let c = s.checkpoint("render")?;
            Ok(f(State::Host(&c)))
        }
    }
}

/// What the stepping loop writes as it goes: the trace, the progress bar, the tally of
/// particle-steps.
struct Log {
    trace: Option<Trace>,
    /// The current stage is one the trace records in.
    trace_on: bool,
    pb: ProgressBar,
    last: Instant,
    particle_steps: f64,
    studio: Option<Studio>,
    /// Steps between video frames (0: no video).
    frame_every: u64,
    out: PathBuf,
    frames: usize,
    /// The mechanical energy, sampled after a chunk once [`ENERGY_EVERY_STEPS`] have passed.
    energy: EnergyWatch,
    /// The step of the last energy sample.
    energy_at: u64,
}

impl Log {
    /// Render the scene's video views of the current state as the next frame.
    fn video_frame(&mut self, s: &dyn Dem) -> anyhow::Result<()> {
        if self.frame_every == 0 {
            return Ok(());
        }
        if let Some(st) = self.studio.as_mut() {
            let out = &self.out;
            with_state(s, |state| st.video_frame(state, s.params(), out))??;
            self.frames += 1;
        }
        Ok(())
    }
}

/// Advance one chunk of steps, then record the trace (when due) and the progress. The outer
/// result is an output failure; the inner one the solver stopping (a blow-up).
fn advance_chunk(
    s: &mut dyn Dem,
    chunk: u64,
    log: &mut Log,
    stage: &str,
    t0: Instant,
    steps0: u64,
) -> anyhow::Result<anyhow::Result<()>> {
    log.particle_steps += (s.particle_count() as u64 * chunk) as f64;
    if let Err(e) = s.advance(chunk) {
        return Ok(Err(e));
    }
    log.energy.sample(s.mechanical_energy());
    let every = s.params().output.trace_every_steps;
    if let Some(t) = log.trace.as_mut().filter(|_| log.trace_on) {
        if every > 0 && s.steps().is_multiple_of(every) {
            t.record(&s.checkpoint("trace")?)?;
        }
    }
    if log.frame_every > 0 && s.steps().is_multiple_of(log.frame_every) {
        log.video_frame(s)?;
    }
    if log.last.elapsed().as_secs_f64() > 0.25 {
        log.last = Instant::now();
        let rate = (s.steps() - steps0) as f64 / t0.elapsed().as_secs_f64().max(1e-9);
        log.pb.set_message(format!(
            "stage {stage} | t = {:.4} s | {:.0} steps/s | {} particles | KE {:.3e} J",
            s.time_s(),
            rate,
            s.particle_count(),
            s.kinetic_energy()
        ));
        log.pb.tick();
    }
    Ok(Ok(()))
}

/// Measure the heap on the base at the scene's azimuths and pixel size, and at twice the
/// pixel size (to report how far the pixel size still moves the angle).
#[allow(clippy::type_complexity)]
pub fn measure_spheres(
    p: &SimParams,
    spheres: &[[f64; 4]],
) -> anyhow::Result<Option<(HeapMeasurement, Vec<measure::Silhouette>, HeapMeasurement)>> {
    let Some((centre, radius)) = p.base_disk() else {
        return Ok(None);
    };
    if !p.measure.enabled {
        return Ok(None);
    }
    // No particle left (all ran off a frictionless base): an empty silhouette, angle 0,
    // which is what the heap is; a run that keeps nothing is a result, not a failure.
    let px = p.measure.pixel_m();
    let (m, sils) = measure::measure_heap(spheres, centre, 2.0 * radius, p.measure.azimuths, px)?;
    let (coarse, _) =
        measure::measure_heap(spheres, centre, 2.0 * radius, p.measure.azimuths, 2.0 * px)?;
    Ok(Some((m, sils, coarse)))
}

/// The default output folder of a scene: renders/<file stem>.
pub fn default_out_dir(scene_path: &Path) -> PathBuf {
    let stem = scene_path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into());
    PathBuf::from("renders").join(stem)
}
