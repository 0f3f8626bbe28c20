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
