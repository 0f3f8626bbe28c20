// The view uniform of every render pass (mirror of src/render/view.rs `View`) and helpers
// that need no buffer.

struct View {
    view_proj: mat4x4<f32>,
    // xyz: camera position (m, from the anchor); w: 1 perspective, 0 orthographic.
    eye: vec4<f32>,
    // Unit view direction, camera right and up (world).
    forward: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    // xyz: unit direction towards the light; w: ambient share.
    light: vec4<f32>,
    // The anchor in position units, and (xyz) its remainder below one unit (m); w: unit (m).
    anchor: vec4<i32>,
    anchor_frac: vec4<f32>,
    // Base disk: xyz centre of its top (m, from the anchor), w radius (m).
    base: vec4<f32>,
    // Colour range: lo, hi, log (0/1), colour map (0 viridis, 1 inferno).
    range: vec4<f32>,
    // x: fade towards white (0..1); y, z: force-chain width at the low and high end (px).
    style: vec4<f32>,
    // Half-section cut: xyz normal of the removed half-space, w: 1 when on; the point.
    cut: vec4<f32>,
    cut_point: vec4<f32>,
    // Target width, height (px); z: columns left of the base centre (silhouette); w: m per px.
    viewport: vec4<f32>,
    // n (buffer length), colour mode, number of walls, index of the base wall.
    counts: vec4<u32>,
    // Silhouette: cos(az), sin(az), 1 / pixel (1/m); w: unused.
    sil: vec4<f32>,
    // The cylinder while it holds the fill: radius, bottom and top z (m from the anchor),
    // w: 1 when drawn.
    cylinder: vec4<f32>,
    // The picture's area clear of the labels: centre x, y and width, height (px).
    content: vec4<f32>,
    // x: the heap drawn (a batch's solver holds several; 0 alone); yzw: unused.
    heap: vec4<u32>,
}

const MODE_MATERIAL: u32 = 0u;
const MODE_SPEED: u32 = 1u;
const MODE_HEIGHT: u32 = 2u;
const MODE_TEMPERATURE: u32 = 3u;

// A clip position outside the view: the primitive is dropped.
fn hidden_clip() -> vec4<f32> {
    return vec4<f32>(4.0, 4.0, 4.0, 1.0);
}

// Corners of a quad as two triangles, in [-1, 1]^2.
fn quad_corner(vi: u32) -> vec2<f32> {
    var q = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    return q[vi % 6u];
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + 0.055) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}
