// Structs and constants shared by every kernel: the mirror of src/gpu/layout.rs (same names,
// same field order). tests/layout.rs checks sizes and offsets against Rust with naga.

const FLAG_ROLLING: u32 = 1u;
const FLAG_HEAT: u32 = 2u;
const FLAG_CLAMP: u32 = 4u;
const P_ACTIVE: u32 = 1u;
const P_FIXED: u32 = 2u;
const WALL_DISK: u32 = 0u;
const WALL_CYLINDER: u32 = 1u;
const WALL_PLANE: u32 = 2u;
const WALL_DRUM: u32 = 3u;
const W_ACTIVE: u32 = 1u;
const W_FIXED_T: u32 = 2u;
const W_LIFTING: u32 = 4u;
const W_SPINNING: u32 = 8u;
const K_SLOTS: u32 = 16u;
const NB_SLOTS: u32 = 32u;
const EMPTY: u32 = 0xffffffffu;
const STATUS_OVERFLOW: u32 = 1u;
const STATUS_NONFINITE: u32 = 2u;
const STATUS_NB_OVERFLOW: u32 = 4u;
const STATUS_TOO_FAST: u32 = 8u;

struct Params {
    n: u32,
    n_walls: u32,
    n_materials: u32,
    flags: u32,
    dt: f32,
    unit_m: f32,
    inv_unit: f32,
    heat_area: u32,
    gravity: vec4<f32>,
    grid_origin: vec4<i32>,
    grid_dims: vec4<u32>,
    // cell edge, removal height, skin, the farthest move in one step (position units)
    cell_and_removal: vec4<i32>,
    // heaps in the domain (a batch; 1 for a run alone)
    n_heaps: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

struct PairGpu {
    e_star: f32,
    g_star: f32,
    beta: f32,
    mu_s: f32,
    mu_r: f32,
    eta_r: f32,
    k_heat: f32,
    area_correction: f32,
    shear_damping_ratio: f32,
    pad0: f32,
    pad1: f32,
    pad2: f32,
}

struct Props {
    radius: f32,
    mass: f32,
    inertia: f32,
    material: u32,
    heat_capacity: f32,
    id: u32,
    // which heap of the domain the particle belongs to
    heap: u32,
    pad1: u32,
}

struct Slot {
    xi: vec3<f32>,
    partner: u32,
    mk: vec3<f32>,
    normal_n: f32,
}

struct WallGpu {
    kind: u32,
    material: u32,
    flags: u32,
    spin_up_s: f32,
    point: vec4<i32>,
    normal: vec4<f32>,
    dims: vec4<f32>,
}

struct Scalars {
    ke_trans: f32,
    ke_rot: f32,
    max_overlap_ratio: f32,
    active_count: u32,
    status: u32,
    max_contacts: u32,
    too_fast_speed: f32,
    pad1: u32,
}

// One heap of the domain: frozen (not stepped) while nonzero; its walls and material
// pairs start at these indices of the walls and pairs buffers.
struct HeapGpu {
    frozen: u32,
    wall_base: u32,
    pair_base: u32,
    pad0: u32,
}

struct ReorderParams {
    count: u32,
    stride: u32,
    row: u32,
    pad0: u32,
}
