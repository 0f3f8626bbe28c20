//! Elastic-plastic spring-dashpot rolling resistance (SPEC 1.2; Ai et al. 2011 type C;
//! LIGGGHTS `rolling_friction epsd`). It stands in for particle shape.

use glam::DVec3;

use super::contact::rotate_onto_plane;
use crate::scene::PairParams;

/// The rolling spring's stiffness over k_n mu_r^2 R*^2 (N m / rad over N/m m^2): k_r =
/// 2.25 k_n mu_r^2 R*^2 (Ai et al. 2011, eq. 11; the WGSL twin writes its own 2.25).
pub const EPSD_STIFFNESS: f64 = 2.25;

/// Rolling torque on side a (b receives the opposite); updates the spring torque `mk` (N m).
///
/// `i_r` is the rolling inertia, 1/I_r = 1/(I_a + m_a R_a^2) + 1/(I_b + m_b R_b^2).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn epsd(
    n: DVec3,
    k_n: f64,
    f_n: f64,
    r_star: f64,
    i_r: f64,
    omega_a: DVec3,
    omega_b: DVec3,
    pp: &PairParams,
    mk: &mut DVec3,
    dt: f64,
) -> DVec3 {
    let w_r = omega_a - omega_b;
    let w_rt = w_r - w_r.dot(n) * n;
    let k_r = EPSD_STIFFNESS * k_n * pp.mu_r * pp.mu_r * r_star * r_star;
    *mk = rotate_onto_plane(*mk, n) - k_r * dt * w_rt;
    let m_max = pp.mu_r * r_star * f_n;
    let len = mk.length();
    if len >= m_max {
        *mk *= if len > 0.0 { m_max / len } else { 0.0 };
        *mk
    } else {
        let c_r = pp.eta_r * 2.0 * (i_r * k_r).sqrt();
        *mk - c_r * w_rt
    }
}
