//! A camera that looks down on the base by a small angle t: the base disc is seen as an
//! ellipse, `R sin t` deep, and the heap's foot in the picture is its front arc. The base
//! line is then the ellipse's centre row (where the flanks meet the ellipse's ends), and
//! both angles read low. For a heap that is a solid of revolution seen from far (an
//! orthographic view), a flank of true slope s is seen as a straight line of slope
//! `S = sqrt(s^2 cos^2 t - sin^2 t)` (the envelope of its tilted circles) down to the point
//! where it meets the base ellipse, `x_t = sqrt(k^2 - 1) / k` of the base radius with
//! `k = s cos t / sin t`; the area over the base line is that line's plus the back arc of
//! the ellipse beyond `x_t`. Both are inverted here for the true angles.

use super::BinaryImage;

/// A foot whose lower outline sinks less than this below its ends, pixels, is flat (no tilt).
pub const TILT_MIN_PX: f64 = 2.0;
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
/// of each column of `body` within [`FIT_SHARE`] of its half-width `R` of its middle.
/// `None` for a body too narrow to fit.
pub fn fit_foot(body: &BinaryImage) -> Option<Ellipse> {
    let (w, h) = (body.width, body.height);
    let mut low = vec![None; w];
    for r in 0..h {
        for (c, l) in low.iter_mut().enumerate() {
            if body.pixels[r * w + c] {
                *l = Some(r + 1);
            }
        }
    }
    let c0 = low.iter().position(Option::is_some)?;
    let c1 = low.iter().rposition(Option::is_some)?;
    let half = 0.5 * (c1 + 1 - c0) as f64;
    let mid = 0.5 * (c0 + c1 + 1) as f64;
    let pts: Vec<(f64, f64)> = (c0..=c1)
        .filter_map(|c| {
            let u = (c as f64 + 0.5 - mid) / half;
            (u.abs() <= FIT_SHARE).then(|| low[c].map(|y| ((1.0 - u * u).sqrt(), y as f64)))?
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
    let rms = (pts.iter().map(|p| (p.1 - a - b * p.0).powi(2)).sum::<f64>() / n).sqrt();
    Some(Ellipse {
        centre_y: a,
        depth_px: b,
        half_px: half,
        rms_px: rms,
    })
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
