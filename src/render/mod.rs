//! Offscreen rendering: figure stills, video frames and the silhouettes of the measurement,
//! drawn from the solver's own GPU buffers (`Source`), or from an upload of a host state in
//! the same layout (`Uploaded`: the CPU backend and `repose render`).
//!
//! Flow of one picture: `Renderer::prepare` (a compute pass: id map, extents, colour ranges;
//! 64 bytes come back) -> `Renderer::picture` or `Renderer::silhouette` (render passes, the
//! finished picture read back) -> labels drawn on the host (`labels`) -> PNG (`canvas`).
//! `Studio` holds what a run renders: its stills, its videos, its GPU measurement.

pub mod camera;
pub mod canvas;
pub mod colormap;
pub mod labels;
pub mod renderer;
pub mod source;
pub mod studio;
pub mod view;

pub use camera::Camera;
pub use renderer::{Picture, Prepared, Renderer};
pub use source::{Source, Uploaded};
pub use studio::{State, Studio};
