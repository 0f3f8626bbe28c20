//! Where the picture goes in its target, clear of the labels (the caption above, the scale
//! bar below, the colour bar to the right), and a camera's projection onto that area.

use super::camera::Camera;
use super::labels;
use super::view::{Content, Direction, Eye, View};

/// The picture's area in a `w` x `h` target and the colour bar's place.
pub(super) struct Area {
    /// Centre and size of the picture's area (px).
    pub centre: (f32, f32),
    pub size: (f32, f32),
    pub margin: u32,
    /// The colour bar: x, y, width, height (px).
    pub bar: (i32, i32, u32, u32),
}

impl Area {
    /// `lines`: caption lines; `bar`: the colour bar's lo, hi and label.
    pub fn new(w: u32, h: u32, labels: bool, lines: usize, bar: Option<(f64, f64, &str)>) -> Area {
        let margin = (h / 40).max(8);
        let (wf, hf) = (w as f32, h as f32);
        if !labels {
            return Area {
                centre: (0.5 * wf, 0.5 * hf),
                size: (wf, hf),
                margin,
                bar: (0, 0, 0, 0),
            };
        }
        let px = labels::label_px(h);
        let top = margin as f32 + 1.2 * px * lines as f32;
        let bottom = margin as f32 + 1.6 * px;
        let (mut right, mut bar_rect) = (0.0, (0, 0, 0, 0));
        if let Some((lo, hi, label)) = bar {
            let bw = (w / 40).max(10);
            let bh = h / 2;
            // Room for the label above and the tick labels to the right.
            let ticks = [lo, hi, 0.5 * (lo + hi)]
                .iter()
                .map(|v| labels::text_size(&labels::format_value(*v), px).0)
                .max()
                .unwrap_or(0);
            let need = labels::text_size(label, px).0.max(bw + ticks + px as u32);
            let x = w as i32 - need as i32 - margin as i32;
            bar_rect = (x, (h / 4) as i32, bw, bh);
            right = (need + 2 * margin) as f32;
        }
        let size = ((wf - right).max(1.0), (hf - top - bottom).max(1.0));
        Area {
            centre: (0.5 * size.0, top + 0.5 * size.1),
            size,
            margin,
            bar: bar_rect,
        }
    }

    /// The area as the uniform's `content`.
    pub fn content(&self) -> Content {
        Content {
            centre_px: [self.centre.0, self.centre.1],
            size_px: [self.size.0, self.size.1],
        }
    }

    /// Width over height of the area.
    pub fn aspect(&self) -> f32 {
        self.size.0 / self.size.1
    }

    /// The camera into the uniform; the projection maps onto this area of the `w` x `h`
    /// target.
    pub fn set_camera(&self, v: &mut View, cam: &Camera, w: u32, h: u32) {
        let (wf, hf) = (w as f32, h as f32);
        let to_area = glam::Mat4::from_cols(
            glam::Vec4::new(self.size.0 / wf, 0.0, 0.0, 0.0),
            glam::Vec4::new(0.0, self.size.1 / hf, 0.0, 0.0),
            glam::Vec4::Z,
            glam::Vec4::new(
                2.0 * self.centre.0 / wf - 1.0,
                1.0 - 2.0 * self.centre.1 / hf,
                0.0,
                1.0,
            ),
        );
        v.view_proj = (to_area * cam.view_proj(self.aspect())).to_cols_array_2d();
        v.eye = Eye {
            pos_m: cam.eye.to_array(),
            perspective: if cam.perspective { 1.0 } else { 0.0 },
        };
        v.forward = Direction::new(cam.forward);
        v.right = Direction::new(cam.right);
        v.up = Direction::new(cam.up);
    }
}
