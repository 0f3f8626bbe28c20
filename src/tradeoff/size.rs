//! The size knobs, `heap_size` and `particle_size`: how big a heap must be for one run to
//! give one honest number. `heap_size` scales the base and the cylinder by a factor and the
//! fill's count by its square (the column in the cylinder keeps its height, so each heap
//! has the same shape of source; the study's scaled base), the particles unchanged.
//! `particle_size` coarse-grains: every fill particle's diameter times a factor, the count
//! over its cube (the same bulk in the same geometry), the time step at the reference's
//! fraction of the (new) Rayleigh time, and the lengths the scene gives in diameters (the
//! removal depth, the neighbour skin) scaled with it, and the cylinder taller by the factor
//! where the spheres are coarser (a loose fill of coarse spheres stands taller against its
//! wall; the heap is poured from the settled column). Both values are factors on the
//! reference's own, and the reference sits at 1.

use anyhow::Context as _;

use crate::scene::{Scene, SimParams};
use crate::sweep::{Parameter, Tied};

/// Factors on the base and cylinder diameters (the `heap_size` knob): on the study's
/// 40 mm heap, 60, 80, 120 and 160 mm (1,500 to 24,000 spheres).
pub const HEAP_SIZE_FACTORS: [f64; 4] = [1.5, 2.0, 3.0, 4.0];

/// Factors on the particle diameter (the `particle_size` knob): on the study's 4 mm
/// spheres, 2 to 8 mm (8 times to an eighth of the count).
pub const PARTICLE_SIZE_FACTORS: [f64; 4] = [0.5, 0.7, 1.4, 2.0];

fn parameter(path: String, values: Vec<f64>, with: Vec<Tied>, label: &str) -> Parameter {
    Parameter {
        path,
        also: vec![],
        values,
        with,
        label: Some(label.into()),
        display_factor: 1.0,
    }
}

/// `v` times each factor.
fn scaled(factors: &[f64], v: f64, power: i32) -> Vec<f64> {
    factors.iter().map(|f| f.powi(power) * v).collect()
}

/// A fill count for each factor: `n` times the factor to `power`, rounded, at least 1.
fn counts(factors: &[f64], n: usize, power: i32) -> Vec<f64> {
    scaled(factors, n as f64, power)
        .into_iter()
        .map(|c| c.round().max(1.0))
        .collect()
}

/// The `heap_size` knob: `base.radius_m` times each factor, the cylinder's radius (if the
/// scene gives one) with it and the fill's count (if given; a fill to a column height
/// keeps its height and so scales itself) times its square.
pub fn heap_size_parameter(sc: &Scene) -> anyhow::Result<Parameter> {
    let base = sc
        .base
        .as_ref()
        .context("the scene has no base: the heap_size knob scales the base and its fill")?;
    let fill = sc
        .fill
        .as_ref()
        .context("the scene has no fill: the heap_size knob scales the base and its fill")?;
    anyhow::ensure!(
        fill.box_m.is_none(),
        "the scene fills a box (fill.box_m): the heap_size knob scales the cylinder's fill"
    );
    let f = &HEAP_SIZE_FACTORS;
    let mut with = Vec::new();
    if let Some(r) = sc.cylinder.as_ref().and_then(|c| c.radius_m) {
        with.push(Tied {
            path: "cylinder.radius_m".into(),
            values: scaled(f, r, 1),
        });
    }
    if let Some(n) = fill.count {
        with.push(Tied {
            path: "fill.count".into(),
            values: counts(f, n, 2),
        });
    }
    Ok(parameter(
        "base.radius_m".into(),
        scaled(f, base.radius_m, 1),
        with,
        "base radius (m)",
    ))
}

/// The `particle_size` knob: the fill material's diameter times each factor, the count (if
/// given) over its cube, `simulation.dt_rayleigh` at the reference's fraction `p`'s, and
/// the removal depth and neighbour skin the scene gives times the factor (their defaults
/// are in diameters already).
pub fn particle_size_parameter(sc: &Scene, p: &SimParams) -> anyhow::Result<Parameter> {
    let fill = sc
        .fill
        .as_ref()
        .context("the scene has no fill: the particle_size knob coarse-grains the fill")?;
    anyhow::ensure!(
        sc.particles.is_empty(),
        "the scene places particles of its own ([[particles]]): the particle_size knob \
         coarse-grains a fill only"
    );
    let m = sc
        .materials
        .get(&fill.material)
        .context("the fill's material is not in the scene")?;
    anyhow::ensure!(
        m.diameter_range_m.is_none(),
        "materials.{}.diameter_range_m: the particle_size knob scales one diameter \
         (materials.{}.diameter_m)",
        fill.material,
        fill.material
    );
    let f = &PARTICLE_SIZE_FACTORS;
    let d = p.max_diameter();
    let mut with = vec![Tied {
        path: "simulation.dt_rayleigh".into(),
        values: vec![p.dt_over_rayleigh(); f.len()],
    }];
    if let Some(n) = fill.count {
        with.push(Tied {
            path: "fill.count".into(),
            values: counts(f, n, -3),
        });
    }
    // Coarser spheres fill loosely against the cylinder's wall (188 of 8 mm stand 0.22 m
    // in the study's 40 mm cylinder, 0.2 m tall): the cylinder taller by the factor.
    if let Some(c) = sc.cylinder.as_ref().filter(|_| f.iter().any(|&k| k > 1.0)) {
        with.push(Tied {
            path: "cylinder.height_m".into(),
            values: f.iter().map(|k| k.max(1.0) * c.height_m).collect(),
        });
    }
    if let Some(b) = sc.removal.below_base_m {
        with.push(Tied {
            path: "removal.below_base_m".into(),
            values: scaled(f, b, 1),
        });
    }
    if let Some(s) = sc.simulation.neighbour_skin_m {
        with.push(Tied {
            path: "simulation.neighbour_skin_m".into(),
            values: scaled(f, s, 1),
        });
    }
    Ok(parameter(
        format!("materials.{}.diameter_m", fill.material),
        scaled(f, d, 1),
        with,
        "particle diameter (m)",
    ))
}
