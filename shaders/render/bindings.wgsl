// What every render pass sees (group 0): the view uniform and the solver's own particle
// buffers, read-only (slots: src/render/view.rs). Positions are the solver's fixed-point
// units; `centre_m` turns them into metres from the view's anchor (the base centre), exactly
// in integers first, then in f32.

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> pos: array<vec4<i32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> props: array<Props>;
@group(0) @binding(4) var<storage, read> pflags: array<u32>;
@group(0) @binding(5) var<storage, read> temp: array<f32>;
@group(0) @binding(6) var<storage, read> slots: array<Slot>;
@group(0) @binding(7) var<storage, read> wall_slots: array<Slot>;
// Index + 1 of each particle id (0: not active), written by prepare.wgsl.
@group(0) @binding(8) var<storage, read> id_map: array<u32>;

fn centre_m(i: u32) -> vec3<f32> {
    return vec3<f32>(pos[i].xyz - view.anchor.xyz) * view.anchor_frac.w - view.anchor_frac.xyz;
}

// Active, and of the heap drawn.
fn is_active(i: u32) -> bool {
    return (pflags[i] & P_ACTIVE) != 0u && props[i].heap == view.heap.x;
}

// A colour-map colour (linear light) of a value in the view's range.
fn mapped(v: f32) -> vec3<f32> {
    let t = normalise(v, view.range.x, view.range.y, u32(view.range.z));
    return srgb_to_linear(colormap(u32(view.range.w), t));
}
