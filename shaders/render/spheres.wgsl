// Sphere impostors with exact depth (shared by the shaded, temperature and force-chain
// views) and the base disk. One instance per particle buffer entry: a camera-facing quad
// that bounds the sphere's outline; the fragment intersects its ray with the sphere,
// discards a miss and writes the hit's depth. The world position is interpolated per sample,
// so with 4x MSAA the outline is antialiased. `sphere_colour` (linear light) comes from the
// view's own file.
//
// CPU twin: sphere_vs -> none: render only (a picture; tests/render.rs checks it against golden images)
// CPU twin: sphere_fs -> none: render only (a picture; tests/render.rs checks it against golden images)
// CPU twin: base_vs -> none: render only (a picture; tests/render.rs checks it against golden images)
// CPU twin: base_fs -> none: render only (a picture; tests/render.rs checks it against golden images)
// CPU twin: cylinder_vs -> none: render only (a picture; tests/render.rs checks it against golden images)
// CPU twin: cylinder_fs -> none: render only (a picture; tests/render.rs checks it against golden images)

struct SphereOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(perspective, sample) world: vec3<f32>,
    @location(1) @interpolate(flat) index: u32,
}

struct LitOut {
    @location(0) colour: vec4<f32>,
    @builtin(frag_depth) depth: f32,
}

fn hidden_sphere() -> SphereOut {
    var o: SphereOut;
    o.clip = hidden_clip();
    o.world = vec3<f32>(0.0);
    o.index = 0u;
    return o;
}

fn cut_away(c: vec3<f32>) -> bool {
    return view.cut.w > 0.5 && dot(c - view.cut_point.xyz, view.cut.xyz) > 0.0;
}

@vertex
fn sphere_vs(@builtin(vertex_index) vi: u32, @builtin(instance_index) i: u32) -> SphereOut {
    if (!is_active(i)) {
        return hidden_sphere();
    }
    let c = centre_m(i);
    if (cut_away(c)) {
        return hidden_sphere();
    }
    let r = props[i].radius;
    var ax = view.right.xyz;
    var ay = view.up.xyz;
    var s = r;
    if (view.eye.w > 0.5) {
        // The cone from the eye that touches the sphere cuts the plane through the centre
        // (normal to the line of sight) in a circle of radius r d / sqrt(d^2 - r^2).
        let d = c - view.eye.xyz;
        let dist = length(d);
        let f = d / dist;
        ax = normalize(cross(f, view.up.xyz));
        ay = cross(ax, f);
        s = r * dist / sqrt(max(dist * dist - r * r, 1e-12));
    }
    let q = quad_corner(vi) * (1.02 * s);
    let w = c + q.x * ax + q.y * ay;
    var o: SphereOut;
    o.clip = view.view_proj * vec4<f32>(w, 1.0);
    o.world = w;
    o.index = i;
    return o;
}

fn shade(base: vec3<f32>, n: vec3<f32>, to_eye: vec3<f32>) -> vec3<f32> {
    let l = view.light.xyz;
    let amb = view.light.w;
    let diffuse = max(dot(n, l), 0.0);
    let h = normalize(l + to_eye);
    let spec = pow(max(dot(n, h), 0.0), 48.0) * select(0.0, 0.25, diffuse > 0.0);
    let lit = base * (amb + (1.0 - amb) * diffuse) + vec3<f32>(spec);
    return mix(lit, vec3<f32>(1.0), view.style.x);
}

@fragment
fn sphere_fs(in: SphereOut) -> LitOut {
    let i = in.index;
    let c = centre_m(i);
    let r = props[i].radius;
    // The ray through this sample, from its point on the quad (well conditioned in f32).
    var d = view.forward.xyz;
    if (view.eye.w > 0.5) {
        d = normalize(in.world - view.eye.xyz);
    }
    let oc = in.world - c;
    let b = dot(oc, d);
    let disc = b * b - (dot(oc, oc) - r * r);
    if (disc < 0.0) {
        discard;
    }
    let hit = in.world + (-b - sqrt(disc)) * d;
    let n = (hit - c) / r;
    let clip = view.view_proj * vec4<f32>(hit, 1.0);
    var o: LitOut;
    o.depth = clip.z / clip.w;
    o.colour = vec4<f32>(shade(sphere_colour(i, c), n, -d), 1.0);
    return o;
}

// The base disk: a fan of 64 triangles at the base's top surface, lit from above.
const BASE_SEGMENTS: u32 = 64u;

struct BaseOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(perspective, sample) world: vec3<f32>,
}

@vertex
fn base_vs(@builtin(vertex_index) vi: u32) -> BaseOut {
    let seg = vi / 3u;
    let corner = vi % 3u;
    var p = view.base.xyz;
    if (corner != 0u) {
        let a = 6.283185307 * f32(seg + corner - 1u) / f32(BASE_SEGMENTS);
        p += view.base.w * vec3<f32>(cos(a), sin(a), 0.0);
    }
    var o: BaseOut;
    o.clip = view.view_proj * vec4<f32>(p, 1.0);
    o.world = p;
    return o;
}

@fragment
fn base_fs(in: BaseOut) -> @location(0) vec4<f32> {
    var to_eye = -view.forward.xyz;
    if (view.eye.w > 0.5) {
        to_eye = normalize(view.eye.xyz - in.world);
    }
    // A darker rim marks the edge of the base.
    let rim = length(in.world.xy - view.base.xy) > 0.97 * view.base.w;
    let grey = select(vec3<f32>(0.55), vec3<f32>(0.25), rim);
    return vec4<f32>(shade(grey, vec3<f32>(0.0, 0.0, 1.0), to_eye), 1.0);
}

// The cylinder while it holds the fill: its far half only (the facets whose inside faces the
// camera), so that the particles inside stay in view.
struct WallOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(perspective, sample) world: vec3<f32>,
}

@vertex
fn cylinder_vs(@builtin(vertex_index) vi: u32) -> WallOut {
    let seg = vi / 6u;
    let q = quad_corner(vi);
    let a = 6.283185307 * (f32(seg) + 0.5 * (q.x + 1.0)) / f32(BASE_SEGMENTS);
    let c = view.cylinder;
    let z = select(c.y, c.z, q.y > 0.0);
    let p = vec3<f32>(view.base.x + c.x * cos(a), view.base.y + c.x * sin(a), z);
    var o: WallOut;
    o.clip = view.view_proj * vec4<f32>(p, 1.0);
    o.world = p;
    return o;
}

@fragment
fn cylinder_fs(in: WallOut) -> @location(0) vec4<f32> {
    var to_eye = -view.forward.xyz;
    if (view.eye.w > 0.5) {
        to_eye = normalize(view.eye.xyz - in.world);
    }
    let inward = -normalize(vec3<f32>(in.world.xy - view.base.xy, 0.0));
    if (dot(inward, to_eye) < 0.0) {
        discard;
    }
    return vec4<f32>(shade(vec3<f32>(0.80, 0.84, 0.88), inward, to_eye), 1.0);
}
