//! The figure camera: perspective or orthographic, framed on a box around the heap.

use glam::{Mat4, Vec3};

use crate::scene::{CameraKind, Render};

/// A camera in metres from the view's anchor (the base centre), z up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    /// Unit view direction.
    pub forward: Vec3,
    pub right: Vec3,
    pub up: Vec3,
    pub perspective: bool,
    /// Vertical field of view (rad), perspective only.
    pub fov_y: f32,
    /// Half the visible height at the target (m).
    pub half_height: f32,
    pub near: f32,
    pub far: f32,
}

impl Camera {
    /// Frame the cylinder x^2 + y^2 <= `rho`^2, `z0` <= z <= `z1` (m from the anchor) for a picture
    /// of aspect `aspect` (width / height), seen from the scene's azimuth and elevation.
    /// Azimuth 0 looks along +y (the silhouette's convention: x to the right).
    pub fn framing(cfg: &Render, rho: f32, z0: f32, z1: f32, aspect: f32) -> Camera {
        let (sa, ca) = (cfg.azimuth_deg as f32).to_radians().sin_cos();
        let (se, ce) = (cfg.elevation_deg as f32).to_radians().sin_cos();
        let forward = Vec3::new(-sa * ce, ca * ce, -se);
        let right = Vec3::new(ca, sa, 0.0);
        let up = right.cross(forward);
        let rho = rho.max(1e-4);
        let (z0, z1) = (z0.min(z1), z1.max(z0 + 1e-4));
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        // The vertical cylinder of radius rho from z0 to z1, by its rims.
        for k in 0..128 {
            let a = (k % 64) as f32 * std::f32::consts::TAU / 64.0;
            let z = if k < 64 { z0 } else { z1 };
            let p = Vec3::new(rho * a.cos(), rho * a.sin(), z);
            let q = Vec3::new(p.dot(right), p.dot(up), p.dot(forward));
            lo = lo.min(q);
            hi = hi.max(q);
        }
        let mid = 0.5 * (lo + hi);
        let target = mid.x * right + mid.y * up + mid.z * forward;
        // 8% margin around the box.
        let half_height = 1.08 * (0.5 * (hi.y - lo.y)).max(0.5 * (hi.x - lo.x) / aspect.max(1e-3));
        let depth_half = 0.5 * (hi.z - lo.z);
        let perspective = cfg.camera == CameraKind::Perspective;
        let fov_y = (cfg.fov_deg as f32).to_radians();
        let dist = if perspective {
            half_height / (0.5 * fov_y).tan() + depth_half
        } else {
            3.0 * (depth_half + half_height)
        };
        Camera {
            eye: target - dist * forward,
            target,
            forward,
            right,
            up,
            perspective,
            fov_y,
            half_height: if perspective {
                dist * (0.5 * fov_y).tan()
            } else {
                half_height
            },
            near: (dist - 1.5 * depth_half - half_height).max(1e-4 * dist),
            far: dist + 1.5 * depth_half + half_height,
        }
    }

    /// World (m from the anchor) to clip space, depth in [0, 1].
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let view = Mat4::look_at_rh(self.eye, self.target, self.up);
        let proj = if self.perspective {
            Mat4::perspective_rh(self.fov_y, aspect, self.near, self.far)
        } else {
            let h = self.half_height;
            Mat4::orthographic_rh(-h * aspect, h * aspect, -h, h, self.near, self.far)
        };
        proj * view
    }

    /// Metres per pixel at the target's distance, for a picture `height_px` high.
    pub fn metres_per_pixel(&self, height_px: u32) -> f64 {
        2.0 * self.half_height as f64 / height_px as f64
    }
}
