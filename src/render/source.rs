//! The particle buffers a render reads: the GPU solver's own (no copy of the state), or an
//! upload of a checkpoint in the same layout (the CPU backend, `repose render`).

use glam::DVec3;
use wgpu::util::DeviceExt;

use crate::gpu::context::GpuContext;
use crate::gpu::layout::{FixedPoint, Props, Slot, K_SLOTS, P_ACTIVE, P_FIXED};
use crate::output::Checkpoint;
use crate::scene::{SimParams, WallKind};

/// Borrowed buffers in the solver's layout (shaders/shared/layout.wgsl) and what is needed
/// to read them.
pub struct Source<'a> {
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
    /// How far a lifting cylinder has risen (m).
    pub lift_m: f64,
}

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
    unit_m: f64,
    origin: DVec3,
    wall_slots_per_particle: u32,
    time_s: f64,
    wall_active: Vec<bool>,
    lift_m: f64,
}

const EMPTY_SLOT: Slot = Slot {
    xi: [0.0; 3],
    partner: u32::MAX,
    mk: [0.0; 3],
    normal_n: 0.0,
};

impl Uploaded {
    /// Upload the active particles of `c` with their contacts and the walls' state;
    /// `params` is its scene (the wall-slot stride, the cylinder's lift speed).
    pub fn new(ctx: &GpuContext, c: &Checkpoint, params: &SimParams) -> anyhow::Result<Self> {
        let n_walls = params.walls.len();
        let parts = &c.particles;
        // Buffers may not be empty: an empty state is one inactive entry.
        let n = parts.len().max(1);
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in parts {
            if !p.pos.is_finite() {
                anyhow::bail!("particle {} has a non-finite position", p.id);
            }
            lo = lo.min(p.pos);
            hi = hi.max(p.pos);
        }
        let (origin, half) = if parts.is_empty() {
            (DVec3::ZERO, 1.0)
        } else {
            (0.5 * (lo + hi), 0.5 * (hi - lo).max_element())
        };
        // The solver's encoding.
        let fixed = FixedPoint::new(origin, half);
        let unit_m = fixed.unit_m;
        let to_units = |x: DVec3| fixed.to_units(x);
        let mut pos = vec![[0i32; 4]; n];
        let mut vel = vec![[0f32; 4]; n];
        let mut props = vec![Props::zeroed(); n];
        let mut flags = vec![0u32; n];
        let mut temp = vec![0f32; n];
        let k = K_SLOTS as usize;
        let mut slots = vec![EMPTY_SLOT; n * k];
        let nw = n_walls.max(1);
        let mut wall_slots = vec![EMPTY_SLOT; n * nw];
        let mut index = std::collections::HashMap::new();
        for (i, p) in parts.iter().enumerate() {
            pos[i] = to_units(p.pos);
            vel[i] = [p.vel.x as f32, p.vel.y as f32, p.vel.z as f32, 0.0];
            props[i] = Props {
                radius: p.radius as f32,
                mass: p.mass as f32,
                inertia: p.inertia as f32,
                material: p.material,
                heat_capacity: 0.0,
                id: p.id,
                pad0: 0,
                pad1: 0,
            };
            flags[i] = P_ACTIVE | if p.fixed { P_FIXED } else { 0 };
            temp[i] = p.temp as f32;
            index.insert(p.id, i);
        }
        let slot = |partner: u32, normal_n: f64| Slot {
            partner,
            normal_n: normal_n as f32,
            ..EMPTY_SLOT
        };
        let mut used = vec![0usize; n];
        for (a, b, ct) in &c.contacts {
            for (me, other) in [(a, b), (b, a)] {
                if let Some(&i) = index.get(me) {
                    if used[i] < k {
                        slots[i * k + used[i]] = slot(*other, ct.normal_n);
                        used[i] += 1;
                    }
                }
            }
        }
        for (i, ws) in c.wall_contacts.iter().enumerate().take(parts.len()) {
            for w in ws {
                if (w.partner as usize) < nw {
                    wall_slots[i * nw + w.partner as usize] = slot(w.partner, w.normal_n);
                }
            }
        }
        let id_count = parts.iter().map(|p| p.id + 1).max().unwrap_or(1);
        let dev = &ctx.device;
        let make = |label: &str, bytes: &[u8]| {
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        Ok(Uploaded {
            pos: make("pos", bytemuck::cast_slice(&pos)),
            vel: make("vel", bytemuck::cast_slice(&vel)),
            props: make("props", bytemuck::cast_slice(&props)),
            flags: make("flags", bytemuck::cast_slice(&flags)),
            temp: make("temp", bytemuck::cast_slice(&temp)),
            slots: make("slots", bytemuck::cast_slice(&slots)),
            wall_slots: make("wall_slots", bytemuck::cast_slice(&wall_slots)),
            n: n as u32,
            id_count,
            unit_m,
            origin,
            wall_slots_per_particle: nw as u32,
            time_s: c.time_s,
            wall_active: c.wall_active.clone(),
            lift_m: lift_m(params, c.lift_start_s, c.time_s),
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
            id_count: self.id_count,
            unit_m: self.unit_m,
            origin: self.origin,
            wall_slots_per_particle: self.wall_slots_per_particle,
            time_s: self.time_s,
            wall_active: self.wall_active.clone(),
            lift_m: self.lift_m,
        }
    }
}

use bytemuck::Zeroable as _;

/// How far the scene's cylinder has risen at `time_s` when it started lifting at `start_s`.
pub fn lift_m(params: &SimParams, start_s: Option<f64>, time_s: f64) -> f64 {
    let speed = params
        .cylinder_wall
        .map_or(0.0, |w| match params.walls[w].kind {
            WallKind::Cylinder { lift_speed, .. } => lift_speed,
            _ => 0.0,
        });
    start_s.map_or(0.0, |t0| speed * (time_s - t0).max(0.0))
}
