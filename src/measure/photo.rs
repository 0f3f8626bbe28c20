//! Pictures of heaps, photographs included: any common format (PNG, JPEG, TIFF, WebP, BMP;
//! 8 or 16 bits, grey or colour) read through the `image` crate, its size bounded from the
//! header before decoding; then binarised. A two-valued picture (a run's own silhouette) is
//! split at 127 as it always was, and so is any picture at a `--threshold` the user gives,
//! the heap's side found from the frame (the heap is what the top and side edges are not,
//! so a dark heap on a light ground needs no `--invert`); any other picture (a photograph)
//! is segmented as a region against its modelled ground (`segment`). What is no heap is
//! refused with the reason.

use std::path::Path;

use ::image::{DynamicImage, ImageReader, Limits};

use super::body::Border;
use super::{BinaryImage, MeasureError};
use crate::image::png_io::check_size;

/// Memory the decoder may allocate, bytes (1 GiB: a 16-bit RGBA photograph at the pixel
/// bound).
const DECODE_LIMIT_BYTES: u64 = 1 << 30;
/// The threshold of a two-valued picture (the run's own silhouettes are 0 and 255).
pub const BINARY_THRESHOLD: u8 = 127;
/// A heap covers at most this share of the frame (a blank or inverted picture covers it all).
pub const MAX_COVER: f64 = 0.9;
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
    /// The threshold of a global split (`None`: the photograph was segmented).
    pub threshold: Option<u8>,
    /// The heap is darker than its ground.
    pub dark_heap: bool,
    /// A photograph, not a two-valued picture.
    pub photo: bool,
    /// A segmented photograph's heap contrast over its ground's noise, sds.
    pub contrast_sds: Option<f64>,
    /// The least step, levels, a segmented photograph's edge shows where it was seen
    /// (`segment::Segmented::edge_step`): a foot whose bottom shows less (cut at a table of
    /// its tone) keeps its rows.
    pub edge_step: Option<f64>,
    /// A segmented photograph's table band's first row, if any.
    pub table_row: Option<usize>,
    /// The frame's border the heap must stay off: the strips a segmented photograph's
    /// ground is read from, else 0 and no bottom rule.
    pub border: Border,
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

/// Binarise: a two-valued picture, or any at a given `threshold`, split at it (127 for a
/// two-valued one) with the heap's side `dark_heap` or found from the frame's edges; a
/// photograph segmented against its ground (`segment::segment`, `point` inside the heap).
/// Refused: a split whose heap would cover most of the frame, a photograph in which
/// nothing stands out.
pub fn binarise(
    g: &Grey,
    threshold: Option<u8>,
    dark_heap: Option<bool>,
    point: Option<(usize, usize)>,
) -> Result<(BinaryImage, Binarised), String> {
    let photo = !two_valued(g);
    if photo && threshold.is_none() {
        let s = super::segment::segment(g, point, dark_heap)?;
        let how = Binarised {
            threshold: None,
            dark_heap: s.dark_heap,
            photo,
            contrast_sds: Some(s.contrast / s.noise),
            edge_step: Some(s.edge_step),
            table_row: s.table_row,
            border: s.border,
        };
        return Ok((s.mask, how));
    }
    let t = threshold.unwrap_or(BINARY_THRESHOLD);
    let dark = dark_heap.unwrap_or_else(|| ground_is_bright(g, t));
    let mut img = BinaryImage::new(g.width, g.height);
    for (px, &v) in img.pixels.iter_mut().zip(&g.luma) {
        *px = if dark { v <= t as f32 } else { v > t as f32 };
    }
    let cover = img.count() as f64 / img.pixels.len().max(1) as f64;
    if cover > MAX_COVER {
        return Err(format!(
            "the heap would cover {:.0}% of the frame (threshold {t}, {} heap): a blank \
             picture, or the ground taken for the heap; at most {:.0}%",
            100.0 * cover,
            if dark { "dark" } else { "bright" },
            100.0 * MAX_COVER
        ));
    }
    let how = Binarised {
        threshold: Some(t),
        dark_heap: dark,
        photo,
        contrast_sds: None,
        edge_step: None,
        table_row: None,
        border: Border {
            top: 0,
            left: 0,
            right: 0,
            bottom: None,
        },
    };
    Ok((img, how))
}
