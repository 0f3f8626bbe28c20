//! Scene files: TOML (serde, unknown fields rejected) -> validated [`SimParams`] in SI units.
//!
//! Every field carries its unit in its name (`_m`, `_s`, `_pa`, ...) and documents its default.
//! Material defaults are the study's Table 1 (SPEC section 4), so a scene states only what differs.
//! Errors name the file, the line (when it can be found), the field and the allowed range.

mod material;
mod overrides;
pub use material::{beta_of, rayleigh_time, MaterialParams, PairParams};
pub use overrides::apply_set;
use overrides::{locate_path, table_above};

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Everything a run needs, as written in the scene file (after `--set` overrides).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Free text shown in the summary. Default: the file stem.
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub simulation: Simulation,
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
    #[serde(default)]
    pub removal: Removal,
    #[serde(default)]
    pub measure: Measure,
    #[serde(default)]
    pub output: Output,
    #[serde(default)]
    pub render: Render,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Simulation {
    /// Gravity, m/s^2. Default [0, 0, -9.81].
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: [f64; 3],
    /// Time step, s. Give this or `dt_rayleigh`; default: [`DEFAULT_DT_RAYLEIGH`].
    #[serde(default)]
    pub dt_s: Option<f64>,
    /// Time step as a fraction of the Rayleigh time, in (0, 1).
    #[serde(default)]
    pub dt_rayleigh: Option<f64>,
    /// Seed of every random choice (the fill). Default 1.
    #[serde(default = "one_u64")]
    pub seed: u64,
    /// Neighbour-list skin, m: pairs closer than this are listed, and the list is rebuilt
    /// when a particle has moved half of it. Speed only: every result is the same to the
    /// bit for any skin (tests/physics.rs). Default: [`DEFAULT_SKIN_DIAMETERS`] of the
    /// largest diameter.
    #[serde(default)]
    pub neighbour_skin_m: Option<f64>,
    /// Let the time step reach or pass the Rayleigh time (and `dt_rayleigh` pass 1): for
    /// stability-envelope runs that look for where the method fails. Default false: dt
    /// must be below T_R.
    #[serde(default)]
    pub dt_past_rayleigh: bool,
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
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// EPSD rolling resistance (SPEC 1.2). Default true.
    #[serde(default = "yes")]
    pub rolling_resistance: bool,
    /// Contact heat conduction (SPEC 1.4). Default false.
    #[serde(default)]
    pub heat: bool,
    /// Clamp the normal force at zero (raises the achieved restitution). Default false.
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
    /// in the others, and their heat pass is not run. Default: every stage.
    #[serde(default)]
    pub heat_stages: Option<Vec<String>>,
}

fn one_f64() -> f64 {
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

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum HeatArea {
    #[default]
    Hertz,
    Geometric,
    Radius,
}

/// A material. Defaults: the study's Table 1.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Particle diameter, m. Default 0.004. Ignored for walls.
    #[serde(default)]
    pub diameter_m: Option<f64>,
    /// Size distribution: diameters uniform in [min, max], m. Replaces `diameter_m`.
    #[serde(default)]
    pub diameter_range_m: Option<[f64; 2]>,
    /// Young's modulus, Pa, > 0. Default 1e8.
    #[serde(default = "d_e")]
    pub youngs_modulus_pa: f64,
    /// The real material's Young's modulus when `youngs_modulus_pa` was reduced for speed:
    /// corrects the conduction contact radius (SPEC 1.4). Default: none (no correction).
    #[serde(default)]
    pub youngs_modulus_real_pa: Option<f64>,
    /// Poisson ratio, in [0, 0.5). Default 0.25.
    #[serde(default = "d_nu")]
    pub poisson_ratio: f64,
    /// Coefficient of restitution, in [0, 1]. Default 0.3.
    #[serde(default = "d_rest")]
    pub restitution: f64,
    /// Density, kg/m^3, > 0. Default 1137.
    #[serde(default = "d_rho")]
    pub density_kg_m3: f64,
    /// Sliding (Coulomb) friction coefficient, >= 0. Default 0.35.
    #[serde(default = "d_mus")]
    pub sliding_friction: f64,
    /// Rolling friction coefficient, >= 0. Default 0.15.
    #[serde(default = "d_mur")]
    pub rolling_friction: f64,
    /// EPSD rolling damping ratio, in [0, 1]. Default 0.3.
    #[serde(default = "d_etar")]
    pub rolling_damping: f64,
    /// Specific heat capacity, J/(kg K), > 0. Default 1260.
    #[serde(default = "d_cp")]
    pub heat_capacity_j_kg_k: f64,
    /// Thermal conductivity, W/(m K), >= 0. Default 3.0.
    #[serde(default = "d_k")]
    pub conductivity_w_m_k: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Base {
    /// Radius of the base disk, m, > 0.
    pub radius_m: f64,
    /// Height of its top surface, m. Default 0.
    #[serde(default)]
    pub z_m: f64,
    /// Material name. Default `wall`, else `particle`.
    #[serde(default)]
    pub material: Option<String>,
    /// Fixed temperature, K (heat on). Default: none (adiabatic).
    #[serde(default)]
    pub temperature_k: Option<f64>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    /// Inner radius, m, > 0. Default: the base radius.
    #[serde(default)]
    pub radius_m: Option<f64>,
    /// Height above the base, m, > 0.
    pub height_m: f64,
    /// Material name. Default `wall`, else `particle`.
    #[serde(default)]
    pub material: Option<String>,
    /// At the `release` stage: 0 removes the cylinder at once (the study), a positive speed
    /// lifts it, m/s. Default 0.
    #[serde(default)]
    pub lift_speed_m_s: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Plane {
    /// A point on the plane, m.
    pub point_m: [f64; 3],
    /// Normal pointing to the side where particles are (normalised on load).
    pub normal: [f64; 3],
    /// Material name. Default `wall`, else `particle`.
    #[serde(default)]
    pub material: Option<String>,
    /// Fixed temperature, K. Default: none (adiabatic).
    #[serde(default)]
    pub temperature_k: Option<f64>,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Packing {
    /// Random sequential addition without overlap (the study's "random loose packing").
    #[default]
    Loose,
    /// A simple cubic lattice of touching spheres (overlap 1e-4 d) with seeded horizontal
    /// jitter of 1e-4 d: dense, with contacts at once (benchmarks).
    Lattice,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fill {
    /// Number of particles. Give this or `column_height_m`.
    #[serde(default)]
    pub count: Option<usize>,
    /// Settled column height, m: the count is the one that fills the cylinder to this height
    /// at a packing fraction of 0.6.
    #[serde(default)]
    pub column_height_m: Option<f64>,
    /// Material name. Default `particle`.
    #[serde(default = "d_particle")]
    pub material: String,
    /// Fill seed. Default: `simulation.seed`.
    #[serde(default)]
    pub seed: Option<u64>,
    /// Initial temperature, K, > 0. Default 300.
    #[serde(default = "d_t0")]
    pub temperature_k: f64,
    /// `loose` (default) or `lattice`.
    #[serde(default)]
    pub packing: Packing,
    /// Packing fraction of the loose fill, in (0, 0.35]. Default 0.3.
    #[serde(default = "d_phi")]
    pub loose_packing_fraction: f64,
    /// Fill a box [min, max] (m) instead of the cylinder.
    #[serde(default)]
    pub box_m: Option<[[f64; 3]; 2]>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Centre, m.
    pub position_m: [f64; 3],
    /// Velocity, m/s. Default 0.
    #[serde(default)]
    pub velocity_m_s: [f64; 3],
    /// Angular velocity, rad/s. Default 0.
    #[serde(default)]
    pub angular_velocity_rad_s: [f64; 3],
    /// Temperature, K. Default 300.
    #[serde(default = "d_t0")]
    pub temperature_k: f64,
    /// Material name. Default `particle`.
    #[serde(default = "d_particle")]
    pub material: String,
    /// Diameter, m. Default: the material's.
    #[serde(default)]
    pub diameter_m: Option<f64>,
    /// Held in place (verification scenes): it never moves but exerts contact forces.
    #[serde(default)]
    pub fixed: bool,
}

/// One stage of the procedure (SPEC section 2).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Stage {
    /// Run until still: kinetic energy per particle below a threshold for `hold_s`, after
    /// at least `min_time_s`, at most `max_time_s`.
    Settle {
        #[serde(default = "d_settle")]
        name: String,
        /// Time cap, s. Default 2.
        #[serde(default = "d_max_t")]
        max_time_s: f64,
        /// Earliest stop, s. Default 0.05.
        #[serde(default = "d_min_t")]
        min_time_s: f64,
        /// How long the heap must stay still, s. Default 0.02.
        #[serde(default = "d_hold")]
        hold_s: f64,
        /// Threshold of mean translational kinetic energy per particle, J (spin about a
        /// contact normal is not resisted by the model and does not move the heap).
        /// Default: that of the mean particle moving at `still_speed_m_s`.
        #[serde(default)]
        ke_per_particle_j: Option<f64>,
        /// Speed defining the default threshold, m/s. Default 0.005.
        #[serde(default = "d_still_v")]
        still_speed_m_s: f64,
    },
    /// Remove (or start lifting) the cylinder. Takes no time.
    Release,
    /// Run for a fixed time.
    Run {
        #[serde(default = "d_run")]
        name: String,
        /// Duration, s.
        duration_s: f64,
    },
}

impl Stage {
    /// The stage's name (`release` for a release).
    pub fn name(&self) -> &str {
        match self {
            Stage::Settle { name, .. } | Stage::Run { name, .. } => name,
            Stage::Release => "release",
        }
    }
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Removal {
    /// Remove particles that fall this far below the base surface, m.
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

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Measure {
    /// Measure the angle of repose at the end (needs a base). Default true.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Number of view azimuths in [0, 180) degrees, >= 1. Default 4.
    #[serde(default = "d_az")]
    pub azimuths: usize,
    /// Silhouette pixel edge, mm, > 0. Default 0.1.
    #[serde(default = "d_px")]
    pub pixel_mm: f64,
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

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Write trace.csv every N steps (0: no trace). Default 0.
    #[serde(default)]
    pub trace_every_steps: u64,
    /// Particle ids to trace (ids are creation order, from 0). Default: all when tracing.
    #[serde(default)]
    pub trace_particles: Option<Vec<u32>>,
    /// Also trace the contacts of the traced particles. Default true.
    #[serde(default = "yes")]
    pub trace_contacts: bool,
    /// The stages (by name) the trace records in, each from its first step. Default: every
    /// stage, from t = 0.
    #[serde(default)]
    pub trace_stages: Option<Vec<String>>,
    /// Write checkpoint_<stage>.json at the end of every stage. Default true.
    #[serde(default = "yes")]
    pub checkpoints: bool,
    /// Write the measured silhouettes as PNG. Default true.
    #[serde(default = "yes")]
    pub silhouettes: bool,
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
        }
    }
}

/// A picture the renderer makes (scene `render.stills`, `render.video`, `repose render --view`).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum ViewKind {
    /// Lit sphere impostors, coloured by `render.colour_by`.
    Shaded,
    /// Particle-particle contacts as segments over the faded spheres.
    ForceChains,
    /// Spheres coloured by temperature (with `render.section_cut`, the front half removed).
    Temperature,
    /// Top view of the base contacts coloured by normal stress.
    BaseStress,
    /// The binary orthographic silhouette the angle is measured on.
    Silhouette,
}

impl ViewKind {
    pub const ALL: [ViewKind; 5] = [
        ViewKind::Shaded,
        ViewKind::ForceChains,
        ViewKind::Temperature,
        ViewKind::BaseStress,
        ViewKind::Silhouette,
    ];
    /// The name used in scenes, file names and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ViewKind::Shaded => "shaded",
            ViewKind::ForceChains => "force_chains",
            ViewKind::Temperature => "temperature",
            ViewKind::BaseStress => "base_stress",
            ViewKind::Silhouette => "silhouette",
        }
    }
    pub fn parse(s: &str) -> Option<ViewKind> {
        ViewKind::ALL.into_iter().find(|v| v.name() == s)
    }
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum CameraKind {
    Perspective,
    Orthographic,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ColourBy {
    Material,
    Speed,
    Height,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ForceScale {
    Linear,
    Log,
}

/// What the renderer draws, when, and how (SPEC: nothing renders that the scene did not ask
/// for). Stills are written at the end of the run, video frames every `frame_every_steps`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Render {
    /// Views written as stills at the end (`<out>/<view>.png`). Default: none.
    #[serde(default)]
    pub stills: Vec<ViewKind>,
    /// Views rendered as video frames (`<out>/<view>/frame_NNNNN.png`) and joined into
    /// `<out>/<view>_animation.png` (APNG). Default: none.
    #[serde(default)]
    pub video: Vec<ViewKind>,
    /// Steps between video frames, >= 1. Default 10,000 (10 ms at the study's step).
    #[serde(default = "d_frame_every")]
    pub frame_every_steps: u64,
    /// Playback rate of the animated PNG, frames per second, in (0, 100]. Default 20.
    #[serde(default = "d_fps")]
    pub fps: f64,
    /// Still size, pixels, in [16, 8192]. Default 960 x 720.
    #[serde(default = "d_width")]
    pub width: u32,
    #[serde(default = "d_height")]
    pub height: u32,
    /// Video frame size, pixels, in [16, 8192]. Default 480 x 360.
    #[serde(default = "d_video_width")]
    pub video_width: u32,
    #[serde(default = "d_video_height")]
    pub video_height: u32,
    /// Camera projection. Default perspective.
    #[serde(default = "d_camera")]
    pub camera: CameraKind,
    /// Camera azimuth (degrees; 0 looks along +y, as the silhouette at azimuth 0) and
    /// elevation above the horizontal in [-89, 89] degrees. Default 30 and 20.
    #[serde(default = "d_cam_az")]
    pub azimuth_deg: f64,
    #[serde(default = "d_cam_el")]
    pub elevation_deg: f64,
    /// Vertical field of view of the perspective camera, degrees in [1, 120]. Default 30.
    #[serde(default = "d_fov")]
    pub fov_deg: f64,
    /// Colour of the shaded view: material, speed or height. Default material.
    #[serde(default = "d_colour_by")]
    pub colour_by: ColourBy,
    /// Force-chain colour and width scale. Default linear.
    #[serde(default = "d_force_scale")]
    pub force_scale: ForceScale,
    /// Temperature view: leave out the half of the heap in front of the vertical plane
    /// through the base centre, to show the inside. Default false.
    #[serde(default)]
    pub section_cut: bool,
    /// Azimuth of the silhouette still, degrees. Default 0.
    #[serde(default)]
    pub silhouette_azimuth_deg: f64,
    /// Draw the caption, scale bar and colour bar. Default true.
    #[serde(default = "yes")]
    pub labels: bool,
}

impl Default for Render {
    fn default() -> Self {
        Render {
            stills: Vec::new(),
            video: Vec::new(),
            frame_every_steps: d_frame_every(),
            fps: d_fps(),
            width: d_width(),
            height: d_height(),
            video_width: d_video_width(),
            video_height: d_video_height(),
            camera: d_camera(),
            azimuth_deg: d_cam_az(),
            elevation_deg: d_cam_el(),
            fov_deg: d_fov(),
            colour_by: d_colour_by(),
            force_scale: d_force_scale(),
            section_cut: false,
            silhouette_azimuth_deg: 0.0,
            labels: true,
        }
    }
}

impl Render {
    /// Check every field against its range: `Err((dotted field, message))`.
    pub fn validate(&self) -> Result<(), (String, String)> {
        for (f, v) in [
            ("render.width", self.width),
            ("render.height", self.height),
            ("render.video_width", self.video_width),
            ("render.video_height", self.video_height),
        ] {
            if !(16..=8192).contains(&v) {
                return Err((f.into(), format!("{v} is outside [16, 8192]")));
            }
        }
        if self.frame_every_steps == 0 {
            return Err((
                "render.frame_every_steps".into(),
                "0 is outside [1, inf)".into(),
            ));
        }
        let in_range = |f: &str, v: f64, lo: f64, hi: f64, lo_open: bool| {
            let ok = v.is_finite() && v <= hi && if lo_open { v > lo } else { v >= lo };
            if ok {
                Ok(())
            } else {
                let open = if lo_open { "(" } else { "[" };
                Err((f.to_string(), format!("{v} is outside {open}{lo}, {hi}]")))
            }
        };
        in_range("render.fps", self.fps, 0.0, 100.0, true)?;
        in_range(
            "render.elevation_deg",
            self.elevation_deg,
            -89.0,
            89.0,
            false,
        )?;
        in_range("render.fov_deg", self.fov_deg, 1.0, 120.0, false)?;
        check_finite("render.azimuth_deg", self.azimuth_deg)?;
        check_finite("render.silhouette_azimuth_deg", self.silhouette_azimuth_deg)?;
        Ok(())
    }
}

fn d_frame_every() -> u64 {
    10_000
}
fn d_fps() -> f64 {
    20.0
}
fn d_width() -> u32 {
    960
}
fn d_height() -> u32 {
    720
}
fn d_video_width() -> u32 {
    480
}
fn d_video_height() -> u32 {
    360
}
fn d_camera() -> CameraKind {
    CameraKind::Perspective
}
fn d_cam_az() -> f64 {
    30.0
}
fn d_cam_el() -> f64 {
    20.0
}
fn d_fov() -> f64 {
    30.0
}
fn d_colour_by() -> ColourBy {
    ColourBy::Material
}
fn d_force_scale() -> ForceScale {
    ForceScale::Linear
}

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}
fn one_u64() -> u64 {
    1
}
fn yes() -> bool {
    true
}
fn d_e() -> f64 {
    1e8
}
fn d_nu() -> f64 {
    0.25
}
fn d_rest() -> f64 {
    0.3
}
fn d_rho() -> f64 {
    1137.0
}
fn d_mus() -> f64 {
    0.35
}
fn d_mur() -> f64 {
    0.15
}
fn d_etar() -> f64 {
    0.3
}
fn d_cp() -> f64 {
    1260.0
}
fn d_k() -> f64 {
    3.0
}
fn d_particle() -> String {
    "particle".into()
}
fn d_t0() -> f64 {
    300.0
}
fn d_phi() -> f64 {
    0.3
}
fn d_settle() -> String {
    "settle".into()
}
fn d_run() -> String {
    "run".into()
}
fn d_max_t() -> f64 {
    2.0
}
fn d_min_t() -> f64 {
    0.05
}
fn d_hold() -> f64 {
    0.02
}
fn d_still_v() -> f64 {
    0.005
}
fn d_az() -> usize {
    4
}
fn d_px() -> f64 {
    0.1
}

/// A scene error: the file, the line when known, the field and what is allowed.
#[derive(Debug, thiserror::Error)]
#[error("{file}{line}: {field}: {message}", line = match .line { Some(l) => format!(":{l}"), None => String::new() })]
pub struct SceneError {
    pub file: String,
    pub line: Option<usize>,
    pub field: String,
    pub message: String,
}

/// Load a scene file, apply `--set path=value` overrides, parse and validate.
pub fn load(path: &Path, sets: &[String]) -> Result<(Scene, SimParams), SceneError> {
    let text = std::fs::read_to_string(path).map_err(|e| SceneError {
        file: path.display().to_string(),
        line: None,
        field: "(file)".into(),
        message: format!("cannot read: {e}"),
    })?;
    load_str(&text, &path.display().to_string(), sets)
}

/// As [`load`], from text; `file` names it in errors.
pub fn load_str(text: &str, file: &str, sets: &[String]) -> Result<(Scene, SimParams), SceneError> {
    let err = |line: Option<usize>, field: &str, message: String| SceneError {
        file: file.to_string(),
        line,
        field: field.to_string(),
        message,
    };
    let line_of = |offset: usize| text[..offset.min(text.len())].matches('\n').count() + 1;
    let mut value: toml::Value = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| line_of(s.start));
        err(line, "(syntax)", e.message().to_string())
    })?;
    for s in sets {
        apply_set(&mut value, s).map_err(|m| err(None, s, m))?;
    }
    let scene: Scene = value.try_into().map_err(|e: toml::de::Error| {
        let msg = e.message().to_string();
        let key = msg.split('`').nth(1).unwrap_or("(scene)").to_string();
        // The tree has no spans; the same error from the text alone does (unless --set
        // caused it). Name the field by the table it sits in.
        let span = toml::from_str::<Scene>(text)
            .err()
            .filter(|e2| e2.message() == e.message())
            .and_then(|e2| e2.span());
        match span {
            Some(sp) => {
                let line = line_of(sp.start);
                let table = table_above(text, line);
                let field = if table.is_empty() {
                    key
                } else {
                    format!("{table}.{key}")
                };
                err(Some(line), &field, msg)
            }
            None => err(None, &key, msg),
        }
    })?;
    let params = SimParams::resolve(&scene).map_err(|(field, message)| {
        let line = if sets
            .iter()
            .any(|s| s.split('=').next().map(str::trim) == Some(field.as_str()))
        {
            None
        } else {
            locate_path(text, &field)
        };
        err(line, &field, message)
    })?;
    Ok((scene, params))
}

// ---------------------------------------------------------------------------------------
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

fn check_finite(field: &str, v: f64) -> Result<(), (String, String)> {
    if v.is_finite() {
        Ok(())
    } else {
        Err((field.into(), format!("{v} must be finite")))
    }
}
fn check_pos(field: &str, v: f64) -> Result<(), (String, String)> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err((field.into(), format!("{v} must be positive and finite")))
    }
}
fn check_nonneg(field: &str, v: f64) -> Result<(), (String, String)> {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err((field.into(), format!("{v} must be >= 0 and finite")))
    }
}

/// The scene path of a shipped scene, relative to the crate root.
pub fn shipped(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}
