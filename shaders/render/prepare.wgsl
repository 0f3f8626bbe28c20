// Before a render: the id -> index map the force chains need (the solver's buffers are in
// cell order after a reorder, and slots name partners by id) and the extents and colour
// ranges of the state, reduced with atomic min/max (order-independent: the same bits
// whatever the schedule). The host reads back the 64 bytes of `stats` only.
//
// CPU twin: prepare -> none: render only (the id map, extents and colour ranges a picture needs)

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> pos: array<vec4<i32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> props: array<Props>;
@group(0) @binding(4) var<storage, read> pflags: array<u32>;
@group(0) @binding(5) var<storage, read> temp: array<f32>;
@group(0) @binding(6) var<storage, read> slots: array<Slot>;
@group(0) @binding(7) var<storage, read> wall_slots: array<Slot>;
@group(0) @binding(8) var<storage, read_write> id_map: array<u32>;
@group(0) @binding(9) var<storage, read_write> stats: array<atomic<u32>, 16>;

// Stats slots (mirror of src/render/view.rs `Stat`).
const S_ACTIVE: u32 = 0u;
const S_TOP: u32 = 1u;
const S_BOTTOM: u32 = 2u;
const S_RHO: u32 = 3u;
const S_RADIUS: u32 = 4u;
const S_TEMP_MIN: u32 = 5u;
const S_TEMP_MAX: u32 = 6u;
const S_SPEED_MAX: u32 = 7u;
const S_FORCE_MIN: u32 = 8u;
const S_FORCE_MAX: u32 = 9u;
const S_STRESS_MIN: u32 = 10u;
const S_STRESS_MAX: u32 = 11u;
const S_CONTACTS: u32 = 12u;
const S_BASE_CONTACTS: u32 = 13u;

// f32 -> u32 with the same order (negative values flipped), for atomic min/max.
fn ordered(f: f32) -> u32 {
    let b = bitcast<u32>(f);
    return select(b | 0x80000000u, ~b, (b & 0x80000000u) != 0u);
}

fn centre_m(i: u32) -> vec3<f32> {
    return vec3<f32>(pos[i].xyz - view.anchor.xyz) * view.anchor_frac.w - view.anchor_frac.xyz;
}

@compute @workgroup_size(64)
fn prepare(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= view.counts.x || (pflags[i] & P_ACTIVE) == 0u || props[i].heap != view.heap.x) {
        return;
    }
    let pr = props[i];
    id_map[pr.id] = i + 1u;
    let c = centre_m(i);
    let r = pr.radius;
    atomicAdd(&stats[S_ACTIVE], 1u);
    atomicMax(&stats[S_TOP], ordered(c.z + r));
    atomicMin(&stats[S_BOTTOM], ordered(c.z - r));
    atomicMax(&stats[S_RHO], ordered(length(c.xy - view.base.xy) + r));
    atomicMax(&stats[S_RADIUS], ordered(r));
    atomicMin(&stats[S_TEMP_MIN], ordered(temp[i]));
    atomicMax(&stats[S_TEMP_MAX], ordered(temp[i]));
    atomicMax(&stats[S_SPEED_MAX], ordered(length(vel[i].xyz)));
    for (var s = 0u; s < K_SLOTS; s++) {
        let sl = slots[i * K_SLOTS + s];
        if (sl.partner == EMPTY) {
            break;
        }
        if (pr.id < sl.partner) {
            atomicAdd(&stats[S_CONTACTS], 1u);
            atomicMin(&stats[S_FORCE_MIN], ordered(sl.normal_n));
            atomicMax(&stats[S_FORCE_MAX], ordered(sl.normal_n));
        }
    }
    if (view.counts.w < view.counts.z) {
        let ws = wall_slots[i * max(view.counts.z, 1u) + view.counts.w];
        if (ws.partner != EMPTY) {
            let sigma = ws.normal_n / (3.14159265 * r * r);
            atomicAdd(&stats[S_BASE_CONTACTS], 1u);
            atomicMin(&stats[S_STRESS_MIN], ordered(sigma));
            atomicMax(&stats[S_STRESS_MAX], ordered(sigma));
        }
    }
}
