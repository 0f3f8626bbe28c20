//! What the stage machine needs of a solver, so that `run` drives the CPU reference and the
//! GPU solver alike. The CPU solver steps one at a time; on the GPU a run is one heap of a
//! GPU solver (`gpu_heap.rs`, a run alone a batch of one), which encodes a whole chunk of
//! steps per call and reads back only its scalars. [`make_solver`] makes either for a
//! [`Backend`].

use crate::gpu::StateBuffers;
use crate::gpu::{GpuContext, GpuSolver};
use crate::output::Checkpoint;
use crate::physics::{Particle, Solver};

use super::gpu_heap::GpuHeap;
use crate::scene::SimParams;

pub trait Dem: Send {
    fn params(&self) -> &SimParams;
    /// `cpu` or `gpu (<adapter>)`.
    fn backend(&self) -> String;
    /// Advance `steps` steps (stops with the blow-up message).
    fn advance(&mut self, steps: u64) -> anyhow::Result<()>;
    fn time_s(&self) -> f64;
    fn steps(&self) -> u64;
    /// Particles in the simulation (not removed).
    fn particle_count(&self) -> usize;
    fn removed(&self) -> usize;
    /// Translation plus rotation, J.
    fn kinetic_energy(&self) -> f64;
    fn translational_kinetic_energy(&self) -> f64;
    fn max_overlap_ratio(&self) -> f64;
    /// The largest overlap ratio since the solver was made: every step's on the CPU, each
    /// batch's last step on the GPU (which reads back only then).
    fn peak_overlap_ratio(&self) -> f64;
    fn hertz_time_s(&self, v: f64) -> f64;
    /// The `release` stage: the cylinder removed or lifting, or the drum turning.
    fn release(&mut self);
    /// Conduct heat, or stop, from now on (`physics.heat_stages`).
    fn set_heat(&mut self, on: bool);
    /// The full state on the host (a copy from the GPU).
    fn checkpoint(&self, stage: &str) -> anyhow::Result<Checkpoint>;
    /// Spheres [x, y, z, r] for the measurement.
    fn spheres(&self) -> anyhow::Result<Vec<[f64; 4]>>;
    /// Mean temperature of the particles, K (from a checkpoint where the state is not on
    /// the host).
    fn mean_temperature_k(&self) -> anyhow::Result<f64> {
        Ok(mean_temperature_k(
            &self.checkpoint("temperature")?.particles,
        ))
    }
    /// Mean mass of the particles, kg (no state copy).
    fn mean_particle_mass(&self) -> f64;
    /// The mechanical energy, J (`physics::energy`); None where the backend does not tell
    /// without a copy of the state (the GPU) or a wall moves.
    fn mechanical_energy(&self) -> Option<f64> {
        None
    }
    /// Particles removed with their centre over the base (through it); None where the
    /// backend does not tell (the GPU).
    fn lost_through_walls(&self) -> Option<usize> {
        None
    }
    /// The device and the state's own buffers, for the renderer (GPU solvers only).
    fn render_state(&self) -> Option<(&GpuContext, StateBuffers<'_>)> {
        None
    }
    /// The device the state lives on (GPU solvers only), which the run's renderer must use
    /// too, even while `render_state` has nothing to hand out (a batch's heap while it steps).
    fn gpu_context(&self) -> Option<&GpuContext> {
        self.render_state().map(|(c, _)| c)
    }
}

impl Dem for Solver {
    fn params(&self) -> &SimParams {
        &self.params
    }
    fn backend(&self) -> String {
        "cpu".into()
    }
    fn advance(&mut self, steps: u64) -> anyhow::Result<()> {
        Ok(Solver::advance(self, steps)?)
    }
    fn time_s(&self) -> f64 {
        self.time_s
    }
    fn steps(&self) -> u64 {
        self.steps
    }
    fn particle_count(&self) -> usize {
        self.particles.len()
    }
    fn removed(&self) -> usize {
        self.removed
    }
    fn mechanical_energy(&self) -> Option<f64> {
        Solver::mechanical_energy(self)
    }
    fn lost_through_walls(&self) -> Option<usize> {
        Some(self.lost_through_walls)
    }
    fn kinetic_energy(&self) -> f64 {
        Solver::kinetic_energy(self)
    }
    fn translational_kinetic_energy(&self) -> f64 {
        Solver::translational_kinetic_energy(self)
    }
    fn max_overlap_ratio(&self) -> f64 {
        self.max_overlap_ratio
    }
    fn peak_overlap_ratio(&self) -> f64 {
        self.peak_overlap_ratio
    }
    fn hertz_time_s(&self, v: f64) -> f64 {
        Solver::hertz_time_s(self, v)
    }
    fn release(&mut self) {
        Solver::release(self)
    }
    fn set_heat(&mut self, on: bool) {
        Solver::set_heat(self, on)
    }
    fn checkpoint(&self, stage: &str) -> anyhow::Result<Checkpoint> {
        Ok(Checkpoint::of(self, stage))
    }
    fn spheres(&self) -> anyhow::Result<Vec<[f64; 4]>> {
        Ok(self
            .particles
            .iter()
            .map(|q| [q.pos.x, q.pos.y, q.pos.z, q.radius])
            .collect())
    }
    fn mean_temperature_k(&self) -> anyhow::Result<f64> {
        Ok(mean_temperature_k(&self.particles))
    }
    fn mean_particle_mass(&self) -> f64 {
        self.particles.iter().map(|p| p.mass).sum::<f64>() / self.particles.len().max(1) as f64
    }
}

/// The mean temperature of `particles`, K.
fn mean_temperature_k(particles: &[Particle]) -> f64 {
    particles.iter().map(|q| q.temp).sum::<f64>() / particles.len().max(1) as f64
}

/// Which solver runs the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    Cpu,
    Gpu,
    /// The GPU when an adapter exists, else the CPU (with a note on stderr).
    Auto,
}

/// Make the solver for a backend.
pub fn make_solver(params: SimParams, backend: Backend) -> anyhow::Result<Box<dyn Dem>> {
    let cpu = |p| -> anyhow::Result<Box<dyn Dem>> {
        Ok(Box::new(
            Solver::new(p).map_err(|e| anyhow::anyhow!("fill: {e}"))?,
        ))
    };
    let gpu = |ctx, p| -> anyhow::Result<Box<dyn Dem>> {
        Ok(Box::new(GpuHeap::alone(GpuSolver::new(ctx, p)?)))
    };
    match backend {
        Backend::Cpu => cpu(params),
        Backend::Gpu => gpu(GpuContext::new()?, params),
        Backend::Auto => match GpuContext::new() {
            Ok(ctx) => gpu(ctx, params),
            Err(e) => {
                eprintln!("note: {e:#}; running on the CPU");
                cpu(params)
            }
        },
    }
}
