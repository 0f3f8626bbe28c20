// grid.wgsl: cell grid by counting sort and the neighbour list built from it. Every kernel here
// does nothing unless the list is stale (status[2], set by kick_drift).
// (cell_count starts zeroed and sort_cells zeroes it again after each rebuild.)
// count_cells: each active particle counts its cell.
// scan_cells:  one workgroup: exclusive prefix sum of the counts into cell_start, and the
//              counts become write cursors.  scatter: each particle takes a place in its cell.
// sort_cells:  each particle takes its place in its cell by index (its rank among the few
//              the scatter put there), so the order the contact kernel visits partners in
//              does not depend on the atomics' order (determinism), and zeroes its cell's
//              counter for the next step's count. One thread a particle, not a cell: a
//              batch's domain has many empty cells, and a step pays nothing for them.
// Workgroups: 64 threads (scan: 256 in one workgroup).
//
// CPU twin: count_cells -> physics::grid::Grid::build
// CPU twin: scan_cells -> physics::grid::Grid::build
// CPU twin: scatter -> physics::grid::Grid::build
// CPU twin: sort_cells -> physics::grid::Grid::build
// CPU twin: build_list -> physics::neighbours::Neighbours::rebuild
// CPU twin: cell_coords -> physics::grid::Grid::cell_coords
// CPU twin: cell_index -> physics::grid::Grid::cell_index

fn cell_coords(p: vec3<i32>) -> vec3<u32> {
    let q = (p - params.grid_origin.xyz) / params.cell_and_removal.x;
    let hi = vec3<i32>(params.grid_dims.xyz) - vec3<i32>(1);
    return vec3<u32>(clamp(q, vec3<i32>(0), hi));
}

fn cell_index(c: vec3<u32>) -> u32 {
    return (c.z * params.grid_dims.y + c.y) * params.grid_dims.x + c.x;
}

fn stale() -> bool {
    return atomicLoad(&status[2]) != 0u;
}

@compute @workgroup_size(64)
fn count_cells(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (!stale() || i >= params.n || (pflags[i] & P_ACTIVE) == 0u) {
        return;
    }
    atomicAdd(&cell_count[cell_index(cell_coords(pos[i].xyz))], 1u);
}

var<workgroup> partial: array<u32, 256>;

@compute @workgroup_size(256)
fn scan_cells(@builtin(local_invocation_id) lid: vec3<u32>) {
    if (!stale()) {
        return;
    }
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
        // An empty cell's counter stays zero (sort_cells zeroes only the cells it visits).
        atomicStore(&cell_count[c], select(run, 0u, k == 0u));
        run += k;
    }
    if (lid.x == 255u) {
        cell_start[ncell] = partial[255];
    }
}

@compute @workgroup_size(64)
fn scatter(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (!stale() || i >= params.n || (pflags[i] & P_ACTIVE) == 0u) {
        return;
    }
    let slot = atomicAdd(&cell_count[cell_index(cell_coords(pos[i].xyz))], 1u);
    scattered[slot] = i;
}

@compute @workgroup_size(64)
fn sort_cells(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (!stale() || i >= params.n || (pflags[i] & P_ACTIVE) == 0u) {
        return;
    }
    let c = cell_index(cell_coords(pos[i].xyz));
    let s = cell_start[c];
    let e = cell_start[c + 1u];
    var rank = 0u;
    for (var k = s; k < e; k++) {
        if (scattered[k] < i) {
            rank += 1u;
        }
    }
    sorted[s + rank] = i;
    atomicStore(&cell_count[c], 0u);
}

// build_list: each active particle lists the partners closer than the skin, walking the 27
// cells around it in a fixed order (so the list order, and the order forces are summed in,
// does not depend on scheduling), and records its position.
@compute @workgroup_size(64)
fn build_list(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (!stale() || i >= params.n) {
        return;
    }
    let base = i * NB_SLOTS;
    if ((pflags[i] & P_ACTIVE) == 0u) {
        nbr[base] = EMPTY;
        return;
    }
    let p = pos[i].xyz;
    ref_pos[i] = vec4<i32>(p, 0);
    let ri = props[i].radius;
    let heap = props[i].heap;
    let skin = f32(params.cell_and_removal.z) * params.unit_m;
    var count = 0u;
    let c = vec3<i32>(cell_coords(p));
    let dims = vec3<i32>(params.grid_dims.xyz);
    for (var dz = -1; dz <= 1; dz++) {
        let z = c.z + dz;
        if (z < 0 || z >= dims.z) {
            continue;
        }
        for (var dy = -1; dy <= 1; dy++) {
            let y = c.y + dy;
            if (y < 0 || y >= dims.y) {
                continue;
            }
            let x0 = max(c.x - 1, 0);
            let x1 = min(c.x + 1, dims.x - 1);
            let row = u32((z * dims.y + y) * dims.x);
            let s = cell_start[row + u32(x0)];
            let e = cell_start[row + u32(x1) + 1u];
            for (var k = s; k < e; k++) {
                let j = sorted[k];
                // Heaps of a batch sit apart; one that blew up may not reach another.
                if (j == i || props[j].heap != heap) {
                    continue;
                }
                let d = vec3<f32>(p - pos[j].xyz) * params.unit_m;
                let reach = ri + props[j].radius + skin;
                if (dot(d, d) >= reach * reach) {
                    continue;
                }
                if (count < NB_SLOTS) {
                    nbr[base + count] = j;
                } else {
                    atomicOr(&status[heap_word(heap, 0u)], STATUS_NB_OVERFLOW);
                }
                count += 1u;
            }
        }
    }
    if (count < NB_SLOTS) {
        nbr[base + count] = EMPTY;
    }
}
