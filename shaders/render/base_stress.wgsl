// Base stress: a top view (orthographic, looking down, x to the right, y up) of the
// particles touching the base, each a disc coloured by its contact's normal stress
// F_n / (pi r^2) (the normal force over the particle's cross-section, Pa) on the view's
// range, over the base disk drawn in light grey.
//
// CPU twin: stress_vs -> none: render only (a picture; tests/render.rs checks it against golden images)
// CPU twin: stress_fs -> none: render only (a picture; tests/render.rs checks it against golden images)

struct StressOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(perspective, sample) px: vec2<f32>,
    @location(1) @interpolate(flat) disc: vec3<f32>,
    @location(2) @interpolate(flat) colour: vec3<f32>,
}

fn top_view_px(c: vec2<f32>) -> vec2<f32> {
    let m = view.viewport.w;
    return vec2<f32>(view.content.x + c.x / m, view.content.y - c.y / m);
}

fn px_to_clip(p: vec2<f32>) -> vec4<f32> {
    return vec4<f32>(p.x / view.viewport.x * 2.0 - 1.0, 1.0 - p.y / view.viewport.y * 2.0, 0.5, 1.0);
}

@vertex
fn stress_vs(@builtin(vertex_index) vi: u32, @builtin(instance_index) inst: u32) -> StressOut {
    var o: StressOut;
    // Instance 0 is the base disk; particle i is instance i + 1.
    var centre = view.base.xy;
    var radius = view.base.w;
    var colour = srgb_to_linear(vec3<f32>(0.85));
    if (inst > 0u) {
        let i = inst - 1u;
        let ws = wall_slots[i * max(view.counts.z, 1u) + view.counts.w];
        if (!is_active(i) || ws.partner == EMPTY) {
            o.clip = hidden_clip();
            return o;
        }
        centre = centre_m(i).xy;
        radius = props[i].radius;
        colour = mapped(ws.normal_n / (3.14159265 * radius * radius));
    }
    let c = top_view_px(centre);
    let r = radius / view.viewport.w;
    let p = c + quad_corner(vi) * (r + 1.0);
    o.clip = px_to_clip(p);
    o.px = p;
    o.disc = vec3<f32>(c, r);
    o.colour = colour;
    return o;
}

@fragment
fn stress_fs(in: StressOut) -> @location(0) vec4<f32> {
    let d = in.px - in.disc.xy;
    if (dot(d, d) > in.disc.z * in.disc.z) {
        discard;
    }
    return vec4<f32>(in.colour, 1.0);
}
