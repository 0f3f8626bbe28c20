//! The pair law four pairs at a time: [`super::pair`] (Hertz-Mindlin, tangential torques,
//! EPSD rolling, conduction) written on [`lanes`](super::lanes), every operation the same
//! as the scalar law's in the same order, each branch taken as a per-lane select of both
//! sides. So a group's results are, to the bit, those of four calls of `pair`
//! (`tests/physics.rs` checks it on sticking, sliding, rolling-capped, fresh and
//! separating contacts), while the divides and roots of four pairs share one instruction.
//!
//! On x86_64 with AVX (detected at run time; every x86_64 CPU since 2011) the groups run four
//! lanes an instruction; elsewhere every pair takes the scalar law.

use glam::DVec3;

#[cfg(target_arch = "x86_64")]
use super::lanes::{F, LANES, V3};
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

/// `rotate_onto_plane` per lane.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn rotate_onto_plane(v: V3, n: V3) -> V3 {
    let len2 = v.length_squared();
    let p = v - v.dot(n) * n;
    let plen2 = p.length_squared();
    let turned = V3::select(
        plen2.eq(F::splat(0.0)),
        V3::zero(),
        (len2 / plen2).sqrt() * p,
    );
    V3::select(len2.eq(F::splat(0.0)), v, turned)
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
    let mut xi = v3_of(prev, |c| c.map_or(DVec3::ZERO, |c| c.xi));
    let mut mk = v3_of(prev, |c| c.map_or(DVec3::ZERO, |c| c.mk));

    // pair: the geometry.
    let (ra, rb) = (lanes_of(pa, |p| p.radius), lanes_of(pb, |p| p.radius));
    let d = v3_of(pa, |p| p.pos) - v3_of(pb, |p| p.pos);
    let dist = d.length();
    let n = d / dist;
    let delta = ra + rb - dist;
    let (r_star, m_star) = (lanes_of(c, |c| c.r_star), lanes_of(c, |c| c.m_star));

    // contact::hertz_mindlin.
    let contact_radius = (r_star * delta).sqrt();
    let s_n = F::splat(2.0) * lanes_of(pp, |p| p.e_star) * contact_radius;
    let s_t = F::splat(8.0) * lanes_of(pp, |p| p.g_star) * contact_radius;
    let k_n = F::splat(2.0 / 3.0) * s_n;
    const C: f64 = 1.825_741_858_350_553_7; // 2 sqrt(5/6), as in contact.rs
    let gamma_n = F::splat(-C) * lanes_of(pp, |p| p.beta) * (s_n * m_star).sqrt();
    let gamma_t = gamma_n * lanes_of(pp, |p| p.shear_damping_ratio);
    let (wa, wb) = (v3_of(pa, |p| p.omega), v3_of(pb, |p| p.omega));
    let v_r = v3_of(pa, |p| p.vel) - v3_of(pb, |p| p.vel);
    let vn = v_r.dot(n);
    let v_n = vn * n;
    let v_t = v_r - v_n - (ra * wa + rb * wb).cross(n);
    let mut fn_scalar = k_n * delta - gamma_n * vn;
    if params.clamp_normal {
        fn_scalar = F::select(fn_scalar.lt(F::splat(0.0)), F::splat(0.0), fn_scalar);
    }
    xi = rotate_onto_plane(xi, n) + dt * v_t;
    let f_max = lanes_of(pp, |p| p.mu_s) * fn_scalar.positive_part();
    let spring = -s_t * xi;
    let spring_len = spring.length();
    let slides = spring_len.gt(f_max);
    let scale = f_max / spring_len;
    let f = spring - gamma_t * v_t;
    let len = f.length();
    let capped = V3::select(len.gt(f_max), (f_max / len) * f, f);
    let f_t = V3::select(slides, scale * spring, capped);
    xi = V3::select(slides, scale * xi, xi);

    // mechanics: torques, rolling.
    let fn_mag = fn_scalar.abs();
    let mut torque_a = (-ra * n).cross(f_t);
    let mut torque_b = (-rb * n).cross(f_t);
    if params.rolling {
        // rolling::epsd.
        let mu_r = lanes_of(pp, |p| p.mu_r);
        let w_r = wa - wb;
        let w_rt = w_r - w_r.dot(n) * n;
        let k_r = F::splat(2.25) * k_n * mu_r * mu_r * r_star * r_star;
        mk = rotate_onto_plane(mk, n) - (k_r * dt) * w_rt;
        let m_max = mu_r * r_star * fn_mag;
        let len = mk.length();
        let cap = len.ge(m_max);
        let to_cap = F::select(len.gt(F::splat(0.0)), m_max / len, F::splat(0.0));
        let c_r = lanes_of(pp, |p| p.eta_r) * F::splat(2.0) * (lanes_of(c, |c| c.i_r) * k_r).sqrt();
        let m = V3::select(cap, to_cap * mk, mk - c_r * w_rt);
        mk = V3::select(cap, to_cap * mk, mk);
        torque_a = torque_a + m;
        torque_b = torque_b - m;
    }
    let force_a = lanes(fn_scalar * n + f_t);
    let tangential_n = f_t.length().to_array();
    let overlap_ratio = (delta / ra.min(rb)).to_array();
    let (torque_a, torque_b, xi, mk) = (lanes(torque_a), lanes(torque_b), lanes(xi), lanes(mk));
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
