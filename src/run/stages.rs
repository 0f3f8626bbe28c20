//! One stage of the heap procedure (docs/procedure.md 1) on a solver: a release (instant), a run
//! of a set duration, or a settle that ends when the heap holds still (or at its time cap).

use std::time::Instant;

use super::log::{advance_chunk, traced, Log};
use super::result::StageSummary;
use super::Dem;
use crate::scene::Stage;

/// How a stage's steps ended: Ok((name, kind, ended_by)), or the solver's stop (a blow-up)
/// as the inner error; the outer error is an output failure.
type Ended = anyhow::Result<anyhow::Result<(String, &'static str, String)>>;

/// Run stage `k` of the scene: the heat switch and the trace set for it, its steps, then
/// its summary. The inner error is the solver stopping.
pub(super) fn run_stage(
    s: &mut dyn Dem,
    k: usize,
    stage: &Stage,
    log: &mut Log,
) -> anyhow::Result<anyhow::Result<StageSummary>> {
    // The scene's heat switch; `physics.heat_stages` turns conduction on only in the
    // stages it names.
    let heat_scene = log.heat_scene;
    let heat_now = heat_scene
        && s.params()
            .heat_stages
            .as_ref()
            .is_none_or(|l| l.iter().any(|n| n == stage.name()));
    if heat_scene {
        s.set_heat(heat_now);
    }
    // The trace records in the stages `output.trace_stages` names, each from its start.
    let trace_on = traced(s, stage.name());
    if trace_on && !log.trace_on && k > 0 {
        if let Some(t) = log.trace.as_mut() {
            t.record(&s.checkpoint("trace")?)?;
        }
    }
    log.trace_on = trace_on;
    log.stage_index = k;
    if let Some(st) = log.studio.as_mut().filter(|_| k > 0) {
        st.reframe();
    }
    let start = s.time_s();
    let steps0 = s.steps();
    let t0 = Instant::now();
    let ended = match stage {
        Stage::Release {} => {
            s.release();
            if let Some(d) = log.drum.as_mut() {
                d.released(s.time_s());
            }
            Ok(Ok((
                "release".to_string(),
                "release",
                "instant".to_string(),
            )))
        }
        Stage::Run { name, duration_s } => run_for(s, name, *duration_s, log, t0),
        Stage::Settle { .. } => settle(s, stage, log, t0),
    };
    let ended = ended?;
    log.stepping_s += t0.elapsed().as_secs_f64();
    let (name, kind, ended_by) = match ended {
        Ok(e) => e,
        Err(e) => return Ok(Err(e)),
    };
    Ok(Ok(StageSummary {
        name,
        kind: kind.to_string(),
        ended_by,
        start_s: start,
        end_s: s.time_s(),
        steps: s.steps() - steps0,
        particles: s.particle_count(),
        kinetic_energy_j: s.kinetic_energy(),
        heat: heat_now,
        mean_temperature_k: if heat_scene {
            Some(s.mean_temperature_k()?)
        } else {
            None
        },
    }))
}

/// A `run` stage: `duration_s` of simulated time.
fn run_for(s: &mut dyn Dem, name: &str, duration_s: f64, log: &mut Log, t0: Instant) -> Ended {
    let steps0 = s.steps();
    let total = (duration_s / s.params().dt_s).round() as u64;
    while s.steps() - steps0 < total {
        let left = total - (s.steps() - steps0);
        let chunk = log.next_chunk(s.steps(), left.min(log.check_every));
        if let Err(e) = advance_chunk(s, chunk, log, name, t0, steps0)? {
            return Ok(Err(e));
        }
    }
    Ok(Ok((name.to_string(), "run", "duration".to_string())))
}

/// A `settle` stage: until the mean translational kinetic energy per particle has stayed
/// under the threshold for `hold_s` (after `min_time_s`), or `max_time_s`.
fn settle(s: &mut dyn Dem, stage: &Stage, log: &mut Log, t0: Instant) -> Ended {
    let Stage::Settle {
        name,
        max_time_s,
        min_time_s,
        hold_s,
        ke_per_particle_j,
        still_speed_m_s,
    } = stage
    else {
        unreachable!("settle() is called with a settle stage");
    };
    let start = s.time_s();
    let steps0 = s.steps();
    let check_every = log.check_every;
    let mean_mass = s.mean_particle_mass();
    let threshold = ke_per_particle_j.unwrap_or(0.5 * mean_mass * still_speed_m_s.powi(2));
    let mut still_since: Option<f64> = None;
    let mut since_check = 0;
    let cap_steps = (max_time_s / s.params().dt_s).ceil() as u64;
    let ended = loop {
        let to_cap = cap_steps.saturating_sub(s.steps() - steps0).max(1);
        let chunk = log.next_chunk(s.steps(), (check_every - since_check).min(to_cap));
        if let Err(e) = advance_chunk(s, chunk, log, name, t0, steps0)? {
            return Ok(Err(e));
        }
        since_check = (since_check + chunk) % check_every;
        let elapsed = s.time_s() - start;
        if since_check == 0 {
            let ke = s.translational_kinetic_energy() / s.particle_count().max(1) as f64;
            if ke < threshold {
                still_since.get_or_insert(s.time_s());
            } else {
                still_since = None;
            }
            if elapsed >= *min_time_s && still_since.is_some_and(|t| s.time_s() - t >= *hold_s) {
                break "still";
            }
        }
        if elapsed >= *max_time_s || s.steps() - steps0 >= cap_steps {
            break "time_cap";
        }
    };
    Ok(Ok((name.clone(), "settle", ended.to_string())))
}
