//! The sphere pass (shaders/render/spheres.wgsl with shaded.wgsl or temperature.wgsl): lit
//! sphere impostors, the base disk and the cylinder seen through a camera: the `shaded` and
//! `temperature` views, and the spheres under the force chains.

use glam::Vec3;

use super::area::Area;
use super::camera::Camera;
use super::force_chains;
use super::picture::Picture;
use super::prepare::Prepared;
use super::renderer::{Renderer, COLOUR, MSAA};
use super::shaders::{module, Module};
use super::target::{Format, PassFn};
use super::view::{Cut, View};
use crate::gpu::context::GpuContext;
use crate::scene::{Render, ViewKind};

/// The target of a figure: sRGB colour, multisampled, with depth.
pub(super) const FIGURE: Format = Format {
    texture: COLOUR,
    samples: MSAA,
    depth: true,
};

/// Sphere, base and cylinder pipelines of one colouring module.
pub(super) struct SpherePipes {
    spheres: wgpu::RenderPipeline,
    base: wgpu::RenderPipeline,
    cylinder: wgpu::RenderPipeline,
}

impl Renderer {
    fn sphere_pipes(&self, ctx: &GpuContext, kind: Module) -> &SpherePipes {
        let cell = if kind == Module::Temperature {
            &self.temperature
        } else {
            &self.shaded
        };
        cell.get_or_init(|| {
            let m = module(ctx, "spheres", kind);
            SpherePipes {
                spheres: self.pipeline(ctx, &m, "sphere_vs", "sphere_fs", COLOUR, true, MSAA),
                base: self.pipeline(ctx, &m, "base_vs", "base_fs", COLOUR, true, MSAA),
                cylinder: self.pipeline(ctx, &m, "cylinder_vs", "cylinder_fs", COLOUR, true, MSAA),
            }
        })
    }

    /// A view through a camera (every view but the top view of the base and the
    /// silhouette): the camera set into `v`, the spheres drawn (and the force chains over
    /// them for that view). Returns the picture's bytes and its scale (m per px at the
    /// target).
    pub(super) fn camera_picture(
        &self,
        ctx: &GpuContext,
        p: &Prepared,
        pic: &Picture,
        cfg: &Render,
        v: &mut View,
        area: &Area,
    ) -> anyhow::Result<(Vec<u8>, f64)> {
        let st = &p.stats;
        let cam = pic
            .camera
            .unwrap_or_else(|| self.frame_camera(p, cfg, area.aspect()));
        area.set_camera(v, &cam, pic.width, pic.height);
        let scale_m_per_px = cam.metres_per_pixel(area.size.1.round() as u32);
        if pic.view == ViewKind::Temperature && cfg.section_cut {
            // Remove the half nearer the camera: the cut face looks at it.
            let n = Vec3::new(-cam.forward.x, -cam.forward.y, 0.0).normalize_or_zero();
            v.cut = Cut {
                normal: n.to_array(),
                on: 1.0,
            };
        }
        if pic.view == ViewKind::ForceChains {
            force_chains::set_widths(&mut v.style, st, scale_m_per_px);
        }
        let module_kind = if pic.view == ViewKind::Temperature {
            Module::Temperature
        } else {
            Module::Shaded
        };
        let pipes = self.sphere_pipes(ctx, module_kind);
        if let Some(mut c) = p.cylinder {
            // Drawn up to a little above the particles, not its whole height.
            let top = st.top_m.unwrap_or(c.bottom_m) + 2.0 * st.radius_max_m.unwrap_or(0.0);
            c.top_m = c.top_m.min(top.max(c.bottom_m));
            v.cylinder = c;
        }
        let mut passes = vec![sphere_pass(pipes, p)];
        if pic.view == ViewKind::ForceChains {
            passes.push(self.chain_pass(ctx, p.src.n));
        }
        let bytes = self.draw_passes(ctx, p, v, FIGURE, passes)?;
        Ok((bytes, scale_m_per_px))
    }

    /// The camera framed on the state: the base (or the particles' reach, if wider) and the
    /// particles' height.
    pub fn frame_camera(&self, p: &Prepared, cfg: &Render, aspect: f32) -> Camera {
        let st = &p.stats;
        let rho = st
            .rho_m
            .unwrap_or(0.0)
            .max(p.base.map_or(0.0, |(_, r)| r as f32));
        let top = st.top_m.unwrap_or(0.0);
        let bottom = if p.base.is_some() {
            0.0
        } else {
            st.bottom_m.unwrap_or(0.0)
        };
        Camera::framing(cfg, rho, bottom, top, aspect)
    }
}

/// The base (192 vertices: a disk of 64 triangles), the cylinder (64 quads) and the sphere
/// impostors (a quad each), in that order.
fn sphere_pass<'r>(pipes: &'r SpherePipes, p: &Prepared) -> PassFn<'r> {
    let n = p.src.n;
    let has_base = p.base.is_some();
    let has_cylinder = p.cylinder.is_some();
    Box::new(move |pass: &mut wgpu::RenderPass<'_>| {
        if has_base {
            pass.set_pipeline(&pipes.base);
            pass.draw(0..192, 0..1);
        }
        if has_cylinder {
            pass.set_pipeline(&pipes.cylinder);
            pass.draw(0..6 * 64, 0..1);
        }
        pass.set_pipeline(&pipes.spheres);
        pass.draw(0..6, 0..n);
    })
}
