//! What comes back from the GPU: the scalars after a batch and the stop checks on them (the
//! CPU solver's errors: blow-up, too fast, slot overflow), and the whole state as a
//! checkpoint (active particles in id order, with their loads and contact histories).

use anyhow::{bail, Context as _};
use glam::DVec3;
use std::collections::HashMap;

use super::kernels::Kernel;
use super::layout::*;
use super::solver::GpuSolver;
use crate::output::Checkpoint;
use crate::physics::{walls::wall_contact, Contact, Load, Particle, StepError, BLOW_UP_OVERLAP};

/// The per-particle buffers copied to the host, as the GPU holds them (cell order).
struct HostCopy {
    pos: Vec<[i32; 4]>,
    frac: Vec<[f32; 4]>,
    vel: Vec<[f32; 4]>,
    omega: Vec<[f32; 4]>,
    force: Vec<[f32; 4]>,
    torque: Vec<[f32; 4]>,
    flags: Vec<u32>,
    temp: Vec<f32>,
    slots: Vec<Slot>,
    wall_slots: Vec<Slot>,
}

/// The state in the checkpoint's pieces.
#[derive(Default)]
struct HostState {
    particles: Vec<Particle>,
    loads: Vec<Load>,
    contacts: Vec<(u32, u32, Contact)>,
    wall_contacts: Vec<Vec<Contact>>,
}

fn dvec(v: [f32; 4]) -> DVec3 {
    DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
}

/// A slot as a contact history; the overlap and the tangential force are not kept (0).
fn contact(s: &Slot, partner: u32) -> Contact {
    Contact {
        partner,
        xi: DVec3::new(s.xi[0] as f64, s.xi[1] as f64, s.xi[2] as f64),
        mk: DVec3::new(s.mk[0] as f64, s.mk[1] as f64, s.mk[2] as f64),
        overlap_m: 0.0,
        normal_n: s.normal_n as f64,
        tangential_n: 0.0,
    }
}

impl GpuSolver {
    pub(super) fn read<T: bytemuck::Pod>(
        &self,
        b: &wgpu::Buffer,
        count: usize,
    ) -> anyhow::Result<Vec<T>> {
        let bytes = self
            .ctx
            .read_buffer(b, (count * std::mem::size_of::<T>()) as u64)?;
        Ok(bytemuck::cast_slice(&bytes).to_vec())
    }

    pub(super) fn read_scalars(&mut self) -> anyhow::Result<()> {
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &self.pipes.groups[self.parity], &[]);
            self.dispatch(&mut pass, Kernel::Reduce);
        }
        self.ctx.queue.submit([enc.finish()]);
        let bytes = self
            .ctx
            .read_buffer(&self.bufs.scalars, self.bufs.sizes.scalars)?;
        let all: &[Scalars] = bytemuck::cast_slice(&bytes);
        for (heap, s) in self.heaps.iter_mut().zip(all) {
            heap.last = *s;
        }
        Ok(())
    }

    /// Heap `h`'s stop, from its scalars: a list or slot overflow, a particle too fast, a
    /// blow-up (the CPU solver's messages, at the heap's own time).
    pub(super) fn check(&self, h: usize) -> anyhow::Result<()> {
        let heap = &self.heaps[h];
        let (params, time_s, steps) = (&heap.params, heap.time_s, heap.steps);
        let s = &heap.last;
        if s.status & STATUS_NB_OVERFLOW != 0 {
            bail!(
                "a particle had more than {NB_SLOTS} neighbours within the skin at t = {:.6} s: the GPU neighbour \
                 list overflowed; this happens with wide size distributions",
                time_s
            );
        }
        if s.status & STATUS_OVERFLOW != 0 {
            bail!(
                "a particle had more than {K_SLOTS} contacts (most: {}) at t = {:.6} s: the GPU contact slots overflowed; \
                 this happens with wide size distributions or large overlaps (check the time step)",
                s.max_contacts,
                time_s
            );
        }
        if s.status & STATUS_TOO_FAST != 0 {
            let limit = self.gp.cell_and_removal[3] as f64 * self.unit_m;
            let speed = s.too_fast_speed as f64;
            return Err(StepError::too_fast(params, time_s, steps, None, speed, limit).into());
        }
        let bad =
            s.status & STATUS_NONFINITE != 0 || !s.ke_trans.is_finite() || !s.ke_rot.is_finite();
        if bad || f64::from(s.max_overlap_ratio) > BLOW_UP_OVERLAP {
            let what = if bad {
                "a force or velocity is not finite".to_string()
            } else {
                format!(
                    "an overlap reached {:.0}% of a radius",
                    100.0 * s.max_overlap_ratio
                )
            };
            return Err(
                StepError::blow_up(params, time_s, steps, what, self.hertz_time_s(h, 1.0)).into(),
            );
        }
        Ok(())
    }

    /// How far the GPU has raised the scene's lifting cylinder (the wall buffer's own
    /// value, which integrate.wgsl raises by `cylinder_lift_m(speed, dt)` each step), m;
    /// None without a cylinder; heap `h`'s.
    pub fn cylinder_lift_m(&self, h: usize) -> anyhow::Result<Option<f64>> {
        let Some(c) = self.params.cylinder_wall else {
            return Ok(None);
        };
        let walls: Vec<WallGpu> = self.read(&self.bufs.walls, self.walls.len())?;
        Ok(Some(walls[h * self.params.walls.len() + c].dims[3] as f64))
    }

    fn host_copy(&self) -> anyhow::Result<HostCopy> {
        let n = self.gp.n as usize;
        let nw = self.params.walls.len().max(1);
        Ok(HostCopy {
            pos: self.read(&self.bufs.pos, n)?,
            frac: self.read(&self.bufs.pos_frac, n)?,
            vel: self.read(&self.bufs.vel, n)?,
            omega: self.read(&self.bufs.omega, n)?,
            force: self.read(&self.bufs.force, n)?,
            torque: self.read(&self.bufs.torque, n)?,
            flags: self.read(&self.bufs.flags, n)?,
            temp: self.read(&self.bufs.temp, n)?,
            slots: self.read(&self.bufs.slots[self.parity], n * K_SLOTS as usize)?,
            wall_slots: self.read(&self.bufs.wall_slots, n * nw)?,
        })
    }

    /// Heap `heap`'s active particles of a host copy in id order (the buffers are in cell
    /// order after a reorder), in its own frame and ids, with their loads and histories
    /// (overlaps and tangential forces not yet).
    fn host_state(&self, h: &HostCopy, heap: usize) -> HostState {
        let k = K_SLOTS as usize;
        let nw = self.params.walls.len().max(1);
        let (base, offset) = (self.heaps[heap].id_base, self.heaps[heap].offset);
        let mut s = HostState::default();
        let mut order: Vec<usize> = (0..self.gp.n as usize)
            .filter(|&i| h.flags[i] & P_ACTIVE != 0 && self.props[i].heap as usize == heap)
            .collect();
        order.sort_by_key(|&i| self.props[i].id);
        for i in order {
            let pr = &self.props[i];
            let id = pr.id - base;
            let p = super::heaps::shifted(h.pos[i], offset, -1);
            s.particles.push(Particle {
                id,
                material: pr.material,
                fixed: h.flags[i] & P_FIXED != 0,
                radius: pr.radius as f64,
                mass: pr.mass as f64,
                inertia: pr.inertia as f64,
                pos: self.origin
                    + (DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) + dvec(h.frac[i]))
                        * self.unit_m,
                vel: dvec(h.vel[i]),
                omega: dvec(h.omega[i]),
                temp: h.temp[i] as f64,
            });
            s.loads.push(Load {
                force: dvec(h.force[i]),
                torque: dvec(h.torque[i]),
                heat_w: h.force[i][3] as f64,
                max_overlap_ratio: h.torque[i][3] as f64,
            });
            for sl in &h.slots[i * k..(i + 1) * k] {
                if sl.partner == u32::MAX {
                    break;
                }
                if pr.id < sl.partner {
                    let partner = sl.partner - base;
                    s.contacts.push((id, partner, contact(sl, partner)));
                }
            }
            s.wall_contacts.push(
                h.wall_slots[i * nw..i * nw + self.params.walls.len()]
                    .iter()
                    .filter(|s| s.partner != u32::MAX)
                    .map(|s| contact(s, s.partner))
                    .collect(),
            );
        }
        s
    }

    /// The slots keep the springs and the normal force; the overlap comes from the
    /// positions and the tangential force from the spring, S_t |xi| (its damping part,
    /// which acts only while sticking, is not kept).
    fn restore_overlaps(&self, s: &mut HostState, params: &crate::scene::SimParams) {
        let index: HashMap<u32, usize> = s
            .particles
            .iter()
            .enumerate()
            .map(|(k, p)| (p.id, k))
            .collect();
        let shear = |pa: &Particle, mat_b: usize, r_star: f64, delta: f64, xi: DVec3| {
            let pp = params.pair(pa.material as usize, mat_b);
            8.0 * pp.g_star * (r_star * delta.max(0.0)).sqrt() * xi.length()
        };
        let particles = &s.particles;
        for (a, b, c) in s.contacts.iter_mut() {
            if let (Some(&i), Some(&j)) = (index.get(a), index.get(b)) {
                let (p, q) = (&particles[i], &particles[j]);
                c.overlap_m = p.radius + q.radius - (p.pos - q.pos).length();
                let r_star = p.radius * q.radius / (p.radius + q.radius);
                c.tangential_n = shear(p, q.material as usize, r_star, c.overlap_m, c.xi);
            }
        }
        for (p, ws) in particles.iter().zip(s.wall_contacts.iter_mut()) {
            for c in ws.iter_mut() {
                let w = &params.walls[c.partner as usize];
                if let Some(hit) = wall_contact(w, p.pos, p.radius, None) {
                    c.overlap_m = hit.delta;
                    c.tangential_n = shear(p, w.material, p.radius, hit.delta, c.xi);
                }
            }
        }
    }

    /// Heap `h`'s state on the host (active particles, in its own frame and id order), as a
    /// checkpoint (a run alone's is heap 0's).
    pub fn checkpoint(&self, h: usize, stage: &str) -> anyhow::Result<Checkpoint> {
        let heap = &self.heaps[h];
        let mut s = self.host_state(&self.host_copy()?, h);
        self.restore_overlaps(&mut s, &heap.params);
        Ok(Checkpoint {
            scene_name: heap.params.name.clone(),
            stage: stage.to_string(),
            time_s: heap.time_s,
            steps: heap.steps,
            removed: self.removed(h),
            wall_active: self.wall_active(h),
            lift_start_s: heap.lift_start_s,
            particles: s.particles,
            loads: s.loads,
            contacts: s.contacts,
            wall_contacts: s.wall_contacts,
            scene: None,
            non_finite: Vec::new(),
        })
    }

    /// Spheres [x, y, z, r] of heap `h`'s active particles (for the measurement).
    pub fn spheres(&self, h: usize) -> anyhow::Result<Vec<[f64; 4]>> {
        let c = self
            .checkpoint(h, "measure")
            .context("reading the state back")?;
        Ok(c.particles
            .iter()
            .map(|p| [p.pos.x, p.pos.y, p.pos.z, p.radius])
            .collect())
    }
}
