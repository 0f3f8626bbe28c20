//! `SimParams::resolve`: the scene file's tables made into a validated [`SimParams`]: every
//! range checked (errors name the field and the allowed range), SI units, defaults and
//! derived constants filled in.

use super::*;

impl SimParams {
    /// Resolve and validate; errors are (field path, message).
    pub fn resolve(s: &Scene) -> Result<Self, (String, String)> {
        let bad = |f: &str, m: String| Err((f.to_string(), m));
        if s.materials.is_empty() {
            return bad("materials", "at least one material is needed".into());
        }
        let mut materials = Vec::new();
        for (name, m) in &s.materials {
            let f = |x: &str| format!("materials.{name}.{x}");
            check_pos(&f("youngs_modulus_pa"), m.youngs_modulus_pa)?;
            let e_real = m.youngs_modulus_real_pa.unwrap_or(m.youngs_modulus_pa);
            check_pos(&f("youngs_modulus_real_pa"), e_real)?;
            if !(0.0..0.5).contains(&m.poisson_ratio) {
                return bad(
                    &f("poisson_ratio"),
                    format!("{} is outside [0, 0.5)", m.poisson_ratio),
                );
            }
            if !(0.0..=1.0).contains(&m.restitution) {
                return bad(
                    &f("restitution"),
                    format!("{} is outside [0, 1]", m.restitution),
                );
            }
            check_pos(&f("density_kg_m3"), m.density_kg_m3)?;
            check_nonneg(&f("sliding_friction"), m.sliding_friction)?;
            check_nonneg(&f("rolling_friction"), m.rolling_friction)?;
            if !(0.0..=1.0).contains(&m.rolling_damping) {
                return bad(
                    &f("rolling_damping"),
                    format!("{} is outside [0, 1]", m.rolling_damping),
                );
            }
            check_pos(&f("heat_capacity_j_kg_k"), m.heat_capacity_j_kg_k)?;
            check_nonneg(&f("conductivity_w_m_k"), m.conductivity_w_m_k)?;
            let diameter_m = match (m.diameter_m, m.diameter_range_m) {
                (Some(_), Some(_)) => {
                    return bad(
                        &f("diameter_range_m"),
                        "give diameter_m or diameter_range_m, not both".into(),
                    )
                }
                (Some(d), None) => {
                    check_pos(&f("diameter_m"), d)?;
                    [d, d]
                }
                (None, Some([lo, hi])) => {
                    check_pos(&f("diameter_range_m"), lo)?;
                    if hi < lo || !hi.is_finite() {
                        return bad(
                            &f("diameter_range_m"),
                            format!("[{lo}, {hi}]: max must be finite and >= min > 0"),
                        );
                    }
                    [lo, hi]
                }
                (None, None) => [0.004, 0.004],
            };
            materials.push(MaterialParams {
                name: name.clone(),
                youngs_modulus_pa: m.youngs_modulus_pa,
                youngs_modulus_real_pa: e_real,
                poisson_ratio: m.poisson_ratio,
                shear_modulus_pa: m.youngs_modulus_pa / (2.0 * (1.0 + m.poisson_ratio)),
                restitution: m.restitution,
                density_kg_m3: m.density_kg_m3,
                sliding_friction: m.sliding_friction,
                rolling_friction: m.rolling_friction,
                rolling_damping: m.rolling_damping,
                heat_capacity_j_kg_k: m.heat_capacity_j_kg_k,
                conductivity_w_m_k: m.conductivity_w_m_k,
                diameter_m,
            });
        }
        let nm = materials.len();
        let mut pairs = Vec::with_capacity(nm * nm);
        for a in &materials {
            for b in &materials {
                pairs.push(PairParams::new(a, b));
            }
        }
        let find = |field: &str, name: &str| -> Result<usize, (String, String)> {
            materials
                .iter()
                .position(|m| m.name == name)
                .ok_or_else(|| {
                    (
                        field.to_string(),
                        format!(
                            "no material named `{name}` (have: {})",
                            materials
                                .iter()
                                .map(|m| m.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                })
        };
        let wall_mat = |field: &str, m: &Option<String>| -> Result<usize, (String, String)> {
            match m {
                Some(n) => find(field, n),
                None => find(field, "wall")
                    .or_else(|_| find(field, "particle"))
                    .or(Ok(0)),
            }
        };

        let mut walls = Vec::new();
        let mut base_wall = None;
        let mut cylinder_wall = None;
        let mut base_centre = [0.0; 3];
        let mut base_radius = None;
        if let Some(b) = &s.base {
            check_pos("base.radius_m", b.radius_m)?;
            check_finite("base.z_m", b.z_m)?;
            if let Some(t) = b.temperature_k {
                check_pos("base.temperature_k", t)?;
            }
            base_centre = [0.0, 0.0, b.z_m];
            base_radius = Some(b.radius_m);
            base_wall = Some(walls.len());
            walls.push(WallParams {
                kind: WallKind::Disk {
                    centre: base_centre,
                    radius: b.radius_m,
                },
                material: wall_mat("base.material", &b.material)?,
                temperature_k: b.temperature_k,
            });
        }
        let mut cyl_region = None;
        if let Some(c) = &s.cylinder {
            let r = match (c.radius_m, base_radius) {
                (Some(r), _) => r,
                (None, Some(r)) => r,
                (None, None) => {
                    return bad(
                        "cylinder.radius_m",
                        "needed when there is no base to take it from".into(),
                    )
                }
            };
            check_pos("cylinder.radius_m", r)?;
            check_pos("cylinder.height_m", c.height_m)?;
            check_nonneg("cylinder.lift_speed_m_s", c.lift_speed_m_s)?;
            cylinder_wall = Some(walls.len());
            cyl_region = Some((base_centre, r, c.height_m));
            walls.push(WallParams {
                kind: WallKind::Cylinder {
                    centre: base_centre,
                    radius: r,
                    z_top: base_centre[2] + c.height_m,
                    lift_speed: c.lift_speed_m_s,
                },
                material: wall_mat("cylinder.material", &c.material)?,
                temperature_k: None,
            });
        }
        for (i, p) in s.planes.iter().enumerate() {
            let n = glam::DVec3::from(p.normal);
            if !n.is_finite() || n.length() <= 1e-12 {
                return bad(
                    &format!("planes.{i}.normal"),
                    "must be a non-zero vector".into(),
                );
            }
            let n = n.normalize();
            if let Some(t) = p.temperature_k {
                check_pos(&format!("planes.{i}.temperature_k"), t)?;
            }
            walls.push(WallParams {
                kind: WallKind::Plane {
                    point: p.point_m,
                    normal: n.into(),
                },
                material: wall_mat(&format!("planes.{i}.material"), &p.material)?,
                temperature_k: p.temperature_k,
            });
        }

        let mut explicit = Vec::new();
        for (i, p) in s.particles.iter().enumerate() {
            let f = |x: &str| format!("particles.{i}.{x}");
            let material = find(&f("material"), &p.material)?;
            let d = p.diameter_m.unwrap_or(materials[material].diameter_m[0]);
            check_pos(&f("diameter_m"), d)?;
            check_pos(&f("temperature_k"), p.temperature_k)?;
            for (k, v) in [
                ("position_m", p.position_m),
                ("velocity_m_s", p.velocity_m_s),
                ("angular_velocity_rad_s", p.angular_velocity_rad_s),
            ] {
                if v.iter().any(|x| !x.is_finite()) {
                    return bad(&f(k), "must be finite".into());
                }
            }
            explicit.push(ParticleInit {
                position: p.position_m,
                velocity: p.velocity_m_s,
                omega: p.angular_velocity_rad_s,
                radius: 0.5 * d,
                material,
                temperature_k: p.temperature_k,
                fixed: p.fixed,
            });
        }

        let fill = match &s.fill {
            None => None,
            Some(f) => {
                let material = find("fill.material", &f.material)?;
                check_pos("fill.temperature_k", f.temperature_k)?;
                if !(f.loose_packing_fraction > 0.0 && f.loose_packing_fraction <= 0.35) {
                    return bad(
                        "fill.loose_packing_fraction",
                        format!("{} is outside (0, 0.35]", f.loose_packing_fraction),
                    );
                }
                let region = match (&f.box_m, cyl_region) {
                    (Some([lo, hi]), _) => {
                        if (0..3).any(|k| hi[k] <= lo[k] || !(hi[k] - lo[k]).is_finite()) {
                            return bad("fill.box_m", "need max > min on every axis".into());
                        }
                        FillRegion::Box { min: *lo, max: *hi }
                    }
                    (None, Some((c, r, _))) => FillRegion::Cylinder {
                        centre: c,
                        radius: r,
                    },
                    (None, None) => {
                        return bad(
                            "fill",
                            "a fill needs a [cylinder] to fill or a fill.box_m".into(),
                        )
                    }
                };
                let dm = materials[material].diameter_m;
                let d_mean = 0.5 * (dm[0] + dm[1]);
                let vp = std::f64::consts::PI / 6.0 * d_mean.powi(3);
                let count = match (f.count, f.column_height_m) {
                    (Some(_), Some(_)) => {
                        return bad(
                            "fill.count",
                            "give count or column_height_m, not both".into(),
                        )
                    }
                    (Some(n), None) => n,
                    (None, Some(h)) => {
                        check_pos("fill.column_height_m", h)?;
                        let area = match &region {
                            FillRegion::Cylinder { radius, .. } => {
                                std::f64::consts::PI * radius * radius
                            }
                            FillRegion::Box { min, max } => (max[0] - min[0]) * (max[1] - min[1]),
                        };
                        (0.6 * area * h / vp).round() as usize
                    }
                    (None, None) => {
                        return bad("fill.count", "give count or column_height_m".into())
                    }
                };
                if count == 0 || count > 5_000_000 {
                    return bad("fill.count", format!("{count} is outside [1, 5e6]"));
                }
                if let FillRegion::Cylinder { radius, .. } = region {
                    if radius <= dm[1] {
                        return bad(
                            "fill",
                            format!(
                                "the cylinder radius {radius} m is not larger than the particle diameter {} m",
                                dm[1]
                            ),
                        );
                    }
                }
                Some(FillParams {
                    count,
                    material,
                    seed: f.seed.unwrap_or(s.simulation.seed),
                    temperature_k: f.temperature_k,
                    packing: f.packing,
                    loose_packing_fraction: f.loose_packing_fraction,
                    region,
                })
            }
        };
        if explicit.is_empty() && fill.is_none() {
            return bad(
                "particles",
                "the scene has no particles: add [fill] or [[particles]]".into(),
            );
        }

        // Rayleigh time (SPEC 1.5) over the particle materials in use, with the smallest radius.
        let mut rayleigh = f64::INFINITY;
        let mut used: Vec<(usize, f64)> = explicit.iter().map(|p| (p.material, p.radius)).collect();
        if let Some(f) = &fill {
            used.push((f.material, 0.5 * materials[f.material].diameter_m[0]));
        }
        for (m, r) in &used {
            rayleigh = rayleigh.min(rayleigh_time(&materials[*m], *r));
        }
        if let Some(skin) = s.simulation.neighbour_skin_m {
            check_pos("simulation.neighbour_skin_m", skin)?;
        }
        let dt_s = match (s.simulation.dt_s, s.simulation.dt_rayleigh) {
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
                let past = s.simulation.dt_past_rayleigh;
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
        if dt_s >= rayleigh && !s.simulation.dt_past_rayleigh {
            return bad(
                "simulation.dt_s",
                format!(
                    "{dt_s:.3e} s is at or above the Rayleigh time {rayleigh:.3e} s; \
                     allowed: dt < T_R (0.1-0.3 T_R is usual: dt_rayleigh = 0.2; \
                     simulation.dt_past_rayleigh = true lifts the limit for envelope runs)"
                ),
            );
        }
        if s.simulation.gravity_m_s2.iter().any(|g| !g.is_finite()) {
            return bad("simulation.gravity_m_s2", "must be finite".into());
        }

        for (i, st) in s.stages.iter().enumerate() {
            match st {
                Stage::Settle {
                    max_time_s,
                    min_time_s,
                    hold_s,
                    ke_per_particle_j,
                    still_speed_m_s,
                    ..
                } => {
                    check_pos(&format!("stages.{i}.max_time_s"), *max_time_s)?;
                    check_nonneg(&format!("stages.{i}.min_time_s"), *min_time_s)?;
                    check_nonneg(&format!("stages.{i}.hold_s"), *hold_s)?;
                    check_pos(&format!("stages.{i}.still_speed_m_s"), *still_speed_m_s)?;
                    if let Some(k) = ke_per_particle_j {
                        check_pos(&format!("stages.{i}.ke_per_particle_j"), *k)?;
                    }
                }
                Stage::Release => {
                    if cylinder_wall.is_none() {
                        return bad(
                            &format!("stages.{i}.kind"),
                            "`release` needs a [cylinder]".into(),
                        );
                    }
                }
                Stage::Run { duration_s, .. } => {
                    check_pos(&format!("stages.{i}.duration_s"), *duration_s)?
                }
            }
        }
        let stages = if s.stages.is_empty() {
            vec![Stage::Run {
                name: "run".into(),
                duration_s: 0.1,
            }]
        } else {
            s.stages.clone()
        };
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

        if s.measure.azimuths == 0 || s.measure.azimuths > 360 {
            return bad(
                "measure.azimuths",
                format!("{} is outside [1, 360]", s.measure.azimuths),
            );
        }
        check_pos("measure.pixel_mm", s.measure.pixel_mm)?;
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
            walls,
            base_wall,
            cylinder_wall,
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
        if let Some(ids) = &p.output.trace_particles {
            let n = p.explicit.len() + p.fill.as_ref().map_or(0, |f| f.count);
            if let Some(bad_id) = ids.iter().find(|&&i| i as usize >= n) {
                return bad(
                    "output.trace_particles",
                    format!("id {bad_id} is outside [0, {}]", n - 1),
                );
            }
        }
        Ok(p)
    }
}

pub(super) fn check_finite(field: &str, v: f64) -> Result<(), (String, String)> {
    if v.is_finite() {
        Ok(())
    } else {
        Err((field.into(), format!("{v} must be finite")))
    }
}
pub(super) fn check_pos(field: &str, v: f64) -> Result<(), (String, String)> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err((field.into(), format!("{v} must be positive and finite")))
    }
}
pub(super) fn check_nonneg(field: &str, v: f64) -> Result<(), (String, String)> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err((field.into(), format!("{v} must be >= 0 and finite")))
    }
}
