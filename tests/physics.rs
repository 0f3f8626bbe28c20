//! Closed-form checks (docs/model.md 2) and invariants of the CPU reference solver.
//! Each test states its tolerance and why; the figures come from theory, not from our output.

use glam::DVec3;
use repose::physics::{contact::hertz_impact, Solver};
use repose::scene;

mod common;
use common::{
    cpu as solver, e_star_table1, incline_sets, mass, pair_impact_sets, reference_impact, rel_err,
    strs, thrown, wall_impact_sets, R,
};

fn solver_str(text: &str) -> Solver {
    let (_, p) = scene::load_str(text, "test.toml", &[]).expect("scene loads");
    Solver::new(p).expect("solver")
}

/// Step until `done` or `max` steps.
fn run(s: &mut Solver, max: u64, mut done: impl FnMut(&Solver) -> bool) {
    for _ in 0..max {
        s.step().expect("no blow-up");
        if done(s) {
            return;
        }
    }
}

/// Hertz theory of an undamped impact: duration, peak overlap and peak force within 1%.
/// Sampling at dt = t_c / 600 bounds the discretisation error near 0.2%.
#[test]
fn hertz_normal_impact_matches_theory() {
    let mut s = solver("scenes/verify/hertz-impact.toml", &[]);
    let dt = s.params.dt_s;
    let (mut in_contact, mut max_overlap, mut max_force) = (0u64, 0.0f64, 0.0f64);
    run(&mut s, 2000, |s| {
        if s.pair_contact_count() > 0 {
            let c = s.contacts_of(0)[0];
            max_overlap = max_overlap.max(c.overlap_m);
            max_force = max_force.max(c.normal_n);
        }
        false
    });
    // Count contact steps in a second pass (closure above cannot borrow mutably twice).
    let mut s2 = solver("scenes/verify/hertz-impact.toml", &[]);
    run(&mut s2, 2000, |s| {
        if s.pair_contact_count() > 0 {
            in_contact += 1;
        }
        false
    });
    let (d_th, f_th, t_th) = hertz_impact(0.5 * mass(), 0.5 * R, e_star_table1(), 1.0);
    let t_c = in_contact as f64 * dt;
    eprintln!("t_c {t_c:.4e} vs {t_th:.4e}; delta {max_overlap:.4e} vs {d_th:.4e}; F {max_force:.4e} vs {f_th:.4e}");
    assert!(rel_err(t_c, t_th) < 0.01, "contact time {t_c} vs {t_th}");
    assert!(
        rel_err(max_overlap, d_th) < 0.01,
        "peak overlap {max_overlap} vs {d_th}"
    );
    assert!(
        rel_err(max_force, f_th) < 0.01,
        "peak force {max_force} vs {f_th}"
    );
    // Elastic: the spheres leave at the speed they came.
    let v = s.particles[1].vel.x - s.particles[0].vel.x;
    assert!(rel_err(v, 1.0) < 1e-3, "elastic rebound {v}");
}

/// Rebound speed / impact speed after the pair separates.
fn pair_restitution(e: f64, v: f64, clamp: bool) -> f64 {
    let sets = pair_impact_sets(e, v, clamp);
    let mut s = solver("scenes/verify/hertz-impact.toml", &strs(&sets));
    let mut touched = false;
    run(&mut s, 20_000, |s| {
        touched |= s.pair_contact_count() > 0;
        touched && s.pair_contact_count() == 0
    });
    assert!(touched);
    (s.particles[1].vel.x - s.particles[0].vel.x) / v
}

fn wall_restitution(e: f64, v: f64, clamp: bool) -> f64 {
    let sets = wall_impact_sets(e, v, clamp);
    let mut s = solver("scenes/verify/wall-impact.toml", &strs(&sets));
    let mut touched = false;
    run(&mut s, 20_000, |s| {
        let c = !s.wall_contacts[0].is_empty();
        touched |= c;
        touched && !c
    });
    assert!(touched);
    s.particles[0].vel.z / v
}

/// docs/model.md 1.1: the achieved restitution equals the input e at every speed (0.5%).
#[test]
fn restitution_equals_input_sphere_sphere_and_wall() {
    for e in [0.1, 0.3, 0.5, 0.9] {
        for v in [0.5, 2.0] {
            let pair = pair_restitution(e, v, false);
            let wall = wall_restitution(e, v, false);
            eprintln!("e {e} v {v}: pair {pair:.5} wall {wall:.5}");
            assert!(rel_err(pair, e) < 0.005, "pair e {e} v {v}: {pair}");
            assert!(rel_err(wall, e) < 0.005, "wall e {e} v {v}: {wall}");
        }
    }
}

/// With the normal force clamped at zero the achieved restitution rises (docs/model.md 1.1:
/// e = 0.3 becomes about 0.40). The figure expected is that of the 1-DOF reference
/// (tests/common); the test states it and checks the solver within 0.5%, sphere-sphere and
/// sphere-wall.
#[test]
fn clamped_normal_force_raises_restitution() {
    let m = mass();
    let want_pair = reference_impact(0.3, 1.0, 0.5 * m, 0.5 * R, e_star_table1(), true).0;
    let want_wall = reference_impact(0.3, 1.0, m, R, e_star_table1(), true).0;
    // The same reference without the clamp gives back e: it is a faithful model.
    let unclamped = reference_impact(0.3, 1.0, 0.5 * m, 0.5 * R, e_star_table1(), false).0;
    eprintln!(
        "reference clamped pair {want_pair:.5} wall {want_wall:.5}, unclamped {unclamped:.5}"
    );
    assert!(rel_err(unclamped, 0.3) < 1e-3);
    assert!(
        (0.37..0.43).contains(&want_pair),
        "docs/model.md 1.1 says about 0.40, got {want_pair}"
    );
    for v in [0.5, 2.0] {
        let pair = pair_restitution(0.3, v, true);
        let wall = wall_restitution(0.3, v, true);
        eprintln!("clamped v {v}: pair {pair:.5} wall {wall:.5}");
        assert!(
            rel_err(pair, want_pair) < 0.005,
            "pair {pair} vs {want_pair}"
        );
        assert!(
            rel_err(wall, want_wall) < 0.005,
            "wall {wall} vs {want_wall}"
        );
    }
}

/// Oblique impact of the verification scene; returns (v_t', w', v_n').
fn oblique(sets: &[&str]) -> (f64, f64, f64) {
    let mut s = solver("scenes/verify/oblique-impact.toml", sets);
    let mut touched = false;
    run(&mut s, 20_000, |s| {
        let c = !s.wall_contacts[0].is_empty();
        touched |= c;
        touched && !c
    });
    assert!(touched);
    let p = &s.particles[0];
    (p.vel.x, p.omega.y, p.vel.z)
}

/// docs/model.md 2: gross sliding throughout when tan(angle) >= 3.5 mu (1 + e):
/// v_t' = v_t - mu (1 + e) v_n and w' = 2.5 mu (1 + e) v_n / R, within 1%.
///
/// The friction limit follows the compressive normal force. With the normal force clamped
/// (never tensile) the normal impulse is (1 + e') m v_n with e' the achieved restitution, and
/// the closed form holds with e'. Unclamped, the end of the contact is slightly tensile
/// (that is what makes the restitution exact) and the friction impulse is mu times the
/// compressive impulse, (1 + e + a) m v_n, with a the tensile share from the 1-DOF
/// reference; at e = 0.9 a is small and the closed form itself holds within 1%.
#[test]
fn oblique_impact_gross_sliding() {
    let (mu, vn, vt) = (0.1, 1.0, 2.0);
    let m = mass();
    for e in [0.5, 0.9] {
        for clamp in [false, true] {
            let sets = [
                format!("materials.particle.restitution={e}"),
                format!("physics.clamp_normal_force={clamp}"),
            ];
            let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
            let (vt2, w2, vn2) = oblique(&sets);
            let (e_ach, tensile) = reference_impact(e, vn, m, R, e_star_table1(), clamp);
            let j = 1.0 + e_ach + tensile;
            let vt_want = vt - mu * j * vn;
            let w_want = 2.5 * mu * j * vn / R;
            eprintln!(
                "e {e} clamp {clamp}: v_n' {vn2:.5} (ref {e_ach:.5}), v_t' {vt2:.5} vs {vt_want:.5}, \
                 w' {w2:.3} vs {w_want:.3} (closed form with input e: {:.3}), \
                 tensile share {tensile:.4}",
                2.5 * mu * (1.0 + e) * vn / R
            );
            assert!(rel_err(vn2, e_ach) < 0.005);
            assert!(rel_err(vt2, vt_want) < 0.01);
            assert!(rel_err(w2, w_want) < 0.01);
            // docs/model.md 2's formula as written, with the input e.
            assert!(rel_err(vt2, vt - mu * (1.0 + e) * vn) < 0.01);
            if e == 0.9 || clamp {
                assert!(rel_err(w2, 2.5 * mu * (1.0 + e_ach) * vn / R) < 0.01);
            }
        }
    }
}

/// Below the sliding limit (tan(angle) = 0.1 < 3.5 mu (1 + e) = 2.6) the contact sticks for
/// most of its duration and the contact point leaves with a small fraction of its tangential
/// speed, far from the gross-sliding prediction (which would reverse it to
/// v_t - 3.5 mu (1 + e) v_n = -2.5 m/s). With Mindlin's tangential stiffness at nu = 0.25 the
/// tangential oscillation is 1.7 times faster than the normal one, so the residual comes
/// out slightly positive, not reversed.
#[test]
fn oblique_impact_sticks_below_the_limit() {
    let mut s = solver(
        "scenes/verify/oblique-impact.toml",
        &[
            "materials.particle.sliding_friction=0.5",
            "particles.0.velocity_m_s=[0.1,0.0,-1.0]",
        ],
    );
    let (mut touched, mut steps, mut sliding) = (false, 0, 0);
    run(&mut s, 20_000, |s| {
        let c = s.wall_contacts[0].first().copied();
        if let Some(c) = c {
            steps += 1;
            if c.tangential_n >= 0.5 * c.normal_n * 0.999 {
                sliding += 1;
            }
        }
        touched |= c.is_some();
        touched && c.is_none()
    });
    let p = &s.particles[0];
    let v_cp = p.vel.x - R * p.omega.y;
    let stuck = 1.0 - sliding as f64 / steps as f64;
    eprintln!(
        "contact point tangential velocity 0.1 -> {v_cp:.5}, stuck {:.1}% of the contact",
        100.0 * stuck
    );
    assert!(stuck > 0.8, "stuck share {stuck}");
    assert!(v_cp.abs() < 0.2 * 0.1, "residual {v_cp}");
}

/// docs/model.md 2: a rolling sphere with a fully mobilised rolling torque stops after
/// s = 7 v0^2 / (10 mu_r g) at t = 7 v0 / (5 mu_r g), within 3%.
#[test]
fn rolling_sphere_stops_at_theory() {
    let mut s = solver("scenes/verify/rolling-plane.toml", &[]);
    let x0 = s.particles[0].pos.x;
    run(&mut s, 400_000, |s| s.particles[0].vel.x <= 0.0);
    let (v0, mu_r, g) = (0.1, 0.1, 9.81);
    let s_want = 7.0 * v0 * v0 / (10.0 * mu_r * g);
    let t_want = 7.0 * v0 / (5.0 * mu_r * g);
    let dist = s.particles[0].pos.x - x0;
    eprintln!(
        "stop at {dist:.5e} m, {:.5} s (theory {s_want:.5e} m, {t_want:.5} s)",
        s.time_s
    );
    assert!(rel_err(dist, s_want) < 0.03);
    assert!(rel_err(s.time_s, t_want) < 0.03);
}

/// A sphere on an incline of angle theta, placed at its static overlap.
fn incline(theta_deg: f64, mu_r: f64) -> Solver {
    let sets = incline_sets(theta_deg, mu_r);
    solver("scenes/verify/rolling-incline.toml", &strs(&sets))
}

/// docs/model.md 2: at rest iff tan(theta) <= mu_r. Below: the sphere settles on its elastic
/// rolling spring (it turns by M / k_r, here R m g sin(theta) / k_r, about 1 um at the
/// centre) and then does not move: less than 1 nm between 0.05 and 0.1 s. Above: it rolls
/// down at (5/7) g (sin - mu_r cos), measured between 0.02 and 0.1 s, within 3%.
#[test]
fn incline_rest_below_and_roll_above_mu_r() {
    let mu_r = 0.1;
    // tan(5 deg) = 0.087 < 0.1: at rest.
    let mut s = incline(5.0, mu_r);
    let x0 = s.particles[0].pos;
    run(&mut s, 50_000, |_| false);
    let x1 = s.particles[0].pos;
    run(&mut s, 50_000, |_| false);
    let creep = (s.particles[0].pos - x1).length();
    let settle = (x1 - x0).length();
    // Elastic bound: k_r = 2.25 k_n mu_r^2 R^2 with k_n = 4/3 E* sqrt(R delta).
    let th = 5f64.to_radians();
    let f = mass() * 9.81 * th.cos();
    let delta = (3.0 * f / (4.0 * e_star_table1() * R.sqrt())).powf(2.0 / 3.0);
    let k_r = 2.25 * 4.0 / 3.0 * e_star_table1() * (R * delta).sqrt() * mu_r * mu_r * R * R;
    let elastic = R * (R * mass() * 9.81 * th.sin()) / k_r;
    eprintln!("5 deg: settled {settle:.3e} m (elastic {elastic:.3e} m), then moved {creep:.3e} m");
    assert!(
        creep < 1e-9,
        "at rest below tan(theta) = mu_r: crept {creep}"
    );
    assert!(settle < 3.0 * elastic);
    // tan(8 deg) = 0.14 > 0.1: it rolls.
    for theta in [8.0f64, 15.0] {
        let mut s = incline(theta, mu_r);
        let th = theta.to_radians();
        let down = DVec3::new(-th.cos(), 0.0, -th.sin());
        run(&mut s, 20_000, |_| false);
        let (t1, v1) = (s.time_s, s.particles[0].vel.dot(down));
        run(&mut s, 80_000, |_| false);
        let (t2, v2) = (s.time_s, s.particles[0].vel.dot(down));
        let a = (v2 - v1) / (t2 - t1);
        let a_want = 5.0 / 7.0 * 9.81 * (th.sin() - mu_r * th.cos());
        eprintln!("{theta} deg: a {a:.5} vs {a_want:.5}");
        assert!(rel_err(a, a_want) < 0.03, "{theta} deg: {a} vs {a_want}");
    }
}

/// docs/model.md 2: two spheres in fixed contact: T1 - T2 decays as exp(-h (1/C1 + 1/C2) t),
/// the mean stays; within 1% of the closed form after 40 ms (1.3 time constants).
#[test]
fn heat_pair_relaxes_with_closed_form_time_constant() {
    for (area, factor) in [
        ("hertz", 1.0),
        ("geometric", std::f64::consts::SQRT_2),
        ("radius", 1.0 / std::f64::consts::PI.sqrt()),
    ] {
        let set = format!("physics.heat_contact_area=\"{area}\"");
        let mut s = solver("scenes/verify/heat-pair.toml", &[&set]);
        let delta = 2.0 * R - (s.particles[1].pos - s.particles[0].pos).length();
        let r_star = 0.5 * R;
        let c = 1.26 * mass();
        let k = 4.0 * 3.0 * 3.0 / 6.0;
        let mut h = k * (std::f64::consts::PI * r_star * delta).sqrt() * factor;
        if area == "geometric" {
            // The exact lens: a^2 = R delta - delta^2 / 4 for equal spheres.
            h = k * (std::f64::consts::PI * (R * delta - 0.25 * delta * delta)).sqrt();
        }
        let rate = h * 2.0 / c;
        run(&mut s, 40_000, |_| false);
        let t = s.time_s;
        let dt_got = s.particles[0].temp - s.particles[1].temp;
        let dt_want = 100.0 * (-rate * t).exp();
        let mean = 0.5 * (s.particles[0].temp + s.particles[1].temp);
        eprintln!("{area}: dT {dt_got:.5} vs {dt_want:.5} (rate {rate:.3} 1/s)");
        assert!(
            rel_err(dt_got, dt_want) < 0.01,
            "{area}: {dt_got} vs {dt_want}"
        );
        assert!((mean - 350.0).abs() < 1e-9);
    }
}

/// Thermal time scaling divides the heat capacity by the scale, and nothing else: Table 1's
/// c_p = 1260 at heat_time_scale = 1000 gives the temperatures of c_p = 1.26 unscaled, bit
/// for bit (1260 / 1000 rounds to the double nearest 1.26); unscaled runs keep their bits.
#[test]
fn heat_time_scale_is_the_heat_capacity_over_the_scale() {
    let temps = |sets: &[&str]| {
        let mut s = solver("scenes/verify/heat-pair.toml", sets);
        run(&mut s, 2_000, |_| false);
        [s.particles[0].temp.to_bits(), s.particles[1].temp.to_bits()]
    };
    let scaled = temps(&[
        "materials.particle.heat_capacity_j_kg_k=1260",
        "physics.heat_time_scale=1000",
    ]);
    let fast = temps(&[]);
    assert_eq!(scaled, fast);
    let slow = temps(&["materials.particle.heat_capacity_j_kg_k=1260"]);
    assert_ne!(slow, fast, "the scale must matter");
    // Unscaled, the difference decays 1000 times slower: ln(dT / dT0) is 1000 times smaller.
    let decay = |b: [u64; 2]| ((f64::from_bits(b[0]) - f64::from_bits(b[1])) / 100.0).ln();
    let ratio = decay(fast) / decay(slow);
    assert!((ratio / 1000.0 - 1.0).abs() < 0.01, "{ratio}");
}

/// docs/model.md 1.4: with a reduced modulus the contact radius is corrected by
/// (E*_sim / E*_real)^(1/3): E_real = 100 E gives a rate 100^(-1/3) as fast (1%).
#[test]
fn heat_area_correction_for_reduced_modulus() {
    let decay = |sets: &[&str]| {
        let mut s = solver("scenes/verify/heat-pair.toml", sets);
        run(&mut s, 5_000, |_| false);
        let d = s.particles[0].temp - s.particles[1].temp;
        -(d / 100.0).ln() / s.time_s
    };
    let plain = decay(&[]);
    let corrected = decay(&["materials.particle.youngs_modulus_real_pa=1e10"]);
    let ratio = corrected / plain;
    eprintln!("rate ratio {ratio:.5} vs {:.5}", 0.01f64.cbrt());
    assert!(rel_err(ratio, 0.01f64.cbrt()) < 0.01);
}

const PACK: &str = r#"
name = "pack"
[simulation]
dt_s = 1e-6
gravity_m_s2 = [0.0, 0.0, GRAV]
[physics]
heat = HEAT
rolling_resistance = ROLL
[materials.particle]
diameter_m = 0.004
restitution = REST
sliding_friction = MUS
[[planes]]
point_m = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[fill]
count = COUNT
packing = "loose"
loose_packing_fraction = 0.3
box_m = [[-0.01, -0.01, 0.0], [0.01, 0.01, 0.02]]
"#;

fn pack(count: usize, grav: f64, heat: bool, roll: bool, rest: f64, mus: f64) -> Solver {
    pack_as(count, grav, heat, roll, rest, mus, "loose")
}

fn pack_as(
    count: usize,
    grav: f64,
    heat: bool,
    roll: bool,
    rest: f64,
    mus: f64,
    packing: &str,
) -> Solver {
    let t = PACK
        .replace("\"loose\"", &format!("\"{packing}\""))
        .replace("COUNT", &count.to_string())
        .replace("GRAV", &format!("{grav:?}"))
        .replace("HEAT", &heat.to_string())
        .replace("ROLL", &roll.to_string())
        .replace("REST", &format!("{rest:?}"))
        .replace("MUS", &format!("{mus:?}"));
    solver_str(&t)
}

/// docs/model.md 2: an insulated packing (adiabatic walls) conserves sum C_i T_i to 1e-9
/// relative.
#[test]
fn insulated_packing_conserves_heat() {
    let mut s = pack_as(64, -9.81, true, true, 0.3, 0.35, "lattice");
    for (i, p) in s.particles.iter_mut().enumerate() {
        p.temp = 300.0 + (i * 37 % 101) as f64;
    }
    let q0 = s.heat_content();
    run(&mut s, 30_000, |_| false);
    let spread = s.particles.iter().map(|p| p.temp).fold(0.0, f64::max)
        - s.particles
            .iter()
            .map(|p| p.temp)
            .fold(f64::INFINITY, f64::min);
    let drift = ((s.heat_content() - q0) / q0).abs();
    eprintln!(
        "contacts {}, heat drift {drift:.3e}, temperature spread {spread:.2} K",
        s.pair_contact_count()
    );
    assert!(
        s.pair_contact_count() > 20,
        "the packing must be in contact"
    );
    assert!(spread < 100.0, "heat must have flowed");
    assert!(drift < 1e-9);
}

/// Newton's third law to the bit: a cloud of colliding spheres (no gravity, no walls that
/// it reaches) keeps its momentum to 1e-12 of sum m|v|.
#[test]
fn collisions_conserve_momentum() {
    let mut s = pack(80, 0.0, false, true, 0.3, 0.35);
    for (i, p) in s.particles.iter_mut().enumerate() {
        let k = i as f64;
        p.vel = DVec3::new((k * 1.7).sin(), (k * 2.3).cos(), (k * 0.7).sin() * 0.5);
        p.pos.z += 0.01; // away from the plane
    }
    let scale: f64 = s.particles.iter().map(|p| p.mass * p.vel.length()).sum();
    let p0 = s.momentum();
    let mut collisions = 0;
    run(&mut s, 5_000, |s| {
        collisions += s.pair_contact_count();
        false
    });
    let dp = (s.momentum() - p0).length() / scale;
    eprintln!("contact-steps {collisions}, momentum drift {dp:.3e}");
    assert!(collisions > 100);
    assert!(s.wall_contacts.iter().all(Vec::is_empty));
    assert!(dp < 1e-12);
}

/// With e < 1 and no friction the mechanical energy (kinetic + gravitational + Hertz elastic,
/// 8/15 E* sqrt(R*) delta^(5/2) per contact) never rises: checked every 10 steps, allowing
/// 1e-4 of the initial energy for the velocity-Verlet energy error.
#[test]
fn mechanical_energy_never_rises_with_damping() {
    let mut s = pack(60, -9.81, false, false, 0.5, 0.0);
    let e_star = e_star_table1();
    let energy = |s: &Solver| -> f64 {
        let ke = s.kinetic_energy();
        let pe: f64 = s
            .particles
            .iter()
            .map(|p| -p.mass * s.params.gravity[2] * p.pos.z)
            .sum();
        let mut el = 0.0;
        for (_, _, c) in s.nb.pairs(&s.particles) {
            el += 8.0 / 15.0 * e_star * (0.5 * R).sqrt() * c.overlap_m.powf(2.5);
        }
        for w in &s.wall_contacts {
            for c in w {
                el += 8.0 / 15.0 * e_star * R.sqrt() * c.overlap_m.powf(2.5);
            }
        }
        ke + pe + el
    };
    let e0 = energy(&s);
    let mut prev = e0;
    let mut worst: f64 = 0.0;
    for k in 0..60_000 {
        s.step().unwrap();
        if k % 10 == 0 {
            let e = energy(&s);
            worst = worst.max((e - prev) / e0);
            prev = e;
        }
    }
    eprintln!("largest rise {worst:.3e} of E0; energy {e0:.4e} -> {prev:.4e}");
    assert!(prev < 0.999 * e0, "damping must dissipate");
    assert!(worst < 1e-4);
}

/// `f` on a pool of `threads` threads (the solver takes its thread count from its pool).
fn on_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// The same scene gives the same bits with 1 and 2 threads.
#[test]
fn bitwise_determinism_across_thread_counts() {
    let go = |threads: usize| -> Vec<u64> {
        on_threads(threads, || {
            let mut s = solver(
                "scenes/paper-default.toml",
                &[
                    "fill.count=800",
                    "fill.packing=\"lattice\"",
                    "physics.heat=true",
                    "base.temperature_k=800.0",
                ],
            );
            for _ in 0..3000 {
                s.step().unwrap();
            }
            assert!(s.pair_contact_count() > 0 || s.wall_contacts.iter().any(|w| !w.is_empty()));
            s.particles
                .iter()
                .flat_map(|p| {
                    [p.pos.x, p.pos.y, p.pos.z, p.vel.x, p.omega.y, p.temp].map(f64::to_bits)
                })
                .collect()
        })
    };
    let a = go(1);
    let b = go(2);
    assert_eq!(a.len(), b.len());
    assert!(a == b, "results differ between 1 and 2 threads");
}

/// `advance(n)` (each step's gather fused with the next step's kick-drift, two
/// synchronisations a step) gives the same bits as n single steps, on 1 and 2 threads and
/// whatever the chunking, through neighbour rebuilds and removals.
#[test]
fn advance_matches_single_steps_bit_for_bit() {
    use repose::physics::step::{chunk_len, MIN_CHUNK_PARTICLES};
    // Enough particles that two threads split the passes (small scenes run serially).
    let n = 600;
    assert!(chunk_len(n, 2, MIN_CHUNK_PARTICLES) < n);
    let go = |threads: usize, chunks: &[u64]| {
        on_threads(threads, || {
            let mut s = solver(
                "scenes/paper-default.toml",
                &[
                    &format!("fill.count={n}"),
                    "fill.packing=\"lattice\"",
                    "simulation.dt_s=4e-6",
                    "base.radius_m=0.012",
                    "physics.heat=true",
                    "base.temperature_k=800.0",
                ],
            );
            // The column collapses at once; those outside the smaller base fall off.
            s.release();
            for &c in chunks {
                s.advance(c).unwrap();
            }
            let bits: Vec<u64> = s
                .particles
                .iter()
                .flat_map(|p| [p.pos.x, p.pos.z, p.vel.y, p.omega.x, p.temp].map(f64::to_bits))
                .collect();
            (bits, s.removed, s.nb.builds, s.steps)
        })
    };
    let total = 15_000;
    let single = go(1, &vec![1; total]);
    assert!(single.1 > 0, "some particles must leave: {}", single.1);
    assert!(single.2 > 10, "the list must be rebuilt: {}", single.2);
    for (threads, chunks) in [
        (1, vec![7, 993, 4_000, 10_000]),
        (2, vec![5_000; 3]),
        (2, vec![1; total]),
    ] {
        let r = go(threads, &chunks);
        assert_eq!(r.3, total as u64);
        assert_eq!(
            (r.1, r.2),
            (single.1, single.2),
            "{threads} threads, chunks {:?}",
            &chunks[..1]
        );
        assert!(
            r.0 == single.0,
            "{threads} threads: the state differs from single steps"
        );
    }
}

/// Particles that run off the base edge leave and are counted, never silently lost.
#[test]
fn fallen_particles_are_removed_and_counted() {
    let mut s = solver(
        "scenes/paper-default.toml",
        &["fill.count=200", "simulation.dt_s=4e-6"],
    );
    let n0 = s.particles.len();
    run(&mut s, 40_000, |_| false);
    assert_eq!(
        s.removed, 0,
        "nothing leaves while the cylinder holds the fill"
    );
    s.release();
    run(&mut s, 100_000, |s| s.removed > 20);
    assert!(s.removed > 20);
    assert_eq!(s.particles.len() + s.removed, n0);
    let zmin = s.params.removal_z_m.unwrap();
    assert!(s.particles.iter().all(|p| p.pos.z >= zmin));
}

/// A checkpoint restored into a fresh solver continues bit for bit like the original run
/// (JSON keeps every f64 exactly; histories are matched by id).
#[test]
fn checkpoint_restore_continues_bit_for_bit() {
    use repose::output::Checkpoint;
    let sets = ["fill.count=300", "fill.packing=\"lattice\""];
    let mut a = solver("scenes/paper-default.toml", &sets);
    run(&mut a, 2_000, |_| false);
    let json = serde_json::to_string(&Checkpoint::of(&a, "test")).unwrap();
    let cp: Checkpoint = serde_json::from_str(&json).unwrap();
    let mut b = solver("scenes/paper-default.toml", &sets);
    cp.restore_into(&mut b).unwrap();
    assert!(a.pair_contact_count() > 100);
    assert_eq!(a.pair_contact_count(), b.pair_contact_count());
    for _ in 0..2_000 {
        a.step().unwrap();
        b.step().unwrap();
    }
    let bits = |s: &Solver| -> Vec<u64> {
        s.particles
            .iter()
            .flat_map(|p| [p.pos.x, p.pos.y, p.pos.z, p.vel.z, p.omega.x].map(f64::to_bits))
            .collect()
    };
    assert!(bits(&a) == bits(&b), "restored run diverged");
}

/// Issue 11: a sphere thrown at the base faster than a step can resolve (1,000-10,000 m/s:
/// 0.5-5 radii a step at 1e-6 s) stops the run with its speed against the step, from any
/// height, and is never counted as removed (at 3,000 m/s it used to fly through the thin
/// base and count as "removed"). One thrown at 3 m/s (0.0015 radii a step) bounces.
#[test]
fn sphere_thrown_through_the_base_stops_with_its_speed() {
    use repose::physics::StepError;
    for speed in [1e3, 3e3, 1e4] {
        for height in [0.0021, 0.05, 1.0] {
            let mut s = Solver::new(thrown(speed, height)).expect("solver");
            let err = s.advance(20_000).expect_err("too fast to resolve");
            let msg = err.to_string();
            assert!(
                matches!(err, StepError::TooFast { id: Some(0), .. }),
                "{speed} m/s from {height} m: {msg}"
            );
            assert_eq!(s.removed, 0, "{speed} m/s from {height} m: {msg}");
            // The first drift already breaks the limit: it stops there.
            assert!(s.steps <= 1, "stopped after {} steps", s.steps);
            assert!(msg.contains("m/s") && msg.contains("dt <="), "{msg}");
        }
    }
    let mut s = Solver::new(thrown(3.0, 0.01)).expect("solver");
    s.advance(10_000).expect("3 m/s is resolved");
    assert_eq!(s.removed, 0);
    assert!(
        s.particles[0].vel.z > 0.0,
        "it bounced: {}",
        s.particles[0].vel
    );
}

/// A sphere removed with its centre over the base disk can only have come through it: it
/// counts in `lost_through_walls` (the tradeoff fails such a run); one that fell past the
/// edge counts only as removed. (Started under the base, as no resolved step gets there.)
#[test]
fn removed_under_the_base_counts_as_lost_through_it() {
    for (x, lost) in [(0.0, 1), (0.015, 1), (0.03, 0)] {
        let mut p = thrown(1.0, -0.008);
        p.explicit[0].position[0] = x;
        let mut s = Solver::new(p).expect("solver");
        s.advance(20_000).expect("resolved");
        assert_eq!(s.removed, 1, "x = {x}");
        assert_eq!(s.lost_through_walls, lost, "x = {x}");
    }
}

/// `simulation.neighbour_skin_m` is speed only: a pair touches only when it is listed
/// whatever the skin, non-touching slots add +0.0, and histories move by id, so the same
/// collapsing column gives the same bits with a skin of 0.02, 0.1 (the default) and 0.5
/// diameters, while the rebuilds differ several-fold.
#[test]
fn neighbour_skin_changes_no_bit() {
    let go = |skin: Option<f64>| {
        let mut sets = vec![
            "fill.count=400".to_string(),
            "fill.packing=\"lattice\"".to_string(),
            "simulation.dt_s=4e-6".to_string(),
            "base.radius_m=0.012".to_string(),
        ];
        if let Some(m) = skin {
            sets.push(format!("simulation.neighbour_skin_m={m:?}"));
        }
        let mut s = solver("scenes/paper-default.toml", &strs(&sets));
        s.release();
        s.advance(8_000).unwrap();
        let bits: Vec<u64> = s
            .particles
            .iter()
            .flat_map(|p| [p.pos.x, p.pos.z, p.vel.y, p.omega.x].map(f64::to_bits))
            .collect();
        (bits, s.removed, s.nb.builds)
    };
    let default = go(None);
    assert_eq!(default, go(Some(0.0004)), "0.1 diameters is the default");
    let (thin, thick) = (go(Some(0.00008)), go(Some(0.002)));
    assert_eq!(thin.0, default.0, "skin 0.02 d");
    assert_eq!(thick.0, default.0, "skin 0.5 d");
    assert_eq!((thin.1, thick.1), (default.1, default.1));
    assert!(
        thin.2 > 2 * default.2 && default.2 > 2 * thick.2,
        "rebuilds {} / {} / {}",
        thin.2,
        default.2,
        thick.2
    );
}
