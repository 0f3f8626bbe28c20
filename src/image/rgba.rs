//! The 8-bit RGBA image every figure and chart is drawn on, with its pixel accessors and the
//! two drawing operations (blend, fill) that labels and charts build on.
//!
//! Conventions: pixels are 8-bit sRGB-encoded RGBA with straight (not premultiplied) alpha,
//! stored row-major with the top row first; `x` grows to the right and `y` downwards. Accessors
//! ([`Rgba::get`], [`Rgba::put`]) take unsigned coordinates and panic outside the image; drawing
//! operations ([`Rgba::blend`], [`Rgba::fill_rect`]) take signed coordinates and clip silently, so
//! callers can draw shapes that run off the edge.

use anyhow::ensure;

/// An 8-bit sRGB RGBA image, row-major, top row first (4 bytes a pixel, no row padding).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgba {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes: R, G, B, A for each pixel.
    pub data: Vec<u8>,
}

impl Rgba {
    /// A `width` x `height` image with every pixel set to `fill`.
    pub fn new(width: u32, height: u32, fill: [u8; 4]) -> Self {
        Rgba {
            width,
            height,
            data: fill.repeat(width as usize * height as usize),
        }
    }

    /// Wrap raw RGBA bytes; errors unless `data.len() == width * height * 4`.
    pub fn from_raw(width: u32, height: u32, data: Vec<u8>) -> anyhow::Result<Self> {
        let expected = width as usize * height as usize * 4;
        ensure!(
            data.len() == expected,
            "RGBA buffer for {width}x{height} needs {expected} bytes, got {}",
            data.len()
        );
        Ok(Rgba {
            width,
            height,
            data,
        })
    }

    /// Number of pixels, `width * height`.
    pub fn pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }

    fn index(&self, x: u32, y: u32) -> usize {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside {}x{} image",
            self.width,
            self.height
        );
        (y as usize * self.width as usize + x as usize) * 4
    }

    /// The pixel at (`x`, `y`). Panics outside the image.
    pub fn get(&self, x: u32, y: u32) -> [u8; 4] {
        let i = self.index(x, y);
        [
            self.data[i],
            self.data[i + 1],
            self.data[i + 2],
            self.data[i + 3],
        ]
    }

    /// Set the pixel at (`x`, `y`) to `c`. Panics outside the image.
    pub fn put(&mut self, x: u32, y: u32, c: [u8; 4]) {
        let i = self.index(x, y);
        self.data[i..i + 4].copy_from_slice(&c);
    }

    /// Whether the signed coordinate lies inside the image; returns it as unsigned if so.
    fn inside(&self, x: i32, y: i32) -> Option<(u32, u32)> {
        if x >= 0 && y >= 0 && (x as u32) < self.width && (y as u32) < self.height {
            Some((x as u32, y as u32))
        } else {
            None
        }
    }

    /// Composite `c` over the pixel at (`x`, `y`) with coverage `alpha` in [0, 1] (clamped),
    /// "source over" with straight alpha. The effective source opacity is
    /// `alpha * c[3] / 255`. Colour channels are mixed directly in sRGB-encoded space (not
    /// linear light), which is what most 2-D plotting libraries do and is adequate for
    /// antialiased text and thin lines. Coordinates outside the image are ignored.
    pub fn blend(&mut self, x: i32, y: i32, c: [u8; 4], alpha: f32) {
        let Some((x, y)) = self.inside(x, y) else {
            return;
        };
        let a = (alpha.clamp(0.0, 1.0) * c[3] as f32 / 255.0).clamp(0.0, 1.0);
        if a <= 0.0 {
            return;
        }
        let i = self.index(x, y);
        let dst = &mut self.data[i..i + 4];
        let da = dst[3] as f32 / 255.0;
        let out_a = a + da * (1.0 - a);
        for k in 0..3 {
            let s = c[k] as f32;
            let d = dst[k] as f32;
            // Straight alpha: weight the destination by its own opacity.
            let v = if out_a > 0.0 {
                (s * a + d * da * (1.0 - a)) / out_a
            } else {
                0.0
            };
            dst[k] = v.round().clamp(0.0, 255.0) as u8;
        }
        dst[3] = (out_a * 255.0).round().clamp(0.0, 255.0) as u8;
    }

    /// Set every pixel with `x0 <= x < x1` and `y0 <= y < y1` to `c` (no blending), clipped to
    /// the image. Empty or reversed ranges draw nothing.
    pub fn fill_rect(&mut self, x0: i32, y0: i32, x1: i32, y1: i32, c: [u8; 4]) {
        let cx0 = x0.max(0) as i64;
        let cy0 = y0.max(0) as i64;
        let cx1 = (x1 as i64).min(self.width as i64);
        let cy1 = (y1 as i64).min(self.height as i64);
        if cx0 >= cx1 || cy0 >= cy1 {
            return;
        }
        let w = self.width as usize;
        for y in cy0 as usize..cy1 as usize {
            let row = &mut self.data[(y * w + cx0 as usize) * 4..(y * w + cx1 as usize) * 4];
            for px in row.chunks_exact_mut(4) {
                px.copy_from_slice(&c);
            }
        }
    }
}
