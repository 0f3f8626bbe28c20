//! The pair pass four pairs at a time: [`super::pair`] on [`lanes`](super::lanes), the law
//! itself the one `law::mechanics` (written on `real::Vector`, each branch a per-lane
//! select of both sides), the geometry and conduction as in `pair`. So a group's results
//! are, to the bit, those of four calls of `pair` (`tests/pair_lanes.rs` checks it on sticking, sliding, rolling-capped, fresh and
//! separating contacts), while the divides and roots of four pairs share one instruction.
//!
//! On x86_64 with AVX (detected at run time; every x86_64 CPU since 2011) the groups run four
//! lanes an instruction; elsewhere every pair takes the scalar law.

use glam::DVec3;

#[cfg(target_arch = "x86_64")]
use super::lanes::{F, LANES, V3};
#[cfg(target_arch = "x86_64")]
use super::law::{mechanics, Geometry, Law, Side};
#[cfg(target_arch = "x86_64")]
use super::real::{Real, Vector};
use super::{heat, Contact, PairConsts, PairOut, Particle};
use crate::scene::SimParams;

/// What the pair pass reads, shared by every chunk.
pub struct PairsIn<'a> {
    pub params: &'a SimParams,
    pub parts: &'a [Particle],
    pub owner: &'a [u32],
    pub partner: &'a [u32],
    pub consts: &'a [PairConsts],
    pub dt: f64,
}

impl<'a> PairsIn<'a> {
    /// The pass's inputs: the lists' owners, partners and pair constants.
    pub fn new(
        params: &'a SimParams,
        parts: &'a [Particle],
        (owner, partner, consts): (&'a [u32], &'a [u32], &'a [PairConsts]),
        dt: f64,
    ) -> Self {
        PairsIn {
            params,
            parts,
            owner,
            partner,
            consts,
            dt,
        }
    }
}

/// A chunk's slots `0..hist.len()` as the pair pass sees them (its parts of the lists).
pub struct Slots<'a> {
    pub owner: &'a [u32],
    pub partner: &'a [u32],
    pub consts: &'a [PairConsts],
    pub hist: &'a mut [Contact],
    pub touching: &'a mut [bool],
    pub out: &'a mut [PairOut],
}

/// The law on the touching slots `ks` (chunk-relative) in groups of four; returns how many
/// it took (a multiple of four), the rest is left to the scalar law.
pub fn pairs_grouped(g: &PairsIn, s: &mut Slots, ks: &[u32]) -> usize {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: AVX is present, checked just above.
        return unsafe { pairs_grouped_avx(g, s, ks) };
    }
    let _ = (g, s, ks);
    0
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn pairs_grouped_avx(g: &PairsIn, s: &mut Slots, ks: &[u32]) -> usize {
    let groups = ks.chunks_exact(LANES);
    let taken = ks.len() - groups.remainder().len();
    for k in groups {
        group(g, s, [k[0], k[1], k[2], k[3]]);
    }
    taken
}

/// `[f(0), f(1), f(2), f(3)]`, inlined (`array::map` is not, inside the AVX copy).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn each<T>(f: impl Fn(usize) -> T) -> [T; LANES] {
    [f(0), f(1), f(2), f(3)]
}

/// Per-lane gather of a particle field.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lanes_of<T>(items: [&T; LANES], f: impl Fn(&T) -> f64) -> F {
    F::new([f(items[0]), f(items[1]), f(items[2]), f(items[3])])
}

/// Per-lane gather of a vector field.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn v3_of<T>(items: [&T; LANES], f: impl Fn(&T) -> DVec3) -> V3 {
    let v = [f(items[0]), f(items[1]), f(items[2]), f(items[3])];
    V3 {
        x: F::new([v[0].x, v[1].x, v[2].x, v[3].x]),
        y: F::new([v[0].y, v[1].y, v[2].y, v[3].y]),
        z: F::new([v[0].z, v[1].z, v[2].z, v[3].z]),
    }
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lanes(v: V3) -> [DVec3; LANES] {
    let (x, y, z) = (v.x.to_array(), v.y.to_array(), v.z.to_array());
    each(|l| DVec3::new(x[l], y[l], z[l]))
}

/// One group of four touching slots `ks`: `pair` on each, results and histories stored.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn group(g: &PairsIn, s: &mut Slots, ks: [u32; LANES]) {
    let (params, dt) = (g.params, F::splat(g.dt));
    let ks = each(|l| ks[l] as usize);
    let pa = each(|l| &g.parts[s.owner[ks[l]] as usize]);
    let pb = each(|l| &g.parts[s.partner[ks[l]] as usize]);
    let c = each(|l| &s.consts[ks[l]]);
    let pp = each(|l| params.pair(pa[l].material as usize, pb[l].material as usize));
    // The springs so far (none for a fresh contact).
    let prev = each(|l| s.touching[ks[l]].then_some(&s.hist[ks[l]]));
    let prev = each(|l| &prev[l]);
    let xi = v3_of(prev, |c| c.map_or(DVec3::ZERO, |c| c.xi));
    let mk = v3_of(prev, |c| c.map_or(DVec3::ZERO, |c| c.mk));

    // pair: the geometry, then the law on four lanes.
    let (ra, rb) = (lanes_of(pa, |p| p.radius), lanes_of(pb, |p| p.radius));
    let d = v3_of(pa, |p| p.pos) - v3_of(pb, |p| p.pos);
    let dist = d.length();
    let n = d / dist;
    let delta = ra + rb - dist;
    let r_star = lanes_of(c, |c| c.r_star);
    let geom = Geometry {
        n,
        delta,
        r_star,
        m_star: lanes_of(c, |c| c.m_star),
    };
    let side = |p: [&Particle; LANES], lever| Side {
        vel: v3_of(p, |p| p.vel),
        omega: v3_of(p, |p| p.omega),
        lever,
    };
    let law = Law::of(|f| lanes_of(pp, f), params);
    let springs = (xi, mk);
    let m = mechanics(
        &law,
        &geom,
        &side(pa, ra),
        &side(pb, rb),
        lanes_of(c, |c| c.i_r),
        springs,
        dt,
    );
    let (f_t, fn_mag) = (m.f_t, m.f_n.abs());
    let force_a = lanes(m.force_a);
    let tangential_n = f_t.length().to_array();
    let overlap_ratio = (delta / ra.min(rb)).to_array();
    let (torque_a, torque_b, xi, mk) = (
        lanes(m.torque_a),
        lanes(m.torque_b),
        lanes(m.xi),
        lanes(m.mk),
    );
    let (r_star, delta, dist, fn_mag) = (
        r_star.to_array(),
        delta.to_array(),
        dist.to_array(),
        fn_mag.to_array(),
    );

    for l in 0..LANES {
        let heat_a = if params.heat {
            let (a, b) = (pa[l], pb[l]);
            let h = heat::conductance(
                pp[l],
                params.heat_area,
                r_star[l],
                delta[l],
                heat::lens_radius2(a.radius, b.radius, dist[l]),
            );
            h * (b.temp - a.temp)
        } else {
            0.0
        };
        let k = ks[l];
        s.out[k] = PairOut {
            force_a: force_a[l],
            torque_a: torque_a[l],
            torque_b: torque_b[l],
            heat_a,
            overlap_ratio: overlap_ratio[l],
        };
        s.hist[k] = Contact {
            partner: pb[l].id,
            xi: xi[l],
            mk: mk[l],
            overlap_m: delta[l],
            normal_n: fn_mag[l],
            tangential_n: tangential_n[l],
        };
        s.touching[k] = true;
    }
}
