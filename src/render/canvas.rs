//! Host-side 2-D images: an 8-bit RGBA buffer, PNG and animated PNG (APNG) files, and the
//! golden-image comparison used by the figure tests.
//!
//! Conventions: pixels are 8-bit sRGB-encoded RGBA with straight (not premultiplied) alpha,
//! stored row-major with the top row first; `x` grows to the right and `y` downwards. Accessors
//! ([`Rgba::get`], [`Rgba::put`]) take unsigned coordinates and panic outside the image; drawing
//! operations ([`Rgba::blend`], [`Rgba::fill_rect`]) take signed coordinates and clip silently, so
//! callers can draw shapes that run off the edge.

use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use anyhow::{bail, ensure, Context};

use crate::output::write_atomic;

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

/// A PNG encoder for `width` x `height` 8-bit RGBA marked as sRGB (perceptual intent).
fn rgba_encoder<W: std::io::Write>(w: W, width: u32, height: u32) -> png::Encoder<'static, W> {
    let mut enc = png::Encoder::new(w, width, height);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    enc
}

/// Encode `img` as an 8-bit RGBA PNG with an sRGB chunk.
pub fn encode_png(img: &Rgba) -> anyhow::Result<Vec<u8>> {
    ensure!(
        img.data.len() == img.pixels() * 4,
        "RGBA buffer for {}x{} has {} bytes",
        img.width,
        img.height,
        img.data.len()
    );
    let mut out = Vec::new();
    {
        let enc = rgba_encoder(&mut out, img.width, img.height);
        let mut writer = enc.write_header().context("cannot write PNG header")?;
        writer
            .write_image_data(&img.data)
            .context("cannot encode PNG image data")?;
        writer.finish().context("cannot finish PNG")?;
    }
    Ok(out)
}

/// Write `img` to `path` as an 8-bit RGBA sRGB PNG, atomically (temporary file, then rename).
pub fn write_png(path: &Path, img: &Rgba) -> anyhow::Result<()> {
    let bytes = encode_png(img).with_context(|| format!("cannot encode {}", path.display()))?;
    write_atomic(path, &bytes)
}

/// Read a PNG into RGBA. Grey, grey + alpha, RGB and RGBA are accepted (palette images and
/// 16-bit or sub-byte depths too: they are expanded and reduced to 8 bits); missing alpha
/// becomes 255. Of an animated PNG only the default image is read. Errors name the path.
pub fn read_png(path: &Path) -> anyhow::Result<Rgba> {
    let file = File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    decode_png(BufReader::new(file)).with_context(|| format!("cannot read PNG {}", path.display()))
}

fn decode_png<R: std::io::Read>(r: R) -> anyhow::Result<Rgba> {
    let mut dec = png::Decoder::new(r);
    dec.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = dec.read_info()?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buf)?;
    ensure!(
        frame.bit_depth == png::BitDepth::Eight,
        "unsupported bit depth {:?}",
        frame.bit_depth
    );
    let (w, h) = (frame.width, frame.height);
    let channels = match frame.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => bail!("unsupported colour type {other:?}"),
    };
    let mut data = Vec::with_capacity(w as usize * h as usize * 4);
    for row in buf.chunks(frame.line_size).take(h as usize) {
        for px in row[..w as usize * channels].chunks_exact(channels) {
            let rgba = match channels {
                1 => [px[0], px[0], px[0], 255],
                2 => [px[0], px[0], px[0], px[1]],
                3 => [px[0], px[1], px[2], 255],
                _ => [px[0], px[1], px[2], px[3]],
            };
            data.extend_from_slice(&rgba);
        }
    }
    Rgba::from_raw(w, h, data)
}

/// The frame delay `1 / fps` seconds as the closest fraction `num / den` with 16-bit terms,
/// as APNG stores it.
fn frame_delay(fps: f64) -> anyhow::Result<(u16, u16)> {
    ensure!(
        fps.is_finite() && fps > 0.0,
        "frame rate must be positive and finite, got {fps}"
    );
    let delay = 1.0 / fps;
    let mut best = (1u16, 1u16);
    let mut best_err = f64::INFINITY;
    for den in 1..=u16::MAX {
        let num = (delay * den as f64).round();
        if !(1.0..=u16::MAX as f64).contains(&num) {
            continue;
        }
        let err = (num / den as f64 - delay).abs();
        if err < best_err {
            best_err = err;
            best = (num as u16, den);
            if err <= delay * 1e-12 {
                break;
            }
        }
    }
    ensure!(
        best_err.is_finite(),
        "frame rate {fps} cannot be stored in an APNG"
    );
    Ok(best)
}

/// Write the PNG files `frames` (in order) as one animated PNG at `path`, `fps` frames a
/// second, looping forever, atomically. Every frame is converted to 8-bit RGBA and all must
/// have the size of the first (the error names the first that does not). One frame gives a
/// valid one-frame APNG; an empty list is an error. The first frame is also the default
/// image that viewers without APNG support show. Frames are read one at a time, so only the
/// compressed animation is held in memory.
pub fn write_apng(path: &Path, frames: &[PathBuf], fps: f64) -> anyhow::Result<()> {
    ensure!(
        !frames.is_empty(),
        "no frames to write into {}",
        path.display()
    );
    let (num, den) =
        frame_delay(fps).with_context(|| format!("cannot write {}", path.display()))?;
    let n = u32::try_from(frames.len()).context("too many frames")?;
    let first = read_png(&frames[0])?;
    let (w, h) = (first.width, first.height);
    let mut out = Vec::new();
    {
        let ctx = || format!("cannot encode APNG {}", path.display());
        let mut enc = rgba_encoder(&mut out, w, h);
        enc.set_animated(n, 0).with_context(ctx)?;
        enc.set_frame_delay(num, den).with_context(ctx)?;
        let mut writer = enc.write_header().with_context(ctx)?;
        writer.write_image_data(&first.data).with_context(ctx)?;
        drop(first);
        for f in &frames[1..] {
            let img = read_png(f)?;
            ensure!(
                (img.width, img.height) == (w, h),
                "frame {} is {}x{}, but the first frame {} is {w}x{h}",
                f.display(),
                img.width,
                img.height,
                frames[0].display()
            );
            writer.write_image_data(&img.data).with_context(ctx)?;
        }
        writer.finish().with_context(ctx)?;
    }
    write_atomic(path, &out)
}

/// Summary of a per-pixel comparison. The difference of a pixel is its largest absolute
/// channel difference (R, G, B or A), 0..=255.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDiff {
    /// Largest pixel difference.
    pub max: u8,
    /// Mean pixel difference over all pixels.
    pub mean: f64,
    /// Pixels whose difference exceeds the threshold.
    pub over: usize,
    /// Pixels compared.
    pub pixels: usize,
}

/// Grey level of the golden pixel dimmed to 25 % for the diff image (Rec. 709 luma of the
/// sRGB-encoded values, then x 0.25).
fn dimmed(c: [u8; 4]) -> [u8; 4] {
    let l = 0.2126 * c[0] as f32 + 0.7152 * c[1] as f32 + 0.0722 * c[2] as f32;
    let g = (l * 0.25).round() as u8;
    [g, g, g, 255]
}

/// Red for a pixel that differs by `d` (> threshold): brighter the larger the difference, and
/// never darker than 96 so that small differences still show against the dimmed golden.
fn red(d: u8) -> [u8; 4] {
    [96 + (d as u16 * 159 / 255) as u8, 0, 0, 255]
}

fn pixel_difference(a: [u8; 4], b: [u8; 4]) -> u8 {
    (0..4).map(|k| a[k].abs_diff(b[k])).max().unwrap_or(0)
}

/// Compare `actual` with `golden` pixel by pixel. A pixel counts in `over` when its largest
/// channel difference exceeds `threshold`. The returned image (the golden's size) shows the
/// golden as grey dimmed to 25 % with the pixels over the threshold in red, brighter for larger
/// differences. Errors when the sizes differ.
pub fn diff(actual: &Rgba, golden: &Rgba, threshold: u8) -> anyhow::Result<(ImageDiff, Rgba)> {
    ensure!(
        (actual.width, actual.height) == (golden.width, golden.height),
        "image sizes differ: {}x{} against golden {}x{}",
        actual.width,
        actual.height,
        golden.width,
        golden.height
    );
    Ok(diff_any_size(actual, golden, threshold))
}

/// Like [`diff`], but images of different sizes are compared on the golden's canvas: golden
/// pixels the actual image does not cover count as differing by 255.
fn diff_any_size(actual: &Rgba, golden: &Rgba, threshold: u8) -> (ImageDiff, Rgba) {
    let mut img = Rgba::new(golden.width, golden.height, [0, 0, 0, 255]);
    let (mut max, mut sum, mut over) = (0u8, 0u64, 0usize);
    for y in 0..golden.height {
        for x in 0..golden.width {
            let g = golden.get(x, y);
            let d = if x < actual.width && y < actual.height {
                pixel_difference(actual.get(x, y), g)
            } else {
                255
            };
            max = max.max(d);
            sum += d as u64;
            if d > threshold {
                over += 1;
                img.put(x, y, red(d));
            } else {
                img.put(x, y, dimmed(g));
            }
        }
    }
    let pixels = golden.pixels();
    let mean = if pixels == 0 {
        0.0
    } else {
        sum as f64 / pixels as f64
    };
    (
        ImageDiff {
            max,
            mean,
            over,
            pixels,
        },
        img,
    )
}

/// Whether the environment asks for golden images to be rewritten: `UPDATE_GOLDEN=1`.
pub fn update_requested() -> bool {
    std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v == "1")
}

/// Where failed golden comparisons leave their images: `target/golden-failures/` under the
/// `CARGO_MANIFEST_DIR` environment variable read at run time (cargo sets it for tests), or
/// under the current folder when it is unset.
pub fn golden_failure_dir() -> PathBuf {
    let root = std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."));
    root.join("target").join("golden-failures")
}

/// [`check_golden_with`] with the update flag taken from [`update_requested`].
pub fn check_golden(
    actual: &Rgba,
    golden: &Path,
    threshold: u8,
    max_fraction: f64,
) -> anyhow::Result<ImageDiff> {
    check_golden_with(actual, golden, threshold, max_fraction, update_requested())
}

/// Compare `actual` with the golden PNG at `golden`.
///
/// - `update`: write `actual` as the new golden (creating its folder) and return a zero diff.
/// - golden missing: error telling to rerun with `UPDATE_GOLDEN=1`.
/// - otherwise pass when at most `max_fraction * pixels` pixels differ by more than `threshold`
///   in some channel. On failure (or when the sizes differ) `<stem>.actual.png` and
///   `<stem>.diff.png` are written to [`golden_failure_dir`] and the error names both files,
///   the numbers and the tolerance.
pub fn check_golden_with(
    actual: &Rgba,
    golden: &Path,
    threshold: u8,
    max_fraction: f64,
    update: bool,
) -> anyhow::Result<ImageDiff> {
    if update {
        if let Some(dir) = golden.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
        }
        write_png(golden, actual)?;
        return Ok(ImageDiff {
            max: 0,
            mean: 0.0,
            over: 0,
            pixels: actual.pixels(),
        });
    }
    if !golden.exists() {
        bail!(
            "golden image {} is missing; run with UPDATE_GOLDEN=1 to create it",
            golden.display()
        );
    }
    let expected = read_png(golden)?;
    let same_size = (actual.width, actual.height) == (expected.width, expected.height);
    let (d, diff_img) = diff_any_size(actual, &expected, threshold);
    let allowed = max_fraction * d.pixels as f64;
    if same_size && d.over as f64 <= allowed {
        return Ok(d);
    }
    let dir = golden_failure_dir();
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let stem = golden
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "golden".into());
    let actual_path = dir.join(format!("{stem}.actual.png"));
    let diff_path = dir.join(format!("{stem}.diff.png"));
    write_png(&actual_path, actual)?;
    write_png(&diff_path, &diff_img)?;
    if !same_size {
        bail!(
            "{}: image is {}x{} but the golden is {}x{}; wrote {} and {}",
            golden.display(),
            actual.width,
            actual.height,
            expected.width,
            expected.height,
            actual_path.display(),
            diff_path.display()
        );
    }
    bail!(
        "{}: {} of {} pixels ({:.3} %) differ by more than {threshold} (largest {}, mean {:.3}); \
         tolerance is {:.3} % ({} pixels); wrote {} and {}",
        golden.display(),
        d.over,
        d.pixels,
        100.0 * d.over as f64 / d.pixels.max(1) as f64,
        d.max,
        d.mean,
        100.0 * max_fraction,
        allowed.floor() as usize,
        actual_path.display(),
        diff_path.display()
    )
}
