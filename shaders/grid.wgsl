// grid.wgsl: cell grid by counting sort (CPU twin: physics::grid::Grid::build).
// clear_cells: cell_count = 0 (once, at the start; afterwards sort_cells leaves it zero).
// count_cells: each active particle counts its cell (in a step: fused into kick_drift).
// scan_cells:  one workgroup: exclusive prefix sum of the counts into cell_start, and the
//              counts become write cursors.  scatter: each particle takes a place in its cell.
// sort_cells:  each cell's few ids sorted by index, so the order the contact kernel visits
//              partners in does not depend on the atomics' order (determinism); then the
//              cell's counter is zeroed for the next step's count.
// Workgroups: 64 threads (scan: 256 in one workgroup).

fn cell_coords(p: vec3<i32>) -> vec3<u32> {
    let q = (p - params.grid_origin.xyz) / params.cell_and_removal.x;
    let hi = vec3<i32>(params.grid_dims.xyz) - vec3<i32>(1);
    return vec3<u32>(clamp(q, vec3<i32>(0), hi));
}

fn cell_index(c: vec3<u32>) -> u32 {
    return (c.z * params.grid_dims.y + c.y) * params.grid_dims.x + c.x;
}

@compute @workgroup_size(64)
fn clear_cells(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x < params.grid_dims.w) {
        atomicStore(&cell_count[gid.x], 0u);
    }
}

@compute @workgroup_size(64)
fn count_cells(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n || (pflags[i] & P_ACTIVE) == 0u) {
        return;
    }
    atomicAdd(&cell_count[cell_index(cell_coords(pos[i].xyz))], 1u);
}

var<workgroup> partial: array<u32, 256>;

@compute @workgroup_size(256)
fn scan_cells(@builtin(local_invocation_id) lid: vec3<u32>) {
    let ncell = params.grid_dims.w;
    let chunk = (ncell + 255u) / 256u;
    let start = min(lid.x * chunk, ncell);
    let end = min(start + chunk, ncell);
    var sum = 0u;
    for (var c = start; c < end; c++) {
        sum += atomicLoad(&cell_count[c]);
    }
    partial[lid.x] = sum;
    workgroupBarrier();
    // Hillis-Steele inclusive scan over the 256 chunk sums.
    for (var off = 1u; off < 256u; off *= 2u) {
        var v = 0u;
        if (lid.x >= off) {
            v = partial[lid.x - off];
        }
        workgroupBarrier();
        partial[lid.x] += v;
        workgroupBarrier();
    }
    var run = partial[lid.x] - sum;
    for (var c = start; c < end; c++) {
        let k = atomicLoad(&cell_count[c]);
        cell_start[c] = run;
        atomicStore(&cell_count[c], run);
        run += k;
    }
    if (lid.x == 255u) {
        cell_start[ncell] = partial[255];
    }
}

@compute @workgroup_size(64)
fn scatter(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n || (pflags[i] & P_ACTIVE) == 0u) {
        return;
    }
    let slot = atomicAdd(&cell_count[cell_index(cell_coords(pos[i].xyz))], 1u);
    sorted[slot] = i;
}

@compute @workgroup_size(64)
fn sort_cells(@builtin(global_invocation_id) gid: vec3<u32>) {
    let c = gid.x;
    if (c >= params.grid_dims.w) {
        return;
    }
    atomicStore(&cell_count[c], 0u);
    let s = cell_start[c];
    let e = cell_start[c + 1u];
    for (var k = s + 1u; k < e; k++) {
        let v = sorted[k];
        var m = k;
        while (m > s && sorted[m - 1u] > v) {
            sorted[m] = sorted[m - 1u];
            m -= 1u;
        }
        sorted[m] = v;
    }
}
