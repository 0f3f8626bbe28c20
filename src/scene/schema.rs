//! The scene file's tables as serde reads them (unknown fields rejected), each field with its
//! unit in its name and its default; `[render]` is in `view.rs`.

use super::*;
use schemars::JsonSchema;

/// Everything a run needs, as written in the scene file (after `--set` overrides).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Free text shown in the summary and in `result.json`. Default `scene`.
    #[serde(default)]
    pub name: Option<String>,
    /// Gravity, the time step, the seed, the neighbour skin.
    #[serde(default)]
    pub simulation: Simulation,
    /// Which physics runs: rolling resistance, heat, the normal-force clamp.
    #[serde(default)]
    pub physics: Physics,
    /// Materials by name. The shipped heaps use `particle` and `wall`.
    pub materials: BTreeMap<String, Material>,
    /// The flat base disk the heap stands on.
    #[serde(default)]
    pub base: Option<Base>,
    /// The vertical cylinder that holds the fill until it is released.
    #[serde(default)]
    pub cylinder: Option<Cylinder>,
    /// A horizontal rotating drum (its shell and end walls), instead of a base and cylinder.
    #[serde(default)]
    pub drum: Option<Drum>,
    /// Infinite planes (verification scenes, boxes).
    #[serde(default)]
    pub planes: Vec<Plane>,
    /// A generated fill (random loose packing or jittered lattice).
    #[serde(default)]
    pub fill: Option<Fill>,
    /// Explicit particles, created before the fill.
    #[serde(default)]
    pub particles: Vec<ParticleSpec>,
    /// What happens, in order. Default: one `run` stage of 0.1 s.
    #[serde(default)]
    pub stages: Vec<Stage>,
    /// Where particles leave the simulation (and are counted as removed).
    #[serde(default)]
    pub removal: Removal,
    /// The angle-of-repose measurement at the end of the run.
    #[serde(default)]
    pub measure: Measure,
    /// What the run writes besides `result.json`: trace, checkpoints, silhouettes.
    #[serde(default)]
    pub output: Output,
    /// The pictures. Without stills or video (and on the CPU backend) no GPU device is even
    /// opened.
    #[serde(default)]
    pub render: Render,
}

// The default of a switch that is on unless turned off.
pub(super) fn yes() -> bool {
    true
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// Gravity, m/s^2, finite.
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: [f64; 3],
    /// Time step, s, > 0 and below the Rayleigh time T_R (unless `dt_past_rayleigh`). Give
    /// this or `dt_rayleigh`, not both; a `--set` of either replaces the other. Default:
    /// `dt_rayleigh` = [`DEFAULT_DT_RAYLEIGH`].
    #[serde(default)]
    pub dt_s: Option<f64>,
    /// Time step as a fraction of the Rayleigh time T_R (docs/model.md 1.5, over the particle
    /// materials in use at their smallest radius), in (0, 1); past 1 only with
    /// `dt_past_rayleigh`. Default [`DEFAULT_DT_RAYLEIGH`] when `dt_s` is not given.
    #[serde(default)]
    pub dt_rayleigh: Option<f64>,
    /// Seed of every random choice (the fill).
    #[serde(default = "one_u64")]
    pub seed: u64,
    /// Neighbour-list skin, m: pairs closer than this are listed, and the list is rebuilt
    /// when a particle has moved half of it. Speed only: every result is the same to the
    /// bit for any skin (tests/physics.rs). > 0. Default: [`DEFAULT_SKIN_DIAMETERS`] of the
    /// largest diameter.
    #[serde(default)]
    pub neighbour_skin_m: Option<f64>,
    /// Let the time step reach or pass the Rayleigh time (and `dt_rayleigh` pass 1): for
    /// stability-envelope runs that look for where the method fails. Off, dt must be below
    /// T_R.
    #[serde(default)]
    pub dt_past_rayleigh: bool,
}

// [simulation] defaults.
pub(super) fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}
pub(super) fn one_u64() -> u64 {
    1
}

/// The default time step, as a fraction of the Rayleigh time. The tradeoff and the envelope
/// (docs/tradeoff/, docs/envelope/) find the study's heap's angle within the seed noise at it
/// (-0.29 +- 0.57 deg) with a 4x margin to the heap's failure at 1.0 T_R; a pair impact's
/// restitution reads 3% low at e = 0.3 and 17% low at e = 0.1 (tests/envelope.rs), so a scene
/// where the rebound itself matters wants 0.05.
pub const DEFAULT_DT_RAYLEIGH: f64 = 0.2;

/// The default neighbour skin, in largest particle diameters.
pub const DEFAULT_SKIN_DIAMETERS: f64 = 0.1;

impl Default for Simulation {
    fn default() -> Self {
        Simulation {
            gravity_m_s2: default_gravity(),
            dt_s: None,
            dt_rayleigh: None,
            seed: 1,
            neighbour_skin_m: None,
            dt_past_rayleigh: false,
        }
    }
}

/// Physics switches. A switch that is off costs nothing.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// EPSD rolling resistance (docs/model.md 1.2).
    #[serde(default = "yes")]
    pub rolling_resistance: bool,
    /// Contact heat conduction (docs/model.md 1.4).
    #[serde(default)]
    pub heat: bool,
    /// Clamp the normal force at zero: no tensile normal force (raises the achieved
    /// restitution: 0.3 gives 0.397).
    #[serde(default)]
    pub clamp_normal_force: bool,
    /// Contact area for conduction: `hertz` (A = pi R* delta, default), `geometric`
    /// (the lens of the two spheres, as LIGGGHTS), `radius` (sqrt(A) replaced by a, as EDEM).
    #[serde(default)]
    pub heat_contact_area: HeatArea,
    /// Thermal time scaling: the temperatures advance this many times faster than the
    /// mechanics (C_p divided by it), a standard DEM device for conduction times far beyond
    /// the simulated time. Exact for a still heap: its temperatures at simulated time t are
    /// those of the unscaled heap at t x scale. Range [1, 1e6]; default 1 (no scaling).
    #[serde(default = "one_f64")]
    pub heat_time_scale: f64,
    /// The stages (by name) during which heat is conducted; the temperatures stay as they are
    /// in the others, and their heat pass is not run. Each must name a stage of the scene.
    /// Default: every stage.
    #[serde(default)]
    pub heat_stages: Option<Vec<String>>,
}

pub(super) fn one_f64() -> f64 {
    1.0
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            rolling_resistance: true,
            heat: false,
            clamp_normal_force: false,
            heat_contact_area: HeatArea::Hertz,
            heat_time_scale: 1.0,
            heat_stages: None,
        }
    }
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum HeatArea {
    #[default]
    Hertz,
    Geometric,
    Radius,
}

/// A material. Defaults: the study's Table 1.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Particle diameter, m, > 0. Default [`DEFAULT_DIAMETER_M`]. Ignored for walls.
    #[serde(default)]
    pub diameter_m: Option<f64>,
    /// Size distribution: diameters uniform in [min, max], m, max >= min > 0. Give this or
    /// `diameter_m`, not both.
    #[serde(default)]
    pub diameter_range_m: Option<[f64; 2]>,
    /// Young's modulus, Pa, > 0.
    #[serde(default = "d_e")]
    pub youngs_modulus_pa: f64,
    /// The real material's Young's modulus when `youngs_modulus_pa` was reduced for speed:
    /// corrects the conduction contact radius by (E*_sim / E*_real)^(1/3) (docs/model.md
    /// 1.4). Pa, > 0. Default: none (no correction).
    #[serde(default)]
    pub youngs_modulus_real_pa: Option<f64>,
    /// Poisson ratio, in [0, 0.5).
    #[serde(default = "d_nu")]
    pub poisson_ratio: f64,
    /// Coefficient of restitution, in [0, 1].
    #[serde(default = "d_rest")]
    pub restitution: f64,
    /// Density, kg/m^3, > 0.
    #[serde(default = "d_rho")]
    pub density_kg_m3: f64,
    /// Sliding (Coulomb) friction coefficient, >= 0.
    #[serde(default = "d_mus")]
    pub sliding_friction: f64,
    /// Rolling friction coefficient, >= 0.
    #[serde(default = "d_mur")]
    pub rolling_friction: f64,
    /// EPSD rolling damping ratio, in [0, 1].
    #[serde(default = "d_etar")]
    pub rolling_damping: f64,
    /// Specific heat capacity, J/(kg K), > 0.
    #[serde(default = "d_cp")]
    pub heat_capacity_j_kg_k: f64,
    /// Thermal conductivity, W/(m K), >= 0.
    #[serde(default = "d_k")]
    pub conductivity_w_m_k: f64,
}

/// A material with nothing set: the study's Table 1.
impl Default for Material {
    fn default() -> Self {
        Material {
            diameter_m: None,
            diameter_range_m: None,
            youngs_modulus_pa: d_e(),
            youngs_modulus_real_pa: None,
            poisson_ratio: d_nu(),
            restitution: d_rest(),
            density_kg_m3: d_rho(),
            sliding_friction: d_mus(),
            rolling_friction: d_mur(),
            rolling_damping: d_etar(),
            heat_capacity_j_kg_k: d_cp(),
            conductivity_w_m_k: d_k(),
        }
    }
}

// A material's defaults: the study's Table 1 (docs/procedure.md 3), in the fields' units.
pub(super) fn d_e() -> f64 {
    1e8
}
pub(super) fn d_nu() -> f64 {
    0.25
}
pub(super) fn d_rest() -> f64 {
    0.3
}
pub(super) fn d_rho() -> f64 {
    1137.0
}
pub(super) fn d_mus() -> f64 {
    0.35
}
pub(super) fn d_mur() -> f64 {
    0.15
}
pub(super) fn d_etar() -> f64 {
    0.3
}
pub(super) fn d_cp() -> f64 {
    1260.0
}
pub(super) fn d_k() -> f64 {
    3.0
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Base {
    /// Radius of the base disk, m, > 0.
    pub radius_m: f64,
    /// Height of its top surface, m, finite.
    #[serde(default)]
    pub z_m: f64,
    /// Material name. Default `wall`, else `particle`, else the first by name.
    #[serde(default)]
    pub material: Option<String>,
    /// Fixed temperature, K, in (0, [`MAX_TEMPERATURE_K`]]: holds the base at it (heat on). Default: none (adiabatic).
    #[serde(default)]
    pub temperature_k: Option<f64>,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    /// Inner radius, m, > 0. Default: the base radius.
    #[serde(default)]
    pub radius_m: Option<f64>,
    /// Height above the base, m, > 0.
    pub height_m: f64,
    /// Material name. Default `wall`, else `particle`, else the first by name.
    #[serde(default)]
    pub material: Option<String>,
    /// At the `release` stage: 0 removes the cylinder at once (the study), a positive speed
    /// lifts it, m/s, >= 0.
    #[serde(default)]
    pub lift_speed_m_s: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Plane {
    /// A point on the plane, m.
    pub point_m: [f64; 3],
    /// Normal pointing to the side where particles are, non-zero (normalised on load).
    pub normal: [f64; 3],
    /// Material name. Default `wall`, else `particle`, else the first by name.
    #[serde(default)]
    pub material: Option<String>,
    /// Fixed temperature, K, in (0, [`MAX_TEMPERATURE_K`]]. Default: none (adiabatic).
    #[serde(default)]
    pub temperature_k: Option<f64>,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Packing {
    /// Random sequential addition without overlap (the study's "random loose packing").
    #[default]
    Loose,
    /// A simple cubic lattice of touching spheres (overlap 1e-4 d) with seeded horizontal
    /// jitter of 1e-4 d: dense, with contacts at once (benchmarks).
    Lattice,
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Fill {
    /// Number of particles, in [1, 5e6]. Give this or `column_height_m`, not both.
    #[serde(default)]
    pub count: Option<usize>,
    /// Settled column height, m, > 0: the count is the one that fills the cylinder (or the
    /// box's floor) to this height at a packing fraction of 0.6.
    #[serde(default)]
    pub column_height_m: Option<f64>,
    /// Material name.
    #[serde(default = "d_particle")]
    pub material: String,
    /// Fill seed. Default: `simulation.seed`.
    #[serde(default)]
    pub seed: Option<u64>,
    /// Initial temperature, K, in (0, [`MAX_TEMPERATURE_K`]].
    #[serde(default = "d_t0")]
    pub temperature_k: f64,
    /// `loose` (default) or `lattice`.
    #[serde(default)]
    pub packing: Packing,
    /// Packing fraction of the loose fill, in (0, [`MAX_LOOSE_PACKING_FRACTION`]].
    #[serde(default = "d_phi")]
    pub loose_packing_fraction: f64,
    /// Fill a box [min, max] (m; max > min on every axis) instead of the cylinder. Default:
    /// none (the cylinder, whose radius must exceed the largest diameter).
    #[serde(default)]
    pub box_m: Option<[[f64; 3]; 2]>,
}

// [fill] defaults (the material and temperature also for [[particles]]).
pub(super) fn d_particle() -> String {
    "particle".into()
}
pub(super) fn d_t0() -> f64 {
    300.0
}
pub(super) fn d_phi() -> f64 {
    0.3
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Centre, m, finite.
    pub position_m: [f64; 3],
    /// Velocity, m/s, of length at most [`MAX_START_SPEED_M_S`].
    #[serde(default)]
    pub velocity_m_s: [f64; 3],
    /// Angular velocity, rad/s, with a surface speed (|omega| d/2) of at most
    /// [`MAX_START_SPEED_M_S`] m/s.
    #[serde(default)]
    pub angular_velocity_rad_s: [f64; 3],
    /// Temperature, K, in (0, [`MAX_TEMPERATURE_K`]].
    #[serde(default = "d_t0")]
    pub temperature_k: f64,
    /// Material name.
    #[serde(default = "d_particle")]
    pub material: String,
    /// Diameter, m, > 0. Default: the material's (the smaller end of a range).
    #[serde(default)]
    pub diameter_m: Option<f64>,
    /// Held in place (verification scenes): it never moves but exerts contact forces.
    #[serde(default)]
    pub fixed: bool,
}

/// One stage of the procedure (docs/procedure.md 1).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Stage {
    /// Run until still: kinetic energy per particle below a threshold for `hold_s`, after
    /// at least `min_time_s`, at most `max_time_s`.
    Settle {
        /// The stage's name (for `physics.heat_stages`, `output.trace_stages` and
        /// `checkpoint_<name>.json`).
        #[serde(default = "d_settle")]
        name: String,
        /// Time cap, s, > 0.
        #[serde(default = "d_max_t")]
        max_time_s: f64,
        /// Earliest stop, s, >= 0.
        #[serde(default = "d_min_t")]
        min_time_s: f64,
        /// How long the heap must stay still, s, >= 0.
        #[serde(default = "d_hold")]
        hold_s: f64,
        /// Threshold of mean translational kinetic energy per particle, J (spin about a
        /// contact normal is not resisted by the model and does not move the heap), > 0.
        /// Default: that of the mean particle moving at `still_speed_m_s` (0.5 m v^2).
        #[serde(default)]
        ke_per_particle_j: Option<f64>,
        /// Speed defining the default threshold, m/s, > 0.
        #[serde(default = "d_still_v")]
        still_speed_m_s: f64,
    },
    // A struct of no fields, not a unit: serde lets any field through a unit variant of a
    // tagged enum, and `--set stages.1.max_time_s=2` on it was taken and ignored.
    /// Remove (or start lifting) the cylinder. Takes no time; needs a `[cylinder]`.
    Release {},
    /// Run for a fixed time.
    Run {
        /// The stage's name (for `physics.heat_stages`, `output.trace_stages` and
        /// `checkpoint_<name>.json`).
        #[serde(default = "d_run")]
        name: String,
        /// Duration, s, > 0.
        duration_s: f64,
    },
}

// A stage's defaults.
pub(super) fn d_settle() -> String {
    "settle".into()
}
pub(super) fn d_run() -> String {
    "run".into()
}
pub(super) fn d_max_t() -> f64 {
    2.0
}
pub(super) fn d_min_t() -> f64 {
    0.05
}
pub(super) fn d_hold() -> f64 {
    0.02
}
pub(super) fn d_still_v() -> f64 {
    0.005
}

impl Stage {
    /// The stage's name (`release` for a release).
    pub fn name(&self) -> &str {
        match self {
            Stage::Settle { name, .. } | Stage::Run { name, .. } => name,
            Stage::Release {} => "release",
        }
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Removal {
    /// Remove particles that fall this far below the base surface, m, > 0 (with a base).
    /// Default: 3 of the largest diameters.
    #[serde(default)]
    pub below_base_m: Option<f64>,
}

#[allow(clippy::derivable_impls)]
impl Default for Removal {
    fn default() -> Self {
        Removal { below_base_m: None }
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Measure {
    /// Measure the angle of repose at the end (needs a base).
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Number of view azimuths, spread over [0, 180) degrees, in [1, [`MAX_AZIMUTHS`]].
    #[serde(default = "d_az")]
    pub azimuths: usize,
    /// Silhouette pixel edge, mm, > 0, with at most
    /// [`MAX_PIXELS_ACROSS_BASE`] pixels across the base.
    #[serde(default = "d_px")]
    pub pixel_mm: f64,
}

/// The most view azimuths a measurement takes (one a half degree).
pub const MAX_AZIMUTHS: usize = 360;

/// The most silhouette pixels across the base diameter (a silhouette is about as tall as it
/// is wide: 16384^2 is the 2^28 pixels the measurement allocates at most).
pub const MAX_PIXELS_ACROSS_BASE: f64 = 16384.0;

// [measure] defaults.
pub(super) fn d_az() -> usize {
    4
}
pub(super) fn d_px() -> f64 {
    0.1
}

/// Millimetres to metres: the one conversion of a `_mm` value (the scene's pixel, the
/// command line's).
pub fn mm_to_m(mm: f64) -> f64 {
    mm * 1e-3
}

impl Measure {
    /// The silhouette pixel edge in metres (the one conversion of `pixel_mm`).
    pub fn pixel_m(&self) -> f64 {
        mm_to_m(self.pixel_mm)
    }
}

impl Default for Measure {
    fn default() -> Self {
        Measure {
            enabled: true,
            azimuths: d_az(),
            pixel_mm: d_px(),
        }
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Write trace.csv every N steps (0: no trace).
    #[serde(default)]
    pub trace_every_steps: u64,
    /// Particle ids to trace (ids are creation order, from 0: explicit particles first, then
    /// the fill), each below the particle count. Default: all when tracing.
    #[serde(default)]
    pub trace_particles: Option<Vec<u32>>,
    /// Also trace the contacts of the traced particles.
    #[serde(default = "yes")]
    pub trace_contacts: bool,
    /// The stages (by name, each a stage of the scene) the trace records in, each from its
    /// first step. Default: every stage, from t = 0.
    #[serde(default)]
    pub trace_stages: Option<Vec<String>>,
    /// Write `checkpoint_<stage>.json` at the end of every stage.
    #[serde(default = "yes")]
    pub checkpoints: bool,
    /// Write the measured silhouettes as PNG (`silhouette_azNNN.png`).
    #[serde(default = "yes")]
    pub silhouettes: bool,
    /// Write ParaView files (`vtk/`: particles, contacts and walls as VTK XML PolyData, and
    /// `run.pvd`, the collection that plays them in time) every N steps, at the start and at
    /// each stage's end (0: none).
    #[serde(default)]
    pub vtk_every_steps: u64,
}

impl Default for Output {
    fn default() -> Self {
        Output {
            trace_every_steps: 0,
            trace_particles: None,
            trace_contacts: true,
            trace_stages: None,
            checkpoints: true,
            silhouettes: true,
            vtk_every_steps: 0,
        }
    }
}
