//! Synthetic photographs of heaps of known angle (issue 24): a heap, a solid of
//! revolution (a cone with a rounded top), seen from the side or from slightly above, in
//! front of a textured wall, optionally on a table or a plate, with shading, grain blobs, a
//! shadow, a box beside it, vignetting, blur and noise (the corpus of them:
//! `heap_corpus.rs`).
//!
//! Units: lengths in pixels (0.1 mm a pixel, [`PIXEL_M`]), image coordinates from the top
//! left corner of the picture (x to the right, y down, pixel `(col, row)` covering
//! `[col, col + 1) x [row, row + 1)`); heights `v` above the base line in pixels, upward;
//! angles in degrees; brightness in 0-255 levels.
//!
//! The picture is made at [`SS`] x [`SS`] sub-samples a pixel: each sub-sample is classed
//! (heap, grain, plate, box, table, wall) and a pixel's value is the coverage-weighted mean
//! of its classes' levels, so edges are sub-pixel accurate. Then vignetting, blur, noise and
//! rounding to 0-255.

use std::path::Path;

use image::{codecs::jpeg::JpegEncoder, GrayImage, ImageBuffer, Luma};

/// The picture's width and height, pixels.
pub const WIDTH: u32 = 720;
pub const HEIGHT: u32 = 480;
/// Pixel edge in the object plane, m.
pub const PIXEL_M: f64 = 1e-4;
/// Sub-samples per pixel side.
pub const SS: usize = 4;
/// Amplitude of the table's own texture, levels.
const TABLE_TEXTURE: f64 = 4.0;
/// Side of the jittered grid of grain blobs, pixels (one blob a cell at `grains` 1).
const GRAIN_CELL: f64 = 6.0;

/// A small deterministic noise in [-1, 1] (a hash of the pixel), as in tests/photo.rs.
pub fn noise(x: u32, y: u32, salt: u32) -> f64 {
    let mut h = x.wrapping_mul(374_761_393)
        ^ y.wrapping_mul(668_265_263)
        ^ salt.wrapping_mul(2_246_822_519);
    h = (h ^ (h >> 13)).wrapping_mul(1_274_126_177);
    (h ^ (h >> 16)) as f64 / u32::MAX as f64 * 2.0 - 1.0
}

/// A smooth noise in [-1, 1] of feature size `scale` pixels (blotches): [`noise`] on a grid
/// of that side, interpolated with a smoothstep.
fn blotches(x: f64, y: f64, scale: f64, salt: u32) -> f64 {
    let (gx, gy) = (x / scale, y / scale);
    let (ix, iy) = (gx.floor(), gy.floor());
    let (fx, fy) = (smooth(gx - ix), smooth(gy - iy));
    let corner = |dx: f64, dy: f64| noise((ix + dx) as u32, (iy + dy) as u32, salt);
    let top = corner(0.0, 0.0) * (1.0 - fx) + corner(1.0, 0.0) * fx;
    let bottom = corner(0.0, 1.0) * (1.0 - fx) + corner(1.0, 1.0) * fx;
    top * (1.0 - fy) + bottom * fy
}

/// 3t^2 - 2t^3 on [0, 1].
fn smooth(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Which flank a shadow lies against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Side {
    Left,
    Right,
}

/// A soft shadow on the wall beside one flank, at the foot: the triangle between the base
/// line, the flank and a line from `reach * R` beyond the foot up to the flank at `height`
/// of the heap's height; the background in it is darkened by the factor `1 - strength`.
#[derive(Clone, Debug, PartialEq)]
pub struct Shadow {
    pub side: Side,
    /// Share of the background's level taken away (0.3-0.4).
    pub strength: f64,
    /// How far beyond the foot it reaches, as a share of the base radius R.
    pub reach: f64,
    /// How high up the flank it reaches, as a share of the heap's height.
    pub height: f64,
    /// Width of its soft edge, pixels.
    pub soft_px: f64,
}

impl Shadow {
    /// A shadow of strength 0.35 reaching 0.5 R beyond the foot, 0.3 of the height up.
    pub fn on(side: Side) -> Self {
        Shadow {
            side,
            strength: 0.35,
            reach: 0.5,
            height: 0.3,
            soft_px: 8.0,
        }
    }
}

/// A box standing on the base line (or the table) beside the heap.
#[derive(Clone, Debug, PartialEq)]
pub struct SideObject {
    /// Its centre column, pixels from the left edge.
    pub centre_x: f64,
    /// Width and height, pixels.
    pub width_px: f64,
    pub height_px: f64,
    pub level: f64,
}

/// A base plate under the heap (a disc seen edge-on): a band `rows` pixels thick from the
/// base line down, `width_px` wide about the heap's centre, at the heap's level. The heap
/// stands on it with a foot `foot_px` wide (at most the plate's width); the plate is the
/// base (D = `width_px`).
#[derive(Clone, Debug, PartialEq)]
pub struct Plate {
    pub rows: f64,
    pub width_px: f64,
    pub foot_px: f64,
}

impl Plate {
    /// An 8-row plate as wide as the base (400 pixels) under a foot `foot_px` wide.
    pub fn under(foot_px: f64) -> Self {
        Plate {
            rows: 8.0,
            width_px: 400.0,
            foot_px,
        }
    }
}

/// One synthetic photograph of a heap. Lengths in pixels, angles in degrees, levels 0-255.
#[derive(Clone, Debug, PartialEq)]
pub struct HeapPhoto {
    /// Flank angle of the cone, degrees.
    pub angle_deg: f64,
    /// The rounded top: a circular arc tangent to both flanks over `|u| < cap * foot radius`
    /// (0: a sharp apex; below 0.2, so the profile window 0.2-0.8 R stays straight).
    pub cap: f64,
    /// Base radius R, pixels (200: a 40 mm base at 0.1 mm a pixel). The heap's foot is the
    /// base unless a plate says otherwise.
    pub base_radius_px: f64,
    /// The base centre's column, pixels from the left edge of the picture.
    pub centre_x: f64,
    /// The base line, pixels from the top edge (the base surface is the bottom edge of row
    /// `base_y - 1` when whole).
    pub base_y: f64,
    /// Camera elevation above the horizontal, degrees (orthographic view).
    pub tilt_deg: f64,
    pub heap_level: f64,
    /// The background above the table (or everywhere, without a table).
    pub wall_level: f64,
    /// A table: a band at this level from the base line to the bottom edge, full width (and,
    /// with a tilt, its top surface up to `1.5 R sin(tilt)` above the base line).
    pub table: Option<f64>,
    /// Shading of the heap, lit from the left: `+shading` levels at the left foot, a linear
    /// ramp to `-shading` at the right one.
    pub shading: f64,
    /// Amplitude of the wall's stripes and blotches, levels.
    pub wall_texture: f64,
    /// Amplitude of the per-pixel noise, levels.
    pub noise: f64,
    /// Darkening towards the corners: the picture times `1 - vignette r^2 / r_corner^2`
    /// (0-0.5).
    pub vignette: f64,
    /// Density of grain blobs (radius 1.5-3 px) on the heap, 0-1 (1: one in each 6 x 6 px
    /// cell).
    pub grains: f64,
    /// The grains' level; None: the heap's, darker by 40% of the heap/wall contrast.
    pub grain_level: Option<f64>,
    pub shadow: Option<Shadow>,
    pub side_object: Option<SideObject>,
    pub plate: Option<Plate>,
    /// Gaussian blur, pixels (0: none; up to 3).
    pub blur_sigma: f64,
    /// Salt of the noise and textures.
    pub seed: u32,
}

impl Default for HeapPhoto {
    /// A light 35 deg heap with a rounded top on a dark, textured, noisy wall.
    fn default() -> Self {
        HeapPhoto {
            angle_deg: 35.0,
            cap: 0.12,
            base_radius_px: 200.0,
            centre_x: 360.0,
            base_y: 400.0,
            tilt_deg: 0.0,
            heap_level: 185.0,
            wall_level: 70.0,
            table: None,
            shading: 15.0,
            wall_texture: 10.0,
            noise: 12.0,
            vignette: 0.0,
            grains: 0.0,
            grain_level: None,
            shadow: None,
            side_object: None,
            plate: None,
            blur_sigma: 0.0,
            seed: 1,
        }
    }
}

/// What a sub-sample shows.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Class {
    Heap,
    Grain,
    Plate,
    Object,
    Table,
    Wall,
}

const CLASSES: usize = 6;
/// The classes, in their index order.
const ALL: [Class; CLASSES] = [
    Class::Heap,
    Class::Grain,
    Class::Plate,
    Class::Object,
    Class::Table,
    Class::Wall,
];

/// The heap's zero-tilt outline (profile): pixels, `u` from the axis, `z` above the base.
#[derive(Clone, Copy, Debug)]
struct Profile {
    tan_a: f64,
    /// Foot radius.
    foot: f64,
    /// Half-width of the rounded top, its arc's radius and centre height.
    c: f64,
    r: f64,
    z0: f64,
}

impl Profile {
    fn new(angle_deg: f64, foot: f64, cap: f64) -> Self {
        let a = angle_deg.to_radians();
        let c = cap * foot;
        let r = c / a.sin();
        let z0 = (foot - c) * a.tan() - r * a.cos();
        Profile {
            tan_a: a.tan(),
            foot,
            c,
            r,
            z0,
        }
    }

    /// Height of the outline at `u`, 0 beyond the foot.
    fn height(&self, u: f64) -> f64 {
        let u = u.abs();
        if u >= self.foot {
            0.0
        } else if u >= self.c {
            (self.foot - u) * self.tan_a
        } else {
            self.z0 + (self.r * self.r - u * u).sqrt()
        }
    }

    /// The heap's top, pixels above the base.
    fn top(&self) -> f64 {
        self.height(0.0)
    }

    /// Radius of the horizontal circle at height `z` (0 above the top).
    fn radius(&self, z: f64) -> f64 {
        let zt = (self.foot - self.c) * self.tan_a;
        if z <= zt {
            self.foot - z / self.tan_a
        } else {
            (self.r * self.r - (z - self.z0).powi(2)).max(0.0).sqrt()
        }
    }

    /// The silhouette's column at `u` seen `tilt` radians from above: (lower, upper) heights
    /// above the base line, None beyond the foot. The circle at height z projects to an
    /// ellipse centred `z cos t` up with semi-axes rho, rho sin t; the union of those is, in
    /// a column, from the front of the base ellipse up to the maximum over z of
    /// `z cos t + sin t sqrt(rho(z)^2 - u^2)` (concave in z: golden-section search).
    fn column(&self, u: f64, tilt: f64) -> Option<(f64, f64)> {
        if u.abs() >= self.foot {
            return None;
        }
        let (s, k) = (tilt.sin(), tilt.cos());
        if s == 0.0 {
            return Some((0.0, self.height(u)));
        }
        let lower = -s * (self.foot * self.foot - u * u).sqrt();
        let f = |z: f64| z * k + s * (self.radius(z).powi(2) - u * u).max(0.0).sqrt();
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut lo, mut hi) = (0.0, self.height(u));
        for _ in 0..80 {
            let (m1, m2) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if f(m1) < f(m2) {
                lo = m1;
            } else {
                hi = m2;
            }
        }
        Some((lower, f(0.5 * (lo + hi))))
    }
}

/// Composite Simpson's rule of `f` over [a, b] with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    h / 3.0 * (f(a) + inner + f(b))
}

impl HeapPhoto {
    /// The heap's foot radius, pixels: the plate's `foot_px / 2`, else the base radius.
    pub fn foot_radius_px(&self) -> f64 {
        match &self.plate {
            Some(p) => 0.5 * p.foot_px,
            None => self.base_radius_px,
        }
    }

    /// The base diameter D, pixels: the plate's width, else twice the base radius.
    pub fn base_diameter_px(&self) -> f64 {
        match &self.plate {
            Some(p) => p.width_px,
            None => 2.0 * self.base_radius_px,
        }
    }

    /// The base diameter D, m.
    pub fn base_diameter_m(&self) -> f64 {
        self.base_diameter_px() * PIXEL_M
    }

    fn profile(&self) -> Profile {
        Profile::new(self.angle_deg, self.foot_radius_px(), self.cap)
    }

    /// The area, pixels^2, of the heap's zero-tilt outline above the base line within the
    /// base (`|u| <= D/2`): Simpson's rule on the analytic outline, piecewise on the arc and
    /// the flanks (each smooth).
    pub fn true_area_px2(&self) -> f64 {
        let p = self.profile();
        let half = 0.5 * self.base_diameter_px();
        let h = |u: f64| if u <= half { p.height(u) } else { 0.0 };
        let foot = p.foot.min(half);
        let c = p.c.min(foot);
        2.0 * (simpson(h, 0.0, c, 2000) + simpson(h, c, foot, 2000))
    }

    /// The equal-area angle of the true heap, degrees: atan(A / R^2), R = D / 2, A the area
    /// of its zero-tilt outline above the base within the base (whatever the camera's tilt).
    pub fn true_equal_area_deg(&self) -> f64 {
        let r = 0.5 * self.base_diameter_px();
        (self.true_area_px2() / (r * r)).atan().to_degrees()
    }

    /// The flank angle, degrees (the profile fit's truth).
    pub fn true_profile_deg(&self) -> f64 {
        self.angle_deg
    }

    /// The heap's level at column offset `u` (shading, lit from the left).
    fn heap_at(&self, u: f64) -> f64 {
        self.heap_level - self.shading * (u / self.foot_radius_px()).clamp(-1.0, 1.0)
    }

    fn grain_level(&self) -> f64 {
        self.grain_level
            .unwrap_or_else(|| self.heap_level - 0.4 * (self.heap_level - self.wall_level).abs())
    }

    /// The wall's level at the pixel centre (x, y): stripes and blotches.
    fn wall_at(&self, x: f64, y: f64) -> f64 {
        let t = self.wall_texture;
        self.wall_level
            + t * (x / 23.0).sin() * (y / 31.0).cos()
            + 0.8 * t * blotches(x, y, 60.0, self.seed.wrapping_add(11))
    }

    /// The table's level at the pixel centre (x, y): a faint wood grain.
    fn table_at(&self, level: f64, x: f64, y: f64) -> f64 {
        level + TABLE_TEXTURE * (x / 9.0 + 2.0 * (y / 13.0).sin()).sin()
    }

    /// The background's factor at the pixel centre (x, y): `1 - strength` in the shadow,
    /// with soft edges; 1 without one.
    fn shadow_at(&self, x: f64, y: f64) -> f64 {
        let Some(sh) = &self.shadow else { return 1.0 };
        let p = self.profile();
        let sign = if sh.side == Side::Right { 1.0 } else { -1.0 };
        let (u, v) = (sign * (x - self.centre_x), self.base_y - y);
        if u <= 0.0 {
            return 1.0;
        }
        // From the tip F on the base line to T on the flank.
        let (fu, fv) = (p.foot + sh.reach * self.base_radius_px, 0.0);
        let tv = sh.height * p.top();
        let tu = p.foot - tv / p.tan_a;
        let (du, dv) = (tu - fu, tv - fv);
        let len = (du * du + dv * dv).sqrt();
        // Distance from the line F->T, positive on the heap's side (under the line).
        let d = ((v - fv) * du - (u - fu) * dv) / len;
        let soft = sh.soft_px.max(1e-6);
        let inside = smooth(0.5 + d / soft) * smooth(0.5 + v / soft);
        1.0 - sh.strength * inside
    }

    /// The top of the table's band, pixels from the top edge (with a tilt, its top surface
    /// shows above the base line).
    fn table_top(&self) -> f64 {
        self.base_y - 1.5 * self.base_radius_px * self.tilt_deg.to_radians().sin()
    }

    /// The silhouette's (lower, upper) heights above the base line of each sub-column.
    fn columns(&self) -> Vec<Option<(f64, f64)>> {
        let p = self.profile();
        let tilt = self.tilt_deg.to_radians();
        (0..WIDTH as usize * SS)
            .map(|i| {
                let x = (i as f64 + 0.5) / SS as f64;
                p.column(x - self.centre_x, tilt)
            })
            .collect()
    }

    /// The grain blobs, as a sub-sample mask (row-major, `WIDTH * SS` wide): blobs of
    /// radius 1.5-3 px whose centres lie on the heap, one a cell of a jittered grid with
    /// probability `grains`.
    fn grain_mask(&self, cols: &[Option<(f64, f64)>]) -> Vec<bool> {
        let (sw, sh) = (WIDTH as usize * SS, HEIGHT as usize * SS);
        let mut mask = vec![false; sw * sh];
        if self.grains <= 0.0 {
            return mask;
        }
        let salt = self.seed.wrapping_mul(7).wrapping_add(3);
        let n_x = (WIDTH as f64 / GRAIN_CELL).ceil() as u32;
        let n_y = (HEIGHT as f64 / GRAIN_CELL).ceil() as u32;
        for j in 0..n_y {
            for i in 0..n_x {
                if 0.5 * (noise(i, j, salt) + 1.0) >= self.grains {
                    continue;
                }
                let cx = (i as f64 + 0.5 + 0.5 * noise(i, j, salt + 1)) * GRAIN_CELL;
                let cy = (j as f64 + 0.5 + 0.5 * noise(i, j, salt + 2)) * GRAIN_CELL;
                let rad = 2.25 + 0.75 * noise(i, j, salt + 3);
                let sc = ((cx * SS as f64) as usize).min(sw - 1);
                let on_heap = matches!(cols[sc], Some((lo, hi)) if {
                    let v = self.base_y - cy;
                    v > lo && v < hi
                });
                if !on_heap {
                    continue;
                }
                let s = SS as f64;
                let (x0, x1) = (
                    ((cx - rad) * s).floor().max(0.0) as usize,
                    ((cx + rad) * s).ceil() as usize,
                );
                let (y0, y1) = (
                    ((cy - rad) * s).floor().max(0.0) as usize,
                    ((cy + rad) * s).ceil() as usize,
                );
                for sy in y0..y1.min(sh) {
                    for sx in x0..x1.min(sw) {
                        let (px, py) = ((sx as f64 + 0.5) / s, (sy as f64 + 0.5) / s);
                        if (px - cx).powi(2) + (py - cy).powi(2) <= rad * rad {
                            mask[sy * sw + sx] = true;
                        }
                    }
                }
            }
        }
        mask
    }

    /// What the sub-sample at (x, y) shows (image coordinates, pixels), `col` its
    /// sub-column's silhouette, `grain` whether a grain blob covers it.
    fn class_at(&self, x: f64, y: f64, col: Option<(f64, f64)>, grain: bool) -> Class {
        let v = self.base_y - y;
        if let Some((lo, hi)) = col {
            if v > lo && v < hi {
                return if grain { Class::Grain } else { Class::Heap };
            }
        }
        if let Some(p) = &self.plate {
            if v <= 0.0 && v > -p.rows && (x - self.centre_x).abs() <= 0.5 * p.width_px {
                return Class::Plate;
            }
        }
        if let Some(o) = &self.side_object {
            if v > 0.0 && v < o.height_px && (x - o.centre_x).abs() <= 0.5 * o.width_px {
                return Class::Object;
            }
        }
        if self.table.is_some() && y >= self.table_top() {
            return Class::Table;
        }
        Class::Wall
    }

    /// Each pixel's coverage by each class, as counts of its `SS * SS` sub-samples.
    fn coverage(&self) -> Vec<[u8; CLASSES]> {
        let cols = self.columns();
        let grains = self.grain_mask(&cols);
        let sw = WIDTH as usize * SS;
        let mut out = vec![[0u8; CLASSES]; (WIDTH * HEIGHT) as usize];
        for sy in 0..HEIGHT as usize * SS {
            let y = (sy as f64 + 0.5) / SS as f64;
            for (sx, &col) in cols.iter().enumerate() {
                let x = (sx as f64 + 0.5) / SS as f64;
                let class = self.class_at(x, y, col, grains[sy * sw + sx]);
                out[(sy / SS) * WIDTH as usize + sx / SS][class as usize] += 1;
            }
        }
        out
    }

    /// The picture: coverage-weighted levels, vignetting, blur, noise, rounded to 0-255.
    pub fn render(&self) -> GrayImage {
        let cover = self.coverage();
        let n = (SS * SS) as f64;
        let (cx, cy) = (0.5 * WIDTH as f64, 0.5 * HEIGHT as f64);
        let corner2 = cx * cx + cy * cy;
        let grain = self.grain_level();
        let flat: ImageBuffer<Luma<f32>, Vec<f32>> = ImageBuffer::from_fn(WIDTH, HEIGHT, |x, y| {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let c = cover[(y * WIDTH + x) as usize];
            let shadow = self.shadow_at(px, py);
            let mut v = 0.0;
            for (class, &count) in ALL.iter().zip(c.iter()) {
                if count == 0 {
                    continue;
                }
                let level = match class {
                    Class::Heap => self.heap_at(px - self.centre_x),
                    Class::Grain => grain,
                    Class::Plate => self.heap_level,
                    Class::Object => self.side_object.as_ref().map_or(0.0, |o| o.level),
                    Class::Table => shadow * self.table_at(self.table.unwrap_or(0.0), px, py),
                    Class::Wall => shadow * self.wall_at(px, py),
                };
                v += level * count as f64 / n;
            }
            let r2 = (px - cx).powi(2) + (py - cy).powi(2);
            Luma([(v * (1.0 - self.vignette * r2 / corner2)) as f32])
        });
        let blurred = if self.blur_sigma > 0.0 {
            imageproc::filter::gaussian_blur_f32(&flat, self.blur_sigma as f32)
        } else {
            flat
        };
        let salt = self.seed.wrapping_mul(13).wrapping_add(5);
        GrayImage::from_fn(WIDTH, HEIGHT, |x, y| {
            let v = blurred.get_pixel(x, y)[0] as f64 + self.noise * noise(x, y, salt);
            Luma([v.round().clamp(0.0, 255.0) as u8])
        })
    }
}

/// Save `img` as a JPEG of `quality` (1-100).
pub fn save_jpeg(img: &GrayImage, path: &Path, quality: u8) {
    let mut bytes = Vec::new();
    JpegEncoder::new_with_quality(&mut bytes, quality)
        .encode_image(img)
        .unwrap();
    std::fs::write(path, bytes).unwrap();
}

/// Save `img` as a PNG.
pub fn save_png(img: &GrayImage, path: &Path) {
    img.save_with_format(path, image::ImageFormat::Png).unwrap();
}
