//! A host state packed into the GPU layout (`layout.rs`, `shaders/shared/layout.wgsl`): one
//! packing, used by the GPU solver's upload of a CPU state (`GpuSolver::from_state`) and by
//! the renderer's upload of a checkpoint (`render::Uploaded`). Particles become entries
//! (fixed-point positions, f32 the rest), contact histories become slots (K_SLOTS per entry
//! in the order the contacts come, one slot per wall), and the scene's pair constants and
//! walls become their GPU structs.

use glam::DVec3;

use super::layout::*;
use crate::physics::{walls::cylinder_lift_m, Contact, Load, Particle};
use crate::scene::{SimParams, WallKind, WallParams};

/// A slot with no contact (`partner` u32::MAX ends a particle's list).
pub const EMPTY_SLOT: Slot = Slot {
    xi: [0.0; 3],
    partner: u32::MAX,
    mk: [0.0; 3],
    normal_n: 0.0,
};

/// The per-particle buffers' contents: `entries` entries, the first `parts.len()` the
/// particles in their order, any after them inactive and empty.
pub struct Packed {
    pub pos: Vec<[i32; 4]>,
    pub vel: Vec<[f32; 4]>,
    pub omega: Vec<[f32; 4]>,
    pub props: Vec<Props>,
    pub flags: Vec<u32>,
    pub temp: Vec<f32>,
    /// K_SLOTS per entry.
    pub slots: Vec<Slot>,
    /// `wall_stride` per entry (one per wall).
    pub wall_slots: Vec<Slot>,
    /// Wall slots per entry: the walls, at least one.
    pub wall_stride: usize,
    /// Entries that hold a particle (the first ones).
    pub particles: usize,
}

/// `v` and `w` as a GPU vec4.
fn vec4(v: DVec3, w: f64) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w as f32]
}

/// A contact history as a slot naming `partner`.
pub fn slot_of(c: &Contact, partner: u32) -> Slot {
    Slot {
        xi: [c.xi.x as f32, c.xi.y as f32, c.xi.z as f32],
        partner,
        mk: [c.mk.x as f32, c.mk.y as f32, c.mk.z as f32],
        normal_n: c.normal_n as f32,
    }
}

/// The constants of one particle; its heat capacity c_p m slowed by the scene's heat time
/// scale (0 for a material the scene lacks).
pub fn props_of(p: &Particle, params: &SimParams) -> Props {
    let cp = params
        .materials
        .get(p.material as usize)
        .map_or(0.0, |m| m.heat_capacity_j_kg_k);
    Props {
        radius: p.radius as f32,
        mass: p.mass as f32,
        inertia: p.inertia as f32,
        material: p.material,
        heat_capacity: (cp * p.mass / params.heat_time_scale) as f32,
        id: p.id,
        heap: 0,
        pad1: 0,
    }
}

impl Packed {
    /// The particles of a state in `entries` (at least `parts.len()`) entries, positions in
    /// the encoding `fixed`; no contacts yet.
    pub fn particles(
        parts: &[Particle],
        fixed: &FixedPoint,
        params: &SimParams,
        entries: usize,
    ) -> Self {
        let n = entries.max(parts.len());
        let wall_stride = params.walls.len().max(1);
        let mut p = Packed {
            pos: vec![[0; 4]; n],
            vel: vec![[0.0; 4]; n],
            omega: vec![[0.0; 4]; n],
            props: vec![bytemuck::Zeroable::zeroed(); n],
            flags: vec![0; n],
            temp: vec![0.0; n],
            slots: vec![EMPTY_SLOT; n * K_SLOTS as usize],
            wall_slots: vec![EMPTY_SLOT; n * wall_stride],
            wall_stride,
            particles: parts.len(),
        };
        for (i, q) in parts.iter().enumerate() {
            p.pos[i] = fixed.to_units(q.pos);
            p.vel[i] = vec4(q.vel, 0.0);
            p.omega[i] = vec4(q.omega, 0.0);
            p.props[i] = props_of(q, params);
            p.flags[i] = P_ACTIVE | if q.fixed { P_FIXED } else { 0 };
            p.temp[i] = q.temp as f32;
        }
        p
    }

    /// Another state's entries after these (a batch's next heap; same wall stride).
    pub fn append(&mut self, o: Packed) {
        debug_assert_eq!(self.wall_stride, o.wall_stride);
        self.pos.extend(o.pos);
        self.vel.extend(o.vel);
        self.omega.extend(o.omega);
        self.props.extend(o.props);
        self.flags.extend(o.flags);
        self.temp.extend(o.temp);
        self.slots.extend(o.slots);
        self.wall_slots.extend(o.wall_slots);
        self.particles += o.particles;
    }

    /// Put these entries into heap `h` of a domain: its positions shifted by `offset`
    /// units, its ids by `id_base` (in their props and in the slots that name them).
    pub fn into_heap(&mut self, h: u32, id_base: u32, offset: [i32; 3]) {
        for p in &mut self.pos {
            *p = super::heaps::shifted(*p, offset, 1);
        }
        for p in &mut self.props {
            p.id += id_base;
            p.heap = h;
        }
        for s in &mut self.slots {
            if s.partner != u32::MAX {
                s.partner += id_base;
            }
        }
    }

    /// The particle-particle histories (ids `a`, `b`), each in the slots of both: the
    /// contacts fill each entry's K_SLOTS in the order given (more are dropped). `index_of`
    /// maps an id to its entry (None: not in the state).
    pub fn add_contacts<'c>(
        &mut self,
        contacts: impl IntoIterator<Item = (u32, u32, &'c Contact)>,
        index_of: impl Fn(u32) -> Option<usize>,
    ) {
        let k = K_SLOTS as usize;
        let mut used = vec![0usize; self.pos.len()];
        for (a, b, c) in contacts {
            for (me, other) in [(a, b), (b, a)] {
                let Some(i) = index_of(me) else { continue };
                if used[i] < k {
                    self.slots[i * k + used[i]] = slot_of(c, other);
                    used[i] += 1;
                }
            }
        }
    }

    /// The wall histories, `wall_contacts[i]` those of entry i (partner: the wall).
    pub fn add_wall_contacts(&mut self, wall_contacts: &[Vec<Contact>]) {
        let nw = self.wall_stride;
        for (i, ws) in wall_contacts.iter().enumerate().take(self.particles) {
            for c in ws {
                if (c.partner as usize) < nw {
                    self.wall_slots[i * nw + c.partner as usize] = slot_of(c, c.partner);
                }
            }
        }
    }
}

/// The loads as the force (w: heat rate) and torque (w: largest overlap ratio) buffers.
pub fn loads(loads: &[Load]) -> (Vec<[f32; 4]>, Vec<[f32; 4]>) {
    let force = loads.iter().map(|l| vec4(l.force, l.heat_w)).collect();
    let torque = loads
        .iter()
        .map(|l| vec4(l.torque, l.max_overlap_ratio))
        .collect();
    (force, torque)
}

/// The constants of every material pair, in the scene's order.
pub fn pairs(params: &SimParams) -> Vec<PairGpu> {
    params.pairs.iter().map(PairGpu::from).collect()
}

/// The scene's walls with which of them act, at `time_s`: a cylinder the release started
/// lifting at `lift_start_s` is flagged lifting, its bottom raised by the lift law.
pub fn walls(
    params: &SimParams,
    wall_active: &[bool],
    lift_start_s: Option<f64>,
    time_s: f64,
    fixed: &FixedPoint,
) -> Vec<WallGpu> {
    let wall = |w: &WallParams, active: bool| {
        let mut flags = if active { W_ACTIVE } else { 0 };
        if w.temperature_k.is_some() {
            flags |= W_FIXED_T;
        }
        let t = w.temperature_k.unwrap_or(0.0) as f32;
        let (kind, point, normal, dims) = match w.kind {
            WallKind::Disk { centre, radius } => {
                (WALL_DISK, centre, [0.0; 4], [radius as f32, 0.0, t, 0.0])
            }
            WallKind::Cylinder {
                centre,
                radius,
                z_top,
                lift_speed,
            } => {
                // Lifting already (a restored state): where its bottom is now.
                let raised =
                    lift_start_s.map_or(0.0, |t0| cylinder_lift_m(lift_speed, time_s - t0));
                if lift_start_s.is_some() {
                    flags |= W_LIFTING;
                }
                let height = (z_top - centre[2]) as f32;
                let normal = [0.0, 0.0, 0.0, lift_speed as f32];
                (
                    WALL_CYLINDER,
                    centre,
                    normal,
                    [radius as f32, height, t, raised as f32],
                )
            }
            WallKind::Plane { point, normal } => {
                let n = [normal[0] as f32, normal[1] as f32, normal[2] as f32, 0.0];
                (WALL_PLANE, point, n, [0.0, 0.0, t, 0.0])
            }
            WallKind::Drum {
                centre,
                radius,
                half_length,
            } => (
                WALL_DRUM,
                centre,
                [0.0, 1.0, 0.0, 0.0],
                [radius as f32, half_length as f32, t, 0.0],
            ),
        };
        let (mut normal, mut dims, mut spin_up_s) = (normal, dims, 0.0);
        if let Some(spin) = &w.spin {
            // Turning already (a restored state): how long since the release.
            normal[3] = spin.omega_rad_s as f32;
            spin_up_s = spin.spin_up_s as f32;
            if let Some(t0) = lift_start_s {
                flags |= W_SPINNING;
                dims[3] = (time_s - t0) as f32;
            }
        }
        WallGpu {
            kind,
            material: w.material as u32,
            flags,
            spin_up_s,
            point: fixed.to_units(DVec3::from(point)),
            normal,
            dims,
        }
    };
    params
        .walls
        .iter()
        .zip(wall_active)
        .map(|(w, &active)| wall(w, active))
        .collect()
}
