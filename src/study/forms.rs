//! Surfaces of the angle over sliding and rolling friction beside the study's eq. 13, each
//! linear in its coefficients and fitted by least squares ([`super::fit::lstsq`]), and the
//! one that follows the data chosen by a stated criterion: the RMS error of each grid
//! cell's runs predicted by the surface fitted to every other cell (leave one cell out), so
//! that a form with more terms wins only where it predicts runs it was not fitted to. AIC
//! (n ln(RSS / n) + 2k) is given beside it.
//!
//! - `eq13`: the study's form, a cubic in each friction, no cross terms (7 terms).
//! - `eq13 + cross`: with mu_s mu_r, mu_s^2 mu_r and mu_s mu_r^2 (10 terms).
//! - `saturating, knee K`: a cubic in mu_s and in u = mu_r / (mu_r + K), with the same cross
//!   terms in u (10 terms): the angle rises from no rolling resistance and levels off, as a
//!   cubic in mu_r itself cannot (our angle jumps from 4 to 41 deg between mu_r = 0 and
//!   0.15, then hardly moves to 10). K from [`KNEES`], each a form of its own.

use serde::Serialize;

use super::fit::lstsq;

/// The saturating forms' knees (mu_r at which u = 1/2).
pub const KNEES: [f64; 4] = [0.02, 0.05, 0.1, 0.3];

/// One form of the surface.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Form {
    Eq13,
    Cross,
    Saturating(f64),
}

impl Form {
    /// Every form tried: eq. 13, with cross terms, and the saturating one at each knee.
    pub fn all() -> Vec<Form> {
        let mut v = vec![Form::Eq13, Form::Cross];
        v.extend(KNEES.map(Form::Saturating));
        v
    }

    pub fn name(self) -> String {
        match self {
            Form::Eq13 => "eq13".into(),
            Form::Cross => "eq13 + cross".into(),
            Form::Saturating(k) => format!("saturating, knee {k}"),
        }
    }

    /// The terms' names, in the coefficients' order.
    pub fn terms(self) -> Vec<String> {
        let r = match self {
            Form::Saturating(_) => "u",
            _ => "mu_r",
        };
        let mut t: Vec<String> = ["mu_s^3", "mu_s^2", "mu_s"].map(String::from).to_vec();
        t.extend([format!("{r}^3"), format!("{r}^2"), r.to_string()]);
        if self != Form::Eq13 {
            t.extend([
                format!("mu_s {r}"),
                format!("mu_s^2 {r}"),
                format!("mu_s {r}^2"),
            ]);
        }
        t.push("1".into());
        t
    }

    /// The terms' values at (mu_s, mu_r).
    pub fn basis(self, s: f64, mu_r: f64) -> Vec<f64> {
        let r = match self {
            Form::Saturating(k) => mu_r / (mu_r + k),
            _ => mu_r,
        };
        let mut t = vec![s.powi(3), s * s, s, r.powi(3), r * r, r];
        if self != Form::Eq13 {
            t.extend([s * r, s * s * r, s * r * r]);
        }
        t.push(1.0);
        t
    }
}

/// A form fitted to the runs, and how well it follows and predicts them.
#[derive(Clone, Debug, Serialize)]
pub struct FormFit {
    pub form: Form,
    pub coefficients: Vec<f64>,
    /// Root-mean-square residual of the runs it was fitted to, deg.
    pub rms_deg: f64,
    /// Each grid cell's runs predicted from the fit to every other cell: RMS, deg.
    pub held_out_rms_deg: f64,
    /// n ln(RSS / n) + 2k.
    pub aic: f64,
    pub points: usize,
}

impl FormFit {
    pub fn eval(&self, s: f64, r: f64) -> f64 {
        self.form
            .basis(s, r)
            .iter()
            .zip(&self.coefficients)
            .map(|(t, c)| t * c)
            .sum()
    }
}

fn coefficients(form: Form, points: &[&(f64, f64, f64)]) -> anyhow::Result<Vec<f64>> {
    let rows: Vec<Vec<f64>> = points.iter().map(|p| form.basis(p.0, p.1)).collect();
    let b: Vec<f64> = points.iter().map(|p| p.2).collect();
    lstsq(&rows, &b)
}

/// Fit `form` to `(mu_s, mu_r, theta_deg)`, with its held-out error. Needs more points than
/// terms and two grid cells or more.
pub fn fit_form(form: Form, points: &[(f64, f64, f64)]) -> anyhow::Result<FormFit> {
    let k = form.terms().len();
    anyhow::ensure!(
        points.len() > k,
        "the form {} has {k} terms: it needs more than {k} runs, got {}",
        form.name(),
        points.len()
    );
    let all: Vec<&(f64, f64, f64)> = points.iter().collect();
    let c = coefficients(form, &all)?;
    let fitted = FormFit {
        form,
        coefficients: c,
        rms_deg: 0.0,
        held_out_rms_deg: f64::NAN,
        aic: 0.0,
        points: points.len(),
    };
    let rss: f64 = points
        .iter()
        .map(|p| (p.2 - fitted.eval(p.0, p.1)).powi(2))
        .sum();
    let n = points.len() as f64;
    // Leave one cell out.
    let cells = cells(points);
    let mut held = 0.0;
    for cell in &cells {
        let rest: Vec<&(f64, f64, f64)> = points.iter().filter(|p| (p.0, p.1) != *cell).collect();
        let c = coefficients(form, &rest)?;
        let f = FormFit {
            coefficients: c,
            ..fitted.clone()
        };
        held += points
            .iter()
            .filter(|p| (p.0, p.1) == *cell)
            .map(|p| (p.2 - f.eval(p.0, p.1)).powi(2))
            .sum::<f64>();
    }
    Ok(FormFit {
        rms_deg: (rss / n).sqrt(),
        held_out_rms_deg: if cells.len() > 1 {
            (held / n).sqrt()
        } else {
            f64::NAN
        },
        // (RSS floored: a surface through every run would take ln 0.)
        aic: n * (rss.max(1e-12) / n).ln() + 2.0 * k as f64,
        ..fitted
    })
}

/// The grid cells (mu_s, mu_r) of `points`, in order of first appearance.
pub fn cells(points: &[(f64, f64, f64)]) -> Vec<(f64, f64)> {
    let mut cells: Vec<(f64, f64)> = Vec::new();
    for p in points {
        if !cells.contains(&(p.0, p.1)) {
            cells.push((p.0, p.1));
        }
    }
    cells
}

/// Every form fitted to `points`, and the index of the one with the least held-out error.
pub fn choose(points: &[(f64, f64, f64)]) -> anyhow::Result<(Vec<FormFit>, usize)> {
    let fits: Vec<FormFit> = Form::all()
        .into_iter()
        .map(|f| fit_form(f, points))
        .collect::<anyhow::Result<_>>()?;
    let best = (0..fits.len())
        .min_by(|&a, &b| {
            fits[a]
                .held_out_rms_deg
                .total_cmp(&fits[b].held_out_rms_deg)
        })
        .unwrap_or(0);
    Ok((fits, best))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs on the study's grid from a surface that levels off in mu_r (1 - exp(-mu_r /
    /// 0.07), outside every form's family) with a cross term, plus a deterministic scatter
    /// of +-0.5 deg.
    fn saturating_runs() -> Vec<(f64, f64, f64)> {
        let mut v = Vec::new();
        for (i, &s) in [0.1, 0.35, 0.65, 1.0].iter().enumerate() {
            for (j, &r) in [0.0, 0.15, 0.5, 1.5, 5.0, 10.0].iter().enumerate() {
                // (Not of any form's family: an exponential approach, as no knee of
                // KNEES writes it.)
                let u = 1.0 - (-r / 0.07f64).exp();
                for k in 0..3 {
                    let noise = (((i * 7 + j * 3 + k * 5) as f64 * 0.618).fract() - 0.5) * 1.0;
                    v.push((s, r, 5.0 + 30.0 * u + 10.0 * s * u + noise));
                }
            }
        }
        v
    }

    #[test]
    fn the_held_out_error_picks_the_form_that_follows_a_saturating_response() {
        let runs = saturating_runs();
        let (fits, best) = choose(&runs).unwrap();
        // (A saturating form; which knee below the grid's first mu_r past 0, 0.15, the
        // runs cannot tell: 0.02-0.1 predict the held-out cells within 0.03 deg.)
        assert!(
            matches!(fits[best].form, Form::Saturating(k) if k <= 0.1),
            "{fits:#?}"
        );
        // It predicts held-out cells to about the scatter (0.43 deg against the fit's
        // 0.26); eq. 13 misses by 10 deg where the response bends.
        assert!(
            fits[best].held_out_rms_deg < 0.5,
            "{}",
            fits[best].held_out_rms_deg
        );
        let eq13 = &fits[0];
        assert_eq!(eq13.form, Form::Eq13);
        assert!(eq13.held_out_rms_deg > 3.0, "{}", eq13.held_out_rms_deg);
        assert!(eq13.aic > fits[best].aic);
    }

    #[test]
    fn a_response_in_eq13s_own_form_is_fitted_exactly_and_held_out_well() {
        // Exactly eq. 13's form: every form with its terms fits it, eq. 13 to the bit's
        // worth, and its held-out error is as small.
        let c = [-66.0, 123.0, -40.0, 0.003, -0.03, 0.726, 23.0];
        let runs: Vec<(f64, f64, f64)> = saturating_runs()
            .into_iter()
            .map(|(s, r, _)| {
                let t = Form::Eq13.basis(s, r);
                (s, r, t.iter().zip(&c).map(|(a, b)| a * b).sum())
            })
            .collect();
        let f = fit_form(Form::Eq13, &runs).unwrap();
        for (a, b) in f.coefficients.iter().zip(&c) {
            assert!((a - b).abs() < 1e-6 * b.abs().max(1.0), "{a} for {b}");
        }
        assert!(f.rms_deg < 1e-9 && f.held_out_rms_deg < 1e-6, "{f:?}");
    }
}
