//! Offscreen rendering: figure stills, video frames and the silhouettes of the measurement,
//! drawn from the solver's own GPU buffers (`Source`), or from an upload of a host state in
//! the same layout (`Uploaded`: the CPU backend and `repose render`).
//!
//! Flow of one picture: `Renderer::prepare` (`prepare`: a compute pass: id map, extents,
//! colour ranges; 64 bytes come back) -> `Renderer::picture` (`picture`: the colour scale and
//! the area clear of the labels, then the view's pass: `spheres` with `force_chains`,
//! `base_stress`) or `Renderer::silhouette` (`silhouette`), each drawn into a fresh target and
//! read back (`target`) -> labels drawn on the host (`labels`) -> PNG (`image/`).
//! The uniform every pass reads is `view::View`, typed field by field. `Studio` holds what a
//! run renders: its stills, its videos, its GPU measurement.

mod area;
mod base_stress;
pub mod camera;
pub mod colormap;
mod force_chains;
pub mod labels;
mod picture;
mod prepare;
pub mod renderer;
mod shaders;
mod silhouette;
pub mod source;
mod spheres;
pub mod studio;
mod target;
pub mod view;

pub use camera::Camera;
pub use renderer::{Picture, Prepared, Renderer};
pub use source::{Source, Uploaded};
pub use studio::{State, Studio};
