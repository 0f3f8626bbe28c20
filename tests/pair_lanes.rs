//! The pair law four pairs at a time (`physics::pair4`) against the scalar law
//! (`physics::pair`): the same bits for every output and history field, on contacts chosen
//! to take every branch of the law (fresh, sticking, sliding, tangential spring along the
//! normal, rolling capped and not, tensile normal force with and without the clamp, mixed
//! materials, heat). The tolerance is zero: the lane law is meant to be the scalar law's
//! operations in the scalar law's order.

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use repose::physics::pair4::{pairs_grouped, PairsIn, Slots};
use repose::physics::{pair, Contact, PairConsts, PairOut, Particle};
use repose::scene;

const SCENE: &str = r#"
name = "lanes"
[simulation]
dt_s = 1e-6
[physics]
heat = HEAT
rolling_resistance = ROLL
clamp_normal_force = CLAMP
[materials.particle]
diameter_m = 0.004
[materials.wall]
youngs_modulus_pa = 3e8
sliding_friction = 0.6
rolling_friction = 0.2
[[planes]]
point_m = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[particles]]
position_m = [0.0, 0.0, 0.01]
"#;

fn unit(rng: &mut ChaCha8Rng) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        let l = v.length();
        if l > 0.1 && l < 1.0 {
            return v / l;
        }
    }
}

fn sphere(id: u32, material: u32, radius: f64, rng: &mut ChaCha8Rng) -> Particle {
    let mass = 1137.0 * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    Particle {
        id,
        material,
        fixed: false,
        radius,
        mass,
        inertia: 0.4 * mass * radius * radius,
        pos: DVec3::ZERO,
        vel: rng.gen_range(0.0..0.5) * unit(rng),
        omega: rng.gen_range(0.0..200.0) * unit(rng),
        temp: rng.gen_range(290.0..350.0),
    }
}

/// `pairs` random touching pairs as (particles, owner, partner, histories, touching).
#[allow(clippy::type_complexity)]
fn contacts(
    pairs: usize,
    seed: u64,
) -> (Vec<Particle>, Vec<u32>, Vec<u32>, Vec<Contact>, Vec<bool>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut parts, mut owner, mut partner, mut hist, mut touching) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..pairs {
        let id = 2 * k as u32;
        let mut a = sphere(
            id,
            rng.gen_range(0..2),
            rng.gen_range(0.0015..0.0025),
            &mut rng,
        );
        let mut b = sphere(
            id + 1,
            rng.gen_range(0..2),
            rng.gen_range(0.0015..0.0025),
            &mut rng,
        );
        let n = unit(&mut rng);
        // Overlaps from a hair to 5% of the smaller radius.
        let delta = a.radius.min(b.radius) * 10f64.powf(rng.gen_range(-6.0..-1.3));
        a.pos = DVec3::new(0.01, -0.02, 0.03) * k as f64;
        b.pos = a.pos - (a.radius + b.radius - delta) * n;
        if k % 7 == 3 {
            // Pulling apart fast: a tensile damped normal force.
            a.vel = 2.0 * n;
        }
        let mut c = Contact::empty(b.id);
        let fresh = k % 5 == 0;
        if !fresh {
            let t = (unit(&mut rng) - unit(&mut rng).dot(n) * n).normalize_or_zero();
            // Springs from well inside the Coulomb and rolling limits to far beyond them.
            c.xi = 10f64.powf(rng.gen_range(-10.0..-4.0)) * t;
            c.mk = 10f64.powf(rng.gen_range(-12.0..-4.0)) * unit(&mut rng);
            match k % 11 {
                4 => c.xi = DVec3::ZERO,
                6 => c.xi = 1e-6 * n, // along the normal: nothing left on the plane
                8 => c.mk = DVec3::ZERO,
                _ => {}
            }
        }
        let base = parts.len() as u32;
        parts.push(a);
        parts.push(b);
        owner.push(base);
        partner.push(base + 1);
        hist.push(c);
        touching.push(!fresh);
    }
    (parts, owner, partner, hist, touching)
}

fn bits(v: DVec3) -> [u64; 3] {
    [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
}

fn same_out(a: &PairOut, b: &PairOut) -> bool {
    bits(a.force_a) == bits(b.force_a)
        && bits(a.torque_a) == bits(b.torque_a)
        && bits(a.torque_b) == bits(b.torque_b)
        && a.heat_a.to_bits() == b.heat_a.to_bits()
        && a.overlap_ratio.to_bits() == b.overlap_ratio.to_bits()
}

fn same_hist(a: &Contact, b: &Contact) -> bool {
    a.partner == b.partner
        && bits(a.xi) == bits(b.xi)
        && bits(a.mk) == bits(b.mk)
        && a.overlap_m.to_bits() == b.overlap_m.to_bits()
        && a.normal_n.to_bits() == b.normal_n.to_bits()
        && a.tangential_n.to_bits() == b.tangential_n.to_bits()
}

/// What the law did on how many of the contacts: (sliding, sticking, rolling capped,
/// tensile).
#[derive(Debug, Default)]
struct Seen {
    sliding: usize,
    sticking: usize,
    rolling_capped: usize,
    tensile: usize,
}

fn check(heat: bool, roll: bool, clamp: bool) -> Seen {
    let text = SCENE
        .replace("HEAT", &heat.to_string())
        .replace("ROLL", &roll.to_string())
        .replace("CLAMP", &clamp.to_string());
    let (_, params) = scene::load_str(&text, "lanes.toml", &[]).expect("scene loads");
    let n = 4 * 64 + 3;
    let (parts, owner, partner, hist0, touching0) = contacts(n, 7);
    let consts: Vec<PairConsts> = owner
        .iter()
        .zip(&partner)
        .map(|(&a, &b)| PairConsts::of(&parts[a as usize], &parts[b as usize]))
        .collect();
    let dt = params.dt_s;
    let g = PairsIn::new(&params, &parts, (&owner, &partner, &consts), dt);
    let (mut hist, mut touching) = (hist0.clone(), touching0.clone());
    let mut out = vec![PairOut::default(); n];
    let ks: Vec<u32> = (0..n as u32).collect();
    let mut slots = Slots {
        owner: &owner,
        partner: &partner,
        consts: &consts,
        hist: &mut hist,
        touching: &mut touching,
        out: &mut out,
    };
    let grouped = pairs_grouped(&g, &mut slots, &ks);
    // Where AVX exists (every x86_64 machine this project runs on) the groups take all but
    // the last three; elsewhere the lane law is not used at all.
    #[cfg(target_arch = "x86_64")]
    let lanes = std::arch::is_x86_feature_detected!("avx");
    #[cfg(not(target_arch = "x86_64"))]
    let lanes = false;
    // Without AVX nothing is grouped (and the comparison below is empty: say so, loudly).
    assert_eq!(grouped, if lanes { n - 3 } else { 0 });
    if !lanes {
        eprintln!("no AVX here: the lane law is not used, nothing to compare");
    }
    let mut seen = Seen::default();
    for k in 0..grouped {
        let (a, b) = (&parts[owner[k] as usize], &parts[partner[k] as usize]);
        let prev = touching0[k].then_some(&hist0[k]);
        let (o, h) = pair(&params, a, b, &consts[k], prev, dt);
        let h = Contact { partner: b.id, ..h };
        assert!(
            same_out(&o, &out[k]) && same_hist(&h, &hist[k]) && touching[k],
            "slot {k} (heat {heat}, rolling {roll}, clamp {clamp}):\nscalar {o:?}\n{h:?}\nlanes  {:?}\n{:?}",
            out[k],
            hist[k]
        );
        let pp = params.pair(a.material as usize, b.material as usize);
        let limit = pp.mu_s * h.normal_n;
        if h.tangential_n >= limit * (1.0 - 1e-9) {
            seen.sliding += 1;
        } else {
            seen.sticking += 1;
        }
        if roll && h.mk.length() >= pp.mu_r * consts[k].r_star * h.normal_n * (1.0 - 1e-9) {
            seen.rolling_capped += 1;
        }
        // Tensile: the clamp zeroes it, without the clamp F_n . n < 0.
        if o.force_a.dot(a.pos - b.pos) < 0.0 || (clamp && h.normal_n == 0.0) {
            seen.tensile += 1;
        }
    }
    seen
}

#[test]
fn lane_law_matches_scalar_law_bit_for_bit() {
    for heat in [false, true] {
        for roll in [false, true] {
            for clamp in [false, true] {
                let seen = check(heat, roll, clamp);
                eprintln!("heat {heat} rolling {roll} clamp {clamp}: {seen:?}");
                // Every branch taken on some contacts (else the comparison proves little).
                assert!(seen.sliding >= 20 && seen.sticking >= 20, "{seen:?}");
                assert!(seen.tensile >= 10, "{seen:?}");
                if roll {
                    assert!(seen.rolling_capped >= 20, "{seen:?}");
                    assert!(seen.sliding + seen.sticking - seen.rolling_capped >= 20);
                }
            }
        }
    }
}
