//! The GPU solver against the closed forms of docs/model.md 2 (the same scenes and
//! tolerances as tests/physics.rs) and against the CPU reference. Runs on whatever Vulkan
//! adapter is present; on machines without a GPU that is lavapipe (scripts/test installs
//! it). A missing adapter fails these tests with the install hint: they are never skipped.
//!
//! Long verification runs use dt = 5e-6 s (0.14 T_R) instead of 1e-6 s to keep lavapipe's
//! per-dispatch cost in bounds; the closed forms do not depend on dt and the CPU passes the
//! same checks at that step (`cpu_passes_the_same_checks_at_the_larger_step`).

mod common;

use common::*;
use glam::DVec3;
use repose::gpu::{GpuContext, GpuSolver};
use repose::physics::Particle;

fn gpu(rel: &str, sets: &[&str]) -> GpuSolver {
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"));
    GpuSolver::new(ctx, params(rel, sets)).unwrap_or_else(|e| panic!("{e:#}"))
}

fn particles(g: &GpuSolver) -> Vec<Particle> {
    g.checkpoint(0, "test").unwrap().particles
}

/// Step one at a time until the contact (any overlap) has begun and ended; returns the
/// particles then, the steps in contact and the peak overlap ratio.
fn through_one_contact(g: &mut GpuSolver, max: u64) -> (Vec<Particle>, u64, f64) {
    let (mut touched, mut steps, mut peak) = (false, 0, 0.0f64);
    for _ in 0..max {
        g.advance(1).unwrap();
        let r = g.max_overlap_ratio(0);
        if r > 0.0 {
            touched = true;
            steps += 1;
            peak = peak.max(r);
        } else if touched {
            return (particles(g), steps, peak);
        }
    }
    panic!("the contact did not end in {max} steps");
}

/// Hertz theory: duration and peak overlap within 1%, peak force within 1% (read at the step
/// of the largest overlap), elastic rebound.
#[test]
fn gpu_hertz_normal_impact_matches_theory() {
    let mut g = gpu("scenes/verify/hertz-impact.toml", &[]);
    let dt = g.params.dt_s;
    let (mut steps, mut peak, mut peak_force) = (0u64, 0.0f64, 0.0f64);
    let mut touched = false;
    for _ in 0..2000 {
        g.advance(1).unwrap();
        let r = g.max_overlap_ratio(0);
        if r > 0.0 {
            touched = true;
            steps += 1;
            if r > peak {
                peak = r;
                let c = g.checkpoint(0, "peak").unwrap();
                peak_force = c.contacts[0].2.normal_n;
            }
        } else if touched {
            break;
        }
    }
    let (d_th, f_th, t_th) =
        repose::physics::contact::hertz_impact(0.5 * mass(), 0.5 * R, e_star_table1(), 1.0);
    let t_c = steps as f64 * dt;
    let d = peak * R;
    eprintln!("gpu: t_c {t_c:.4e} vs {t_th:.4e}; delta {d:.4e} vs {d_th:.4e}; F {peak_force:.4e} vs {f_th:.4e}");
    assert!(rel_err(t_c, t_th) < 0.01);
    assert!(rel_err(d, d_th) < 0.01);
    assert!(rel_err(peak_force, f_th) < 0.01);
    let p = particles(&g);
    assert!(rel_err(p[1].vel.x - p[0].vel.x, 1.0) < 1e-3);
}

/// Rebound / impact speed = e within 0.5% at 0.5 and 2 m/s, sphere-sphere and sphere-wall;
/// clamped: the 1-DOF reference's raised value within 0.5%.
#[test]
fn gpu_restitution_equals_input() {
    let m = mass();
    for (e, clamp) in [
        (0.1, false),
        (0.3, false),
        (0.5, false),
        (0.9, false),
        (0.3, true),
    ] {
        let want_pair = reference_impact(e, 1.0, 0.5 * m, 0.5 * R, e_star_table1(), clamp).0;
        let want_wall = reference_impact(e, 1.0, m, R, e_star_table1(), clamp).0;
        for v in [0.5, 2.0] {
            let sets = pair_impact_sets(e, v, clamp);
            let mut g = gpu("scenes/verify/hertz-impact.toml", &strs(&sets));
            let (p, _, _) = through_one_contact(&mut g, 20_000);
            let pair = (p[1].vel.x - p[0].vel.x) / v;
            let sets = wall_impact_sets(e, v, clamp);
            let mut g = gpu("scenes/verify/wall-impact.toml", &strs(&sets));
            let (p, _, _) = through_one_contact(&mut g, 20_000);
            let wall = p[0].vel.z / v;
            eprintln!("gpu e {e} clamp {clamp} v {v}: pair {pair:.5} ({want_pair:.5}) wall {wall:.5} ({want_wall:.5})");
            assert!(rel_err(pair, want_pair) < 0.005);
            assert!(rel_err(wall, want_wall) < 0.005);
        }
    }
}

/// Gross sliding: v_t' and w' from the compressive normal impulse within 1% (see
/// tests/physics.rs for why it is the compressive one).
#[test]
fn gpu_oblique_impact_gross_sliding() {
    let (mu, vn, vt) = (0.1, 1.0, 2.0);
    for (e, clamp) in [(0.5, false), (0.9, false), (0.5, true)] {
        let sets = [
            format!("materials.particle.restitution={e}"),
            format!("physics.clamp_normal_force={clamp}"),
        ];
        let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
        let mut g = gpu("scenes/verify/oblique-impact.toml", &sets);
        let (p, _, _) = through_one_contact(&mut g, 20_000);
        let (e_ach, tensile) = reference_impact(e, vn, mass(), R, e_star_table1(), clamp);
        let j = 1.0 + e_ach + tensile;
        let (vt_want, w_want) = (vt - mu * j * vn, 2.5 * mu * j * vn / R);
        eprintln!(
            "gpu e {e} clamp {clamp}: v_t' {:.5} vs {vt_want:.5}, w' {:.3} vs {w_want:.3}",
            p[0].vel.x, p[0].omega.y
        );
        assert!(rel_err(p[0].vel.x, vt_want) < 0.01);
        assert!(rel_err(p[0].omega.y, w_want) < 0.01);
        assert!(rel_err(p[0].vel.z, e_ach * vn) < 0.005);
    }
}

/// Below the sliding limit the contact point keeps less than 20% of its tangential speed.
#[test]
fn gpu_oblique_impact_sticks_below_the_limit() {
    let mut g = gpu(
        "scenes/verify/oblique-impact.toml",
        &[
            "materials.particle.sliding_friction=0.5",
            "particles.0.velocity_m_s=[0.1,0.0,-1.0]",
        ],
    );
    let (p, _, _) = through_one_contact(&mut g, 20_000);
    let v_cp = p[0].vel.x - R * p[0].omega.y;
    eprintln!("gpu: contact point 0.1 -> {v_cp:.5}");
    assert!(v_cp.abs() < 0.02);
}

const DT_LONG: &str = "simulation.dt_s=5e-6";

/// First chunk end where the sphere's x velocity is no longer positive.
fn roll_to_stop(
    rolling: &mut dyn FnMut(u64) -> (f64, f64, f64),
    chunk: u64,
    max: u64,
) -> (f64, f64) {
    let mut done = 0;
    while done < max {
        let (t, x, v) = rolling(chunk);
        done += chunk;
        if v <= 0.0 {
            return (t, x);
        }
    }
    panic!("did not stop");
}

/// s = 7 v0^2 / (10 mu_r g), t = 7 v0 / (5 mu_r g) within 3% (stop found to 20 steps).
#[test]
fn gpu_rolling_sphere_stops_at_theory() {
    let (v0, mu_r, g0) = (0.1, 0.1, 9.81);
    let s_want = 7.0 * v0 * v0 / (10.0 * mu_r * g0);
    let t_want = 7.0 * v0 / (5.0 * mu_r * g0);
    let mut g = gpu("scenes/verify/rolling-plane.toml", &[DT_LONG]);
    let x0 = particles(&g)[0].pos.x;
    let (t, x) = roll_to_stop(
        &mut |n| {
            g.advance(n).unwrap();
            let p = particles(&g);
            (g.heaps[0].time_s, p[0].pos.x, p[0].vel.x)
        },
        20,
        80_000,
    );
    eprintln!(
        "gpu: stop at {:.5e} m, {t:.5} s (theory {s_want:.5e} m, {t_want:.5} s)",
        x - x0
    );
    assert!(rel_err(x - x0, s_want) < 0.03);
    assert!(rel_err(t, t_want) < 0.03);
}

/// The incline scene at the GPU tests' step.
fn gpu_incline(theta_deg: f64, mu_r: f64) -> GpuSolver {
    let mut sets = incline_sets(theta_deg, mu_r);
    sets.push(DT_LONG.to_string());
    gpu("scenes/verify/rolling-incline.toml", &strs(&sets))
}

/// At rest below tan(theta) = mu_r (no creep between 0.05 and 0.1 s beyond 1 nm); rolling
/// above at (5/7) g (sin - mu_r cos) within 3%.
#[test]
fn gpu_incline_rest_below_and_roll_above_mu_r() {
    let mut g = gpu_incline(5.0, 0.1);
    g.advance(10_000).unwrap();
    let x1 = particles(&g)[0].pos;
    g.advance(10_000).unwrap();
    let creep = (particles(&g)[0].pos - x1).length();
    eprintln!("gpu 5 deg: moved {creep:.3e} m in 0.05 s");
    assert!(creep < 1e-9);
    for theta in [8.0f64, 15.0] {
        let mut g = gpu_incline(theta, 0.1);
        let th = theta.to_radians();
        let down = DVec3::new(-th.cos(), 0.0, -th.sin());
        g.advance(4_000).unwrap();
        let (t1, v1) = (g.heaps[0].time_s, particles(&g)[0].vel.dot(down));
        g.advance(16_000).unwrap();
        let (t2, v2) = (g.heaps[0].time_s, particles(&g)[0].vel.dot(down));
        let a = (v2 - v1) / (t2 - t1);
        let a_want = 5.0 / 7.0 * 9.81 * (th.sin() - 0.1 * th.cos());
        eprintln!("gpu {theta} deg: a {a:.5} vs {a_want:.5}");
        assert!(rel_err(a, a_want) < 0.03);
    }
}

/// Two spheres in fixed contact: T1 - T2 decays with the closed-form rate within 1%, for
/// the three contact-area options and with the reduced-modulus correction.
#[test]
fn gpu_heat_pair_relaxes_with_closed_form_time_constant() {
    let pi = std::f64::consts::PI;
    for (area, correction) in [
        ("hertz", false),
        ("geometric", false),
        ("radius", false),
        ("hertz", true),
    ] {
        let set = format!("physics.heat_contact_area=\"{area}\"");
        let mut sets = vec![DT_LONG, set.as_str()];
        if correction {
            sets.push("materials.particle.youngs_modulus_real_pa=1e10");
        }
        let mut g = gpu("scenes/verify/heat-pair.toml", &sets);
        let p = particles(&g);
        let delta = 2.0 * R - (p[1].pos - p[0].pos).length();
        let sqrt_a = match area {
            "hertz" => (pi * 0.5 * R * delta).sqrt(),
            "geometric" => (pi * (R * delta - 0.25 * delta * delta)).sqrt(),
            _ => (0.5 * R * delta).sqrt(),
        };
        let factor = if correction { 0.01f64.cbrt() } else { 1.0 };
        let rate = 2.0 * 6.0 * sqrt_a * factor / (1.26 * mass());
        g.advance(8_000).unwrap();
        let p = particles(&g);
        let got = p[0].temp - p[1].temp;
        let want = 100.0 * (-rate * g.heaps[0].time_s).exp();
        eprintln!("gpu {area} (corrected {correction}): dT {got:.5} vs {want:.5}");
        assert!(rel_err(got, want) < 0.01);
        assert!((0.5 * (p[0].temp + p[1].temp) - 350.0).abs() < 1e-3);
    }
}

/// `physics.heat_stages` on the GPU: with the heat flag off the temperatures do not move;
/// back on, they relax as before; Table 1's c_p scaled x 1000 (`heat_time_scale`) relaxes as
/// c_p / 1000 does (f32: 1e-4 K).
#[test]
fn gpu_heat_switch_and_time_scale() {
    let mut g = gpu("scenes/verify/heat-pair.toml", &[DT_LONG]);
    g.set_heat(false);
    g.advance(2_000).unwrap();
    let p = particles(&g);
    assert_eq!(
        (p[0].temp, p[1].temp),
        (400.0, 300.0),
        "no conduction while off"
    );
    g.set_heat(true);
    g.advance(2_000).unwrap();
    let on = particles(&g);
    assert!(on[0].temp - on[1].temp < 99.0, "conduction when back on");
    let mut f = gpu("scenes/verify/heat-pair.toml", &[DT_LONG]);
    f.advance(2_000).unwrap();
    let fresh = particles(&f);
    assert!((on[0].temp - fresh[0].temp).abs() < 1e-4 && (on[1].temp - fresh[1].temp).abs() < 1e-4);
    let mut sc = gpu(
        "scenes/verify/heat-pair.toml",
        &[
            DT_LONG,
            "materials.particle.heat_capacity_j_kg_k=1260",
            "physics.heat_time_scale=1000",
        ],
    );
    sc.advance(2_000).unwrap();
    let scaled = particles(&sc);
    assert!(
        (scaled[0].temp - fresh[0].temp).abs() < 1e-4,
        "{} vs {}",
        scaled[0].temp,
        fresh[0].temp
    );
}

/// The CPU reference passes the dt-sensitive checks above at dt = 5e-6 s too, so the larger
/// step is not what the GPU tests lean on.
#[test]
fn cpu_passes_the_same_checks_at_the_larger_step() {
    let mut s = cpu("scenes/verify/rolling-plane.toml", &[DT_LONG]);
    let x0 = s.particles[0].pos.x;
    while s.particles[0].vel.x > 0.0 {
        s.step().unwrap();
    }
    let (v0, mu_r, g0) = (0.1, 0.1, 9.81);
    assert!(
        rel_err(
            s.particles[0].pos.x - x0,
            7.0 * v0 * v0 / (10.0 * mu_r * g0)
        ) < 0.03
    );
    assert!(rel_err(s.time_s, 7.0 * v0 / (5.0 * mu_r * g0)) < 0.03);
}

/// Short horizon, 500 particles settling in the cylinder (lattice start, contacts at once):
/// after 2 ms the GPU (f32) and CPU (f64) positions agree within 1e-7 m (0.005% of a
/// diameter; the f32 contact geometry has a resolution near 3e-10 m per step) and velocities
/// within 1e-3 m/s (a particle falling for 2 ms reaches 0.02 m/s).
#[test]
fn gpu_short_horizon_trajectories_agree_with_cpu() {
    let sets = ["fill.count=500", "fill.packing=\"lattice\""];
    let mut c = cpu("scenes/paper-default.toml", &sets);
    let mut g = gpu("scenes/paper-default.toml", &sets);
    for _ in 0..2000 {
        c.step().unwrap();
    }
    g.advance(2000).unwrap();
    let gp = particles(&g);
    assert_eq!(gp.len(), c.particles.len());
    let (mut dx, mut dv) = (0.0f64, 0.0f64);
    for (a, b) in gp.iter().zip(&c.particles) {
        assert_eq!(a.id, b.id);
        dx = dx.max((a.pos - b.pos).length());
        dv = dv.max((a.vel - b.vel).length());
    }
    let contacts = c.pair_contact_count();
    // The contacts the GPU reports (trace and checkpoints): the same pairs, the same overlaps.
    let gc = g.checkpoint(0, "gpu").unwrap().contacts;
    let cc = c.nb.pairs(&c.particles);
    let gmap: std::collections::HashMap<(u32, u32), f64> =
        gc.iter().map(|(a, b, k)| ((*a, *b), k.overlap_m)).collect();
    let mut d_overlap = 0.0f64;
    for (a, b, k) in &cc {
        // Contacts at the edge of touching may differ; compare the firm ones.
        if k.overlap_m > 1e-7 {
            let o = gmap
                .get(&(*a, *b))
                .unwrap_or_else(|| panic!("pair {a}-{b} missing on the GPU"));
            d_overlap = d_overlap.max((o - k.overlap_m).abs());
        }
    }
    eprintln!("500 particles, {contacts} contacts (gpu {}): max |dx| {dx:.3e} m, max |dv| {dv:.3e} m/s, max |d overlap| {d_overlap:.3e} m", gc.len());
    // An overlap moves at most by the two positions' differences (plus f32 rounding).
    assert!(
        d_overlap <= 2.0 * dx + 1e-9,
        "overlaps differ by {d_overlap} m"
    );
    assert!(contacts > 500);
    assert!(dx < 1e-7, "positions differ by {dx} m");
    assert!(dv < 1e-3, "velocities differ by {dv} m/s");
}

/// The same scene gives the same bits on the same adapter.
#[test]
fn gpu_is_deterministic() {
    let sets = [
        "fill.count=400",
        "fill.packing=\"lattice\"",
        "physics.heat=true",
        "base.temperature_k=800.0",
    ];
    let run = || {
        let mut g = gpu("scenes/paper-default.toml", &sets);
        g.advance(1500).unwrap();
        particles(&g)
            .iter()
            .flat_map(|p| [p.pos.x, p.pos.y, p.pos.z, p.vel.x, p.omega.y, p.temp].map(f64::to_bits))
            .collect::<Vec<u64>>()
    };
    assert!(run() == run());
}

/// docs/model.md 1.5: a sphere creeping at 1 mm/s at x = 0.05 m with dt = 1e-6 s moves 1e-9 m
/// a step, a quarter of an f32 ulp of 0.05 (3.7e-9 m). Plain f32 positions never move; the
/// GPU's fixed-point positions (with the sub-unit remainder carried) move as the f64 CPU
/// solver's, within 1e-6 of the 2e-5 m travelled in 20,000 steps (the f32 velocity and step
/// product are good to about 1e-7).
#[test]
fn gpu_fixed_point_keeps_a_creep_that_f32_loses() {
    let scene = "scenes/verify/creep.toml";
    let steps = 20_000u64;
    let mut c = cpu(scene, &[]);
    let mut g = gpu(scene, &[]);
    assert!(g.unit_m < 1e-9, "position unit {} m", g.unit_m);
    let x0 = c.particles[0].pos.x;
    // The GPU's own start (x0 rounded to its position unit).
    let g0 = particles(&g)[0].pos.x;
    for _ in 0..steps {
        c.step().unwrap();
    }
    g.advance(steps).unwrap();
    let x_cpu = c.particles[0].pos.x - x0;
    let x_gpu = particles(&g)[0].pos.x - g0;
    // Plain f32: the same velocity-Verlet drift on an f32 coordinate.
    let mut x32: f32 = x0 as f32;
    let v32: f32 = 0.001;
    for _ in 0..steps {
        x32 += v32 * 1e-6f32;
    }
    let x_f32 = x32 as f64 - (x0 as f32) as f64;
    eprintln!(
        "creep after {steps} steps: cpu {x_cpu:.6e} m, gpu {x_gpu:.6e} m, plain f32 {x_f32:.3e} m"
    );
    assert!(rel_err(x_cpu, 2e-5) < 1e-6);
    assert_eq!(x_f32, 0.0, "plain f32 should lose the creep");
    assert!(rel_err(x_gpu, x_cpu) < 1e-6);
}

/// A small heap (120 particles on a 24 mm base) on the GPU gives an angle among three CPU
/// fill seeds: inside their range widened by that range (at least 2 deg), since the GPU run
/// is one more sample of the same chaotic process (f32, another summation order).
#[test]
fn gpu_small_heap_angle_within_cpu_seed_spread() {
    use repose::run::{self, Backend, RunOptions};
    let base = [
        "fill.count=120",
        "base.radius_m=0.012",
        "cylinder.radius_m=0.012",
        "cylinder.height_m=0.1",
        "simulation.dt_s=5e-6",
        "stages.0.min_time_s=0.05",
        "stages.0.max_time_s=0.3",
        "stages.2.min_time_s=0.05",
        "stages.2.max_time_s=0.6",
        "output.checkpoints=false",
        "output.silhouettes=false",
        "render.stills=[]",
        "render.video=[]",
    ];
    // Under target/test-tmp/ (cleared per test), not the system's temp folder, where one
    // folder a run was left behind.
    let dir = common::files::temp_dir("gpu-heap");
    let angle = |seed: u64, backend: Backend| -> f64 {
        let mut sets: Vec<String> = base.iter().map(|s| s.to_string()).collect();
        sets.push(format!("simulation.seed={seed}"));
        let (sc, p) =
            repose::scene::load(&repose::scene::shipped("scenes/paper-default.toml"), &sets)
                .unwrap();
        let out = dir.join(format!("{seed}-{backend:?}"));
        let r = run::run(
            &sc,
            p,
            &RunOptions {
                out_dir: out,
                progress: false,
                backend,
                stage_lines: false,
                control: None,
            },
        )
        .unwrap();
        r.angle_deg.unwrap()
    };
    let cpu_angles: Vec<f64> = (1..=3).map(|s| angle(s, Backend::Cpu)).collect();
    let g = angle(1, Backend::Gpu);
    let lo = cpu_angles.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = cpu_angles.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let pad = (hi - lo).max(2.0);
    eprintln!("cpu seeds {cpu_angles:?}, gpu {g:.2}");
    assert!(
        g > lo - pad && g < hi + pad,
        "gpu {g} outside cpu [{lo}, {hi}] +- {pad}"
    );
}

/// Reordering by cell drops the removed particles and permutes the rest without changing a
/// bit of their state; the run goes on (and stays deterministic).
#[test]
fn gpu_reorder_compacts_without_changing_state() {
    // A loose fill dropped on the base with no cylinder: some particles run off the edge.
    let sets = ["fill.count=300", "simulation.dt_s=9e-6"];
    let mut g = gpu("scenes/paper-default.toml", &sets);
    g.release(0);
    let mut guard = 0;
    while g.removed(0) < 5 {
        g.advance(500).unwrap();
        guard += 1;
        assert!(guard < 200, "nothing ran off");
    }
    let before = g.checkpoint(0, "before").unwrap();
    let slots_before = g.slots_in_use();
    g.reorder().unwrap();
    let after = g.checkpoint(0, "after").unwrap();
    eprintln!(
        "reorder: {} -> {} particles in the buffers, {} removed",
        slots_before,
        g.slots_in_use(),
        g.removed(0)
    );
    assert_eq!(g.slots_in_use(), before.particles.len());
    assert!(g.slots_in_use() < slots_before);
    let bits = |c: &repose::output::Checkpoint| -> Vec<u64> {
        c.particles
            .iter()
            .flat_map(|p| {
                [
                    p.id as f64,
                    p.pos.x,
                    p.pos.y,
                    p.pos.z,
                    p.vel.x,
                    p.vel.z,
                    p.omega.y,
                    p.temp,
                ]
                .map(f64::to_bits)
            })
            .chain(
                c.contacts
                    .iter()
                    .flat_map(|(a, b, k)| [*a as f64, *b as f64, k.xi.x, k.mk.y].map(f64::to_bits)),
            )
            .collect()
    };
    assert!(bits(&before) == bits(&after), "reorder changed the state");
    g.advance(2000).unwrap();
    assert!(g.active_count(0) > 0);
}

/// Lifting the cylinder at a speed (instead of removing it): a sphere pressed against the
/// cylinder by a sideways gravity is dragged up by friction on the rising wall (it rolls
/// and slides, so it rises slower than the wall). After 0.02 s the GPU's rise and vertical
/// speed agree with the CPU's within 1% (f32 through stick-slip transitions).
#[test]
fn gpu_lifting_cylinder_agrees_with_cpu() {
    let text = r#"
[simulation]
gravity_m_s2 = [9.81, 0.0, 0.0]
dt_s = 2e-6
[materials.particle]
diameter_m = 0.004
[base]
radius_m = 0.02
[cylinder]
height_m = 0.05
lift_speed_m_s = 0.05
[[particles]]
position_m = [0.017999, 0.0, 0.01]
[[stages]]
kind = "run"
duration_s = 0.02
[measure]
enabled = false
"#;
    let (_, p) = repose::scene::load_str(text, "lift.toml", &[]).unwrap();
    let mut c = repose::physics::Solver::new(p.clone()).unwrap();
    let mut g = GpuSolver::new(GpuContext::new().unwrap_or_else(|e| panic!("{e:#}")), p).unwrap();
    c.release();
    g.release(0);
    for _ in 0..10_000 {
        c.step().unwrap();
    }
    g.advance(10_000).unwrap();
    let gp = particles(&g);
    let (a, b) = (&gp[0], &c.particles[0]);
    let dx = (a.pos - b.pos).length();
    let dv = (a.vel - b.vel).length();
    eprintln!(
        "lifting: cpu vz {:.5} gpu vz {:.5} m/s, rose {:.4e} m; |dx| {dx:.3e} m, |dv| {dv:.3e} m/s",
        b.vel.z,
        a.vel.z,
        b.pos.z - 0.01
    );
    let rise = b.pos.z - 0.01;
    assert!(
        rise > 1e-4 && b.vel.z > 0.01,
        "the rising wall must drag the sphere up"
    );
    assert!(b.vel.z < 0.05, "not faster than the wall");
    assert!(
        dx < 0.01 * rise,
        "positions differ by {dx} m of a {rise} m rise"
    );
    assert!(dv < 0.01 * b.vel.z, "velocities differ by {dv} m/s");
}

/// The GPU twin of `sphere_thrown_through_the_base_stops_with_its_speed` (tests/physics.rs):
/// integrate.wgsl flags a move beyond the step limit, and the batch stops with the speed.
#[test]
fn gpu_sphere_thrown_through_the_base_stops_with_its_speed() {
    use repose::physics::StepError;
    for (speed, height) in [(1e3, 0.0021), (3e3, 0.05), (1e4, 1.0)] {
        let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"));
        let mut g = GpuSolver::new(ctx, thrown(speed, height)).unwrap_or_else(|e| panic!("{e:#}"));
        let err = g.advance(200).expect_err("too fast to resolve");
        let step_err = err.downcast_ref::<StepError>();
        assert!(
            matches!(step_err, Some(StepError::TooFast { .. })),
            "{speed} m/s from {height} m: {err:#}"
        );
        // The speed it reports is the thrown one (f32).
        if let Some(StepError::TooFast { speed: s, .. }) = step_err {
            assert!((s / speed - 1.0).abs() < 1e-3, "{s} against {speed}");
        }
    }
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"));
    let mut g = GpuSolver::new(ctx, thrown(3.0, 0.01)).unwrap_or_else(|e| panic!("{e:#}"));
    g.advance(10_000)
        .unwrap_or_else(|e| panic!("3 m/s is resolved: {e:#}"));
    assert_eq!(g.removed(0), 0);
    assert!(particles(&g)[0].vel.z > 0.0, "it bounced");
}
