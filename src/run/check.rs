//! `repose check`'s report and the refusal `repose run` applies before its first step: the
//! step against the Rayleigh time, the margins against the stability envelope, particles
//! that start in each other or a wall, and the cost estimate.

use crate::physics::cost::Cost;
use crate::physics::limits::{start_overlap, Margins};
use crate::scene::SimParams;

/// What `repose check` says of a resolved scene.
pub struct Check {
    /// The report, line by line.
    pub lines: Vec<String>,
    /// Why no run of it starts: past the stability envelope, or particles that start
    /// overlapping (the cost is refused apart, unless `--no-cost-limit`).
    pub refusal: Option<String>,
    /// The cost estimate at the threads given.
    pub cost: Cost,
}

/// Check a scene resolved by `scene::load`; `threads` for the cost estimate.
pub fn check(p: &SimParams, threads: usize) -> Check {
    let mut lines = vec![format!(
        "dt = {:.3e} s, Rayleigh time = {:.3e} s (dt = {:.3} T_R)",
        p.dt_s,
        p.rayleigh_time_s,
        p.dt_over_rayleigh()
    )];
    lines.extend(p.dt_note());
    let margins = Margins::of(p);
    if let Some(m) = &margins {
        lines.push("margins against the stability envelope (1 is the limit):".into());
        lines.extend(m.lines().into_iter().map(|l| format!("  {l}")));
        lines.extend(m.warning());
    }
    let refusal = margins
        .and_then(|m| m.refusal())
        .or_else(|| start_overlap(p));
    let cost = Cost::of(p, threads);
    lines.push(cost.line());
    if let Some(why) = cost.refusal() {
        lines.push(format!(
            "repose run refuses it without --no-cost-limit: {why}"
        ));
    }
    lines.push(format!(
        "{} particles, {} walls, {} stages",
        p.initial_particles(),
        p.walls.len(),
        p.stages.len()
    ));
    Check {
        lines,
        refusal,
        cost,
    }
}
