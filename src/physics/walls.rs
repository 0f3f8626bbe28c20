//! Wall geometry: the nearest point of each wall to a sphere (docs/model.md 1.3), and the lift
//! law of the cylinder the release raises. Walls use the same contact laws as particles with
//! R_j -> inf, m_j -> inf.

use glam::DVec3;

use crate::scene::{SimParams, WallKind};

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

/// A wall contact: unit normal (wall to particle), overlap (m), wall velocity at the point.
#[derive(Clone, Copy, Debug)]
pub struct WallHit {
    pub n: DVec3,
    pub delta: f64,
    pub wall_vel: DVec3,
}

/// The contact of a sphere (centre `x`, radius `r`) with a wall, where a lifting cylinder
/// started lifting `lift_dt` seconds ago (None: not lifting). None when they do not touch.
#[inline(always)]
pub fn wall_contact(kind: &WallKind, x: DVec3, r: f64, lift_dt: Option<f64>) -> Option<WallHit> {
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
            });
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
            let z_bottom = c.z + cylinder_lift_m(lift_speed, lift_dt.unwrap_or(0.0));
            let rel = x - c;
            let rxy2 = rel.x * rel.x + rel.y * rel.y;
            // Most spheres are well inside: tell them without the root. The margin (a
            // relative 1e-9 of the squared clearance, far above rounding) keeps this a
            // strict subset of the exact test below, so no result changes.
            let clear = radius - r;
            if clear > 1e-3 * radius && rxy2 < clear * clear * (1.0 - 1e-9) {
                return None;
            }
            let rxy = rxy2.sqrt();
            if radius - rxy >= r || rxy == 0.0 || x.z < z_bottom - r || x.z > z_top + r {
                return None;
            }
            let s = radius / rxy;
            let z = x.z.clamp(z_bottom, z_top.max(z_bottom));
            let vz = if lift_dt.is_some() { lift_speed } else { 0.0 };
            (
                DVec3::new(c.x + rel.x * s, c.y + rel.y * s, z),
                DVec3::new(0.0, 0.0, vz),
            )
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
    })
}
