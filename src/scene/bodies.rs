//! The bodies of a scene resolved: materials (in SI units, with their pair constants), the
//! walls (base, cylinder, planes), the explicit particles and the generated fill. Part of
//! [`SimParams::resolve`]; errors are (field path, message).

use super::resolve::{bad, check_finite, check_nonneg, check_pos, check_temperature, Res};
use super::*;

/// A material's diameter when it gives neither `diameter_m` nor `diameter_range_m`, m.
pub const DEFAULT_DIAMETER_M: f64 = 0.004;
/// A loose fill's packing fraction may not pass this (it is placed by rejection).
pub const MAX_LOOSE_PACKING_FRACTION: f64 = 0.35;
/// The packing fraction that turns `fill.column_height_m` into a particle count.
pub const COLUMN_PACKING_FRACTION: f64 = 0.6;
/// The most particles a fill may make.
pub const MAX_FILL_COUNT: usize = 5_000_000;
/// The fastest a particle may start, m/s, and the fastest its surface may spin (|omega| r):
/// far past any heap's speeds (the study's fall from the cylinder is under 1 m/s) and below
/// the speed of sound in grains, past which a contact law for slow impacts means nothing.
pub const MAX_START_SPEED_M_S: f64 = 1e3;
/// The hottest anything may start or be held, K: above the melting point of any solid.
pub const MAX_TEMPERATURE_K: f64 = 1e4;

/// Every material, checked, in the scene's (alphabetical) order.
pub(super) fn materials(s: &Scene) -> Res<Vec<MaterialParams>> {
    if s.materials.is_empty() {
        return bad("materials", "at least one material is needed".into());
    }
    s.materials
        .iter()
        .map(|(name, m)| material(name, m))
        .collect()
}

fn material(name: &str, m: &Material) -> Res<MaterialParams> {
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
        (None, None) => [DEFAULT_DIAMETER_M; 2],
    };
    Ok(MaterialParams {
        name: name.to_string(),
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
    })
}

/// Every ordered pair's contact constants, row-major by material index.
pub(super) fn pairs(materials: &[MaterialParams]) -> Vec<PairParams> {
    let mut pairs = Vec::with_capacity(materials.len() * materials.len());
    for a in materials {
        for b in materials {
            pairs.push(PairParams::new(a, b));
        }
    }
    pairs
}

/// A material's index by name; `field` names the field in the error.
pub(super) fn find(materials: &[MaterialParams], field: &str, name: &str) -> Res<usize> {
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
}

/// Every material is used by a wall, a particle or the fill: one that nothing uses is a
/// misspelt name (`--set materials.partcle.sliding_friction=0.9` would make it, and the run
/// would be the run without the change), refused naming the materials in use.
pub(super) fn check_used(
    materials: &[MaterialParams],
    walls: &[WallParams],
    explicit: &[ParticleInit],
    fill: Option<&FillParams>,
) -> Res<()> {
    let mut used = vec![false; materials.len()];
    let picks = walls.iter().map(|w| w.material);
    let picks = picks.chain(explicit.iter().map(|p| p.material));
    for m in picks.chain(fill.map(|f| f.material)) {
        used[m] = true;
    }
    let names = |want: bool| -> Vec<&str> {
        (0..materials.len())
            .filter(|&i| used[i] == want)
            .map(|i| materials[i].name.as_str())
            .collect()
    };
    match names(false).first() {
        None => Ok(()),
        Some(unused) => Err((
            format!("materials.{unused}"),
            format!(
                "no wall, particle or fill uses the material `{unused}` (in use: {}): a \
                 misspelt name? Name it where it is meant, or remove it",
                names(true).join(", ")
            ),
        )),
    }
}

/// A wall's material: the one named, else `wall`, else `particle`, else the first.
fn wall_material(materials: &[MaterialParams], field: &str, m: &Option<String>) -> Res<usize> {
    match m {
        Some(n) => find(materials, field, n),
        None => find(materials, field, "wall")
            .or_else(|_| find(materials, field, "particle"))
            .or(Ok(0)),
    }
}

/// The walls and which of them are the base and the cylinder.
pub(super) struct Walls {
    pub list: Vec<WallParams>,
    pub base: Option<usize>,
    pub cylinder: Option<usize>,
    /// The cylinder's (base centre, radius, height), the fill's default region.
    pub cylinder_region: Option<([f64; 3], f64, f64)>,
}

/// The base disk, the cylinder (its radius defaults to the base's), then the planes.
pub(super) fn walls(s: &Scene, materials: &[MaterialParams]) -> Res<Walls> {
    let mut w = Walls {
        list: Vec::new(),
        base: None,
        cylinder: None,
        cylinder_region: None,
    };
    let mut base_centre = [0.0; 3];
    let mut base_radius = None;
    if let Some(b) = &s.base {
        check_pos("base.radius_m", b.radius_m)?;
        check_finite("base.z_m", b.z_m)?;
        if let Some(t) = b.temperature_k {
            check_temperature("base.temperature_k", t)?;
        }
        base_centre = [0.0, 0.0, b.z_m];
        base_radius = Some(b.radius_m);
        w.base = Some(w.list.len());
        w.list.push(WallParams {
            kind: WallKind::Disk {
                centre: base_centre,
                radius: b.radius_m,
            },
            material: wall_material(materials, "base.material", &b.material)?,
            temperature_k: b.temperature_k,
            spin: None,
        });
    }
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
        w.cylinder = Some(w.list.len());
        w.cylinder_region = Some((base_centre, r, c.height_m));
        w.list.push(WallParams {
            kind: WallKind::Cylinder {
                centre: base_centre,
                radius: r,
                z_top: base_centre[2] + c.height_m,
                lift_speed: c.lift_speed_m_s,
            },
            material: wall_material(materials, "cylinder.material", &c.material)?,
            temperature_k: None,
            spin: None,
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
            check_temperature(&format!("planes.{i}.temperature_k"), t)?;
        }
        w.list.push(WallParams {
            kind: WallKind::Plane {
                point: p.point_m,
                normal: n.into(),
            },
            material: wall_material(materials, &format!("planes.{i}.material"), &p.material)?,
            temperature_k: p.temperature_k,
            spin: None,
        });
    }
    Ok(w)
}

/// The `[drum]`'s walls appended to `list` and the drum resolved (None without one). A
/// drum is a scene of its own: no base or cylinder beside it.
pub(super) fn drum(
    s: &Scene,
    materials: &[MaterialParams],
    explicit: &[ParticleInit],
    list: &mut Vec<WallParams>,
) -> Res<Option<DrumParams>> {
    let Some(d) = &s.drum else {
        return Ok(None);
    };
    if s.base.is_some() || s.cylinder.is_some() {
        return bad(
            "drum",
            "a drum scene has no [base] or [cylinder] (the drum holds its bed); remove them \
             or the [drum]"
                .into(),
        );
    }
    let material = wall_material(materials, "drum.material", &d.material)?;
    let fill_d = s.fill.as_ref().and_then(|f| {
        find(materials, "fill.material", &f.material)
            .ok()
            .map(|m| materials[m].diameter_m[1])
    });
    let d_max = explicit
        .iter()
        .map(|p| 2.0 * p.radius)
        .chain(fill_d)
        .fold(0.0, f64::max);
    let g = glam::DVec3::from(s.simulation.gravity_m_s2).length();
    super::drum::walls(d, material, d_max, g, list).map(Some)
}

/// The `[[particles]]`, each checked.
pub(super) fn particles(s: &Scene, materials: &[MaterialParams]) -> Res<Vec<ParticleInit>> {
    let mut explicit = Vec::new();
    for (i, p) in s.particles.iter().enumerate() {
        let f = |x: &str| format!("particles.{i}.{x}");
        let material = find(materials, &f("material"), &p.material)?;
        let d = p.diameter_m.unwrap_or(materials[material].diameter_m[0]);
        check_pos(&f("diameter_m"), d)?;
        check_temperature(&f("temperature_k"), p.temperature_k)?;
        for (k, v) in [
            ("position_m", p.position_m),
            ("velocity_m_s", p.velocity_m_s),
            ("angular_velocity_rad_s", p.angular_velocity_rad_s),
        ] {
            if v.iter().any(|x| !x.is_finite()) {
                return bad(&f(k), "must be finite".into());
            }
        }
        let speed = glam::DVec3::from(p.velocity_m_s).length();
        if speed > MAX_START_SPEED_M_S {
            return bad(
                &f("velocity_m_s"),
                format!(
                    "{:?} m/s: a speed above {MAX_START_SPEED_M_S} m/s",
                    p.velocity_m_s
                ),
            );
        }
        let spin = glam::DVec3::from(p.angular_velocity_rad_s).length() * 0.5 * d;
        if spin > MAX_START_SPEED_M_S {
            return bad(
                &f("angular_velocity_rad_s"),
                format!(
                    "{:?} rad/s: a surface speed |omega| d/2 above {MAX_START_SPEED_M_S} m/s (at most {:.3e} rad/s at this diameter)",
                    p.angular_velocity_rad_s,
                    MAX_START_SPEED_M_S / (0.5 * d)
                ),
            );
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
    Ok(explicit)
}

/// The `[fill]`: its material, region (a box, or the cylinder) and count (given, or from a
/// column height at [`COLUMN_PACKING_FRACTION`]).
pub(super) fn fill(
    f: &Fill,
    seed: u64,
    materials: &[MaterialParams],
    cylinder_region: Option<([f64; 3], f64, f64)>,
    drum: Option<(&Drum, &DrumParams)>,
) -> Res<FillParams> {
    let material = find(materials, "fill.material", &f.material)?;
    check_temperature("fill.temperature_k", f.temperature_k)?;
    if !(f.loose_packing_fraction > 0.0 && f.loose_packing_fraction <= MAX_LOOSE_PACKING_FRACTION) {
        return bad(
            "fill.loose_packing_fraction",
            format!(
                "{} is outside (0, {MAX_LOOSE_PACKING_FRACTION}]",
                f.loose_packing_fraction
            ),
        );
    }
    let region = match (&f.box_m, cylinder_region, drum) {
        (None, _, Some((_, d))) => {
            if f.packing == Packing::Lattice {
                return bad(
                    "fill.packing",
                    "a lattice does not fit a drum's round inside: use `loose`".into(),
                );
            }
            FillRegion::Drum {
                centre: d.centre,
                radius: d.radius_m,
                half_length: 0.5 * d.length_m,
            }
        }
        (Some([lo, hi]), _, _) => {
            if (0..3).any(|k| hi[k] <= lo[k] || !(hi[k] - lo[k]).is_finite()) {
                return bad("fill.box_m", "need max > min on every axis".into());
            }
            FillRegion::Box { min: *lo, max: *hi }
        }
        (None, Some((c, r, _)), None) => FillRegion::Cylinder {
            centre: c,
            radius: r,
        },
        (None, None, None) => {
            return bad(
                "fill",
                "a fill needs a [cylinder] or a [drum] to fill, or a fill.box_m".into(),
            )
        }
    };
    let dm = materials[material].diameter_m;
    let count = fill_count(f, &region, dm, drum.map(|d| d.0))?;
    if let (FillRegion::Drum { .. }, Some((_, d))) = (&region, drum) {
        let (phi, vp) = (f.loose_packing_fraction, mean_volume(dm));
        super::drum::check_fill_fits(d, count, vp, phi, dm[1])?;
    }
    if let (FillRegion::Cylinder { radius, .. }, Some((_, _, height))) = (&region, cylinder_region)
    {
        check_fill_fits(f, count, *radius, height, dm)?;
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
    Ok(FillParams {
        count,
        material,
        seed: f.seed.unwrap_or(seed),
        temperature_k: f.temperature_k,
        packing: f.packing,
        loose_packing_fraction: f.loose_packing_fraction,
        region,
    })
}

/// The mean volume of spheres of diameters uniform in `[lo, hi]` (m), m^3.
fn mean_volume([lo, hi]: [f64; 2]) -> f64 {
    // The mean of d^3 for diameters uniform in [lo, hi].
    let d3 = if hi > lo {
        (hi.powi(4) - lo.powi(4)) / (4.0 * (hi - lo))
    } else {
        lo.powi(3)
    };
    std::f64::consts::PI / 6.0 * d3
}

/// `fill.count`, or the count of a column `fill.column_height_m` high over the region.
fn fill_count(f: &Fill, region: &FillRegion, dm: [f64; 2], drum: Option<&Drum>) -> Res<usize> {
    let d_mean = 0.5 * (dm[0] + dm[1]);
    let vp = std::f64::consts::PI / 6.0 * d_mean.powi(3);
    let from_drum = match drum {
        Some(d) => super::drum::fill_count(d, mean_volume(dm))?,
        None => None,
    };
    let count = match (f.count, f.column_height_m) {
        (None, None) if from_drum.is_some() => from_drum.unwrap_or_default(),
        (Some(_), _) if from_drum.is_some() => {
            return bad(
                "fill.count",
                "give fill.count or drum.fill_fraction, not both".into(),
            )
        }
        (Some(_), Some(_)) => {
            return bad(
                "fill.count",
                "give count or column_height_m, not both".into(),
            )
        }
        (Some(n), None) => n,
        (None, Some(h)) => {
            check_pos("fill.column_height_m", h)?;
            let area = match region {
                FillRegion::Cylinder { radius, .. } => std::f64::consts::PI * radius * radius,
                FillRegion::Box { min, max } => (max[0] - min[0]) * (max[1] - min[1]),
                FillRegion::Drum { .. } => {
                    return bad(
                        "fill.column_height_m",
                        "a drum's fill is given by drum.fill_fraction or fill.count".into(),
                    )
                }
            };
            (COLUMN_PACKING_FRACTION * area * h / vp).round() as usize
        }
        (None, None) if matches!(region, FillRegion::Drum { .. }) => {
            return bad("fill.count", "give fill.count or drum.fill_fraction".into())
        }
        (None, None) => return bad("fill.count", "give count or column_height_m".into()),
    };
    if count == 0 || count > MAX_FILL_COUNT {
        return bad("fill.count", format!("{count} is outside [1, 5e6]"));
    }
    Ok(count)
}

/// The fill, as the generator stacks it (at `loose_packing_fraction`, or the simple-cubic
/// lattice's pi/6, over the cross-section its centres may take), stands no higher than the
/// cylinder: above it the fill would spill over the top.
fn check_fill_fits(f: &Fill, count: usize, radius: f64, height: f64, dm: [f64; 2]) -> Res<()> {
    let hi = dm[1];
    let vp = mean_volume(dm);
    let phi = match f.packing {
        Packing::Loose => f.loose_packing_fraction,
        Packing::Lattice => std::f64::consts::PI / 6.0,
    };
    let area = std::f64::consts::PI * (radius - 0.5 * hi).powi(2);
    let column = count as f64 * vp / (phi * area) + hi;
    if column > height {
        let fits = ((height - hi) * phi * area / vp).floor().max(0.0);
        return bad(
            "fill.count",
            format!(
                "{count} particles stand about {column:.3} m high as the fill places them \
                 (packing fraction {phi:.2}), above the cylinder's height_m = {height} m: the \
                 rest would spill over its top; allowed: about {fits} particles, a taller \
                 cylinder or a denser fill.loose_packing_fraction"
            ),
        );
    }
    Ok(())
}
