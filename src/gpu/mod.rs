//! The GPU solver (wgpu, WGSL): particle and contact state in GPU buffers, the DEM step as
//! compute kernels, many steps per submission, only a few scalars read back while stepping.
//!
//! Rooms: `context` (device), `layout` (structs shared with WGSL), `kernels` (WGSL sources,
//! entry points, bind slots); the solver's set-up in `domain` (box, encoding, grid),
//! `packing` (host state in the GPU layout, shared with the renderer's upload), `buffers`
//! (`BufferSizes`, the buffers), `pipelines`, `reorder`; its life in `solver` (state, stage
//! changes), `step` (batches of steps) and `readback` (scalars, checks, checkpoints);
//! `heaps` (the heaps of one domain: a run alone is one, a batch many); `state_buffers` is
//! what the renderer draws from.

mod buffers;
pub mod context;
pub mod domain;
pub mod heaps;
pub mod kernels;
pub mod layout;
pub mod packing;
mod pipelines;
mod readback;
mod reorder;
pub mod solver;
pub mod state_buffers;
mod step;

pub use context::GpuContext;
pub use solver::GpuSolver;
pub use state_buffers::StateBuffers;
