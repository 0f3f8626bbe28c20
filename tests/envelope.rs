//! The stability envelope (issue 11 section 2): each method's limit as `physics::limits`
//! predicts it, measured where the method fails on a small scene. docs/envelope/README.md has
//! the figures these print (`cargo test --release --test envelope -- --nocapture`).

mod common;

use common::*;
use repose::physics::limits::{self, ContactLimits};
use repose::physics::{Solver, StepError};

/// Two Table 1 spheres meeting head-on at `v` m/s with restitution `e` at time step `dt`:
/// the achieved restitution, or the error that stopped the run.
fn impact(e: f64, v: f64, dt: f64) -> Result<f64, String> {
    let mut sets = pair_impact_sets(e, v, false);
    sets.push(format!("simulation.dt_s={dt:?}"));
    sets.push("simulation.dt_past_rayleigh=true".into());
    let mut s = cpu("scenes/verify/hertz-impact.toml", &strs(&sets));
    let mut touched = false;
    for _ in 0..1_000_000 {
        s.step().map_err(|e| e.to_string())?;
        let c = s.pair_contact_count() > 0;
        touched |= c;
        if touched && !c {
            break;
        }
    }
    Ok((s.particles[1].vel.x - s.particles[0].vel.x) / v)
}

/// The Rayleigh time of a Table 1 sphere, s.
fn rayleigh() -> f64 {
    params("scenes/verify/hertz-impact.toml", &[]).rayleigh_time_s
}

/// Least-squares slope of log(y) against log(x).
fn log_slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// The impact's restitution error against dt: first order with damping (the damping force
/// reads the velocity of the half kick, half a step old), second order without (velocity
/// Verlet on a conservative force). A wrong order of the passes (a force from a stale
/// position, damping from the last step's velocity) moves these slopes.
#[test]
fn restitution_error_order_in_dt() {
    let t_r = rayleigh();
    let fractions = [0.01, 0.02, 0.05, 0.1, 0.2];
    let damped: Vec<(f64, f64)> = fractions
        .iter()
        .map(|&f| (f, (impact(0.3, 1.0, f * t_r).unwrap() / 0.3 - 1.0).abs()))
        .collect();
    let elastic_fr = [0.2, 0.3, 0.5, 0.7];
    let elastic: Vec<(f64, f64)> = elastic_fr
        .iter()
        .map(|&f| (f, (impact(1.0, 1.0, f * t_r).unwrap() - 1.0).abs()))
        .collect();
    let (p_d, p_e) = (log_slope(&damped), log_slope(&elastic));
    eprintln!("e = 0.3 relative error vs dt/T_R {damped:?}: order {p_d:.2}");
    eprintln!("e = 1 error vs dt/T_R {elastic:?}: order {p_e:.2}");
    assert!((0.7..1.5).contains(&p_d), "damped order {p_d}");
    assert!((1.5..3.2).contains(&p_e), "elastic order {p_e}");
    // At the study's step the error is small, at 0.2 T_R a few percent (Table 1's e = 0.3).
    assert!(damped[0].1 < 0.005 && damped[4].1 < 0.1, "{damped:?}");
    // The schema's default step, 0.2 T_R, reads a low restitution lower still (the README's
    // figure): e = 0.1 comes out some 17% low at 1 m/s, at 0.05 T_R within 5%.
    let low = |f: f64| impact(0.1, 1.0, f * t_r).unwrap() / 0.1 - 1.0;
    let (at_default, at_005) = (low(0.2), low(0.05));
    eprintln!(
        "e = 0.1: {:+.1}% at 0.2 T_R, {:+.1}% at 0.05 T_R",
        100.0 * at_default,
        100.0 * at_005
    );
    assert!((-0.22..-0.12).contains(&at_default), "{at_default}");
    assert!(at_005.abs() < 0.05, "{at_005}");
}

/// The impact fails (achieved restitution off by half or more) at a step near the normal
/// mode's Verlet limit at the peak overlap; damping brings it in somewhat.
#[test]
fn impact_fails_near_the_verlet_limit_of_its_peak_overlap() {
    let t_r = rayleigh();
    let m_star = 0.5 * mass();
    let pp = params("scenes/verify/hertz-impact.toml", &[]).pairs[0];
    let predicted = ContactLimits::of_impact(&pp, 0.5 * R, m_star, 1.0).normal_s;
    for e in [1.0, 0.3] {
        let fails = (1..60)
            .map(|k| 0.1 * k as f64 * t_r)
            .find(|&dt| impact(e, 1.0, dt).map_or(true, |got| (got / e - 1.0).abs() > 0.5))
            .expect("fails somewhere below 6 T_R");
        let ratio = fails / predicted;
        eprintln!(
            "e = {e}: the impact fails at dt = {:.2} T_R; predicted (undamped, peak overlap) {:.2} T_R: {ratio:.2}",
            fails / t_r,
            predicted / t_r
        );
        assert!((0.6..1.25).contains(&ratio), "e = {e}: {ratio}");
    }
}

/// One sphere resting on the plane of scenes/verify/wall-impact.toml under gravity (e = 1,
/// so no damping hides a growing mode), at its static Hertz overlap, nudged by `nudge` m/s
/// (normal: along z; tangential: along x) and run 4,000 steps of `dt`: the largest
/// displacement from rest, normal or tangential, over the first nudge's own scale.
fn nudged(dt: f64, tangential: bool) -> f64 {
    let p0 = params("scenes/verify/wall-impact.toml", &[]);
    let pp = p0.pair(0, 0);
    let delta = limits::static_overlap_m(pp, R, mass() * 9.81);
    let nudge = 1e-6;
    let v = if tangential {
        [nudge, 0.0, 0.0]
    } else {
        [0.0, 0.0, nudge]
    };
    let sets = [
        "materials.particle.restitution=1.0".to_string(),
        "materials.particle.sliding_friction=0.5".to_string(),
        "simulation.gravity_m_s2=[0.0,0.0,-9.81]".to_string(),
        format!("particles.0.position_m=[0.0,0.0,{:?}]", R - delta),
        format!(
            "particles.0.velocity_m_s=[{:?},{:?},{:?}]",
            v[0], v[1], v[2]
        ),
        format!("simulation.dt_s={dt:?}"),
        "simulation.dt_past_rayleigh=true".to_string(),
    ];
    let mut s = cpu("scenes/verify/wall-impact.toml", &strs(&sets));
    let start = s.particles[0].pos;
    let mut largest: f64 = 0.0;
    for _ in 0..4000 {
        if s.step().is_err() {
            return f64::INFINITY;
        }
        let d = s.particles[0].pos - start;
        largest = largest.max(if tangential { d.x.abs() } else { d.z.abs() });
    }
    // The nudge alone moves the sphere about nudge / omega; dt * nudge is of that order.
    largest / (nudge * dt)
}

/// The smallest step (as a factor of `limit`) on a 1% grid at which the nudged resting
/// sphere's motion grows fivefold over its stable size (a tangential mode that grows soon
/// slides, and the Coulomb limit caps it near sevenfold).
fn measured_limit(limit: f64, tangential: bool) -> f64 {
    let stable = nudged(0.5 * limit, tangential);
    (80..130)
        .map(|k| k as f64 * 0.01)
        .find(|&f| nudged(f * limit, tangential) > 5.0 * stable.max(1.0))
        .unwrap_or(f64::INFINITY)
}

/// A resting contact is the linear spring of Verlet's limit: its normal and its sticking
/// tangential mode grow from a nudge exactly past omega dt = 2, omega from the static Hertz
/// stiffness (and, tangentially, the spin's share of the mobility, 3.5 / m).
#[test]
fn resting_contact_goes_unstable_at_the_verlet_limit() {
    let p0 = params("scenes/verify/wall-impact.toml", &[]);
    let pp = p0.pair(0, 0);
    let delta = limits::static_overlap_m(pp, R, mass() * 9.81);
    let lim = ContactLimits::at(pp, R, mass(), delta);
    let t_r = p0.rayleigh_time_s;
    for (name, limit, tangential) in [
        ("normal", lim.normal_s, false),
        ("tangential", lim.tangential_s, true),
    ] {
        let f = measured_limit(limit, tangential);
        eprintln!(
            "{name}: predicted {limit:.3e} s ({:.2} T_R) at the static overlap {delta:.3e} m; \
             grows from {f:.2} of it",
            limit / t_r
        );
        assert!(
            (0.97..1.06).contains(&f),
            "{name}: grows from {f} of the prediction"
        );
    }
}

/// One sphere resting on the plane as in [`nudged`], without sliding friction (so its
/// rolling spring turns its spin alone, inertia I), with EPSD rolling resistance mu_r = 5 and
/// no rolling dashpot, its spin nudged by 1e-6 rad/s about y, run 4,000 steps of `dt`: the
/// largest spin over the nudge.
fn spun(dt: f64) -> f64 {
    let p0 = params("scenes/verify/wall-impact.toml", &[]);
    let delta = limits::static_overlap_m(p0.pair(0, 0), R, mass() * 9.81);
    let nudge = 1e-6;
    let sets = [
        "physics.rolling_resistance=true".to_string(),
        "materials.particle.rolling_friction=5.0".to_string(),
        "materials.particle.rolling_damping=0.0".to_string(),
        "materials.particle.restitution=1.0".to_string(),
        "simulation.gravity_m_s2=[0.0,0.0,-9.81]".to_string(),
        format!("particles.0.position_m=[0.0,0.0,{:?}]", R - delta),
        "particles.0.velocity_m_s=[0.0,0.0,0.0]".to_string(),
        format!("particles.0.angular_velocity_rad_s=[0.0,{nudge:?},0.0]"),
        format!("simulation.dt_s={dt:?}"),
        "simulation.dt_past_rayleigh=true".to_string(),
    ];
    let mut s = cpu("scenes/verify/wall-impact.toml", &strs(&sets));
    let mut largest: f64 = 0.0;
    for _ in 0..4000 {
        if s.step().is_err() {
            return f64::INFINITY;
        }
        largest = largest.max(s.particles[0].omega.length());
    }
    largest / nudge
}

/// The rolling spring is a linear spring on the spin too: a nudged spin on a resting
/// contact grows exactly past omega dt = 2, omega from 2.25 k_n mu_r^2 R*^2 over the sphere's
/// spin inertia (`ContactLimits::with_rolling`). At mu_r = 5 that limit is 0.10 of the normal
/// mode's: the study's heap at 0.5 T_R and mu_r = 5 runs past it (docs/speed-accuracy.md).
#[test]
fn rolling_spring_goes_unstable_at_its_verlet_limit() {
    let p0 = params(
        "scenes/verify/wall-impact.toml",
        &strs(&["materials.particle.rolling_friction=5.0".to_string()]),
    );
    let pp = p0.pair(0, 0);
    let delta = limits::static_overlap_m(pp, R, mass() * 9.81);
    let lim = ContactLimits::at(pp, R, mass(), delta).with_rolling(
        pp,
        R,
        limits::SPHERE_INERTIA * mass() * R * R,
    );
    let limit = lim.rolling_s.expect("a rolling limit");
    assert!(
        limit < 0.2 * lim.normal_s,
        "{limit} against {}",
        lim.normal_s
    );
    let stable = spun(0.5 * limit);
    let f = (80..130)
        .map(|k| k as f64 * 0.01)
        .find(|&f| spun(f * limit) > 5.0 * stable.max(1.0))
        .unwrap_or(f64::INFINITY);
    eprintln!("rolling: predicted {limit:.3e} s at the static overlap {delta:.3e} m; grows from {f:.2} of it");
    assert!(
        (0.97..1.06).contains(&f),
        "rolling: grows from {f} of the prediction"
    );
}

/// `repose check` (and `repose run`) warn past the Verlet limit, naming the mode:
/// paper-fast's 0.5 T_R at mu_r = 10 is 3.27 of the rolling mode's limit (its heap 19-26
/// deg low), at Table 1's 0.15 0.59 of the tangential one's (no warning); and past a
/// quarter of the rolling mode's limit, where the angle is biased though stable.
#[test]
fn check_warns_past_the_verlet_limit_naming_the_mode() {
    let warning = |mu: f64| {
        let sets = [
            format!("materials.particle.rolling_friction={mu:?}"),
            format!("materials.wall.rolling_friction={mu:?}"),
        ];
        let p = params("scenes/paper-fast.toml", &strs(&sets));
        repose::run::check(&p, 1)
            .lines
            .into_iter()
            .find(|l| l.starts_with("warning: dt is"))
    };
    let w = warning(10.0).expect("a warning at mu_r = 10");
    assert!(
        w.contains("3.27 of the Verlet limit of the contact's rolling mode (5.581e-6 s"),
        "{w}"
    );
    assert!(w.contains("simulation.dt_s=5.55e-6 or less"), "{w}");
    assert_eq!(warning(0.15), None);
    // Inside the limit but past ROLLING_ACCURATE (0.25) of the rolling spring's: at
    // mu_r = 1 the step is 0.33 of it (5.581e-5 s), stable but biased; at 0.5, 0.16 of it.
    let w = warning(1.0).expect("a warning at mu_r = 1");
    assert!(
        w.contains("0.33 of the Verlet limit of the contact's rolling mode (5.581e-5 s")
            && w.contains("stable, but the angle comes out biased")
            && w.contains("simulation.dt_s=1.39e-5 or less"),
        "{w}"
    );
    assert_eq!(warning(0.5), None);
}

/// `repose sweep` warns, in one line before it runs, of the runs past the Verlet limit: the
/// tiny heap at 0.5 T_R, mu_r 0.15, 2 and 10 over 3 seeds: the three at 10 (2.63 of the
/// rolling mode's limit); and in another line the three at 2, inside it but past a quarter
/// of it (0.53).
#[test]
fn a_sweep_warns_of_its_runs_past_the_verlet_limit() {
    let dir = common::files::temp_dir("verlet-sweep");
    let scene = repose::scene::shipped("tests/data/tiny-heap.toml");
    let f = dir.join("s.toml");
    std::fs::write(
        &f,
        format!(
            "name = \"warn\"\nscene = {scene:?}\n\
             set = [\"render.stills=[]\", \"render.video=[]\", \"simulation.dt_rayleigh=0.5\"]\n\
             seeds = [1, 2, 3]\n[[parameters]]\npath = \"materials.particle.rolling_friction\"\n\
             also = [\"materials.wall.rolling_friction\"]\nvalues = [0.15, 2.0, 10.0]\n"
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let o = common::files::repose(&[
        "sweep",
        f.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", common::files::show(&o));
    let err = common::files::text(&o.stderr);
    assert!(
        err.contains("warning: 3 of 9 runs are past the contact's Verlet limit")
            && err.contains("2.63 of the rolling mode's")
            && err.contains("warning: 3 of 9 runs step past 0.25 of the rolling spring's")
            && err.contains("rolling_friction=2_seed=3: 0.53 of it"),
        "{err}"
    );
}

/// Two fixed spheres of scenes/verify/heat-pair.toml at 400 and 300 K: the explicit heat
/// update keeps them inside 300-400 K up to the heat number dt s h / (m c_p) = 1, and past it
/// the run stops naming the largest stable scale (the prediction from the contact's h).
#[test]
fn heat_update_stops_past_its_explicit_limit() {
    let p0 = params("scenes/verify/heat-pair.toml", &[]);
    let s0 = Solver::new(p0.clone()).unwrap();
    let h = s0.conductance_sum(0);
    let cp = p0.materials[0].heat_capacity_j_kg_k;
    let predicted = mass() * cp / (p0.dt_s * h) * limits::HEAT_EXPLICIT_LIMIT;
    let run = |scale: f64| -> Result<(), StepError> {
        let sets = [format!("physics.heat_time_scale={scale:?}")];
        let mut s = cpu("scenes/verify/heat-pair.toml", &strs(&sets));
        s.advance(2000)?;
        let t = [s.particles[0].temp, s.particles[1].temp];
        assert!(t.iter().all(|t| (300.0..=400.0).contains(t)), "{t:?}");
        Ok(())
    };
    // The first scale (on a 0.5% grid) at which the run stops.
    let fails = (190..210)
        .map(|k| k as f64 * 0.005)
        .find(|&f| run(f * predicted).is_err())
        .expect("stops below 1.05 of the prediction");
    eprintln!("heat: predicted largest scale {predicted:.4e}; stops from {fails:.3} of it");
    assert!((0.995..1.011).contains(&fails), "{fails}");
    let err = run(1.2 * predicted).unwrap_err().to_string();
    assert!(err.contains("heat_time_scale <="), "{err}");
    let named: f64 = err
        .split("heat_time_scale <= ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .expect("a scale in the message");
    assert!(rel_err(named, predicted) < 0.01, "{named} vs {predicted}");
}

/// Plain f32 positions lose a step shorter than half an ulp of the position
/// (`limits::f32_half_ulp_m`): a sphere creeping 1e-9 m a step (scenes/verify/creep.toml's)
/// keeps its travel within 10% while half an ulp is below a twentieth of the step, and loses
/// all of it once half an ulp passes the step (from 0.03 m out). The GPU's fixed-point
/// positions hold it (tests/gpu.rs, gpu_fixed_point_keeps_a_creep_that_f32_loses).
#[test]
fn plain_f32_positions_lose_a_creep_where_half_an_ulp_passes_it() {
    let step = 1e-9;
    let travel = |x0: f64| {
        let mut x = x0 as f32;
        for _ in 0..1000 {
            x += step as f32;
        }
        ((x as f64 - (x0 as f32) as f64) - 1000.0 * step).abs() / (1000.0 * step)
    };
    let mut lost_from = f64::INFINITY;
    for k in -14..0 {
        let x0 = 1.3 * 2f64.powi(k);
        let half_ulp = limits::f32_half_ulp_m(x0);
        let err = travel(x0);
        eprintln!("x {x0:.3e} m: half ulp {half_ulp:.2e} m, travel error {err:.3}");
        if half_ulp > step {
            assert!(err > 0.99, "x {x0}: {err}");
            lost_from = lost_from.min(x0);
        } else if half_ulp < 0.05 * step {
            assert!(err < 0.1, "x {x0}: {err}");
        }
    }
    // 1e-9 m is lost from x = 2^-5 m = 0.031 m (half ulp 1.9e-9 m) out.
    assert!((0.03..0.05).contains(&lost_from), "{lost_from}");
}

/// Softening E: an impact's peak overlap grows as E^(-2/5) (Hertz), so the modulus at which
/// an impact at `v` reaches the overlap limit (5% of the radius) is predicted; the pair
/// impact passes the limit within 3% of that modulus (on a grid of 2%).
#[test]
fn softened_modulus_passes_the_overlap_limit_where_hertz_says() {
    let v = 1.0;
    let e0 = 1e8;
    let peak = |e_pa: f64| {
        let mut sets = pair_impact_sets(1.0, v, false);
        sets.push(format!("materials.particle.youngs_modulus_pa={e_pa:?}"));
        sets.push("simulation.dt_rayleigh=0.02".into());
        let mut s = cpu("scenes/verify/hertz-impact.toml", &strs(&sets));
        let mut touched = false;
        for _ in 0..1_000_000 {
            s.step().unwrap();
            let c = s.pair_contact_count() > 0;
            touched |= c;
            if touched && !c {
                break;
            }
        }
        s.peak_overlap_ratio
    };
    let pp = params("scenes/verify/hertz-impact.toml", &[]).pairs[0];
    let at_e0 = ContactLimits::of_impact(&pp, 0.5 * R, 0.5 * mass(), v).overlap_m / R;
    // delta ~ E*^(-2/5): the limit's modulus.
    let predicted = e0 * (at_e0 / limits::OVERLAP_LIMIT).powf(2.5);
    let measured = (0..100)
        .map(|k| 0.2 * e0 * 0.98f64.powi(k))
        .find(|&e| peak(e) > limits::OVERLAP_LIMIT)
        .expect("passes the limit above E / 40");
    let got = peak(e0);
    eprintln!(
        "overlap at E: {got:.4} of R (Hertz {at_e0:.4}); passes {} at E = {measured:.3e} Pa, predicted {predicted:.3e} Pa",
        limits::OVERLAP_LIMIT
    );
    assert!(rel_err(got, at_e0) < 0.01, "{got} vs {at_e0}");
    assert!(
        rel_err(measured, predicted) < 0.03,
        "{measured} vs {predicted}"
    );
}

/// The pixel size: the test heap (tests/data/heap, 131 spheres of 4 mm after run-off) measured
/// at 0.05-2 mm against 0.025 mm moves its equal-area angle by less than
/// `limits::pixel_angle_bound_deg`, which grows linearly in the pixel.
#[test]
fn pixel_size_moves_the_angle_within_its_bound() {
    let root = repose::scene::shipped("");
    let (_, p) = repose::scene::load(&root.join("tests/data/heap/scene.toml"), &[]).unwrap();
    let cp =
        repose::output::Checkpoint::load(&root.join("tests/data/heap/checkpoint.json")).unwrap();
    let spheres: Vec<[f64; 4]> = cp
        .particles
        .iter()
        .map(|q| [q.pos.x, q.pos.y, q.pos.z, q.radius])
        .collect();
    let (centre, radius) = p.base_disk().unwrap();
    let angle = |px_mm: f64| {
        repose::measure::measure_heap(&spheres, centre, 2.0 * radius, 4, px_mm * 1e-3)
            .unwrap()
            .0
            .angle_deg
    };
    let fine = angle(0.025);
    let mut worst_share: f64 = 0.0;
    for px in [0.05, 0.1, 0.2, 0.5, 1.0, 2.0] {
        let a = angle(px);
        let moved = (a - fine).abs();
        let bound = limits::pixel_angle_bound_deg(px * 1e-3, 2.0 * radius, fine);
        eprintln!("pixel {px} mm: angle {a:.3} deg, moved {moved:.3} of the bound {bound:.3}");
        assert!(
            moved <= bound,
            "pixel {px} mm: moved {moved} > bound {bound}"
        );
        worst_share = worst_share.max(moved / bound);
    }
    eprintln!("largest share of the bound: {worst_share:.2}");
}

/// The mechanical energy (`physics::energy`) of an elastic pair impact stays put through the
/// contact to Verlet's fluctuation (the Hertz spring's (8/15) E* sqrt(R*) delta^(5/2) takes
/// what the kinetic energy gives up: without it the sum would drop to 0 at the peak and
/// "rise" by all of it after); a resting sphere nudged past the normal Verlet limit gains
/// energy beyond the tolerance, below it does not.
#[test]
fn mechanical_energy_rises_only_past_the_verlet_limit() {
    use repose::physics::energy::{EnergyWatch, ENERGY_GAIN_TOLERANCE};
    let t_r = rayleigh();
    let mut sets = pair_impact_sets(1.0, 1.0, false);
    sets.push(format!("simulation.dt_s={:?}", 0.02 * t_r));
    let mut s = cpu("scenes/verify/hertz-impact.toml", &strs(&sets));
    let mut watch = EnergyWatch::default();
    watch.sample(s.mechanical_energy());
    let mut in_contact = 0;
    for _ in 0..3000 {
        s.step().unwrap();
        in_contact += (s.pair_contact_count() > 0) as usize;
        watch.sample(s.mechanical_energy());
    }
    let elastic = watch.rise_ratio().unwrap();
    eprintln!("elastic impact ({in_contact} steps in contact): rise {elastic:.2e}");
    assert!(in_contact > 100, "{in_contact}");
    assert!(elastic < 0.2 * ENERGY_GAIN_TOLERANCE, "{elastic}");

    let p0 = params("scenes/verify/wall-impact.toml", &[]);
    let pp = p0.pair(0, 0);
    let delta = limits::static_overlap_m(pp, R, mass() * 9.81);
    let limit = ContactLimits::at(pp, R, mass(), delta).normal_s;
    let rise = |f: f64| {
        let sets = [
            "materials.particle.restitution=1.0".to_string(),
            "simulation.gravity_m_s2=[0.0,0.0,-9.81]".to_string(),
            format!("particles.0.position_m=[0.0,0.0,{:?}]", R - delta),
            "particles.0.velocity_m_s=[0.0,0.0,1e-6]".to_string(),
            format!("simulation.dt_s={:?}", f * limit),
            "simulation.dt_past_rayleigh=true".to_string(),
        ];
        let mut s = cpu("scenes/verify/wall-impact.toml", &strs(&sets));
        let mut watch = EnergyWatch::default();
        watch.sample(s.mechanical_energy());
        for _ in 0..4000 {
            if s.step().is_err() {
                break;
            }
            watch.sample(s.mechanical_energy());
        }
        watch.rise_ratio().unwrap()
    };
    let (below, above) = (rise(0.97), rise(1.05));
    eprintln!("resting sphere: energy rise {below:.2e} at 0.97 of the limit, {above:.2e} at 1.05");
    assert!(below < 0.1 * ENERGY_GAIN_TOLERANCE, "{below}");
    assert!(above > ENERGY_GAIN_TOLERANCE, "{above}");
}

/// `repose envelope` end to end on the tiny heap: a 2 x 2 sweep of dt / T_R by E against a
/// reference of the scene's own step. The cell at the reference's own settings is the same
/// runs (error 0, accurate); 3 T_R is unstable (the runs stop); E / 100 at 0.2 T_R finishes
/// with overlaps past 5% (stable, failed); the predicted limit falls with E.
#[test]
fn envelope_report_on_the_tiny_heap() {
    use repose::tradeoff::analysis::Verdict;
    let dir = common::files::temp_dir("envelope-report");
    let scene = repose::scene::shipped("tests/data/tiny-heap.toml");
    let sweep = |name: &str, body: &str| {
        let p = dir.join(format!("{name}.toml"));
        std::fs::write(
            &p,
            format!(
                "name = \"{name}\"\nscene = {scene:?}\nset = [\"simulation.dt_past_rayleigh=true\"]\n\
                 seeds = [1, 2]\n{body}"
            ),
        )
        .unwrap();
        let out = dir.join(name);
        let o = common::files::repose(&[
            "sweep",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        (out, o)
    };
    let (reference, o) = sweep(
        "reference",
        "[[parameters]]\npath = \"simulation.dt_rayleigh\"\nvalues = [0.2]\n",
    );
    assert!(o.status.success(), "{}", common::files::show(&o));
    let (grid, _) = sweep(
        "grid",
        "[[parameters]]\npath = \"simulation.dt_rayleigh\"\nvalues = [0.2, 3.0]\n\
         [[parameters]]\npath = \"materials.particle.youngs_modulus_pa\"\n\
         also = [\"materials.wall.youngs_modulus_pa\"]\nvalues = [1e8, 1e6]\n",
    );
    let o = common::files::repose(&[
        "envelope",
        grid.to_str().unwrap(),
        "--reference",
        reference.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", common::files::show(&o));
    let cells: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(grid.join("envelope.json")).unwrap())
            .unwrap();
    let cell = |dt: f64, e: f64| {
        cells
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["dt_over_rayleigh"] == dt && c["modulus_factor"] == e)
            .unwrap_or_else(|| panic!("no cell {dt}, {e}: {cells}"))
            .clone()
    };
    let own = cell(0.2, 1.0);
    assert_eq!(own["equal_area"]["error"], 0.0, "{own}");
    assert_eq!(
        own["verdict"],
        serde_json::json!(Verdict::Accurate),
        "{own}"
    );
    let fast = cell(3.0, 1.0);
    assert_eq!(fast["runs_done"], 0, "{fast}");
    assert_eq!(fast["unstable"], true, "{fast}");
    let soft = cell(0.2, 0.01);
    assert_eq!(soft["runs_failed"], 0, "{soft}");
    assert_eq!(soft["unstable"], false, "{soft}");
    assert_eq!(
        soft["verdict"],
        serde_json::json!(Verdict::Failed),
        "{soft}"
    );
    let (stiff, softer) = (
        own["predicted_limit"].as_f64().unwrap(),
        soft["predicted_limit"].as_f64().unwrap(),
    );
    assert!(
        softer < stiff && stiff > 0.3 && stiff < 2.0,
        "{stiff} {softer}"
    );
    // Issue 25: a reference that is not one setting of the sweep's scene made every cell
    // "biased"; now refused by name: the sweep itself, a sweep of several values, another
    // scene's reference (its sweep.json naming another scene).
    let other = dir.join("other-reference");
    std::fs::create_dir_all(&other).unwrap();
    let plan = std::fs::read_to_string(reference.join("sweep.json")).unwrap();
    let elsewhere = scene
        .to_str()
        .unwrap()
        .replace("tiny-heap.toml", "elsewhere.toml");
    std::fs::write(
        other.join("sweep.json"),
        plan.replace(scene.to_str().unwrap(), &elsewhere),
    )
    .unwrap();
    // (A plan that does not parse, found by tests/fuzz_envelope.rs, named no --reference.)
    let garbled = dir.join("garbled-reference");
    std::fs::create_dir_all(&garbled).unwrap();
    std::fs::write(garbled.join("sweep.json"), "{\"sweep\": 3}").unwrap();
    for (r, want) in [
        (&grid, "that is the envelope sweep itself"),
        (&other, "a reference of"),
        (&garbled, "sweep.json is not a sweep plan"),
    ] {
        let o = common::files::repose(&[
            "envelope",
            grid.to_str().unwrap(),
            "--reference",
            r.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1), "{}", common::files::show(&o));
        let err = common::files::text(&o.stderr);
        assert!(
            err.contains(want) && err.contains("--reference"),
            "{want}: {}",
            common::files::show(&o)
        );
    }
    let wide = dir.join("wide");
    std::fs::create_dir_all(&wide).unwrap();
    std::fs::copy(grid.join("sweep.json"), wide.join("sweep.json")).unwrap();
    let o = common::files::repose(&[
        "envelope",
        grid.to_str().unwrap(),
        "--reference",
        wide.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", common::files::show(&o));
    assert!(
        common::files::text(&o.stderr).contains("sweeps simulation.dt_rayleigh over 2 values"),
        "{}",
        common::files::show(&o)
    );
    for f in ["index.md", "envelope.csv", "envelope.png"] {
        assert!(grid.join(f).exists(), "{f}");
    }
}
