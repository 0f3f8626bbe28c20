// Binary silhouette for the measurement: orthographic view from azimuth az along
// (-sin az, cos az, 0), image column u = x cos az + y sin az, rows from the base surface
// (the bottom edge of the target) up. A pixel is covered when its centre lies inside or on
// the rim of a sphere's projected disc: the rule of the exact CPU raster
// (src/measure/raster.rs), which is this pass's oracle. No MSAA: hard pixels.
//
// CPU twin: sil_vs -> measure::raster::rasterise
// CPU twin: sil_fs -> measure::raster::rasterise

struct SilOut {
    @builtin(position) clip: vec4<f32>,
    // Disc centre (px from the target's top-left corner) and radius (px).
    @location(0) @interpolate(flat) disc: vec3<f32>,
}

@vertex
fn sil_vs(@builtin(vertex_index) vi: u32, @builtin(instance_index) i: u32) -> SilOut {
    var o: SilOut;
    if (!is_active(i)) {
        o.clip = hidden_clip();
        o.disc = vec3<f32>(0.0);
        return o;
    }
    let c = centre_m(i);
    let inv_p = view.sil.z;
    let u = c.x * view.sil.x + c.y * view.sil.y;
    let col = u * inv_p + view.viewport.z;
    let row = view.viewport.y - c.z * inv_p;
    let r = props[i].radius * inv_p;
    let px = vec2<f32>(col, row) + quad_corner(vi) * (r + 1.0);
    o.clip = vec4<f32>(px.x / view.viewport.x * 2.0 - 1.0, 1.0 - px.y / view.viewport.y * 2.0, 0.5, 1.0);
    o.disc = vec3<f32>(col, row, r);
    return o;
}

@fragment
fn sil_fs(in: SilOut) -> @location(0) vec4<f32> {
    let d = in.clip.xy - in.disc.xy;
    if (dot(d, d) > in.disc.z * in.disc.z) {
        discard;
    }
    return vec4<f32>(1.0);
}
