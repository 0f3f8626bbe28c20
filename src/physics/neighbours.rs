//! Verlet neighbour list of half pairs with the contact history of each pair.
//!
//! Built from the cell grid with a skin: every pair (a, b) with a < b (indices are in id
//! order) whose surfaces are closer than `skin` gets a slot, owned by a. The list stays valid
//! until some particle has moved more than skin / 2 since the build (or particles were
//! removed); then it is rebuilt and each pair's history is carried over by id.
//!
//! Each slot is evaluated once per step (in parallel over slots); each particle then gathers
//! its slots, first those it owns (side a), then those where it is side b in owner order,
//! so every sum has a fixed order whatever the thread count.

use glam::DVec3;
use rayon::prelude::*;

use super::{grid::Grid, Contact, PairConsts, PairOut, Particle};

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
}

impl Neighbours {
    pub fn new(skin: f64) -> Self {
        Neighbours {
            skin,
            ..Default::default()
        }
    }

    /// Whether the list must be rebuilt for these particles.
    pub fn stale(&self, parts: &[Particle]) -> bool {
        if self.ref_ids.len() != parts.len() || self.start.len() != parts.len() + 1 {
            return true;
        }
        let lim2 = (0.5 * self.skin).powi(2);
        parts
            .iter()
            .zip(&self.ref_pos)
            .any(|(p, r)| (p.pos - *r).length_squared() > lim2)
    }

    /// Whether the list must be rebuilt for `n` particles of which the farthest moved
    /// sqrt(`max_disp2`) m since the build (the drift measures it).
    pub fn stale_after(&self, n: usize, max_disp2: f64) -> bool {
        self.ref_ids.len() != n
            || self.start.len() != n + 1
            || max_disp2 > (0.5 * self.skin).powi(2)
    }

    /// Particle i's position at the build (None when the list is not built for it).
    #[inline]
    pub fn reference(&self, i: usize) -> Option<&DVec3> {
        self.ref_pos.get(i)
    }

    /// Rebuild over `parts` with cells of at least `cell` (m), carrying histories by id; the
    /// search in parallel when `threads` > 1.
    pub fn rebuild(&mut self, parts: &[Particle], cell: f64, threads: usize) {
        let n = parts.len();
        let skin = self.skin;
        self.grid.build(parts.iter().map(|p| p.pos), n, cell + skin);
        let grid = &self.grid;
        let near = |i: usize| {
            let p = &parts[i];
            let mut v = Vec::new();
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
            v.sort_unstable();
            v
        };
        let c = super::step::chunk_len(n, threads, super::step::MIN_CHUNK_PARTICLES);
        let lists: Vec<Vec<u32>> = if c < n {
            (0..n).into_par_iter().with_min_len(c).map(near).collect()
        } else {
            (0..n).map(near).collect()
        };
        let total: usize = lists.iter().map(Vec::len).sum();
        let mut start = Vec::with_capacity(n + 1);
        let mut owner = Vec::with_capacity(total);
        let mut partner = Vec::with_capacity(total);
        let mut hist = Vec::with_capacity(total);
        let mut touching = Vec::with_capacity(total);
        start.push(0u32);
        for (i, l) in lists.iter().enumerate() {
            // The old slots of this owner, found by id.
            let old_range = self
                .ref_ids
                .binary_search(&parts[i].id)
                .ok()
                .map(|oi| self.start[oi] as usize..self.start[oi + 1] as usize);
            for &j in l {
                let bid = parts[j as usize].id;
                let old = old_range
                    .clone()
                    .and_then(|r| r.into_iter().find(|&s| self.hist[s].partner == bid));
                owner.push(i as u32);
                partner.push(j);
                match old {
                    Some(s) if self.touching[s] => {
                        hist.push(self.hist[s]);
                        touching.push(true);
                    }
                    _ => {
                        hist.push(Contact::empty(bid));
                        touching.push(false);
                    }
                }
            }
            start.push(owner.len() as u32);
        }
        // Reverse index: for each b, its slots in owner order.
        let mut rev_start = vec![0u32; n + 1];
        for &b in &partner {
            rev_start[b as usize + 1] += 1;
        }
        for i in 0..n {
            rev_start[i + 1] += rev_start[i];
        }
        let mut fill = rev_start[..n].to_vec();
        let mut rev_slot = vec![0u32; total];
        for (s, &b) in partner.iter().enumerate() {
            rev_slot[fill[b as usize] as usize] = s as u32;
            fill[b as usize] += 1;
        }
        self.start = start;
        self.owner = owner;
        self.partner = partner;
        self.hist = hist;
        self.touching = touching;
        self.out = vec![PairOut::default(); total];
        self.touch = vec![0; total];
        self.consts = self
            .owner
            .iter()
            .zip(&self.partner)
            .map(|(&a, &b)| PairConsts::of(&parts[a as usize], &parts[b as usize]))
            .collect();
        self.rev_start = rev_start;
        self.rev_slot = rev_slot;
        self.ref_pos = parts.iter().map(|p| p.pos).collect();
        self.ref_ids = parts.iter().map(|p| p.id).collect();
        self.builds += 1;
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
