//! The view uniform and the stats of a render (mirrors of shaders/render/view.wgsl and
//! shaders/render/prepare.wgsl; tests/layout.rs checks the layout with naga).

use bytemuck::{Pod, Zeroable};

/// Mirror of `View` in shaders/render/view.wgsl (field order and meaning as there).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct View {
    pub view_proj: [[f32; 4]; 4],
    pub eye: [f32; 4],
    pub forward: [f32; 4],
    pub right: [f32; 4],
    pub up: [f32; 4],
    pub light: [f32; 4],
    pub anchor: [i32; 4],
    pub anchor_frac: [f32; 4],
    pub base: [f32; 4],
    pub range: [f32; 4],
    pub style: [f32; 4],
    pub cut: [f32; 4],
    pub cut_point: [f32; 4],
    pub viewport: [f32; 4],
    pub counts: [u32; 4],
    pub sil: [f32; 4],
    pub cylinder: [f32; 4],
    pub content: [f32; 4],
}

/// Colour modes (`View.counts[1]`).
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
