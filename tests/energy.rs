//! Every spring term of the contact law stores energy that `Solver::mechanical_energy`
//! counts (each term's energy sits beside its force: `contact.rs`, `rolling.rs`). A sphere
//! resting on a plane, pushed sideways with a spin against its roll, with no damping
//! anywhere (e = 1, no rolling damping) and limits it cannot reach (it sticks, its rolling
//! spring stays elastic): the energy only moves between motion, gravity and the three
//! springs, so the total keeps to Verlet's error. A spring term whose energy were missing
//! from the sum would show as a swing of the total as large as that spring's share.

use repose::physics::contact::mindlin_tangential_energy;
use repose::physics::rolling::epsd_rolling_energy;
use repose::physics::Solver;
use repose::scene;

/// The scene: a 4 mm sphere at its static overlap on a plane, v = 5 mm/s sideways, spun
/// against its roll; dt = 2.5e-8 s (Verlet's error small beside the springs' shares).
const SCENE: &str = r#"
name = "energy-springs"
[simulation]
dt_s = 2.5e-8
[physics]
rolling_resistance = true
[materials.particle]
diameter_m = 0.004
restitution = 1.0
sliding_friction = 10.0
rolling_friction = 1.0
rolling_damping = 0.0
[[planes]]
point_m = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "particle"
[[particles]]
position_m = [0.0, 0.0, 0.0019997618]
velocity_m_s = [0.0003, 0.0, 0.0]
angular_velocity_rad_s = [0.0, -0.1, 0.0]
[[stages]]
kind = "run"
duration_s = 0.002
[measure]
enabled = false
"#;

fn solver(sets: &[String]) -> Solver {
    let (_, p) = scene::load_str(SCENE, "energy.toml", sets).expect("scene loads");
    Solver::new(p).expect("solver")
}

/// Over 0.002 s (about ten periods of the springs' motion), sampled every 100 steps: the
/// largest swing of the mechanical energy over the kinetic energy at the start, and the
/// largest share of that kinetic energy the tangential and the rolling spring each held.
fn swing(sets: &[String]) -> (f64, [f64; 2]) {
    let mut s = solver(sets);
    // The first step lists the contact (its normal spring counts from then).
    s.advance(1).expect("no blow-up");
    let e0 = s.mechanical_energy().expect("no wall moves");
    let k0 = s.kinetic_energy();
    let pp = *s.params.pair(0, s.params.walls[0].material);
    let (mut worst, mut held) = (0.0f64, [0.0f64; 2]);
    for _ in 0..800 {
        s.advance(100).expect("no blow-up");
        worst = worst.max((s.mechanical_energy().unwrap() - e0).abs() / k0);
        let (p, c) = (&s.particles[0], &s.wall_contacts[0][0]);
        let (r, d) = (p.radius, c.overlap_m);
        let tangential = mindlin_tangential_energy(pp.g_star, r, d, c.xi.length_squared());
        let rolling = epsd_rolling_energy(pp.e_star, pp.mu_r, r, d, c.mk.length_squared());
        held = [held[0].max(tangential / k0), held[1].max(rolling / k0)];
    }
    (worst, held)
}

#[test]
fn an_undamped_contact_keeps_its_energy_with_every_spring_term() {
    let (worst, held) = swing(&[]);
    eprintln!(
        "energy swing {worst:.3e} of the kinetic energy; the tangential spring held up to \
         {:.3} of it, the rolling spring {:.3}",
        held[0], held[1]
    );
    // Each spring holds a real share at times, or the test could not see its energy missing.
    assert!(
        held.iter().all(|&h| h > 0.05),
        "the springs held only {held:?}"
    );
    // Not zero even so: the tangential and rolling stiffnesses follow the overlap (S_t = 8 G* a,
    // k_r from k_n), so as the sphere bobs on its normal spring they are not exactly
    // conservative (2.2e-3 measured; Verlet's own swing at this step is near 1e-4). A missing
    // spring would swing the total by its share, 0.9 here.
    assert!(
        worst < 1e-2,
        "the energy swung by {worst:.3e} of the kinetic energy"
    );
}
