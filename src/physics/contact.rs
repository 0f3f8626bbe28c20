//! The Hertz normal and Mindlin tangential terms of the contact law, with the Coulomb
//! limit (docs/model.md 1.1; Tsuji 1992; LIGGGHTS `model hertz tangential history`), and
//! their springs' energies. Written once on [`Real`]/[`Vector`] (one contact or four lanes);
//! `law::mechanics` composes the terms. WGSL twins of the same names in `forces.wgsl`.

use super::law::{Geometry, Law};
use super::real::{Real, Vector};

/// The damping's factor 2 sqrt(5/6) (Tsuji 1992; LIGGGHTS): gamma = -2 sqrt(5/6) beta
/// sqrt(S m*). The WGSL twin is `forces.wgsl`'s `TSUJI_DAMPING` (`tests/twins.rs`).
pub const TSUJI_DAMPING: f64 = 1.825_741_858_350_553_7;

/// The Hertz normal term of one contact: the contact radius a = sqrt(R* delta) (m), the
/// stiffness k_n = 4/3 E* a (N/m), the damping gamma_n (kg/s) and F_n . n (N; negative:
/// tensile, at the end of a damped contact).
#[derive(Clone, Copy, Debug)]
pub struct Normal<R> {
    pub contact_radius: R,
    pub k_n: R,
    pub gamma_n: R,
    pub f_n: R,
}

/// Rotate a history vector onto the tangent plane of `n`, keeping its length.
#[inline(always)]
pub fn rotate_onto_plane<V: Vector>(v: V, n: V) -> V {
    let zero = V::R::splat(0.0);
    let len2 = v.length_squared();
    let p = v - v.dot(n) * n;
    let plen2 = p.length_squared();
    let turned = V::select(plen2.eq(zero), V::zero(), (len2 / plen2).sqrt() * p);
    V::select(len2.eq(zero), v, turned)
}

/// The Hertz normal force with Tsuji's damping at normal speed `vn` (m/s, positive apart),
/// clamped at zero where the law says so.
#[inline(always)]
pub fn hertz_normal<V: Vector>(law: &Law<V::R>, g: &Geometry<V>, vn: V::R) -> Normal<V::R> {
    let s = V::R::splat;
    let contact_radius = (g.r_star * g.delta).sqrt();
    let s_n = s(2.0) * law.e_star * contact_radius;
    let k_n = s(2.0 / 3.0) * s_n;
    let gamma_n = s(-TSUJI_DAMPING) * law.beta * (s_n * g.m_star).sqrt();
    let mut f_n = k_n * g.delta - gamma_n * vn;
    if law.clamp_normal {
        f_n = V::R::select(f_n.lt(s(0.0)), s(0.0), f_n);
    }
    Normal {
        contact_radius,
        k_n,
        gamma_n,
        f_n,
    }
}

/// The Mindlin tangential force on side a at the contact point's tangential speed `v_t`
/// (m/s); updates the tangential spring `xi` (m).
///
/// Coulomb limit as in LIGGGHTS `tangential history`: when the spring alone exceeds
/// mu |F_n| the contact slides, the spring is cut back to the limit and carries the whole
/// force (no damping); otherwise spring plus damping, the total still capped at the limit
/// (the spring untouched). The LAMMPS variant (damping inside the cap) stores a spring
/// opposite to friction while damping dominates at contact onset and loses 3% of the
/// gross-sliding impulse (docs/departures.md; tests/physics.rs, oblique impact). No
/// friction without compression: the limit takes the repulsive part of F_n only.
#[inline(always)]
pub fn mindlin_tangential<V: Vector>(
    law: &Law<V::R>,
    g: &Geometry<V>,
    normal: &Normal<V::R>,
    v_t: V,
    xi: &mut V,
    dt: V::R,
) -> V {
    let s_t = V::R::splat(8.0) * law.g_star * normal.contact_radius;
    // gamma_t = -C beta sqrt(S_t m*) = gamma_n sqrt(S_t / S_n), the root taken once per pair.
    let gamma_t = normal.gamma_n * law.shear_damping_ratio;
    *xi = rotate_onto_plane(*xi, g.n) + dt * v_t;
    let f_max = law.mu_s * normal.f_n.positive_part();
    let spring = -s_t * *xi;
    let spring_len = spring.length();
    let slides = spring_len.gt(f_max);
    let scale = f_max / spring_len;
    let f = spring - gamma_t * v_t;
    let len = f.length();
    let capped = V::select(len.gt(f_max), (f_max / len) * f, f);
    *xi = V::select(slides, scale * *xi, *xi);
    V::select(slides, scale * spring, capped)
}

/// Torque on a sphere of lever `r` from the tangential force `f_t` acting on it at -r n
/// (docs/model.md 1.1: tau = (-r n) x F_t, the same expression for both spheres).
#[inline(always)]
pub fn tangential_torque<V: Vector>(n: V, lever: V::R, f_t: V) -> V {
    (-lever * n).cross(f_t)
}

/// The Hertz spring's elastic energy, J: (8/15) E* sqrt(R*) delta^(5/2), the integral of
/// k_n delta d(delta) (none out of contact).
pub fn hertz_normal_energy(e_star: f64, r_star: f64, delta: f64) -> f64 {
    if delta <= 0.0 {
        return 0.0;
    }
    8.0 / 15.0 * e_star * (r_star * delta).sqrt() * delta * delta
}

/// The Mindlin spring's elastic energy, J: S_t |xi|^2 / 2 with S_t = 8 G* a.
pub fn mindlin_tangential_energy(g_star: f64, r_star: f64, delta: f64, xi2: f64) -> f64 {
    if delta <= 0.0 {
        return 0.0;
    }
    0.5 * 8.0 * g_star * (r_star * delta).sqrt() * xi2
}

/// Hertz theory of an undamped normal impact at relative speed `v` (docs/model.md 2):
/// (peak overlap m, peak force N, contact duration s).
pub fn hertz_impact(m_star: f64, r_star: f64, e_star: f64, v: f64) -> (f64, f64, f64) {
    let delta_max = (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4);
    let f_max = 4.0 / 3.0 * e_star * r_star.sqrt() * delta_max.powf(1.5);
    let t_c = 2.868 * (m_star * m_star / (r_star * e_star * e_star * v)).powf(0.2);
    (delta_max, f_max, t_c)
}
