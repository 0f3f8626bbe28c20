//! `StateBuffers`: a particle state held in GPU buffers of the solver's layout
//! (`shaders/shared/layout.wgsl`), borrowed, with what is needed to read them: the GPU
//! solver's own (`GpuSolver::render_source`, nothing copied) or an upload of a host state
//! (`render::Uploaded`). The renderer draws from it (it calls it its `Source`); the type
//! lives here, below the renderer, so that the solver hands its buffers down without
//! importing from above.

use glam::DVec3;

/// Borrowed buffers in the solver's layout and what is needed to read them.
pub struct StateBuffers<'a> {
    pub pos: &'a wgpu::Buffer,
    pub vel: &'a wgpu::Buffer,
    pub props: &'a wgpu::Buffer,
    pub flags: &'a wgpu::Buffer,
    pub temp: &'a wgpu::Buffer,
    /// The current contact slots, K_SLOTS per entry.
    pub slots: &'a wgpu::Buffer,
    /// `wall_slots_per_particle` per entry.
    pub wall_slots: &'a wgpu::Buffer,
    /// Entries in the buffers (active or not).
    pub n: u32,
    /// The heap drawn (`Props::heap`; a batch's solver holds several, a state alone one).
    pub heap: u32,
    /// One more than the largest particle id.
    pub id_count: u32,
    /// Position unit (m) and the world point of position 0.
    pub unit_m: f64,
    pub origin: DVec3,
    pub wall_slots_per_particle: u32,
    /// Simulated time of the state (s).
    pub time_s: f64,
    /// Which walls act (the cylinder is inactive once released).
    pub wall_active: Vec<bool>,
    /// How far a lifting cylinder has risen (m): `physics::walls::scene_cylinder_lift_m`.
    pub lift_m: f64,
}
