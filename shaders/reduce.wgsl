// reduce.wgsl: the scalars read back after a batch of steps (the CPU keeps its largest
// overlap ratio as a field, Solver::max_overlap_ratio, gathered in Solver::gather).
// One workgroup of 256 a heap: thread t of workgroup h sums heap h's particles among
// t, t + 256, ... in that order, then a fixed tree combines the 256 partial sums, so the
// result does not depend on scheduling.
// Outputs: scalars[h] (kinetic energies, largest overlap ratio, active count, status).
//
// CPU twin: reduce -> physics::Solver::kinetic_energy
// CPU twin: reduce -> physics::Solver::translational_kinetic_energy

var<workgroup> ke_t: array<f32, 256>;
var<workgroup> ke_r: array<f32, 256>;
var<workgroup> ov: array<f32, 256>;
var<workgroup> act: array<u32, 256>;

@compute @workgroup_size(256)
fn reduce(@builtin(local_invocation_id) lid: vec3<u32>,
          @builtin(workgroup_id) wid: vec3<u32>) {
    let h = wid.x;
    var a = 0.0;
    var b = 0.0;
    var m = 0.0;
    var k = 0u;
    for (var i = lid.x; i < params.n; i += 256u) {
        if ((pflags[i] & P_ACTIVE) == 0u) {
            continue;
        }
        let pr = props[i];
        if (pr.heap == h) {
            let v = vel[i].xyz;
            let w = omega[i].xyz;
            a += 0.5 * pr.mass * dot(v, v);
            b += 0.5 * pr.inertia * dot(w, w);
            m = max(m, torque[i].w);
            k += 1u;
        }
    }
    ke_t[lid.x] = a;
    ke_r[lid.x] = b;
    ov[lid.x] = m;
    act[lid.x] = k;
    workgroupBarrier();
    for (var off = 128u; off > 0u; off /= 2u) {
        if (lid.x < off) {
            ke_t[lid.x] += ke_t[lid.x + off];
            ke_r[lid.x] += ke_r[lid.x + off];
            ov[lid.x] = max(ov[lid.x], ov[lid.x + off]);
            act[lid.x] += act[lid.x + off];
        }
        workgroupBarrier();
    }
    if (lid.x == 0u) {
        scalars[h].ke_trans = ke_t[0];
        scalars[h].ke_rot = ke_r[0];
        scalars[h].max_overlap_ratio = ov[0];
        scalars[h].active_count = act[0];
        scalars[h].status = atomicLoad(&status[heap_word(h, 0u)]);
        scalars[h].max_contacts = atomicLoad(&status[heap_word(h, 1u)]);
        scalars[h].too_fast_speed = bitcast<f32>(atomicLoad(&status[heap_word(h, 3u)]));
    }
}
