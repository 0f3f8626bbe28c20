//! The fill: a seeded random loose packing without overlaps (random sequential addition),
//! or a jittered simple-cubic lattice, in the cylinder or a box (SPEC section 2, step 1).

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::scene::{FillParams, FillRegion, Packing, SimParams};

/// Centres and radii of the fill, in a deterministic order (by height, then draw order).
pub fn generate(p: &SimParams, f: &FillParams) -> Result<Vec<(DVec3, f64)>, String> {
    let mut rng = ChaCha8Rng::seed_from_u64(f.seed);
    let [dlo, dhi] = p.materials[f.material].diameter_m;
    let mut radii: Vec<f64> = (0..f.count)
        .map(|_| {
            if dhi > dlo {
                0.5 * rng.gen_range(dlo..=dhi)
            } else {
                0.5 * dlo
            }
        })
        .collect();
    let r_max = 0.5 * dhi;
    let gap = 1.02;
    // Horizontal cross-section: where centres may go.
    let (area, min_z) = match &f.region {
        FillRegion::Cylinder { centre, radius } => {
            (std::f64::consts::PI * (radius - r_max).powi(2), centre[2])
        }
        FillRegion::Box { min, max } => (
            (max[0] - min[0] - 2.0 * r_max) * (max[1] - min[1] - 2.0 * r_max),
            min[2],
        ),
    };
    if area <= 0.0 {
        return Err("the fill region is narrower than one particle".into());
    }
    let inside = |q: DVec3, r: f64| -> bool {
        match &f.region {
            FillRegion::Cylinder { centre, radius } => {
                let dx = q.x - centre[0];
                let dy = q.y - centre[1];
                (dx * dx + dy * dy).sqrt() <= radius - r * gap
            }
            FillRegion::Box { min, max } => {
                (0..2).all(|k| q[k] >= min[k] + r * gap && q[k] <= max[k] - r * gap)
            }
        }
    };
    let sample_xy = |rng: &mut ChaCha8Rng| -> (f64, f64) {
        match &f.region {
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
        }
    };
    let vol: f64 = radii
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
        .sum();

    let mut out: Vec<(DVec3, f64)> = Vec::with_capacity(f.count);
    match f.packing {
        Packing::Lattice => {
            // Touching neighbours (overlap 1e-4 d): a dense packing with contacts at once.
            let a = 2.0 * r_max * (1.0 - 1e-4);
            let mut z = min_z + r_max;
            let (lo, hi) = match &f.region {
                FillRegion::Cylinder { centre, radius } => (
                    [centre[0] - radius, centre[1] - radius],
                    [centre[0] + radius, centre[1] + radius],
                ),
                FillRegion::Box { min, max } => ([min[0], min[1]], [max[0], max[1]]),
            };
            let mut layer = Vec::new();
            let mut y = lo[1] + r_max * gap;
            while y <= hi[1] {
                let mut x = lo[0] + r_max * gap;
                while x <= hi[0] {
                    if inside(DVec3::new(x, y, 0.0), r_max) {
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
            'outer: loop {
                for &(x, y) in &layer {
                    if out.len() == f.count {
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
        }
        Packing::Loose => {
            // Random sequential addition, bottom up in slabs, with a cell grid for overlaps.
            radii.sort_by(|a, b| b.partial_cmp(a).unwrap());
            let height = vol / (f.loose_packing_fraction * area);
            let cell = 2.0 * r_max * gap;
            let mut grid: std::collections::HashMap<(i64, i64, i64), Vec<usize>> =
                Default::default();
            let key = |q: DVec3| {
                (
                    (q.x / cell).floor() as i64,
                    (q.y / cell).floor() as i64,
                    (q.z / cell).floor() as i64,
                )
            };
            let mut top = min_z + r_max * gap + height;
            for &r in &radii {
                let mut tries = 0usize;
                loop {
                    tries += 1;
                    if tries.is_multiple_of(2000) {
                        top += r_max; // too crowded: let the column grow
                    }
                    let (x, y) = sample_xy(&mut rng);
                    let z = rng.gen_range(min_z + r * gap..=top);
                    let q = DVec3::new(x, y, z);
                    if !inside(q, r) {
                        continue;
                    }
                    let k = key(q);
                    let mut ok = true;
                    'check: for dz in -1..=1 {
                        for dy in -1..=1 {
                            for dx in -1..=1 {
                                if let Some(v) = grid.get(&(k.0 + dx, k.1 + dy, k.2 + dz)) {
                                    for &j in v {
                                        let (pj, rj) = out[j];
                                        if (pj - q).length() < (r + rj) * gap {
                                            ok = false;
                                            break 'check;
                                        }
                                    }
                                }
                            }
                        }
                    }
                    if ok {
                        grid.entry(k).or_default().push(out.len());
                        out.push((q, r));
                        break;
                    }
                    if tries > 1_000_000 {
                        return Err("could not place the fill without overlaps".into());
                    }
                }
            }
            // Creation order: bottom up, so ids read as layers.
            out.sort_by(|a, b| a.0.z.partial_cmp(&b.0.z).unwrap());
        }
    }
    Ok(out)
}
