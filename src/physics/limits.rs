//! The stability envelope's predictions: where each method fails, from theory. `repose
//! check` prints a scene's margins against them ([`Margins`]); tests/envelope.rs measures
//! each failure on a small scene and sets it against these.
//!
//! Every limit is a formula with its unit; the numbers a scene is judged by (its fastest
//! impact, its contacts) are estimates stated where they are made.

use super::contact::hertz_impact;
use super::rolling::epsd_stiffness_at;
use super::MAX_STEP_RADII;
use crate::scene::{FillRegion, PairParams, SimParams, WallKind};

/// Velocity Verlet on an undamped linear spring of stiffness `k` (N/m) holding `mass` (kg)
/// is stable while omega dt < 2: the largest stable step, s.
pub fn verlet_limit_s(k: f64, mass: f64) -> f64 {
    2.0 * (mass / k).sqrt()
}

/// `1 / m` plus the spin's share for a tangential force at a sphere's surface: R^2 / I =
/// 5 / (2 m) for a solid sphere, so a tangential mode moves 3.5 times the mass's inverse.
pub const TANGENTIAL_MOBILITY: f64 = 3.5;

/// A solid sphere's spin inertia over m R^2.
pub const SPHERE_INERTIA: f64 = 0.4;

/// The Verlet limits of one Hertz-Mindlin contact at an overlap, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLimits {
    /// The overlap they hold at, m.
    pub overlap_m: f64,
    /// The normal mode: tangent stiffness dF_n/d delta = 2 E* sqrt(R* delta) on m*.
    pub normal_s: f64,
    /// The tangential spring 8 G* sqrt(R* delta) of a sticking contact, on m* / 3.5
    /// ([`TANGENTIAL_MOBILITY`]).
    pub tangential_s: f64,
    /// The EPSD rolling spring 2.25 k_n mu_r^2 R*^2 (k_n = 4/3 E* a, the law's secant
    /// stiffness) on the spin inertia it turns, where rolling resistance is on
    /// ([`ContactLimits::with_rolling`]): stiffer than the tangential mode from mu_r of about
    /// 2 for a pair of equal spheres (the rolling mode is 0.97 mu_r times the normal mode's
    /// frequency, the tangential 1.73 times).
    pub rolling_s: Option<f64>,
}

impl ContactLimits {
    /// At `delta` (m) on a contact of `pp` with effective radius `r_star` and mass `m_star`.
    pub fn at(pp: &PairParams, r_star: f64, m_star: f64, delta: f64) -> Self {
        let a = (r_star * delta).sqrt();
        ContactLimits {
            overlap_m: delta,
            normal_s: verlet_limit_s(2.0 * pp.e_star * a, m_star),
            tangential_s: verlet_limit_s(8.0 * pp.g_star * a, m_star / TANGENTIAL_MOBILITY),
            rolling_s: None,
        }
    }

    /// With the rolling spring's limit, on a contact of effective radius `r_star` whose
    /// rolling turns the spin inertia `spin_inertia` (kg m^2: a frictionless or sliding
    /// contact turns the spheres alone, I / 2 for two equal spheres, I on a wall; a sticking
    /// one also moves them, which only slows the mode). None where mu_r is 0.
    pub fn with_rolling(mut self, pp: &PairParams, r_star: f64, spin_inertia: f64) -> Self {
        let k_r = epsd_stiffness_at(pp.e_star, pp.mu_r, r_star, self.overlap_m);
        self.rolling_s = (pp.mu_r > 0.0).then(|| verlet_limit_s(k_r, spin_inertia));
        self
    }

    /// At the peak overlap of an impact at `v` m/s (the stiffest the contact gets).
    pub fn of_impact(pp: &PairParams, r_star: f64, m_star: f64, v: f64) -> Self {
        let (delta, _, _) = hertz_impact(m_star, r_star, pp.e_star, v);
        Self::at(pp, r_star, m_star, delta)
    }

    /// The mode whose limit is the smallest, by name.
    pub fn binding_mode(&self) -> &'static str {
        let step = self.step_s();
        if self.rolling_s == Some(step) {
            "rolling"
        } else if self.tangential_s == step {
            "tangential"
        } else {
            "normal"
        }
    }

    /// The smallest of the modes.
    pub fn step_s(&self) -> f64 {
        self.normal_s
            .min(self.tangential_s)
            .min(self.rolling_s.unwrap_or(f64::INFINITY))
    }
}

/// The static Hertz overlap under a normal load `f` (N): (3 f / (4 E* sqrt R*))^(2/3), m.
pub fn static_overlap_m(pp: &PairParams, r_star: f64, f: f64) -> f64 {
    (3.0 * f / (4.0 * pp.e_star * r_star.sqrt())).powf(2.0 / 3.0)
}

/// An overlap beyond this share of a radius fails a run's accuracy (the tradeoff's verdict
/// and the check's margin; Hertz theory assumes small overlaps).
pub const OVERLAP_LIMIT: f64 = 0.05;

/// The step over the rolling spring's Verlet limit past which the angle is biased though the
/// spring is stable: on the study's heap at mu_r = 10 (`repose tradeoff --knobs dt` against
/// the study's 1e-6 s, 0.18 of the limit, 3 seeds) 0.33 of it gave +0.61 +- 0.27 deg and 0.65
/// of it -2.34 +- 0.49 deg (docs/speed-accuracy.md); the study's sweeps keep 0.18.
pub const ROLLING_ACCURATE: f64 = 0.25;

/// Explicit Euler on the temperatures, T_i += dt s sum_j h_ij (T_j - T_i) / (m_i c_i),
/// makes each new temperature a weighted mean of the old ones (so none leaves their range,
/// the discrete maximum principle) exactly while dt s sum_j h_ij / (m_i c_i) <= 1; beyond,
/// a temperature overshoots its neighbours', and past 2 the overshoot grows.
pub const HEAT_EXPLICIT_LIMIT: f64 = 1.0;

/// A particle's explicit heat number dt s sum_h / (m c_p) (limit [`HEAT_EXPLICIT_LIMIT`]).
pub fn heat_number(dt_s: f64, scale: f64, sum_h_w_k: f64, mass: f64, cp: f64) -> f64 {
    dt_s * scale * sum_h_w_k / (mass * cp)
}

/// Contacts a sphere is assumed to hold for the heat bound before a run: 12 of its own
/// size (the kissing number) and one wall.
pub const HEAT_BOUND_CONTACTS: f64 = 12.0;

/// Half the spacing of f32 values at `x_m` (m): a plain f32 position there loses any move
/// shorter than this in a step (rounds back to where it was). The GPU keeps positions in
/// 32-bit fixed point with the sub-unit remainder carried instead (`gpu::layout::FixedPoint`),
/// so no move is lost, whatever its size.
pub fn f32_half_ulp_m(x_m: f64) -> f64 {
    let x = (x_m.abs() as f32).max(f32::MIN_POSITIVE);
    0.5 * (f32::from_bits(x.to_bits() + 1) - x) as f64
}

/// The most a pixel of `pixel_m` can move the equal-area angle (deg) of a heap of
/// `angle_deg` on a base of `base_diameter_m`: each column's height is read to within half a
/// pixel (an area D p / 2 over the base) and each end of the footprint takes or leaves half
/// a column at most (a height up to the heap's, (D / 2) tan(angle)), so the area
/// A moves by at most p D (1 + tan(angle)) / 2, and the angle atan(4 A / D^2) by 4 dA / D^2
/// cos^2(angle). A worst case: the columns' errors are as likely up as down.
pub fn pixel_angle_bound_deg(pixel_m: f64, base_diameter_m: f64, angle_deg: f64) -> f64 {
    let th = angle_deg.to_radians();
    let da = 0.5 * pixel_m * base_diameter_m * (1.0 + th.tan());
    (4.0 * da / (base_diameter_m * base_diameter_m) * th.cos().powi(2)).to_degrees()
}

/// A scene's margins against every limit of the envelope, before it runs.
#[derive(Clone, Debug)]
pub struct Margins {
    /// The fastest impact expected, m/s: twice the largest given particle speed (two may
    /// meet head-on; once where only one is given) or a free fall from the highest start to
    /// the lowest wall (the fill region's top for a fill), whichever is larger; 1 mm/s at
    /// the least.
    pub impact_speed_m_s: f64,
    /// Of the smallest sphere meeting its own kind at that speed.
    pub contact: ContactLimits,
    /// dt over the contact's Verlet step ([`ContactLimits::step_s`]).
    pub verlet: f64,
    /// The smallest radius, m.
    pub min_radius_m: f64,
    /// The step at which the impact speed moves the allowed [`MAX_STEP_RADII`] of the
    /// smallest radius, s.
    pub move_limit_s: f64,
    /// The impact speed's move in one step over the allowed move ([`MAX_STEP_RADII`]).
    pub move_per_step: f64,
    /// The impact's peak overlap over the overlap limit ([`OVERLAP_LIMIT`] of the radius).
    pub overlap: f64,
    /// With heat on: the bound's heat number over [`HEAT_EXPLICIT_LIMIT`] (12 same-size
    /// contacts and a wall, each at the overlap limit), and the largest stable scale.
    pub heat: Option<(f64, f64)>,
    /// The measurement's pixel over the smallest diameter.
    pub pixel_over_diameter: f64,
}

impl Margins {
    pub fn of(p: &SimParams) -> Option<Self> {
        let (material, radius) = smallest(p)?;
        let g = glam::DVec3::from(p.gravity).length();
        let fall = highest_start(p) - lowest_wall(p).unwrap_or(f64::NEG_INFINITY);
        let given = p
            .explicit
            .iter()
            .map(|q| glam::DVec3::from(q.velocity).length())
            .fold(0.0, f64::max);
        let falling = if fall.is_finite() && fall > 0.0 {
            (2.0 * g * fall).sqrt()
        } else {
            0.0
        };
        // Two given particles may close head-on at the sum of their speeds.
        let closing = if p.explicit.len() >= 2 {
            2.0 * given
        } else {
            given
        };
        let v = closing.max(falling).max(1e-3);
        let m = &p.materials[material];
        let mass = m.density_kg_m3 * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        let pp = p.pair(material, material);
        let mut contact = ContactLimits::of_impact(pp, 0.5 * radius, 0.5 * mass, v);
        if p.rolling {
            // Two equal spheres' relative spin: I / 2.
            contact = contact.with_rolling(
                pp,
                0.5 * radius,
                0.5 * SPHERE_INERTIA * mass * radius * radius,
            );
        }
        let heat = p.heat.then(|| {
            let delta = OVERLAP_LIMIT * radius;
            let same = super::heat::conductance(pp, p.heat_area, 0.5 * radius, delta, 0.0);
            let wall = p
                .walls
                .iter()
                .map(|w| {
                    let wp = p.pair(material, w.material);
                    super::heat::conductance(wp, p.heat_area, radius, delta, 0.0)
                })
                .fold(0.0, f64::max);
            let sum_h = HEAT_BOUND_CONTACTS * same + wall;
            let n = heat_number(
                p.dt_s,
                p.heat_time_scale,
                sum_h,
                mass,
                m.heat_capacity_j_kg_k,
            ) / HEAT_EXPLICIT_LIMIT;
            (n, p.heat_time_scale / n)
        });
        Some(Margins {
            impact_speed_m_s: v,
            contact,
            verlet: p.dt_s / contact.step_s(),
            min_radius_m: radius,
            move_limit_s: MAX_STEP_RADII * radius / v,
            move_per_step: v * p.dt_s / (MAX_STEP_RADII * radius),
            overlap: contact.overlap_m / (OVERLAP_LIMIT * radius),
            heat,
            pixel_over_diameter: p.measure.pixel_m() / (2.0 * radius),
        })
    }

    /// The largest step the scene's fastest impact allows: the smaller of its Verlet limit
    /// ([`ContactLimits::step_s`]) and the move limit, s.
    pub fn step_limit_s(&self) -> f64 {
        self.contact.step_s().min(self.move_limit_s)
    }

    /// Why the scene must not run: its heat bound past the explicit limit, with the largest
    /// stable scale. `repose run` and `repose check` refuse such a scene before a step.
    pub fn refusal(&self) -> Option<String> {
        let (n, largest) = self.heat?;
        (n > 1.0).then(|| {
            format!(
                "physics.heat_time_scale: the explicit heat update would be past its stability \
                 limit ({n:.3} of it for {HEAT_BOUND_CONTACTS} contacts and a wall at the \
                 overlap limit, {}% of the radius); allowed: heat_time_scale <= {largest:.3e}",
                100.0 * OVERLAP_LIMIT
            )
        })
    }

    /// The step over the rolling spring's own Verlet limit, where rolling resistance is on.
    pub fn rolling_fraction(&self) -> Option<f64> {
        let c = &self.contact;
        c.rolling_s.map(|r| self.verlet * c.step_s() / r)
    }

    /// What is wrong with the step, if anything: past the contact's Verlet limit (the
    /// stiffest mode's spring unstable), else past [`ROLLING_ACCURATE`] of the rolling
    /// spring's limit (stable, but biased). `warning` and `repose sweep`'s count read it.
    pub fn concern(&self) -> Option<StepConcern> {
        if self.verlet > 1.0 {
            return Some(StepConcern::PastLimit {
                fraction: self.verlet,
                mode: self.contact.binding_mode(),
                limit_s: self.contact.step_s(),
            });
        }
        let f = self.rolling_fraction().filter(|&f| f > ROLLING_ACCURATE)?;
        Some(StepConcern::RollingBiased {
            fraction: f,
            limit_s: self.contact.rolling_s?,
        })
    }

    /// A warning where the step is past the contact's Verlet limit: the stiffest mode's
    /// spring is then unstable, and past it the heap comes out wrong before a run blows up
    /// (the rolling mode on the study's heap at 0.5 T_R and mu_r = 5-10: 8-26 deg low, with
    /// an energy gain in 3 of 30 runs; docs/speed-accuracy.md); inside it, where the step is
    /// past [`ROLLING_ACCURATE`] of the rolling spring's limit (stable, but biased).
    pub fn warning(&self) -> Option<String> {
        // The step to use, rounded down to its 3 digits.
        let use_s = |s: f64| 0.995 * s;
        Some(match self.concern()? {
            StepConcern::PastLimit {
                fraction,
                mode,
                limit_s,
            } => format!(
                "warning: dt is {fraction:.2} of the Verlet limit of the contact's {mode} mode \
                 ({limit_s:.3e} s at the fastest impact's peak overlap): its spring is unstable \
                 past it and the angle comes out wrong, often with nothing else to say so; use \
                 --set simulation.dt_s={:.2e} or less",
                use_s(limit_s)
            ),
            StepConcern::RollingBiased { fraction, limit_s } => format!(
                "warning: dt is {fraction:.2} of the Verlet limit of the contact's rolling mode \
                 ({limit_s:.3e} s at the fastest impact's peak overlap): stable, but the angle \
                 comes out biased past about {ROLLING_ACCURATE} of it (on the study's heap at \
                 mu_r = 10: 0.65 of it 2.3 deg low, 0.33 of it 0.6 deg high; \
                 docs/speed-accuracy.md); use --set simulation.dt_s={:.2e} or less",
                use_s(ROLLING_ACCURATE * limit_s)
            ),
        })
    }

    /// The margins as `repose check` prints them, a line each.
    pub fn lines(&self) -> Vec<String> {
        let c = &self.contact;
        let rolling = c
            .rolling_s
            .map_or(String::new(), |r| format!(", rolling {r:.3e} s"));
        let mut out = vec![
            format!(
                "time step: {:.3} of the Verlet limit at {:.3} m/s ({:.3e} s: normal {:.3e} s, \
                 tangential {:.3e} s{rolling} at the impact's peak overlap {:.3e} m)",
                self.verlet,
                self.impact_speed_m_s,
                c.step_s(),
                c.normal_s,
                c.tangential_s,
                c.overlap_m
            ),
            format!(
                "move per step: {:.3} of the allowed {MAX_STEP_RADII} radius at {:.3} m/s",
                self.move_per_step, self.impact_speed_m_s
            ),
            format!(
                "overlap: the impact's peak is {:.3} of the {}% limit ({:.2}% of the smallest radius)",
                self.overlap,
                100.0 * OVERLAP_LIMIT,
                100.0 * c.overlap_m / self.min_radius_m
            ),
        ];
        if let Some((n, largest)) = self.heat {
            out.push(format!(
                "heat: the explicit update uses {n:.3e} of its limit (bound: {HEAT_BOUND_CONTACTS} \
                 contacts and a wall at the overlap limit); the largest stable heat_time_scale \
                 is about {largest:.3e}"
            ));
        }
        out.push(format!(
            "pixel: {:.3} of the smallest diameter",
            self.pixel_over_diameter
        ));
        out
    }
}

/// What [`Margins::concern`] finds wrong with a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepConcern {
    /// Past the contact's Verlet limit: `fraction` of it, the binding mode's limit `limit_s`.
    PastLimit {
        fraction: f64,
        mode: &'static str,
        limit_s: f64,
    },
    /// Inside it, but `fraction` of the rolling spring's limit `limit_s`, past
    /// [`ROLLING_ACCURATE`].
    RollingBiased { fraction: f64, limit_s: f64 },
}

/// The smallest sphere in the scene: (material, radius m).
fn smallest(p: &SimParams) -> Option<(usize, f64)> {
    let fill = p
        .fill
        .as_ref()
        .map(|f| (f.material, 0.5 * p.materials[f.material].diameter_m[0]));
    p.explicit
        .iter()
        .map(|q| (q.material, q.radius))
        .chain(fill)
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The highest centre a particle starts at, m: the explicit ones', and the fill region's top
/// (a cylinder's from the packing: its count at the loose packing fraction).
fn highest_start(p: &SimParams) -> f64 {
    let mut top = p
        .explicit
        .iter()
        .map(|q| q.position[2])
        .fold(f64::NEG_INFINITY, f64::max);
    if let Some(f) = &p.fill {
        let d = p.materials[f.material].diameter_m;
        let r = 0.25 * (d[0] + d[1]);
        let volume = f.count as f64 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let z = match &f.region {
            FillRegion::Box { max, .. } => max[2],
            FillRegion::Cylinder { centre, radius } => {
                centre[2]
                    + volume / (f.loose_packing_fraction * std::f64::consts::PI * radius * radius)
            }
            FillRegion::Drum { centre, radius, .. } => centre[2] + radius,
        };
        top = top.max(z);
    }
    top
}

/// The lowest horizontal wall, m (a disk's top, a level plane's height or a drum's bottom).
fn lowest_wall(p: &SimParams) -> Option<f64> {
    p.walls
        .iter()
        .filter_map(|w| match &w.kind {
            WallKind::Disk { centre, .. } => Some(centre[2]),
            WallKind::Drum { centre, radius, .. } => Some(centre[2] - radius),
            WallKind::Plane { point, normal } if normal[0] == 0.0 && normal[1] == 0.0 => {
                Some(point[2])
            }
            _ => None,
        })
        .reduce(f64::min)
}

/// Why the scene's explicit particles cannot start where they are: the first pair, or
/// particle and wall, that overlap by more than [`OVERLAP_LIMIT`] of the smaller radius (a
/// placement error, not a contact: the verify scenes start spheres at their static overlap,
/// under 0.3% of the radius). `repose run` and `repose check` refuse such a scene before a
/// step. The fill is placed without overlaps and is not checked here.
pub fn start_overlap(p: &SimParams) -> Option<String> {
    use glam::DVec3;
    let e = &p.explicit;
    let pct = |delta: f64, r: f64| 100.0 * delta / r;
    for (i, a) in e.iter().enumerate() {
        for (j, b) in e.iter().enumerate().skip(i + 1) {
            let d = (DVec3::from(a.position) - DVec3::from(b.position)).length();
            let (delta, r) = (a.radius + b.radius - d, a.radius.min(b.radius));
            if delta > OVERLAP_LIMIT * r {
                return Some(format!(
                    "particles.{i} and particles.{j} start overlapping by {delta:.3e} m, {:.1}% \
                     of the smaller radius; allowed: at most {}% (place them apart)",
                    pct(delta, r),
                    100.0 * OVERLAP_LIMIT
                ));
            }
        }
    }
    for (i, a) in e.iter().enumerate() {
        for (w, wall) in p.walls.iter().enumerate() {
            let x = DVec3::from(a.position);
            let Some(hit) = super::walls::wall_contact(wall, x, a.radius, None) else {
                continue;
            };
            if hit.delta > OVERLAP_LIMIT * a.radius {
                let name = if Some(w) == p.base_wall {
                    "the [base]".to_string()
                } else if Some(w) == p.cylinder_wall {
                    "the [cylinder]".to_string()
                } else {
                    // The planes follow the base and the cylinder (scene/bodies.rs).
                    let before = [p.base_wall, p.cylinder_wall].iter().flatten().count();
                    format!("planes.{}", w - before)
                };
                return Some(format!(
                    "particles.{i} starts {:.3e} m into {name}, {:.1}% of its radius; allowed: \
                     at most {}% (move it out of the wall)",
                    hit.delta,
                    pct(hit.delta, a.radius),
                    100.0 * OVERLAP_LIMIT
                ));
            }
        }
    }
    None
}
