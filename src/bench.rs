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
