//! The elastic-plastic spring-dashpot rolling resistance term of the contact law
//! (docs/model.md 1.2; Ai et al. 2011 type C; LIGGGHTS `rolling_friction epsd`), and its
//! spring's energy. It stands in for particle shape. Written once on [`Real`]/[`Vector`];
//! the WGSL twin of the same name is in `forces.wgsl`.

use super::contact::{rotate_onto_plane, Normal};
use super::law::{Geometry, Law};
use super::real::{Real, Vector};

/// The rolling spring's stiffness over k_n mu_r^2 R*^2 (N m / rad over N/m m^2): k_r =
/// 2.25 k_n mu_r^2 R*^2 (Ai et al. 2011, eq. 11). The WGSL twin is `forces.wgsl`'s
/// `EPSD_STIFFNESS` (`tests/twins.rs`).
pub const EPSD_STIFFNESS: f64 = 2.25;

/// The rolling spring's stiffness k_r = 2.25 k_n mu_r^2 R*^2, N m/rad, from the normal
/// stiffness `k_n` (N/m): the law's, the energy's and the stability limit's.
#[inline(always)]
pub fn epsd_stiffness<R: Real>(k_n: R, mu_r: R, r_star: R) -> R {
    R::splat(EPSD_STIFFNESS) * k_n * mu_r * mu_r * r_star * r_star
}

/// The rolling spring's stiffness at overlap `delta` (m) of a contact of E* `e_star` (Pa):
/// with the law's secant Hertz stiffness k_n = 4/3 E* sqrt(R* delta).
pub fn epsd_stiffness_at(e_star: f64, mu_r: f64, r_star: f64, delta: f64) -> f64 {
    epsd_stiffness(4.0 / 3.0 * e_star * (r_star * delta).sqrt(), mu_r, r_star)
}

/// The rolling torque on side a (b receives the opposite) at relative spin `w_r` (rad/s);
/// updates the spring torque `mk` (N m). `i_r` is the rolling inertia, 1/I_r =
/// 1/(I_a + m_a R_a^2) + 1/(I_b + m_b R_b^2) (kg m^2).
#[inline(always)]
pub fn epsd_rolling<V: Vector>(
    law: &Law<V::R>,
    g: &Geometry<V>,
    normal: &Normal<V::R>,
    i_r: V::R,
    w_r: V,
    mk: &mut V,
    dt: V::R,
) -> V {
    let s = V::R::splat;
    let w_rt = w_r - w_r.dot(g.n) * g.n;
    let k_r = epsd_stiffness(normal.k_n, law.mu_r, g.r_star);
    *mk = rotate_onto_plane(*mk, g.n) - (k_r * dt) * w_rt;
    let m_max = law.mu_r * g.r_star * normal.f_n.abs();
    let len = mk.length();
    let cap = len.ge(m_max);
    let to_cap = V::R::select(len.gt(s(0.0)), m_max / len, s(0.0));
    let c_r = law.eta_r * s(2.0) * (i_r * k_r).sqrt();
    let m = V::select(cap, to_cap * *mk, *mk - c_r * w_rt);
    *mk = V::select(cap, to_cap * *mk, *mk);
    m
}

/// The rolling spring's elastic energy, J: |M_k|^2 / (2 k_r), with k_r from the overlap
/// (none out of contact or without a spring).
pub fn epsd_rolling_energy(e_star: f64, mu_r: f64, r_star: f64, delta: f64, mk2: f64) -> f64 {
    if delta <= 0.0 {
        return 0.0;
    }
    let k_r = epsd_stiffness_at(e_star, mu_r, r_star, delta);
    if k_r > 0.0 {
        mk2 / (2.0 * k_r)
    } else {
        0.0
    }
}
