//! Contact heat conduction (docs/model.md 1.4; Kloss et al. 2012, LIGGGHTS
//! `heat/gran/conduction`).

use super::{walls, Solver};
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

/// What the explicit heat update's limit is judged by (`limits::HEAT_EXPLICIT_LIMIT`).
impl Solver {
    /// The lowest and highest temperature of the particles and the walls that hold one, K,
    /// widened by the rounding a weighted mean of them may show (1e-9 of the larger).
    pub(super) fn temperature_range(&self) -> (f64, f64) {
        let walls = self.params.walls.iter().filter_map(|w| w.temperature_k);
        let (lo, hi) = self
            .particles
            .iter()
            .map(|p| p.temp)
            .chain(walls)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
                (lo.min(t), hi.max(t))
            });
        let slack = 1e-9 * lo.abs().max(hi.abs()).max(1.0);
        (lo - slack, hi + slack)
    }

    /// Particle `i`'s conductances summed over its contacts now (particles and walls),
    /// W/K: what its explicit heat number (`limits::heat_number`) is made of.
    pub fn conductance_sum(&self, i: usize) -> f64 {
        let p = &self.particles[i];
        let area = self.params.heat_area;
        let mut sum = 0.0;
        for (j, q) in self.particles.iter().enumerate() {
            let d = (p.pos - q.pos).length();
            let delta = p.radius + q.radius - d;
            if j == i || delta <= 0.0 {
                continue;
            }
            let pp = self.params.pair(p.material as usize, q.material as usize);
            let r_star = p.radius * q.radius / (p.radius + q.radius);
            let lens = lens_radius2(p.radius, q.radius, d);
            sum += conductance(pp, area, r_star, delta, lens);
        }
        let lift = self.lift_start_s.map(|t0| self.time_s - t0);
        for (w, wall) in self.params.walls.iter().enumerate() {
            if !self.wall_active[w] || wall.temperature_k.is_none() {
                continue;
            }
            if let Some(hit) = walls::wall_contact(wall, p.pos, p.radius, lift) {
                let pp = self.params.pair(p.material as usize, wall.material);
                let lens = 2.0 * p.radius * hit.delta - hit.delta * hit.delta;
                sum += conductance(pp, area, p.radius, hit.delta, lens);
            }
        }
        sum
    }
}
