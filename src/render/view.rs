//! The data the render shaders share with the host: the view uniform, typed field by field
//! (mirror of shaders/render/view.wgsl), the bind slots, and the stats of the prepare pass
//! (mirror of shaders/render/prepare.wgsl). tests/layout.rs checks the layout with naga.

use bytemuck::{Pod, Zeroable};

/// Mirror of `View` in shaders/render/view.wgsl (field order and meaning as there). Every
/// `vec4` of the WGSL struct is a named 16-byte part here, so the code sets a field by its
/// name (`v.style.fade = 0.8`), never by an index into the vector; the bytes are the same.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct View {
    pub view_proj: [[f32; 4]; 4],
    pub eye: Eye,
    /// Unit view direction, camera right and up (world).
    pub forward: Direction,
    pub right: Direction,
    pub up: Direction,
    pub light: Light,
    pub anchor: Anchor,
    pub anchor_frac: AnchorFrac,
    pub base: BaseDisk,
    pub range: ColourRange,
    pub style: Style,
    pub cut: Cut,
    pub cut_point: CutPoint,
    pub viewport: Viewport,
    pub counts: Counts,
    pub sil: SilhouetteAxis,
    pub cylinder: Cylinder,
    pub content: Content,
    pub heap: HeapOf,
}

/// `View.eye`: the camera position and its projection.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Eye {
    /// Camera position (m, from the anchor).
    pub pos_m: [f32; 3],
    /// 1 perspective, 0 orthographic.
    pub perspective: f32,
}

/// `View.forward`, `right`, `up`: a unit vector (world); `w` unused (0).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Direction {
    pub dir: [f32; 3],
    pub unused: f32,
}

impl Direction {
    pub fn new(v: glam::Vec3) -> Direction {
        Direction {
            dir: v.to_array(),
            unused: 0.0,
        }
    }
}

/// `View.light`: where the light comes from and how much is ambient.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Light {
    /// Unit direction towards the light.
    pub dir: [f32; 3],
    /// Ambient share (0..1).
    pub ambient: f32,
}

/// `View.anchor`: the anchor in position units (the solver's fixed-point positions).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Anchor {
    pub units: [i32; 3],
    pub unused: i32,
}

/// `View.anchor_frac`: the anchor's remainder below one position unit and the unit.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct AnchorFrac {
    /// Remainder (m).
    pub rem_m: [f32; 3],
    /// One position unit (m).
    pub unit_m: f32,
}

/// `View.base`: the base disk.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct BaseDisk {
    /// Centre of its top (m, from the anchor).
    pub centre_m: [f32; 3],
    /// Radius (m); 0 without a base.
    pub radius_m: f32,
}

/// `View.range`: the colour scale of the view.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ColourRange {
    /// The values at the two ends of the map (SI units).
    pub lo: f32,
    pub hi: f32,
    /// 1: log10 scale, 0: linear.
    pub log: f32,
    /// The colour map (`ColourMap::shader_index`: 0 viridis, 1 inferno).
    pub map: f32,
}

/// `View.style`: how the spheres and the force chains are drawn.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Style {
    /// Fade of the spheres towards white (0..1).
    pub fade: f32,
    /// Force-chain width at the low and the high end of the range (px).
    pub chain_lo_px: f32,
    pub chain_hi_px: f32,
    pub unused: f32,
}

/// `View.cut`: the half-section cut.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Cut {
    /// Unit normal of the removed half-space.
    pub normal: [f32; 3],
    /// 1 when on.
    pub on: f32,
}

/// `View.cut_point`: a point on the cut plane.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct CutPoint {
    /// The point (m, from the anchor).
    pub point_m: [f32; 3],
    pub unused: f32,
}

/// `View.viewport`: the target and the picture's scale.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Viewport {
    /// Target size (px).
    pub width_px: f32,
    pub height_px: f32,
    /// Columns left of the base centre (the silhouette).
    pub centre_col: f32,
    /// Metres per pixel (the top view of the base).
    pub m_per_px: f32,
}

/// `View.counts`: the state's sizes and the colour mode.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Counts {
    /// Length of the particle buffers.
    pub n: u32,
    /// Colour mode (`MODE_*`).
    pub mode: u32,
    /// Wall slots per particle.
    pub walls: u32,
    /// Index of the base wall (`u32::MAX`: none).
    pub base_wall: u32,
}

/// `View.sil`: the silhouette's azimuth and pixel.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SilhouetteAxis {
    /// cos and sin of the azimuth.
    pub cos_az: f32,
    pub sin_az: f32,
    /// One over the pixel (1/m).
    pub per_pixel_m: f32,
    pub unused: f32,
}

/// `View.cylinder`: the cylinder while it holds the fill.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Cylinder {
    pub radius_m: f32,
    /// Bottom and top z (m, from the anchor).
    pub bottom_m: f32,
    pub top_m: f32,
    /// 1 when drawn.
    pub drawn: f32,
}

/// `View.heap`: which heap of the buffers is drawn (a batch's solver holds several).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct HeapOf {
    pub heap: u32,
    pub unused: [u32; 3],
}

/// `View.content`: the picture's area clear of the labels.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Content {
    /// Centre x, y (px).
    pub centre_px: [f32; 2],
    /// Width, height (px).
    pub size_px: [f32; 2],
}

/// Colour modes (`View.counts.mode`).
pub const MODE_MATERIAL: u32 = 0;
pub const MODE_SPEED: u32 = 1;
pub const MODE_HEIGHT: u32 = 2;
pub const MODE_TEMPERATURE: u32 = 3;

/// Bind slots of the render group (shaders/render/bindings.wgsl, prepare.wgsl).
pub mod slot {
    pub const VIEW: u32 = 0;
    pub const POS: u32 = 1;
    pub const VEL: u32 = 2;
    pub const PROPS: u32 = 3;
    pub const FLAGS: u32 = 4;
    pub const TEMP: u32 = 5;
    pub const SLOTS: u32 = 6;
    pub const WALL_SLOTS: u32 = 7;
    pub const ID_MAP: u32 = 8;
    /// prepare.wgsl only.
    pub const STATS: u32 = 9;
}

/// Number of u32 stats the prepare pass reduces.
pub const STAT_COUNT: usize = 16;

/// f32 to u32 with the same order (prepare.wgsl `ordered`).
pub fn ordered(f: f32) -> u32 {
    let b = f.to_bits();
    if b & 0x8000_0000 != 0 {
        !b
    } else {
        b | 0x8000_0000
    }
}

/// Inverse of [`ordered`].
pub fn unordered(u: u32) -> f32 {
    if u & 0x8000_0000 != 0 {
        f32::from_bits(u & 0x7fff_ffff)
    } else {
        f32::from_bits(!u)
    }
}

/// What the prepare pass found in the state (lengths in m from the view's anchor, the
/// base centre). Minima and maxima over nothing are `None`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    pub active: u32,
    /// Highest sphere top and lowest sphere bottom (m above the base).
    pub top_m: Option<f32>,
    pub bottom_m: Option<f32>,
    /// Largest horizontal distance of a sphere's rim from the base centre (m).
    pub rho_m: Option<f32>,
    pub radius_max_m: Option<f32>,
    pub temp_k: Option<(f32, f32)>,
    pub speed_max_m_s: Option<f32>,
    /// Normal force over the particle-particle contacts (N).
    pub force_n: Option<(f32, f32)>,
    /// Base contact stress F_n / (pi r^2) (Pa).
    pub stress_pa: Option<(f32, f32)>,
    pub contacts: u32,
    pub base_contacts: u32,
}

impl Stats {
    /// The initial values of the reduction buffer (minima at the largest value).
    pub fn initial() -> [u32; STAT_COUNT] {
        let mut s = [0u32; STAT_COUNT];
        for k in [2, 5, 8, 10] {
            s[k] = u32::MAX;
        }
        s
    }

    pub fn decode(s: &[u32]) -> Stats {
        let max = |k: usize| (s[k] != 0).then(|| unordered(s[k]));
        let min = |k: usize| (s[k] != u32::MAX).then(|| unordered(s[k]));
        let pair = |a: usize, b: usize| min(a).zip(max(b));
        Stats {
            active: s[0],
            top_m: max(1),
            bottom_m: min(2),
            rho_m: max(3),
            radius_max_m: max(4),
            temp_k: pair(5, 6),
            speed_max_m_s: max(7),
            force_n: pair(8, 9),
            stress_pa: pair(10, 11),
            contacts: s[12],
            base_contacts: s[13],
        }
    }
}
