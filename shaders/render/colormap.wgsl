// Perceptual colour maps for the render passes, and the value-to-[0, 1] scaling that feeds them.
//
// The maps are Matt Zucker's 6th-order polynomial fits to matplotlib's viridis and inferno
// (https://www.shadertoy.com/view/WlfXRN, CC0), evaluated in Horner form:
//     c(t) = c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6)))))
// They return sRGB-encoded components in [0, 1], like matplotlib's tables, so write them to an
// *Unorm (not *UnormSrgb) target or convert them to linear light first.
//
// This file mirrors src/render/colormap.rs (VIRIDIS, INFERNO, ColourMap::eval, normalise);
// tests/figure.rs parses the coefficients below and checks they equal the Rust constants, so keep
// one literal a component, in the order c0..c6, inside the two colormap_* functions.
// No entry points and no bindings: include it ahead of a shader that calls colormap().
//
// CPU twin: colormap -> image::colormap::ColourMap::eval
// CPU twin: normalise -> image::colormap::normalise

fn colormap_viridis(t: f32) -> vec3<f32> {
    let c0 = vec3<f32>(0.2777273272234177, 0.005407344544966578, 0.3340998053353061);
    let c1 = vec3<f32>(0.1050930431085774, 1.404613529898575, 1.384590162594685);
    let c2 = vec3<f32>(-0.3308618287255563, 0.214847559468213, 0.09509516302823659);
    let c3 = vec3<f32>(-4.634230498983486, -5.799100973351585, -19.33244095627987);
    let c4 = vec3<f32>(6.228269936347081, 14.17993336680509, 56.69055260068105);
    let c5 = vec3<f32>(4.776384997670288, -13.74514537774601, -65.35303263337234);
    let c6 = vec3<f32>(-5.435455855934631, 4.645852612178535, 26.3124352495832);
    return c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6)))));
}

fn colormap_inferno(t: f32) -> vec3<f32> {
    let c0 = vec3<f32>(0.0002189403691192265, 0.001651004631001012, -0.01948089843709184);
    let c1 = vec3<f32>(0.1065134194856116, 0.5639564367884091, 3.932712388889277);
    let c2 = vec3<f32>(11.60249308247187, -3.972853965665698, -15.9423941062914);
    let c3 = vec3<f32>(-41.70399613139459, 17.43639888205313, 44.35414519872813);
    let c4 = vec3<f32>(77.162935699427, -33.40235894210092, -81.80730925738993);
    let c5 = vec3<f32>(-71.31942824499214, 32.62606426397723, 73.20951985803202);
    let c6 = vec3<f32>(25.13112622477341, -12.24266895238567, -23.07032500287172);
    return c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6)))));
}

// Colour of `t` (clamped to [0, 1]) in map `which`: 0 = viridis, 1 = inferno (any other value
// gives viridis). sRGB-encoded, each component clamped to [0, 1].
fn colormap(which: u32, t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0);
    var c: vec3<f32>;
    if (which == 1u) {
        c = colormap_inferno(x);
    } else {
        c = colormap_viridis(x);
    }
    return clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
}

// `v` scaled to [0, 1] over [lo, hi] (clamped), linearly, or logarithmically when
// log_scale != 0. Log scale: v <= 0 gives 0, and a range with a bound <= 0 is degenerate.
// A degenerate range (lo == hi) gives 0.5. NaN v gives 0 where the GPU preserves NaN.
fn normalise(v: f32, lo: f32, hi: f32, log_scale: u32) -> f32 {
    if (v != v) {
        return 0.0;
    }
    var x = v;
    var a = lo;
    var b = hi;
    if (log_scale != 0u) {
        if (v <= 0.0) {
            return 0.0;
        }
        if (lo <= 0.0 || hi <= 0.0) {
            return 0.5;
        }
        x = log2(v);
        a = log2(lo);
        b = log2(hi);
    }
    if (a == b) {
        return 0.5;
    }
    let t = (x - a) / (b - a);
    if (t != t) {
        return 0.5;
    }
    return clamp(t, 0.0, 1.0);
}
