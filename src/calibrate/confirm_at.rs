//! The one-parameter answer confirmed by runs at it (issue 25). A line through probes that
//! span a curved response (a steep rise into a plateau, the knee of the friction curve)
//! puts its answer off the root by more than its interval says; fresh runs at the answer
//! show it. So a fresh probe is run at the line's answer, and a quadratic is fitted through
//! the line's probes and the runs at the answer (the probe farthest from the answer left out
//! while a lack-of-fit F test fails, so that a kink is followed only close to it, but no
//! narrower than the confirming pair; a curvature not told from the noise is left out, the
//! line through the same probes taken instead). Where the runs' seed mean meets the target
//! within [`MEET_SE`] standard errors (its own and the line's at the answer), the answer is
//! where the curve meets the target, with the delta method's uncertainty on its
//! coefficients, if its slope there is told from the noise ([`SLOPE_TOLD_SE`]). Where it
//! misses, the next round runs at the curve's answer, up to [`ROUNDS`] times; then the
//! answer is not converged, with the reason.

use serde::Serialize;

use super::fit::{fit_quadratic, fit_straight, t95, Line, Quadratic};
use super::probe::{pooled_var, Grid, Probe};
use super::search::{free_value, Search1, PAIR_HALF_SPAN_SE};

/// Probes at an answer at most, each at the last one's answer.
pub const ROUNDS: usize = 3;
/// The curve's slope at its answer is told from the noise when it is this many of its
/// standard errors: under that the delta method's uncertainty (the curve's spread over its
/// slope) is no uncertainty at all (probes a grid step apart fit a slope of pure noise and
/// an interval 1000 times too narrow).
pub const SLOPE_TOLD_SE: f64 = 3.0;
/// The runs at the answer meet the target when their seed mean is within this many
/// standard errors of it: of their own mean, and of the line's value at the answer.
pub const MEET_SE: f64 = 2.0;

/// A probe run at an answer, as reported.
#[derive(Clone, Debug, Serialize)]
pub struct Confirmation {
    /// The answer it was run at.
    pub at: f64,
    /// Its seed mean, and that mean's standard error (the pooled seed sd over root n).
    pub mean: f64,
    pub se: f64,
    /// Whether it met the target.
    pub met: bool,
}

/// The answer after its confirmation.
pub struct AtAnswer {
    pub value: f64,
    pub u: f64,
    /// The 95% interval's half-width.
    pub half_95: f64,
    pub rounds: Vec<Confirmation>,
    /// Why the answer is not confirmed, if it is not.
    pub short: Option<String>,
}

/// The local estimate a round runs at: the value, its uncertainty, the slope there and the
/// degrees of freedom of the fit it came from.
struct Estimate {
    value: f64,
    u: f64,
    slope: f64,
    dof: usize,
}

/// Confirm `(value, u)` read off `line` by probes at it, after the search's and the pairs'
/// first `used` probes; `Err(value)`: run a probe there next.
pub fn confirm_at(
    s: &Search1,
    probes: &[Probe],
    fitted: &[Probe],
    used: usize,
    (value, u): (f64, f64),
    line: &Line,
    grid: Grid,
) -> Result<AtAnswer, f64> {
    let mut est = Estimate {
        value,
        u,
        slope: line.slope,
        dof: line.dof(),
    };
    let mut rounds = Vec::new();
    for j in 0..ROUNDS {
        let done = &probes[..used + j];
        let at = free_value(grid.round(est.value.clamp(s.lo, s.hi)), 1.0, s, grid, done);
        let Some(at) = at else {
            return Ok(not_met(
                est,
                rounds,
                "no fresh value at the answer is left to run".into(),
            ));
        };
        let Some(p) = probes.get(used + j) else {
            if (used + j + 1) * s.seeds > s.max_runs {
                return Ok(not_met(
                    est,
                    rounds,
                    "the run limit (--max-runs) left no room for runs at the answer".into(),
                ));
            }
            return Err(at);
        };
        let se = (pooled_var(&probes[..used + j + 1], 0) / s.seeds as f64).sqrt();
        let slope = est.slope;
        let miss = p.mean(0) - s.target;
        let met = miss.abs() <= MEET_SE * (se.powi(2) + (slope * est.u).powi(2)).sqrt();
        rounds.push(Confirmation {
            at: p.at[0],
            mean: p.mean(0),
            se,
            met,
        });
        // A curve through the line's probes and the runs at the answer follows the
        // response's curvature about the root: met, its root is the answer; missed, the
        // next round runs there.
        let mut near: Vec<&Probe> = fitted.iter().chain(&probes[used..used + j + 1]).collect();
        // No narrower than the span over which the seed noise moves the mean by
        // 2 PAIR_HALF_SPAN_SE standard errors: the confirming pair's own width.
        let min_span = 2.0 * PAIR_HALF_SPAN_SE * se / line.slope.abs();
        let next = local_curve(&mut near, p.at[0], min_span)
            .and_then(|q| Some((q.root_near(s.target, s.target_var)?, q)))
            .filter(|((v, _), _)| (s.lo..=s.hi).contains(v));
        let Some(((value, u), q)) = next else {
            return Ok(not_met(
                est,
                rounds,
                "no curve through the probes near the answer meets the target".into(),
            ));
        };
        let (slope, slope_se) = q.slope_at(value);
        if slope.abs() <= SLOPE_TOLD_SE * slope_se {
            return Ok(not_met(
                est,
                rounds,
                format!(
                    "the slope near the answer is not told from the noise ({slope:.4} +- \
                     {slope_se:.4} a unit): give more --seeds"
                ),
            ));
        }
        if met {
            return Ok(AtAnswer {
                value,
                u,
                half_95: t95(q.dof) * u,
                rounds,
                short: None,
            });
        }
        est = Estimate {
            value,
            u,
            slope,
            dof: q.dof,
        };
    }
    let last = rounds.last().expect("ROUNDS > 0");
    let why = format!(
        "{ROUNDS} probes at the answer missed the target {} (the last at {}: {:.3} +- {:.3}): \
         the response bends more than a curve through the probes near it follows (narrow \
         --range about {:.4}, or give more --seeds)",
        s.target, last.at, last.mean, last.se, est.value
    );
    Ok(not_met(est, rounds, why))
}

fn not_met(est: Estimate, rounds: Vec<Confirmation>, why: String) -> AtAnswer {
    AtAnswer {
        value: est.value,
        u: est.u,
        half_95: t95(est.dof) * est.u,
        rounds,
        short: Some(why),
    }
}

/// The quadratic through the seed values of `near` about `x0`, the probes farthest from
/// `x0` left out one at a time while the probes' means stray from it by more than their
/// seeds' scatter allows (a lack-of-fit F test at [`LACK_OF_FIT_P`]; a kink in the
/// response is followed only close to it), but never narrower than `min_span` (closer
/// probes fit the noise, not the slope). None when no curve that wide fits.
fn local_curve(near: &mut Vec<&Probe>, x0: f64, min_span: f64) -> Option<Quadratic> {
    near.sort_by(|a, b| (a.at[0] - x0).abs().total_cmp(&(b.at[0] - x0).abs()));
    near.dedup_by(|a, b| a.at == b.at);
    let span = |ps: &[&Probe]| {
        let xs = ps.iter().map(|p| p.at[0]);
        xs.clone().fold(f64::MIN, f64::max) - xs.fold(f64::MAX, f64::min)
    };
    loop {
        let points: Vec<(f64, f64)> = near.iter().flat_map(|p| p.points(0, 0)).collect();
        let q = fit_quadratic(&points, x0)?;
        if !lacks_fit(&q, near) {
            // A curvature not told from the noise is left out: the line through the same
            // probes (noise fitted as curvature steepens the slope at the root, and the
            // interval with it).
            let curved = q.coef[2].abs() > CURVATURE_TOLD_SE * q.cov[(2, 2)].sqrt();
            return if curved {
                Some(q)
            } else {
                fit_straight(&points, x0)
            };
        }
        if near.len() <= 3 || span(&near[..near.len() - 1]) < min_span {
            return None;
        }
        near.pop();
    }
}

/// The curvature is kept when it is this many of its standard errors.
pub const CURVATURE_TOLD_SE: f64 = 2.0;

/// The lack-of-fit test's level: the probes' means stray from the curve more than their
/// seeds' scatter allows with this probability under a curve that fits.
pub const LACK_OF_FIT_P: f64 = 0.05;

/// Whether the probes' means stray from `q` by more than their seeds' scatter allows.
fn lacks_fit(q: &Quadratic, probes: &[&Probe]) -> bool {
    use statrs::distribution::{ContinuousCDF, FisherSnedecor};
    let (mut lof, mut pe, mut n) = (0.0, 0.0, 0usize);
    for p in probes {
        let (m, k) = (p.mean(0), p.values[0].len());
        lof += k as f64 * (m - q.at(p.at[0])).powi(2);
        pe += p.values[0].iter().map(|v| (v - m).powi(2)).sum::<f64>();
        n += k;
    }
    let (d1, d2) = (probes.len() - 3, n - probes.len());
    if d1 == 0 || d2 == 0 || pe <= 0.0 {
        return false;
    }
    let f = (lof / d1 as f64) / (pe / d2 as f64);
    FisherSnedecor::new(d1 as f64, d2 as f64)
        .map(|d| 1.0 - d.cdf(f) < LACK_OF_FIT_P)
        .unwrap_or(false)
}
