//! Simplified Hertz-Mindlin normal and tangential force with the Coulomb limit
//! (SPEC 1.1; Tsuji 1992; LIGGGHTS `model hertz tangential history`).

use glam::DVec3;

use crate::scene::PairParams;

/// Geometry and mass of one contact, seen from side `a` (normal points at `a`).
#[derive(Clone, Copy, Debug)]
pub struct Geometry {
    /// Unit normal, from b to a.
    pub n: DVec3,
    /// Overlap, m (> 0 in contact).
    pub delta: f64,
    /// Effective radius R*, m.
    pub r_star: f64,
    /// Effective mass m*, kg.
    pub m_star: f64,
}

/// The motion of one side at the contact: centre velocity, spin and the lever arm from its
/// centre to the contact point (its radius; 0 for a wall, which does not spin).
#[derive(Clone, Copy, Debug)]
pub struct Side {
    pub vel: DVec3,
    pub omega: DVec3,
    pub lever: f64,
}

/// Forces on side a (b receives the opposite), with the normal stiffness k_n = 4/3 E* a.
#[derive(Clone, Copy, Debug, Default)]
pub struct HertzForce {
    pub normal: DVec3,
    /// F_n . n, N (negative: tensile, at the end of a damped contact).
    pub normal_scalar: f64,
    pub tangential: DVec3,
    pub k_n: f64,
}

/// Rotate a history vector onto the tangent plane of `n`, keeping its length.
#[inline(always)]
pub fn rotate_onto_plane(v: DVec3, n: DVec3) -> DVec3 {
    let len2 = v.length_squared();
    if len2 == 0.0 {
        return v;
    }
    let p = v - v.dot(n) * n;
    let plen2 = p.length_squared();
    if plen2 == 0.0 {
        DVec3::ZERO
    } else {
        p * (len2 / plen2).sqrt()
    }
}

/// Hertz-Mindlin force on `a`; updates the tangential spring `xi` (m).
#[inline(always)]
pub fn hertz_mindlin(
    g: &Geometry,
    a: &Side,
    b: &Side,
    pp: &PairParams,
    xi: &mut DVec3,
    dt: f64,
    clamp_normal: bool,
) -> HertzForce {
    let contact_radius = (g.r_star * g.delta).sqrt();
    let s_n = 2.0 * pp.e_star * contact_radius;
    let s_t = 8.0 * pp.g_star * contact_radius;
    let k_n = (2.0 / 3.0) * s_n;
    const C: f64 = 1.825_741_858_350_553_7; // 2 sqrt(5/6)
    let gamma_n = -C * pp.beta * (s_n * g.m_star).sqrt();
    // gamma_t = -C beta sqrt(S_t m*) = gamma_n sqrt(S_t / S_n), the root taken once per pair.
    let gamma_t = gamma_n * pp.shear_damping_ratio;

    let v_r = a.vel - b.vel;
    let vn = v_r.dot(g.n);
    let v_n = vn * g.n;
    let v_t = v_r - v_n - (a.lever * a.omega + b.lever * b.omega).cross(g.n);

    let mut fn_scalar = k_n * g.delta - gamma_n * vn;
    if clamp_normal && fn_scalar < 0.0 {
        fn_scalar = 0.0;
    }

    // Coulomb limit as in LIGGGHTS `tangential history`: when the spring alone exceeds
    // mu |F_n| the contact slides, the spring is cut back to the limit and carries the whole
    // force (no damping); otherwise spring plus damping, the total still capped at the limit
    // (the spring untouched). SPEC 1.1 writes the LAMMPS variant (damping inside the cap);
    // that one stores a spring opposite to friction while damping dominates at contact onset
    // and loses 3% of the gross-sliding impulse (tests/physics.rs, oblique impact).
    *xi = rotate_onto_plane(*xi, g.n) + v_t * dt;
    // No friction without compression: the limit takes the repulsive part of F_n only
    // (written as a compare, not `max`, so that the lane law's select gives the same bits).
    let f_max = pp.mu_s * if fn_scalar > 0.0 { fn_scalar } else { 0.0 };
    let spring = -s_t * *xi;
    let spring_len = spring.length();
    let f_t = if spring_len > f_max {
        let scale = f_max / spring_len;
        *xi *= scale;
        spring * scale
    } else {
        let f = spring - gamma_t * v_t;
        let len = f.length();
        if len > f_max {
            f * (f_max / len)
        } else {
            f
        }
    };
    HertzForce {
        normal: fn_scalar * g.n,
        normal_scalar: fn_scalar,
        tangential: f_t,
        k_n,
    }
}

/// Torque on a sphere of lever `r` from the tangential force `f_t` acting on it at -r n
/// (SPEC 1.1: tau = (-r n) x F_t, the same expression for both spheres).
#[inline(always)]
pub fn tangential_torque(n: DVec3, lever: f64, f_t: DVec3) -> DVec3 {
    (-lever * n).cross(f_t)
}

/// Hertz theory of an undamped normal impact at relative speed `v` (SPEC 5):
/// (peak overlap m, peak force N, contact duration s).
pub fn hertz_impact(m_star: f64, r_star: f64, e_star: f64, v: f64) -> (f64, f64, f64) {
    let delta_max = (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4);
    let f_max = 4.0 / 3.0 * e_star * r_star.sqrt() * delta_max.powf(1.5);
    let t_c = 2.868 * (m_star * m_star / (r_star * e_star * e_star * v)).powf(0.2);
    (delta_max, f_max, t_c)
}
