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
use super::heaps::{self, Heap};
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
    /// The first heap's parameters: what every heap of the domain shares (the time step,
    /// the physics switches, the stages).
    pub params: SimParams,
    pub(super) gp: Params,
    pub(super) origin: DVec3,
    pub unit_m: f64,
    pub(super) bufs: Buffers,
    pub(super) pipes: Pipelines,
    pub(super) parity: usize,
    /// Every heap's walls, `params.walls.len()` a heap.
    pub(super) walls: Vec<WallGpu>,
    pub(super) props: Vec<Props>,
    /// Steps the domain has taken (by whichever heaps were stepped; each heap's own clock
    /// is its `Heap`'s). The reorder's cadence.
    pub steps: u64,
    /// The heaps of the domain (one for a run alone).
    pub heaps: Vec<Heap>,
    pub(super) reorder: Reorder,
    pub(super) last_reorder_step: u64,
    /// Reorders done (each drops the removed particles and sorts the rest by cell).
    pub reorders: u64,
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

/// What every heap of one domain must share with the first (`heaps::shared_key`).
fn check_shared(first: &SimParams, p: &SimParams) -> anyhow::Result<()> {
    let (a, b) = (heaps::shared_key(first), heaps::shared_key(p));
    if a != b {
        bail!(
            "{} cannot share a GPU domain with {}: the heaps of one domain need the same \
             time step, gravity, physics switches, removal height and walls ({b} against {a})",
            p.name,
            first.name
        );
    }
    Ok(())
}

/// A CPU state's particles, contact histories (in the canonical springs of each pair) and
/// wall histories, positions in `fixed`.
fn pack_heap(cpu: &Solver, fixed: &FixedPoint) -> Packed {
    let parts = &cpu.particles;
    let mut packed = Packed::particles(parts, fixed, &cpu.params, parts.len());
    let contacts = cpu.nb.pairs(parts);
    packed.add_contacts(contacts.iter().map(|(a, b, c)| (*a, *b, c)), |id| {
        cpu.index_of(id)
    });
    packed.add_wall_contacts(&cpu.wall_contacts);
    packed
}

impl GpuSolver {
    /// Build on `ctx` from a scene: the initial state is the CPU solver's (same fill).
    pub fn new(ctx: GpuContext, params: SimParams) -> anyhow::Result<Self> {
        let cpu = Solver::new(params.clone()).map_err(|e| anyhow!("fill: {e}"))?;
        Self::from_state(ctx, &cpu)
    }

    /// Upload the state of a CPU solver (particles, clock, walls, contact histories).
    pub fn from_state(ctx: GpuContext, cpu: &Solver) -> anyhow::Result<Self> {
        Self::from_states(ctx, &[cpu])
    }

    /// Upload several CPU states as the heaps of one domain (a batch), each in its own
    /// place (`heaps::place`); they share the first's time step and physics switches.
    pub fn from_states(ctx: GpuContext, cpus: &[&Solver]) -> anyhow::Result<Self> {
        let Some(first) = cpus.first() else {
            bail!("no heaps");
        };
        let params = first.params.clone();
        for c in cpus {
            if c.particles.is_empty() {
                bail!("no particles");
            }
            check_shared(&params, &c.params)?;
        }
        let (domain, offsets) = heaps::place(cpus)?;
        let fixed = domain.fixed;
        let n: usize = cpus.iter().map(|c| c.particles.len()).sum();
        let max_step = cpus
            .iter()
            .map(|c| c.max_step_m())
            .fold(f64::INFINITY, f64::min);
        let gp = domain.uniform(&params, n, cpus.len(), max_step);
        let mut all: Option<Packed> = None;
        let (mut force, mut torque) = (Vec::new(), Vec::new());
        let (mut pairs, mut walls, mut heap_list) = (Vec::new(), Vec::new(), Vec::new());
        let mut id_base = 0;
        for (h, (cpu, &offset)) in cpus.iter().zip(&offsets).enumerate() {
            let mut packed = pack_heap(cpu, &fixed);
            let id_count = cpu.particles.iter().map(|p| p.id + 1).max().unwrap_or(1);
            packed.into_heap(h as u32, id_base, offset);
            match all.as_mut() {
                Some(a) => a.append(packed),
                None => all = Some(packed),
            }
            let (f, t) = packing::loads(&cpu.loads);
            force.extend(f);
            torque.extend(t);
            pairs.extend(packing::pairs(&cpu.params));
            walls.extend(
                packing::walls(
                    &cpu.params,
                    &cpu.wall_active,
                    cpu.lift_start_s,
                    cpu.time_s,
                    &fixed,
                )
                .into_iter()
                .map(|mut w| {
                    w.point = heaps::shifted(w.point, offset, 1);
                    w
                }),
            );
            heap_list.push(Heap {
                params: cpu.params.clone(),
                offset,
                id_base,
                id_count,
                n0: cpu.particles.len(),
                removed_before: cpu.removed,
                lift_start_s: cpu.lift_start_s,
                time_s: cpu.time_s,
                steps: cpu.steps,
                last: Scalars::default(),
                peak_overlap_ratio: 0.0,
                frozen: false,
                failed: false,
            });
            id_base += id_count;
        }
        let packed = all.expect("at least one heap");
        let heap_gpu: Vec<HeapGpu> = heap_list
            .iter()
            .enumerate()
            .map(|(h, heap)| heaps::entry(h, heap, params.walls.len(), params.pairs.len()))
            .collect();
        let sizes = BufferSizes::new(
            n,
            packed.wall_stride,
            domain.ncell,
            pairs.len(),
            walls.len(),
            heap_list.len(),
        );
        sizes.check(n, &ctx.limits)?;
        let contents = Contents {
            gp: &gp,
            packed: &packed,
            force: &force,
            torque: &torque,
            pairs: &pairs,
            walls: &walls,
            heaps: &heap_gpu,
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
            steps: first.steps,
            heaps: heap_list,
            reorder,
            last_reorder_step: first.steps,
            reorders: 0,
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

    /// Remove heap `h`'s cylinder, or start lifting it, or start turning its drum (a wall
    /// flag; the buffer is 64 bytes a wall; while lifting or turning, the GPU moves it on
    /// each step the heap is not frozen).
    pub fn release(&mut self, h: usize) {
        if let Some(drum) = self.params.drum {
            self.heaps[h].lift_start_s = Some(self.heaps[h].time_s);
            for w in drum.walls {
                let c = h * self.params.walls.len() + w;
                self.walls[c].flags |= W_SPINNING;
                let off = self.bufs.sizes.wall_offset(c);
                self.ctx.queue.write_buffer(
                    &self.bufs.walls,
                    off,
                    bytemuck::bytes_of(&self.walls[c]),
                );
            }
        }
        if let Some(c) = self.params.cylinder_wall {
            let c = h * self.params.walls.len() + c;
            let w = &mut self.walls[c];
            if w.normal[3] > 0.0 {
                w.flags |= W_LIFTING;
                self.heaps[h].lift_start_s = Some(self.heaps[h].time_s);
            } else {
                w.flags &= !W_ACTIVE;
            }
            let off = self.bufs.sizes.wall_offset(c);
            self.ctx
                .queue
                .write_buffer(&self.bufs.walls, off, bytemuck::bytes_of(&self.walls[c]));
        }
    }

    /// Freeze heap `h` (not stepped) or thaw it, from the next step on (a failed heap stays
    /// frozen).
    pub fn set_frozen(&mut self, h: usize, frozen: bool) {
        if self.heaps[h].frozen == frozen {
            return;
        }
        self.heaps[h].frozen = frozen;
        self.write_heap(h);
    }

    /// Heap `h`'s entry of the heaps buffer, written from its host state.
    pub(super) fn write_heap(&self, h: usize) {
        let (nw, np) = (self.params.walls.len(), self.params.pairs.len());
        let entry = heaps::entry(h, &self.heaps[h], nw, np);
        self.ctx.queue.write_buffer(
            &self.bufs.heaps,
            self.bufs.sizes.heap_offset(h),
            bytemuck::bytes_of(&entry),
        );
    }

    /// The props of heap `h`'s entries.
    fn heap_props(&self, h: usize) -> impl Iterator<Item = &Props> {
        self.props.iter().filter(move |p| p.heap as usize == h)
    }

    /// Hertz contact duration of two of heap `h`'s smallest particles at `v` m/s.
    pub fn hertz_time_s(&self, h: usize, v: f64) -> f64 {
        let Some(p) = self
            .heap_props(h)
            .min_by(|a, b| a.radius.total_cmp(&b.radius))
        else {
            return f64::INFINITY;
        };
        let pp = self.heaps[h]
            .params
            .pair(p.material as usize, p.material as usize);
        crate::physics::contact::hertz_impact(
            0.5 * p.mass as f64,
            0.5 * p.radius as f64,
            pp.e_star,
            v,
        )
        .2
    }

    /// Mean mass over heap `h`'s particles in the buffers (the host keeps their
    /// constants), kg.
    pub fn mean_particle_mass(&self, h: usize) -> f64 {
        let (sum, n) = self
            .heap_props(h)
            .fold((0.0, 0usize), |(s, n), p| (s + p.mass as f64, n + 1));
        sum / n.max(1) as f64
    }

    /// Heap `h`'s active particles at the last read-back.
    pub fn active_count(&self, h: usize) -> usize {
        self.heaps[h].last.active_count as usize
    }

    /// Active particles of every heap.
    pub fn active_total(&self) -> usize {
        (0..self.heaps.len()).map(|h| self.active_count(h)).sum()
    }

    pub fn removed(&self, h: usize) -> usize {
        let heap = &self.heaps[h];
        heap.removed_before + heap.n0 - self.active_count(h)
    }

    /// Particles the buffers hold (active or flagged removed since the last reorder).
    pub fn slots_in_use(&self) -> usize {
        self.gp.n as usize
    }

    pub fn kinetic_energy(&self, h: usize) -> f64 {
        let l = &self.heaps[h].last;
        l.ke_trans as f64 + l.ke_rot as f64
    }

    pub fn translational_kinetic_energy(&self, h: usize) -> f64 {
        self.heaps[h].last.ke_trans as f64
    }

    pub fn max_overlap_ratio(&self, h: usize) -> f64 {
        self.heaps[h].last.max_overlap_ratio as f64
    }

    /// Which of heap `h`'s walls act now.
    pub(super) fn wall_active(&self, h: usize) -> Vec<bool> {
        let nw = self.params.walls.len();
        self.walls[h * nw..(h + 1) * nw]
            .iter()
            .map(|w| w.flags & W_ACTIVE != 0)
            .collect()
    }

    /// The origin of heap `h`'s own frame in the domain's encoding, m.
    pub(super) fn heap_origin(&self, h: usize) -> DVec3 {
        self.origin - heaps::shift_m(self.heaps[h].offset, self.unit_m)
    }

    /// The solver's own buffers for the renderer to draw heap `h` from (nothing is copied),
    /// in its own frame (the id map spans the whole domain's ids: slots name partners by
    /// them; a run alone draws heap 0).
    pub fn render_source(&self, h: usize) -> StateBuffers<'_> {
        let heap = &self.heaps[h];
        let id_count = self.heaps.last().map_or(1, |l| l.id_base + l.id_count);
        StateBuffers {
            pos: &self.bufs.pos,
            vel: &self.bufs.vel,
            props: &self.bufs.props,
            flags: &self.bufs.flags,
            temp: &self.bufs.temp,
            slots: &self.bufs.slots[self.parity],
            wall_slots: &self.bufs.wall_slots,
            n: self.gp.n,
            heap: h as u32,
            id_count,
            unit_m: self.unit_m,
            origin: self.heap_origin(h),
            wall_slots_per_particle: self.params.walls.len().max(1) as u32,
            time_s: heap.time_s,
            wall_active: self.wall_active(h),
            lift_m: scene_cylinder_lift_m(&heap.params, heap.lift_start_s, heap.time_s),
        }
    }
}
