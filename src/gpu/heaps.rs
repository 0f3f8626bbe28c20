//! The heaps of one GPU domain: a run alone is one heap; a batch (`repose sweep --batch K`)
//! puts K heaps side by side in one domain, far enough apart that they never touch, and
//! steps them as one system. Each heap keeps its own frame (its particles, walls and
//! removal as the run alone has them), shifted in the domain by a whole number of position
//! units; its own ids (offset past the heap before it, so that every id in the domain is
//! one particle's), walls and material pairs (the kernels index them from the heap's
//! `HeapGpu`), clock, scalars and stop. A heap that ends a stage before the others is
//! frozen: the kernels skip its particles and walls, so its state waits unchanged.
//!
//! What a heap's physics shares with its neighbours: the position unit and the grid
//! (those of the whole domain, coarser than the run alone's), so its bits differ from the
//! run alone's on the GPU; its laws do not, and nothing of a neighbour enters its sums.

use anyhow::Context as _;
use glam::DVec3;

use super::domain::{Bounds, Domain, RUN_OFF_ROOM_DIAMETERS};
use super::layout::{HeapGpu, Scalars};
use crate::physics::Solver;
use crate::scene::SimParams;

/// One heap's place and bookkeeping on the host.
#[derive(Clone, Debug)]
pub struct Heap {
    pub params: SimParams,
    /// Its shift from its own frame into the domain, position units (z: 0).
    pub offset: [i32; 3],
    /// Added to its own ids in the domain.
    pub id_base: u32,
    /// One more than its largest own id (compaction removes ids, never adds them).
    pub id_count: u32,
    /// Particles at the start.
    pub n0: usize,
    /// Removed before the solver was made (a restored state's).
    pub removed_before: usize,
    /// When its cylinder started lifting.
    pub lift_start_s: Option<f64>,
    /// Its own clock: steps and time it has been stepped (frozen steps do not count).
    pub time_s: f64,
    pub steps: u64,
    /// Its scalars at the last read-back.
    pub last: Scalars,
    /// The largest overlap ratio read back at a batch's end.
    pub peak_overlap_ratio: f64,
    /// Not stepped while set (it waits for the rest of its batch).
    pub frozen: bool,
    /// It stopped (a blow-up): not stepped again, whatever `frozen` says, and its stop
    /// reported once.
    pub failed: bool,
}

impl Heap {
    /// Whether the next steps step it (neither waiting nor failed).
    pub fn stepped(&self) -> bool {
        !self.frozen && !self.failed
    }
}

/// The gap left between two heaps' boxes, in their largest diameter.
const GAP_DIAMETERS: f64 = 4.0;

/// The room a batch's heap leaves around its walls, in its largest diameter: less than a
/// run alone's (`domain::RUN_OFF_ROOM_DIAMETERS`), so that 600 heaps of the default scene
/// fit one grid; what runs farther off lands in cells of the gap or of another heap, whose
/// neighbour lists never take it (build_list pairs a heap's particles only).
pub const BATCH_ROOM_DIAMETERS: f64 = 2.0;

/// What the heaps of one domain must share: what the step's uniform and the kernels hold
/// once for all of them (the time step, gravity, the physics switches, the removal height,
/// the number of walls and materials and which walls the base and cylinder are). Runs
/// whose keys differ cannot share a domain (`run::batch::batch_key` starts from this).
pub fn shared_key(p: &SimParams) -> String {
    format!(
        "dt={:e}|g={:?}|rolling={} heat={} {:?} clamp={}|removal={:?}|walls={} base={:?} \
         cylinder={:?}|materials={}",
        p.dt_s,
        p.gravity,
        p.rolling,
        p.heat,
        p.heat_area,
        p.clamp_normal,
        p.removal_z_m,
        p.walls.len(),
        p.base_wall,
        p.cylinder_wall,
        p.materials.len()
    )
}

/// Where the heaps of a domain sit: one heap alone has its own box with a run's room
/// around its walls, as before batches; a batch's heaps, `BATCH_ROOM_DIAMETERS` each, go in
/// row h / cols, column h % cols of a grid of equal places (the largest box, and the gap),
/// shifted by whole grid cells, heap 0 where it is. Returns the domain and each heap's
/// shift in position units.
pub fn place(cpus: &[&Solver]) -> anyhow::Result<(Domain, Vec<[i32; 3]>)> {
    let params = &cpus.first().context("no heaps")?.params;
    if let [one] = cpus {
        let b = Bounds::with_room(params, &one.particles, RUN_OFF_ROOM_DIAMETERS);
        return Ok((Domain::of_bounds(params, b)?, vec![[0; 3]]));
    }
    let bounds: Vec<Bounds> = cpus
        .iter()
        .map(|c| Bounds::with_room(&c.params, &c.particles, BATCH_ROOM_DIAMETERS))
        .collect();
    let k = bounds.len();
    let d_max = bounds.iter().map(|b| b.d_max).fold(0.0, f64::max);
    let size = bounds
        .iter()
        .map(|b| b.hi - b.lo)
        .fold(DVec3::ZERO, DVec3::max)
        + DVec3::new(GAP_DIAMETERS * d_max, GAP_DIAMETERS * d_max, 0.0);
    let cols = (k as f64).sqrt().ceil() as usize;
    let rows = k.div_ceil(cols);
    let lo0 = bounds[0].lo;
    let lo = DVec3::new(
        lo0.x,
        lo0.y,
        bounds.iter().map(|b| b.lo.z).fold(f64::INFINITY, f64::min),
    );
    let hi = DVec3::new(
        lo0.x + cols as f64 * size.x,
        lo0.y + rows as f64 * size.y,
        bounds
            .iter()
            .map(|b| b.hi.z)
            .fold(f64::NEG_INFINITY, f64::max),
    );
    let domain = Domain::of_bounds(params, Bounds { lo, hi, d_max })?;
    let unit = domain.fixed.unit_m;
    // Whole cells: two heaps alike see the grid alike (the same neighbour order, the same
    // bits).
    let cell = domain.cell_units as f64;
    let offsets = bounds
        .iter()
        .enumerate()
        .map(|(h, b)| {
            let at = DVec3::new(
                lo0.x + (h % cols) as f64 * size.x,
                lo0.y + (h / cols) as f64 * size.y,
                b.lo.z,
            );
            let shift = ((at - b.lo) / unit / cell).round() * cell;
            [shift.x as i32, shift.y as i32, 0]
        })
        .collect();
    Ok((domain, offsets))
}

/// A heap's shift in metres (exact: whole units of a power of two).
pub fn shift_m(offset: [i32; 3], unit_m: f64) -> DVec3 {
    DVec3::new(offset[0] as f64, offset[1] as f64, offset[2] as f64) * unit_m
}

/// A position in units shifted by `offset` (`sign` -1: back into the heap's own frame).
pub fn shifted(p: [i32; 4], offset: [i32; 3], sign: i32) -> [i32; 4] {
    [
        p[0] + sign * offset[0],
        p[1] + sign * offset[1],
        p[2] + sign * offset[2],
        p[3],
    ]
}

/// Heap `h`'s entry of the heaps buffer: its walls and pairs `n_walls` and `n_pairs` a
/// heap; frozen while it waits or once it has failed.
pub fn entry(h: usize, heap: &Heap, n_walls: usize, n_pairs: usize) -> HeapGpu {
    HeapGpu {
        frozen: (heap.frozen || heap.failed) as u32,
        wall_base: (h * n_walls) as u32,
        pair_base: (h * n_pairs) as u32,
        pad0: 0,
    }
}
