// forces.wgsl: contact detection with history, Hertz-Mindlin with the Coulomb limit, EPSD
// rolling resistance, walls and conduction (SPEC section 1); mechanics applies
// physics::contact::hertz_mindlin and physics::rolling::epsd as its CPU twin does.
// One thread per particle gathers its own contacts (no float atomics): it walks its
// neighbour list (grid.wgsl: build_list) in order; for each touching partner it finds the pair's previous
// springs in its own old slot list by partner id, evaluates the pair in canonical
// orientation (lower id as side a, so both particles compute the same bits and forces are
// equal and opposite exactly), writes the new slot and accumulates force, torque and heat.
// Then its walls (one slot per wall). Outputs: force (w: heat W), torque (w: largest overlap
// ratio), slots_new, wall_slots, status (slot overflow, most contacts).
// A frozen heap's particles keep their loads; their histories are copied to the new
// parity. Each particle sees its own heap's walls (wall_base) and pairs (pair_base).
// Workgroup: 64 threads.
//
// CPU twin: forces -> physics::Solver::pairs
// CPU twin: forces -> physics::Solver::gather
// CPU twin: particle_pair -> physics::pair
// CPU twin: wall_contact -> physics::walls::wall_contact
// CPU twin: mechanics -> physics::mechanics
// CPU twin: conductance -> physics::heat::conductance
// CPU twin: rotate_onto_plane -> physics::contact::rotate_onto_plane

const C_DAMP: f32 = 1.8257418583505538; // 2 sqrt(5/6)

struct Mech {
    force_a: vec3<f32>,
    torque_a: vec3<f32>,
    torque_b: vec3<f32>,
    xi: vec3<f32>,
    mk: vec3<f32>,
    normal_n: f32,
}

fn rotate_onto_plane(v: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let len2 = dot(v, v);
    if (len2 == 0.0) {
        return v;
    }
    let p = v - dot(v, n) * n;
    let plen2 = dot(p, p);
    if (plen2 == 0.0) {
        return vec3<f32>(0.0);
    }
    return p * sqrt(len2 / plen2);
}

// Hertz-Mindlin + EPSD for one contact seen from side a (lever = radius; 0 for a wall).
fn mechanics(pp: PairGpu, n: vec3<f32>, delta: f32, r_star: f32, m_star: f32,
             va: vec3<f32>, wa: vec3<f32>, la: f32, vb: vec3<f32>, wb: vec3<f32>, lb: f32,
             i_r: f32, xi_in: vec3<f32>, mk_in: vec3<f32>) -> Mech {
    let dt = params.dt;
    let a = sqrt(r_star * delta);
    let s_n = 2.0 * pp.e_star * a;
    let s_t = 8.0 * pp.g_star * a;
    let k_n = (2.0 / 3.0) * s_n;
    let gamma_n = -C_DAMP * pp.beta * sqrt(s_n * m_star);
    let gamma_t = gamma_n * pp.shear_damping_ratio;
    let v_r = va - vb;
    let vn = dot(v_r, n);
    let v_t = v_r - vn * n - cross(la * wa + lb * wb, n);
    var fn_s = k_n * delta - gamma_n * vn;
    if ((params.flags & FLAG_CLAMP) != 0u && fn_s < 0.0) {
        fn_s = 0.0;
    }
    var xi = rotate_onto_plane(xi_in, n) + v_t * dt;
    let f_max = pp.mu_s * max(fn_s, 0.0);
    let spring = -s_t * xi;
    let spring_len = length(spring);
    var f_t: vec3<f32>;
    if (spring_len > f_max) {
        let scale = f_max / spring_len;
        xi = xi * scale;
        f_t = spring * scale;
    } else {
        f_t = spring - gamma_t * v_t;
        let len = length(f_t);
        if (len > f_max) {
            f_t = f_t * (f_max / len);
        }
    }
    var out: Mech;
    out.force_a = fn_s * n + f_t;
    out.torque_a = cross(-la * n, f_t);
    out.torque_b = cross(-lb * n, f_t);
    out.normal_n = abs(fn_s);
    var mk = mk_in;
    if ((params.flags & FLAG_ROLLING) != 0u) {
        let w_r = wa - wb;
        let w_rt = w_r - dot(w_r, n) * n;
        let k_r = 2.25 * k_n * pp.mu_r * pp.mu_r * r_star * r_star;
        mk = rotate_onto_plane(mk, n) - k_r * dt * w_rt;
        let m_max = pp.mu_r * r_star * abs(fn_s);
        let len = length(mk);
        var m: vec3<f32>;
        if (len >= m_max) {
            if (len > 0.0) {
                mk = mk * (m_max / len);
            } else {
                mk = vec3<f32>(0.0);
            }
            m = mk;
        } else {
            let c_r = pp.eta_r * 2.0 * sqrt(i_r * k_r);
            m = mk - c_r * w_rt;
        }
        out.torque_a += m;
        out.torque_b -= m;
    }
    out.xi = xi;
    out.mk = mk;
    return out;
}

fn conductance(pp: PairGpu, r_star: f32, delta: f32, lens2: f32) -> f32 {
    var sqrt_a: f32;
    if (params.heat_area == 0u) {
        sqrt_a = sqrt(3.14159265358979 * r_star * delta);
    } else if (params.heat_area == 1u) {
        sqrt_a = sqrt(3.14159265358979 * max(lens2, 0.0));
    } else {
        sqrt_a = sqrt(r_star * delta);
    }
    return pp.k_heat * sqrt_a * pp.area_correction;
}

struct PairOut {
    m: Mech,
    heat_a: f32,
    overlap_ratio: f32,
}

// A particle pair in canonical orientation (props[ia].id < props[ib].id), of the heap whose
// material pairs start at `pair_base` (both particles are of one heap).
fn particle_pair(ia: u32, ib: u32, pair_base: u32, prev_xi: vec3<f32>, prev_mk: vec3<f32>) -> PairOut {
    let pa = props[ia];
    let pb = props[ib];
    let d = vec3<f32>(pos[ia].xyz - pos[ib].xyz) * params.unit_m;
    let dist = length(d);
    let n = d / dist;
    let delta = pa.radius + pb.radius - dist;
    let r_star = pa.radius * pb.radius / (pa.radius + pb.radius);
    let m_star = pa.mass * pb.mass / (pa.mass + pb.mass);
    let iia = pa.inertia + pa.mass * pa.radius * pa.radius;
    let iib = pb.inertia + pb.mass * pb.radius * pb.radius;
    let pp = pairs[pair_base + pa.material * params.n_materials + pb.material];
    var out: PairOut;
    out.m = mechanics(pp, n, delta, r_star, m_star, vel[ia].xyz, omega[ia].xyz, pa.radius,
                      vel[ib].xyz, omega[ib].xyz, pb.radius, iia * iib / (iia + iib), prev_xi, prev_mk);
    out.heat_a = 0.0;
    if ((params.flags & FLAG_HEAT) != 0u) {
        let x = (dist * dist + pa.radius * pa.radius - pb.radius * pb.radius) / (2.0 * dist);
        let lens2 = pa.radius * pa.radius - x * x;
        out.heat_a = conductance(pp, r_star, delta, lens2) * (temp[ib] - temp[ia]);
    }
    out.overlap_ratio = delta / min(pa.radius, pb.radius);
    return out;
}

struct WallHit {
    hit: bool,
    n: vec3<f32>,
    delta: f32,
    wall_vel: vec3<f32>,
}

// Nearest point of wall w to particle i (CPU twin: walls::wall_contact).
fn wall_contact(w: WallGpu, i: u32, r: f32) -> WallHit {
    var out: WallHit;
    out.hit = false;
    out.wall_vel = vec3<f32>(0.0);
    let rel = vec3<f32>(pos[i].xyz - w.point.xyz) * params.unit_m;
    if (w.kind == WALL_PLANE) {
        let s = dot(rel, w.normal.xyz);
        if (s < r) {
            out.hit = true;
            out.n = w.normal.xyz;
            out.delta = r - s;
        }
        return out;
    }
    let radius = w.dims.x;
    let rxy = length(rel.xy);
    var p: vec3<f32>;
    if (w.kind == WALL_DISK) {
        if (abs(rel.z) >= r) {
            return out;
        }
        if (rxy <= radius) {
            p = vec3<f32>(rel.xy, 0.0);
        } else {
            p = vec3<f32>(rel.xy * (radius / rxy), 0.0);
        }
    } else {
        let z_bottom = w.dims.w;
        if ((w.flags & W_LIFTING) != 0u) {
            out.wall_vel = vec3<f32>(0.0, 0.0, w.normal.w);
        }
        let z_top = w.dims.y;
        if (radius - rxy >= r || rxy == 0.0 || rel.z < z_bottom - r || rel.z > z_top + r) {
            return out;
        }
        p = vec3<f32>(rel.xy * (radius / rxy), clamp(rel.z, z_bottom, max(z_top, z_bottom)));
    }
    let d = rel - p;
    let dist = length(d);
    if (dist >= r || dist == 0.0) {
        return out;
    }
    out.hit = true;
    out.n = d / dist;
    out.delta = r - dist;
    return out;
}

@compute @workgroup_size(64)
fn forces(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    // build_list has run: the next kick_drift decides whether the list stays valid.
    if (i == 0u) {
        atomicStore(&status[2], 0u);
    }
    if (i >= params.n) {
        return;
    }
    let base = i * K_SLOTS;
    if ((pflags[i] & P_ACTIVE) == 0u) {
        force[i] = vec4<f32>(0.0);
        torque[i] = vec4<f32>(0.0);
        slots_new[base].partner = EMPTY;
        return;
    }
    let pi = props[i];
    let hp = heaps[pi.heap];
    if (hp.frozen != 0u) {
        // Not stepped: its histories carried to the other parity unchanged, its loads kept.
        for (var s = 0u; s < K_SLOTS; s++) {
            slots_new[base + s] = slots_old[base + s];
            if (slots_old[base + s].partner == EMPTY) {
                break;
            }
        }
        return;
    }
    let p = pos[i].xyz;
    var f = pi.mass * params.gravity.xyz;
    var t = vec3<f32>(0.0);
    var q = 0.0;
    var ratio = 0.0;
    var count = 0u;
    let nb_base = i * NB_SLOTS;
    for (var e = 0u; e < NB_SLOTS; e++) {
        let j = nbr[nb_base + e];
        if (j == EMPTY) {
            break;
        }
        if ((pflags[j] & P_ACTIVE) == 0u) {
            continue;
        }
        let d = vec3<f32>(p - pos[j].xyz) * params.unit_m;
        let reach = pi.radius + props[j].radius;
        if (dot(d, d) >= reach * reach) {
            continue;
        }
        let id_j = props[j].id;
        var prev_xi = vec3<f32>(0.0);
        var prev_mk = vec3<f32>(0.0);
        for (var s2 = 0u; s2 < K_SLOTS; s2++) {
            let partner = slots_old[base + s2].partner;
            if (partner == EMPTY) {
                break;
            }
            if (partner == id_j) {
                prev_xi = slots_old[base + s2].xi;
                prev_mk = slots_old[base + s2].mk;
                break;
            }
        }
        // One evaluation in canonical orientation (no divergent branches around it).
        let i_is_a = pi.id < id_j;
        let out = particle_pair(select(j, i, i_is_a), select(i, j, i_is_a), hp.pair_base,
                                prev_xi, prev_mk);
        let sign = select(-1.0, 1.0, i_is_a);
        f += sign * out.m.force_a;
        t += select(out.m.torque_b, out.m.torque_a, i_is_a);
        q += sign * out.heat_a;
        ratio = max(ratio, out.overlap_ratio);
        if (count < K_SLOTS) {
            var sl: Slot;
            sl.xi = out.m.xi;
            sl.partner = id_j;
            sl.mk = out.m.mk;
            sl.normal_n = out.m.normal_n;
            slots_new[base + count] = sl;
        } else {
            atomicOr(&status[heap_word(pi.heap, 0u)], STATUS_OVERFLOW);
        }
        count += 1u;
    }
    if (count < K_SLOTS) {
        slots_new[base + count].partner = EMPTY;
    }
    atomicMax(&status[heap_word(pi.heap, 1u)], count);

    let v = vel[i].xyz;
    let w = omega[i].xyz;
    for (var wi = 0u; wi < params.n_walls; wi++) {
        let wall = walls[hp.wall_base + wi];
        let ws = i * params.n_walls + wi;
        if ((wall.flags & W_ACTIVE) == 0u) {
            wall_slots[ws].partner = EMPTY;
            continue;
        }
        let hit = wall_contact(wall, i, pi.radius);
        if (!hit.hit) {
            wall_slots[ws].partner = EMPTY;
            continue;
        }
        let old = wall_slots[ws];
        var prev_xi = vec3<f32>(0.0);
        var prev_mk = vec3<f32>(0.0);
        if (old.partner != EMPTY) {
            prev_xi = old.xi;
            prev_mk = old.mk;
        }
        let pp = pairs[hp.pair_base + pi.material * params.n_materials + wall.material];
        let i_r = pi.inertia + pi.mass * pi.radius * pi.radius;
        let m = mechanics(pp, hit.n, hit.delta, pi.radius, pi.mass, v, w, pi.radius,
                          hit.wall_vel, vec3<f32>(0.0), 0.0, i_r, prev_xi, prev_mk);
        f += m.force_a;
        t += m.torque_a;
        if ((params.flags & FLAG_HEAT) != 0u && (wall.flags & W_FIXED_T) != 0u) {
            let lens2 = 2.0 * pi.radius * hit.delta - hit.delta * hit.delta;
            q += conductance(pp, pi.radius, hit.delta, lens2) * (wall.dims.z - temp[i]);
        }
        ratio = max(ratio, hit.delta / pi.radius);
        var sl: Slot;
        sl.xi = m.xi;
        sl.partner = wi;
        sl.mk = m.mk;
        sl.normal_n = m.normal_n;
        wall_slots[ws] = sl;
    }
    if (!(all(abs(f) < vec3<f32>(3.0e38)) && all(abs(t) < vec3<f32>(3.0e38)))) {
        atomicOr(&status[heap_word(pi.heap, 0u)], STATUS_NONFINITE);
    }
    force[i] = vec4<f32>(f, q);
    torque[i] = vec4<f32>(t, ratio);
}
