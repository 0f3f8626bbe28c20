//! The ground a photograph's heap stands out from, modelled from the frame's border where
//! no heap is (issue 24): each row's level from its left and right strips (a median, then a
//! median along the rows, so a table band's edge stays a step), plus the top band's bulge
//! across the columns (vignetting); the border's noise; and a table band's first row (a
//! step in the rows' levels). `segment` finds the heap against it.

/// The border strips that model the background, as a share of the frame's side.
const STRIP_SHARE: f64 = 0.03;
/// Rows of the running median along the side strips' levels.
const ROW_MEDIAN: usize = 9;
/// A top-band column this many MADs off the first parabola is left out of the second.
const BULGE_OUTLIER: f32 = 3.0;
/// A table band: a step in the background's row levels of at least this many noise sds.
const TABLE_STEP_NOISE: f32 = 4.0;
/// ... or of this many times the scatter of the row levels' steps and this many levels.
const TABLE_STEP_SCATTER: f32 = 8.0;
const TABLE_STEP_MIN: f32 = 8.0;
/// Rows averaged either side of a row to find the table's step.
pub const STEP_ROWS: usize = 6;

/// The background model: each row's level at the left and right edges, and the columns'
/// bulge (row-independent).
pub struct Background {
    pub left: Vec<f32>,
    pub right: Vec<f32>,
    bulge: Vec<f32>,
    width: usize,
}

impl Background {
    pub fn at(&self, r: usize, c: usize) -> f32 {
        let t = (c as f32 + 0.5) / self.width as f32;
        self.left[r] * (1.0 - t) + self.right[r] * t + self.bulge[c]
    }
}

pub fn median(mut v: Vec<f32>) -> f32 {
    if v.is_empty() {
        return 0.0;
    }
    let k = v.len() / 2;
    *v.select_nth_unstable_by(k, f32::total_cmp).1
}

/// A running median of `n` (odd) values along `v`, the window shrunk at the ends.
pub fn running_median(v: &[f32], n: usize) -> Vec<f32> {
    let half = n / 2;
    (0..v.len())
        .map(|i| median(v[i.saturating_sub(half)..(i + half + 1).min(v.len())].to_vec()))
        .collect()
}

/// The strip width for a side of `n` pixels.
pub fn strip(n: usize) -> usize {
    ((STRIP_SHARE * n as f64).round() as usize).clamp(1, n.div_ceil(3))
}

pub fn background(s: &[f32], w: usize, h: usize) -> Background {
    let (e, et) = (strip(w), strip(h));
    let side = |cols: std::ops::Range<usize>| -> Vec<f32> {
        let raw: Vec<f32> = (0..h)
            .map(|r| median(cols.clone().map(|c| s[r * w + c]).collect()))
            .collect();
        running_median(&raw, ROW_MEDIAN)
    };
    let left = side(0..e);
    let right = side(w - e..w);
    let top: Vec<f32> = (0..w)
        .map(|c| median((0..et).map(|r| s[r * w + c]).collect()))
        .collect();
    let (tl, tr) = (
        left[..et].iter().sum::<f32>() / et as f32,
        right[..et].iter().sum::<f32>() / et as f32,
    );
    let dev: Vec<f64> = (0..w)
        .map(|c| {
            let t = (c as f32 + 0.5) / w as f32;
            (top[c] - (tl * (1.0 - t) + tr * t)) as f64
        })
        .collect();
    let q = bulge_fit(&dev);
    let bulge = (0..w)
        .map(|c| {
            let x = (c as f64 + 0.5) / w as f64 - 0.5;
            (q[0] + q[1] * x + q[2] * x * x) as f32
        })
        .collect();
    Background {
        left,
        right,
        bulge,
        width: w,
    }
}

/// The top band's bulge across the columns (vignetting, a light's fall-off) as a parabola
/// in `x = (c + 0.5) / w - 0.5`, fitted by least squares twice, the second time without the
/// columns that lie over [`BULGE_OUTLIER`] MADs off the first (a heap or an object reaching
/// the top edge is no bulge: it then stands out, and the body rules refuse it).
fn bulge_fit(dev: &[f64]) -> [f64; 3] {
    let w = dev.len();
    let x = |c: usize| (c as f64 + 0.5) / w as f64 - 0.5;
    let fit = |keep: &dyn Fn(usize) -> bool| -> [f64; 3] {
        let (mut a, mut b) = (
            nalgebra::Matrix3::<f64>::zeros(),
            nalgebra::Vector3::zeros(),
        );
        for c in (0..w).filter(|&c| keep(c)) {
            let v = nalgebra::Vector3::new(1.0, x(c), x(c) * x(c));
            a += v * v.transpose();
            b += v * dev[c];
        }
        a.lu().solve(&b).map_or([0.0; 3], |q| [q[0], q[1], q[2]])
    };
    let first = fit(&|_| true);
    let resid: Vec<f32> = (0..w)
        .map(|c| (dev[c] - first[0] - first[1] * x(c) - first[2] * x(c) * x(c)).abs() as f32)
        .collect();
    let mad = median(resid.clone()).max(0.5);
    fit(&|c| resid[c] <= BULGE_OUTLIER * mad)
}

/// The noise sd of the background's residual on the border strips (1.4826 MAD).
pub fn border_noise(d: &[f32], w: usize, h: usize) -> f32 {
    let (e, et) = (strip(w), strip(h));
    let mut v = Vec::new();
    for r in 0..h {
        for c in 0..w {
            if c < e || c + e >= w || r < et {
                v.push(d[r * w + c]);
            }
        }
    }
    let m = median(v.clone());
    1.4826 * median(v.into_iter().map(|x| (x - m).abs()).collect())
}

/// The first row of a table band: the largest step in the background's row levels, in the
/// lower three quarters of the frame, that exceeds [`TABLE_STEP_NOISE`] noise sds or
/// [`TABLE_STEP_SCATTER`] times the row levels' own scatter (and [`TABLE_STEP_MIN`]).
pub fn table_step(rows: &[f32], noise: f32) -> Option<usize> {
    let h = rows.len();
    let k = STEP_ROWS;
    if h < 4 * k {
        return None;
    }
    let mean = |a: usize, b: usize| rows[a..b].iter().sum::<f32>() / (b - a) as f32;
    let (mut best, mut at) = (0.0f32, None);
    for r in (h / 4).max(k)..=h - k {
        let step = (mean(r, r + k) - mean(r - k, r)).abs();
        if step > best {
            best = step;
            at = Some(r);
        }
    }
    let r = at?;
    // The rows' levels are medians over many pixels: a step is significant against their
    // own scatter (the median step over every row, most of which hold none), not only
    // against a pixel's noise (which a textured wall inflates).
    let steps: Vec<f32> = ((h / 4).max(k)..=h - k)
        .map(|r| (mean(r, r + k) - mean(r - k, r)).abs())
        .collect();
    let scatter = median(steps) / 0.6745;
    let need = (TABLE_STEP_NOISE * noise).min((TABLE_STEP_SCATTER * scatter).max(TABLE_STEP_MIN));
    if best < need {
        return None;
    }
    // The step's own row: where the levels cross the middle of the two sides.
    let mid = 0.5 * (mean(r, r + k) + mean(r - k, r));
    let above = rows[r - k] < mid;
    (r - k..r + k).find(|&i| (rows[i] < mid) != above)
}
