//! The mechanical energy of the state: kinetic (translation and spin), gravitational (from
//! the removal height, so a particle that leaves takes only its kinetic energy with it) and
//! elastic (`law::spring_energy`: every spring term's energy, each beside its force; the
//! Hertz, Mindlin and rolling springs of every contact; `tests/energy.rs` finds a spring
//! term whose energy is missing by an undamped contact that does not keep its energy). With no wall moving, nothing adds energy: damping,
//! friction and rolling resistance only take it, so the sum never rises beyond Verlet's
//! fluctuation. A rise beyond [`ENERGY_GAIN_TOLERANCE`] is the integrator making energy.

use super::law::spring_energy;
use super::Solver;
use crate::scene::WallKind;

/// A rise of the mechanical energy above its running minimum, as a share of the energy at
/// the start, that counts as a gain: Verlet's energy error oscillates with the contacts'
/// O((omega dt)^2) share of their elastic energy: through an undamped pair impact at
/// dt = 0.02 T_R (omega dt near 0.02) it sways by 1e-4 of all the energy (tests/envelope.rs).
/// In a heap little of the energy sits in the contacts at any time: the study's heap (sampled every 100 steps or 0.1 ms) rose by 1.6e-14 at dt = 0.027 T_R, 7.9e-11 at 0.2,
/// 2.0e-9 at 0.7 and 9.1e-7 at 0.9 T_R; at 1.0 T_R its grains gain speed until the
/// move-per-step check stops it.
pub const ENERGY_GAIN_TOLERANCE: f64 = 1e-3;

impl Solver {
    /// The mechanical energy, J (summed in index order), or None while a wall moves (the
    /// lifting cylinder or the turning drum does work on the bed).
    pub fn mechanical_energy(&self) -> Option<f64> {
        let moving = self.params.walls.iter().enumerate().any(|(w, wall)| {
            let lifts =
                matches!(wall.kind, WallKind::Cylinder { lift_speed, .. } if lift_speed > 0.0);
            self.wall_active[w] && (lifts || wall.spin.is_some()) && self.lift_start_s.is_some()
        });
        if moving {
            return None;
        }
        let g = glam::DVec3::from(self.params.gravity);
        let floor = glam::DVec3::new(0.0, 0.0, self.params.removal_z_m.unwrap_or(0.0));
        let mut e = 0.0;
        for p in &self.particles {
            e += 0.5 * p.mass * p.vel.length_squared() + 0.5 * p.inertia * p.omega.length_squared()
                - p.mass * g.dot(p.pos - floor);
        }
        for s in 0..self.nb.hist.len() {
            if !self.nb.touching[s] {
                continue;
            }
            let a = &self.particles[self.nb.owner[s] as usize];
            let b = &self.particles[self.nb.partner[s] as usize];
            let c = &self.nb.hist[s];
            let pp = self.params.pair(a.material as usize, b.material as usize);
            let r_star = a.radius * b.radius / (a.radius + b.radius);
            e += spring_energy(pp, self.params.rolling, r_star, c);
        }
        for (p, contacts) in self.particles.iter().zip(&self.wall_contacts) {
            for c in contacts {
                let wall = &self.params.walls[c.partner as usize];
                let pp = self.params.pair(p.material as usize, wall.material);
                e += spring_energy(pp, self.params.rolling, p.radius, c);
            }
        }
        Some(e)
    }
}

/// The largest rise of a sampled energy above its running minimum, as a share of the first
/// sample.
#[derive(Clone, Copy, Debug, Default)]
pub struct EnergyWatch {
    first: Option<f64>,
    lowest: f64,
    rise: f64,
    /// A sample was missing (a wall moved, or the backend does not tell).
    unknown: bool,
}

impl EnergyWatch {
    pub fn sample(&mut self, e: Option<f64>) {
        let Some(e) = e else {
            self.unknown = true;
            return;
        };
        match self.first {
            None => {
                self.first = Some(e);
                self.lowest = e;
            }
            Some(_) => {
                self.lowest = self.lowest.min(e);
                self.rise = self.rise.max(e - self.lowest);
            }
        }
    }

    /// The largest rise over the first sample's energy; None when no sample was taken, or
    /// only some (the rise is then over the known stretches only, and not claimed).
    pub fn rise_ratio(&self) -> Option<f64> {
        let first = self.first?;
        (!self.unknown).then(|| self.rise / first.abs().max(f64::MIN_POSITIVE))
    }

    /// Whether the energy rose beyond the tolerance (None: not known).
    pub fn gained(&self) -> Option<bool> {
        self.rise_ratio().map(|r| r > ENERGY_GAIN_TOLERANCE)
    }
}
