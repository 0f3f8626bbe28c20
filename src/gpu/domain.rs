//! The GPU solver's domain: the box the particles and walls may reach (with room to run off
//! and fall to the removal height), its fixed-point position encoding, the counting-sort
//! grid over it, and the step's uniform (`Params`) that carries all three to the kernels.

use anyhow::bail;
use glam::DVec3;

use super::layout::{FixedPoint, Params, FLAG_CLAMP, FLAG_HEAT, FLAG_ROLLING};
use crate::physics::Particle;
use crate::scene::{HeatArea, SimParams, WallKind};

/// The most grid cells the GPU solver allocates (a domain far larger than its particles
/// would need more; the setup refuses it).
pub const MAX_CELLS: u64 = 16_000_000;

/// The domain of a scene's state: its box, encoding and grid.
#[derive(Clone, Copy, Debug)]
pub struct Domain {
    /// The position encoding (its origin is the box's centre).
    pub fixed: FixedPoint,
    /// The box's low corner, m.
    pub lo: DVec3,
    /// Cells per axis.
    pub dims: [u32; 3],
    /// Cells in all.
    pub ncell: u32,
    /// Cell edge: the largest diameter plus the skin, position units.
    pub cell_units: i32,
    /// The neighbour skin (the scene's, as the CPU's Verlet list), position units.
    pub skin_units: i32,
}

/// The box a heap's particles and walls may reach, m, and its largest diameter.
#[derive(Clone, Copy, Debug)]
pub struct Bounds {
    pub lo: DVec3,
    pub hi: DVec3,
    pub d_max: f64,
}

/// Room left around a run's walls for particles running off, in the largest diameter.
pub const RUN_OFF_ROOM_DIAMETERS: f64 = 10.0;

impl Bounds {
    /// The box of `parts` among the walls of `params` (`parts` is not empty), down to the
    /// removal height, with `room` diameters around the walls to run off: a run's
    /// `RUN_OFF_ROOM_DIAMETERS`, a batch's heap less (`gpu::heaps`).
    pub fn with_room(params: &SimParams, parts: &[Particle], room: f64) -> Self {
        let d_max = parts.iter().map(|p| 2.0 * p.radius).fold(0.0, f64::max);
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in parts {
            lo = lo.min(p.pos);
            hi = hi.max(p.pos);
        }
        for w in &params.walls {
            match w.kind {
                WallKind::Disk { centre, radius } | WallKind::Cylinder { centre, radius, .. } => {
                    let c = DVec3::from(centre);
                    let r = radius + room * d_max;
                    lo = lo.min(c - DVec3::new(r, r, 0.0));
                    hi = hi.max(c + DVec3::new(r, r, 0.0));
                }
                WallKind::Drum {
                    centre,
                    radius,
                    half_length,
                } => {
                    let c = DVec3::from(centre);
                    let r = DVec3::new(radius, half_length, radius) + DVec3::splat(d_max);
                    lo = lo.min(c - r);
                    hi = hi.max(c + r);
                }
                WallKind::Plane { .. } => {}
            }
        }
        if let Some(z) = params.removal_z_m {
            lo.z = lo.z.min(z - d_max);
        }
        lo -= DVec3::splat(2.0 * d_max);
        hi += DVec3::splat(2.0 * d_max);
        Bounds { lo, hi, d_max }
    }
}

impl Domain {
    /// The domain over a box (the skin is `params`'s for the box's largest diameter).
    pub fn of_bounds(params: &SimParams, b: Bounds) -> anyhow::Result<Self> {
        let Bounds { lo, hi, d_max } = b;
        let centre = 0.5 * (lo + hi);
        let half = 0.5 * (hi - lo).max_element();
        // Room for particles that leave the grid box (they land in edge cells).
        let fixed = FixedPoint::new(centre, half);
        let unit_m = fixed.unit_m;
        let skin_units = (params.skin_m(d_max) / unit_m).ceil().max(1.0) as i32;
        let cell_units = (d_max / unit_m).ceil().max(1.0) as i32 + skin_units;
        let ext = hi - lo;
        let cells = |e: f64| ((e / unit_m) as i64 / cell_units as i64 + 1) as u32;
        let dims = [cells(ext.x), cells(ext.y), cells(ext.z)];
        let ncell = dims[0] as u64 * dims[1] as u64 * dims[2] as u64;
        if ncell > MAX_CELLS {
            bail!("the GPU grid would need {ncell} cells; the domain is too large for the particle size");
        }
        Ok(Domain {
            fixed,
            lo,
            dims,
            ncell: ncell as u32,
            cell_units,
            skin_units,
        })
    }

    /// The step's uniform for `n` particle entries of `n_heaps` heaps, with moves beyond `max_step_m` in one
    /// step flagged (at least one unit: a step below a unit is no move at all).
    pub fn uniform(&self, params: &SimParams, n: usize, n_heaps: usize, max_step_m: f64) -> Params {
        let fixed = &self.fixed;
        let unit_m = fixed.unit_m;
        let max_step_units = (max_step_m / unit_m).floor().clamp(1.0, i32::MAX as f64) as i32;
        let removal = params
            .removal_z_m
            .map(|z| fixed.to_units(DVec3::new(fixed.origin.x, fixed.origin.y, z))[2])
            .unwrap_or(i32::MIN);
        let mut flags = 0;
        if params.rolling {
            flags |= FLAG_ROLLING;
        }
        if params.heat {
            flags |= FLAG_HEAT;
        }
        if params.clamp_normal {
            flags |= FLAG_CLAMP;
        }
        let g = params.gravity;
        Params {
            n: n as u32,
            n_walls: params.walls.len() as u32,
            n_materials: params.materials.len() as u32,
            flags,
            dt: params.dt_s as f32,
            unit_m: unit_m as f32,
            inv_unit: (1.0 / unit_m) as f32,
            heat_area: match params.heat_area {
                HeatArea::Hertz => 0,
                HeatArea::Geometric => 1,
                HeatArea::Radius => 2,
            },
            gravity: [g[0] as f32, g[1] as f32, g[2] as f32, 0.0],
            grid_origin: fixed.to_units(self.lo),
            grid_dims: [self.dims[0], self.dims[1], self.dims[2], self.ncell],
            cell_and_removal: [self.cell_units, removal, self.skin_units, max_step_units],
            n_heaps: n_heaps as u32,
            pad0: 0,
            pad1: 0,
            pad2: 0,
        }
    }
}
