//! A scene's materials as a LIGGGHTS 3.8 `fix property/global` block for the same contact
//! model (`pair_style gran model hertz tangential history rolling_friction epsd3`, as
//! `bench/liggghts/`): one atom type a material in the scene's order, each pair's constants
//! as repose mixes them (`scene::PairParams`), so a material calibrated here runs there
//! (`repose calibrate --emit liggghts`).

use std::fmt::Write as _;

use crate::physics::rolling::EPSD_STIFFNESS;
use crate::scene::SimParams;

/// The block, with a header saying where it came from (`origin`, one line).
pub fn property_block(p: &SimParams, origin: &str) -> String {
    let n = p.materials.len();
    let mut s = String::new();
    let _ = writeln!(s, "# repose: {origin}");
    let _ = writeln!(s, "# atom types: {}", names(p));
    let _ = writeln!(
        s,
        "# pair_style gran model hertz tangential history rolling_friction epsd3 (the same in \
         fix wall/gran); pairs mixed as repose mixes them (means of e, mu_s, mu_r, eta_r)"
    );
    let per_type = |name: &str, f: &dyn Fn(usize) -> f64| {
        let v: Vec<String> = (0..n).map(|i| num(f(i))).collect();
        format!(
            "fix {name} all property/global {name} peratomtype {}\n",
            v.join(" ")
        )
    };
    let per_pair = |name: &str, f: &dyn Fn(usize, usize) -> f64| {
        let v: Vec<String> = (0..n)
            .flat_map(|a| (0..n).map(move |b| (a, b)))
            .map(|(a, b)| num(f(a, b)))
            .collect();
        format!(
            "fix {name} all property/global {name} peratomtypepair {n} {}\n",
            v.join(" ")
        )
    };
    s += &per_type("youngsModulus", &|i| p.materials[i].youngs_modulus_pa);
    s += &per_type("poissonsRatio", &|i| p.materials[i].poisson_ratio);
    s += &per_pair("coefficientRestitution", &|a, b| p.pair(a, b).restitution);
    s += &per_pair("coefficientFriction", &|a, b| p.pair(a, b).mu_s);
    s += &per_pair("coefficientRollingFriction", &|a, b| p.pair(a, b).mu_r);
    s += &per_pair("coefficientRollingViscousDamping", &|a, b| {
        p.pair(a, b).eta_r
    });
    let _ = writeln!(
        s,
        "# epsd3's k_r = rollingStiffness k_n mu_r^2 R*^2 (LIGGGHTS 3.8.0 reads this name)"
    );
    let _ = writeln!(
        s,
        "fix rollingStiffness all property/global rollingStiffness scalar {}",
        num(EPSD_STIFFNESS)
    );
    let _ = writeln!(
        s,
        "# densities (kg/m^3) for create_atoms / insert: {}",
        densities(p)
    );
    s
}

fn names(p: &SimParams) -> String {
    let v: Vec<String> = p
        .materials
        .iter()
        .enumerate()
        .map(|(i, m)| format!("{} = {}", i + 1, m.name))
        .collect();
    v.join(", ")
}

fn densities(p: &SimParams) -> String {
    let v: Vec<String> = p
        .materials
        .iter()
        .map(|m| format!("{} {}", m.name, num(m.density_kg_m3)))
        .collect();
    v.join(", ")
}

/// A number as LIGGGHTS reads it, to the digits that give back the same f64.
fn num(x: f64) -> String {
    format!("{x:e}")
}
