//! The particle buffers a render reads (`Source`, which is `gpu::StateBuffers`): the GPU
//! solver's own (no copy of the state), or an upload of a checkpoint in the same layout
//! (`Uploaded`: the CPU backend, `repose render`), packed by `gpu::packing` as the solver
//! packs its own.

use glam::DVec3;
use wgpu::util::DeviceExt;

use crate::gpu::context::GpuContext;
use crate::gpu::layout::FixedPoint;
use crate::gpu::packing::Packed;
use crate::output::Checkpoint;
use crate::physics::walls::scene_cylinder_lift_m;
use crate::scene::SimParams;

/// Borrowed buffers in the solver's layout (shaders/shared/layout.wgsl) and what is needed
/// to read them.
pub use crate::gpu::StateBuffers as Source;

/// A checkpoint uploaded into buffers of the solver's layout.
pub struct Uploaded {
    pos: wgpu::Buffer,
    vel: wgpu::Buffer,
    props: wgpu::Buffer,
    flags: wgpu::Buffer,
    temp: wgpu::Buffer,
    slots: wgpu::Buffer,
    wall_slots: wgpu::Buffer,
    n: u32,
    id_count: u32,
    fixed: FixedPoint,
    wall_slots_per_particle: u32,
    time_s: f64,
    wall_active: Vec<bool>,
    lift_m: f64,
}

/// The encoding of the particles' box (the solver's encoding, around the box's centre); the
/// positions are finite (`Checkpoint::check_fits`).
fn encoding(c: &Checkpoint) -> FixedPoint {
    let parts = &c.particles;
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in parts {
        lo = lo.min(p.pos);
        hi = hi.max(p.pos);
    }
    let (origin, half) = if parts.is_empty() {
        (DVec3::ZERO, 1.0)
    } else {
        (0.5 * (lo + hi), 0.5 * (hi - lo).max_element())
    };
    FixedPoint::new(origin, half)
}

impl Uploaded {
    /// Upload the active particles of `c` with their contacts and the walls' state;
    /// `params` is its scene (the wall-slot stride, the cylinder's lift speed).
    pub fn new(ctx: &GpuContext, c: &Checkpoint, params: &SimParams) -> anyhow::Result<Self> {
        c.check_fits(params)
            .map_err(|e| anyhow::anyhow!("checkpoint does not fit the scene: {e}"))?;
        let parts = &c.particles;
        let fixed = encoding(c);
        // Buffers may not be empty: an empty state is one inactive entry.
        let mut packed = Packed::particles(parts, &fixed, params, parts.len().max(1));
        let index: std::collections::HashMap<u32, usize> =
            parts.iter().enumerate().map(|(i, p)| (p.id, i)).collect();
        packed.add_contacts(c.contacts.iter().map(|(a, b, ct)| (*a, *b, ct)), |id| {
            index.get(&id).copied()
        });
        packed.add_wall_contacts(&c.wall_contacts);
        let dev = &ctx.device;
        let make = |label: &str, bytes: &[u8]| {
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        Ok(Uploaded {
            pos: make("pos", bytemuck::cast_slice(&packed.pos)),
            vel: make("vel", bytemuck::cast_slice(&packed.vel)),
            props: make("props", bytemuck::cast_slice(&packed.props)),
            flags: make("flags", bytemuck::cast_slice(&packed.flags)),
            temp: make("temp", bytemuck::cast_slice(&packed.temp)),
            slots: make("slots", bytemuck::cast_slice(&packed.slots)),
            wall_slots: make("wall_slots", bytemuck::cast_slice(&packed.wall_slots)),
            n: packed.pos.len() as u32,
            id_count: parts.iter().map(|p| p.id + 1).max().unwrap_or(1),
            fixed,
            wall_slots_per_particle: packed.wall_stride as u32,
            time_s: c.time_s,
            wall_active: c.wall_active.clone(),
            lift_m: scene_cylinder_lift_m(params, c.lift_start_s, c.time_s),
        })
    }

    pub fn source(&self) -> Source<'_> {
        Source {
            pos: &self.pos,
            vel: &self.vel,
            props: &self.props,
            flags: &self.flags,
            temp: &self.temp,
            slots: &self.slots,
            wall_slots: &self.wall_slots,
            n: self.n,
            heap: 0,
            id_count: self.id_count,
            unit_m: self.fixed.unit_m,
            origin: self.fixed.origin,
            wall_slots_per_particle: self.wall_slots_per_particle,
            time_s: self.time_s,
            wall_active: self.wall_active.clone(),
            lift_m: self.lift_m,
        }
    }
}
