//! Helpers and independent references shared by the physics tests of both backends.
#![allow(dead_code)]

pub mod draw;
pub mod files;
pub mod fuzzing;
pub mod heap_corpus;
pub mod heap_photo;
pub mod pixels;
pub mod random_photo;
pub mod rust_source;

use repose::physics::Solver;
use repose::scene::{self, beta_of};

pub const R: f64 = 0.002;

/// Mass of a 4 mm Table 1 sphere, kg.
pub fn mass() -> f64 {
    1137.0 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3)
}

/// E* of two Table 1 materials (or a sphere on a Table 1 wall), Pa.
pub fn e_star_table1() -> f64 {
    1e8 / (2.0 * (1.0 - 0.25f64.powi(2)))
}

pub fn rel_err(got: f64, want: f64) -> f64 {
    ((got - want) / want).abs()
}

/// A shipped scene with `--set` overrides.
pub fn params(rel: &str, sets: &[&str]) -> scene::SimParams {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    scene::load(&scene::shipped(rel), &sets)
        .expect("scene loads")
        .1
}

pub fn cpu(rel: &str, sets: &[&str]) -> Solver {
    Solver::new(params(rel, sets)).expect("solver")
}

/// `--set` overrides as the `&str`s the loaders take.
pub fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// scenes/verify/hertz-impact.toml at restitution `e`, relative speed `v`.
pub fn pair_impact_sets(e: f64, v: f64, clamp: bool) -> Vec<String> {
    vec![
        format!("materials.particle.restitution={e}"),
        format!("particles.0.velocity_m_s=[{},0.0,0.0]", 0.5 * v),
        format!("particles.1.velocity_m_s=[{},0.0,0.0]", -0.5 * v),
        format!("physics.clamp_normal_force={clamp}"),
    ]
}

/// scenes/verify/wall-impact.toml at restitution `e`, impact speed `v`.
pub fn wall_impact_sets(e: f64, v: f64, clamp: bool) -> Vec<String> {
    vec![
        format!("materials.particle.restitution={e}"),
        format!("particles.0.velocity_m_s=[0.0,0.0,{}]", -v),
        format!("physics.clamp_normal_force={clamp}"),
    ]
}

/// The Hertz overlap (m) that carries `load_n` on a contact of effective radius `r_star`
/// (m) between Table 1 bodies: load = 4/3 E* sqrt(R*) delta^(3/2).
pub fn static_overlap(load_n: f64, r_star: f64) -> f64 {
    (3.0 * load_n / (4.0 * e_star_table1() * r_star.sqrt())).powf(2.0 / 3.0)
}

/// scenes/verify/rolling-incline.toml tilted by `theta_deg`, the sphere placed at its static
/// Hertz overlap under m g cos(theta).
pub fn incline_sets(theta_deg: f64, mu_r: f64) -> Vec<String> {
    let th = theta_deg.to_radians();
    let n = glam::DVec3::new(-th.sin(), 0.0, th.cos());
    let f = mass() * 9.81 * th.cos();
    let delta = static_overlap(f, R);
    let c = n * (R - delta);
    vec![
        format!("planes.0.normal=[{},{},{}]", n.x, n.y, n.z),
        format!("particles.0.position_m=[{},{},{}]", c.x, c.y, c.z),
        format!("materials.particle.rolling_friction={mu_r}"),
    ]
}

/// An independent 1-DOF reference of a normal impact: m x'' = -(k_n x + gamma_n x'),
/// optionally clamped at 0, integrated with RK4 at 1 ns. Returns the rebound/impact speed
/// ratio and the tensile normal impulse at the end of the contact as a share of m v.
pub fn reference_impact(
    e: f64,
    v: f64,
    m_star: f64,
    r_star: f64,
    e_star: f64,
    clamp: bool,
) -> (f64, f64) {
    let beta = beta_of(e);
    let force = |x: f64, u: f64| -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        let a = (r_star * x).sqrt();
        let s_n = 2.0 * e_star * a;
        let k_n = 2.0 / 3.0 * s_n;
        let gamma = -2.0 * (5.0f64 / 6.0).sqrt() * beta * (s_n * m_star).sqrt();
        let f = -(k_n * x + gamma * u);
        if clamp {
            f.min(0.0)
        } else {
            f
        }
    };
    let (mut x, mut u) = (0.0, v);
    let h = 1e-9;
    let mut tensile = 0.0;
    loop {
        let f = force(x, u);
        if f > 0.0 {
            tensile += f * h;
        }
        let acc = |x: f64, u: f64| force(x, u) / m_star;
        let (k1x, k1u) = (u, acc(x, u));
        let (k2x, k2u) = (u + 0.5 * h * k1u, acc(x + 0.5 * h * k1x, u + 0.5 * h * k1u));
        let (k3x, k3u) = (u + 0.5 * h * k2u, acc(x + 0.5 * h * k2x, u + 0.5 * h * k2u));
        let (k4x, k4u) = (u + h * k3u, acc(x + h * k3x, u + h * k3u));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        if x < 0.0 && u < 0.0 {
            return (-u / v, tensile / (m_star * v));
        }
    }
}

const THROWN: &str = r#"
name = "thrown"
[simulation]
dt_s = 1e-6
[materials.particle]
diameter_m = 0.004
[materials.wall]
[base]
radius_m = 0.02
[removal]
below_base_m = 0.012
[[particles]]
position_m = [0.0, 0.0, HEIGHT]
[[stages]]
kind = "run"
duration_s = 0.01
"#;

/// One 4 mm sphere thrown straight down at `speed` (m/s) from `height` (m) above a 40 mm
/// base disk, with removal 12 mm below it. The speed is set on the resolved parameters, so
/// it may pass the scene's start limit (`scene::MAX_START_SPEED_M_S`): these tests are of
/// the move check, which stops the speeds a run reaches.
pub fn thrown(speed: f64, height: f64) -> scene::SimParams {
    let text = THROWN.replace("HEIGHT", &format!("{height:?}"));
    let mut p = scene::load_str(&text, "thrown.toml", &[])
        .expect("scene loads")
        .1;
    p.explicit[0].velocity = [0.0, 0.0, -speed];
    p
}
