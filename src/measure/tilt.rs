//! A camera that looks down on the base by a small angle t: the base disc is seen as an
//! ellipse, `R sin t` deep, and the heap's foot in the picture is its front arc. The base
//! line is then the ellipse's centre row (where the flanks meet the ellipse's ends), and
//! both angles read low. For a heap that is a solid of revolution seen from far (an
//! orthographic view), a flank of true slope s is seen as a straight line of slope
//! `S = sqrt(s^2 cos^2 t - sin^2 t)` (the envelope of its tilted circles) down to the point
//! where it meets the base ellipse, `x_t = sqrt(k^2 - 1) / k` of the base radius with
//! `k = s cos t / sin t`; the area over the base line is that line's plus the back arc of
//! the ellipse beyond `x_t`. Both are inverted here for the true angles.

use super::photo::Grey;
use super::{AzimuthMeasurement, BinaryImage};

/// A foot whose lower outline sinks less than this below its ends, pixels, is flat (no tilt).
pub const TILT_MIN_PX: f64 = 2.0;
/// ... or less than this many of its standard errors (a foot's edge that wanders by a row
/// is no tilt: untilted random pictures reach 3.8, tilted ones 6 and more).
pub const TILT_MIN_SE: f64 = 5.0;
/// The fitted ellipse's rms residual, pixels, above which the foot is no base ellipse.
pub const FIT_RMS_PX: f64 = 2.0;
/// The share of the base radius over which the lower outline is fitted.
const FIT_SHARE: f64 = 0.8;

/// The base ellipse fitted to a body's lower outline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipse {
    /// The ellipse's centre line: the bottom edge of row `centre_y - 1`, pixels from the top.
    pub centre_y: f64,
    /// How deep its front arc sinks below the centre line, pixels.
    pub depth_px: f64,
    /// Its half-width (the body's), pixels, and the rms residual of the fit.
    pub half_px: f64,
    pub rms_px: f64,
    /// The standard error of the depth, pixels, from the residuals counted as independent
    /// only once per their correlation length ([`correlation_length`]: blur, JPEG blocks and
    /// grains move neighbouring columns' edges together).
    pub depth_se_px: f64,
}

impl Ellipse {
    /// The camera's tilt over the base plane, degrees.
    pub fn tilt_deg(&self) -> f64 {
        (self.depth_px / self.half_px)
            .clamp(0.0, 1.0)
            .asin()
            .to_degrees()
    }
}

/// Fit `y(u) = centre_y + depth sqrt(1 - (u/R)^2)` (rows growing down) to the bottom edge
/// of each column of `body` (to a fraction of a row in a photograph `grey` whose edges show
/// a step of the given levels, [`sub_pixel_bottom`]) within [`FIT_SHARE`] of its half-width `R`
/// of its middle (`R` the base's, where known apart from the body: a shadow or a blur
/// widens a body by pixels a side).
/// `None` for a body too narrow to fit.
pub fn fit_foot(
    body: &BinaryImage,
    grey: Option<(&Grey, f64)>,
    base_half_px: Option<f64>,
) -> Option<Ellipse> {
    let (w, h) = (body.width, body.height);
    let mut low = vec![None; w];
    for r in 0..h {
        for (c, l) in low.iter_mut().enumerate() {
            if body.pixels[r * w + c] {
                *l = Some(r + 1);
            }
        }
    }
    let low: Vec<Option<f64>> = match grey {
        Some((g, step)) => (0..w)
            .map(|c| low[c].map(|y| sub_pixel_bottom(g, c, y, step as f32)))
            .collect(),
        None => low.iter().map(|l| l.map(|y| y as f64)).collect(),
    };
    let c0 = low.iter().position(Option::is_some)?;
    let c1 = low.iter().rposition(Option::is_some)?;
    let half = base_half_px.unwrap_or(0.5 * (c1 + 1 - c0) as f64);
    let mid = 0.5 * (c0 + c1 + 1) as f64;
    let pts: Vec<(f64, f64)> = (c0..=c1)
        .filter_map(|c| {
            let u = (c as f64 + 0.5 - mid) / half;
            (u.abs() <= FIT_SHARE).then(|| low[c].map(|y| ((1.0 - u * u).sqrt(), y)))?
        })
        .collect();
    if pts.len() < 5 {
        return None;
    }
    // Least squares y = a + b q.
    let n = pts.len() as f64;
    let (mq, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sqq: f64 = pts.iter().map(|p| (p.0 - mq).powi(2)).sum();
    let sqy: f64 = pts.iter().map(|p| (p.0 - mq) * (p.1 - my)).sum();
    let b = if sqq > 0.0 { sqy / sqq } else { 0.0 };
    let a = my - b * mq;
    let resid: Vec<f64> = pts.iter().map(|p| p.1 - a - b * p.0).collect();
    let rms = (resid.iter().map(|r| r * r).sum::<f64>() / n).sqrt();
    // Least squares' errors, with n / tau independent points.
    let tau = correlation_length(&resid);
    let var = rms * rms * tau * n / (n - 2.0).max(1.0);
    let depth_se = if sqq > 0.0 {
        (var / sqq).sqrt()
    } else {
        f64::INFINITY
    };
    Some(Ellipse {
        centre_y: a,
        depth_px: b,
        half_px: half,
        rms_px: rms,
        depth_se_px: depth_se,
    })
}

/// Rows either side of a column's last heap row over which its edge is found again: a blur
/// of 1.6 px spreads an edge over 4 (at 3 rows a tilted foot under blur read 1.2 deg high,
/// seed 1007 of tests/photo_random.rs; a level foot's line takes 6,
/// `base::LEVEL_EDGE_ROWS`).
const EDGE_ROWS: usize = 4;
/// Rows of sure heap above, and sure ground below, that give a column's two levels.
const LEVEL_ROWS: usize = 3;

/// The bottom edge of column `c`, whose last heap row ends at `y`, to a fraction of a row:
/// the rows about it summed as the share of the way each lies from the ground's level (the
/// [`LEVEL_ROWS`] below) to the heap's (the ones above), where they differ by `step` levels
/// or more (else the row: a foot cut at a table of its own tone). A mask's edge is whole rows, and a
/// foot a few rows deep (a camera 3 deg above a 100 px base sinks it 5 rows) loses half its
/// depth to that rounding and to the blur at its ends.
pub fn sub_pixel_bottom(g: &Grey, c: usize, y: usize, step: f32) -> f64 {
    sub_pixel_bottom_within(g, c, y, step, EDGE_ROWS)
}

/// As [`sub_pixel_bottom`], over `edge_rows` either side of the last heap row.
pub fn sub_pixel_bottom_within(g: &Grey, c: usize, y: usize, step: f32, edge_rows: usize) -> f64 {
    let (top, bottom) = (y.saturating_sub(edge_rows), y + edge_rows);
    if top < LEVEL_ROWS || bottom + LEVEL_ROWS > g.height {
        return y as f64;
    }
    let at = |r: usize| g.luma[r * g.width + c];
    let mean = |a: usize, b: usize| (a..b).map(at).sum::<f32>() / (b - a) as f32;
    let (heap, ground) = (
        mean(top - LEVEL_ROWS, top),
        mean(bottom, bottom + LEVEL_ROWS),
    );
    if (heap - ground).abs() < step.max(1.0) {
        return y as f64;
    }
    let share: f32 = (top..bottom)
        .map(|r| ((at(r) - ground) / (heap - ground)).clamp(0.0, 1.0))
        .sum();
    top as f64 + share as f64
}

/// The integrated correlation length of a series, in samples (1 for independent ones):
/// `1 + 2 sum rho_k` over the lags whose autocorrelation `rho_k` stays positive.
pub fn correlation_length(x: &[f64]) -> f64 {
    let n = x.len();
    let m = x.iter().sum::<f64>() / n.max(1) as f64;
    let c0: f64 = x.iter().map(|v| (v - m).powi(2)).sum();
    if c0 <= 0.0 {
        return 1.0;
    }
    let mut tau = 1.0;
    for k in 1..n / 2 {
        let ck: f64 = (0..n - k).map(|i| (x[i] - m) * (x[i + k] - m)).sum();
        let rho = ck / c0;
        if rho <= 0.0 {
            break;
        }
        tau += 2.0 * rho;
    }
    tau
}

/// The seen slope of a flank of true slope `s` at tilt `t` (radians); `None` where the flank
/// is lost in the base ellipse (`s cos t <= sin t`).
pub fn seen_slope(s: f64, t: f64) -> Option<f64> {
    let q = (s * t.cos()).powi(2) - t.sin().powi(2);
    (q > 0.0).then(|| q.sqrt())
}

/// The true slope of a flank seen with slope `seen` at tilt `t` (radians).
pub fn true_slope(seen: f64, t: f64) -> f64 {
    (seen * seen + t.sin().powi(2)).sqrt() / t.cos()
}

/// Where a flank of true slope `s` meets the base ellipse at tilt `t`, as a share of the
/// base radius (1 without tilt).
pub fn meets_ellipse(s: f64, t: f64) -> f64 {
    let k = s * t.cos() / t.sin();
    if !k.is_finite() || k <= 1.0 {
        return if t == 0.0 { 1.0 } else { 0.0 };
    }
    (k * k - 1.0).sqrt() / k
}

/// The seen area over the base line, in units of R^2 (the equal-area tangent), of a cone of
/// slope `s` at tilt `t` (radians).
pub fn seen_area(s: f64, t: f64) -> f64 {
    let Some(slope) = seen_slope(s, t) else {
        return 0.0;
    };
    let x = meets_ellipse(s, t);
    let arc = 0.5 * (std::f64::consts::FRAC_PI_2 - x.asin() - x * (1.0 - x * x).sqrt());
    2.0 * (s * t.cos() * x - 0.5 * slope * x * x + t.sin() * arc)
}

/// The true slope whose cone is seen with area `seen` (units of R^2) at tilt `t`, by
/// bisection (the seen area grows with the slope).
pub fn true_area_slope(seen: f64, t: f64) -> f64 {
    let (mut lo, mut hi) = (t.tan(), 1e3);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if seen_area(mid, t) < seen {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The equal-area angle with `extra_m2` more area over the base (profile unchanged).
pub fn with_area(m: AzimuthMeasurement, extra_m2: f64, d: f64) -> AzimuthMeasurement {
    if extra_m2 == 0.0 {
        return m;
    }
    let a = (m.area_m2 + extra_m2).max(0.0);
    AzimuthMeasurement {
        area_m2: a,
        height_m: 2.0 * a / d,
        angle_deg: (4.0 * a / (d * d)).atan().to_degrees(),
        ..m
    }
}

/// The angles corrected for a camera tilted by `t` (radians) over the base plane
/// (`tilt`'s cone model): unchanged at `t = 0`.
pub fn corrected(m: AzimuthMeasurement, t: f64) -> AzimuthMeasurement {
    if t == 0.0 || m.angle_deg <= 0.0 {
        return m;
    }
    let deg = |s: f64| s.atan().to_degrees();
    let tan = |a: f64| a.to_radians().tan();
    let flank = |a: Option<f64>| a.map(|a| deg(true_slope(tan(a), t)));
    let (l, r) = (flank(m.profile_left_deg), flank(m.profile_right_deg));
    let s = true_area_slope(tan(m.angle_deg), t);
    let d = 2.0 * m.height_m / tan(m.angle_deg);
    AzimuthMeasurement {
        azimuth_deg: m.azimuth_deg,
        area_m2: 0.25 * s * d * d,
        height_m: 0.5 * s * d,
        angle_deg: deg(s),
        profile_angle_deg: match (l, r) {
            (Some(l), Some(r)) => Some(0.5 * (l + r)),
            (x, None) | (None, x) => x,
        },
        profile_left_deg: l,
        profile_right_deg: r,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_blurred_bottom_edge_is_found_to_a_tenth_of_a_row() {
        // A heap of level 200 over ground 50 whose edge lies at row 20.3, blurred over
        // two rows either side (a linear ramp), one column.
        let (w, h) = (1, 40);
        let edge = 20.3;
        let luma = (0..h)
            .map(|r| {
                let x = (r as f32 + 0.5 - edge) / 2.0;
                200.0 - 150.0 * (0.5 + 0.5 * x.clamp(-1.0, 1.0))
            })
            .collect();
        let g = Grey {
            width: w,
            height: h,
            luma,
        };
        // The mask's last row ends at 20 (or 21): the edge is found again either way.
        for y in [20, 21] {
            let e = sub_pixel_bottom(&g, 0, y, 20.0);
            assert!((e - edge as f64).abs() < 0.1, "{y}: {e}");
        }
        // Too little step: the row stays.
        assert_eq!(sub_pixel_bottom(&g, 0, 20, 500.0), 20.0);
    }

    #[test]
    fn the_correlation_length_counts_a_moving_average_as_fewer_points() {
        // xorshift64: independent draws in [-0.5, 0.5).
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let iid: Vec<f64> = (0..4000)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        let t1 = correlation_length(&iid);
        assert!((0.8..1.3).contains(&t1), "{t1}");
        // A running sum of 5 has a correlation length of about 5.
        let ma: Vec<f64> = (0..iid.len() - 5)
            .map(|i| iid[i..i + 5].iter().sum())
            .collect();
        let t5 = correlation_length(&ma);
        assert!((3.5..6.5).contains(&t5), "{t5}");
    }
}
