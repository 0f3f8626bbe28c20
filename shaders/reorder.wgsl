// reorder.wgsl: permute one per-particle buffer into cell order, dropping removed particles.
// dst[k] = src[perm[k]], element by element of `stride` 32-bit words, where perm is
// grid.wgsl's `sorted` (active particles in cell order, by index within a cell). Run now and
// then between batches, one dispatch per buffer, so that neighbours sit near each other in
// memory and removed particles cost nothing. The CPU keeps its order and drops removed
// particles with a retain (physics::Solver::remove_fallen).
// A module of its own (bindings below), with layout.wgsl for ReorderParams.
// Workgroup: 64 threads, one per 32-bit word, in rows of `rp.row` threads.
//
// CPU twin: gather -> none: GPU-only bookkeeping (memory order)

@group(0) @binding(0) var<uniform> rp: ReorderParams;
@group(0) @binding(1) var<storage, read> perm: array<u32>;
@group(0) @binding(2) var<storage, read> src: array<u32>;
@group(0) @binding(3) var<storage, read_write> dst: array<u32>;

@compute @workgroup_size(64)
fn gather(@builtin(global_invocation_id) gid: vec3<u32>) {
    let t = gid.y * rp.row + gid.x;
    let k = t / rp.stride;
    if (k >= rp.count) {
        return;
    }
    let w = t % rp.stride;
    dst[k * rp.stride + w] = src[perm[k] * rp.stride + w];
}
