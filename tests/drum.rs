//! The rotating drum against closed forms, on both backends (docs/drum.md): a single sphere
//! rolls where its rolling resistance holds it, a bed turned slowly with high friction moves
//! as a solid body, and the shipped drum's speed is in the rolling regime.

mod common;

use glam::DVec3;
use repose::gpu::{GpuContext, GpuSolver};
use repose::measure::drum::{froude, regime, Regime};
use repose::physics::{Particle, Solver};
use repose::scene::{self, SimParams};

/// A drum of radius 20 mm and length 12 mm (centre at z = 20 mm) at `rpm`, spun up over
/// `spin_up_s`, walls of the particle's material, with `body` (particles or a fill) in it.
fn drum(rpm: f64, spin_up_s: f64, material: &str, body: &str) -> SimParams {
    let text = format!(
        r#"
[simulation]
dt_rayleigh = 0.2
[materials.particle]
diameter_m = 0.004
youngs_modulus_pa = 1e7
{material}
[drum]
radius_m = 0.02
length_m = 0.012
rpm = {rpm}
spin_up_s = {spin_up_s}
material = "particle"
[measure]
enabled = false
{body}
"#
    );
    scene::load_str(&text, "drum.toml", &[])
        .unwrap_or_else(|e| panic!("{e}"))
        .1
}

const R: f64 = 0.02;
const CENTRE: DVec3 = DVec3::new(0.0, 0.0, 0.02);

/// One sphere of radius 2 mm resting on the drum's bottom.
const ONE: &str = r#"
[[particles]]
position_m = [0.0, 0.0, 0.002]
"#;

/// The sphere's angle from the drum's bottom, up the side the drum lifts (-x), degrees, and
/// its spin about the axis over the drum's (omega_s / Omega).
fn where_it_rolls(p: &Particle, omega: f64) -> (f64, f64) {
    let rel = p.pos - CENTRE;
    ((-rel.x).atan2(-rel.z).to_degrees(), p.omega.y / omega)
}

/// The sphere's surface velocity at its contact with the shell less the shell's there, m/s.
fn slip(p: &Particle, omega: f64) -> f64 {
    let out = (p.pos - CENTRE).with_y(0.0).normalize();
    let at = p.pos + p.radius * out;
    let surface = p.vel + p.omega.cross(p.radius * out);
    let wall = DVec3::new(0.0, omega, 0.0).cross(at - CENTRE);
    (surface - wall).length()
}

fn omega(rpm: f64) -> f64 {
    rpm * std::f64::consts::TAU / 60.0
}

/// A sphere in a turning drum climbs until its rolling resistance balances gravity along the
/// wall: r m g sin(theta) = mu_r R* m g cos(theta) with R* = r for a wall, so tan(theta) =
/// mu_r whatever the speed; it rolls without slipping (tan(theta) < mu_s), spinning at
/// Omega R / r about the axis. Without rolling resistance it stays at the bottom. About
/// that point it swings as a pendulum (period 2 pi sqrt(7 (R - r) / 5 g) = 0.32 s) that
/// nothing damps, since the rolling torque never reverses (the speeds here keep the spin's
/// swing below its steady lead over the drum's, (R / r - 1) Omega; at 3 rpm it reverses,
/// the rolling spring sticks and slips, and the swing's middle is no longer the balance): the drum spins up slowly (1.5 s,
/// so the swing stays small) and the angle and spin are the middles of their swings over the
/// last second, some three periods (sampled every 10 ms).
fn rolls_at(
    mu_r: f64,
    rpm: f64,
    tol_deg: f64,
    run: impl FnOnce(SimParams, u64, u64) -> Vec<Particle>,
) {
    let material = format!("rolling_friction = {mu_r}\nsliding_friction = 0.5");
    let p = drum(rpm, 1.5, &material, ONE);
    let every = (0.01 / p.dt_s).round() as u64;
    let before = (1.5 / p.dt_s).round() as u64;
    let samples = run(p, before, every);
    // The middle of the swing: the equilibrium, for a window of more than one period.
    let mid = |f: &dyn Fn(&Particle) -> f64| {
        let (lo, hi) = samples
            .iter()
            .map(f)
            .fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(v), h.max(v)));
        (0.5 * (lo + hi), 0.5 * (hi - lo))
    };
    let (theta, swing) = mid(&|p| where_it_rolls(p, omega(rpm)).0);
    let (spin, _) = mid(&|p| where_it_rolls(p, omega(rpm)).1);
    let slipping = samples
        .iter()
        .map(|p| slip(p, omega(rpm)))
        .fold(0.0, f64::max)
        / (omega(rpm) * R);
    let want = mu_r.atan().to_degrees();
    let rolls = R / 0.002;
    eprintln!(
        "mu_r {mu_r}, {rpm} rpm: theta {theta:.4} deg (want {want:.4}, swing {swing:.3}), \
         spin {spin:.4} Omega (want {rolls}), slip at most {slipping:.2e} Omega R"
    );
    let at = format!("mu_r {mu_r}, {rpm} rpm");
    assert!(
        (theta - want).abs() < tol_deg,
        "{at}: at {theta} deg, not {want}"
    );
    assert!(slipping < 1e-3, "{at}: slips at {slipping} Omega R");
    assert!(
        (spin / rolls - 1.0).abs() < 0.01,
        "{at}: spins at {spin} Omega, not {rolls}"
    );
}

/// Step the CPU solver from the release for `before` steps, then sample the sphere every
/// `every` steps for a second.
fn on_cpu(p: SimParams, before: u64, every: u64) -> Vec<Particle> {
    let mut s = Solver::new(p).unwrap();
    s.release();
    s.advance(before).unwrap();
    (0..100)
        .map(|_| {
            s.advance(every).unwrap();
            s.particles[0]
        })
        .collect()
}

#[test]
fn a_single_sphere_rolls_at_the_closed_form_angle_on_the_cpu() {
    for (mu_r, rpm) in [(0.15, 10.0), (0.3, 10.0), (0.3, 20.0), (0.0, 10.0)] {
        rolls_at(mu_r, rpm, 0.05, on_cpu);
    }
}

/// The GPU solver, sampled as [`on_cpu`].
fn on_gpu(p: SimParams, before: u64, every: u64) -> Vec<Particle> {
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"));
    let mut g = GpuSolver::new(ctx, p).unwrap_or_else(|e| panic!("{e:#}"));
    g.release(0);
    g.advance(before).unwrap();
    (0..100)
        .map(|_| {
            g.advance(every).unwrap();
            g.checkpoint(0, "test").unwrap().particles[0]
        })
        .collect()
}

/// The same balance on the GPU: its turning walls' velocity and spin (forces.wgsl) and its
/// clock of the spin-up (integrate.wgsl). The angle's tolerance is f32's: the rolling
/// torque's balance in f32 moves it by some 1e-5 of a radian per ulp of the overlap.
#[test]
fn a_single_sphere_rolls_at_the_closed_form_angle_on_the_gpu() {
    rolls_at(0.15, 10.0, 0.1, on_gpu);
}

/// A bed of high friction (mu_s = 1, mu_r = 0.5, at the walls too) a third of the drum
/// full, settled, then turned at 2 rpm for 0.5 s past its 0.1 s spin-up: it tilts by 7
/// degrees, far below any angle it would flow at, so it turns as a solid body: every
/// sphere's velocity is Omega x r (found within 2e-3 of the rim speed Omega R on both
/// backends; the tolerance is ten times that). Turned for longer (7 degrees) a loose sphere
/// on the surface tips over and rolls: that is flow, not a solid body. The spins are
/// printed, not held: the model has no twisting resistance, so a sphere can keep turning
/// about its contact normal (it lands spinning in the fill), and a sphere held in a cage can
/// turn in place on its springs without moving its centre.
fn turns_as_a_solid_body(run: impl FnOnce(SimParams, u64, u64) -> Vec<Particle>) {
    let material = "sliding_friction = 1.0\nrolling_friction = 1.0";
    let p = drum(2.0, 0.1, material, "[fill]\ncount = 60\n");
    let settle = (0.4 / p.dt_s).round() as u64;
    let turn = (0.25 / p.dt_s).round() as u64;
    let w = DVec3::new(0.0, omega(2.0), 0.0);
    let parts = run(p, settle, turn);
    let worst = parts
        .iter()
        .map(|q| (q.vel - w.cross(q.pos - CENTRE)).length() / (w.y * R))
        .fold(0.0, f64::max);
    let spin = parts
        .iter()
        .map(|q| (q.omega.y - w.y).abs() / w.y)
        .fold(0.0, f64::max);
    eprintln!(
        "{} spheres: velocity off Omega x r by at most {worst:.2e} Omega R, spin about the \
         axis off Omega by at most {spin:.2e} Omega",
        parts.len()
    );
    assert_eq!(parts.len(), 60);
    assert!(
        worst < 0.02,
        "a sphere moves {worst} Omega R off the solid body's velocity"
    );
}

/// Step the CPU solver `settle` steps with the drum at rest, release it (it turns), step
/// `turn` more: the particles then.
fn settle_then_turn_cpu(p: SimParams, settle: u64, turn: u64) -> Vec<Particle> {
    let mut s = Solver::new(p).unwrap();
    s.advance(settle).unwrap();
    s.release();
    s.advance(turn).unwrap();
    s.particles.clone()
}

fn settle_then_turn_gpu(p: SimParams, settle: u64, turn: u64) -> Vec<Particle> {
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"));
    let mut g = GpuSolver::new(ctx, p).unwrap_or_else(|e| panic!("{e:#}"));
    g.advance(settle).unwrap();
    g.release(0);
    g.advance(turn).unwrap();
    g.checkpoint(0, "test").unwrap().particles
}

#[test]
fn a_slow_bed_turns_as_a_solid_body_on_the_cpu() {
    turns_as_a_solid_body(settle_then_turn_cpu);
}

#[test]
fn a_slow_bed_turns_as_a_solid_body_on_the_gpu() {
    turns_as_a_solid_body(settle_then_turn_gpu);
}

/// The shipped drum (scenes/drum.toml) turns in the rolling regime by its Froude number.
#[test]
fn the_shipped_drum_is_in_the_rolling_regime() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/drum.toml");
    let (_, p) = scene::load(&path, &[]).unwrap();
    let d = p.drum.expect("scenes/drum.toml has a [drum]");
    let fr = froude(d.omega_rad_s, d.radius_m, 9.81);
    assert_eq!(regime(fr), Regime::Rolling, "Froude {fr}");
}

/// A bed tilted at `tilt_deg` in the shipped drum (R = 40 mm, L = 24 mm, 4 mm spheres): a
/// square grid of spheres 3 mm apart in each of 8 layers along the axis, each layer shifted,
/// inside the drum and below the line through the axis' foot at a third of the height.
fn tilted_bed(tilt_deg: f64) -> Vec<[f64; 4]> {
    let (r, big) = (0.002, 0.04);
    let slope = tilt_deg.to_radians().tan();
    let mut out = Vec::new();
    for layer in 0..8 {
        let y = -0.009 + 0.0026 * layer as f64;
        let shift = 0.0011 * layer as f64;
        for i in -14..=14 {
            for k in 0..30 {
                let x = i as f64 * 0.003 + shift;
                let z = 0.002 + k as f64 * 0.003 + 0.4 * shift;
                let inside = x * x + (z - big).powi(2) <= (big - r).powi(2);
                if inside && z + r <= 0.03 - slope * x {
                    out.push([x, y, z, r]);
                }
            }
        }
    }
    out
}

/// One `dump custom` text frame of `spheres` at `step`, as LIGGGHTS writes it.
fn dump(step: u64, spheres: &[[f64; 4]]) -> String {
    let mut s = format!(
        "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n\
         -0.05 0.05\n-0.02 0.02\n-0.01 0.09\nITEM: ATOMS id x y z radius \n",
        spheres.len()
    );
    for (i, p) in spheres.iter().enumerate() {
        s += &format!("{} {} {} {} {} \n", i + 1, p[0], p[1], p[2], p[3]);
    }
    s
}

fn measure_drum(args: &[&str]) -> std::process::Output {
    let root = env!("CARGO_MANIFEST_DIR");
    std::process::Command::new(env!("CARGO_BIN_EXE_repose"))
        .current_dir(root)
        .arg("measure-drum")
        .args(args)
        .output()
        .unwrap()
}

/// `repose measure-drum` reads another code's frames and measures them as a run measures
/// its own: 24 frames of a bed tilted at 35 deg read 35 deg (within the surface fit's 0.5
/// deg a frame, tests/drum_measure.rs), the frames before `--from-step` left out; a frame
/// cut short or without a radius column is refused with its file and line.
#[test]
fn measure_drum_reads_liggghts_frames() {
    let dir = std::env::temp_dir().join(format!("repose-measure-drum-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for k in 0..26u64 {
        // Two frames of a flat bed first: before --from-step.
        let tilt = if k < 2 { 0.0 } else { 35.0 };
        let f = dir.join(format!("drum.{}.txt", 1000 + 100 * k));
        std::fs::write(&f, dump(1000 + 100 * k, &tilted_bed(tilt))).unwrap();
        files.push(f.display().to_string());
    }
    let csv = dir.join("frames.csv");
    let mut args = vec![
        "--scene",
        "scenes/drum.toml",
        "--from-step",
        "1200",
        "--out",
    ];
    let csv_s = csv.display().to_string();
    args.push(&csv_s);
    args.extend(files.iter().map(String::as_str));
    let o = measure_drum(&args);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(csv.with_extension("json")).unwrap())
            .unwrap();
    let angle = json["dynamic"]["angle_deg"].as_f64().unwrap();
    assert_eq!(json["frames"], 24, "{text}");
    assert!(
        (angle - 35.0).abs() < 0.5,
        "read {angle} deg of a 35 deg bed"
    );
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 25);
    // Refusals name the file and the line.
    let cut = dir.join("cut.txt");
    let whole = dump(5, &tilted_bed(35.0));
    std::fs::write(&cut, &whole[..whole.len() / 2]).unwrap();
    let no_r = dir.join("no_radius.txt");
    std::fs::write(&no_r, whole.replace("x y z radius", "x y z vx")).unwrap();
    for (f, says) in [(&cut, "rows follow"), (&no_r, "lack radius or diameter")] {
        let o = measure_drum(&["--scene", "scenes/drum.toml", &f.display().to_string()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(says) && err.contains("line "),
            "{err}"
        );
        assert!(err.contains(&f.display().to_string()), "{err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
