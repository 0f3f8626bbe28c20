//! The straight line through a probe's seed values (least squares) and its inverse: the
//! parameter value where the line meets a target, with its standard uncertainty (the delta
//! method on the fitted line, so the slope's own uncertainty is in it), and the Student-t
//! factor of a 95% interval (`statrs`).

use statrs::distribution::{ContinuousCDF, StudentsT};

/// `y = intercept + slope * x` fitted by least squares to n points.
#[derive(Clone, Copy, Debug)]
pub struct Line {
    pub n: usize,
    pub mean_x: f64,
    /// Sum of (x - mean_x)^2.
    pub sxx: f64,
    pub intercept: f64,
    pub slope: f64,
    /// Residual variance, sum of squared residuals / (n - 2).
    pub residual_var: f64,
}

/// The line through `points` (x, y); None for fewer than 3 points, all at one x, or a
/// non-finite value.
pub fn fit_line(points: &[(f64, f64)]) -> Option<Line> {
    let n = points.len();
    if n < 3
        || points
            .iter()
            .any(|(x, y)| !(x.is_finite() && y.is_finite()))
    {
        return None;
    }
    let nf = n as f64;
    let mean_x = points.iter().map(|p| p.0).sum::<f64>() / nf;
    let mean_y = points.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = points.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = points.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    let slope = sxy / sxx;
    let intercept = mean_y - slope * mean_x;
    let ss: f64 = points
        .iter()
        .map(|p| (p.1 - intercept - slope * p.0).powi(2))
        .sum();
    Some(Line {
        n,
        mean_x,
        sxx,
        intercept,
        slope,
        residual_var: ss / (nf - 2.0),
    })
}

impl Line {
    pub fn at(&self, x: f64) -> f64 {
        self.intercept + self.slope * x
    }

    /// Variance of the fitted line's value at x.
    pub fn var_at(&self, x: f64) -> f64 {
        self.residual_var * (1.0 / self.n as f64 + (x - self.mean_x).powi(2) / self.sxx)
    }

    /// Standard error of the slope.
    pub fn slope_se(&self) -> f64 {
        (self.residual_var / self.sxx).sqrt()
    }

    /// Degrees of freedom of the residuals.
    pub fn dof(&self) -> usize {
        self.n - 2
    }

    /// Where the line meets `y` and its standard uncertainty, sqrt(var_at(x)) / |slope|,
    /// with `y_var` (the target's own variance; 0 for an exact target) added to var_at;
    /// None for a flat line.
    pub fn inverse(&self, y: f64, y_var: f64) -> Option<(f64, f64)> {
        if self.slope == 0.0 || !self.slope.is_finite() {
            return None;
        }
        let x = (y - self.intercept) / self.slope;
        Some((x, (self.var_at(x) + y_var).sqrt() / self.slope.abs()))
    }
}

/// The two-sided 95% factor of Student's t with `dof` degrees of freedom (1.96 as dof grows;
/// 12.7 at 1); NaN for 0.
pub fn t95(dof: usize) -> f64 {
    match StudentsT::new(0.0, 1.0, dof as f64) {
        Ok(t) if dof > 0 => t.inverse_cdf(0.975),
        _ => f64::NAN,
    }
}

/// `y = a + b d + c d^2` in `d = x - x0`, fitted by least squares, with the coefficients'
/// covariance: the local fit that follows a curved response (a rise into a plateau) where a
/// line through the same probes would not.
#[derive(Clone, Copy, Debug)]
pub struct Quadratic {
    pub x0: f64,
    /// a, b, c.
    pub coef: [f64; 3],
    pub cov: nalgebra::Matrix3<f64>,
    pub dof: usize,
}

/// The quadratic through `points` about `x0`; None for fewer than 3 distinct x, fewer than
/// 4 points, or a singular fit.
pub fn fit_quadratic(points: &[(f64, f64)], x0: f64) -> Option<Quadratic> {
    fit_poly(points, x0, 3)
}

/// The straight line through `points` about `x0`, as a quadratic with no curvature (its
/// `c` and that term's covariance 0); None for fewer than 2 distinct x or 3 points.
pub fn fit_straight(points: &[(f64, f64)], x0: f64) -> Option<Quadratic> {
    fit_poly(points, x0, 2)
}

/// The least-squares polynomial of `terms` (2 or 3) coefficients in `d = x - x0`.
fn fit_poly(points: &[(f64, f64)], x0: f64, terms: usize) -> Option<Quadratic> {
    use nalgebra::{DMatrix, DVector, Matrix3};
    let mut xs: Vec<f64> = points.iter().map(|p| p.0).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    if xs.len() < terms
        || points.len() <= terms
        || points.iter().any(|p| !(p.0.is_finite() && p.1.is_finite()))
    {
        return None;
    }
    // Scaled to the points' spread, so that the normal equations stay well conditioned.
    let scale = (xs[xs.len() - 1] - xs[0]).max(f64::MIN_POSITIVE);
    let row = |x: f64| {
        let d = (x - x0) / scale;
        DVector::from_iterator(terms, (0..terms).map(|k| d.powi(k as i32)))
    };
    let (mut xtx, mut xty) = (
        DMatrix::<f64>::zeros(terms, terms),
        DVector::<f64>::zeros(terms),
    );
    for &(x, y) in points {
        let g = row(x);
        xtx += &g * g.transpose();
        xty += &g * y;
    }
    let inv = xtx.try_inverse()?;
    let beta = &inv * xty;
    let ss: f64 = points
        .iter()
        .map(|&(x, y)| (y - row(x).dot(&beta)).powi(2))
        .sum();
    let dof = points.len() - terms;
    let (mut coef, mut cov) = ([0.0; 3], Matrix3::zeros());
    for i in 0..terms {
        coef[i] = beta[i] / scale.powi(i as i32);
        for j in 0..terms {
            cov[(i, j)] = inv[(i, j)] * ss / dof as f64 / scale.powi((i + j) as i32);
        }
    }
    Some(Quadratic { x0, coef, cov, dof })
}

impl Quadratic {
    /// The curve's value at `x`.
    pub fn at(&self, x: f64) -> f64 {
        let d = x - self.x0;
        self.coef[0] + self.coef[1] * d + self.coef[2] * d * d
    }

    /// The curve's slope at `x` and its standard error.
    pub fn slope_at(&self, x: f64) -> (f64, f64) {
        let d = x - self.x0;
        let h = nalgebra::Vector3::new(0.0, 1.0, 2.0 * d);
        (
            self.coef[1] + 2.0 * self.coef[2] * d,
            (h.transpose() * self.cov * h)[0].max(0.0).sqrt(),
        )
    }

    /// Where the curve meets `y` nearest `x0`, and its standard uncertainty by the delta
    /// method (the curve's variance there, plus `y_var`, over its slope there); None where
    /// it does not meet `y` or is flat there.
    pub fn root_near(&self, y: f64, y_var: f64) -> Option<(f64, f64)> {
        let [a, b, c] = self.coef;
        let d = if (c * (y - a)).abs() < 1e-9 * b * b {
            (y - a) / b
        } else {
            let disc = b * b + 4.0 * c * (y - a);
            if disc < 0.0 {
                return None;
            }
            let r = disc.sqrt();
            let (d1, d2) = ((-b + r) / (2.0 * c), (-b - r) / (2.0 * c));
            if d1.abs() < d2.abs() {
                d1
            } else {
                d2
            }
        };
        let slope = b + 2.0 * c * d;
        let g = nalgebra::Vector3::new(1.0, d, d * d);
        let var = (g.transpose() * self.cov * g)[0];
        (slope != 0.0 && d.is_finite() && var.is_finite())
            .then(|| (self.x0 + d, (var + y_var).sqrt() / slope.abs()))
    }
}
