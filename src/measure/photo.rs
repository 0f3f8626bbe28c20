//! Pictures of heaps, photographs included: any common format (PNG, JPEG, TIFF, WebP, BMP;
//! 8 or 16 bits, grey or colour) read through the `image` crate, its size bounded from the
//! header before decoding; then binarised. A two-valued picture (a run's own silhouette) is
//! split at 127 as it always was; any other (a photograph) at Otsu's threshold, and then
//! cleaned: the heap is its largest connected body (4-connected), every other speck is
//! dropped and the holes inside the heap are filled. The heap's side is found from the
//! frame: the heap is what the top and side edges are not (a dark heap on a light ground
//! needs no `--invert`). What is no heap is refused with the reason.

use std::path::Path;

use ::image::{DynamicImage, ImageReader, Limits};

use super::{BinaryImage, MeasureError};
use crate::image::png_io::check_size;

/// Memory the decoder may allocate, bytes (1 GiB: a 16-bit RGBA photograph at the pixel
/// bound).
const DECODE_LIMIT_BYTES: u64 = 1 << 30;
/// The threshold of a two-valued picture (the run's own silhouettes are 0 and 255).
pub const BINARY_THRESHOLD: u8 = 127;
/// A heap covers at most this share of the frame (a blank or inverted picture covers it all).
pub const MAX_COVER: f64 = 0.9;
/// A second body of at least this share of the heap's area makes the picture ambiguous.
pub const SECOND_BODY: f64 = 0.25;
/// The frame's edge, as a share of its smaller side (at least one pixel), that tells the
/// ground's brightness.
const EDGE_SHARE: f64 = 0.02;

/// A picture as luminance on the 0-255 scale.
pub struct Grey {
    pub width: usize,
    pub height: usize,
    pub luma: Vec<f32>,
}

/// How a picture was binarised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Binarised {
    pub threshold: u8,
    /// The heap is darker than its ground.
    pub dark_heap: bool,
    /// A photograph (cleaned), not a two-valued picture.
    pub photo: bool,
}

/// Read any common image format as luminance: grey as it is, colour as the Rec. 601 luma
/// `(299 R + 587 G + 114 B) / 1000` of the stored values; 16-bit samples / 257; alpha
/// ignored. Refused before decoding past
/// [`MAX_DECODE_PIXELS`](crate::image::png_io::MAX_DECODE_PIXELS).
pub fn read_grey(path: &Path) -> Result<Grey, MeasureError> {
    let io = |cause: std::io::Error| MeasureError::Io {
        path: path.to_path_buf(),
        cause,
    };
    let bad = |what: String| MeasureError::UnsupportedPng {
        path: path.to_path_buf(),
        what,
    };
    let open = || -> Result<ImageReader<_>, MeasureError> {
        ImageReader::open(path)
            .map_err(io)?
            .with_guessed_format()
            .map_err(io)
    };
    let (w, h) = open()?
        .into_dimensions()
        .map_err(|e| bad(format!("cannot decode the image: {e}")))?;
    check_size(w, h).map_err(|e| bad(e.to_string()))?;
    let mut reader = open()?;
    let mut limits = Limits::default();
    limits.max_alloc = Some(DECODE_LIMIT_BYTES);
    reader.limits(limits);
    let img = reader
        .decode()
        .map_err(|e| bad(format!("cannot decode the image: {e}")))?;
    let luma: Vec<f32> = match &img {
        DynamicImage::ImageLuma8(b) => b.as_raw().iter().map(|&v| v as f32).collect(),
        DynamicImage::ImageLumaA8(b) => b.pixels().map(|p| p[0] as f32).collect(),
        DynamicImage::ImageLuma16(b) => b.as_raw().iter().map(|&v| v as f32 / 257.0).collect(),
        DynamicImage::ImageLumaA16(b) => b.pixels().map(|p| p[0] as f32 / 257.0).collect(),
        other => other
            .to_rgb16()
            .pixels()
            .map(|p| {
                let [r, g, b] = p.0.map(|v| v as f64 / 257.0);
                ((299.0 * r + 587.0 * g + 114.0 * b) / 1000.0) as f32
            })
            .collect(),
    };
    Ok(Grey {
        width: w as usize,
        height: h as usize,
        luma,
    })
}

/// Otsu's threshold: the level that best separates the histogram into two classes (the
/// largest between-class variance), on 256 bins; foreground is then above it (or at and
/// below it for a dark heap).
pub fn otsu(g: &Grey) -> u8 {
    let mut hist = [0f64; 256];
    for &v in &g.luma {
        hist[(v.clamp(0.0, 255.0)) as usize] += 1.0;
    }
    let total: f64 = hist.iter().sum();
    let sum: f64 = hist.iter().enumerate().map(|(i, n)| i as f64 * n).sum();
    let (mut w0, mut sum0, mut best, mut level) = (0.0, 0.0, -1.0, 0u8);
    for (t, &n) in hist.iter().enumerate() {
        w0 += n;
        sum0 += t as f64 * n;
        let w1 = total - w0;
        if w0 == 0.0 || w1 == 0.0 {
            continue;
        }
        let (m0, m1) = (sum0 / w0, (sum - sum0) / w1);
        let between = w0 * w1 * (m0 - m1).powi(2);
        if between > best {
            best = between;
            level = t as u8;
        }
    }
    level
}

/// Whether the picture holds at most two values (a rendered silhouette, a drawn mask).
fn two_valued(g: &Grey) -> bool {
    let first = g.luma.first().copied().unwrap_or(0.0);
    let other = g.luma.iter().copied().find(|&v| v != first);
    g.luma.iter().all(|&v| v == first || Some(v) == other)
}

/// The ground is brighter than `threshold`: the mean of the top, left and right edges (the
/// bottom may hold the heap's foot and the base).
fn ground_is_bright(g: &Grey, threshold: u8) -> bool {
    let e = ((EDGE_SHARE * g.width.min(g.height) as f64).ceil() as usize).max(1);
    let (mut sum, mut n) = (0.0f64, 0.0f64);
    for r in 0..g.height {
        for c in 0..g.width {
            if r < e || c < e || c + e >= g.width {
                sum += g.luma[r * g.width + c] as f64;
                n += 1.0;
            }
        }
    }
    n > 0.0 && sum / n > threshold as f64
}

/// Binarise: the threshold (`threshold`, else 127 for a two-valued picture, else Otsu's), the
/// heap's side (`dark_heap`, else from the frame's edges); a photograph is then cleaned to
/// its heap. Refused: a heap that covers most of the frame; for a photograph also one that
/// touches the top edge, or a second body a quarter of its size.
pub fn binarise(
    g: &Grey,
    threshold: Option<u8>,
    dark_heap: Option<bool>,
) -> Result<(BinaryImage, Binarised), String> {
    let photo = !two_valued(g);
    let t = threshold.unwrap_or(if photo { otsu(g) } else { BINARY_THRESHOLD });
    let dark = dark_heap.unwrap_or_else(|| ground_is_bright(g, t));
    let mut img = BinaryImage::new(g.width, g.height);
    for (px, &v) in img.pixels.iter_mut().zip(&g.luma) {
        *px = if dark { v <= t as f32 } else { v > t as f32 };
    }
    let how = Binarised {
        threshold: t,
        dark_heap: dark,
        photo,
    };
    let cover = img.pixels.iter().filter(|&&v| v).count() as f64 / img.pixels.len().max(1) as f64;
    if cover > MAX_COVER {
        return Err(format!(
            "the heap would cover {:.0}% of the frame (threshold {t}, {} heap): a blank \
             picture, or the ground taken for the heap; at most {:.0}%",
            100.0 * cover,
            if dark { "dark" } else { "bright" },
            100.0 * MAX_COVER
        ));
    }
    if photo {
        clean(&mut img)?;
    }
    Ok((img, how))
}

/// Keep the largest 4-connected body, fill its holes; refuse a body at the top edge and a
/// second large one.
fn clean(img: &mut BinaryImage) -> Result<(), String> {
    let (labels, areas) = components(img, true);
    let mut order: Vec<usize> = (0..areas.len()).collect();
    order.sort_by(|&a, &b| areas[b].cmp(&areas[a]));
    let Some(&heap) = order.first() else {
        return Ok(());
    };
    if let Some(&second) = order.get(1) {
        if areas[second] as f64 >= SECOND_BODY * areas[heap] as f64 {
            return Err(format!(
                "two large bodies ({} and {} pixels): which is the heap? Crop the picture to one",
                areas[heap], areas[second]
            ));
        }
    }
    let w = img.width;
    if (0..w).any(|c| labels[c] == Some(heap)) {
        return Err("the heap touches the top edge of the picture: its top is cut off".into());
    }
    for (px, l) in img.pixels.iter_mut().zip(&labels) {
        *px = *l == Some(heap);
    }
    // Holes: background bodies that do not reach the frame's edge.
    let (bg, _) = components(img, false);
    let mut open = vec![false; bg.len()];
    for r in 0..img.height {
        for c in 0..w {
            if r == 0 || c == 0 || r + 1 == img.height || c + 1 == w {
                if let Some(l) = bg[r * w + c] {
                    open[l] = true;
                }
            }
        }
    }
    for (px, l) in img.pixels.iter_mut().zip(&bg) {
        if let Some(l) = l {
            if !open[*l] {
                *px = true;
            }
        }
    }
    Ok(())
}

/// The 4-connected bodies of the pixels equal to `value`: each pixel's body, and their areas.
fn components(img: &BinaryImage, value: bool) -> (Vec<Option<usize>>, Vec<usize>) {
    let (w, h) = (img.width, img.height);
    let mut labels = vec![None; w * h];
    let mut areas = Vec::new();
    let mut stack = Vec::new();
    for start in 0..w * h {
        if img.pixels[start] != value || labels[start].is_some() {
            continue;
        }
        let id = areas.len();
        let mut area = 0;
        labels[start] = Some(id);
        stack.push(start);
        while let Some(i) = stack.pop() {
            area += 1;
            let (r, c) = (i / w, i % w);
            let near = [
                (r > 0).then(|| i - w),
                (r + 1 < h).then(|| i + w),
                (c > 0).then(|| i - 1),
                (c + 1 < w).then(|| i + 1),
            ];
            for j in near.into_iter().flatten() {
                if img.pixels[j] == value && labels[j].is_none() {
                    labels[j] = Some(id);
                    stack.push(j);
                }
            }
        }
        areas.push(area);
    }
    (labels, areas)
}
