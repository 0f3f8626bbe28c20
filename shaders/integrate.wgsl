// integrate.wgsl: velocity Verlet, the two half kicks around the drift.
// kick_drift: v += dt/2 F/m, w += dt/2 T/I, x += v dt (fixed point, rounded to the nearest
//             unit, the remainder carried in pos_frac: an increment below an f32 ulp of the
//             coordinate is kept, without bias), then particles
//             below the removal height become inactive; a particle that moved more than
//             half the skin since the neighbour list was built marks the list stale, and
//             one that moved farther in one step than a contact can resolve sets
//             STATUS_TOO_FAST.
//             Thread w (< n_walls n_heaps) raises a lifting cylinder by
//             cylinder_lift_m(speed, dt) and moves a turning wall's clock on by dt.
//             A frozen heap's particles and walls are not moved.
// kick_heat:  v += dt/2 F/m, w += dt/2 T/I; T += dt Q / C when heat is on.
// Inputs: force, torque, props, pflags; outputs: pos, vel, omega, temp, pflags.
// Workgroup: 64 threads, one per particle.
//
// CPU twin: kick_drift -> physics::step::kick_drift_one
// CPU twin: kick_drift -> physics::Solver::check_moves
// CPU twin: kick_heat -> physics::step::kick_heat_one
// CPU twin: cylinder_lift_m -> physics::walls::cylinder_lift_m

// The lift law: how far a cylinder lifting at `speed` (m/s) rises in `since_s` seconds (m).
fn cylinder_lift_m(speed: f32, since_s: f32) -> f32 {
    return speed * since_s;
}

@compute @workgroup_size(64)
fn kick_drift(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    // A lifting cylinder rises by v dt a step (forces, the next pass, reads it), unless
    // its heap is frozen.
    if (i < params.n_walls * params.n_heaps && (walls[i].flags & W_LIFTING) != 0u
        && heaps[i / params.n_walls].frozen == 0u) {
        walls[i].dims.w += cylinder_lift_m(walls[i].normal.w, params.dt);
    }
    // A turning wall's clock since the release (its spin-up reads it), likewise.
    if (i < params.n_walls * params.n_heaps && (walls[i].flags & W_SPINNING) != 0u
        && heaps[i / params.n_walls].frozen == 0u) {
        walls[i].dims.w += params.dt;
    }
    if (i >= params.n) {
        return;
    }
    let fl = pflags[i];
    if ((fl & P_ACTIVE) == 0u) {
        return;
    }
    if ((fl & P_FIXED) != 0u || frozen(i)) {
        return;
    }
    let pr = props[i];
    let h = 0.5 * params.dt;
    let v = vel[i].xyz + h * force[i].xyz / pr.mass;
    let w = omega[i].xyz + h * torque[i].xyz / pr.inertia;
    vel[i] = vec4<f32>(v, 0.0);
    omega[i] = vec4<f32>(w, 0.0);
    let want = v * (params.dt * params.inv_unit) + pos_frac[i].xyz;
    let stepf = round(want);
    // Farther than a contact can resolve: stop the run at the batch's end (before it
    // could fly through a wall and count as removed).
    let max_step = f32(params.cell_and_removal.w);
    if (dot(stepf, stepf) > max_step * max_step) {
        atomicOr(&status[heap_word(pr.heap, 0u)], STATUS_TOO_FAST);
        atomicMax(&status[heap_word(pr.heap, 3u)], bitcast<u32>(length(v)));
    }
    pos_frac[i] = vec4<f32>(want - stepf, 0.0);
    let p = pos[i].xyz + vec3<i32>(stepf);
    pos[i] = vec4<i32>(p, 0);
    if (p.z < params.cell_and_removal.y) {
        pflags[i] = fl & ~P_ACTIVE;
        return;
    }
    let moved = vec3<f32>(p - ref_pos[i].xyz);
    let half_skin = 0.5 * f32(params.cell_and_removal.z);
    if (dot(moved, moved) > half_skin * half_skin) {
        atomicOr(&status[2], 1u);
    }
}

@compute @workgroup_size(64)
fn kick_heat(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n) {
        return;
    }
    let fl = pflags[i];
    if ((fl & P_ACTIVE) == 0u || frozen(i)) {
        return;
    }
    let pr = props[i];
    if ((params.flags & FLAG_HEAT) != 0u) {
        temp[i] = temp[i] + params.dt * force[i].w / pr.heat_capacity;
    }
    if ((fl & P_FIXED) != 0u) {
        return;
    }
    let h = 0.5 * params.dt;
    vel[i] = vec4<f32>(vel[i].xyz + h * force[i].xyz / pr.mass, 0.0);
    omega[i] = vec4<f32>(omega[i].xyz + h * torque[i].xyz / pr.inertia, 0.0);
}
