//! The heap's body in a binarised picture, the same rules for a photograph and a two-valued
//! picture: the body is the largest 8-connected one (or the one under `--heap-point`);
//! refused when it is cut by the top or a side edge of the frame (its top or a flank is
//! missing), when a second body is a quarter its size (which is the heap?) or when it is a
//! speck. A photograph's holes are filled (grain texture, glare) and what else it holds is
//! dropped (noise, a side object). A two-valued picture is measured as a run measured its
//! own silhouette, every covered pixel over the base (the gaps between a run's spheres
//! stay), but a hole of over [`HOLE_SHARE`] of the body is refused.

use imageproc::region_labelling::{connected_components, Connectivity};

use ::image::{GrayImage, Luma};

use super::BinaryImage;

/// A second body of at least this share of the heap's area makes the picture ambiguous.
pub const SECOND_BODY: f64 = 0.25;
/// A body narrower than this, or lower than [`MIN_BODY_ROWS`], is a speck: one pixel of its
/// outline would be over 6% of its half-width.
pub const MIN_BODY_PX: usize = 16;
/// See [`MIN_BODY_PX`].
pub const MIN_BODY_ROWS: usize = 4;
/// A two-valued picture's hole of over this share of its body's area is refused (the gaps
/// between a run's touching spheres are each well under it).
pub const HOLE_SHARE: f64 = 0.02;

/// The frame's edges the body must stay off, pixels: 0 for a two-valued picture's sides and
/// top, a photograph's strips its ground is read from; `bottom` is `None` where the heap may
/// stand on the bottom edge (a two-valued picture, or a base row the user gave).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Border {
    pub top: usize,
    pub left: usize,
    pub right: usize,
    pub bottom: Option<usize>,
}

/// Why no body was picked, with the hint that may help.
fn refuse(why: String) -> String {
    format!(
        "{why} (a hard picture can be helped with --roi x0,y0,x1,y1 around the heap, \
         --heap-point x,y inside it, or --base-row)"
    )
}

/// Pick the heap's body from `fg`; `keep_rest` keeps the other covered pixels (two-valued
/// pictures), `point` (column, row) picks the body under it (then no second body makes the
/// picture ambiguous). `border` is the frame's edge the body must stay off.
pub fn pick(
    fg: &BinaryImage,
    point: Option<(usize, usize)>,
    keep_rest: bool,
    border: Border,
) -> Result<BinaryImage, String> {
    let w = fg.width;
    let labels = label(fg, true);
    let n = labels.iter().copied().max().unwrap_or(0) as usize;
    let mut areas = vec![0usize; n + 1];
    for &l in &labels {
        areas[l as usize] += 1;
    }
    areas[0] = 0;
    let heap = match point {
        Some((x, y)) => {
            let l = labels[y * w + x] as usize;
            if l == 0 {
                return Err(refuse(format!(
                    "--heap-point {x},{y} is not on the heap's body (no heap pixel there)"
                )));
            }
            l
        }
        None => (1..=n).max_by_key(|&l| areas[l]).ok_or_else(|| {
            refuse("no heap pixel: a blank picture, or no contrast between heap and ground".into())
        })?,
    };
    let second_area = (1..=n)
        .filter(|&l| l != heap)
        .map(|l| areas[l])
        .max()
        .unwrap_or(0);
    let h = fg.height;
    let (mut top, mut left, mut right, mut bottom) = (false, false, false, false);
    let (mut c0, mut c1, mut r0, mut r1) = (usize::MAX, 0, usize::MAX, 0);
    for (i, &l) in labels.iter().enumerate() {
        if l as usize == heap {
            let (r, c) = (i / w, i % w);
            top |= r <= border.top;
            left |= c <= border.left;
            right |= c + 1 + border.right >= w;
            bottom |= border.bottom.is_some_and(|b| r + 1 + b >= h);
            (c0, c1, r0, r1) = (c0.min(c), c1.max(c), r0.min(r), r1.max(r));
        }
    }
    if point.is_none() && second_area as f64 >= SECOND_BODY * areas[heap] as f64 {
        return Err(refuse(format!(
            "two large bodies ({} and {second_area} pixels): which is the heap? Crop the \
             picture to one",
            areas[heap]
        )));
    }
    let within = |b: usize| match b {
        0 => String::new(),
        b => format!(" (or comes within the {b} px of it its ground is read from)"),
    };
    if top {
        return Err(refuse(format!(
            "the heap touches the top edge of the picture{}: its top is cut off",
            within(border.top)
        )));
    }
    if left || right {
        let (side, b) = if left {
            ("left", border.left)
        } else {
            ("right", border.right)
        };
        return Err(refuse(format!(
            "the heap touches the {side} edge of the picture{}: a flank is cut off, or no \
             ground shows beside it",
            within(b)
        )));
    }
    if bottom {
        return Err(refuse(format!(
            "the heap reaches the bottom edge of the picture{}: its foot and the base line \
             under it are not in the picture (leave some ground below the heap, or give the \
             base's row)",
            within(border.bottom.unwrap_or(0))
        )));
    }
    if c1 + 1 - c0 < MIN_BODY_PX || r1 + 1 - r0 < MIN_BODY_ROWS {
        return Err(refuse(format!(
            "the largest body is a speck of {} x {} pixels (a heap needs at least {MIN_BODY_PX} \
             x {MIN_BODY_ROWS})",
            c1 + 1 - c0,
            r1 + 1 - r0
        )));
    }
    let mut mask = BinaryImage::new(w, fg.height);
    for (i, &l) in labels.iter().enumerate() {
        mask.pixels[i] = l as usize == heap || (keep_rest && fg.pixels[i]);
    }
    let holes = holes(&mask, &labels, heap as u32);
    if keep_rest {
        let largest = holes.sizes.iter().copied().max().unwrap_or(0);
        if largest as f64 > HOLE_SHARE * areas[heap] as f64 {
            return Err(refuse(format!(
                "the heap's body has a hole of {largest} pixels ({:.1}% of it, at most {}%): \
                 no heap's silhouette has one; fill it, or measure a photograph",
                100.0 * largest as f64 / areas[heap] as f64,
                100.0 * HOLE_SHARE
            )));
        }
    } else {
        holes.fill(&mut mask);
    }
    Ok(mask)
}

/// The 8-connected bodies of the pixels equal to `value` (labels from 1; 0 is the rest).
fn label(m: &BinaryImage, value: bool) -> Vec<u32> {
    let img = GrayImage::from_fn(m.width as u32, m.height as u32, |c, r| {
        Luma([u8::from(m.pixels[r as usize * m.width + c as usize] == value) * 255])
    });
    connected_components(&img, Connectivity::Eight, Luma([0u8])).into_raw()
}

/// The holes of a body: the 4-connected empty regions that reach no edge of the frame and
/// border only the body.
struct Holes {
    /// Each empty pixel's region (0: covered).
    empty: Vec<u32>,
    /// Whether a region is a hole, and each hole's size (pixels).
    hole: Vec<bool>,
    sizes: Vec<usize>,
}

impl Holes {
    /// Fill them.
    fn fill(&self, mask: &mut BinaryImage) {
        for (px, &e) in mask.pixels.iter_mut().zip(&self.empty) {
            if self.hole[e as usize] {
                *px = true;
            }
        }
    }
}

/// The holes of body `heap` (of `labels`) in `mask`.
fn holes(mask: &BinaryImage, labels: &[u32], heap: u32) -> Holes {
    let (w, h) = (mask.width, mask.height);
    let img = GrayImage::from_fn(w as u32, h as u32, |c, r| {
        Luma([u8::from(!mask.pixels[r as usize * w + c as usize]) * 255])
    });
    let empty = connected_components(&img, Connectivity::Four, Luma([0u8])).into_raw();
    let n = empty.iter().copied().max().unwrap_or(0) as usize;
    let mut hole = vec![true; n + 1];
    hole[0] = false;
    let mut size = vec![0usize; n + 1];
    for r in 0..h {
        for c in 0..w {
            let e = empty[r * w + c] as usize;
            if e == 0 {
                continue;
            }
            size[e] += 1;
            if r == 0 || c == 0 || r + 1 == h || c + 1 == w {
                hole[e] = false;
                continue;
            }
            for j in [
                r * w + c - 1,
                r * w + c + 1,
                (r - 1) * w + c,
                (r + 1) * w + c,
            ] {
                if empty[j] == 0 && labels[j] != heap {
                    hole[e] = false;
                }
            }
        }
    }
    let sizes = (0..=n).filter(|&e| hole[e]).map(|e| size[e]).collect();
    Holes { empty, hole, sizes }
}
