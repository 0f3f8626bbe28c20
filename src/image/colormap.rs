//! Perceptual colour maps (viridis, inferno) and the scaling of data values onto them, the same
//! on the CPU (figures, colour bars, charts) and the GPU (`shaders/render/colormap.wgsl`, whose
//! text is `render::colormap::WGSL`).
//!
//! The maps are Matt Zucker's 6th-order polynomial fits to matplotlib's tables
//! (<https://www.shadertoy.com/view/WlfXRN>, CC0), evaluated in Horner form
//! `c0 + t (c1 + t (c2 + t (c3 + t (c4 + t (c5 + t c6)))))`. Like matplotlib's tables they
//! give **sRGB-encoded** components in [0, 1] (not linear light). At t = 0, 1/4, 1/2, 3/4 and 1
//! the fits are within 0.017 (viridis) and 0.025 (inferno) of the tables, per component.
//! `tests/figure.rs` checks that the coefficients written in the WGSL equal [`VIRIDIS`] and
//! [`INFERNO`], so the two sides cannot drift.

/// Viridis polynomial coefficients `c0..=c6`, each `[r, g, b]`.
pub const VIRIDIS: [[f64; 3]; 7] = [
    [0.2777273272234177, 0.005407344544966578, 0.3340998053353061],
    [0.1050930431085774, 1.404613529898575, 1.384590162594685],
    [-0.3308618287255563, 0.214847559468213, 0.09509516302823659],
    [-4.634230498983486, -5.799100973351585, -19.33244095627987],
    [6.228269936347081, 14.17993336680509, 56.69055260068105],
    [4.776384997670288, -13.74514537774601, -65.35303263337234],
    [-5.435455855934631, 4.645852612178535, 26.3124352495832],
];

/// Inferno polynomial coefficients `c0..=c6`, each `[r, g, b]`.
pub const INFERNO: [[f64; 3]; 7] = [
    [
        0.0002189403691192265,
        0.001651004631001012,
        -0.01948089843709184,
    ],
    [0.1065134194856116, 0.5639564367884091, 3.932712388889277],
    [11.60249308247187, -3.972853965665698, -15.9423941062914],
    [-41.70399613139459, 17.43639888205313, 44.35414519872813],
    [77.162935699427, -33.40235894210092, -81.80730925738993],
    [-71.31942824499214, 32.62606426397723, 73.20951985803202],
    [25.13112622477341, -12.24266895238567, -23.07032500287172],
];

/// A perceptually uniform colour map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ColourMap {
    /// Dark purple through blue and green to yellow (matplotlib's default).
    Viridis,
    /// Black through purple and red to pale yellow.
    Inferno,
}

impl ColourMap {
    /// Polynomial coefficients `c0..=c6` of this map.
    pub fn coefficients(self) -> &'static [[f64; 3]; 7] {
        match self {
            ColourMap::Viridis => &VIRIDIS,
            ColourMap::Inferno => &INFERNO,
        }
    }

    /// The `which` argument of the WGSL `colormap`: 0 = viridis, 1 = inferno.
    pub fn shader_index(self) -> u32 {
        match self {
            ColourMap::Viridis => 0,
            ColourMap::Inferno => 1,
        }
    }

    /// Colour at `t` (clamped to [0, 1]; NaN counts as 0): sRGB-encoded `[r, g, b]`, each
    /// clamped to [0, 1]. Evaluated in `f64`; the GPU's `f32` agrees to well under 1/255.
    pub fn eval(self, t: f64) -> [f32; 3] {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let c = self.coefficients();
        let mut out = [0.0f32; 3];
        for (k, o) in out.iter_mut().enumerate() {
            let mut v = c[6][k];
            for ci in c[..6].iter().rev() {
                v = ci[k] + t * v;
            }
            *o = v.clamp(0.0, 1.0) as f32;
        }
        out
    }
}

/// An sRGB-encoded colour in [0, 1] (as from [`ColourMap::eval`]) as opaque 8-bit RGBA,
/// rounding to nearest; components outside [0, 1] are clamped.
pub fn to_u8(c: [f32; 3]) -> [u8; 4] {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    [q(c[0]), q(c[1]), q(c[2]), 255]
}

/// `v` scaled to [0, 1] over the range [`min`, `max`] (clamped; a reversed range flips it),
/// linearly or, with `log`, by log10 of the values.
///
/// Special cases, the same as the WGSL `normalise`: NaN `v` gives 0; with `log`, `v <= 0`
/// gives 0 and a range with a bound `<= 0` gives 0.5; `min == max` gives 0.5; a range that
/// makes the ratio undefined (infinite or NaN bounds) gives 0.5.
pub fn normalise(v: f64, min: f64, max: f64, log: bool) -> f64 {
    if v.is_nan() {
        return 0.0;
    }
    let (x, a, b) = if log {
        if v <= 0.0 {
            return 0.0;
        }
        if min <= 0.0 || max <= 0.0 {
            return 0.5;
        }
        (v.log10(), min.log10(), max.log10())
    } else {
        (v, min, max)
    };
    if a == b {
        return 0.5;
    }
    let t = (x - a) / (b - a);
    if t.is_nan() {
        0.5
    } else {
        t.clamp(0.0, 1.0)
    }
}
