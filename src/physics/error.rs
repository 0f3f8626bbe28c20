//! Why a step stops: a numerical blow-up, a particle moving farther in one step than a
//! contact can resolve, or the explicit heat update past its limit, each with the numbers
//! that say why and the fix, and the checks after each step that find them.

use super::limits::HEAT_EXPLICIT_LIMIT;
use crate::scene::SimParams;

/// A numerical blow-up or a capacity problem that stops the run.
#[derive(Debug, thiserror::Error)]
pub enum StepError {
    #[error(
        "numerical blow-up at t = {time_s:.6} s (step {step}): {what}. The time step dt = {dt_s:.3e} s \
         is {ratio:.2} of the Rayleigh time T_R = {rayleigh_s:.3e} s and {ratio_c:.3} of the Hertz contact \
         time t_c = {hertz_s:.3e} s at 1 m/s; use dt <= 0.2 T_R and dt <= t_c / 20 (e.g. --set simulation.dt_rayleigh=0.1), \
         or a stiffer material"
    )]
    BlowUp {
        time_s: f64,
        step: u64,
        what: String,
        dt_s: f64,
        ratio: f64,
        rayleigh_s: f64,
        ratio_c: f64,
        hertz_s: f64,
    },
    #[error(
        "{} moved {:.3e} m in one step at t = {time_s:.6} s (step {step}), at {speed:.3e} m/s: \
         more than {limit_m:.3e} m ({MAX_STEP_RADII} of the smallest radius), so its contacts \
         cannot be resolved and it may pass through a wall. The time step dt = {dt_s:.3e} s \
         allows {:.3e} m/s; check the scene's velocities and what drives them (where nothing \
         in the scene drives a particle that fast, the step made the energy: it is past a Verlet \
         limit, see `repose check`), or use dt <= {:.3e} s (--set simulation.dt_s=...)",
        .id.map_or("a particle".to_string(), |id| format!("particle {id}")),
        .speed * .dt_s,
        .limit_m / .dt_s,
        .limit_m / .speed
    )]
    TooFast {
        time_s: f64,
        step: u64,
        /// The particle's id (None: the GPU, which tells only that one did).
        id: Option<u32>,
        /// Its speed, m/s.
        speed: f64,
        /// The farthest a particle may move in one step, m.
        limit_m: f64,
        dt_s: f64,
    },
    #[error(
        "the explicit heat update is past its stability limit at t = {time_s:.6} s (step {step}): \
         particle {id} reached {temp_k:.3} K, outside the range {:.3}-{:.3} K its neighbours and \
         walls hold. Its heat number dt x heat_time_scale x sum(h) / (m c_p) is {number:.3} \
         (stable up to {HEAT_EXPLICIT_LIMIT}); use physics.heat_time_scale <= {:.3e} (now {scale:.3e}) \
         or a smaller dt",
        .range_k.0,
        .range_k.1,
        .scale * HEAT_EXPLICIT_LIMIT / .number.max(f64::MIN_POSITIVE)
    )]
    HeatUnstable {
        time_s: f64,
        step: u64,
        id: u32,
        temp_k: f64,
        /// The range of the temperatures at the start, the walls' included, K.
        range_k: (f64, f64),
        /// The particle's heat number at the stop (`limits::heat_number`).
        number: f64,
        /// `physics.heat_time_scale`.
        scale: f64,
    },
}

/// An overlap beyond this share of the smaller radius is a numerical blow-up: Hertz's law
/// means nothing there, and a stable step never gets near it (the study's heap peaks at
/// 0.018, the tradeoff fails a variant at `limits::OVERLAP_LIMIT` = 0.05).
pub const BLOW_UP_OVERLAP: f64 = 0.5;

/// The farthest a particle may move in one step, as a fraction of the smallest radius.
/// Beyond it a contact is met at an overlap that is already a large share of a radius, and
/// a sphere can cross a thin wall (the base disk) between two steps: LIGGGHTS's
/// `check/timestep/gran` warns at a whole radius; a tenth keeps some ten steps for the
/// approach. A heap's fastest grains (about 1.5 m/s after a 0.1 m fall) move 0.007 of a
/// 2 mm radius a step at dt = 1e-6 s, 0.03 at dt = 0.9 T_R.
pub const MAX_STEP_RADII: f64 = 0.1;

impl StepError {
    /// A particle (`id` where known, at `speed` m/s) moved more than `limit_m` in the step
    /// at `time_s`.
    pub fn too_fast(
        params: &SimParams,
        time_s: f64,
        step: u64,
        id: Option<u32>,
        speed: f64,
        limit_m: f64,
    ) -> Self {
        StepError::TooFast {
            time_s,
            step,
            id,
            speed,
            limit_m,
            dt_s: params.dt_s,
        }
    }

    /// A blow-up at `time_s`, with the time step set against the Rayleigh time and the
    /// Hertz contact time `hertz_s` (at 1 m/s) of the scene.
    pub fn blow_up(params: &SimParams, time_s: f64, step: u64, what: String, hertz_s: f64) -> Self {
        StepError::BlowUp {
            time_s,
            step,
            what,
            dt_s: params.dt_s,
            ratio: params.dt_over_rayleigh(),
            rayleigh_s: params.rayleigh_time_s,
            ratio_c: params.dt_s / hertz_s,
            hertz_s,
        }
    }
}

/// The checks after each step that raise these errors.
impl super::Solver {
    /// The stop of an explicit heat update past its limit, seen at particle `i`.
    fn heat_unstable(&self, i: usize) -> StepError {
        let p = &self.particles[i];
        let m = &self.params.materials[p.material as usize];
        let number = super::limits::heat_number(
            self.params.dt_s,
            self.params.heat_time_scale,
            self.conductance_sum(i),
            p.mass,
            m.heat_capacity_j_kg_k,
        );
        StepError::HeatUnstable {
            time_s: self.time_s,
            step: self.steps,
            id: p.id,
            temp_k: p.temp,
            range_k: self.temp_range,
            number,
            scale: self.params.heat_time_scale,
        }
    }

    /// Stop when the last drift's largest squared move `max_step2` (m^2) is farther than
    /// contacts can resolve (`max_step_m`), naming the fastest particle.
    pub(super) fn check_moves(&self, max_step2: f64) -> Result<(), StepError> {
        let limit = self.max_step_m();
        if max_step2 <= limit * limit {
            return Ok(());
        }
        let fastest = self
            .particles
            .iter()
            .filter(|p| !p.fixed)
            .max_by(|a, b| a.vel.length_squared().total_cmp(&b.vel.length_squared()));
        let (id, speed) = fastest.map_or((0, f64::NAN), |p| (p.id, p.vel.length()));
        // No time step resolves an infinite speed: the state blew up, and the fix is the
        // step against the contact times, not a smaller dt from this speed.
        if !speed.is_finite() {
            return Err(StepError::blow_up(
                &self.params,
                self.time_s,
                self.steps,
                format!("particle {id} has a non-finite velocity"),
                self.hertz_time_s(1.0),
            ));
        }
        Err(StepError::too_fast(
            &self.params,
            self.time_s,
            self.steps,
            Some(id),
            speed,
            limit,
        ))
    }

    pub(super) fn check(&self) -> Result<(), StepError> {
        if let Some(i) = self.heat_escape {
            return Err(self.heat_unstable(i));
        }
        if self.max_overlap_ratio <= super::BLOW_UP_OVERLAP {
            return Ok(());
        }
        let bad_state = self
            .particles
            .iter()
            .zip(&self.loads)
            .find(|(p, l)| {
                !(p.pos.is_finite()
                    && p.vel.is_finite()
                    && l.force.is_finite()
                    && l.torque.is_finite())
            })
            .map(|(p, _)| p);
        let what = match bad_state {
            Some(p) => format!(
                "particle {} has a non-finite position, velocity or force",
                p.id
            ),
            None => format!(
                "an overlap reached {:.0}% of a radius",
                100.0 * self.max_overlap_ratio
            ),
        };
        Err(StepError::blow_up(
            &self.params,
            self.time_s,
            self.steps,
            what,
            self.hertz_time_s(1.0),
        ))
    }
}
