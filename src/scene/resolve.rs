//! `SimParams::resolve`: the scene file's tables made into a validated [`SimParams`]: every
//! range checked (errors name the field and the allowed range), SI units, defaults and
//! derived constants filled in. The bodies (materials, walls, particles, fill) are resolved
//! in `bodies.rs`; the time step, the stages and the outputs here.

use super::bodies;
use super::*;

/// A resolve result: the error is (field path, message).
pub(super) type Res<T> = Result<T, (String, String)>;

pub(super) fn bad<T>(field: &str, message: String) -> Res<T> {
    Err((field.to_string(), message))
}

/// The stage list of a scene that gives none.
fn default_stages() -> Vec<Stage> {
    vec![Stage::Run {
        name: "run".into(),
        duration_s: 0.1,
    }]
}

impl SimParams {
    /// Resolve and validate; errors are (field path, message).
    pub fn resolve(s: &Scene) -> Res<Self> {
        let materials = bodies::materials(s)?;
        let pairs = bodies::pairs(&materials);
        let mut walls = bodies::walls(s, &materials)?;
        let explicit = bodies::particles(s, &materials)?;
        let drum = bodies::drum(s, &materials, &explicit, &mut walls.list)?;
        let fill = match &s.fill {
            None => None,
            Some(f) => Some(bodies::fill(
                f,
                s.simulation.seed,
                &materials,
                walls.cylinder_region,
                s.drum.as_ref().zip(drum.as_ref()),
            )?),
        };
        bodies::check_used(&materials, &walls.list, &explicit, fill.as_ref())?;
        if explicit.is_empty() && fill.is_none() {
            return bad(
                "particles",
                "the scene has no particles: add [fill] or [[particles]]".into(),
            );
        }
        let rayleigh = smallest_rayleigh_time(&materials, &explicit, fill.as_ref());
        let dt_s = time_step(&s.simulation, rayleigh)?;
        let stages = stages(s, walls.cylinder.is_some() || drum.is_some())?;
        check_views(s)?;
        let mut p = SimParams {
            name: s.name.clone().unwrap_or_else(|| "scene".into()),
            gravity: s.simulation.gravity_m_s2,
            dt_s,
            rayleigh_time_s: rayleigh,
            seed: s.simulation.seed,
            neighbour_skin_m: s.simulation.neighbour_skin_m,
            rolling: s.physics.rolling_resistance,
            heat: s.physics.heat,
            clamp_normal: s.physics.clamp_normal_force,
            heat_area: s.physics.heat_contact_area,
            heat_time_scale: s.physics.heat_time_scale,
            heat_stages: s.physics.heat_stages.clone(),
            materials,
            pairs,
            walls: walls.list,
            base_wall: walls.base,
            cylinder_wall: walls.cylinder,
            drum,
            explicit,
            fill,
            stages,
            removal_z_m: None,
            measure: s.measure.clone(),
            output: s.output.clone(),
            render: s.render.clone(),
        };
        if let Some(b) = &s.base {
            let depth = match s.removal.below_base_m {
                Some(d) => {
                    check_pos("removal.below_base_m", d)?;
                    d
                }
                None => 3.0 * p.max_diameter(),
            };
            p.removal_z_m = Some(b.z_m - depth);
        }
        check_trace_ids(&p)?;
        Ok(p)
    }
}

/// The Rayleigh time (docs/model.md 1.5) over the particle materials in use, with the smallest
/// radius.
fn smallest_rayleigh_time(
    materials: &[MaterialParams],
    explicit: &[ParticleInit],
    fill: Option<&FillParams>,
) -> f64 {
    let mut used: Vec<(usize, f64)> = explicit.iter().map(|p| (p.material, p.radius)).collect();
    if let Some(f) = fill {
        used.push((f.material, 0.5 * materials[f.material].diameter_m[0]));
    }
    used.iter().fold(f64::INFINITY, |t, (m, r)| {
        t.min(rayleigh_time(&materials[*m], *r))
    })
}

/// `[simulation]`: the skin, the time step (given, as a fraction of T_R, or the default
/// fraction) below T_R unless `dt_past_rayleigh`, and gravity.
fn time_step(sim: &Simulation, rayleigh: f64) -> Res<f64> {
    if let Some(skin) = sim.neighbour_skin_m {
        check_pos("simulation.neighbour_skin_m", skin)?;
    }
    let dt_s = match (sim.dt_s, sim.dt_rayleigh) {
        (Some(_), Some(_)) => {
            return bad(
                "simulation.dt_s",
                "give dt_s or dt_rayleigh, not both".into(),
            )
        }
        (Some(dt), None) => {
            check_pos("simulation.dt_s", dt)?;
            dt
        }
        (None, Some(fr)) => {
            let past = sim.dt_past_rayleigh;
            if !(fr > 0.0 && (fr < 1.0 || past && fr.is_finite())) {
                return bad(
                    "simulation.dt_rayleigh",
                    format!(
                        "{fr} is outside (0, 1) (beyond 1 only with \
                         simulation.dt_past_rayleigh = true)"
                    ),
                );
            }
            fr * rayleigh
        }
        (None, None) => DEFAULT_DT_RAYLEIGH * rayleigh,
    };
    if dt_s >= rayleigh && !sim.dt_past_rayleigh {
        return bad(
            "simulation.dt_s",
            format!(
                "{dt_s:.3e} s is at or above the Rayleigh time {rayleigh:.3e} s; \
                 allowed: dt < T_R (0.1-0.3 T_R is usual: dt_rayleigh = 0.2; \
                 simulation.dt_past_rayleigh = true lifts the limit for envelope runs)"
            ),
        );
    }
    if sim.gravity_m_s2.iter().any(|g| !g.is_finite()) {
        return bad("simulation.gravity_m_s2", "must be finite".into());
    }
    Ok(dt_s)
}

/// `[[stages]]` checked (a release needs a cylinder to release or a drum to turn: `releasable`), or the default stage; the heat time
/// scale; and every stage named by `physics.heat_stages` and `output.trace_stages` exists.
fn stages(s: &Scene, releasable: bool) -> Res<Vec<Stage>> {
    for (i, st) in s.stages.iter().enumerate() {
        let f = |x: &str| format!("stages.{i}.{x}");
        match st {
            Stage::Settle {
                max_time_s,
                min_time_s,
                hold_s,
                ke_per_particle_j,
                still_speed_m_s,
                ..
            } => {
                check_pos(&f("max_time_s"), *max_time_s)?;
                check_nonneg(&f("min_time_s"), *min_time_s)?;
                check_nonneg(&f("hold_s"), *hold_s)?;
                // It would end the stage at its cap before its minimum.
                if min_time_s > max_time_s {
                    return bad(
                        &f("min_time_s"),
                        format!(
                            "{min_time_s} s is above max_time_s = {max_time_s} s: the stage \
                             would stop at max_time_s before its minimum; allowed: \
                             min_time_s <= max_time_s"
                        ),
                    );
                }
                check_pos(&f("still_speed_m_s"), *still_speed_m_s)?;
                if let Some(k) = ke_per_particle_j {
                    check_pos(&f("ke_per_particle_j"), *k)?;
                }
            }
            Stage::Release {} => {
                if !releasable {
                    return bad(
                        &f("kind"),
                        "`release` needs a [cylinder] to release or a [drum] to turn".into(),
                    );
                }
            }
            Stage::Run { duration_s, .. } => check_pos(&f("duration_s"), *duration_s)?,
        }
    }
    let stages = if s.stages.is_empty() {
        default_stages()
    } else {
        s.stages.clone()
    };
    // An angle measured on a column still standing in its cylinder is no angle of repose,
    // and a drum that never turns has no dynamic angle.
    let measured = s.measure.enabled && (s.base.is_some() || s.drum.is_some());
    if releasable && measured && !stages.iter().any(|st| matches!(st, Stage::Release {})) {
        let given = if s.stages.is_empty() {
            "no [[stages]] are given (the default is one 0.1 s run)"
        } else {
            "no stage has kind = \"release\""
        };
        let what = if s.drum.is_some() {
            "the [drum] never turns but its dynamic angle is measured"
        } else {
            "the [cylinder] is never released but the heap is measured"
        };
        return bad(
            "stages",
            format!(
                "{what}: {given}; add a `release` stage after the fill settles, or set \
                 measure.enabled = false"
            ),
        );
    }
    let hs = s.physics.heat_time_scale;
    if !(hs.is_finite() && (1.0..=1e6).contains(&hs)) {
        return bad(
            "physics.heat_time_scale",
            format!("{hs} is outside [1, 1e6]"),
        );
    }
    let known: Vec<&str> = stages.iter().map(Stage::name).collect();
    for (field, names) in [
        ("physics.heat_stages", &s.physics.heat_stages),
        ("output.trace_stages", &s.output.trace_stages),
    ] {
        if let Some(n) = names
            .iter()
            .flatten()
            .find(|n| !known.contains(&n.as_str()))
        {
            return bad(
                field,
                format!(
                    "no stage is named `{n}`; the stages are {}",
                    known.join(", ")
                ),
            );
        }
    }
    Ok(stages)
}

/// `[measure]` and `[render]`: the azimuths, the pixel, the views (a base-stress or
/// silhouette view needs a base).
fn check_views(s: &Scene) -> Res<()> {
    if s.measure.azimuths == 0 || s.measure.azimuths > MAX_AZIMUTHS {
        return bad(
            "measure.azimuths",
            format!("{} is outside [1, {MAX_AZIMUTHS}]", s.measure.azimuths),
        );
    }
    check_pos("measure.pixel_mm", s.measure.pixel_mm)?;
    if let Some(b) = s.base.as_ref().filter(|_| s.measure.enabled) {
        let across = 2.0 * b.radius_m / s.measure.pixel_m();
        if across > MAX_PIXELS_ACROSS_BASE {
            return bad(
                "measure.pixel_mm",
                format!(
                    "{} mm puts {across:.3e} pixels across the base (a silhouette of about \
                     its square); at most {MAX_PIXELS_ACROSS_BASE}: pixel_mm >= {:.3e}",
                    s.measure.pixel_mm,
                    2e3 * b.radius_m / MAX_PIXELS_ACROSS_BASE
                ),
            );
        }
    }
    s.render.validate()?;
    if s.base.is_none() {
        let needs_base = [ViewKind::BaseStress, ViewKind::Silhouette];
        if let Some(v) = s
            .render
            .stills
            .iter()
            .chain(&s.render.video)
            .find(|v| needs_base.contains(v))
        {
            return bad(
                "render.stills",
                format!("the {} view needs a base", v.name()),
            );
        }
    }
    Ok(())
}

/// `output.trace_particles` names particles that exist.
fn check_trace_ids(p: &SimParams) -> Res<()> {
    if let Some(ids) = &p.output.trace_particles {
        let n = p.initial_particles();
        if let Some(bad_id) = ids.iter().find(|&&i| i as usize >= n) {
            return bad(
                "output.trace_particles",
                format!("id {bad_id} is outside [0, {}]", n - 1),
            );
        }
    }
    Ok(())
}

pub(super) fn check_finite(field: &str, v: f64) -> Res<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err((field.into(), format!("{v} must be finite")))
    }
}
pub(super) fn check_pos(field: &str, v: f64) -> Res<()> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err((field.into(), format!("{v} must be positive and finite")))
    }
}
/// A temperature: above 0 K, at most [`MAX_TEMPERATURE_K`](super::MAX_TEMPERATURE_K).
pub(super) fn check_temperature(field: &str, v: f64) -> Res<()> {
    let max = super::MAX_TEMPERATURE_K;
    if v > 0.0 && v <= max {
        Ok(())
    } else {
        Err((field.into(), format!("{v:?} K: must be in (0, {max}] K")))
    }
}
pub(super) fn check_nonneg(field: &str, v: f64) -> Res<()> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err((field.into(), format!("{v} must be >= 0 and finite")))
    }
}
