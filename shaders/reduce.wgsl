// reduce.wgsl: the scalars read back after a batch of steps (the CPU keeps its largest
// overlap ratio as a field, Solver::max_overlap_ratio, gathered in Solver::gather).
// One workgroup of 256: thread t sums particles t, t + 256, ... in that order, then a fixed
// tree combines the 256 partial sums, so the result does not depend on scheduling.
// Outputs: scalars (kinetic energies, largest overlap ratio, active count, status).
//
// CPU twin: reduce -> physics::Solver::kinetic_energy
// CPU twin: reduce -> physics::Solver::translational_kinetic_energy

var<workgroup> ke_t: array<f32, 256>;
var<workgroup> ke_r: array<f32, 256>;
var<workgroup> ov: array<f32, 256>;
var<workgroup> act: array<u32, 256>;

@compute @workgroup_size(256)
fn reduce(@builtin(local_invocation_id) lid: vec3<u32>) {
    var a = 0.0;
    var b = 0.0;
    var m = 0.0;
    var k = 0u;
    for (var i = lid.x; i < params.n; i += 256u) {
        if ((pflags[i] & P_ACTIVE) != 0u) {
            let pr = props[i];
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
        scalars.ke_trans = ke_t[0];
        scalars.ke_rot = ke_r[0];
        scalars.max_overlap_ratio = ov[0];
        scalars.active_count = act[0];
        scalars.status = atomicLoad(&status[0]);
        scalars.max_contacts = atomicLoad(&status[1]);
        scalars.too_fast_speed = bitcast<f32>(atomicLoad(&status[3]));
    }
}
