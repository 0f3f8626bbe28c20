// Force chains: one screen-space segment per particle-particle contact, between the two
// centres, drawn over the faded spheres (a second pass with its own depth). Instance
// i * K_SLOTS + s is slot s of particle i; a contact is drawn from its lower-id side only.
// Width and colour follow the normal force on the view's range; the depth is 1 - t, so the
// strongest chains lie on top whatever the draw order.
//
// CPU twin: chain_vs -> none: render only (a picture; tests/render.rs checks it against golden images)
// CPU twin: chain_fs -> none: render only (a picture; tests/render.rs checks it against golden images)

struct ChainOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec3<f32>,
}

fn hidden_chain() -> ChainOut {
    var o: ChainOut;
    o.clip = hidden_clip();
    o.colour = vec3<f32>(0.0);
    return o;
}

@vertex
fn chain_vs(@builtin(vertex_index) vi: u32, @builtin(instance_index) inst: u32) -> ChainOut {
    let i = inst / K_SLOTS;
    let s = inst % K_SLOTS;
    if (!is_active(i)) {
        return hidden_chain();
    }
    // The slot list ends at the first empty slot; entries after it are stale.
    for (var q = 0u; q <= s; q++) {
        if (slots[i * K_SLOTS + q].partner == EMPTY) {
            return hidden_chain();
        }
    }
    let sl = slots[i * K_SLOTS + s];
    if (props[i].id > sl.partner) {
        return hidden_chain();
    }
    let jj = id_map[sl.partner];
    if (jj == 0u) {
        return hidden_chain();
    }
    let a = view.view_proj * vec4<f32>(centre_m(i), 1.0);
    let b = view.view_proj * vec4<f32>(centre_m(jj - 1u), 1.0);
    let half_px = 0.5 * view.viewport.xy;
    let pa = a.xy / a.w * half_px;
    let pb = b.xy / b.w * half_px;
    var dir = pb - pa;
    let len = length(dir);
    if (len < 1e-6) {
        return hidden_chain();
    }
    dir /= len;
    let nrm = vec2<f32>(-dir.y, dir.x);
    let t = normalise(sl.normal_n, view.range.x, view.range.y, u32(view.range.z));
    let width = mix(view.style.y, view.style.z, t);
    let q = quad_corner(vi);
    let along = 0.5 * (q.x + 1.0);
    // Half a width past each centre, so that segments of a chain join without gaps.
    let p = mix(pa, pb, along) + dir * (q.x * 0.5 * width) + nrm * (q.y * 0.5 * width);
    var o: ChainOut;
    o.clip = vec4<f32>(p / half_px, 1.0 - 0.999 * t, 1.0);
    o.colour = srgb_to_linear(colormap(u32(view.range.w), t));
    return o;
}

@fragment
fn chain_fs(in: ChainOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.colour, 1.0);
}
