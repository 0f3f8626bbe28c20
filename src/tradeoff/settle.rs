//! The settle criteria knobs, `settle` and `hold`: how early a settle stage may stop. A
//! settle stage ends when the mean translational kinetic energy per particle has stayed
//! below its threshold (that of a particle at `still_speed_m_s`, or `ke_per_particle_j`)
//! for `hold_s`. `settle` loosens every settle stage's still speed by one factor, `hold`
//! shortens every settle stage's hold time by one factor, each stage from its own value:
//! one change at a time, every stage alike.
//!
//! Two knobs rather than one: a sweep's values are one field's, and one variant set that
//! mixed still-speed and hold variants would need a value axis meaning two things. Each
//! knob's value is its factor on the reference's own values (the stages have different
//! ones), and the reference sits at 1 on both axes.

use anyhow::Context as _;

use crate::scene::{SimParams, Stage};
use crate::sweep::{Parameter, Tied};

/// Factors on every settle stage's still speed (the `settle` knob): looser, earlier stops.
pub const STILL_SPEED_FACTORS: [f64; 3] = [2.0, 5.0, 10.0];

/// Factors on every settle stage's hold time (the `hold` knob): shorter, earlier stops.
pub const HOLD_FACTORS: [f64; 2] = [0.5, 0.25];

/// A settle stage's index in `stages` and criteria.
struct Criteria {
    index: usize,
    still_speed_m_s: f64,
    hold_s: f64,
    ke_per_particle_j: Option<f64>,
}

fn settle_stages(p: &SimParams) -> Vec<Criteria> {
    p.stages
        .iter()
        .enumerate()
        .filter_map(|(index, s)| match s {
            Stage::Settle {
                still_speed_m_s,
                hold_s,
                ke_per_particle_j,
                ..
            } => Some(Criteria {
                index,
                still_speed_m_s: *still_speed_m_s,
                hold_s: *hold_s,
                ke_per_particle_j: *ke_per_particle_j,
            }),
            _ => None,
        })
        .collect()
}

/// The first settle stage's still speed, m/s: the `settle` knob's values are over it.
pub fn reference_still_speed(p: &SimParams) -> Option<f64> {
    settle_stages(p).first().map(|c| c.still_speed_m_s)
}

/// The first settle stage's hold time that is not 0, s: the `hold` knob's values are over it.
pub fn reference_hold(p: &SimParams) -> Option<f64> {
    settle_stages(p)
        .into_iter()
        .map(|c| c.hold_s)
        .find(|&h| h > 0.0)
}

/// The `settle` knob as a swept parameter: the first settle stage's still speed times each
/// factor, every other settle stage's tied to its own value times the factor. A stage that
/// gives its threshold as `ke_per_particle_j` (which overrides the still speed) has that
/// scaled by the factor squared, the same loosening (the energy of a speed goes as its
/// square); its still speed, ignored by the run, is set too, so the first stage's names the
/// factor whatever its threshold.
pub fn still_speed_parameter(p: &SimParams) -> anyhow::Result<Parameter> {
    let stages = settle_stages(p);
    let first = stages
        .first()
        .context("the scene has no settle stage: the settle knob has no criterion to loosen")?;
    let scaled = |v: f64, power: i32| -> Vec<f64> {
        STILL_SPEED_FACTORS
            .iter()
            .map(|f| f.powi(power) * v)
            .collect()
    };
    let mut with = Vec::new();
    for c in &stages {
        if c.index != first.index {
            with.push(Tied {
                path: format!("stages.{}.still_speed_m_s", c.index),
                values: scaled(c.still_speed_m_s, 1),
            });
        }
        if let Some(ke) = c.ke_per_particle_j {
            with.push(Tied {
                path: format!("stages.{}.ke_per_particle_j", c.index),
                values: scaled(ke, 2),
            });
        }
    }
    Ok(Parameter {
        path: format!("stages.{}.still_speed_m_s", first.index),
        also: vec![],
        values: scaled(first.still_speed_m_s, 1),
        with,
        label: Some("still speed (m/s)".into()),
        display_factor: 1.0,
    })
}

/// The `hold` knob as a swept parameter: the first settle stage that holds (hold_s > 0)
/// times each factor, every other holding stage tied to its own value times the factor (a
/// stage that holds 0 s has nothing to shorten and stays as it is).
pub fn hold_parameter(p: &SimParams) -> anyhow::Result<Parameter> {
    let stages: Vec<Criteria> = settle_stages(p)
        .into_iter()
        .filter(|c| c.hold_s > 0.0)
        .collect();
    let first = stages.first().context(
        "the scene has no settle stage that holds (hold_s > 0): the hold knob has nothing to shorten",
    )?;
    let scaled = |v: f64| -> Vec<f64> { HOLD_FACTORS.iter().map(|f| f * v).collect() };
    let with = stages
        .iter()
        .skip(1)
        .map(|c| Tied {
            path: format!("stages.{}.hold_s", c.index),
            values: scaled(c.hold_s),
        })
        .collect();
    Ok(Parameter {
        path: format!("stages.{}.hold_s", first.index),
        also: vec![],
        values: scaled(first.hold_s),
        with,
        label: Some("hold (s)".into()),
        display_factor: 1.0,
    })
}
