//! What a scene will cost before it runs, as an upper bound: every settle stage to its time
//! cap, every particle to the end. `repose check` prints it; `repose run` and `repose
//! sweep` (each run at its threads) refuse a scene past [`MAX_WALL_S`] or
//! [`MAX_MEMORY_BYTES`] unless `--no-cost-limit` (a dt of 1e-12 s, say, would run for years
//! with no output).

use crate::scene::{SimParams, Stage};

/// CPU particle-steps per second per thread: `repose bench` box-20k at one thread on the
/// 2-core VM, 2026-12-16 (7.4e6; docs/performance.md), rounded down.
pub const CPU_RATE_PER_THREAD: f64 = 7.0e6;
/// Memory per particle, bytes: the state, its listed pairs with their histories and
/// constants; the resident size of `repose bench` at box-200k (303 MB) less box-20k's
/// (37 MB), over the 180,000 particles between them, rounded up.
pub const BYTES_PER_PARTICLE: f64 = 1500.0;
/// Memory of a run before its particles, bytes: box-20k's resident 37 MB less its 20,000
/// particles at [`BYTES_PER_PARTICLE`], rounded up.
pub const BASE_BYTES: f64 = 10e6;
/// The longest estimated run `repose run` starts without `--no-cost-limit`: 7 days, s.
pub const MAX_WALL_S: f64 = 7.0 * 86_400.0;
/// The most estimated memory `repose run` starts without `--no-cost-limit`: 64 GiB.
pub const MAX_MEMORY_BYTES: f64 = 64.0 * 1024.0 * 1024.0 * 1024.0;

/// A scene's cost, as an upper bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cost {
    pub particles: usize,
    /// Steps of every stage to its end (a settle to its `max_time_s`).
    pub steps: f64,
    pub particle_steps: f64,
    pub memory_bytes: f64,
    /// At [`CPU_RATE_PER_THREAD`] on `threads` threads, s.
    pub wall_s: f64,
    pub threads: usize,
}

impl Cost {
    pub fn of(p: &SimParams, threads: usize) -> Cost {
        let particles = p.initial_particles();
        let time_s: f64 = p
            .stages
            .iter()
            .map(|st| match st {
                Stage::Run { duration_s, .. } => *duration_s,
                Stage::Settle { max_time_s, .. } => *max_time_s,
                Stage::Release {} => 0.0,
            })
            .sum();
        let steps = (time_s / p.dt_s).ceil();
        let particle_steps = steps * particles as f64;
        let threads = threads.max(1);
        Cost {
            particles,
            steps,
            particle_steps,
            memory_bytes: BASE_BYTES + particles as f64 * BYTES_PER_PARTICLE,
            wall_s: particle_steps / (CPU_RATE_PER_THREAD * threads as f64),
            threads,
        }
    }

    /// The estimate as `repose check` prints it.
    pub fn line(&self) -> String {
        format!(
            "cost at most: {:.3e} steps, {:.3e} particle-steps, {:.0} MB, {} on the CPU at \
             {CPU_RATE_PER_THREAD:.1e} particle-steps/s a thread x {} threads",
            self.steps,
            self.particle_steps,
            self.memory_bytes / 1e6,
            duration(self.wall_s),
            self.threads
        )
    }

    /// Why `repose run` will not start it without `--no-cost-limit`.
    pub fn refusal(&self) -> Option<String> {
        if self.wall_s > MAX_WALL_S {
            return Some(format!(
                "the run could take up to {} on the CPU ({:.3e} steps of {} particles; \
                 allowed without --no-cost-limit: {}): check simulation.dt_s (or the modulus \
                 and size that set it) and the stages' durations",
                duration(self.wall_s),
                self.steps,
                self.particles,
                duration(MAX_WALL_S)
            ));
        }
        if self.memory_bytes > MAX_MEMORY_BYTES {
            return Some(format!(
                "the run needs about {:.0} GB for {} particles; allowed without \
                 --no-cost-limit: {:.0} GB",
                self.memory_bytes / 1e9,
                self.particles,
                MAX_MEMORY_BYTES / 1e9
            ));
        }
        None
    }
}

/// Seconds in the largest unit that keeps them readable.
fn duration(s: f64) -> String {
    match s {
        s if s < 120.0 => format!("{s:.0} s"),
        s if s < 7200.0 => format!("{:.0} min", s / 60.0),
        s if s < 2.0 * 86_400.0 => format!("{:.1} h", s / 3600.0),
        s if s < 730.0 * 86_400.0 => format!("{:.1} days", s / 86_400.0),
        s if s < 1e4 * 365.25 * 86_400.0 => format!("{:.0} years", s / (365.25 * 86_400.0)),
        s => format!("{:.1e} years", s / (365.25 * 86_400.0)),
    }
}
