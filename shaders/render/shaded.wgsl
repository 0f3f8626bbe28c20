// Shaded view: spheres coloured by material, speed or height (View.counts.y).

fn sphere_colour(i: u32, c: vec3<f32>) -> vec3<f32> {
    let mode = view.counts.y;
    if (mode == MODE_SPEED) {
        return mapped(length(vel[i].xyz));
    }
    if (mode == MODE_HEIGHT) {
        return mapped(c.z - view.base.z);
    }
    // Material: a fixed palette (sRGB), repeated after six materials.
    var palette = array<vec3<f32>, 6>(
        vec3<f32>(0.80, 0.52, 0.25),
        vec3<f32>(0.25, 0.50, 0.80),
        vec3<f32>(0.35, 0.70, 0.35),
        vec3<f32>(0.80, 0.30, 0.30),
        vec3<f32>(0.60, 0.45, 0.75),
        vec3<f32>(0.75, 0.70, 0.30),
    );
    return srgb_to_linear(palette[props[i].material % 6u]);
}
