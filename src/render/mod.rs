//! Offscreen rendering: figure and video frames, silhouettes for the measurement.

pub mod camera;
pub mod canvas;
pub mod colormap;
pub mod labels;
pub mod renderer;
pub mod source;
pub mod view;

pub use camera::Camera;
pub use renderer::{Picture, Prepared, Renderer};
pub use source::{Source, Uploaded};
pub mod studio;
pub use studio::{State, Studio};
