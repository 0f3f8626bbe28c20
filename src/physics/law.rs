//! The contact law of one contact, written once for one contact (`f64`, `DVec3`: the pair
//! and wall passes, `mod.rs`) and for four at a time (AVX lanes: `pair4.rs`): its inputs
//! ([`Law`], [`Geometry`], [`Side`]) and [`mechanics`], which composes the terms in order
//! — the Hertz normal and Mindlin tangential forces (`contact.rs`), the tangential
//! torques, the EPSD rolling torque (`rolling.rs`). Heat (`heat.rs`) is the pass's, per
//! contact. The WGSL twin is `forces.wgsl`, with the same names and the same order.
//!
//! A new term: its function in a file of the law with its energy beside it, a call in
//! [`mechanics`] and in [`spring_energy`], its constants in [`Law`] (from `PairParams`).

use super::contact::{self, Normal};
use super::real::{Real, Vector};
use super::rolling;
use super::Contact;
use crate::scene::{PairParams, SimParams};

/// The constants of a material pair the law reads (`scene::PairParams`, one per lane),
/// and its switches.
#[derive(Clone, Copy, Debug)]
pub struct Law<R> {
    /// E*, Pa.
    pub e_star: R,
    /// G*, Pa.
    pub g_star: R,
    /// beta = ln e / sqrt(ln^2 e + pi^2).
    pub beta: R,
    /// gamma_t / gamma_n = sqrt(S_t / S_n).
    pub shear_damping_ratio: R,
    pub mu_s: R,
    pub mu_r: R,
    pub eta_r: R,
    /// The normal force clamped at zero (`physics.clamp_normal`).
    pub clamp_normal: bool,
    /// The rolling term on (`physics.rolling_resistance`).
    pub rolling: bool,
}

impl<R: Real> Law<R> {
    /// The law of a pair whose constants `get` gives (for one contact `|f| f(pp)`, for
    /// lanes each lane's), under the scene's switches.
    #[inline(always)]
    pub fn of(get: impl Fn(fn(&PairParams) -> f64) -> R, params: &SimParams) -> Self {
        Law {
            e_star: get(|p| p.e_star),
            g_star: get(|p| p.g_star),
            beta: get(|p| p.beta),
            shear_damping_ratio: get(|p| p.shear_damping_ratio),
            mu_s: get(|p| p.mu_s),
            mu_r: get(|p| p.mu_r),
            eta_r: get(|p| p.eta_r),
            clamp_normal: params.clamp_normal,
            rolling: params.rolling,
        }
    }
}

/// Geometry and mass of one contact, seen from side `a` (the normal points at `a`).
#[derive(Clone, Copy, Debug)]
pub struct Geometry<V: Vector> {
    /// Unit normal, from b to a.
    pub n: V,
    /// Overlap, m (> 0 in contact).
    pub delta: V::R,
    /// Effective radius R*, m.
    pub r_star: V::R,
    /// Effective mass m*, kg.
    pub m_star: V::R,
}

/// The motion of one side at the contact: centre velocity (m/s), spin (rad/s) and the lever
/// arm from its centre to the contact point (its radius, m; 0 for a wall, which does not
/// spin).
#[derive(Clone, Copy, Debug)]
pub struct Side<V: Vector> {
    pub vel: V,
    pub omega: V,
    pub lever: V::R,
}

/// What the law gives for one contact: the force on a (N; b receives the opposite), the
/// torques on a and b (N m), the updated springs (`xi` m, `mk` N m), F_n . n (N) and the
/// tangential force (N).
#[derive(Clone, Copy, Debug)]
pub struct Mech<V: Vector> {
    pub force_a: V,
    pub torque_a: V,
    pub torque_b: V,
    pub xi: V,
    pub mk: V,
    pub f_n: V::R,
    pub f_t: V,
}

/// The law's mechanics of one contact from its springs so far (`xi`, `mk`; zero for a
/// fresh contact), over a step `dt` (s).
#[inline(always)]
pub fn mechanics<V: Vector>(
    law: &Law<V::R>,
    g: &Geometry<V>,
    a: &Side<V>,
    b: &Side<V>,
    i_r: V::R,
    (mut xi, mut mk): (V, V),
    dt: V::R,
) -> Mech<V> {
    let v_r = a.vel - b.vel;
    let vn = v_r.dot(g.n);
    let v_t = v_r - vn * g.n - (a.lever * a.omega + b.lever * b.omega).cross(g.n);
    let normal: Normal<V::R> = contact::hertz_normal(law, g, vn);
    let f_t = contact::mindlin_tangential(law, g, &normal, v_t, &mut xi, dt);
    let mut torque_a = contact::tangential_torque(g.n, a.lever, f_t);
    let mut torque_b = contact::tangential_torque(g.n, b.lever, f_t);
    if law.rolling {
        let m = rolling::epsd_rolling(law, g, &normal, i_r, a.omega - b.omega, &mut mk, dt);
        torque_a = torque_a + m;
        torque_b = torque_b - m;
    }
    Mech {
        force_a: normal.f_n * g.n + f_t,
        torque_a,
        torque_b,
        xi,
        mk,
        f_n: normal.f_n,
        f_t,
    }
}

/// The elastic energy of a contact's springs (history `c`, R* `r_star` m), J: every spring
/// term's, each written beside its force, summed as `mechanics` composes their forces.
pub fn spring_energy(pp: &PairParams, rolling: bool, r_star: f64, c: &Contact) -> f64 {
    let delta = c.overlap_m;
    let rolling = if rolling {
        rolling::epsd_rolling_energy(pp.e_star, pp.mu_r, r_star, delta, c.mk.length_squared())
    } else {
        0.0
    };
    contact::hertz_normal_energy(pp.e_star, r_star, delta)
        + contact::mindlin_tangential_energy(pp.g_star, r_star, delta, c.xi.length_squared())
        + rolling
}
