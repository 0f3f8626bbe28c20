//! A photograph's heap as a region, not one global threshold (issue 24).
//!
//! 1. The picture is smoothed lightly (Gaussian, [`SMOOTH_SIGMA`]) against sensor noise and
//!    JPEG blocks.
//! 2. The background is modelled from the frame's border, where no heap is (`ground`): each
//!    row's level from its left and right strips, plus the top band's bulge across the
//!    columns (vignetting). A table band (the rows from a step in that model down to the bottom) is background
//!    like the wall: a table is ground, never the heap.
//! 3. What stands out from the background by more than [`K_NOISE`] times the border's noise
//!    is a candidate; the heap is the candidate body above the table of the largest summed
//!    contrast (or the one under `--heap-point`). Against the table the heap has its own
//!    polarity and contrast (its contrast on the wall plus the wall's step down to the
//!    table); under [`TABLE_SEEN`] times the candidate threshold its foot is not seen there,
//!    and the table's edge is its base line.
//! 4. The heap's level is read off its body; where the body holds two tones (a shadow beside
//!    a dark heap), the one farther from the ground is the heap. Its contrast is then a
//!    plane across the body (`shading`: a heap lit from one side). The coarse region is what
//!    lies between [`COARSE_SHARE`] and [`FAR_SHARE`] of the heap's contrast (beyond that: a
//!    shadow deeper than the heap), closed against grain texture ([`CLOSE_RADIUS_PX`]).
//! 5. Its outline is then placed where each pixel is nearer the local heap level than the
//!    local ground level (from the sure parts of a window around it; the ground's as its
//!    residual over the model, in the pixel's own zone of wall or table), so blur, a shadow
//!    or a table beside the heap move the edge to its true place.
//!
//! The body rules (one heap, not cut by the frame) are `body::pick`'s.

use imageproc::contrast::otsu_level;
use imageproc::distance_transform::Norm;
use imageproc::filter::gaussian_blur_f32;
use imageproc::integral_image::{integral_image, sum_image_pixels};
use imageproc::morphology::{close_mut, dilate, erode};
use imageproc::region_labelling::{connected_components, Connectivity};

use ::image::{GrayImage, ImageBuffer, Luma};

use super::body::Border;
use super::ground::{background, border_noise, median, strip, table_step, STEP_ROWS};
use super::photo::Grey;
use super::shading;
use super::BinaryImage;

/// Gaussian smoothing before anything is decided, pixels (sd).
pub const SMOOTH_SIGMA: f32 = 1.0;
/// How near the top edge a photograph's heap may come, pixels.
pub const TOP_BORDER_PX: usize = 2;
/// The lighter smoothing on which the outline is placed, pixels (sd): enough against single
/// noisy pixels, little enough that a foot's acute corner keeps its width (at 1 px it lost
/// 1.3% of a 32 deg foot).
pub const EDGE_SIGMA: f32 = 0.5;
/// A candidate stands out from the background by this many noise sds...
pub const K_NOISE: f64 = 4.0;
/// ... and by at least this many levels (0-255).
pub const MIN_CONTRAST: f64 = 8.0;
/// The heap's foot is seen against a table where their contrast is this many times what
/// makes a candidate: at less its edge is lost in the noise, and the table's edge is the
/// base line.
pub const TABLE_SEEN: f32 = 2.0;
/// The coarse region is what lies beyond this share of the heap's contrast: past a shadow
/// beside it (the ground darkened by up to half the way to a dark heap), its outline within
/// the refinement's band even at a blur of 3 px.
const COARSE_SHARE: f64 = 0.75;
/// A pixel beyond the heap's tone by this share of its contrast (on the far side from the
/// ground) is not heap: a shadow deeper than the heap beside it. The heap's own shading and
/// noise stay within a quarter of its contrast of its level.
const FAR_SHARE: f32 = 1.5;
/// Closing radius against grain texture and notches, pixels.
pub const CLOSE_RADIUS_PX: u8 = 4;
/// How far either side of the coarse outline the edge is placed again, pixels.
const BAND_PX: u8 = 10;
/// Half the window whose sure heap and sure ground give the local levels, pixels.
const WINDOW_PX: u32 = 24;

/// Two tones in the heap's body (Otsu's effectiveness, between-class over total variance)
/// above this are a heap and something beside it (a unimodal body with blurred edges stays
/// under 0.7).
const TWO_TONES: f64 = 0.8;

/// What the segmentation found.
pub struct Segmented {
    /// The candidate foreground of the heap's polarity (the body rules pick from it).
    pub mask: BinaryImage,
    /// The heap is darker than the wall.
    pub dark_heap: bool,
    /// The heap's contrast against the ground, levels, and the border's noise sd, levels.
    pub contrast: f64,
    pub noise: f64,
    /// The least step, levels, at which the heap's edge is seen ([`TABLE_SEEN`] times the
    /// candidate threshold).
    pub edge_step: f64,
    /// The first row of a table band below the wall, if one was found.
    pub table_row: Option<usize>,
    /// The frame's border the heap must stay off: the side strips the rows' ground is read
    /// from (a heap in them has no ground beside it, and its flank may be cut),
    /// [`TOP_BORDER_PX`] at the top (the top band's bulge is fitted robustly, so a top that
    /// nears the edge still stands out) and as much at the bottom (a foot there may be cut).
    pub border: Border,
}

/// Segment a photograph: the heap's candidate pixels, its polarity and contrast. `point` is
/// a pixel inside the heap (`--heap-point`), `dark` a polarity the user gave (`--invert`).
pub fn segment(
    g: &Grey,
    point: Option<(usize, usize)>,
    dark: Option<bool>,
) -> Result<Segmented, String> {
    let (w, h) = (g.width, g.height);
    let s = smooth(g, SMOOTH_SIGMA);
    let bg = background(&s, w, h);
    let d: Vec<f32> = (0..w * h).map(|i| s[i] - bg.at(i / w, i % w)).collect();
    let noise = border_noise(&d, w, h).max(1.0);
    let rows: Vec<f32> = (0..h).map(|r| 0.5 * (bg.left[r] + bg.right[r])).collect();
    let table_row = table_step(&rows, noise);
    let wall_rows = table_row.unwrap_or(h);
    let thr = (K_NOISE * noise as f64).max(MIN_CONTRAST) as f32;
    // The heap against the wall: the largest body standing out, of either polarity.
    let (sign, seed) = wall_body(&d, w, wall_rows, thr, point, dark)?;
    let level = heap_level(&d, &seed, sign, noise);
    // Against the table the heap has its own contrast (signed), or none that shows: its
    // contrast against the wall plus the wall's step down to the table at the table's
    // edge (both from the side strips, so vignetting there cancels).
    let steps = table_row.map(|t| step_levels(&rows, t));
    let table_contrast = steps.and_then(|(wall, table)| {
        let diff = sign * level as f32 + wall - table;
        (diff.abs() > TABLE_SEEN * thr).then_some(diff)
    });
    // The heap's contrast follows its lighting across the body, against the wall and
    // against a table it is seen on (where it keeps its sign and stands out).
    let plane = shading::fit(&seed, w, &|i| (sign * d[i]) as f64, level);
    let contrast_at = |i: usize| {
        if i / w < wall_rows {
            Some(sign * plane.at(i % w, i / w) as f32)
        } else {
            // (The plane as at the table's edge: a foot a few rows into the table.)
            let lit = sign * plane.at(i % w, wall_rows - 1) as f32;
            let (wall, table) = steps?;
            table_contrast.map(|diff| {
                let local = lit + wall - table;
                if local.signum() == diff.signum() && local.abs() > TABLE_SEEN * thr {
                    local
                } else {
                    diff
                }
            })
        }
    };
    // Beyond the heap's own tone by half its contrast again: something else beside it (a
    // shadow deeper than the heap).
    let far: Vec<bool> = (0..w * h)
        .map(|i| contrast_at(i).is_some_and(|c| c.signum() * d[i] > FAR_SHARE * c.abs()))
        .collect();
    let mut coarse = BinaryImage::new(w, h);
    for (i, px) in coarse.pixels.iter_mut().enumerate() {
        *px = !far[i]
            && contrast_at(i).is_some_and(|c| c.signum() * d[i] > COARSE_SHARE as f32 * c.abs());
    }
    let coarse = closed(&coarse);
    let fine = smooth(g, EDGE_SIGMA);
    let zones = Zones {
        wall_rows,
        contrast: [
            sign * level as f32,
            table_contrast.unwrap_or(sign * level as f32),
        ],
        edge: edge_rows(&rows, table_row, noise),
    };
    let mut mask = closed(&refine(&s, &fine, &d, &zones, &coarse, &far));
    if table_contrast.is_none() {
        // A heap of the table's own tone: what lies below the table's edge is not seen as
        // heap, and the edge is its base line.
        mask.pixels[wall_rows * w..].fill(false);
    }
    Ok(Segmented {
        mask,
        table_row,
        dark_heap: sign < 0.0,
        contrast: level,
        noise: noise as f64,
        edge_step: (TABLE_SEEN * thr) as f64,
        border: Border {
            top: TOP_BORDER_PX,
            left: strip(w),
            right: strip(w),
            bottom: Some(TOP_BORDER_PX),
        },
    })
}

/// The picture smoothed by a Gaussian of `sigma` pixels.
fn smooth(g: &Grey, sigma: f32) -> Vec<f32> {
    let img: ImageBuffer<Luma<f32>, Vec<f32>> =
        ImageBuffer::from_raw(g.width as u32, g.height as u32, g.luma.clone())
            .expect("a grey picture's buffer is its size");
    gaussian_blur_f32(&img, sigma).into_raw()
}

/// The heap's body against the wall: the 8-connected body of either polarity that stands
/// out by `thr` in the rows above `rows` with the largest summed contrast (or the one under
/// `point`), as its sign and its pixels.
fn wall_body(
    d: &[f32],
    w: usize,
    rows: usize,
    thr: f32,
    point: Option<(usize, usize)>,
    dark: Option<bool>,
) -> Result<(f32, Vec<usize>), String> {
    let mut best: Option<(f32, f64, Vec<usize>)> = None;
    let signs: &[f32] = match dark {
        Some(true) => &[-1.0],
        Some(false) => &[1.0],
        None => &[1.0, -1.0],
    };
    for &sign in signs {
        let img = GrayImage::from_fn(w as u32, rows as u32, |c, r| {
            Luma([u8::from(sign * d[r as usize * w + c as usize] > thr) * 255])
        });
        let labels = connected_components(&img, Connectivity::Eight, Luma([0u8]));
        let n = labels.iter().copied().max().unwrap_or(0) as usize;
        let mut bodies: Vec<Vec<usize>> = vec![Vec::new(); n + 1];
        for (i, &l) in labels.iter().enumerate() {
            if l > 0 {
                bodies[l as usize].push(i);
            }
        }
        // A body's weight: its summed contrast (a faint texture spread wide weighs less
        // than the heap).
        let weight = |b: &[usize]| b.iter().map(|&i| (sign * d[i]) as f64).sum::<f64>();
        let pick = match point {
            Some((x, y)) if y < rows => {
                let l = labels.as_raw()[y * w + x] as usize;
                (l > 0).then(|| std::mem::take(&mut bodies[l]))
            }
            Some(_) => None,
            None => bodies
                .into_iter()
                .map(|b| (weight(&b), b))
                .max_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, b)| b),
        };
        if let Some(b) = pick.filter(|b| !b.is_empty()) {
            let wb = weight(&b);
            if best.as_ref().is_none_or(|(_, wo, _)| wb > *wo) {
                best = Some((sign, wb, b));
            }
        }
    }
    best.map(|(sign, _, b)| (sign, b))
        .ok_or_else(|| match point {
            Some((x, y)) => format!(
                "nothing at --heap-point {x},{y} stands out from the ground (by {thr:.0} levels)"
            ),
            None => format!(
                "nothing stands out from the ground by {thr:.0} levels (4 noise sds): a blank \
             picture, or too little contrast between the heap and its ground"
            ),
        })
}

/// The heap's contrast against the ground, levels: the median of its body's residuals, or,
/// where the body holds two tones (Otsu's effectiveness over [`TWO_TONES`], the tones apart
/// by over [`K_NOISE`] noise sds), the median of the tone farther from the ground.
fn heap_level(d: &[f32], body: &[usize], sign: f32, noise: f32) -> f64 {
    // The body's contrasts on the 0-255 scale (a contrast is at most 255), for Otsu.
    let v: Vec<u8> = body
        .iter()
        .map(|&i| (sign * d[i]).round().clamp(0.0, 255.0) as u8)
        .collect();
    let img = GrayImage::from_raw(v.len() as u32, 1, v.clone()).expect("one row of the body");
    let cut = otsu_level(&img);
    let (lo, hi): (Vec<f32>, Vec<f32>) = {
        let (l, h): (Vec<u8>, Vec<u8>) = v.iter().partition(|&&x| x <= cut);
        (
            l.into_iter().map(f32::from).collect(),
            h.into_iter().map(f32::from).collect(),
        )
    };
    let whole = median(v.iter().map(|&x| x as f32).collect()) as f64;
    if lo.is_empty() || hi.is_empty() {
        return whole;
    }
    let n = v.len() as f64;
    let mean_of = |x: &[f32]| x.iter().map(|&a| a as f64).sum::<f64>() / x.len() as f64;
    let (m0, m1, m) = (
        mean_of(&lo),
        mean_of(&hi),
        v.iter().map(|&a| a as f64).sum::<f64>() / n,
    );
    let total = v.iter().map(|&a| (a as f64 - m).powi(2)).sum::<f64>() / n;
    let (w0, w1) = (lo.len() as f64 / n, hi.len() as f64 / n);
    let effectiveness = w0 * w1 * (m1 - m0).powi(2) / total.max(f64::MIN_POSITIVE);
    let (med_lo, med_hi) = (median(lo) as f64, median(hi) as f64);
    if effectiveness < TWO_TONES || med_hi - med_lo < K_NOISE * noise as f64 {
        return whole;
    }
    med_hi
}

fn to_gray(m: &BinaryImage) -> GrayImage {
    GrayImage::from_fn(m.width as u32, m.height as u32, |c, r| {
        Luma([u8::from(m.pixels[r as usize * m.width + c as usize]) * 255])
    })
}

fn from_gray(g: &GrayImage) -> BinaryImage {
    BinaryImage {
        width: g.width() as usize,
        height: g.height() as usize,
        pixels: g.as_raw().iter().map(|&v| v > 0).collect(),
    }
}

/// Closed by a disc of [`CLOSE_RADIUS_PX`].
fn closed(m: &BinaryImage) -> BinaryImage {
    let mut g = to_gray(m);
    close_mut(&mut g, Norm::L2, CLOSE_RADIUS_PX);
    from_gray(&g)
}

/// The wall's rows above a table's (all rows without one), the heap's signed contrast
/// against each, and the rows of the table's edge, blurred (where the ground's level runs
/// between the wall's and the table's, and may pass through the heap's).
struct Zones {
    wall_rows: usize,
    contrast: [f32; 2],
    edge: Vec<bool>,
}

/// How far either side of a table's edge at row `t` (of `h`) its levels are read, clear of
/// its blur, rows.
fn step_rows(h: usize, t: usize) -> usize {
    STEP_ROWS.min(t / 2).min((h - t) / 2).max(1)
}

/// The wall's and the table's levels either side of a table's edge at row `t`: medians of
/// the side strips' row levels `rows`, [`step_rows`] to twice that from the edge.
fn step_levels(rows: &[f32], t: usize) -> (f32, f32) {
    let k = step_rows(rows.len(), t);
    (
        median(rows[t - 2 * k..t - k].to_vec()),
        median(rows[t + k..t + 2 * k].to_vec()),
    )
}

/// The rows about a table's edge whose ground level (the side strips') lies over
/// [`K_NOISE`] noise sds off both the wall's level above and the table's below.
fn edge_rows(rows: &[f32], table_row: Option<usize>, noise: f32) -> Vec<bool> {
    let h = rows.len();
    let mut edge = vec![false; h];
    let Some(t) = table_row else { return edge };
    let k = step_rows(h, t);
    let (wall, table) = step_levels(rows, t);
    let off = K_NOISE as f32 * noise;
    for (r, e) in edge.iter_mut().enumerate().take(t + 2 * k).skip(t - 2 * k) {
        *e = (rows[r] - wall).abs() > off && (rows[r] - table).abs() > off;
    }
    edge
}

impl Zones {
    /// 0 for a row of the wall, 1 for one of the table.
    fn zone(&self, r: usize) -> usize {
        usize::from(r >= self.wall_rows)
    }
}

/// The outline placed again: each pixel within [`BAND_PX`] of the coarse outline is heap
/// where it lies nearer the local heap level than the local ground level, both the means of
/// the sure heap (the coarse region eroded by the band) and the sure ground (its complement
/// dilated by it, less what lies [`FAR_SHARE`] beyond the heap) in a window of
/// [`WINDOW_PX`] around it kept to the pixel's zone (a table of the heap's own tone is no
/// ground for the wall's rows); and not beyond the heap's level by over `FAR_SHARE - 1` of
/// the local contrast. Where a window holds no sure heap (a thin part, a plate's end) or no
/// sure ground, the modelled ground and the zone's contrast over it stand in.
fn refine(
    s: &[f32],
    raw: &[f32],
    d: &[f32],
    zones: &Zones,
    coarse: &BinaryImage,
    far: &[bool],
) -> BinaryImage {
    let (w, h) = (coarse.width, coarse.height);
    let g = to_gray(coarse);
    let sure_heap = erode(&g, Norm::L2, BAND_PX);
    let sure_ground = dilate(&g, Norm::L2, BAND_PX);
    // Sums over a window from integral images of what is kept: the heap's luma (one tone
    // across the window), the ground's residual over its model (as positive and negative
    // parts, 0-255 each), so that the ground's own steps and shading (a table's edge, its
    // blur, vignetting) stay in the model.
    let part = |keep: &dyn Fn(usize) -> bool, value: &dyn Fn(usize) -> [f32; 2]| {
        let image = |k: usize| {
            integral_image::<_, u64>(&GrayImage::from_fn(w as u32, h as u32, |c, r| {
                let i = r as usize * w + c as usize;
                let v = if k < 2 { value(i)[k] } else { 1.0 };
                Luma([if keep(i) {
                    v.round().clamp(0.0, 255.0) as u8
                } else {
                    0
                }])
            }))
        };
        [image(0), image(1), image(2)]
    };
    let heap = part(&|i| sure_heap.as_raw()[i] > 0, &|i| [s[i], 0.0]);
    let ground = part(&|i| sure_ground.as_raw()[i] == 0 && !far[i], &|i| {
        [d[i], -d[i]]
    });
    let mut out = coarse.clone();
    for r in 0..h {
        for c in 0..w {
            let i = r * w + c;
            let band = sure_ground.as_raw()[i] > 0 && sure_heap.as_raw()[i] == 0;
            if !band {
                continue;
            }
            let (x0, y0) = (
                (c as u32).saturating_sub(WINDOW_PX),
                (r as u32).saturating_sub(WINDOW_PX),
            );
            let (x1, y1) = (
                (c as u32 + WINDOW_PX).min(w as u32 - 1),
                (r as u32 + WINDOW_PX).min(h as u32 - 1),
            );
            let mean = |[pos, neg, n]: &[ImageBuffer<Luma<u64>, Vec<u64>>; 3],
                        (y0, y1): (u32, u32)| {
                let sum = |im: &ImageBuffer<Luma<u64>, Vec<u64>>| {
                    sum_image_pixels(im, x0, y0, x1, y1)[0] as f32
                };
                let k = sum(n);
                (k > 0.0).then(|| (sum(pos) - sum(neg)) / k)
            };
            // The heap is one tone across the window; its ground is the pixel's own zone's,
            // the wall's rows or the table's.
            let zone = zones.zone(r);
            let ground_rows = match zone {
                0 => (y0, y1.min(zones.wall_rows as u32 - 1)),
                _ => (y0.max(zones.wall_rows as u32), y1),
            };
            let (v, model) = (raw[i], s[i] - d[i]);
            let mh = mean(&heap, (y0, y1)).unwrap_or(model + zones.contrast[zone]);
            let mg = model + mean(&ground, ground_rows).unwrap_or(0.0);
            let beyond = (v - mh) * (mh - mg) > (FAR_SHARE - 1.0) * (mh - mg).powi(2);
            out.pixels[i] = (v - mh).abs() < (v - mg).abs() && !beyond;
            if zones.edge[r] && zone == 0 && !out.pixels[i] {
                // Above a table's edge, in its blur, the ground's level runs through the
                // heap's: where the luma cannot tell them apart, the heap still stands out
                // from the model by over half its contrast (not below the edge, where a
                // shadow on the table would stand out as much).
                // (the residual on the model's own smoothing, so a sharp edge cancels).
                let c = zones.contrast[zone];
                let res = c.signum() * d[i];
                out.pixels[i] = res > 0.5 * c.abs() && res < FAR_SHARE * c.abs();
            }
        }
    }
    out
}
