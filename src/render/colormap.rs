//! The colour maps' WGSL twin (`shaders/render/colormap.wgsl`); the CPU maps live in
//! `image::colormap` and are re-exported here for the code that still says
//! `render::colormap`.

pub use crate::image::colormap::*;

/// The WGSL twin of `image::colormap`: `fn colormap(which: u32, t: f32) -> vec3<f32>` (`which`
/// as [`ColourMap::shader_index`]) and `fn normalise(v: f32, lo: f32, hi: f32, log_scale: u32)
/// -> f32`. No bindings or entry points; prepend it to a shader that uses them.
pub const WGSL: &str = include_str!("../../shaders/render/colormap.wgsl");
