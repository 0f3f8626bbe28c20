//! The fill: a seeded random loose packing without overlaps (random sequential addition),
//! or a jittered simple-cubic lattice, in the cylinder or a box (docs/procedure.md 1, step 1).

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::scene::{FillParams, FillRegion, Packing, SimParams};

/// Centres are kept this factor of a radius off the region's walls and each other.
const GAP: f64 = 1.02;
/// Random placements tried for one particle of a loose fill before it gives up.
const MAX_TRIES: usize = 1_000_000;
/// The most lattice sites a layer of a lattice fill may have (a layer is laid out whole).
const MAX_LAYER_SITES: f64 = 1e8;

/// Centres and radii of the fill, in a deterministic order (by height, then draw order).
pub fn generate(p: &SimParams, f: &FillParams) -> Result<Vec<(DVec3, f64)>, String> {
    let mut rng = ChaCha8Rng::seed_from_u64(f.seed);
    let [dlo, dhi] = p.materials[f.material].diameter_m;
    let radii: Vec<f64> = (0..f.count)
        .map(|_| {
            if dhi > dlo {
                0.5 * rng.gen_range(dlo..=dhi)
            } else {
                0.5 * dlo
            }
        })
        .collect();
    let region = Region {
        region: &f.region,
        r_max: 0.5 * dhi,
    };
    if region.area() <= 0.0 {
        return Err("the fill region is narrower than one particle".into());
    }
    match f.packing {
        Packing::Lattice => lattice(&region, &radii, &mut rng),
        Packing::Loose => loose(&region, radii, f.loose_packing_fraction, &mut rng),
    }
}

/// The fill region for particles of largest radius `r_max`.
struct Region<'a> {
    region: &'a FillRegion,
    r_max: f64,
}

impl Region<'_> {
    /// The horizontal cross-section where centres may go, m^2.
    fn area(&self) -> f64 {
        let r_max = self.r_max;
        match self.region {
            FillRegion::Cylinder { radius, .. } => std::f64::consts::PI * (radius - r_max).powi(2),
            FillRegion::Box { min, max } => {
                (max[0] - min[0] - 2.0 * r_max) * (max[1] - min[1] - 2.0 * r_max)
            }
            FillRegion::Drum {
                radius,
                half_length,
                ..
            } => 4.0 * (radius - r_max) * (half_length - r_max),
        }
    }

    /// The floor of the region, m.
    fn min_z(&self) -> f64 {
        match self.region {
            FillRegion::Cylinder { centre, .. } => centre[2],
            FillRegion::Box { min, .. } => min[2],
            FillRegion::Drum { centre, radius, .. } => centre[2] - radius,
        }
    }

    /// A sphere of radius `r` at `q` is inside the walls (with the gap): horizontally for a
    /// cylinder or a box (the column's height is the generator's), wholly for a drum.
    fn inside(&self, q: DVec3, r: f64) -> bool {
        match self.region {
            FillRegion::Cylinder { centre, radius } => {
                let dx = q.x - centre[0];
                let dy = q.y - centre[1];
                (dx * dx + dy * dy).sqrt() <= radius - r * GAP
            }
            FillRegion::Box { min, max } => {
                (0..2).all(|k| q[k] >= min[k] + r * GAP && q[k] <= max[k] - r * GAP)
            }
            FillRegion::Drum {
                centre,
                radius,
                half_length,
            } => {
                let dx = q.x - centre[0];
                let dz = q.z - centre[2];
                (dx * dx + dz * dz).sqrt() <= radius - r * GAP
                    && (q.y - centre[1]).abs() <= half_length - r * GAP
            }
        }
    }

    /// A uniform horizontal position over the region's bounding shape.
    fn sample_xy(&self, rng: &mut ChaCha8Rng) -> (f64, f64) {
        match self.region {
            FillRegion::Cylinder { centre, radius } => loop {
                let x = rng.gen_range(-1.0..1.0);
                let y = rng.gen_range(-1.0..1.0);
                if x * x + y * y <= 1.0 {
                    return (centre[0] + x * radius, centre[1] + y * radius);
                }
            },
            FillRegion::Box { min, max } => {
                (rng.gen_range(min[0]..max[0]), rng.gen_range(min[1]..max[1]))
            }
            FillRegion::Drum { .. } => {
                let ([x0, y0], [x1, y1]) = self.bounds_xy();
                (rng.gen_range(x0..x1), rng.gen_range(y0..y1))
            }
        }
    }

    /// The horizontal bounding box, m.
    fn bounds_xy(&self) -> ([f64; 2], [f64; 2]) {
        match self.region {
            FillRegion::Cylinder { centre, radius } => (
                [centre[0] - radius, centre[1] - radius],
                [centre[0] + radius, centre[1] + radius],
            ),
            FillRegion::Box { min, max } => ([min[0], min[1]], [max[0], max[1]]),
            FillRegion::Drum {
                centre,
                radius,
                half_length,
            } => (
                [centre[0] - radius, centre[1] - half_length],
                [centre[0] + radius, centre[1] + half_length],
            ),
        }
    }
}

/// A jittered simple-cubic lattice of touching neighbours (overlap 1e-4 d): a dense
/// packing with contacts at once, layer by layer from the floor.
fn lattice(
    region: &Region,
    radii: &[f64],
    rng: &mut ChaCha8Rng,
) -> Result<Vec<(DVec3, f64)>, String> {
    let r_max = region.r_max;
    let a = 2.0 * r_max * (1.0 - 1e-4);
    let mut z = region.min_z() + r_max;
    let (lo, hi) = region.bounds_xy();
    let sites = ((hi[0] - lo[0]) / a + 1.0) * ((hi[1] - lo[1]) / a + 1.0);
    if sites.is_nan() || sites > MAX_LAYER_SITES {
        return Err(format!(
            "the fill region is {sites:.3e} particle sites wide (at most {MAX_LAYER_SITES:.0e} \
             a layer): a lattice fill this wide is not a heap; narrow the region"
        ));
    }
    let mut layer = Vec::new();
    let mut y = lo[1] + r_max * GAP;
    while y <= hi[1] {
        let mut x = lo[0] + r_max * GAP;
        while x <= hi[0] {
            if region.inside(DVec3::new(x, y, 0.0), r_max) {
                layer.push((x, y));
            }
            x += a;
        }
        y += a;
    }
    if layer.is_empty() {
        return Err("no lattice site fits in the fill region".into());
    }
    let jitter = 1e-4 * a;
    let mut out: Vec<(DVec3, f64)> = Vec::with_capacity(radii.len());
    'outer: loop {
        for &(x, y) in &layer {
            if out.len() == radii.len() {
                break 'outer;
            }
            let r = radii[out.len()];
            let q = DVec3::new(
                x + rng.gen_range(-jitter..=jitter),
                y + rng.gen_range(-jitter..=jitter),
                z,
            );
            out.push((q, r));
        }
        z += a;
    }
    Ok(out)
}

/// Random sequential addition, largest first, into a column of the loose packing
/// fraction's height (grown when too crowded), with a cell grid for the overlap test;
/// returned bottom up, so ids read as layers.
fn loose(
    region: &Region,
    mut radii: Vec<f64>,
    packing_fraction: f64,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<(DVec3, f64)>, String> {
    let r_max = region.r_max;
    let min_z = region.min_z();
    let vol: f64 = radii
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
        .sum();
    radii.sort_by(|a, b| b.partial_cmp(a).unwrap());
    let height = vol / (packing_fraction * region.area());
    let cell = 2.0 * r_max * GAP;
    let mut grid: std::collections::HashMap<(i64, i64, i64), Vec<usize>> = Default::default();
    let key = |q: DVec3| {
        (
            (q.x / cell).floor() as i64,
            (q.y / cell).floor() as i64,
            (q.z / cell).floor() as i64,
        )
    };
    let mut out: Vec<(DVec3, f64)> = Vec::with_capacity(radii.len());
    let mut top = min_z + r_max * GAP + height;
    for &r in &radii {
        let mut tries = 0usize;
        let mut fitted = 0usize;
        loop {
            tries += 1;
            // Before the region test: a region with no room for this radius (the walls'
            // gap, GAP r, wider than it) must end too.
            if tries > MAX_TRIES {
                let why = if fitted == 0 {
                    "no place in the region is far enough from its walls (2% of a radius)"
                } else {
                    "every place tried overlapped another particle"
                };
                return Err(format!(
                    "could not place the fill: {why} ({MAX_TRIES} tries for a particle of \
                     radius {r:.3e} m, {} placed)",
                    out.len()
                ));
            }
            if tries.is_multiple_of(2000) {
                top += r_max; // too crowded: let the column grow
            }
            let (x, y) = region.sample_xy(rng);
            let z = rng.gen_range(min_z + r * GAP..=top);
            let q = DVec3::new(x, y, z);
            if !region.inside(q, r) {
                continue;
            }
            fitted += 1;
            let k = key(q);
            let clear = (-1..=1).all(|dz| {
                (-1..=1).all(|dy| {
                    (-1..=1).all(|dx| {
                        grid.get(&(k.0 + dx, k.1 + dy, k.2 + dz)).is_none_or(|v| {
                            v.iter().all(|&j| {
                                let (pj, rj) = out[j];
                                (pj - q).length() >= (r + rj) * GAP
                            })
                        })
                    })
                })
            });
            if clear {
                grid.entry(k).or_default().push(out.len());
                out.push((q, r));
                break;
            }
        }
    }
    out.sort_by(|a, b| a.0.z.partial_cmp(&b.0.z).unwrap());
    Ok(out)
}
