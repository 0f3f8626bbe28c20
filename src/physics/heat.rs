//! Contact heat conduction (SPEC 1.4; Kloss et al. 2012, LIGGGHTS `heat/gran/conduction`).

use crate::scene::{HeatArea, PairParams};

/// Conductance h (W/K) of a contact: h = 4 k_i k_j / (k_i + k_j) sqrt(A_c).
///
/// `lens_radius2` is the squared radius of the geometric lens of the two bodies (used by
/// `HeatArea::Geometric`); the Hertz radius is sqrt(R* delta). Both are corrected by
/// `pp.area_correction` = (E*_sim / E*_real)^(1/3) for a reduced Young's modulus.
#[inline(always)]
pub fn conductance(
    pp: &PairParams,
    area: HeatArea,
    r_star: f64,
    delta: f64,
    lens_radius2: f64,
) -> f64 {
    let sqrt_a = match area {
        HeatArea::Hertz => (std::f64::consts::PI * r_star * delta).sqrt(),
        HeatArea::Geometric => (std::f64::consts::PI * lens_radius2.max(0.0)).sqrt(),
        HeatArea::Radius => (r_star * delta).sqrt(),
    };
    pp.k_heat * sqrt_a * pp.area_correction
}

/// Squared radius of the circle where two spheres at centre distance `d` intersect.
#[inline(always)]
pub fn lens_radius2(r_i: f64, r_j: f64, d: f64) -> f64 {
    let x = (d * d + r_i * r_i - r_j * r_j) / (2.0 * d);
    r_i * r_i - x * x
}
