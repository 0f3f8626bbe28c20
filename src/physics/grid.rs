//! Cell-grid neighbour search, rebuilt every step by a counting sort.
//!
//! Cells are at least the largest diameter wide, so every contact partner of a particle lies
//! in its own or one of the 26 adjacent cells. Within a cell the particles are in index
//! order, so the search visits partners in an order that does not depend on threads.

use glam::DVec3;

#[derive(Default, Debug)]
pub struct Grid {
    origin: DVec3,
    inv_cell: f64,
    dims: [usize; 3],
    /// cell_start[c]..cell_start[c+1] index `sorted`.
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    cell_of: Vec<u32>,
    /// The counting sort's cursors (kept: a build allocates nothing once sized).
    fill: Vec<u32>,
}

impl Grid {
    /// Rebuild over `pos` with cells of edge at least `min_cell` (m).
    pub fn build(&mut self, pos: impl Iterator<Item = DVec3> + Clone, n: usize, min_cell: f64) {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in pos.clone() {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if n == 0 {
            lo = DVec3::ZERO;
            hi = DVec3::ZERO;
        }
        let ext = hi - lo;
        // Keep the cell count within a few times the particle count (a far-flung particle
        // must not blow up memory): grow the cell until it fits.
        let mut cell = min_cell;
        let budget = (8 * n).max(4096) as f64;
        loop {
            let c = (ext / cell).floor() + DVec3::ONE;
            if c.x * c.y * c.z <= budget {
                self.dims = [c.x as usize, c.y as usize, c.z as usize];
                break;
            }
            cell *= 1.25;
        }
        self.origin = lo;
        self.inv_cell = 1.0 / cell;
        let ncell = self.dims[0] * self.dims[1] * self.dims[2];
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        self.cell_of.clear();
        for p in pos {
            let c = self.cell_index(self.cell_coords(p));
            self.cell_of.push(c as u32);
            self.cell_start[c + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.sorted.clear();
        self.sorted.resize(n, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.cell_start[..ncell]);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.fill[c as usize];
            self.sorted[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    #[inline]
    fn cell_coords(&self, p: DVec3) -> [usize; 3] {
        let q = ((p - self.origin) * self.inv_cell).floor();
        [
            (q.x.max(0.0) as usize).min(self.dims[0] - 1),
            (q.y.max(0.0) as usize).min(self.dims[1] - 1),
            (q.z.max(0.0) as usize).min(self.dims[2] - 1),
        ]
    }

    #[inline]
    fn cell_index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Call `f(j)` for every particle j in the 27 cells around particle `i` (i included),
    /// in a fixed order.
    #[inline]
    pub fn for_each_near(&self, i: usize, mut f: impl FnMut(usize)) {
        let c = self.cell_of[i] as usize;
        let cx = c % self.dims[0];
        let cy = (c / self.dims[0]) % self.dims[1];
        let cz = c / (self.dims[0] * self.dims[1]);
        for z in cz.saturating_sub(1)..=(cz + 1).min(self.dims[2] - 1) {
            for y in cy.saturating_sub(1)..=(cy + 1).min(self.dims[1] - 1) {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let x0 = cx.saturating_sub(1);
                let x1 = (cx + 1).min(self.dims[0] - 1);
                // Adjacent x cells are contiguous in `sorted`.
                let s = self.cell_start[row + x0] as usize;
                let e = self.cell_start[row + x1 + 1] as usize;
                for &j in &self.sorted[s..e] {
                    f(j as usize);
                }
            }
        }
    }
}
