//! The GPU solver (wgpu, WGSL): particle and contact state in GPU buffers, the DEM step as
//! compute kernels, many steps per submission, only a few scalars read back while stepping.

pub mod context;
pub mod kernels;
pub mod layout;
pub mod solver;

pub use context::GpuContext;
pub use solver::GpuSolver;
