//! Verlet neighbour list of half pairs with the contact history of each pair.
//!
//! Built from the cell grid with a skin: every pair (a, b) with a < b (indices are in id
//! order) whose surfaces are closer than `skin` gets a slot, owned by a. The list stays valid
//! until some particle has moved more than skin / 2 since the build; then it is rebuilt and
//! each pair's history is carried over by id. Particles removed leave the list with their
//! slots, without a rebuild.
//!
//! Each slot is evaluated once per step (in parallel over slots); each particle then gathers
//! its slots, first those it owns (side a), then those where it is side b in owner order,
//! so every sum has a fixed order whatever the thread count.

use glam::DVec3;
use rayon::prelude::*;

use super::{grid::Grid, larger, Contact, Load, PairConsts, PairOut, Particle};

#[derive(Default)]
pub struct Neighbours {
    /// Slots owned by particle a: start[a]..start[a+1].
    pub start: Vec<u32>,
    pub owner: Vec<u32>,
    pub partner: Vec<u32>,
    /// Pair history (canonical orientation); `partner` holds b's id.
    pub hist: Vec<Contact>,
    /// Whether the pair touched at the last evaluation.
    pub touching: Vec<bool>,
    /// This step's result per slot; +0.0 everywhere where the pair does not touch (the
    /// gather sums every slot).
    pub out: Vec<PairOut>,
    /// The pair's constants per slot (R*, m*, rolling inertia).
    pub consts: Vec<PairConsts>,
    /// Scratch of the pair pass, one entry per slot: the touching slots of each chunk.
    pub touch: Vec<u32>,
    /// Slots where particle b is side b: rev_slot[rev_start[b]..rev_start[b+1]].
    pub rev_start: Vec<u32>,
    pub rev_slot: Vec<u32>,
    /// Positions and ids at the build.
    ref_pos: Vec<DVec3>,
    ref_ids: Vec<u32>,
    pub skin: f64,
    pub builds: u64,
    grid: Grid,
    /// The previous build's owners, histories and touch flags while a build carries them
    /// over (their buffers come back for the next build: a build allocates nothing once
    /// the lists have reached their size), and the reverse index's fill counters.
    old_start: Vec<u32>,
    old_hist: Vec<Contact>,
    old_touching: Vec<bool>,
    fill: Vec<u32>,
    /// [`Neighbours::retain`]'s new index of each old particle.
    renumber: Vec<u32>,
}

impl Neighbours {
    pub fn new(skin: f64) -> Self {
        Neighbours {
            skin,
            ..Default::default()
        }
    }

    /// Whether the list must be rebuilt for `n` particles of which the farthest moved
    /// sqrt(`max_disp2`) m since the build (the drift measures it).
    pub fn stale(&self, n: usize, max_disp2: f64) -> bool {
        !self.built_for(n) || max_disp2 > (0.5 * self.skin).powi(2)
    }

    /// Whether the list was built (or retained) for `n` particles.
    pub fn built_for(&self, n: usize) -> bool {
        self.ref_ids.len() == n && self.start.len() == n + 1
    }

    /// Particle i's position at the build (None when the list is not built for it).
    #[inline]
    pub fn reference(&self, i: usize) -> Option<&DVec3> {
        self.ref_pos.get(i)
    }

    /// Rebuild over `parts` with cells of at least `cell` (m), carrying histories by id; the
    /// search in parallel when `threads` > 1 and the scene is large enough to split.
    pub fn rebuild(&mut self, parts: &[Particle], cell: f64, threads: usize) {
        let n = parts.len();
        let skin = self.skin;
        self.grid.build(parts.iter().map(|p| p.pos), n, cell + skin);
        // The old list aside, for the histories.
        std::mem::swap(&mut self.start, &mut self.old_start);
        std::mem::swap(&mut self.hist, &mut self.old_hist);
        std::mem::swap(&mut self.touching, &mut self.old_touching);
        // Search: particle i's partners j > i within the skin, in index order, appended to
        // `partner`; start[i + 1] where they end.
        let grid = &self.grid;
        let near = |i: usize, v: &mut Vec<u32>| {
            let p = &parts[i];
            let s0 = v.len();
            grid.for_each_near(i, |j| {
                if j <= i {
                    return;
                }
                let q = &parts[j];
                let reach = p.radius + q.radius + skin;
                if (p.pos - q.pos).length_squared() < reach * reach {
                    v.push(j as u32);
                }
            });
            v[s0..].sort_unstable();
        };
        self.start.clear();
        self.start.push(0);
        self.partner.clear();
        let c = super::step::chunk_len(n, threads, super::step::MIN_CHUNK_PARTICLES);
        if c < n {
            // Chunks of particles searched in parallel, then joined in order.
            let lists: Vec<(Vec<u32>, Vec<u32>)> = (0..n.div_ceil(c))
                .into_par_iter()
                .map(|k| {
                    let (mut v, mut ends) = (Vec::new(), Vec::with_capacity(c));
                    for i in k * c..((k + 1) * c).min(n) {
                        near(i, &mut v);
                        ends.push(v.len() as u32);
                    }
                    (v, ends)
                })
                .collect();
            for (v, ends) in lists {
                let base = self.partner.len() as u32;
                self.start.extend(ends.iter().map(|e| base + e));
                self.partner.extend_from_slice(&v);
            }
        } else {
            for i in 0..n {
                near(i, &mut self.partner);
                self.start.push(self.partner.len() as u32);
            }
        }
        // Histories carried over by id.
        self.owner.clear();
        self.hist.clear();
        self.touching.clear();
        for i in 0..n {
            // The old slots of this owner, found by id.
            let old_range = self
                .ref_ids
                .binary_search(&parts[i].id)
                .ok()
                .map(|oi| self.old_start[oi] as usize..self.old_start[oi + 1] as usize);
            for s in self.start[i] as usize..self.start[i + 1] as usize {
                let bid = parts[self.partner[s] as usize].id;
                let old = old_range
                    .clone()
                    .and_then(|mut r| r.find(|&o| self.old_hist[o].partner == bid));
                self.owner.push(i as u32);
                match old {
                    Some(o) if self.old_touching[o] => {
                        self.hist.push(self.old_hist[o]);
                        self.touching.push(true);
                    }
                    _ => {
                        self.hist.push(Contact::empty(bid));
                        self.touching.push(false);
                    }
                }
            }
        }
        self.index(n);
        self.consts.clear();
        self.consts.extend(
            self.owner
                .iter()
                .zip(&self.partner)
                .map(|(&a, &b)| PairConsts::of(&parts[a as usize], &parts[b as usize])),
        );
        self.ref_pos.clear();
        self.ref_pos.extend(parts.iter().map(|p| p.pos));
        self.ref_ids.clear();
        self.ref_ids.extend(parts.iter().map(|p| p.id));
        self.builds += 1;
    }

    /// Drop the particles `keep` says leave (the removal of fallen ones), with their slots,
    /// without a search: the other slots stay in their order with their histories, their
    /// particles renumbered, and the build's reference positions stay. The forces are a
    /// rebuild's to the bit: the touching pairs are in both lists in the same order, and a
    /// slot that does not touch adds +0.0 ([`Neighbours::sum_into`]). On the 160 mm heap,
    /// whose run-off drops 18,000 spheres a few at a time, a rebuild per removal was most of
    /// the rebuilds.
    pub fn retain(&mut self, keep: &[bool]) {
        let renumber = &mut self.renumber;
        renumber.clear();
        let mut next = 0u32;
        for &k in keep {
            renumber.push(next);
            next += k as u32;
        }
        std::mem::swap(&mut self.start, &mut self.old_start);
        self.start.clear();
        self.start.push(0);
        let mut w = 0;
        for (a, &k) in keep.iter().enumerate() {
            if !k {
                continue;
            }
            for s in self.old_start[a] as usize..self.old_start[a + 1] as usize {
                let b = self.partner[s] as usize;
                if keep[b] {
                    self.owner[w] = renumber[a];
                    self.partner[w] = renumber[b];
                    self.hist[w] = self.hist[s];
                    self.touching[w] = self.touching[s];
                    self.consts[w] = self.consts[s];
                    w += 1;
                }
            }
            self.start.push(w as u32);
        }
        self.owner.truncate(w);
        self.partner.truncate(w);
        self.hist.truncate(w);
        self.touching.truncate(w);
        self.consts.truncate(w);
        super::retain_by(&mut self.ref_pos, keep);
        super::retain_by(&mut self.ref_ids, keep);
        self.index(next as usize);
    }

    /// The reverse index over `n` particles (for each b, its slots in owner order) and the
    /// pair pass's per-slot buffers sized to the slots.
    fn index(&mut self, n: usize) {
        let total = self.partner.len();
        self.rev_start.clear();
        self.rev_start.resize(n + 1, 0);
        for &b in &self.partner {
            self.rev_start[b as usize + 1] += 1;
        }
        for i in 0..n {
            self.rev_start[i + 1] += self.rev_start[i];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.rev_start[..n]);
        self.rev_slot.clear();
        self.rev_slot.resize(total, 0);
        for (s, &b) in self.partner.iter().enumerate() {
            self.rev_slot[self.fill[b as usize] as usize] = s as u32;
            self.fill[b as usize] += 1;
        }
        self.out.clear();
        self.out.resize(total, PairOut::default());
        self.touch.clear();
        self.touch.resize(total, 0);
    }

    /// Add particle i's slots to `acc`: first those it owns (side a), then those where it
    /// is side b, in owner order; every slot, touching or not (one that does not touch
    /// holds +0.0 everywhere, and adding or subtracting +0.0 leaves every partial sum's bits
    /// as they are: none is -0.0, as they start at +0.0 or m g_z < 0 and rounding to
    /// nearest never makes -0.0 from a sum with a +0.0 in it). No branch to mispredict on
    /// half the slots.
    #[inline(always)]
    pub fn sum_into(&self, i: usize, acc: &mut Load) {
        for o in &self.out[self.start[i] as usize..self.start[i + 1] as usize] {
            acc.force += o.force_a;
            acc.torque += o.torque_a;
            acc.heat_w += o.heat_a;
            acc.max_overlap_ratio = larger(acc.max_overlap_ratio, o.overlap_ratio);
        }
        for &s in &self.rev_slot[self.rev_start[i] as usize..self.rev_start[i + 1] as usize] {
            let o = &self.out[s as usize];
            acc.force -= o.force_a;
            acc.torque += o.torque_b;
            acc.heat_w -= o.heat_a;
            acc.max_overlap_ratio = larger(acc.max_overlap_ratio, o.overlap_ratio);
        }
    }

    /// The touching contacts of particle i, each with the partner's id (for traces).
    pub fn contacts_of(&self, i: usize, parts: &[Particle]) -> Vec<Contact> {
        let mut v = Vec::new();
        for s in self.start[i] as usize..self.start[i + 1] as usize {
            if self.touching[s] {
                v.push(self.hist[s]);
            }
        }
        for &s in &self.rev_slot[self.rev_start[i] as usize..self.rev_start[i + 1] as usize] {
            let s = s as usize;
            if self.touching[s] {
                v.push(Contact {
                    partner: parts[self.owner[s] as usize].id,
                    ..self.hist[s]
                });
            }
        }
        v
    }

    /// Touching pairs as (id a, id b, history), a < b.
    pub fn pairs(&self, parts: &[Particle]) -> Vec<(u32, u32, Contact)> {
        (0..self.hist.len())
            .filter(|&s| self.touching[s])
            .map(|s| {
                (
                    parts[self.owner[s] as usize].id,
                    parts[self.partner[s] as usize].id,
                    self.hist[s],
                )
            })
            .collect()
    }
}
