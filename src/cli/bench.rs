//! `repose bench`: particle-steps per second, median of repeats, at each thread count with
//! the parallel efficiency. A benchmark, not a test.
//!
//! Cases: `column`, the paper-default heap from its settled column
//! (scenes/bench/paper-default-settled.json, the fill stage's checkpoint of `repose run
//! scenes/paper-default.toml`, about 4 contacts per particle: the costliest phase of the
//! run); `box-20k` and `box-200k`, packings settling in a box from a lattice
//! (scenes/bench/box-20k.toml; other sizes with `--sizes`: the box keeps its 0.2 m x 0.2 m
//! floor and fills upwards). Each CPU row runs on a pool of its thread count. The GPU is
//! timed through whole batches (`advance`), including the scalar readback that ends each
//! one.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use crate::gpu::{GpuContext, GpuSolver};
use crate::physics::Solver;
use crate::run::{Dem, GpuHeap};
use crate::scene;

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
    /// Each repeat's rate in the order run: repeat k of every thread count ran in round
    /// k, side by side.
    pub particle_steps_per_s: Vec<f64>,
    /// Median over rounds of rate / (threads x the same round's 1-thread rate), CPU rows:
    /// each ratio from runs made back to back, so a slow spell of the machine cancels.
    pub parallel_efficiency: Option<f64>,
}

/// A benchmark case: a scene, its overrides, a start state, and how many steps; with
/// `heaps`, that many copies of it as one batch (`repose sweep --batch`).
pub struct Case {
    pub name: String,
    scene: PathBuf,
    sets: Vec<String>,
    start: Option<PathBuf>,
    warmup: u64,
    steps: u64,
    pub heaps: Option<usize>,
}

impl Case {
    /// `column`, `box-20k` or `box-200k`; `steps` is the column's timed steps per repeat.
    pub fn named(name: &str, root: &Path, steps: u64) -> anyhow::Result<Case> {
        match name {
            "column" => Ok(Case {
                name: "paper-default (1,500, settled column)".into(),
                scene: root.join("scenes/paper-default.toml"),
                sets: vec![],
                start: Some(root.join("scenes/bench/paper-default-settled.json")),
                warmup: 200,
                steps,
                heaps: None,
            }),
            "box-20k" => Ok(Case {
                name: "box-20k (20,000, settling)".into(),
                scene: root.join("scenes/bench/box-20k.toml"),
                sets: vec![],
                start: None,
                warmup: 50,
                steps: (steps / 10).max(20),
                heaps: None,
            }),
            "box-200k" => Ok(Case::box_of(200_000, root, steps)),
            _ => anyhow::bail!("--cases {name}: expected column, box-20k or box-200k"),
        }
    }

    /// The box case at `n` particles (the box keeps its 0.2 m x 0.2 m floor and fills
    /// upwards), about 2e7 particle-steps a repeat, at least 10 steps.
    pub fn box_of(n: usize, root: &Path, steps: u64) -> Case {
        Case {
            name: format!("box ({n}, settling)"),
            scene: root.join("scenes/bench/box-20k.toml"),
            sets: vec![format!("fill.count={n}")],
            start: None,
            warmup: 10,
            steps: (2e7 as u64 / n.max(1) as u64).clamp(10, steps),
            heaps: None,
        }
    }

    /// `k` copies of the settled column as one batch: on the GPU one solver over one
    /// domain, on the CPU each copy on one thread, as many at once as there are cores.
    pub fn batch_of(k: usize, root: &Path, steps: u64) -> Case {
        let column = Case::named("column", root, steps).expect("the column case");
        Case {
            name: format!("paper-default settled column, batch of {k}"),
            heaps: Some(k.max(1)),
            ..column
        }
    }
}

/// A case's scene and start state, read once for all its repeats.
pub struct Loaded {
    params: scene::SimParams,
    start: Option<crate::output::Checkpoint>,
}

impl Case {
    pub fn load(&self) -> anyhow::Result<Loaded> {
        let (_, params) = scene::load(&self.scene, &self.sets)?;
        let start = self
            .start
            .as_deref()
            .map(crate::output::Checkpoint::load)
            .transpose()?;
        Ok(Loaded { params, start })
    }
}

/// What one repeat measured.
pub struct Repeat {
    pub particle_steps_per_s: f64,
    pub particles: usize,
    pub contacts_per_particle: f64,
    pub backend: String,
}

/// The case's start state on the CPU.
fn start(loaded: &Loaded) -> anyhow::Result<Solver> {
    let mut s = Solver::new(loaded.params.clone()).map_err(|e| anyhow::anyhow!(e))?;
    if let Some(c) = &loaded.start {
        c.restore_into(&mut s)?;
    }
    Ok(s)
}

/// One repeat of a case on the current rayon pool, from fresh: `warmup` untimed steps,
/// then `steps` timed.
pub fn repeat(case: &Case, loaded: &Loaded, gpu: bool) -> anyhow::Result<Repeat> {
    if let Some(k) = case.heaps {
        return repeat_batch(case, loaded, gpu, k);
    }
    let s = start(loaded)?;
    let mut sim: Box<dyn Dem> = if gpu {
        Box::new(GpuHeap::alone(GpuSolver::from_state(
            GpuContext::new()?,
            &s,
        )?))
    } else {
        Box::new(s)
    };
    sim.advance(case.warmup)?;
    let n = sim.particle_count();
    let t = Instant::now();
    sim.advance(case.steps)?;
    let el = t.elapsed().as_secs_f64();
    let c = sim.checkpoint("bench")?;
    Ok(Repeat {
        particle_steps_per_s: n as f64 * case.steps as f64 / el,
        particles: n,
        contacts_per_particle: 2.0 * c.contacts.len() as f64 / n as f64,
        backend: sim.backend(),
    })
}

/// One repeat of a batch of `k` copies: the GPU steps them as the heaps of one solver
/// (`advance_heaps`, a readback a call, as a sweep's batch); the CPU steps each on a pool
/// of one thread, as many at once as there are cores.
fn repeat_batch(case: &Case, loaded: &Loaded, gpu: bool, k: usize) -> anyhow::Result<Repeat> {
    let one = start(loaded)?;
    let n = one.particles.len() * k;
    let contacts = 2.0 * one.nb.pairs(&one.particles).len() as f64 / one.particles.len() as f64;
    let (el, backend) = if gpu {
        let copies: Vec<&Solver> = (0..k).map(|_| &one).collect();
        let mut g = GpuSolver::from_states(GpuContext::new()?, &copies)?;
        let stopped = |v: Vec<(usize, anyhow::Error)>| match v.into_iter().next() {
            Some((h, e)) => Err(e.context(format!("heap {h}"))),
            None => Ok(()),
        };
        stopped(g.advance_heaps(case.warmup)?)?;
        let t = Instant::now();
        stopped(g.advance_heaps(case.steps)?)?;
        (
            t.elapsed().as_secs_f64(),
            format!("gpu ({})", g.ctx.info.name),
        )
    } else {
        use std::sync::Mutex;
        let copies = (0..k)
            .map(|_| start(loaded).map(Mutex::new))
            .collect::<anyhow::Result<Vec<_>>>()?;
        // Each copy on a pool of one thread; the first copy's stop, if any, is the error.
        let step = |steps: u64| -> anyhow::Result<()> {
            let stop: Mutex<Option<anyhow::Error>> = Mutex::new(None);
            crate::run::batch::in_workers(copies.len(), |i| {
                let mut guard = copies[i].lock().unwrap();
                let s: &mut Solver = &mut guard;
                if let Err(e) = crate::run::batch::one_thread(|| Ok(s.advance(steps)?)) {
                    stop.lock()
                        .unwrap()
                        .get_or_insert(e.context(format!("copy {i}")));
                }
            });
            stop.into_inner().unwrap().map_or(Ok(()), Err)
        };
        step(case.warmup)?;
        let t = Instant::now();
        step(case.steps)?;
        (t.elapsed().as_secs_f64(), "cpu".to_string())
    };
    Ok(Repeat {
        particle_steps_per_s: n as f64 * case.steps as f64 / el,
        particles: n,
        contacts_per_particle: contacts,
        backend,
    })
}

/// The row of one case at one thread count from its repeats (in the order run).
pub fn summarise(case: &Case, threads: usize, runs: &[Repeat]) -> BenchCase {
    let rates: Vec<f64> = runs.iter().map(|r| r.particle_steps_per_s).collect();
    let mut sorted = rates.clone();
    sorted.sort_by(f64::total_cmp);
    let last = runs.last().expect("at least one repeat");
    BenchCase {
        case: case.name.clone(),
        backend: last.backend.clone(),
        threads,
        particles: last.particles,
        steps_per_repeat: case.steps,
        repeats: rates.len(),
        contacts_per_particle: last.contacts_per_particle,
        particle_steps_per_s_median: median(&sorted),
        particle_steps_per_s_min: sorted[0],
        particle_steps_per_s_max: sorted[sorted.len() - 1],
        particle_steps_per_s: rates,
        parallel_efficiency: None,
    }
}

/// The middle of sorted values (the upper middle of an even count).
fn median(sorted: &[f64]) -> f64 {
    sorted[sorted.len() / 2]
}

/// Fill in each CPU row's parallel efficiency against its case's 1-thread row, round by
/// round.
pub fn add_efficiency(rows: &mut [BenchCase]) {
    let one: Vec<(String, Vec<f64>)> = rows
        .iter()
        .filter(|r| r.backend == "cpu" && r.threads == 1)
        .map(|r| (r.case.clone(), r.particle_steps_per_s.clone()))
        .collect();
    for r in rows.iter_mut().filter(|r| r.backend == "cpu") {
        if let Some((_, base)) = one.iter().find(|(c, _)| *c == r.case) {
            let mut e: Vec<f64> = r
                .particle_steps_per_s
                .iter()
                .zip(base)
                .map(|(x, b)| x / (r.threads as f64 * b))
                .collect();
            e.sort_by(f64::total_cmp);
            r.parallel_efficiency = (!e.is_empty()).then(|| median(&e));
        }
    }
}

/// One row of the table (also printed as each case ends).
pub fn row(c: &BenchCase) -> String {
    format!(
        "| {} | {} | {} | {} | {:.2} | {:.3e} | {:.3e} | {:.3e} | {} |",
        c.case,
        c.backend,
        c.threads,
        c.particles,
        c.contacts_per_particle,
        c.particle_steps_per_s_median,
        c.particle_steps_per_s_min,
        c.particle_steps_per_s_max,
        c.parallel_efficiency
            .map_or("".into(), |e| format!("{:.0}%", 100.0 * e))
    )
}

/// Markdown table of cases.
pub fn table(cases: &[BenchCase]) -> String {
    let mut s = String::from(
        "| case | backend | threads | particles | contacts/particle | particle-steps/s (median) | min | max | parallel efficiency |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in cases {
        s += &row(c);
        s += "\n";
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
    let px = params.measure.pixel_m();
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
            r.prepare(ctx, g.render_source(0), &params).map(|_| ())
        })?,
    );
    let prep = r.prepare(ctx, g.render_source(0), &params)?;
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
    let (centre, radius) = params.base_disk().unwrap_or(([0.0; 3], 0.02));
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
