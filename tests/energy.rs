//! Every spring term of the contact law stores energy that `Solver::mechanical_energy`
//! counts (each term's energy sits beside its force: `contact.rs`, `rolling.rs`, summed in
//! `law::spring_energy`). Spheres resting at their exact static overlaps (on a plane, or one
//! on another on a plane), set moving sideways and spinning, with no damping anywhere (e = 1,
//! no rolling damping) and limits they cannot reach (they stick, the rolling springs stay
//! elastic): the energy only moves between motion, gravity and the springs, so the total
//! keeps to Verlet's error. A spring term whose energy were missing from the sum would show
//! as a swing of the total as large as that spring's share.

use repose::physics::contact::mindlin_tangential_energy;
use repose::physics::rolling::epsd_rolling_energy;
use repose::physics::{Contact, Solver};
use repose::scene;

mod common;
use common::{mass, static_overlap, R};

/// A scene of `spheres` ([x, y, z], velocity, spin) on a plane, with rolling friction
/// `mu_r`, over 0.002 s at dt = 2.5e-8 s.
fn scene(mu_r: f64, spheres: &[([f64; 3], [f64; 3], [f64; 3])]) -> Solver {
    let mut text = format!(
        "name = \"energy-springs\"\n[simulation]\ndt_s = 2.5e-8\n[physics]\n\
         rolling_resistance = true\n[materials.particle]\ndiameter_m = {}\n\
         restitution = 1.0\nsliding_friction = 10.0\nrolling_friction = {mu_r}\n\
         rolling_damping = 0.0\n[[planes]]\npoint_m = [0.0, 0.0, 0.0]\n\
         normal = [0.0, 0.0, 1.0]\nmaterial = \"particle\"\n",
        2.0 * R
    );
    for (p, v, w) in spheres {
        text += &format!(
            "[[particles]]\nposition_m = {p:?}\nvelocity_m_s = {v:?}\nangular_velocity_rad_s = {w:?}\n"
        );
    }
    text += "[[stages]]\nkind = \"run\"\nduration_s = 0.002\n[measure]\nenabled = false\n";
    let (_, p) = scene::load_str(&text, "energy.toml", &[]).expect("scene loads");
    Solver::new(p).expect("solver")
}

/// The tangential and rolling springs' energies of a contact of effective radius `r_star`.
fn springs(s: &Solver, r_star: f64, c: &Contact) -> [f64; 2] {
    let pp = s.params.pair(0, 0);
    let (d, xi2, mk2) = (c.overlap_m, c.xi.length_squared(), c.mk.length_squared());
    [
        mindlin_tangential_energy(pp.g_star, r_star, d, xi2),
        epsd_rolling_energy(pp.e_star, pp.mu_r, r_star, d, mk2),
    ]
}

/// Over 0.002 s (several periods of the springs' motion), sampled every 100 steps: the
/// largest swing of the mechanical energy over the kinetic energy at the start, and the
/// largest share of that kinetic energy the tangential and the rolling springs held.
fn swing(mut s: Solver) -> (f64, [f64; 2]) {
    // The first step lists the contacts (their normal springs count from then).
    s.advance(1).expect("no blow-up");
    let e0 = s.mechanical_energy().expect("no wall moves");
    let k0 = s.kinetic_energy();
    let (mut worst, mut held) = (0.0f64, [0.0f64; 2]);
    for _ in 0..800 {
        s.advance(100).expect("no blow-up");
        worst = worst.max((s.mechanical_energy().unwrap() - e0).abs() / k0);
        let mut now = [0.0; 2];
        for (i, p) in s.particles.iter().enumerate() {
            let walls = s.wall_contacts[i].iter().map(|c| springs(&s, p.radius, c));
            // Each pair once, from its lower id, with R* = R / 2 for equal spheres.
            let pairs = s.contacts_of(i).into_iter().filter(|c| c.partner > p.id);
            let pairs: Vec<[f64; 2]> = pairs.map(|c| springs(&s, 0.5 * p.radius, &c)).collect();
            for e in walls.chain(pairs) {
                now = [now[0] + e[0], now[1] + e[1]];
            }
        }
        held = [held[0].max(now[0] / k0), held[1].max(now[1] / k0)];
    }
    (worst, held)
}

fn check(name: &str, s: Solver) {
    let (worst, held) = swing(s);
    eprintln!(
        "{name}: energy swing {worst:.3e} of the kinetic energy; the tangential springs held up \
         to {:.3} of it, the rolling springs {:.3}",
        held[0], held[1]
    );
    // Each spring holds a real share at times, or the test could not see its energy missing.
    assert!(
        held.iter().all(|&h| h > 0.05),
        "{name}: the springs held only {held:?}"
    );
    assert!(
        worst < TOLERANCE,
        "{name}: the energy swung by {worst:.3e} of the kinetic energy"
    );
}

/// Measured 1e-8 to 2.2e-7: Verlet's own swing, and what the overlap-dependent stiffnesses
/// leave (S_t = 8 G* a and k_r from k_n are not conservative while the overlap moves; at the
/// exact static overlap it hardly moves: started 1 nm off it, the plane case swung by 2e-3).
/// A missing spring would swing the total by its share, above 0.05 by the check.
const TOLERANCE: f64 = 1e-5;

#[test]
fn a_sphere_on_a_plane_keeps_its_energy_with_every_spring_term() {
    let m = mass();
    let z = R - static_overlap(m * 9.81, R);
    for (mu_r, v, w) in [(1.0, 3e-4, -0.1), (0.3, 2e-4, 0.3), (3.0, -3e-4, 0.05)] {
        let s = scene(mu_r, &[([0.0, 0.0, z], [v, 0.0, 0.0], [0.0, w, 0.0])]);
        check(&format!("on the plane, mu_r {mu_r}"), s);
    }
}

#[test]
fn a_sphere_on_a_sphere_keeps_its_energy_with_every_spring_term() {
    let m = mass();
    let z1 = R - static_overlap(2.0 * m * 9.81, R);
    let z2 = z1 + 2.0 * R - static_overlap(m * 9.81, 0.5 * R);
    let s = scene(
        1.0,
        &[
            ([0.0, 0.0, z1], [2e-4, 0.0, 0.0], [0.0, 0.0, 0.0]),
            ([0.0, 0.0, z2], [0.0, 0.0, 0.0], [0.15, 0.0, 0.0]),
        ],
    );
    check("stacked", s);
}
