//! The study's fitted surface (eq. 13): the angle of repose as a cubic in sliding and
//! rolling friction without cross terms,
//! theta = c0 mu_s^3 + c1 mu_r^3 + c2 mu_s^2 + c3 mu_r^2 + c4 mu_s + c5 mu_r + c6,
//! and its least-squares fit to sweep results.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Coefficients of eq. 13 in the order of the module's formula.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Eq13(pub [f64; 7]);

/// The names of the terms, in order.
pub const TERMS: [&str; 7] = ["mu_s^3", "mu_r^3", "mu_s^2", "mu_r^2", "mu_s", "mu_r", "1"];

/// The study's surface with its constant corrected from -23 to +23 (docs/procedure.md 3: -23
/// gives negative angles; +23 gives 21.3 deg at Table 1 and 40.1 deg at mu_s = 1).
pub const STUDY: Eq13 = Eq13([-66.0, 0.003, 123.0, -0.03, -40.0, 0.726, 23.0]);

fn terms(mu_s: f64, mu_r: f64) -> [f64; 7] {
    [
        mu_s.powi(3),
        mu_r.powi(3),
        mu_s * mu_s,
        mu_r * mu_r,
        mu_s,
        mu_r,
        1.0,
    ]
}

impl Eq13 {
    pub fn eval(&self, mu_s: f64, mu_r: f64) -> f64 {
        terms(mu_s, mu_r)
            .iter()
            .zip(&self.0)
            .map(|(t, c)| t * c)
            .sum()
    }
}

/// A least-squares fit and how well it fits.
#[derive(Clone, Debug, Serialize)]
pub struct Fit {
    pub coefficients: Eq13,
    /// Root-mean-square residual, deg.
    pub rms_deg: f64,
    /// Coefficient of determination.
    pub r2: f64,
    pub points: usize,
}

/// Least squares: the `x` minimising |A x - b| for the design matrix of `rows` (SVD, its
/// columns scaled to unit norm first: mu_r^3 reaches 1000 where mu_s is 0.1; singular
/// values under 1e-12 dropped, the least-norm answer where terms are degenerate).
pub fn lstsq(rows: &[Vec<f64>], b: &[f64]) -> anyhow::Result<Vec<f64>> {
    let (n, k) = (rows.len(), rows.first().map_or(0, Vec::len));
    anyhow::ensure!(
        n > 0 && n == b.len(),
        "least squares of {n} rows for {} values",
        b.len()
    );
    let mut a = DMatrix::<f64>::zeros(n, k);
    for (i, row) in rows.iter().enumerate() {
        for (j, t) in row.iter().enumerate() {
            a[(i, j)] = *t;
        }
    }
    let scale: Vec<f64> = (0..k)
        .map(|j| {
            let s = a.column(j).norm();
            if s > 0.0 {
                s
            } else {
                1.0
            }
        })
        .collect();
    for (j, s) in scale.iter().enumerate() {
        a.column_mut(j).scale_mut(1.0 / s);
    }
    let x = a
        .svd(true, true)
        .solve(&DVector::from_column_slice(b), 1e-12)
        .map_err(|e| anyhow::anyhow!("least squares failed: {e}"))?;
    Ok((0..k).map(|j| x[j] / scale[j]).collect())
}

/// Fit eq. 13 to `(mu_s, mu_r, theta_deg)` by least squares ([`lstsq`]).
///
/// Needs at least 4 distinct values of each friction (a cubic in each) and 7 points;
/// otherwise an error says what is missing.
pub fn fit(points: &[(f64, f64, f64)]) -> anyhow::Result<Fit> {
    let distinct = |f: fn(&(f64, f64, f64)) -> f64| {
        let mut v: Vec<f64> = points.iter().map(f).collect();
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v.dedup();
        v.len()
    };
    let (ns, nr) = (distinct(|p| p.0), distinct(|p| p.1));
    if ns < 4 || nr < 4 || points.len() < 7 {
        anyhow::bail!(
            "eq. 13 needs at least 4 values of each friction and 7 points; got {ns} of mu_s, {nr} of mu_r, {} points",
            points.len()
        );
    }
    if let Some(p) = points
        .iter()
        .find(|p| !(p.0.is_finite() && p.1.is_finite() && p.2.is_finite()))
    {
        anyhow::bail!("a point is not finite: {p:?}");
    }
    let n = points.len();
    let rows: Vec<Vec<f64>> = points.iter().map(|p| terms(p.0, p.1).to_vec()).collect();
    let b: Vec<f64> = points.iter().map(|p| p.2).collect();
    let x = lstsq(&rows, &b)?;
    let mut c = [0.0; 7];
    c.copy_from_slice(&x);
    let coefficients = Eq13(c);
    let resid: Vec<f64> = points
        .iter()
        .map(|p| p.2 - coefficients.eval(p.0, p.1))
        .collect();
    let ss_res: f64 = resid.iter().map(|r| r * r).sum();
    let mean = b.iter().sum::<f64>() / n as f64;
    let ss_tot: f64 = points.iter().map(|p| (p.2 - mean).powi(2)).sum();
    Ok(Fit {
        coefficients,
        rms_deg: (ss_res / n as f64).sqrt(),
        r2: if ss_tot > 0.0 {
            1.0 - ss_res / ss_tot
        } else {
            1.0
        },
        points: n,
    })
}
