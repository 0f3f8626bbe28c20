//! The `[render]` table of a scene: which pictures, when, and how (the house rule: nothing
//! renders that the scene did not ask for), with each default beside its field.

use super::resolve::check_finite;
use super::*;
use schemars::JsonSchema;

/// A picture's width and height, pixels: at least this (a caption needs room)...
pub const MIN_PICTURE_PX: u32 = 16;
/// ...and at most this (the GPU's largest 2D texture every adapter offers).
pub const MAX_PICTURE_PX: u32 = 8192;
/// The animated PNG's playback rate, frames per second, at most.
pub const MAX_FPS: f64 = 100.0;
/// The camera's elevation above the horizontal, degrees, at most (and at least minus it):
/// straight down the view direction and the up vector would be parallel.
pub const MAX_ELEVATION_DEG: f64 = 89.0;
/// The perspective camera's vertical field of view, degrees: [`MIN_FOV_DEG`, `MAX_FOV_DEG`].
pub const MIN_FOV_DEG: f64 = 1.0;
/// The widest field of view, degrees.
pub const MAX_FOV_DEG: f64 = 120.0;

/// A picture the renderer makes (scene `render.stills`, `render.video`, `repose render --view`).
#[derive(
    Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq, Hash, PartialOrd, Ord,
)]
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

#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum CameraKind {
    Perspective,
    Orthographic,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ColourBy {
    Material,
    Speed,
    Height,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ForceScale {
    Linear,
    Log,
}

/// What the renderer draws, when, and how (the house rule: nothing renders that the scene
/// did not ask for). Stills are written at the end of the run, video frames every `frame_every_steps`.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Render {
    /// Views written as stills at the end (`<out>/<view>.png`); `base_stress` and
    /// `silhouette` need a base. Default: none.
    #[serde(default)]
    pub stills: Vec<ViewKind>,
    /// Views rendered as video frames every `frame_every_steps` steps and at the end
    /// (`<out>/<view>/frame_NNNNN.png`), joined into `<out>/<view>_animation.png` (APNG).
    /// Default: none.
    #[serde(default)]
    pub video: Vec<ViewKind>,
    /// Steps between video frames, >= 1 (10,000 are 10 ms at the study's step).
    #[serde(default = "d_frame_every")]
    pub frame_every_steps: u64,
    /// Playback rate of the animated PNG, frames per second, in (0, [`MAX_FPS`]].
    #[serde(default = "d_fps")]
    pub fps: f64,
    /// Still width, pixels, in [[`MIN_PICTURE_PX`], [`MAX_PICTURE_PX`]].
    #[serde(default = "d_width")]
    pub width: u32,
    /// Still height, pixels, in [[`MIN_PICTURE_PX`], [`MAX_PICTURE_PX`]].
    #[serde(default = "d_height")]
    pub height: u32,
    /// Video frame width, pixels, in [[`MIN_PICTURE_PX`], [`MAX_PICTURE_PX`]].
    #[serde(default = "d_video_width")]
    pub video_width: u32,
    /// Video frame height, pixels, in [[`MIN_PICTURE_PX`], [`MAX_PICTURE_PX`]].
    #[serde(default = "d_video_height")]
    pub video_height: u32,
    /// Camera projection: `perspective` or `orthographic`, framed on the heap (video: once
    /// per stage).
    #[serde(default = "d_camera")]
    pub camera: CameraKind,
    /// Camera azimuth, degrees, finite: 0 looks along +y, as the silhouette at azimuth 0
    /// does.
    #[serde(default = "d_cam_az")]
    pub azimuth_deg: f64,
    /// Camera elevation above the horizontal, degrees, within +- [`MAX_ELEVATION_DEG`].
    #[serde(default = "d_cam_el")]
    pub elevation_deg: f64,
    /// Vertical field of view of the perspective camera, degrees, in
    /// [[`MIN_FOV_DEG`], [`MAX_FOV_DEG`]].
    #[serde(default = "d_fov")]
    pub fov_deg: f64,
    /// Colour of the shaded view: material, speed or height (the last two with a colour
    /// bar).
    #[serde(default = "d_colour_by")]
    pub colour_by: ColourBy,
    /// Force-chain colour and width scale: linear or log in the normal force.
    #[serde(default = "d_force_scale")]
    pub force_scale: ForceScale,
    /// Temperature view: leave out the half of the heap in front of the vertical plane
    /// through the base centre, to show the inside.
    #[serde(default)]
    pub section_cut: bool,
    /// Azimuth of the silhouette still, degrees, finite.
    #[serde(default)]
    pub silhouette_azimuth_deg: f64,
    /// Draw the caption, scale bar and colour bar.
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
            if !(MIN_PICTURE_PX..=MAX_PICTURE_PX).contains(&v) {
                let range = format!("[{MIN_PICTURE_PX}, {MAX_PICTURE_PX}]");
                return Err((f.into(), format!("{v} is outside {range}")));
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
        in_range("render.fps", self.fps, 0.0, MAX_FPS, true)?;
        in_range(
            "render.elevation_deg",
            self.elevation_deg,
            -MAX_ELEVATION_DEG,
            MAX_ELEVATION_DEG,
            false,
        )?;
        in_range(
            "render.fov_deg",
            self.fov_deg,
            MIN_FOV_DEG,
            MAX_FOV_DEG,
            false,
        )?;
        check_finite("render.azimuth_deg", self.azimuth_deg)?;
        check_finite("render.silhouette_azimuth_deg", self.silhouette_azimuth_deg)?;
        Ok(())
    }
}

pub(super) fn d_frame_every() -> u64 {
    10_000
}
pub(super) fn d_fps() -> f64 {
    20.0
}
pub(super) fn d_width() -> u32 {
    960
}
pub(super) fn d_height() -> u32 {
    720
}
pub(super) fn d_video_width() -> u32 {
    480
}
pub(super) fn d_video_height() -> u32 {
    360
}
pub(super) fn d_camera() -> CameraKind {
    CameraKind::Perspective
}
pub(super) fn d_cam_az() -> f64 {
    30.0
}
pub(super) fn d_cam_el() -> f64 {
    20.0
}
pub(super) fn d_fov() -> f64 {
    30.0
}
pub(super) fn d_colour_by() -> ColourBy {
    ColourBy::Material
}
pub(super) fn d_force_scale() -> ForceScale {
    ForceScale::Linear
}
