//! What the stepping loop writes as it goes: the trace, the video frames, the ParaView
//! frames, the progress bar, the energy watch and the tally of particle-steps; and one
//! chunk of steps with them.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::control::{Control, Interrupted, Progress, INTERRUPTED_CHECKPOINT};
use super::drum::DrumLog;
use super::Dem;
use crate::output::trace::Trace;
use crate::output::vtk::VtkSeries;
use crate::physics::energy::EnergyWatch;
use crate::render::{State, Studio};

/// Steps between samples of the mechanical energy (at least; after the chunk that reaches
/// them): a sample walks every particle and contact, some 1-2 steps' work, so a step of
/// 0.5 T_R (chunks of 5 steps) would pay 6% for one a chunk and pays 0.3% for one in 100; an
/// energy that the step makes grows over far more steps than that.
pub(super) const ENERGY_EVERY_STEPS: u64 = 100;

/// Simulated time between stillness checks and progress updates, s.
const CHECK_EVERY_S: f64 = 1e-4;

/// The stepping loop's records and cadences.
pub(super) struct Log {
    pub trace: Option<Trace>,
    /// The current stage is one the trace records in.
    pub trace_on: bool,
    pub pb: ProgressBar,
    last: Instant,
    pub particle_steps: f64,
    /// Time spent in the stages' steps, s (not the set-up, pictures or measurement).
    pub stepping_s: f64,
    pub studio: Option<Studio>,
    /// Steps between video frames (0: no video).
    pub frame_every: u64,
    /// Steps between trace records (0: no trace).
    pub trace_every: u64,
    /// ParaView frames (`output.vtk_every_steps`; None: none), and the steps between them.
    pub vtk: Option<VtkSeries>,
    pub vtk_every: u64,
    /// Steps between stillness checks and progress updates ([`CHECK_EVERY_S`]).
    pub check_every: u64,
    out: PathBuf,
    pub frames: usize,
    /// The scene's heat switch, as it was before any stage set it (`physics.heat_stages`
    /// turns conduction on and off stage by stage through the solver's own switch).
    pub heat_scene: bool,
    /// The mechanical energy, sampled after a chunk once [`ENERGY_EVERY_STEPS`] have passed.
    pub energy: EnergyWatch,
    /// The step of the last energy sample.
    energy_at: u64,
    /// The drum's axial silhouettes (None: no drum, or not measured).
    pub drum: Option<DrumLog>,
    /// Watched and stopped from another thread (`RunOptions::control`).
    pub control: Option<Arc<Control>>,
    /// The stage under way, its place in the scene's list.
    pub stage_index: usize,
}

impl Log {
    /// The records of a run into `out`: the renderer when anything is to be rendered or
    /// measured on the GPU (on the GPU solver's device, or on one of its own for the CPU
    /// backend), the trace with its first record, the progress bar, the first video frame.
    pub fn open(
        s: &dyn Dem,
        out: &Path,
        progress: bool,
        control: Option<Arc<Control>>,
    ) -> anyhow::Result<Log> {
        let p = s.params();
        let rc = &p.render;
        let measured = p.heap_setup().is_some() || p.drum.is_some() && p.measure.enabled;
        let gpu_measure = s.gpu_context().is_some() && measured;
        let studio = if !rc.stills.is_empty() || !rc.video.is_empty() || gpu_measure {
            Some(Studio::new(s.gpu_context(), p)?)
        } else {
            None
        };
        let trace_every = p.output.trace_every_steps;
        let mut trace = if trace_every > 0 {
            Some(Trace::create(
                &out.join("trace.csv"),
                p.output.trace_particles.clone(),
                p.output.trace_contacts,
            )?)
        } else {
            None
        };
        let first_traced = p.stages.first().is_some_and(|st| traced(s, st.name()));
        if let Some(t) = trace.as_mut().filter(|_| first_traced) {
            t.record(&s.checkpoint("trace")?)?;
        }
        let pb = if progress {
            let pb = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr_with_hz(4));
            pb.set_style(
                ProgressStyle::with_template("{spinner} {elapsed_precise} {msg}").unwrap(),
            );
            pb
        } else {
            ProgressBar::hidden()
        };
        let mut log = Log {
            trace,
            trace_on: first_traced,
            pb,
            last: Instant::now(),
            particle_steps: 0.0,
            stepping_s: 0.0,
            studio,
            frame_every: if rc.video.is_empty() {
                0
            } else {
                rc.frame_every_steps
            },
            trace_every,
            vtk: if p.output.vtk_every_steps > 0 {
                Some(VtkSeries::create(&out.join(super::folder::VTK_DIR))?)
            } else {
                None
            },
            vtk_every: p.output.vtk_every_steps,
            check_every: ((CHECK_EVERY_S / p.dt_s).round() as u64).max(1),
            out: out.to_path_buf(),
            frames: 0,
            heat_scene: p.heat,
            energy: EnergyWatch::default(),
            energy_at: 0,
            drum: DrumLog::open(s, out)?,
            control,
            stage_index: 0,
        };
        // The energy at the start, which every rise is measured from.
        log.energy.sample(s.mechanical_energy());
        log.energy_at = s.steps();
        log.video_frame(s)?;
        log.vtk_frame(s)?;
        Ok(log)
    }

    /// Write the current state as the next ParaView frame (when the scene asks for them).
    pub fn vtk_frame(&mut self, s: &dyn Dem) -> anyhow::Result<()> {
        if let Some(v) = self.vtk.as_mut() {
            v.frame(&s.checkpoint("vtk")?, s.params())?;
        }
        Ok(())
    }

    /// Render the scene's video views of the current state as the next frame.
    pub fn video_frame(&mut self, s: &dyn Dem) -> anyhow::Result<()> {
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

    /// Steps to the next stop: at most `limit`, and not past the next trace record, video
    /// frame, ParaView frame or drum silhouette.
    pub fn next_chunk(&self, steps: u64, limit: u64) -> u64 {
        next_chunk(
            steps,
            limit,
            &[
                self.trace_every,
                self.frame_every,
                self.vtk_every,
                self.drum.as_ref().map_or(0, |d| d.every),
            ],
        )
    }

    /// Print a line above the progress bar (or on stderr when it is hidden).
    pub fn println(&self, line: String) {
        if self.pb.is_hidden() {
            eprintln!("{line}");
        } else {
            self.pb.println(line);
        }
    }
}

/// The trace records in the stage `name` (`output.trace_stages`; all when not given).
pub(super) fn traced(s: &dyn Dem, name: &str) -> bool {
    s.params()
        .output
        .trace_stages
        .as_ref()
        .is_none_or(|l| l.iter().any(|n| n == name))
}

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
pub(super) fn with_state<R>(s: &dyn Dem, f: impl FnOnce(State<'_>) -> R) -> anyhow::Result<R> {
    match s.render_state() {
        Some((ctx, src)) => Ok(f(State::Gpu(ctx, src))),
        None => {
            let c = s.checkpoint("render")?;
            Ok(f(State::Host(&c)))
        }
    }
}

/// Advance one chunk of steps, then record the trace (when due) and the progress. The outer
/// result is an output failure; the inner one the solver stopping (a blow-up).
pub(super) fn advance_chunk(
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
    if s.steps() - log.energy_at >= ENERGY_EVERY_STEPS {
        log.energy.sample(s.mechanical_energy());
        log.energy_at = s.steps();
    }
    let every = log.trace_every;
    if let Some(t) = log.trace.as_mut().filter(|_| log.trace_on) {
        if every > 0 && s.steps().is_multiple_of(every) {
            t.record(&s.checkpoint("trace")?)?;
        }
    }
    if log.frame_every > 0 && s.steps().is_multiple_of(log.frame_every) {
        log.video_frame(s)?;
    }
    if log.vtk_every > 0 && s.steps().is_multiple_of(log.vtk_every) {
        log.vtk_frame(s)?;
    }
    if let Some(d) = log.drum.as_mut() {
        d.frame(s, log.studio.as_ref())?;
    }
    if log.last.elapsed().as_secs_f64() > 0.25 {
        log.last = Instant::now();
        let rate = (s.steps() - steps0) as f64 / t0.elapsed().as_secs_f64().max(1e-9);
        let ke = s.kinetic_energy();
        log.pb.set_message(format!(
            "stage {stage} | t = {:.4} s | {:.0} steps/s | {} particles | KE {:.3e} J",
            s.time_s(),
            rate,
            s.particle_count(),
            ke
        ));
        log.pb.tick();
        if let Some(c) = &log.control {
            c.publish(Progress {
                stage: stage.to_string(),
                stage_index: log.stage_index,
                stages: s.params().stages.len(),
                time_s: s.time_s(),
                steps: s.steps(),
                particles: s.particle_count(),
                kinetic_energy_j: ke,
                steps_per_s: rate,
            });
        }
    }
    // Asked to stop: the run ends here as a blow-up would, its state kept (`finish`).
    if log.control.as_ref().is_some_and(|c| c.stopped()) || super::control::stopping_all() {
        return Ok(Err(Interrupted {
            stage: stage.to_string(),
            time_s: s.time_s(),
            checkpoint: log.out.join(INTERRUPTED_CHECKPOINT),
        }
        .into()));
    }
    Ok(Ok(()))
}
