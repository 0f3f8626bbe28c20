//! The CPU reference solver (rayon, f64): the executable spec of every GPU kernel.
//!
//! This module holds the state and the contact laws of one pair (`pair`, `wall_pair`);
//! `step` holds the step as its list of passes (kick-drift, removal, neighbours, pairs,
//! gather and kick) and `advance`, which runs them with two synchronisations a step.
//!
//! Forces of a pair are equal and opposite to the bit, and no sum depends on the thread
//! count: the same scene gives the same bits with any number of threads.

pub mod contact;
pub mod cost;
pub mod energy;
pub mod error;
pub mod fill;
pub mod grid;
pub mod heat;
#[cfg(target_arch = "x86_64")]
pub mod lanes;
pub mod law;
pub mod limits;
pub mod neighbours;
pub mod pair4;
pub mod real;
pub mod rolling;
pub mod step;
pub mod walls;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::scene::{SimParams, WallKind};
pub use error::{StepError, BLOW_UP_OVERLAP, MAX_STEP_RADII};
use law::{Geometry, Law, Side};

/// One particle's state and constants.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Particle {
    /// Stable id: creation order (explicit particles first, then the fill).
    pub id: u32,
    pub material: u32,
    pub fixed: bool,
    pub radius: f64,
    pub mass: f64,
    pub inertia: f64,
    pub pos: DVec3,
    pub vel: DVec3,
    pub omega: DVec3,
    pub temp: f64,
}

/// What acts on a particle this step.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct Load {
    pub force: DVec3,
    pub torque: DVec3,
    /// Net heat rate into the particle, W.
    pub heat_w: f64,
    /// Largest overlap / smaller radius over its contacts.
    pub max_overlap_ratio: f64,
}

impl Contact {
    /// A fresh history (no spring yet).
    pub fn empty(partner: u32) -> Self {
        Contact {
            partner,
            xi: DVec3::ZERO,
            mk: DVec3::ZERO,
            overlap_m: 0.0,
            normal_n: 0.0,
            tangential_n: 0.0,
        }
    }
}

/// History of one contact, kept from step to step. For a particle pair the springs are those
/// of the canonical orientation (lower id as side a), identical in both particles' lists.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Contact {
    /// Partner id (particle contacts) or wall index (wall contacts).
    pub partner: u32,
    /// Tangential spring, m.
    pub xi: DVec3,
    /// Rolling spring torque, N m.
    pub mk: DVec3,
    /// Last overlap (m), normal force magnitude (N), tangential force magnitude (N).
    pub overlap_m: f64,
    pub normal_n: f64,
    pub tangential_n: f64,
}

/// The solver: state, contact history and the walls' stage (cylinder present or released).
pub struct Solver {
    pub params: SimParams,
    pub particles: Vec<Particle>,
    pub loads: Vec<Load>,
    /// Particle pairs and their histories.
    pub nb: neighbours::Neighbours,
    /// Wall contact histories per particle.
    pub wall_contacts: Vec<Vec<Contact>>,
    next_wall_contacts: Vec<Vec<Contact>>,
    cell: f64,
    pub time_s: f64,
    pub steps: u64,
    /// Walls that take part (the cylinder drops out when released instantly).
    pub wall_active: Vec<bool>,
    /// When the release started lifting the cylinder or turning the drum.
    pub lift_start_s: Option<f64>,
    pub removed: usize,
    /// Of `removed`, those that left with their centre over the base disk: through it (the
    /// move-per-step check should make this 0), since the solver was made.
    pub lost_through_walls: usize,
    pub max_overlap_ratio: f64,
    /// The largest `max_overlap_ratio` of any step since the solver was made.
    pub peak_overlap_ratio: f64,
    /// Heat capacity per material, J/(kg K) (cached).
    cp: Vec<f64>,
    /// The removal's keep mask (kept: a removal allocates nothing).
    keep: Vec<bool>,
    /// The smallest radius at creation or restore, m.
    min_radius: f64,
    /// The range of the temperatures when `advance` began, the walls' included, K: a stable
    /// explicit heat update keeps every temperature inside it (`limits::HEAT_EXPLICIT_LIMIT`).
    temp_range: (f64, f64),
    /// The first particle (by index) whose temperature left `temp_range` in the last step.
    heat_escape: Option<usize>,
}

impl Solver {
    /// Create the particles (explicit, then the fill) and the initial loads.
    pub fn new(params: SimParams) -> Result<Self, String> {
        let mut inits: Vec<(DVec3, DVec3, DVec3, f64, usize, f64, bool)> = params
            .explicit
            .iter()
            .map(|p| {
                (
                    p.position.into(),
                    if p.fixed {
                        DVec3::ZERO
                    } else {
                        p.velocity.into()
                    },
                    if p.fixed { DVec3::ZERO } else { p.omega.into() },
                    p.radius,
                    p.material,
                    p.temperature_k,
                    p.fixed,
                )
            })
            .collect();
        if let Some(f) = &params.fill {
            for (q, r) in fill::generate(&params, f)? {
                inits.push((
                    q,
                    DVec3::ZERO,
                    DVec3::ZERO,
                    r,
                    f.material,
                    f.temperature_k,
                    false,
                ));
            }
        }
        let particles: Vec<Particle> = inits
            .iter()
            .enumerate()
            .map(|(i, &(pos, vel, omega, radius, m, temp, fixed))| {
                let rho = params.materials[m].density_kg_m3;
                let mass = rho * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
                Particle {
                    id: i as u32,
                    material: m as u32,
                    fixed,
                    radius,
                    mass,
                    inertia: limits::SPHERE_INERTIA * mass * radius * radius,
                    pos,
                    vel,
                    omega,
                    temp,
                }
            })
            .collect();
        let n = particles.len();
        let max_d = particles.iter().map(|p| 2.0 * p.radius).fold(0.0, f64::max);
        let cp = params
            .materials
            .iter()
            // Thermal time scaling: the capacity over the scale (x / 1 is x: unscaled runs
            // keep their bits).
            .map(|m| m.heat_capacity_j_kg_k / params.heat_time_scale)
            .collect();
        let skin = params.skin_m(max_d);
        let mut s = Solver {
            wall_active: vec![true; params.walls.len()],
            params,
            particles,
            loads: vec![Load::default(); n],
            nb: neighbours::Neighbours::new(skin),
            wall_contacts: vec![Vec::new(); n],
            next_wall_contacts: vec![Vec::new(); n],
            cell: max_d,
            time_s: 0.0,
            steps: 0,
            lift_start_s: None,
            removed: 0,
            lost_through_walls: 0,
            max_overlap_ratio: 0.0,
            peak_overlap_ratio: 0.0,
            cp,
            keep: Vec::new(),
            min_radius: 0.0,
            temp_range: (0.0, 0.0),
            heat_escape: None,
        };
        s.min_radius = s.smallest_radius();
        // Loads at t = 0 for the first half kick; the springs are not advanced.
        s.build_neighbours();
        s.initial_loads();
        Ok(s)
    }

    /// Continue from a saved state (a checkpoint's fields): particles, clock, walls and
    /// contact histories. Pairs are matched by id; unknown pairs start fresh.
    #[allow(clippy::too_many_arguments)]
    pub fn restore(
        &mut self,
        particles: Vec<Particle>,
        time_s: f64,
        steps: u64,
        removed: usize,
        wall_active: Vec<bool>,
        lift_start_s: Option<f64>,
        pairs: &[(u32, u32, Contact)],
        wall_contacts: Vec<Vec<Contact>>,
        loads: Option<Vec<Load>>,
    ) -> Result<(), String> {
        if wall_active.len() != self.params.walls.len() {
            return Err(format!(
                "the checkpoint has {} walls, the scene {}",
                wall_active.len(),
                self.params.walls.len()
            ));
        }
        if !particles.windows(2).all(|w| w[0].id < w[1].id) {
            return Err("checkpoint particles are not in id order".into());
        }
        let n = particles.len();
        self.particles = particles;
        self.min_radius = self.smallest_radius();
        self.time_s = time_s;
        self.steps = steps;
        self.removed = removed;
        self.wall_active = wall_active;
        self.lift_start_s = lift_start_s;
        self.wall_contacts = if wall_contacts.len() == n {
            wall_contacts
        } else {
            vec![Vec::new(); n]
        };
        self.next_wall_contacts = vec![Vec::new(); n];
        self.loads = vec![Load::default(); n];
        self.nb = neighbours::Neighbours::new(self.nb.skin);
        self.build_neighbours();
        let map: std::collections::HashMap<(u32, u32), Contact> =
            pairs.iter().map(|&(a, b, c)| ((a, b), c)).collect();
        for s in 0..self.nb.hist.len() {
            let a = self.particles[self.nb.owner[s] as usize].id;
            let b = self.particles[self.nb.partner[s] as usize].id;
            if let Some(c) = map.get(&(a, b)) {
                self.nb.hist[s] = *c;
                self.nb.touching[s] = true;
            }
        }
        match loads {
            Some(l) if l.len() == n => self.loads = l,
            _ => self.initial_loads(),
        }
        Ok(())
    }

    /// Conduct heat from now on, or stop (`physics.heat_stages`); no-op when the scene has
    /// heat off.
    pub fn set_heat(&mut self, on: bool) {
        self.params.heat = on;
    }

    /// The `release` stage: remove the cylinder at once or start lifting it, or start the
    /// drum turning (`lift_start_s` is when, for the lift and the spin-up alike).
    pub fn release(&mut self) {
        if self.params.drum.is_some() {
            self.lift_start_s = Some(self.time_s);
        }
        if let Some(c) = self.params.cylinder_wall {
            match self.params.walls[c].kind {
                WallKind::Cylinder { lift_speed, .. } if lift_speed > 0.0 => {
                    self.lift_start_s = Some(self.time_s)
                }
                _ => self.wall_active[c] = false,
            }
        }
    }

    fn smallest_radius(&self) -> f64 {
        self.particles
            .iter()
            .map(|p| p.radius)
            .fold(f64::INFINITY, f64::min)
    }

    /// The farthest a particle may move in one step, m ([`MAX_STEP_RADII`] of the smallest
    /// radius).
    pub fn max_step_m(&self) -> f64 {
        MAX_STEP_RADII * self.min_radius
    }

    /// Hertz contact duration of two of the smallest particles meeting at `v` m/s
    /// (docs/model.md 1.5).
    pub fn hertz_time_s(&self, v: f64) -> f64 {
        let Some(p) = self
            .particles
            .iter()
            .min_by(|a, b| a.radius.partial_cmp(&b.radius).unwrap())
        else {
            return f64::INFINITY;
        };
        let m = p.material as usize;
        let pp = self.params.pair(m, m);
        contact::hertz_impact(0.5 * p.mass, 0.5 * p.radius, pp.e_star, v).2
    }

    /// Kinetic energy, translation plus rotation, J (summed in index order).
    pub fn kinetic_energy(&self) -> f64 {
        self.particles
            .iter()
            .map(|p| {
                0.5 * p.mass * p.vel.length_squared() + 0.5 * p.inertia * p.omega.length_squared()
            })
            .sum()
    }

    /// Translational kinetic energy, J. The stillness test uses it: a sphere resting on the
    /// base may keep spinning about the contact normal (the model has no twisting
    /// resistance) without changing the heap.
    pub fn translational_kinetic_energy(&self) -> f64 {
        self.particles
            .iter()
            .map(|p| 0.5 * p.mass * p.vel.length_squared())
            .sum()
    }

    /// Sum of C_i T_i, J, with C_i over the thermal time scale (insulated systems conserve it).
    pub fn heat_content(&self) -> f64 {
        self.particles
            .iter()
            .map(|p| self.cp[p.material as usize] * p.mass * p.temp)
            .sum()
    }

    /// Total momentum, kg m/s.
    pub fn momentum(&self) -> DVec3 {
        self.particles.iter().map(|p| p.mass * p.vel).sum()
    }

    /// Number of particle-particle contacts (each counted once).
    pub fn pair_contact_count(&self) -> usize {
        self.nb.touching.iter().filter(|&&t| t).count()
    }

    /// The touching particle contacts of particle index i (partner = the other's id).
    pub fn contacts_of(&self, i: usize) -> Vec<Contact> {
        self.nb.contacts_of(i, &self.particles)
    }

    /// Index of the particle with this id (ids are sorted).
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.particles.binary_search_by_key(&id, |p| p.id).ok()
    }
}

/// The larger of `a` (never NaN: the maxima start at 0) and `b`, a NaN `b` ignored: what
/// `f64::max` gives there, in one `maxsd` instead of its NaN handling. Maxima do not depend
/// on the order they are taken in.
#[inline(always)]
pub(crate) fn larger(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

pub(crate) fn retain_by<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut k = keep.iter();
    v.retain(|_| *k.next().unwrap());
}

/// What a contact does to side a (and to b's spin).
#[derive(Clone, Copy, Debug, Default)]
pub struct PairOut {
    pub force_a: DVec3,
    pub torque_a: DVec3,
    pub torque_b: DVec3,
    /// Heat rate into a, W.
    pub heat_a: f64,
    pub overlap_ratio: f64,
}

/// What a particle pair keeps while it is listed (its spheres never change): the effective
/// radius R* (m) and mass m* (kg), and the rolling inertia 1/I_r = 1/(I_a + m_a R_a^2) +
/// 1/(I_b + m_b R_b^2) (kg m^2). The neighbour list holds one per slot, so a step divides
/// three times less per pair.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairConsts {
    pub r_star: f64,
    pub m_star: f64,
    pub i_r: f64,
}

impl PairConsts {
    #[inline(always)]
    pub fn of(a: &Particle, b: &Particle) -> Self {
        let ia = a.inertia + a.mass * a.radius * a.radius;
        let ib = b.inertia + b.mass * b.radius * b.radius;
        PairConsts {
            r_star: a.radius * b.radius / (a.radius + b.radius),
            m_star: a.mass * b.mass / (a.mass + b.mass),
            i_r: ia * ib / (ia + ib),
        }
    }
}

/// A particle pair in canonical orientation (a.id < b.id) with its constants `k`: forces,
/// torques, heat and the updated history (its `partner` field is left for the caller).
#[inline(always)]
pub fn pair(
    params: &SimParams,
    a: &Particle,
    b: &Particle,
    k: &PairConsts,
    prev: Option<&Contact>,
    dt: f64,
) -> (PairOut, Contact) {
    let pp = params.pair(a.material as usize, b.material as usize);
    let d = a.pos - b.pos;
    let dist = d.length();
    let n = d / dist;
    let delta = a.radius + b.radius - dist;
    let (r_star, m_star) = (k.r_star, k.m_star);
    let geom = Geometry {
        n,
        delta,
        r_star,
        m_star,
    };
    let sa = Side {
        vel: a.vel,
        omega: a.omega,
        lever: a.radius,
    };
    let sb = Side {
        vel: b.vel,
        omega: b.omega,
        lever: b.radius,
    };
    let (mut out, hist) = mechanics(params, pp, &geom, &sa, &sb, k.i_r, prev, dt);
    if params.heat {
        let h = heat::conductance(
            pp,
            params.heat_area,
            r_star,
            delta,
            heat::lens_radius2(a.radius, b.radius, dist),
        );
        out.heat_a = h * (b.temp - a.temp);
    }
    out.overlap_ratio = delta / a.radius.min(b.radius);
    (out, hist)
}

/// The mechanical part of a contact, shared by particle pairs and walls: the law
/// (`law::mechanics`) on one contact from its history `prev` (rolling inertia `i_r`), as
/// a [`PairOut`] and the updated history (`partner` left 0 for the caller).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn mechanics(
    params: &SimParams,
    pp: &crate::scene::PairParams,
    geom: &Geometry<DVec3>,
    sa: &Side<DVec3>,
    sb: &Side<DVec3>,
    i_r: f64,
    prev: Option<&Contact>,
    dt: f64,
) -> (PairOut, Contact) {
    let springs = prev.map_or((DVec3::ZERO, DVec3::ZERO), |c| (c.xi, c.mk));
    let m = law::mechanics(&Law::of(|f| f(pp), params), geom, sa, sb, i_r, springs, dt);
    (
        PairOut {
            force_a: m.force_a,
            torque_a: m.torque_a,
            torque_b: m.torque_b,
            heat_a: 0.0,
            overlap_ratio: 0.0,
        },
        Contact {
            partner: 0,
            xi: m.xi,
            mk: m.mk,
            overlap_m: geom.delta,
            normal_n: m.f_n.abs(),
            tangential_n: m.f_t.length(),
        },
    )
}

/// A particle against wall `w` (R_j, m_j -> inf; the wall does not spin).
#[inline(always)]
pub fn wall_pair(
    params: &SimParams,
    p: &Particle,
    w: usize,
    hit: &walls::WallHit,
    prev: Option<&Contact>,
    dt: f64,
) -> (PairOut, Contact) {
    let wall = &params.walls[w];
    let pp = params.pair(p.material as usize, wall.material);
    let geom = Geometry {
        n: hit.n,
        delta: hit.delta,
        r_star: p.radius,
        m_star: p.mass,
    };
    let sa = Side {
        vel: p.vel,
        omega: p.omega,
        lever: p.radius,
    };
    // A turning wall's own spin: the rolling law sees the sphere's spin relative to it.
    let sb = Side {
        vel: hit.wall_vel,
        omega: hit.wall_spin,
        lever: 0.0,
    };
    let i_r = p.inertia + p.mass * p.radius * p.radius;
    let (mut out, mut hist) = mechanics(params, pp, &geom, &sa, &sb, i_r, prev, dt);
    hist.partner = w as u32;
    if let (true, Some(tw)) = (params.heat, wall.temperature_k) {
        let lens2 = 2.0 * p.radius * hit.delta - hit.delta * hit.delta;
        out.heat_a =
            heat::conductance(pp, params.heat_area, p.radius, hit.delta, lens2) * (tw - p.temp);
    }
    out.overlap_ratio = hit.delta / p.radius;
    (out, hist)
}
