//! repose: a DEM simulator of granular heaps that measures the angle of repose.
//!
//! Data flow of one run (see ARCHITECTURE.md): `scene` (TOML -> validated `SimParams`)
//! -> `physics` (the CPU reference solver) driven by `run` (the stage machine)
//! -> `measure` (silhouette -> area -> angle) -> `output` (result.json, trace.csv); `render`
//! draws figures, video frames and the GPU silhouettes from the solver's buffers.

pub mod calibrate;
pub mod cli;
pub mod gpu;
pub mod image;
pub mod measure;
pub mod output;
pub mod physics;
pub mod render;
pub mod run;
pub mod scene;
pub mod study;
pub mod sweep;
pub mod tradeoff;
