//! `repose bench`: particle-steps per second, median of repeats. A benchmark, not a test.
//!
//! Cases: the paper-default heap from its settled column (scenes/bench/paper-default-settled.json,
//! the fill stage's checkpoint of `repose run scenes/paper-default.toml`, about 4 contacts
//! per particle: the costliest phase of the run), and a 20,000-particle packing settling in
//! a box from a lattice (scenes/bench/box-20k.toml). With `--sizes`, the box case at each
//! size (the box keeps its 0.2 m x 0.2 m floor and fills upwards). The GPU is timed through
//! whole batches (`advance`), including the scalar readback that ends each one.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use crate::gpu::{GpuContext, GpuSolver};
use crate::physics::Solver;
use crate::scene;
use crate::sim::Dem;

#[derive(Clone, Debug, Serialize)]
pub struct BenchCase {
    pub case: String,
    pub backend: String,
    pub threads: usize,
    pub particles: usize,
    pub steps_per_repeat: u64,
    pub repeats: usize,
    pub contacts_per_particle: f64,
    pub particle_steps_per_s_median: f64,
    pub particle_steps_per_s_min: f64,
    pub particle_steps_per_s_max: f64,
}

/// Run one case: `warmup` untimed steps, then `steps` timed, `repeats` times from fresh.
#[allow(clippy::too_many_arguments)]
pub fn bench_case(
    case: &str,
    scene_file: &Path,
    sets: &[String],
    start: Option<&Path>,
    warmup: u64,
    steps: u64,
    repeats: usize,
    gpu: bool,
) -> anyhow::Result<BenchCase> {
    let (_, params) = scene::load(scene_file, sets)?;
    let start = start.map(crate::output::Checkpoint::load).transpose()?;
    let mut rates = Vec::new();
    let mut n = 0;
    let mut cpp = 0.0;
    let mut backend = String::from("cpu");
    for _ in 0..repeats.max(1) {
        let mut s = Solver::new(params.clone()).map_err(|e| anyhow::anyhow!(e))?;
        if let Some(c) = &start {
            c.restore_into(&mut s)?;
        }
        let mut sim: Box<dyn Dem> = if gpu {
            Box::new(GpuSolver::from_state(GpuContext::new()?, &s)?)
        } else {
            Box::new(s)
        };
        backend = sim.backend();
        sim.advance(warmup)?;
        n = sim.particle_count();
        let t = Instant::now();
        sim.advance(steps)?;
        let el = t.elapsed().as_secs_f64();
        rates.push(n as f64 * steps as f64 / el);
        let c = sim.checkpoint("bench")?;
        cpp = 2.0 * c.contacts.len() as f64 / n as f64;
    }
    rates.sort_by(|a, b| a.partial_cmp(b).unwrap());
    Ok(BenchCase {
        case: case.into(),
        backend,
        threads: rayon::current_num_threads(),
        particles: n,
        steps_per_repeat: steps,
        repeats: rates.len(),
        contacts_per_particle: cpp,
        particle_steps_per_s_median: rates[rates.len() / 2],
        particle_steps_per_s_min: rates[0],
        particle_steps_per_s_max: *rates.last().unwrap(),
    })
}

/// Markdown table of cases.
pub fn table(cases: &[BenchCase]) -> String {
    let mut s = String::from(
        "| case | backend | threads | particles | contacts/particle | particle-steps/s (median) | min | max |\n|---|---|---|---|---|---|---|---|\n",
    );
    for c in cases {
        s += &format!(
            "| {} | {} | {} | {} | {:.2} | {:.3e} | {:.3e} | {:.3e} |\n",
            c.case,
            c.backend,
            c.threads,
            c.particles,
            c.contacts_per_particle,
            c.particle_steps_per_s_median,
            c.particle_steps_per_s_min,
            c.particle_steps_per_s_max
        );
    }
    s
}

/// One timed render step (milliseconds, median of repeats, after one untimed warm-up that
/// compiles the pipelines).
#[derive(Clone, Debug, Serialize)]
pub struct RenderCase {
    pub case: String,
    pub particles: usize,
    pub step: String,
    pub device: String,
    pub repeats: usize,
    pub ms_median: f64,
    pub ms_min: f64,
    pub ms_max: f64,
}

fn time_ms(repeats: usize, mut f: impl FnMut() -> anyhow::Result<()>) -> anyhow::Result<Vec<f64>> {
    f()?;
    let mut v = Vec::new();
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        f()?;
        v.push(t.elapsed().as_secs_f64() * 1e3);
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    Ok(v)
}

/// The renderer's costs on one state: the upload of a host state (what the CPU backend pays
/// per picture), the prepare pass, the GPU silhouette against the exact CPU raster, and the
/// figures at the scene's still size, from the GPU solver's own buffers.
pub fn render_cases(
    case: &str,
    scene_file: &Path,
    start: &Path,
    repeats: usize,
) -> anyhow::Result<Vec<RenderCase>> {
    use crate::render::{Renderer, Uploaded};
    use crate::scene::ViewKind;
    let (_, params) = scene::load(scene_file, &[])?;
    let cp = crate::output::Checkpoint::load(start)?;
    let mut s = Solver::new(params.clone()).map_err(|e| anyhow::anyhow!(e))?;
    cp.restore_into(&mut s)?;
    let g = GpuSolver::from_state(GpuContext::new()?, &s)?;
    let ctx = &g.ctx;
    let device = g.ctx.info.name.clone();
    let r = Renderer::new(ctx)?;
    let n = cp.particles.len();
    let px = params.measure.pixel_mm * 1e-3;
    let mut out = Vec::new();
    let mut push = |step: &str, v: Vec<f64>| {
        out.push(RenderCase {
            case: case.into(),
            particles: n,
            step: step.into(),
            device: device.clone(),
            repeats: v.len(),
            ms_median: v[v.len() / 2],
            ms_min: v[0],
            ms_max: v[v.len() - 1],
        })
    };
    push(
        "upload a host state (CPU backend, per picture)",
        time_ms(repeats, || Uploaded::new(ctx, &cp, &params).map(|_| ()))?,
    );
    push(
        "prepare (id map, extents, ranges)",
        time_ms(repeats, || {
            r.prepare(ctx, g.render_source(), &params).map(|_| ())
        })?,
    );
    let prep = r.prepare(ctx, g.render_source(), &params)?;
    push(
        &format!(
            "silhouette {} mm, GPU pass + readback",
            params.measure.pixel_mm
        ),
        time_ms(repeats, || r.silhouette(ctx, &prep, 0.0, px).map(|_| ()))?,
    );
    let spheres: Vec<[f64; 4]> = cp
        .particles
        .iter()
        .map(|p| [p.pos.x, p.pos.y, p.pos.z, p.radius])
        .collect();
    let (centre, radius) = crate::run::base_disk(&params).unwrap_or(([0.0; 3], 0.02));
    push(
        &format!(
            "silhouette {} mm, exact CPU raster",
            params.measure.pixel_mm
        ),
        time_ms(repeats, || {
            crate::measure::try_rasterise(&spheres, centre, 2.0 * radius, 0.0, px)
                .map(|_| ())
                .map_err(Into::into)
        })?,
    );
    let cfg = &params.render;
    for view in [ViewKind::Shaded, ViewKind::ForceChains] {
        let pic = crate::render::Picture {
            view,
            width: cfg.width,
            height: cfg.height,
            camera: None,
            azimuth_deg: 0.0,
            pixel_m: px,
            title: params.name.clone(),
        };
        push(
            &format!(
                "{} {}x{}, 4x MSAA, labelled",
                view.name(),
                cfg.width,
                cfg.height
            ),
            time_ms(repeats, || r.picture(ctx, &prep, &pic, cfg).map(|_| ()))?,
        );
    }
    Ok(out)
}

/// Markdown table of render cases.
pub fn render_table(cases: &[RenderCase]) -> String {
    let mut s = String::from(
        "| case | particles | step | device | ms (median) | min | max |\n|---|---|---|---|---|---|---|\n",
    );
    for c in cases {
        s += &format!(
            "| {} | {} | {} | {} | {:.2} | {:.2} | {:.2} |\n",
            c.case, c.particles, c.step, c.device, c.ms_median, c.ms_min, c.ms_max
        );
    }
    s
}
