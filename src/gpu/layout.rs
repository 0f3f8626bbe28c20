//! Every struct shared with WGSL, `#[repr(C)]` and Pod. Mirrored in
//! `shaders/shared/layout.wgsl` (same names, same field order); `tests/layout.rs` parses that
//! file with naga and checks every size and field offset against these definitions.
//! No bare glam vectors: WGSL's vec3 aligns to 16 bytes, so vectors are `[f32; 4]` or a
//! `[f32; 3]` followed by a 4-byte field.

use bytemuck::{Pod, Zeroable};

use crate::scene::PairParams;

/// The 32-bit fixed-point position encoding shared by the solver and the render upload:
/// units of `unit_m` = L / 2^30 around `origin`, L the power of two of at least four times
/// the half extent (1 mm at the least), so the box and whatever leaves it stay in range.
#[derive(Clone, Copy, Debug)]
pub struct FixedPoint {
    pub origin: glam::DVec3,
    pub unit_m: f64,
}

impl FixedPoint {
    pub fn new(origin: glam::DVec3, half_extent_m: f64) -> Self {
        let l = (4.0 * half_extent_m).max(1e-3).log2().ceil().exp2();
        FixedPoint {
            origin,
            unit_m: l / (1u64 << 30) as f64,
        }
    }

    /// A position in units (w = 0).
    pub fn to_units(&self, x: glam::DVec3) -> [i32; 4] {
        let q = ((x - self.origin) / self.unit_m).round();
        [q.x as i32, q.y as i32, q.z as i32, 0]
    }
}

/// Flags in `Params::flags`.
pub const FLAG_ROLLING: u32 = 1;
pub const FLAG_HEAT: u32 = 2;
pub const FLAG_CLAMP: u32 = 4;

/// Per-particle flags.
pub const P_ACTIVE: u32 = 1;
pub const P_FIXED: u32 = 2;

/// Wall kinds.
pub const WALL_DISK: u32 = 0;
pub const WALL_CYLINDER: u32 = 1;
pub const WALL_PLANE: u32 = 2;
pub const WALL_DRUM: u32 = 3;

/// Wall flags.
pub const W_ACTIVE: u32 = 1;
pub const W_FIXED_T: u32 = 2;
/// The cylinder is being lifted: its bottom rises by `normal.w` (m/s) each step.
pub const W_LIFTING: u32 = 4;
/// The wall turns with the drum about the y axis through its `point`: `dims.w` (s since the
/// release) grows by dt each step, its spin is `drum_spin_rad_s(normal.w, spin_up_s, dims.w)`.
pub const W_SPINNING: u32 = 8;

/// Contact slots per particle (fixed; overflow is detected and stops the run).
pub const K_SLOTS: u32 = 16;

/// Neighbour-list entries per particle (partners within the skin).
pub const NB_SLOTS: u32 = 32;

/// Status bits written by the kernels.
pub const STATUS_OVERFLOW: u32 = 1;
pub const STATUS_NONFINITE: u32 = 2;
pub const STATUS_NB_OVERFLOW: u32 = 4;
/// A particle moved more than `physics::MAX_STEP_RADII` of the smallest radius in a step.
pub const STATUS_TOO_FAST: u32 = 8;

/// Uniform parameters of the step. WGSL: `Params`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Params {
    /// Particles (active or not).
    pub n: u32,
    pub n_walls: u32,
    pub n_materials: u32,
    /// FLAG_* bits.
    pub flags: u32,
    /// Time step, s.
    pub dt: f32,
    /// Metres per fixed-point position unit.
    pub unit_m: f32,
    /// Fixed-point units per metre.
    pub inv_unit: f32,
    /// Heat area model: 0 hertz, 1 geometric, 2 radius.
    pub heat_area: u32,
    /// Gravity, m/s^2 (w unused).
    pub gravity: [f32; 4],
    /// Grid origin in position units (w unused).
    pub grid_origin: [i32; 4],
    /// Cells per axis, and their product in w.
    pub grid_dims: [u32; 4],
    /// Cell edge (x), removal height (y; i32::MIN: none), neighbour skin (z) and the
    /// farthest move allowed in one step (w), all in position units.
    pub cell_and_removal: [i32; 4],
    /// Heaps in the domain (a batch; 1 for a run alone).
    pub n_heaps: u32,
    pub pad0: u32,
    pub pad1: u32,
    pub pad2: u32,
}

/// Mechanical and thermal constants of a material pair. WGSL: `PairGpu`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct PairGpu {
    pub e_star: f32,
    pub g_star: f32,
    pub beta: f32,
    pub mu_s: f32,
    pub mu_r: f32,
    pub eta_r: f32,
    pub k_heat: f32,
    pub area_correction: f32,
    pub shear_damping_ratio: f32,
    pub pad0: f32,
    pub pad1: f32,
    pub pad2: f32,
}

impl From<&PairParams> for PairGpu {
    /// A material pair's constants in f32, beside the layout so that a new constant is
    /// one field here, in `PairParams` and in the WGSL `PairGpu`.
    fn from(p: &PairParams) -> PairGpu {
        PairGpu {
            e_star: p.e_star as f32,
            g_star: p.g_star as f32,
            beta: p.beta as f32,
            mu_s: p.mu_s as f32,
            mu_r: p.mu_r as f32,
            eta_r: p.eta_r as f32,
            k_heat: p.k_heat as f32,
            area_correction: p.area_correction as f32,
            shear_damping_ratio: p.shear_damping_ratio as f32,
            pad0: 0.0,
            pad1: 0.0,
            pad2: 0.0,
        }
    }
}

/// Constants of one particle. WGSL: `Props`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Props {
    pub radius: f32,
    pub mass: f32,
    pub inertia: f32,
    pub material: u32,
    /// Heat capacity c_p m, J/K.
    pub heat_capacity: f32,
    /// Stable id (creation order; a batch offsets each heap's ids past the last heap's).
    pub id: u32,
    /// Which heap of the domain the particle belongs to.
    pub heap: u32,
    pub pad1: u32,
}

/// One heap of the domain. WGSL: `HeapGpu`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct HeapGpu {
    /// Nonzero: not stepped (it ended a stage before the rest of its batch).
    pub frozen: u32,
    /// Its first wall in the walls buffer (its walls are `n_walls` from there).
    pub wall_base: u32,
    /// Its first material pair in the pairs buffer (`n_materials`^2 from there).
    pub pair_base: u32,
    pub pad0: u32,
}

/// Words of the status buffer before the heaps' (word 2: the neighbour list is stale).
pub const STATUS_HEAD_WORDS: usize = 4;
/// Status words a heap: STATUS_* bits, most contacts, unused, the largest too-fast speed.
pub const STATUS_HEAP_WORDS: usize = 4;

/// One contact history slot. WGSL: `Slot`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Slot {
    /// Tangential spring, m.
    pub xi: [f32; 3],
    /// Partner id (u32::MAX: empty).
    pub partner: u32,
    /// Rolling spring torque, N m.
    pub mk: [f32; 3],
    /// Normal force magnitude at the last step, N.
    pub normal_n: f32,
}

/// A wall. WGSL: `WallGpu`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct WallGpu {
    pub kind: u32,
    pub material: u32,
    /// W_* bits.
    pub flags: u32,
    /// A turning wall's spin-up time, s.
    pub spin_up_s: f32,
    /// Disk or cylinder centre (bottom), the drum's centre, or a point on the plane (on the
    /// axis for a turning plane), in position units.
    pub point: [i32; 4],
    /// Plane normal (xyz); in w the cylinder's lift speed (m/s) or a turning wall's speed
    /// once spun up (rad/s).
    pub normal: [f32; 4],
    /// Radius (m), cylinder height or drum half length (m), temperature (K); in w the lift
    /// (the cylinder's bottom raised by, m) or the time since a turning wall's release (s).
    pub dims: [f32; 4],
}

/// The scalars read back after a batch of steps. WGSL: `Scalars`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct Scalars {
    /// Translational kinetic energy, J.
    pub ke_trans: f32,
    /// Rotational kinetic energy, J.
    pub ke_rot: f32,
    /// Largest overlap / smaller radius.
    pub max_overlap_ratio: f32,
    /// Active particles.
    pub active_count: u32,
    /// STATUS_* bits (overflow, non-finite).
    pub status: u32,
    /// Most contacts any particle had.
    pub max_contacts: u32,
    /// The largest speed of a particle that moved too far in one step (STATUS_TOO_FAST),
    /// m/s; 0 when none did.
    pub too_fast_speed: f32,
    pub pad1: u32,
}

/// Uniform of the reorder kernel: `count` elements of `stride` 32-bit words; `row` threads
/// per dispatch row (2-D dispatch past 65535 workgroups). WGSL: `ReorderParams`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ReorderParams {
    pub count: u32,
    pub stride: u32,
    pub row: u32,
    pub pad0: u32,
}
