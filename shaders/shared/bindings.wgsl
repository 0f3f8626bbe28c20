// The buffers every compute kernel sees, bound once for the whole step (group 0). The slot
// numbers are named in src/gpu/kernels.rs (`Binding`); keep the two in step.
// Positions are fixed point (units of Params.unit_m around the domain centre), so the
// difference of two positions is exact and a drift smaller than an f32 ulp is kept.

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> pos: array<vec4<i32>>;
@group(0) @binding(2) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> omega: array<vec4<f32>>;
// xyz: force (N); w: net heat rate (W).
@group(0) @binding(4) var<storage, read_write> force: array<vec4<f32>>;
// xyz: torque (N m); w: largest overlap / smaller radius of the particle's contacts.
@group(0) @binding(5) var<storage, read_write> torque: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> props: array<Props>;
@group(0) @binding(7) var<storage, read_write> pflags: array<u32>;
@group(0) @binding(8) var<storage, read_write> temp: array<f32>;
@group(0) @binding(9) var<storage, read_write> slots_old: array<Slot>;
@group(0) @binding(10) var<storage, read_write> slots_new: array<Slot>;
@group(0) @binding(11) var<storage, read_write> wall_slots: array<Slot>;
@group(0) @binding(12) var<storage, read_write> cell_count: array<atomic<u32>>;
@group(0) @binding(13) var<storage, read_write> cell_start: array<u32>;
@group(0) @binding(14) var<storage, read_write> sorted: array<u32>;
@group(0) @binding(15) var<storage, read_write> pairs: array<PairGpu>;
@group(0) @binding(16) var<storage, read_write> walls: array<WallGpu>;
// One per heap (reduce.wgsl: workgroup h sums heap h).
@group(0) @binding(17) var<storage, read_write> scalars: array<Scalars>;
// [2]: neighbour list stale (set by kick_drift, cleared by forces); then four words a
// heap (heap_word): STATUS_* bits, most contacts of one particle, unused, the bits of the
// largest speed (f32) of a particle that moved too far in one step (set by kick_drift).
@group(0) @binding(18) var<storage, read_write> status: array<atomic<u32>>;
// The part of each particle's drift below one position unit, carried to the next step, so
// that a constant slow velocity is integrated without a rounding bias.
@group(0) @binding(19) var<storage, read_write> pos_frac: array<vec4<f32>>;
// Neighbour list: NB_SLOTS candidate indices per particle (EMPTY-terminated), partners
// closer than the skin at the last build, and the positions of that build.
@group(0) @binding(20) var<storage, read_write> nbr: array<u32>;
@group(0) @binding(21) var<storage, read_write> ref_pos: array<vec4<i32>>;
// The scatter's cell order (within a cell, as the atomics fell); sort_cells writes
// `sorted` from it.
@group(0) @binding(23) var<storage, read_write> scattered: array<u32>;
// The heaps of the domain (frozen or stepped, where their walls and pairs start).
@group(0) @binding(22) var<storage, read_write> heaps: array<HeapGpu>;

// Word k of heap h's status (see `status`).
fn heap_word(h: u32, k: u32) -> u32 {
    return 4u + 4u * h + k;
}

// Whether particle i's heap is frozen (it ended a stage before the rest of the batch).
fn frozen(i: u32) -> bool {
    return heaps[props[i].heap].frozen != 0u;
}
