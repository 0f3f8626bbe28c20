//! Wall geometry: the nearest point of each wall to a sphere (docs/model.md 1.3), and the lift
//! law of the cylinder the release raises and the spin-up law of the drum it turns. Walls use the same contact laws as particles with
//! R_j -> inf, m_j -> inf.

use glam::DVec3;

use crate::scene::{SimParams, WallKind, WallParams, WallSpin};

/// The lift law: how far a cylinder lifting at `lift_speed` (m/s) has risen `since_s`
/// seconds after the release started lifting it, m (its bottom is that far above `centre`).
/// The one place of the law: the contacts here, the GPU solver's upload and the renderer's
/// drawing of the cylinder call it; `shaders/integrate.wgsl` has its twin of the same name
/// (which raises the cylinder by `cylinder_lift_m(speed, dt)` each step; `tests/twins.rs`
/// compares the two).
#[inline(always)]
pub fn cylinder_lift_m(lift_speed: f64, since_s: f64) -> f64 {
    lift_speed * since_s
}

/// How far the scene's cylinder (`params.cylinder_wall`) has risen at `time_s` when the
/// release started lifting it at `lift_start_s` (0 before then, or with no lift speed), m.
pub fn scene_cylinder_lift_m(params: &SimParams, lift_start_s: Option<f64>, time_s: f64) -> f64 {
    let speed = params
        .cylinder_wall
        .map_or(0.0, |w| match params.walls[w].kind {
            WallKind::Cylinder { lift_speed, .. } => lift_speed,
            _ => 0.0,
        });
    lift_start_s.map_or(0.0, |t0| cylinder_lift_m(speed, (time_s - t0).max(0.0)))
}

/// The spin-up law: the angular speed of a drum turning up linearly from rest to `omega`
/// (rad/s) over `spin_up_s`, `since_s` seconds after the release, rad/s. The one place of the
/// law: the contacts here and the GPU solver's upload call it; `shaders/forces.wgsl` has its
/// twin of the same name (`tests/twins.rs` compares the two).
#[inline(always)]
pub fn drum_spin_rad_s(omega: f64, spin_up_s: f64, since_s: f64) -> f64 {
    if since_s >= spin_up_s {
        omega
    } else {
        omega * since_s / spin_up_s
    }
}

/// A turning wall's angular velocity `since_release_s` after the release (zero before it),
/// rad/s: about +y.
#[inline(always)]
pub fn wall_spin_now(spin: &WallSpin, since_release_s: Option<f64>) -> DVec3 {
    since_release_s.map_or(DVec3::ZERO, |t| {
        DVec3::new(
            0.0,
            drum_spin_rad_s(spin.omega_rad_s, spin.spin_up_s, t.max(0.0)),
            0.0,
        )
    })
}

/// A wall contact: unit normal (wall to particle), overlap (m), the wall's velocity at the
/// contact point (m/s) and its angular velocity (rad/s, for the rolling law).
#[derive(Clone, Copy, Debug)]
pub struct WallHit {
    pub n: DVec3,
    pub delta: f64,
    pub wall_vel: DVec3,
    pub wall_spin: DVec3,
}

/// The contact of a sphere (centre `x`, radius `r`) with a wall, `since_release_s` seconds
/// after the release started lifting the cylinder or turning the drum (None: before it).
/// None when they do not touch.
#[inline(always)]
pub fn wall_contact(
    wall: &WallParams,
    x: DVec3,
    r: f64,
    since_release_s: Option<f64>,
) -> Option<WallHit> {
    let mut hit = still_wall_contact(&wall.kind, x, r, since_release_s)?;
    if let Some(spin) = &wall.spin {
        let w = wall_spin_now(spin, since_release_s);
        // The contact point on the wall, and the wall's velocity there.
        let p = x - (r - hit.delta) * hit.n;
        hit.wall_vel += w.cross(p - DVec3::from(spin.axis_point));
        hit.wall_spin = w;
    }
    Some(hit)
}

/// The nearest point of the inside of a cylindrical shell of `radius` (m) to a sphere of
/// radius `r` whose centre is `(a, b)` across the axis (from it) and `h` along it, the shell
/// running from `h_lo` to `h_hi` along the axis: `(a, b)` moved onto the shell and `h`
/// clamped to it; None when the sphere cannot reach it. The vertical cylinder and the
/// drum's shell both.
#[inline(always)]
fn shell_point(
    a: f64,
    b: f64,
    h: f64,
    radius: f64,
    r: f64,
    h_lo: f64,
    h_hi: f64,
) -> Option<(f64, f64, f64)> {
    let rho2 = a * a + b * b;
    // Most spheres are well inside: tell them without the root. The margin (a relative
    // 1e-9 of the squared clearance, far above rounding) keeps this a strict subset of the
    // exact test below, so no result changes.
    let clear = radius - r;
    if clear > 1e-3 * radius && rho2 < clear * clear * (1.0 - 1e-9) {
        return None;
    }
    let rho = rho2.sqrt();
    if radius - rho >= r || rho == 0.0 || h < h_lo - r || h > h_hi + r {
        return None;
    }
    let s = radius / rho;
    Some((a * s, b * s, h.clamp(h_lo, h_hi.max(h_lo))))
}

/// [`wall_contact`] of the wall's shape alone (a turning wall's velocity not yet added).
#[inline(always)]
fn still_wall_contact(
    kind: &WallKind,
    x: DVec3,
    r: f64,
    since_release_s: Option<f64>,
) -> Option<WallHit> {
    let (nearest, wall_vel) = match *kind {
        WallKind::Plane { point, normal } => {
            let n = DVec3::from(normal);
            let s = (x - DVec3::from(point)).dot(n);
            if s >= r {
                return None;
            }
            return Some(WallHit {
                n,
                delta: r - s,
                wall_vel: DVec3::ZERO,
                wall_spin: DVec3::ZERO,
            });
        }
        WallKind::Drum {
            centre,
            radius,
            half_length,
        } => {
            // The shell about the y axis: across it x and z, along it y.
            let c = DVec3::from(centre);
            let rel = x - c;
            let (a, b, y) = shell_point(rel.x, rel.z, rel.y, radius, r, -half_length, half_length)?;
            (DVec3::new(c.x + a, c.y + y, c.z + b), DVec3::ZERO)
        }
        WallKind::Disk { centre, radius } => {
            let c = DVec3::from(centre);
            let rel = x - c;
            if rel.z.abs() >= r {
                return None;
            }
            let rxy = (rel.x * rel.x + rel.y * rel.y).sqrt();
            let p = if rxy <= radius {
                DVec3::new(x.x, x.y, c.z)
            } else {
                let s = radius / rxy;
                DVec3::new(c.x + rel.x * s, c.y + rel.y * s, c.z)
            };
            (p, DVec3::ZERO)
        }
        WallKind::Cylinder {
            centre,
            radius,
            z_top,
            lift_speed,
        } => {
            let c = DVec3::from(centre);
            let z_bottom = c.z + cylinder_lift_m(lift_speed, since_release_s.unwrap_or(0.0));
            let rel = x - c;
            let (a, b, z) = shell_point(rel.x, rel.y, x.z, radius, r, z_bottom, z_top)?;
            let vz = if since_release_s.is_some() {
                lift_speed
            } else {
                0.0
            };
            (DVec3::new(c.x + a, c.y + b, z), DVec3::new(0.0, 0.0, vz))
        }
    };
    let d = x - nearest;
    let dist = d.length();
    if dist >= r || dist == 0.0 {
        return None;
    }
    Some(WallHit {
        n: d / dist,
        delta: r - dist,
        wall_vel,
        wall_spin: DVec3::ZERO,
    })
}
