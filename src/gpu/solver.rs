//! `GpuSolver`: the DEM step as a list of labelled compute passes over GPU-resident state;
//! this file holds the solver's state, its set-up from a CPU state, and the stage changes.
//!
//! One step: `kick_drift` (which marks the neighbour list stale when a particle moved half
//! the skin), `count_cells`, `scan_cells`, `scatter`, `sort_cells`, `build_list` (these five
//! return at once unless the list is stale), `forces`, `kick_heat`: the same passes as the
//! CPU `Solver::step`, with a full (not half) neighbour list and each pair evaluated by both
//! of its particles. Hundreds of steps are encoded per submission (`step.rs`); after a batch
//! only `Scalars` (32 bytes) come back (`readback.rs`). Stage changes (releasing the
//! cylinder) rewrite the small wall buffer between batches.
//!
//! Set-up (`from_state`): the domain and its encoding (`domain.rs`), the host state packed
//! (`packing.rs`), the buffers sized in one place (`buffers.rs`), the pipelines
//! (`pipelines.rs`) and the reorder kernel (`reorder.rs`).
//!
//! Positions are 32-bit fixed point around the domain centre, `unit_m` = L / 2^30 with L the
//! domain half-size rounded up to a power of two (0.5 m gives 0.47 nm): differences of
//! positions are exact integers, and `v dt` is rounded to the nearest unit, so a creep far
//! below an f32 ulp of the coordinate is kept. Everything else is f32.

use anyhow::{anyhow, bail};
use glam::DVec3;

use super::buffers::{BufferSizes, Buffers, Contents, STALE_FLAG_OFFSET};
use super::context::GpuContext;
use super::domain::Domain;
use super::layout::*;
use super::packing::{self, Packed};
use super::pipelines::Pipelines;
use super::reorder::Reorder;
use super::state_buffers::StateBuffers;
use crate::physics::walls::scene_cylinder_lift_m;
use crate::physics::Solver;
use crate::scene::SimParams;

pub struct GpuSolver {
    pub ctx: GpuContext,
    pub params: SimParams,
    pub(super) gp: Params,
    pub(super) origin: DVec3,
    pub unit_m: f64,
    pub(super) bufs: Buffers,
    pub(super) pipes: Pipelines,
    pub(super) parity: usize,
    pub(super) walls: Vec<WallGpu>,
    pub(super) props: Vec<Props>,
    pub time_s: f64,
    pub steps: u64,
    pub last: Scalars,
    /// Particles at the start.
    pub(super) n0: usize,
    /// One more than the largest particle id (compaction removes ids, never adds them).
    pub(super) id_count: u32,
    pub(super) removed_before: usize,
    pub(super) reorder: Reorder,
    pub(super) last_reorder_step: u64,
    /// When the cylinder started lifting.
    pub(super) lift_start_s: Option<f64>,
    /// Reorders done (each drops the removed particles and sorts the rest by cell).
    pub reorders: u64,
    /// The largest overlap ratio read back at a batch's end.
    pub peak_overlap_ratio: f64,
}

/// The state's GPU objects: buffers, the step's pipelines, the reorder kernel.
type Objects = (Buffers, Pipelines, Reorder);

/// Make the GPU objects of a packed state; errors in the set-up (a limit this adapter
/// lacks, memory) come back as errors, not as wgpu's default panic.
fn objects(ctx: &GpuContext, sizes: BufferSizes, contents: &Contents) -> anyhow::Result<Objects> {
    let dev = &ctx.device;
    let oom_scope = dev.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation_scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
    let bufs = Buffers::new(dev, sizes, contents);
    // The neighbour list starts stale.
    ctx.queue
        .write_buffer(&bufs.status, STALE_FLAG_OFFSET, bytemuck::bytes_of(&1u32));
    let pipes = Pipelines::new(dev, &bufs);
    let reorder = Reorder::new(dev, &sizes);
    if let Some(e) = pollster::block_on(validation_scope.pop()) {
        bail!(
            "the GPU rejected the solver's setup on {}: {e}",
            ctx.info.name
        );
    }
    if let Some(e) = pollster::block_on(oom_scope.pop()) {
        bail!(
            "the GPU ran out of memory for {} particles: {e}",
            sizes.entries
        );
    }
    Ok((bufs, pipes, reorder))
}

impl GpuSolver {
    /// Build on `ctx` from a scene: the initial state is the CPU solver's (same fill).
    pub fn new(ctx: GpuContext, params: SimParams) -> anyhow::Result<Self> {
        let cpu = Solver::new(params.clone()).map_err(|e| anyhow!("fill: {e}"))?;
        Self::from_state(ctx, &cpu)
    }

    /// Upload the state of a CPU solver (particles, clock, walls, contact histories).
    pub fn from_state(ctx: GpuContext, cpu: &Solver) -> anyhow::Result<Self> {
        let params = cpu.params.clone();
        let parts = &cpu.particles;
        let n = parts.len();
        if n == 0 {
            bail!("no particles");
        }
        let domain = Domain::new(&params, parts)?;
        let fixed = domain.fixed;
        let gp = domain.uniform(&params, n, cpu.max_step_m());
        let mut packed = Packed::particles(parts, &fixed, &params, n);
        // Contact histories of the CPU state, in the canonical springs of each pair.
        let contacts = cpu.nb.pairs(parts);
        packed.add_contacts(contacts.iter().map(|(a, b, c)| (*a, *b, c)), |id| {
            cpu.index_of(id)
        });
        packed.add_wall_contacts(&cpu.wall_contacts);
        let (force, torque) = packing::loads(&cpu.loads);
        let pairs = packing::pairs(&params);
        let walls = packing::walls(
            &params,
            &cpu.wall_active,
            cpu.lift_start_s,
            cpu.time_s,
            &fixed,
        );
        let sizes = BufferSizes::new(
            n,
            packed.wall_stride,
            domain.ncell,
            pairs.len(),
            walls.len(),
        );
        sizes.check(n, &ctx.limits)?;
        let contents = Contents {
            gp: &gp,
            packed: &packed,
            force: &force,
            torque: &torque,
            pairs: &pairs,
            walls: &walls,
        };
        let (bufs, pipes, reorder) = objects(&ctx, sizes, &contents)?;
        // cell_count starts zeroed (a new buffer); sort_cells zeroes it after every rebuild.
        let mut s = GpuSolver {
            ctx,
            params,
            gp,
            origin: fixed.origin,
            unit_m: fixed.unit_m,
            bufs,
            pipes,
            parity: 0,
            walls,
            props: packed.props,
            time_s: cpu.time_s,
            steps: cpu.steps,
            last: Scalars::default(),
            n0: n,
            id_count: parts.iter().map(|p| p.id + 1).max().unwrap_or(1),
            removed_before: cpu.removed,
            reorder,
            last_reorder_step: cpu.steps,
            lift_start_s: cpu.lift_start_s,
            reorders: 0,
            peak_overlap_ratio: 0.0,
        };
        s.read_scalars()?;
        Ok(s)
    }

    /// Write the step's uniform (after a change of `gp`).
    pub(super) fn write_params(&self) {
        self.ctx
            .queue
            .write_buffer(&self.bufs.params, 0, bytemuck::bytes_of(&self.gp));
    }

    /// Conduct heat from now on, or stop (`physics.heat_stages`): the heat flag of the
    /// parameters uniform; off, the kernels skip the conductance and the temperature update.
    pub fn set_heat(&mut self, on: bool) {
        self.params.heat = on;
        if on {
            self.gp.flags |= FLAG_HEAT;
        } else {
            self.gp.flags &= !FLAG_HEAT;
        }
        self.write_params();
    }

    /// Remove the cylinder, or start lifting it (a wall flag; the buffer is 64 bytes a wall;
    /// while lifting, the GPU raises it each step).
    pub fn release_cylinder(&mut self) {
        if let Some(c) = self.params.cylinder_wall {
            let w = &mut self.walls[c];
            if w.normal[3] > 0.0 {
                w.flags |= W_LIFTING;
                self.lift_start_s = Some(self.time_s);
            } else {
                w.flags &= !W_ACTIVE;
            }
            let off = self.bufs.sizes.wall_offset(c);
            self.ctx
                .queue
                .write_buffer(&self.bufs.walls, off, bytemuck::bytes_of(&self.walls[c]));
        }
    }

    /// Hertz contact duration of two of the smallest particles at `v` m/s.
    pub fn hertz_time_s(&self, v: f64) -> f64 {
        let Some(p) = self
            .props
            .iter()
            .min_by(|a, b| a.radius.total_cmp(&b.radius))
        else {
            return f64::INFINITY;
        };
        let pp = self.params.pair(p.material as usize, p.material as usize);
        crate::physics::contact::hertz_impact(
            0.5 * p.mass as f64,
            0.5 * p.radius as f64,
            pp.e_star,
            v,
        )
        .2
    }

    /// Mean mass over all particles created (the host keeps their constants), kg.
    pub fn mean_particle_mass(&self) -> f64 {
        self.props.iter().map(|p| p.mass as f64).sum::<f64>() / self.props.len().max(1) as f64
    }

    pub fn active_count(&self) -> usize {
        self.last.active_count as usize
    }

    pub fn removed(&self) -> usize {
        self.removed_before + self.n0 - self.active_count()
    }

    /// Particles the buffers hold (active or flagged removed since the last reorder).
    pub fn slots_in_use(&self) -> usize {
        self.gp.n as usize
    }

    pub fn kinetic_energy(&self) -> f64 {
        self.last.ke_trans as f64 + self.last.ke_rot as f64
    }

    pub fn translational_kinetic_energy(&self) -> f64 {
        self.last.ke_trans as f64
    }

    pub fn max_overlap_ratio(&self) -> f64 {
        self.last.max_overlap_ratio as f64
    }

    /// Which walls act now.
    pub(super) fn wall_active(&self) -> Vec<bool> {
        self.walls.iter().map(|w| w.flags & W_ACTIVE != 0).collect()
    }

    /// The solver's own buffers for the renderer (nothing is copied).
    pub fn render_source(&self) -> StateBuffers<'_> {
        StateBuffers {
            pos: &self.bufs.pos,
            vel: &self.bufs.vel,
            props: &self.bufs.props,
            flags: &self.bufs.flags,
            temp: &self.bufs.temp,
            slots: &self.bufs.slots[self.parity],
            wall_slots: &self.bufs.wall_slots,
            n: self.gp.n,
            id_count: self.id_count,
            unit_m: self.unit_m,
            origin: self.origin,
            wall_slots_per_particle: self.params.walls.len().max(1) as u32,
            time_s: self.time_s,
            wall_active: self.wall_active(),
            lift_m: scene_cylinder_lift_m(&self.params, self.lift_start_s, self.time_s),
        }
    }
}
