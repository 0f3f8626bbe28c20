//! A validated scene in SI units ([`SimParams`]) and `SimParams::resolve`, which makes it
//! from the file's tables: every range checked, every default and derived constant filled in.

use super::*;

// Resolved parameters

/// A wall resolved to SI units.
#[derive(Clone, Debug, Serialize)]
pub enum WallKind {
    /// Top surface of a thin disk at height z, centre (x, y).
    Disk {
        centre: [f64; 3],
        radius: f64,
    },
    /// Thin vertical cylindrical shell from z_bottom to z_top around (x, y) of the centre.
    Cylinder {
        centre: [f64; 3],
        radius: f64,
        z_top: f64,
        lift_speed: f64,
    },
    Plane {
        point: [f64; 3],
        normal: [f64; 3],
    },
}

#[derive(Clone, Debug, Serialize)]
pub struct WallParams {
    pub kind: WallKind,
    pub material: usize,
    pub temperature_k: Option<f64>,
}

/// One particle's initial state.
#[derive(Clone, Debug, Serialize)]
pub struct ParticleInit {
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub omega: [f64; 3],
    pub radius: f64,
    pub material: usize,
    pub temperature_k: f64,
    pub fixed: bool,
}

/// A validated scene in SI units.
#[derive(Clone, Debug, Serialize)]
pub struct SimParams {
    pub name: String,
    pub gravity: [f64; 3],
    pub dt_s: f64,
    pub rayleigh_time_s: f64,
    pub seed: u64,
    /// `simulation.neighbour_skin_m` (None: the default, see [`SimParams::skin_m`]).
    pub neighbour_skin_m: Option<f64>,
    pub rolling: bool,
    /// Heat conducted now (the scene's switch, turned off in stages outside `heat_stages`).
    pub heat: bool,
    pub clamp_normal: bool,
    pub heat_area: HeatArea,
    /// Thermal time scaling (`physics.heat_time_scale`).
    pub heat_time_scale: f64,
    /// The stages that conduct heat (None: every stage).
    pub heat_stages: Option<Vec<String>>,
    pub materials: Vec<MaterialParams>,
    /// pairs[a * n + b]
    pub pairs: Vec<PairParams>,
    /// Walls; the base (if any) is walls[base_wall], the cylinder walls[cylinder_wall].
    pub walls: Vec<WallParams>,
    pub base_wall: Option<usize>,
    pub cylinder_wall: Option<usize>,
    pub explicit: Vec<ParticleInit>,
    pub fill: Option<FillParams>,
    pub stages: Vec<Stage>,
    /// Remove particles below this height, m (None: never).
    pub removal_z_m: Option<f64>,
    pub measure: Measure,
    pub output: Output,
    pub render: Render,
}

#[derive(Clone, Debug, Serialize)]
pub struct FillParams {
    pub count: usize,
    pub material: usize,
    pub seed: u64,
    pub temperature_k: f64,
    pub packing: Packing,
    pub loose_packing_fraction: f64,
    /// Region: a cylinder (centre of its bottom, radius) or a box.
    pub region: FillRegion,
}

#[derive(Clone, Debug, Serialize)]
pub enum FillRegion {
    Cylinder { centre: [f64; 3], radius: f64 },
    Box { min: [f64; 3], max: [f64; 3] },
}

/// The largest time step, as a fraction of the Rayleigh time, at which the study's heap was
/// measured within the seed noise of the study's own step (docs/tradeoff/, `repose
/// tradeoff`; the bias found beyond it is in [`SimParams::dt_note`]). The validator allows
/// up to T_R; beyond this a run says so.
pub const DT_RAYLEIGH_CHARTED: f64 = 0.7;

impl SimParams {
    /// The base disk's top centre and radius, m (None without a base).
    pub fn base_disk(&self) -> Option<([f64; 3], f64)> {
        match self.walls.get(self.base_wall?)?.kind {
            WallKind::Disk { centre, radius } => Some((centre, radius)),
            _ => None,
        }
    }

    /// The neighbour skin for particles of largest diameter `max_d`, m.
    pub fn skin_m(&self, max_d: f64) -> f64 {
        self.neighbour_skin_m
            .unwrap_or(DEFAULT_SKIN_DIAMETERS * max_d)
    }

    /// dt / T_R.
    pub fn dt_over_rayleigh(&self) -> f64 {
        self.dt_s / self.rayleigh_time_s
    }

    /// A note when the time step is past what the tradeoff chart supports.
    pub fn dt_note(&self) -> Option<String> {
        let f = self.dt_over_rayleigh();
        (f > DT_RAYLEIGH_CHARTED).then(|| {
            format!(
                "note: dt = {f:.3} T_R is above {DT_RAYLEIGH_CHARTED} T_R, beyond which docs/tradeoff/ \
                 found the study's heap biased (at 0.9 T_R, -1.75 +- 0.60 deg); check with \
                 `repose tradeoff` or use --set simulation.dt_rayleigh={DT_RAYLEIGH_CHARTED}"
            )
        })
    }

    pub fn pair(&self, a: usize, b: usize) -> &PairParams {
        &self.pairs[a * self.materials.len() + b]
    }

    /// Largest particle diameter any source can create, m.
    pub fn max_diameter(&self) -> f64 {
        let mut d: f64 = 0.0;
        for p in &self.explicit {
            d = d.max(2.0 * p.radius);
        }
        if let Some(f) = &self.fill {
            d = d.max(self.materials[f.material].diameter_m[1]);
        }
        d
    }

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
