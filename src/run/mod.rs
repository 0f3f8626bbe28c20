//! `repose run`: the heap procedure as a stage machine (docs/procedure.md 1) on a solver, then
//! the measurement (docs/procedure.md 2) and result.json. The stages are in `stages.rs`, what the
//! stepping loop records in `log.rs`, result.json's fields in `result.rs`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;

use crate::measure::{self, MeasuredTwice};
use crate::output;
use crate::scene::{Scene, SimParams};

pub mod batch;
mod check;
mod control;
mod dem;
pub mod drum;
pub mod folder;
mod gpu_heap;
mod lockstep;
mod log;
mod result;
mod stages;
pub use check::{check, Check};
pub use control::{
    clear_stop_all, stop_all, stopping_all, Control, Interrupted, Progress, INTERRUPTED_CHECKPOINT,
};
pub use dem::Dem;
pub use dem::{make_solver, Backend};
pub use gpu_heap::GpuHeap;
use result::MeasuredFrom;
pub use result::{BatchShare, RunResult, StageSummary, ANGLE_TARGETS, TARGETS};

use log::{with_state, Log};

/// How to run.
pub struct RunOptions {
    pub out_dir: PathBuf,
    pub backend: Backend,
    /// Draw a progress bar on stderr (hidden when stderr is not a terminal).
    pub progress: bool,
    /// Print a line on stderr as each stage ends.
    pub stage_lines: bool,
    /// Watched and stopped from another thread ([`Control`]); None: runs to its end.
    pub control: Option<std::sync::Arc<Control>>,
}

/// Call `f` in a thread pool of `n` threads (None: one a core), as `--threads` asks.
pub fn in_pool<R: Send>(n: Option<usize>, f: impl FnOnce() -> R + Send) -> anyhow::Result<R> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = n {
        anyhow::ensure!(n >= 1, "--threads must be at least 1");
        b = b.num_threads(n);
    }
    Ok(b.build()
        .context("cannot start the thread pool")?
        .install(f))
}

/// Run every stage, measure, write the outputs into `opts.out_dir`.
pub fn run(scene: &Scene, params: SimParams, opts: &RunOptions) -> anyhow::Result<RunResult> {
    let mut r = Running::start(scene, params, opts)?;
    for k in 0..r.stage_list.len() {
        if !r.stage(k)? {
            break;
        }
    }
    r.finish(None)
}

/// A run under way, between its phases: started (solver, folder, records), its stages one
/// by one, finished (pictures, measurement, result.json). `run` goes through them in turn;
/// a batch ([`batch`]) takes several runs through each stage together.
pub(crate) struct Running {
    scene: Scene,
    out: PathBuf,
    stage_lines: bool,
    wall: Instant,
    /// The scene's identity, taken before the stages switch heat on and off: what `repose
    /// render` checks against.
    identity: crate::scene::SceneIdentity,
    s: Box<dyn Dem>,
    n0: usize,
    log: Log,
    stages: Vec<StageSummary>,
    pub(crate) stage_list: Vec<crate::scene::Stage>,
    /// The solver's stop (a blow-up), which ends the run after its stage.
    failed: Option<anyhow::Error>,
}

impl Running {
    /// The solver made, the folder set aside and the scene as run written, the records open.
    pub(crate) fn start(
        scene: &Scene,
        params: SimParams,
        opts: &RunOptions,
    ) -> anyhow::Result<Running> {
        Self::start_with(scene, params, opts, |p| make_solver(p, opts.backend))
    }

    /// As [`start`](Self::start), with the solver `make` makes of the parameters (a batch's
    /// view of one heap of its solver).
    pub(crate) fn start_with(
        scene: &Scene,
        params: SimParams,
        opts: &RunOptions,
        make: impl FnOnce(SimParams) -> anyhow::Result<Box<dyn Dem>>,
    ) -> anyhow::Result<Running> {
        std::fs::create_dir_all(&opts.out_dir)
            .with_context(|| format!("cannot create {}", opts.out_dir.display()))?;
        if let Some(why) = check(&params, 1).refusal {
            anyhow::bail!("{}: {why}", params.name);
        }
        let wall = Instant::now();
        let identity = params.identity();
        let s = make(params)?;
        let n0 = s.particle_count();
        let out = opts.out_dir.clone();
        let moved = folder::set_aside(&out)?;
        if moved > 0 && opts.stage_lines {
            eprintln!(
                "{}: the earlier run's {moved} files moved into {}/",
                out.display(),
                folder::PREVIOUS
            );
        }
        // The scene as run (overrides applied), for `repose render` of the checkpoints.
        let scene_toml = toml::to_string_pretty(scene).context("cannot write the scene as TOML")?;
        output::write_atomic(&out.join("scene.toml"), scene_toml.as_bytes())?;
        let log = Log::open(s.as_ref(), &out, opts.progress, opts.control.clone())?;
        let stage_list = s.params().stages.clone();
        Ok(Running {
            scene: scene.clone(),
            out,
            stage_lines: opts.stage_lines,
            wall,
            identity,
            s,
            n0,
            log,
            stages: Vec::new(),
            stage_list,
            failed: None,
        })
    }

    /// Stage `k`, its line, ParaView frame and checkpoint. Ok(false): the solver stopped
    /// (kept for [`finish`](Self::finish)); the error is an output failure.
    pub(crate) fn stage(&mut self, k: usize) -> anyhow::Result<bool> {
        let stage = self.stage_list[k].clone();
        let summary = match stages::run_stage(self.s.as_mut(), k, &stage, &mut self.log)? {
            Ok(summary) => summary,
            Err(e) => {
                self.failed = Some(e);
                return Ok(false);
            }
        };
        if self.stage_lines {
            self.log.println(format!(
                "stage {:<10} ended by {:<8} at t = {:.4} s ({} steps), {} particles, KE {:.3e} J",
                summary.name,
                summary.ended_by,
                summary.end_s,
                summary.steps,
                summary.particles,
                summary.kinetic_energy_j
            ));
        }
        if summary.kind != "release" {
            self.log.vtk_frame(self.s.as_ref())?;
        }
        if self.s.params().output.checkpoints && summary.kind != "release" {
            self.s.checkpoint(&summary.name)?.save(
                &self.out.join(format!("checkpoint_{}.json", summary.name)),
                &self.identity,
            )?;
        }
        self.stages.push(summary);
        Ok(true)
    }

    /// Particles stepped so far, summed over the steps.
    pub(crate) fn particle_steps(&self) -> f64 {
        self.log.particle_steps
    }

    /// The pictures, the measurement and result.json (with the batch's share when run in
    /// one); or the solver's stop, with the video and the state before it kept.
    pub(crate) fn finish(mut self, batch: Option<BatchShare>) -> anyhow::Result<RunResult> {
        let finishing = Instant::now();
        let (s, log, out) = (self.s.as_ref(), &mut self.log, &self.out);
        log.pb.finish_and_clear();
        if let Some(t) = log.trace.take() {
            t.finish()?;
        }
        if let Some(e) = self.failed {
            // The video up to the blow-up (or the stop) and the state then are kept.
            if let Some(st) = &log.studio {
                st.finish_videos(s.params(), out)?;
            }
            let (stage, file) = match e.downcast_ref::<Interrupted>() {
                Some(_) => ("interrupted", INTERRUPTED_CHECKPOINT),
                None => ("failed", "checkpoint_failed.json"),
            };
            s.checkpoint(stage)?.save(&out.join(file), &self.identity)?;
            return Err(e);
        }
        if let Some(c) = log.control.as_ref().filter(|c| c.keeps_state()) {
            // The state as the last stage's checkpoint holds it (nothing steps after it).
            let last = self.stages.iter().rev().find(|st| st.kind != "release");
            c.keep(s.checkpoint(last.map_or("final", |st| st.name.as_str()))?);
        }
        let (renders, measured) = pictures_and_measurement(s, log, out)?;
        let drum = match &log.drum {
            Some(d) => Some(d.finish(out, s.params().gravity)?),
            None => None,
        };
        let mut res = RunResult::new(
            &self.scene,
            s,
            log,
            std::mem::take(&mut self.stages),
            self.n0,
            self.wall.elapsed().as_secs_f64(),
            renders,
            measured,
        )?;
        if let Some(d) = drum {
            // The drum's dynamic angle is the run's angle: what a calibration aims at.
            res.angle_deg = Some(d.dynamic.angle_deg);
            res.angle_spread_deg = Some(d.dynamic.sd_frames_deg);
            res.silhouettes_from = Some(d.silhouettes_from.clone());
            res.drum = Some(d);
        }
        if let Some(b) = batch {
            // Its share of the batch's stepping, and its own pictures and measurement.
            res.wall_s = b.batch_wall_s * b.share + finishing.elapsed().as_secs_f64();
            res.particle_steps_per_s = b.particle_steps_per_s;
            res.threads = 1;
            res.batch = Some(b);
        }
        output::write_json(&out.join("result.json"), &res)?;
        Ok(res)
    }
}

/// The final state's pictures and the videos joined (relative to `out`), then the
/// measurement: on the GPU silhouettes when the state is on the GPU, else on the exact CPU
/// raster; the silhouettes written when the scene asks.
fn pictures_and_measurement(
    s: &dyn Dem,
    log: &mut Log,
    out: &Path,
) -> anyhow::Result<(Vec<String>, MeasuredFrom)> {
    let mut renders = Vec::new();
    // The last frame shows the final state, whatever the cadence.
    if log.frame_every > 0 && !s.steps().is_multiple_of(log.frame_every) {
        log.video_frame(s)?;
    }
    let studio = log.studio.take();
    let p = s.params();
    if let Some(st) = &studio {
        renders.extend(with_state(s, |state| st.stills(state, p, out))??);
        renders.extend(st.finish_videos(p, out)?);
    }
    let measured = match (&studio, s.render_state().is_some()) {
        (Some(st), true) => with_state(s, |state| st.measure(state, p))??.map(|m| (m, "gpu")),
        _ => measure_spheres(p, &s.spheres()?)?.map(|m| (m, "cpu")),
    };
    if let Some(((m, sils, _), _)) = &measured {
        if p.output.silhouettes {
            for (a, sil) in m.azimuths.iter().zip(sils) {
                let path = out.join(format!("silhouette_az{:03.0}.png", a.azimuth_deg));
                measure::write_png(&sil.image, &path)?;
            }
        }
    }
    let renders = renders
        .iter()
        .map(|f| f.strip_prefix(out).unwrap_or(f).display().to_string())
        .collect();
    Ok((renders, measured))
}

/// Measure the heap on the base at the scene's azimuths and pixel size, and at twice the
/// pixel size (to report how far the pixel size still moves the angle).
/// The exact CPU raster through the one driver, `measure::measure_twice`. No particle left
/// (all ran off a frictionless base): an empty silhouette, angle 0, which is what the heap
/// is; a run that keeps nothing is a result, not a failure.
pub fn measure_spheres(
    p: &SimParams,
    spheres: &[[f64; 4]],
) -> anyhow::Result<Option<MeasuredTwice>> {
    let Some(m) = p.heap_setup() else {
        return Ok(None);
    };
    let sils = |az: &[f64], pixel: f64| {
        measure::rasterise_views(spheres, m.base_centre, m.base_diameter_m, az, pixel)
    };
    Ok(Some(measure::measure_twice(
        m.base_diameter_m,
        m.azimuths,
        m.pixel_m,
        sils,
    )?))
}

/// The default output folder of a scene: renders/<file stem>.
pub fn default_out_dir(scene_path: &Path) -> PathBuf {
    let stem = scene_path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into());
    PathBuf::from("renders").join(stem)
}
