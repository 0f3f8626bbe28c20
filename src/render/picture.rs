//! One figure of one view: the uniform of its colour scale, the area clear of the labels,
//! the view's pass (`spheres`, `base_stress`, `silhouette`), then the labels drawn on the
//! host (caption, scale bar, colour bar).

use anyhow::bail;

use super::area::Area;
use super::camera::Camera;
use super::force_chains::SPHERE_FADE;
use super::labels;
use super::prepare::Prepared;
use super::renderer::Renderer;
use super::view::{self, ColourRange, Stats, View};
use crate::gpu::context::GpuContext;
use crate::image::{ColourMap, Rgba};
use crate::scene::{ColourBy, ForceScale, Render, ViewKind};

/// What one picture shows and how (from the scene's `[render]` and the command line).
#[derive(Clone, Debug)]
pub struct Picture {
    pub view: ViewKind,
    pub width: u32,
    pub height: u32,
    /// A fixed camera (video frames keep the first frame's); `None`: framed on the state.
    pub camera: Option<Camera>,
    /// The silhouette's azimuth (deg) and pixel (m).
    pub azimuth_deg: f64,
    pub pixel_m: f64,
    /// Caption lines above the view name and time (e.g. the scene name).
    pub title: String,
}

/// The colour bar of a view, in the units it shows.
#[derive(Clone, Copy)]
struct ColourBar {
    map: ColourMap,
    lo: f64,
    hi: f64,
    log: bool,
    label: &'static str,
}

/// The colour scale of `kind` on the state `st` (with `cfg`'s colouring): the colour mode,
/// the fade and the range set into `v`; the bar to draw, if the view has one.
fn colour_scale(kind: ViewKind, cfg: &Render, st: &Stats, v: &mut View) -> Option<ColourBar> {
    let bar = |map, lo: f64, hi: f64, log, label| ColourBar {
        map,
        lo,
        hi,
        log,
        label,
    };
    let scale = match kind {
        ViewKind::BaseStress => {
            let (_, hi) = st.stress_pa.unwrap_or((0.0, 1.0));
            let label = "base normal stress (Pa)";
            Some(bar(ColourMap::Viridis, 0.0, hi as f64, false, label))
        }
        ViewKind::Temperature => {
            v.counts.mode = view::MODE_TEMPERATURE;
            let (lo, hi) = st.temp_k.unwrap_or((0.0, 0.0));
            let label = "temperature (K)";
            Some(bar(ColourMap::Inferno, lo as f64, hi as f64, false, label))
        }
        ViewKind::ForceChains => {
            v.style.fade = SPHERE_FADE;
            let (lo, hi) = st.force_n.unwrap_or((0.0, 1.0));
            let log = cfg.force_scale == ForceScale::Log;
            let lo = if log {
                (lo as f64).max(hi as f64 * 1e-4)
            } else {
                0.0
            };
            Some(bar(
                ColourMap::Viridis,
                lo,
                hi as f64,
                log,
                "normal force (N)",
            ))
        }
        _ => match cfg.colour_by {
            ColourBy::Material => None,
            ColourBy::Speed => {
                v.counts.mode = view::MODE_SPEED;
                let hi = st.speed_max_m_s.unwrap_or(0.0) as f64;
                Some(bar(ColourMap::Viridis, 0.0, hi, false, "speed (m/s)"))
            }
            ColourBy::Height => {
                v.counts.mode = view::MODE_HEIGHT;
                let hi = st.top_m.unwrap_or(0.0) as f64;
                Some(bar(ColourMap::Viridis, 0.0, hi, false, "height (mm)"))
            }
        },
    };
    scale.map(|b| {
        let (lo, hi) = if b.hi > b.lo {
            (b.lo, b.hi)
        } else {
            (b.lo - 0.5, b.lo + 0.5)
        };
        v.range = ColourRange {
            lo: lo as f32,
            hi: hi as f32,
            log: if b.log { 1.0 } else { 0.0 },
            map: b.map.shader_index() as f32,
        };
        // The shader works in SI units; the bar may show another (mm for heights).
        let show = if b.label.ends_with("(mm)") { 1e3 } else { 1.0 };
        ColourBar {
            lo: lo * show,
            hi: hi * show,
            ..b
        }
    })
}

/// The caption: the picture's title (if any), then the view's name and the state's time.
fn caption_lines(pic: &Picture, time_s: f64) -> Vec<String> {
    let mut lines = Vec::new();
    if !pic.title.is_empty() {
        lines.push(pic.title.clone());
    }
    lines.push(format!(
        "{}  t = {:.3} s",
        pic.view.name().replace('_', " "),
        time_s
    ));
    lines
}

impl Renderer {
    /// A figure of one view, labelled (caption, scale bar, colour bar) when `labels`.
    pub fn picture(
        &self,
        ctx: &GpuContext,
        p: &Prepared,
        pic: &Picture,
        cfg: &Render,
    ) -> anyhow::Result<Rgba> {
        let (w, h) = (pic.width, pic.height);
        let max_dim = ctx.limits.max_texture_dimension_2d;
        if w > max_dim || h > max_dim {
            bail!("a {w} x {h} picture exceeds this GPU's texture limit ({max_dim})");
        }
        if pic.view == ViewKind::Silhouette {
            return self.silhouette_picture(ctx, p, pic.azimuth_deg, pic.pixel_m);
        }
        let mut v = p.view(w, h);
        let bar = colour_scale(pic.view, cfg, &p.stats, &mut v);
        let lines = caption_lines(pic, p.src.time_s);
        let area = Area::new(
            w,
            h,
            cfg.labels,
            lines.len(),
            bar.map(|b| (b.lo, b.hi, b.label)),
        );
        v.content = area.content();
        let (bytes, scale_m_per_px) = if pic.view == ViewKind::BaseStress {
            self.base_stress_picture(ctx, p, &mut v, &area)?
        } else {
            self.camera_picture(ctx, p, pic, cfg, &mut v, &area)?
        };
        let mut img = Rgba::from_raw(w, h, bytes)?;
        if cfg.labels {
            labels::caption(&mut img, &lines);
            let m = area.margin as i32;
            labels::scale_bar(&mut img, m, h as i32 - m, scale_m_per_px, w / 4);
            if let Some(b) = bar {
                let (x, y, bw, bh) = area.bar;
                labels::colour_bar(&mut img, x, y, bw, bh, b.map, b.lo, b.hi, b.log, b.label);
            }
        }
        Ok(img)
    }
}
