//! The search on one parameter: bracket the target between the range's ends, close in by
//! false position with the Illinois rule (the end kept twice has its distance halved, so
//! the bracket shrinks from both sides), stop when the bracket's ends are within the seed
//! noise of each other, then probe a fresh pair of values either side of the estimate and
//! read the answer off the straight line through the pair and the two nearest probes. The
//! pair's runs are new, not chosen by their own noise, which is what makes the interval
//! honest (docs/calibrate.md gives its coverage).
//!
//! Everything is a function of the probes so far: the driver asks [`step`] what to run
//! next, runs it, and asks again, so a resumed calibration replays the same probes.

use serde::Serialize;

use super::confirm_at::{confirm_at, Confirmation};
use super::fit::{fit_line, t95, Line};
use super::probe::{pooled_var, Grid, Probe};

/// The bracket's ends are within the seed noise of each other when their means differ by
/// at most this many standard errors of the difference.
pub const WITHIN_NOISE_SE: f64 = 2.0;
/// The confirming pair is set this many standard errors of the seed mean either side of the
/// estimate (by the local slope), so the angle differs across it by twice as many.
pub const PAIR_HALF_SPAN_SE: f64 = 4.0;
/// A pair's line tells its slope when the slope is this many of its standard errors.
const PAIR_TOLD_SE: f64 = 3.0;
/// Each pair after the first is this many times as wide.
const PAIR_WIDENING: f64 = 2.0;
/// The probes the first pair's slope is taken from lie within this many standard errors
/// of the seed mean of the target.
const SLOPE_WINDOW_SE: f64 = 5.0;
/// Probes that cross the target this many times (in the parameter's order) say the response
/// is flat about it: the answer is not called converged. A monotonic response crosses once,
/// and by the noise near the root 3 times in 4-8% of calibrations, 5 times or more in 0.3-2%
/// (tests/calibrate.rs).
const FLAT_CROSSINGS: usize = 5;
/// A pair reaches at most this share of the range either side of the estimate: a line
/// across more of a curved response would tell a slope that is not the local one.
const PAIR_HALF_SPAN_RANGE: f64 = 0.25;
/// Pairs at most.
const MAX_PAIRS: usize = 3;
/// False position is kept this fraction of the bracket away from its ends.
const KEEP_OFF_ENDS: f64 = 0.05;

/// One parameter against one target.
#[derive(Clone, Debug)]
pub struct Search1 {
    pub lo: f64,
    pub hi: f64,
    pub target: f64,
    /// The target's own variance (`--target-sd` squared; 0 without it).
    pub target_var: f64,
    /// Runs per probe.
    pub seeds: usize,
    pub max_runs: usize,
}

/// What to do next.
#[derive(Clone, Debug)]
// One Step is made per probe (minutes of runs): its size is no cost worth a Box.
#[allow(clippy::large_enum_variant)]
pub enum Step {
    /// Run these points (each a value per varied parameter), all seeds each.
    Probe(Vec<Vec<f64>>),
    Done(Answer),
    /// The target is not met inside the ranges, and why.
    Unreachable(String),
}

/// The calibrated values.
#[derive(Clone, Debug, Serialize)]
pub struct Answer {
    /// The value of each varied parameter.
    pub value: Vec<f64>,
    /// Its standard uncertainty.
    pub standard_uncertainty: Vec<f64>,
    /// Its 95% interval.
    pub interval_95: Vec<[f64; 2]>,
    /// The search ended within the seed noise (not at the run limit), the answer lies in
    /// the range, and the local slope is told from 0.
    pub converged: bool,
    /// Why the search stopped.
    pub stop: String,
    /// Two parameters: the covariance of the two values, row by row (their standard
    /// uncertainties are the roots of its diagonal); empty for one.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub covariance: Vec<[f64; 2]>,
    /// One parameter: the local line the answer is read from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<LineReport>,
}

/// The line through the last probes, as reported.
#[derive(Clone, Debug, Serialize)]
pub struct LineReport {
    /// Target units per parameter unit.
    pub slope: f64,
    pub slope_se: f64,
    pub intercept: f64,
    pub dof: usize,
    /// The parameter values of the probes it was fitted to.
    pub fitted_at: Vec<f64>,
    /// The narrowest bracket of the target that the probes give (two probes next to each
    /// other in value, their means either side of it).
    pub bracket: [f64; 2],
    /// The seeds' spread (pooled sample sd) in target units, and as parameter units by the
    /// slope: how far one heap strays.
    pub seed_sd: f64,
    pub seed_sd_as_parameter: f64,
    /// Times the probes' means cross the target, in order of the parameter (1 for a
    /// monotonic response).
    pub crossings: usize,
    /// The probes run at the answer to confirm it ([`super::confirm_at`]), in order.
    pub at_answer: Vec<Confirmation>,
}

/// What to run next, or the answer, from the probes so far (in the order they were run).
pub fn step(s: &Search1, probes: &[Probe]) -> Step {
    let g = |p: &Probe| p.mean(0) - s.target;
    let x = |p: &Probe| p.at[0];
    let grid = Grid::of(s.lo, s.hi);
    if probes.len() < 2 {
        return Step::Probe(vec![vec![s.lo], vec![s.hi]]);
    }
    if (g(&probes[0]) < 0.0) == (g(&probes[1]) < 0.0) {
        return Step::Unreachable(format!(
            "the seed mean is {:.3} at {} and {:.3} at {}: the target {} is not between them \
             (widen --range, or this scene does not reach the target)",
            probes[0].mean(0),
            s.lo,
            probes[1].mean(0),
            s.hi,
            s.target
        ));
    }
    let se = |p: &Probe| p.se(0);
    // Illinois false position, replayed over the probes.
    let (mut a, mut b) = (0usize, 1usize);
    let (mut ga, mut gb) = (g(&probes[0]), g(&probes[1]));
    let mut kept = 0i32; // -1: a kept last, +1: b kept last
    let mut k = 2;
    let stop = loop {
        let (pa, pb) = (&probes[a], &probes[b]);
        if (g(pb) - g(pa)).abs() <= WITHIN_NOISE_SE * (se(pa).powi(2) + se(pb).powi(2)).sqrt() {
            break "the bracket's ends are within the seed noise";
        }
        if (k + 3) * s.seeds > s.max_runs {
            break "the run limit (--max-runs) was reached";
        }
        let (xa, xb) = (x(pa), x(pb));
        let w = (xb - xa).abs();
        let c = (xa * gb - xb * ga) / (gb - ga);
        let (inner_lo, inner_hi) = (xa.min(xb), xa.max(xb));
        let c = grid
            .round(
                c.max(inner_lo + KEEP_OFF_ENDS * w)
                    .min(inner_hi - KEEP_OFF_ENDS * w),
            )
            .clamp(inner_lo, inner_hi);
        if c == xa || c == xb {
            break "the bracket is as narrow as the value grid";
        }
        let Some(pc) = probes.get(k) else {
            return Step::Probe(vec![vec![c]]);
        };
        let gc = g(pc);
        if (gc < 0.0) == (gb < 0.0) {
            b = k;
            gb = gc;
            if kept == -1 {
                ga /= 2.0;
            }
            kept = -1;
        } else {
            a = k;
            ga = gc;
            if kept == 1 {
                gb /= 2.0;
            }
            kept = 1;
        }
        k += 1;
    };
    finish(s, probes, k, (a, b), stop, grid)
}

/// The narrowest pair of probes next to each other in value whose seed means lie either side
/// of the target: the bracket all the probes give, confirming ones too (issue 25: a
/// calibration said [0.1, 1.0] while its probe at 0.4966 put the crossing below it).
fn tightest_bracket(probes: &[Probe], target: f64) -> Option<[f64; 2]> {
    let mut by_x: Vec<(f64, f64)> = probes.iter().map(|p| (p.at[0], p.mean(0))).collect();
    by_x.sort_by(|a, b| a.0.total_cmp(&b.0));
    by_x.windows(2)
        .filter(|w| (w[0].1 < target) != (w[1].1 < target))
        .map(|w| [w[0].0, w[1].0])
        .min_by(|a, b| (a[1] - a[0]).total_cmp(&(b[1] - b[0])))
}

/// The confirming pair and the answer, after the search's first `searched` probes.
fn finish(
    s: &Search1,
    probes: &[Probe],
    searched: usize,
    (a, b): (usize, usize),
    stop: &str,
    grid: Grid,
) -> Step {
    let search = &probes[..searched];
    let (pa, pb) = (&search[a], &search[b]);
    let (xa, xb) = (pa.at[0], pb.at[0]);
    let (ga, gb) = (pa.mean(0) - s.target, pb.mean(0) - s.target);
    let between = xa - ga * (xb - xa) / (gb - ga);
    let sd = pooled_var(search, 0).sqrt();
    let local = line_near(search, between, 4);
    // The first pair's spacing from the slope through the probes whose means lie within
    // SLOPE_WINDOW_SE standard errors of the target (where the response is near its line,
    // and wide enough that noise does not make it steep), else the local line's, else the
    // range's secant; a pair too close to tell its slope is followed by a wider one.
    let se_mean = sd / (s.seeds as f64).sqrt();
    let window: Vec<(f64, f64)> = search
        .iter()
        .filter(|p| (p.mean(0) - s.target).abs() <= SLOPE_WINDOW_SE * se_mean)
        .flat_map(|p| p.points(0, 0))
        .collect();
    let secant = ((probes[1].mean(0) - probes[0].mean(0)) / (s.hi - s.lo)).abs();
    let slope = fit_line(&window)
        .filter(|l| l.slope.abs() > PAIR_TOLD_SE * l.slope_se())
        .or(local)
        .map(|l| l.slope.abs())
        .filter(|m| *m > 0.0 && m.is_finite())
        .unwrap_or(secant);
    let estimate = local
        .and_then(|l| l.inverse(s.target, 0.0))
        .map_or(between, |e| e.0)
        .clamp(xa.min(xb), xa.max(xb));
    // Confirming pairs, each PAIR_WIDENING times wider than the last, until the line through
    // them (and the two nearest searched probes) tells its slope from the noise, or the runs
    // or MAX_PAIRS run out.
    let half = (PAIR_HALF_SPAN_SE * sd / (s.seeds as f64).sqrt() / slope)
        .max((xb - xa).abs() / 2.0)
        .max(grid.step());
    let (fitted, line, short, used) = match confirm(s, probes, searched, estimate, half, grid) {
        Ok(c) => c,
        Err(pair) => return Step::Probe(pair),
    };
    let Some(line) = line else {
        return Step::Unreachable("the last probes do not define a line".into());
    };
    let Some((value, u)) = line.inverse(s.target, s.target_var) else {
        return Step::Unreachable(
            "the seed mean is flat near the target: no value meets it".into(),
        );
    };
    let told = line.slope.abs() > 2.0 * line.slope_se();
    let inside = (s.lo..=s.hi).contains(&value);
    let crossed = crossings(probes, s.target);
    let flat = crossed >= FLAT_CROSSINGS;
    let run_out = stop == "the run limit (--max-runs) was reached";
    let line_holds = !run_out && short.is_none() && told && inside && !flat;
    // An answer the line gives is confirmed by runs at it; one it cannot give is not.
    let (value, u, half, at_answer, missed) = if line_holds {
        match confirm_at(s, probes, &fitted, used, (value, u), &line, grid) {
            Ok(a) => (a.value, a.u, a.half_95, a.rounds, a.short),
            Err(at) => return Step::Probe(vec![vec![at]]),
        }
    } else {
        (value, u, t95(line.dof()) * u, Vec::new(), None)
    };
    let inside = (s.lo..=s.hi).contains(&value);
    let converged = line_holds && missed.is_none() && inside;
    let stop = match (short, told, inside, flat, missed) {
        (Some(why), ..) => format!("{stop}; {why}"),
        (_, false, ..) => format!("{stop}; the local slope is not told from 0 (a plateau?)"),
        (_, _, false, ..) => format!("{stop}; the answer lies outside the range"),
        (_, _, _, true, _) => format!(
            "{stop}; the probes cross the target {crossed} times: about it the response is flat \
             within the noise (a plateau?)"
        ),
        (.., Some(why)) => format!("{stop}; {why}"),
        _ => match at_answer.last() {
            Some(c) => format!(
                "{stop}; runs at the answer ({}) met the target: {:.3} +- {:.3}",
                c.at, c.mean, c.se
            ),
            None => stop.to_string(),
        },
    };
    Step::Done(Answer {
        value: vec![value],
        standard_uncertainty: vec![u],
        interval_95: vec![[value - half, value + half]],
        converged,
        stop,
        covariance: Vec::new(),
        line: Some(LineReport {
            slope: line.slope,
            slope_se: line.slope_se(),
            intercept: line.intercept,
            dof: line.dof(),
            fitted_at: fitted.iter().map(|p| p.at[0]).collect(),
            bracket: tightest_bracket(probes, s.target).unwrap_or([xa.min(xb), xa.max(xb)]),
            seed_sd: sd,
            seed_sd_as_parameter: sd / line.slope.abs(),
            crossings: crossed,
            at_answer,
        }),
    })
}

/// The confirming pairs after the search's first `searched` probes, each PAIR_WIDENING times
/// wider than the last, until the line through them (and the two nearest searched probes)
/// tells its slope from the noise: the probes fitted, their line, and why the confirmation
/// stopped short if it did; or the pair to run next.
/// The last of the probes used (the search's and the pairs') comes before index `used`.
type Confirmed<'a> = (Vec<Probe>, Option<Line>, Option<&'a str>, usize);

fn confirm(
    s: &Search1,
    probes: &[Probe],
    searched: usize,
    estimate: f64,
    half: f64,
    grid: Grid,
) -> Result<Confirmed<'static>, Vec<Vec<f64>>> {
    let search = &probes[..searched];
    let mut half = half;
    let mut pairs = 0;
    // Why the confirmation stopped short, if it did (the answer is then not converged).
    let mut short: Option<&str> = None;
    let (fitted, line) = loop {
        // The searched probes nearest the estimate (four before any pair, two after), then
        // the pairs; each probe once.
        let mut fitted: Vec<Probe> = nearest(search, estimate, 4 - 2 * pairs.min(1));
        for p in &probes[searched..searched + 2 * pairs] {
            if !fitted.iter().any(|q| q.at == p.at) {
                fitted.push(p.clone());
            }
        }
        let points: Vec<(f64, f64)> = fitted.iter().flat_map(|p| p.points(0, 0)).collect();
        let line = fit_line(&points);
        let told = line.is_some_and(|l| l.slope.abs() > PAIR_TOLD_SE * l.slope_se());
        if (pairs > 0 && told) || pairs == MAX_PAIRS {
            break (fitted, line);
        }
        if (searched + 2 * pairs + 2) * s.seeds > s.max_runs {
            short = Some("the run limit (--max-runs) left no room for a confirming pair");
            break (fitted, line);
        }
        if pairs > 0 && half > PAIR_HALF_SPAN_RANGE * (s.hi - s.lo) {
            short = Some("no pair within a quarter of the range either side tells the slope");
            break (fitted, line);
        }
        let Some(pair) = fresh_pair(estimate, half, s, grid, &probes[..searched + 2 * pairs])
        else {
            short = Some("no fresh confirming pair fits in the range");
            break (fitted, line);
        };
        if probes.len() < searched + 2 * pairs + 2 {
            return Err(pair.iter().map(|&v| vec![v]).collect());
        }
        pairs += 1;
        half *= PAIR_WIDENING;
    };
    Ok((fitted, line, short, searched + 2 * pairs))
}

/// The next confirming pair: `half` either side of `estimate` (at most a quarter of the
/// range), moved
/// inside the range, on the grid, each value new (one already probed is moved a grid step at
/// a time, outward, or inward past the range's end); None when no such pair fits.
fn fresh_pair(
    estimate: f64,
    half: f64,
    s: &Search1,
    grid: Grid,
    done: &[Probe],
) -> Option<[f64; 2]> {
    let half = half.min(PAIR_HALF_SPAN_RANGE * (s.hi - s.lo));
    // (max then min: the bounds may cross by a rounding when the pair spans the range)
    let centre = estimate.max(s.lo + half).min(s.hi - half);
    let lo = free_value(
        grid.round(centre - half).clamp(s.lo, s.hi),
        -1.0,
        s,
        grid,
        done,
    )?;
    let hi = free_value(
        grid.round(centre + half).clamp(s.lo, s.hi),
        1.0,
        s,
        grid,
        done,
    )?;
    (lo < hi).then_some([lo, hi])
}

/// `v` (on the grid), or, when it was run already, the value a grid step at a time from it
/// in direction `out` (+1 or -1) that was not, or past the range's end the first one the
/// other way; None when neither lies in the range.
pub(super) fn free_value(v: f64, out: f64, s: &Search1, grid: Grid, done: &[Probe]) -> Option<f64> {
    let taken = |v: f64| done.iter().any(|p| p.at[0] == v);
    for dir in [out, -out] {
        let mut w = v;
        while taken(w) {
            w = grid.round(w + dir * grid.step());
        }
        if (s.lo..=s.hi).contains(&w) {
            return Some(w);
        }
    }
    None
}

/// The `k` probes nearest `x` (ties to the earlier).
fn nearest(probes: &[Probe], x: f64, k: usize) -> Vec<Probe> {
    let mut by: Vec<&Probe> = probes.iter().collect();
    by.sort_by(|p, q| (p.at[0] - x).abs().total_cmp(&(q.at[0] - x).abs()));
    by.into_iter().take(k).cloned().collect()
}

/// The line through the seed values of the `k` probes nearest `x`.
fn line_near(probes: &[Probe], x: f64, k: usize) -> Option<Line> {
    let pts: Vec<(f64, f64)> = nearest(probes, x, k)
        .iter()
        .flat_map(|p| p.points(0, 0).collect::<Vec<_>>())
        .collect();
    fit_line(&pts)
}

/// Sign changes of mean - target along the parameter.
fn crossings(probes: &[Probe], target: f64) -> usize {
    let mut by: Vec<&Probe> = probes.iter().collect();
    by.sort_by(|p, q| p.at[0].total_cmp(&q.at[0]));
    by.windows(2)
        .filter(|w| (w[0].mean(0) < target) != (w[1].mean(0) < target))
        .count()
}
