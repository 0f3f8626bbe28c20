// Temperature view: spheres coloured by temperature (K) on the view's colour range; with
// the half-section cut on (View.cut) the particles in front of the cut plane are left out
// so that the inside of the heap shows.

fn sphere_colour(i: u32, c: vec3<f32>) -> vec3<f32> {
    return mapped(temp[i]);
}
