// forces.wgsl: contact detection with history and the contact law (docs/model.md 1): its
// terms hertz_normal, mindlin_tangential, tangential_torque and epsd_rolling, composed by
// mechanics, each under its CPU twin's name and in its order (physics::law); walls and
// conduction.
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
// CPU twin: pair_loads -> physics::Solver::pairs
// CPU twin: wall_loads -> physics::wall_pair
// CPU twin: particle_pair -> physics::pair
// CPU twin: wall_contact -> physics::walls::wall_contact
// CPU twin: drum_spin_rad_s -> physics::walls::drum_spin_rad_s
// CPU twin: shell_point -> physics::walls::shell_point
// CPU twin: mechanics -> physics::law::mechanics
// CPU twin: hertz_normal -> physics::contact::hertz_normal
// CPU twin: mindlin_tangential -> physics::contact::mindlin_tangential
// CPU twin: tangential_torque -> physics::contact::tangential_torque
// CPU twin: epsd_rolling -> physics::rolling::epsd_rolling
// CPU twin: conductance -> physics::heat::conductance
// CPU twin: rotate_onto_plane -> physics::contact::rotate_onto_plane

const TSUJI_DAMPING: f32 = 1.8257418583505538; // 2 sqrt(5/6), contact::TSUJI_DAMPING
const EPSD_STIFFNESS: f32 = 2.25; // k_r / (k_n mu_r^2 R*^2), rolling::EPSD_STIFFNESS

// One contact seen from side a (law::Geometry): unit normal from b to a, overlap (m),
// R* (m), m* (kg).
struct Geometry {
    n: vec3<f32>,
    delta: f32,
    r_star: f32,
    m_star: f32,
}

// One side's motion at the contact (law::Side): velocity, spin, lever (radius; 0: a wall).
struct Side {
    vel: vec3<f32>,
    omega: vec3<f32>,
    lever: f32,
}

// The Hertz normal term (contact::Normal): contact radius, k_n, gamma_n, F_n . n.
struct Normal {
    contact_radius: f32,
    k_n: f32,
    gamma_n: f32,
    f_n: f32,
}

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

fn hertz_normal(pp: PairGpu, g: Geometry, vn: f32) -> Normal {
    var out: Normal;
    out.contact_radius = sqrt(g.r_star * g.delta);
    let s_n = 2.0 * pp.e_star * out.contact_radius;
    out.k_n = (2.0 / 3.0) * s_n;
    out.gamma_n = -TSUJI_DAMPING * pp.beta * sqrt(s_n * g.m_star);
    out.f_n = out.k_n * g.delta - out.gamma_n * vn;
    if ((params.flags & FLAG_CLAMP) != 0u && out.f_n < 0.0) {
        out.f_n = 0.0;
    }
    return out;
}

// The Coulomb limit as on the CPU: the spring alone past mu |F_n| slides (cut back, no
// damping), else spring plus damping capped; no friction without compression.
fn mindlin_tangential(pp: PairGpu, g: Geometry, normal: Normal, v_t: vec3<f32>,
                      xi: ptr<function, vec3<f32>>) -> vec3<f32> {
    let s_t = 8.0 * pp.g_star * normal.contact_radius;
    let gamma_t = normal.gamma_n * pp.shear_damping_ratio;
    *xi = rotate_onto_plane(*xi, g.n) + v_t * params.dt;
    let f_max = pp.mu_s * max(normal.f_n, 0.0);
    let spring = -s_t * *xi;
    let spring_len = length(spring);
    if (spring_len > f_max) {
        let scale = f_max / spring_len;
        *xi = *xi * scale;
        return spring * scale;
    }
    let f_t = spring - gamma_t * v_t;
    let len = length(f_t);
    if (len > f_max) {
        return f_t * (f_max / len);
    }
    return f_t;
}

fn tangential_torque(n: vec3<f32>, lever: f32, f_t: vec3<f32>) -> vec3<f32> {
    return cross(-lever * n, f_t);
}

fn epsd_rolling(pp: PairGpu, g: Geometry, normal: Normal, i_r: f32, w_r: vec3<f32>,
                mk: ptr<function, vec3<f32>>) -> vec3<f32> {
    let w_rt = w_r - dot(w_r, g.n) * g.n;
    let k_r = EPSD_STIFFNESS * normal.k_n * pp.mu_r * pp.mu_r * g.r_star * g.r_star;
    *mk = rotate_onto_plane(*mk, g.n) - k_r * params.dt * w_rt;
    let m_max = pp.mu_r * g.r_star * abs(normal.f_n);
    let len = length(*mk);
    if (len >= m_max) {
        if (len > 0.0) {
            *mk = *mk * (m_max / len);
        } else {
            *mk = vec3<f32>(0.0);
        }
        return *mk;
    }
    let c_r = pp.eta_r * 2.0 * sqrt(i_r * k_r);
    return *mk - c_r * w_rt;
}

// The law of one contact from its springs so far, composed as law::mechanics does.
fn mechanics(pp: PairGpu, g: Geometry, a: Side, b: Side, i_r: f32, xi_in: vec3<f32>,
             mk_in: vec3<f32>) -> Mech {
    let v_r = a.vel - b.vel;
    let vn = dot(v_r, g.n);
    let v_t = v_r - vn * g.n - cross(a.lever * a.omega + b.lever * b.omega, g.n);
    let normal = hertz_normal(pp, g, vn);
    var xi = xi_in;
    let f_t = mindlin_tangential(pp, g, normal, v_t, &xi);
    var out: Mech;
    out.force_a = normal.f_n * g.n + f_t;
    out.torque_a = tangential_torque(g.n, a.lever, f_t);
    out.torque_b = tangential_torque(g.n, b.lever, f_t);
    out.normal_n = abs(normal.f_n);
    var mk = mk_in;
    if ((params.flags & FLAG_ROLLING) != 0u) {
        let m = epsd_rolling(pp, g, normal, i_r, a.omega - b.omega, &mk);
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
    let g = Geometry(n, delta, r_star, m_star);
    let a = Side(vel[ia].xyz, omega[ia].xyz, pa.radius);
    let b = Side(vel[ib].xyz, omega[ib].xyz, pb.radius);
    var out: PairOut;
    out.m = mechanics(pp, g, a, b, iia * iib / (iia + iib), prev_xi, prev_mk);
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
    wall_spin: vec3<f32>,
}

// The spin-up law: a drum's angular speed `since_s` after the release, turning up linearly
// from rest to `omega` (rad/s) over `spin_up_s`.
fn drum_spin_rad_s(omega: f32, spin_up_s: f32, since_s: f32) -> f32 {
    if (since_s >= spin_up_s) {
        return omega;
    }
    return omega * since_s / spin_up_s;
}

// Nearest point of wall w to particle i, and a turning wall's velocity there and its spin
// (CPU twin: walls::wall_contact).
fn wall_contact(w: WallGpu, i: u32, r: f32) -> WallHit {
    var out = still_wall_contact(w, i, r);
    if (out.hit && (w.flags & W_SPINNING) != 0u) {
        // The contact point relative to the wall's point, which lies on the axis.
        let rel = vec3<f32>(pos[i].xyz - w.point.xyz) * params.unit_m;
        let p = rel - (r - out.delta) * out.n;
        out.wall_spin = vec3<f32>(0.0, drum_spin_rad_s(w.normal.w, w.spin_up_s, w.dims.w), 0.0);
        out.wall_vel += cross(out.wall_spin, p);
    }
    return out;
}

// The nearest point of the inside of a cylindrical shell of `radius` to a sphere of radius
// r whose centre is (a, b) across the axis and h along it, the shell from h_lo to h_hi along
// it: (a, b) moved onto the shell, h clamped, and w = 1; w = 0 when the sphere cannot reach
// it (CPU twin: walls::shell_point).
fn shell_point(a: f32, b: f32, h: f32, radius: f32, r: f32, h_lo: f32, h_hi: f32) -> vec4<f32> {
    let rho = length(vec2<f32>(a, b));
    if (radius - rho >= r || rho == 0.0 || h < h_lo - r || h > h_hi + r) {
        return vec4<f32>(0.0);
    }
    let s = radius / rho;
    return vec4<f32>(a * s, b * s, clamp(h, h_lo, max(h_hi, h_lo)), 1.0);
}

// wall_contact of the wall's shape alone (a turning wall's velocity not yet added).
fn still_wall_contact(w: WallGpu, i: u32, r: f32) -> WallHit {
    var out: WallHit;
    out.hit = false;
    out.wall_vel = vec3<f32>(0.0);
    out.wall_spin = vec3<f32>(0.0);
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
    var p: vec3<f32>;
    if (w.kind == WALL_DRUM) {
        // The shell about the y axis, w.dims.y either side of the centre.
        let q = shell_point(rel.x, rel.z, rel.y, radius, r, -w.dims.y, w.dims.y);
        if (q.w == 0.0) {
            return out;
        }
        p = q.xzy;
    } else if (w.kind == WALL_DISK) {
        let rxy = length(rel.xy);
        if (abs(rel.z) >= r) {
            return out;
        }
        if (rxy <= radius) {
            p = vec3<f32>(rel.xy, 0.0);
        } else {
            p = vec3<f32>(rel.xy * (radius / rxy), 0.0);
        }
    } else {
        if ((w.flags & W_LIFTING) != 0u) {
            out.wall_vel = vec3<f32>(0.0, 0.0, w.normal.w);
        }
        // From the bottom (raised by w.dims.w) to the top, w.dims.y above the centre.
        let q = shell_point(rel.x, rel.y, rel.z, radius, r, w.dims.w, w.dims.y);
        if (q.w == 0.0) {
            return out;
        }
        p = q.xyz;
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

// A particle's loads so far: force (N), torque (N m), heat rate (W), the largest overlap
// ratio and how many particle contacts it has.
struct Loads {
    f: vec3<f32>,
    t: vec3<f32>,
    q: f32,
    ratio: f32,
    count: u32,
}

// A frozen heap's particle: its histories carried to the other parity unchanged.
fn carry_frozen(base: u32) {
    for (var s = 0u; s < K_SLOTS; s++) {
        slots_new[base + s] = slots_old[base + s];
        if (slots_old[base + s].partner == EMPTY) {
            break;
        }
    }
}

// The springs particle i kept with partner `id_j` (its old slot list at `base`), or none.
fn old_springs(base: u32, id_j: u32) -> Slot {
    var found: Slot;
    found.xi = vec3<f32>(0.0);
    found.mk = vec3<f32>(0.0);
    for (var s = 0u; s < K_SLOTS; s++) {
        let partner = slots_old[base + s].partner;
        if (partner == EMPTY) {
            break;
        }
        if (partner == id_j) {
            return slots_old[base + s];
        }
    }
    return found;
}

// Particle i's particle contacts, walked in its neighbour list's order: each touching pair
// evaluated once in canonical orientation (no divergent branches around it), its new slot
// written, its loads added.
fn pair_loads(i: u32, pi: Props, hp: HeapGpu, start: Loads) -> Loads {
    var l = start;
    let p = pos[i].xyz;
    let base = i * K_SLOTS;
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
        let old = old_springs(base, id_j);
        let i_is_a = pi.id < id_j;
        let out = particle_pair(select(j, i, i_is_a), select(i, j, i_is_a), hp.pair_base,
                                old.xi, old.mk);
        let sign = select(-1.0, 1.0, i_is_a);
        l.f += sign * out.m.force_a;
        l.t += select(out.m.torque_b, out.m.torque_a, i_is_a);
        l.q += sign * out.heat_a;
        l.ratio = max(l.ratio, out.overlap_ratio);
        if (l.count < K_SLOTS) {
            var sl: Slot;
            sl.xi = out.m.xi;
            sl.partner = id_j;
            sl.mk = out.m.mk;
            sl.normal_n = out.m.normal_n;
            slots_new[base + l.count] = sl;
        } else {
            atomicOr(&status[heap_word(pi.heap, 0u)], STATUS_OVERFLOW);
        }
        l.count += 1u;
    }
    if (l.count < K_SLOTS) {
        slots_new[base + l.count].partner = EMPTY;
    }
    return l;
}

// Particle i against each wall of its heap (one slot a wall), after its particle contacts.
fn wall_loads(i: u32, pi: Props, hp: HeapGpu, start: Loads) -> Loads {
    var l = start;
    let a = Side(vel[i].xyz, omega[i].xyz, pi.radius);
    let i_r = pi.inertia + pi.mass * pi.radius * pi.radius;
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
        let g = Geometry(hit.n, hit.delta, pi.radius, pi.mass);
        let b = Side(hit.wall_vel, hit.wall_spin, 0.0);
        let m = mechanics(pp, g, a, b, i_r, prev_xi, prev_mk);
        l.f += m.force_a;
        l.t += m.torque_a;
        if ((params.flags & FLAG_HEAT) != 0u && (wall.flags & W_FIXED_T) != 0u) {
            let lens2 = 2.0 * pi.radius * hit.delta - hit.delta * hit.delta;
            l.q += conductance(pp, pi.radius, hit.delta, lens2) * (wall.dims.z - temp[i]);
        }
        l.ratio = max(l.ratio, hit.delta / pi.radius);
        var sl: Slot;
        sl.xi = m.xi;
        sl.partner = wi;
        sl.mk = m.mk;
        sl.normal_n = m.normal_n;
        wall_slots[ws] = sl;
    }
    return l;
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
    if ((pflags[i] & P_ACTIVE) == 0u) {
        force[i] = vec4<f32>(0.0);
        torque[i] = vec4<f32>(0.0);
        slots_new[i * K_SLOTS].partner = EMPTY;
        return;
    }
    let pi = props[i];
    let hp = heaps[pi.heap];
    if (hp.frozen != 0u) {
        // Not stepped: its loads kept.
        carry_frozen(i * K_SLOTS);
        return;
    }
    var l = Loads(pi.mass * params.gravity.xyz, vec3<f32>(0.0), 0.0, 0.0, 0u);
    l = pair_loads(i, pi, hp, l);
    atomicMax(&status[heap_word(pi.heap, 1u)], l.count);
    l = wall_loads(i, pi, hp, l);
    if (!(all(abs(l.f) < vec3<f32>(3.0e38)) && all(abs(l.t) < vec3<f32>(3.0e38)))) {
        atomicOr(&status[heap_word(pi.heap, 0u)], STATUS_NONFINITE);
    }
    force[i] = vec4<f32>(l.f, l.q);
    torque[i] = vec4<f32>(l.t, l.ratio);
}
