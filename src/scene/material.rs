//! A material in SI units and the constants derived from it (the Rayleigh time) and from a
//! pair of them (E*, G*, the damping's beta, the mixed friction and conductance):
//! docs/model.md 1 and 1.5. `SimParams::resolve` makes them once; the solvers read them.

use serde::Serialize;

/// A material in SI units with derived constants.
#[derive(Clone, Debug, Serialize)]
pub struct MaterialParams {
    pub name: String,
    pub youngs_modulus_pa: f64,
    pub youngs_modulus_real_pa: f64,
    pub poisson_ratio: f64,
    pub shear_modulus_pa: f64,
    pub restitution: f64,
    pub density_kg_m3: f64,
    pub sliding_friction: f64,
    pub rolling_friction: f64,
    pub rolling_damping: f64,
    pub heat_capacity_j_kg_k: f64,
    pub conductivity_w_m_k: f64,
    /// [min, max] diameter, m (equal for a single size).
    pub diameter_m: [f64; 2],
}

/// Contact constants of a material pair (docs/model.md 1-1.4). Mixed pairs take the mean of the
/// two restitutions and friction coefficients.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct PairParams {
    /// E*, Pa.
    pub e_star: f64,
    /// G*, Pa.
    pub g_star: f64,
    /// The pair's restitution e, in [0, 1].
    pub restitution: f64,
    /// beta = ln e / sqrt(ln^2 e + pi^2), in [-1, 0].
    pub beta: f64,
    pub mu_s: f64,
    pub mu_r: f64,
    pub eta_r: f64,
    /// 4 k_i k_j / (k_i + k_j), W/(m K).
    pub k_heat: f64,
    /// a_real / a_sim = (E*_sim / E*_real)^(1/3).
    pub area_correction: f64,
    /// sqrt(S_t / S_n) = sqrt(4 G* / E*): gamma_t / gamma_n.
    pub shear_damping_ratio: f64,
}

impl PairParams {
    pub fn new(a: &MaterialParams, b: &MaterialParams) -> Self {
        let e_star = 1.0
            / ((1.0 - a.poisson_ratio.powi(2)) / a.youngs_modulus_pa
                + (1.0 - b.poisson_ratio.powi(2)) / b.youngs_modulus_pa);
        let e_star_real = 1.0
            / ((1.0 - a.poisson_ratio.powi(2)) / a.youngs_modulus_real_pa
                + (1.0 - b.poisson_ratio.powi(2)) / b.youngs_modulus_real_pa);
        let g_star = 1.0
            / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus_pa
                + 2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus_pa);
        let e = 0.5 * (a.restitution + b.restitution);
        let ka = a.conductivity_w_m_k;
        let kb = b.conductivity_w_m_k;
        PairParams {
            e_star,
            g_star,
            restitution: e,
            beta: beta_of(e),
            mu_s: 0.5 * (a.sliding_friction + b.sliding_friction),
            mu_r: 0.5 * (a.rolling_friction + b.rolling_friction),
            eta_r: 0.5 * (a.rolling_damping + b.rolling_damping),
            k_heat: if ka + kb > 0.0 {
                4.0 * ka * kb / (ka + kb)
            } else {
                0.0
            },
            area_correction: (e_star / e_star_real).cbrt(),
            shear_damping_ratio: (4.0 * g_star / e_star).sqrt(),
        }
    }
}

/// beta = ln e / sqrt(ln^2 e + pi^2); e = 0 gives -1, e = 1 gives 0.
pub fn beta_of(e: f64) -> f64 {
    if e <= 0.0 {
        -1.0
    } else {
        let l = e.ln();
        l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
    }
}

/// Rayleigh time (docs/model.md 1.5): T_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766).
pub fn rayleigh_time(m: &MaterialParams, radius: f64) -> f64 {
    std::f64::consts::PI * radius * (m.density_kg_m3 / m.shear_modulus_pa).sqrt()
        / (0.1631 * m.poisson_ratio + 0.8766)
}
