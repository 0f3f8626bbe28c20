//! The step: velocity Verlet as a list of passes, and `advance`, which runs many steps with
//! two synchronisations a step.
//!
//! One step is, in order:
//! 1. `kick_drift`: half kick with the old loads, then drift; it notes the largest
//!    displacement since the neighbour build and whether any particle fell below the
//!    removal height (so neither needs a pass of its own);
//! 2. `remove` (only when one fell): particles below the removal height leave, counted;
//! 3. `neighbours` (only when stale or after a removal): the Verlet list rebuilt;
//! 4. `pairs`: every listed pair once (Hertz-Mindlin, EPSD rolling, conduction, history);
//! 5. `gather`: each particle sums its pairs in a fixed order, then its walls, then
//!    `kick_heat`: the second half kick and explicit Euler for temperature.
//!
//! `advance(n)` fuses pass 1 of the next step into pass 5 of this one: per particle the
//! same operations in the same order, so the same bits as `n` single steps, and a step
//! synchronises only twice (after `pairs` and after `gather`). With one thread
//! (`rayon::current_num_threads() == 1`) every pass is a plain loop and rayon is never
//! called; with more, each pass is split into chunks sized to the scene ([`chunk_len`]) and
//! the whole loop runs on a pool thread, so no pass hands work from an outside thread.
//! No result depends on the thread count: every sum runs in a fixed order within one
//! element, and the reductions across chunks are maxima and ors.

use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use super::pair4::{self, PairsIn, Slots};
use super::{larger, pair, wall_pair, walls, Contact, Load, Particle, Solver, StepError};
use crate::scene::SimParams;

/// A pass gives each thread this many chunks (some balance for uneven work) ...
const CHUNKS_PER_THREAD: usize = 2;
/// ... of at least this many particles (kick-drift, gather: some 50-100 ns each) ...
pub const MIN_CHUNK_PARTICLES: usize = 128;
/// ... or pair slots (half of them touching: some 30-60 ns each). Below that a chunk's
/// work (5-10 us) does not pay for handing it to another thread; measured on the 2-core
/// VM, the study heap at dt 5e-6 s on 2 threads (bench/liggghts/heap.toml), back to back:
/// 128 / 256 ran 4-7% faster than 256 / 512 and 64 / 128, 10-15% faster than 32 / 64.
const MIN_CHUNK_SLOTS: usize = 256;

/// Elements per chunk for a pass over `len` elements on `threads` threads, chunks of at
/// least `min` elements: `len` itself (the pass runs as one plain loop on the calling
/// thread) when one chunk covers it.
pub fn chunk_len(len: usize, threads: usize, min: usize) -> usize {
    let chunks = (CHUNKS_PER_THREAD * threads).min(len / min.max(1));
    if chunks <= 1 {
        return len.max(1);
    }
    len.div_ceil(chunks)
}

/// What the drift found: the largest squared displacement since the neighbour build (m^2),
/// the largest squared move of this drift (m^2), and whether a particle fell below the
/// removal height.
#[derive(Clone, Copy, Debug, Default)]
struct Moved {
    max_disp2: f64,
    max_step2: f64,
    fell: bool,
}

impl Moved {
    fn merge(self, o: Moved) -> Moved {
        Moved {
            max_disp2: larger(self.max_disp2, o.max_disp2),
            max_step2: larger(self.max_step2, o.max_step2),
            fell: self.fell || o.fell,
        }
    }
}

/// What follows the gather of a particle's loads.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Then {
    /// Nothing: the loads at t = 0 (springs not kept).
    Nothing,
    /// The second half kick (pass 5).
    Kick,
    /// The second half kick, then pass 1 of the next step.
    KickDrift,
}

/// Half a kick of load `l` on `p`: (dt/2 F/m, dt/2 T/I). The gather's second half kick and
/// the fused next first half kick use the same load, so it is computed once for both.
#[inline(always)]
fn half_kick(p: &Particle, l: &Load, dt: f64) -> (DVec3, DVec3) {
    (0.5 * dt * l.force / p.mass, 0.5 * dt * l.torque / p.inertia)
}

/// Pass 1 for one particle, given its half kick `(dv, dw)`: v += dv, w += dw, x += v dt.
#[inline]
fn kick_drift_one(
    p: &mut Particle,
    (dv, dw): (DVec3, DVec3),
    dt: f64,
    reference: Option<&DVec3>,
    zmin: f64,
) -> Moved {
    let mut step = DVec3::ZERO;
    if !p.fixed {
        p.vel += dv;
        p.omega += dw;
        step = p.vel * dt;
        p.pos += step;
    }
    Moved {
        max_disp2: reference.map_or(f64::INFINITY, |r| (p.pos - *r).length_squared()),
        max_step2: step.length_squared(),
        fell: p.pos.z < zmin,
    }
}

/// Pass 5's kick for one particle, given its half kick `(dv, dw)`: explicit Euler for
/// temperature (heat on only), then the second half kick. Returns false when the new
/// temperature left `range` (the explicit update past its limit).
#[inline]
fn kick_heat_one(
    p: &mut Particle,
    l: &Load,
    (dv, dw): (DVec3, DVec3),
    dt: f64,
    heat: bool,
    cp: &[f64],
    range: (f64, f64),
) -> bool {
    let mut inside = true;
    if heat {
        p.temp += dt * l.heat_w / (cp[p.material as usize] * p.mass);
        inside = p.temp >= range.0 && p.temp <= range.1;
    }
    if !p.fixed {
        p.vel += dv;
        p.omega += dw;
    }
    inside
}

/// What pass 5 reads, shared by every chunk.
struct GatherIn<'a> {
    params: &'a SimParams,
    nb: &'a super::neighbours::Neighbours,
    old_w: &'a [Vec<Contact>],
    wall_active: &'a [bool],
    lift_dt: Option<f64>,
    gravity: DVec3,
    dt: f64,
    cp: &'a [f64],
    temp_range: (f64, f64),
    zmin: f64,
    then: Then,
}

/// What pass 5 found: the largest overlap ratio (infinite for a non-finite state), what the
/// drift found, and the first particle whose temperature left the range.
#[derive(Clone, Copy, Debug, Default)]
struct Gathered {
    ratio: f64,
    moved: Moved,
    heat_escape: Option<usize>,
}

impl Gathered {
    fn merge(self, o: Gathered) -> Gathered {
        Gathered {
            ratio: larger(self.ratio, o.ratio),
            moved: self.moved.merge(o.moved),
            heat_escape: match (self.heat_escape, o.heat_escape) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            },
        }
    }
}

/// Pass 5 over the particles `base..base + parts.len()`: loads, wall histories, then (as
/// `then` says) the kicks and the next drift.
fn gather_chunk(
    g: &GatherIn,
    base: usize,
    parts: &mut [Particle],
    loads: &mut [Load],
    next_w: &mut [Vec<Contact>],
) -> Gathered {
    let nb = g.nb;
    let params = g.params;
    let mut max_ratio: f64 = 0.0;
    let mut moved = Moved::default();
    let mut heat_escape = None;
    for (k, ((p, load), next_w)) in parts.iter_mut().zip(loads).zip(next_w).enumerate() {
        let i = base + k;
        let mut acc = Load {
            force: p.mass * g.gravity,
            ..Load::default()
        };
        nb.sum_into(i, &mut acc);
        next_w.clear();
        for (w, wall) in params.walls.iter().enumerate() {
            if !g.wall_active[w] {
                continue;
            }
            let Some(hit) = walls::wall_contact(wall, p.pos, p.radius, g.lift_dt) else {
                continue;
            };
            let prev = g.old_w[i].iter().find(|c| c.partner == w as u32);
            let (out, hist) = wall_pair(params, p, w, &hit, prev, g.dt);
            acc.force += out.force_a;
            acc.torque += out.torque_a;
            acc.heat_w += out.heat_a;
            acc.max_overlap_ratio = larger(acc.max_overlap_ratio, out.overlap_ratio);
            next_w.push(hist);
        }
        // A non-finite state shows as an infinite overlap ratio, so the check after the
        // step needs no pass of its own over the particles.
        if !(p.pos.is_finite() && acc.force.is_finite() && acc.torque.is_finite()) {
            acc.max_overlap_ratio = f64::INFINITY;
        }
        max_ratio = larger(max_ratio, acc.max_overlap_ratio);
        *load = acc;
        if g.then != Then::Nothing {
            let kick = half_kick(p, load, g.dt);
            let inside = kick_heat_one(p, load, kick, g.dt, params.heat, g.cp, g.temp_range);
            if !inside && heat_escape.is_none() {
                heat_escape = Some(i);
            }
            if g.then == Then::KickDrift {
                moved = moved.merge(kick_drift_one(p, kick, g.dt, nb.reference(i), g.zmin));
            }
        }
    }
    Gathered {
        ratio: max_ratio,
        moved,
        heat_escape,
    }
}

/// Pass 4 over the slots `base..base + hist.len()`: each listed pair once, its history
/// updated (canonical orientation: lower id = a). First every slot is tested for touch and
/// the touching ones noted in order in `touch` (the chunk's own part of a scratch list;
/// half the slots touch, so a branch on it would mispredict every other slot), then the
/// contact law runs on those alone.
fn pairs_chunk(
    g: &PairsIn,
    base: usize,
    hist: &mut [Contact],
    touching: &mut [bool],
    out: &mut [super::PairOut],
    touch: &mut [u32],
) {
    let (params, parts, dt) = (g.params, g.parts, g.dt);
    let owner = &g.owner[base..base + hist.len()];
    let partner = &g.partner[base..base + hist.len()];
    let consts = &g.consts[base..base + hist.len()];
    let mut m = 0;
    for (k, ((&a, &b), was)) in owner
        .iter()
        .zip(partner)
        .zip(touching.iter_mut())
        .enumerate()
    {
        let pa = &parts[a as usize];
        let pb = &parts[b as usize];
        let reach = pa.radius + pb.radius;
        // `>=`, not `<`: a NaN distance counts as touching, so the law sees it and the
        // blow-up check stops the run.
        let apart = (pa.pos - pb.pos).length_squared() >= reach * reach;
        let now = !apart;
        // `&`, not `&&`: one branch on both, rarely taken (a contact ending), instead of a
        // branch on the flag's load and another on the distance.
        if *was & apart {
            hist[k] = Contact::empty(pb.id);
            *was = false;
            // The gather sums every slot: one that stops touching holds zeros.
            out[k] = super::PairOut::default();
        }
        touch[m] = k as u32;
        m += now as usize;
    }
    // Groups of four through the lane law, the rest (at most three) one by one: the same
    // bits either way.
    let mut slots = Slots {
        owner,
        partner,
        consts,
        hist,
        touching,
        out,
    };
    let grouped = pair4::pairs_grouped(g, &mut slots, &touch[..m]);
    let Slots {
        hist,
        touching,
        out,
        ..
    } = slots;
    for &k in &touch[grouped..m] {
        let k = k as usize;
        let pa = &parts[owner[k] as usize];
        let pb = &parts[partner[k] as usize];
        let h = &mut hist[k];
        let prev = if touching[k] { Some(&*h) } else { None };
        let (o, new) = pair(params, pa, pb, &consts[k], prev, dt);
        out[k] = o;
        *h = Contact {
            partner: pb.id,
            ..new
        };
        touching[k] = true;
    }
}

/// A pool thread's part of a multi-threaded `advance`: run the pool's pending work (the
/// passes' chunks) until the stepping thread is `done`, spinning while there is none. A
/// helper that lands on the stepping thread itself (`owner`) returns at once: it must not
/// wait there for the loop beneath it.
fn help_until(done: &AtomicBool, owner: Option<usize>) {
    if rayon::current_thread_index() == owner {
        return;
    }
    while !done.load(Ordering::Acquire) {
        match rayon::yield_now() {
            Some(rayon::Yield::Executed) => {}
            Some(rayon::Yield::Idle) => std::hint::spin_loop(),
            None => return,
        }
    }
}

/// The solver's thread count: the current rayon pool's.
fn threads() -> usize {
    rayon::current_num_threads()
}

impl Solver {
    /// Particles below this height leave (m; -inf without removal).
    fn removal_floor(&self) -> f64 {
        self.params.removal_z_m.unwrap_or(f64::NEG_INFINITY)
    }

    /// One velocity-Verlet step.
    pub fn step(&mut self) -> Result<(), StepError> {
        self.advance(1)
    }

    /// `steps` velocity-Verlet steps, two synchronisations each; stops at a blow-up (the
    /// state then is that of the failed step, drifted once more when steps followed it).
    pub fn advance(&mut self, steps: u64) -> Result<(), StepError> {
        if steps == 0 {
            return Ok(());
        }
        if self.params.heat {
            self.temp_range = self.temperature_range();
        }
        let t = threads();
        let n = self.particles.len();
        let slots = self.nb.hist.len();
        // One thread, or a scene too small to split (the passes would run as plain loops):
        // no pool at all.
        if t == 1
            || (chunk_len(n, t, MIN_CHUNK_PARTICLES) >= n
                && chunk_len(slots, t, MIN_CHUNK_SLOTS) >= slots)
        {
            return self.advance_here(steps);
        }
        // On a pool thread (hopping there once for the whole chunk, not once per pass),
        // with the pool's other threads kept hot for the chunk: each runs a helper that
        // takes the passes' chunks as they appear and spins (no sleep, no system call)
        // in between.
        let done = AtomicBool::new(false);
        let done = &done;
        rayon::scope(|scope| {
            let owner = rayon::current_thread_index();
            for _ in 1..t {
                scope.spawn(move |_| help_until(done, owner));
            }
            let r = self.advance_here(steps);
            done.store(true, Ordering::Release);
            r
        })
    }

    fn advance_here(&mut self, steps: u64) -> Result<(), StepError> {
        let dt = self.params.dt_s;
        let mut moved = self.kick_drift(dt);
        for k in 0..steps {
            // Before a removal could count a sphere that flew through a wall.
            self.check_moves(moved.max_step2)?;
            self.remove_and_rebuild(moved);
            self.pairs(dt);
            let then = if k + 1 < steps {
                Then::KickDrift
            } else {
                Then::Kick
            };
            moved = self.gather(then);
            self.peak_overlap_ratio = larger(self.peak_overlap_ratio, self.max_overlap_ratio);
            self.time_s += dt;
            self.steps += 1;
            self.check()?;
        }
        Ok(())
    }

    /// Pass 1 over every particle.
    fn kick_drift(&mut self, dt: f64) -> Moved {
        let zmin = self.removal_floor();
        let nb = &self.nb;
        let n = self.particles.len();
        let c = chunk_len(n, threads(), MIN_CHUNK_PARTICLES);
        let chunk = |base: usize, parts: &mut [Particle], loads: &[Load]| {
            parts
                .iter_mut()
                .zip(loads)
                .enumerate()
                .fold(Moved::default(), |m, (k, (p, l))| {
                    let kick = half_kick(p, l, dt);
                    m.merge(kick_drift_one(p, kick, dt, nb.reference(base + k), zmin))
                })
        };
        if c >= n {
            return chunk(0, &mut self.particles, &self.loads);
        }
        self.particles
            .par_chunks_mut(c)
            .zip(self.loads.par_chunks(c))
            .enumerate()
            .map(|(k, (p, l))| chunk(k * c, p, l))
            .reduce(Moved::default, Moved::merge)
    }

    /// Passes 2 and 3: removal when a particle fell (its slots leave the list), the
    /// neighbour rebuild when stale.
    fn remove_and_rebuild(&mut self, moved: Moved) {
        if moved.fell {
            self.remove_fallen();
        }
        if self.nb.stale(self.particles.len(), moved.max_disp2) {
            self.build_neighbours();
        }
    }

    /// Pass 2: particles below the removal height leave (order kept, counted; those whose
    /// centre is over the base disk can only have come through it, and are counted apart).
    fn remove_fallen(&mut self) {
        let Some(zmin) = self.params.removal_z_m else {
            return;
        };
        if let Some((c, r)) = self.params.base_disk() {
            self.lost_through_walls += self
                .particles
                .iter()
                .filter(|p| p.pos.z < zmin && (p.pos.x - c[0]).hypot(p.pos.y - c[1]) < r)
                .count();
        }
        let keep = &mut self.keep;
        keep.clear();
        keep.extend(self.particles.iter().map(|p| p.pos.z >= zmin));
        let before = self.particles.len();
        super::retain_by(&mut self.particles, keep);
        super::retain_by(&mut self.loads, keep);
        super::retain_by(&mut self.wall_contacts, keep);
        super::retain_by(&mut self.next_wall_contacts, keep);
        if self.nb.built_for(before) {
            self.nb.retain(keep);
        }
        self.removed += before - self.particles.len();
    }

    /// Pass 3, and the list at t = 0 and after a restore: the Verlet list built afresh
    /// (histories carried over by id).
    pub(super) fn build_neighbours(&mut self) {
        self.nb
            .rebuild(&self.particles, self.cell.max(1e-9), threads());
    }

    /// Pass 4 over every slot.
    fn pairs(&mut self, dt: f64) {
        let nb = &mut self.nb;
        let lists = (&nb.owner[..], &nb.partner[..], &nb.consts[..]);
        let g = PairsIn::new(&self.params, &self.particles, lists, dt);
        let c = chunk_len(nb.hist.len(), threads(), MIN_CHUNK_SLOTS);
        if c >= nb.hist.len() {
            pairs_chunk(
                &g,
                0,
                &mut nb.hist,
                &mut nb.touching,
                &mut nb.out,
                &mut nb.touch,
            );
            return;
        }
        nb.hist
            .par_chunks_mut(c)
            .zip(nb.touching.par_chunks_mut(c))
            .zip(nb.out.par_chunks_mut(c))
            .zip(nb.touch.par_chunks_mut(c))
            .enumerate()
            .for_each(|(k, (((h, t), o), i))| pairs_chunk(&g, k * c, h, t, o, i));
    }

    /// Pass 5 over every particle, then what `then` says; keeps the largest overlap ratio
    /// and returns what the drift found.
    fn gather(&mut self, then: Then) -> Moved {
        let dt = self.params.dt_s;
        let g = GatherIn {
            params: &self.params,
            nb: &self.nb,
            old_w: &self.wall_contacts,
            wall_active: &self.wall_active,
            lift_dt: self.lift_start_s.map(|t0| self.time_s + dt - t0),
            gravity: DVec3::from(self.params.gravity),
            dt,
            cp: &self.cp,
            temp_range: self.temp_range,
            zmin: self.removal_floor(),
            then,
        };
        let n = self.particles.len();
        let c = chunk_len(n, threads(), MIN_CHUNK_PARTICLES);
        let found = if c >= n {
            gather_chunk(
                &g,
                0,
                &mut self.particles,
                &mut self.loads,
                &mut self.next_wall_contacts,
            )
        } else {
            self.particles
                .par_chunks_mut(c)
                .zip(self.loads.par_chunks_mut(c))
                .zip(self.next_wall_contacts.par_chunks_mut(c))
                .enumerate()
                .map(|(k, ((p, l), w))| gather_chunk(&g, k * c, p, l, w))
                .reduce(Gathered::default, Gathered::merge)
        };
        self.max_overlap_ratio = found.ratio;
        self.heat_escape = found.heat_escape;
        if then != Then::Nothing {
            std::mem::swap(&mut self.wall_contacts, &mut self.next_wall_contacts);
        }
        found.moved
    }

    /// Passes 4 and 5 at t = 0 (or after a restore without loads): the loads for the first
    /// half kick; the springs are evaluated but not kept.
    pub(super) fn initial_loads(&mut self) {
        let saved = (
            self.nb.hist.clone(),
            self.nb.touching.clone(),
            self.nb.out.clone(),
        );
        self.pairs(self.params.dt_s);
        self.gather(Then::Nothing);
        (self.nb.hist, self.nb.touching, self.nb.out) = saved;
    }
}
