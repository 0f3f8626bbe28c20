//! The search on two parameters against two targets: three probes about the ranges' centre
//! give a plane for each target, then each step goes where the planes through the latest
//! probes meet the targets (Newton's step, held inside the ranges), until a probe meets both
//! targets within the seed noise. The answer is that probe moved by one more Newton step,
//! its uncertainty the seed noise carried through the planes' slopes (J^-1 S J^-T, S the
//! pooled seed covariance of the two targets over the seeds; the slopes' own uncertainty is
//! left out, docs/calibrate.md).

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

use super::fit::t95;
use super::probe::{pooled_cov, pooled_var, Grid, Probe};
use super::search::{Answer, Step, WITHIN_NOISE_SE};

/// The planes are fitted through this many of the latest probes.
const PLANE_PROBES: usize = 4;
/// Steps in a row held at the ranges' edge before the targets are called out of reach.
const EDGE_STEPS: usize = 3;

/// Two parameters against two targets.
#[derive(Clone, Debug)]
pub struct Search2 {
    pub lo: [f64; 2],
    pub hi: [f64; 2],
    pub target: [f64; 2],
    pub target_var: [f64; 2],
    pub seeds: usize,
    pub max_runs: usize,
}

/// Each target's plane, value = g0 + j . (x - x0), through the probes' seed means.
struct Planes {
    x0: Vector2<f64>,
    g0: Vector2<f64>,
    j: Matrix2<f64>,
}

fn at(p: &Probe) -> Vector2<f64> {
    Vector2::new(p.at[0], p.at[1])
}

/// Least-squares planes through `probes` (at least 3, not on one line), about the last.
fn planes(probes: &[Probe]) -> Option<Planes> {
    let x0 = at(probes.last()?);
    let mut g0 = Vector2::zeros();
    let mut j = Matrix2::zeros();
    for t in 0..2 {
        let (mut ata, mut atb) = (Matrix3::<f64>::zeros(), Vector3::<f64>::zeros());
        for p in probes {
            let d = at(p) - x0;
            let row = Vector3::new(1.0, d.x, d.y);
            ata += row * row.transpose();
            atb += row * p.mean(t);
        }
        let c = ata.try_inverse()? * atb;
        g0[t] = c[0];
        j[(t, 0)] = c[1];
        j[(t, 1)] = c[2];
    }
    (j.determinant().abs() > 0.0).then_some(Planes { x0, g0, j })
}

/// Whether probe `p` meets both targets within the seed noise.
fn meets(s: &Search2, p: &Probe) -> bool {
    (0..2).all(|t| (p.mean(t) - s.target[t]).abs() <= WITHIN_NOISE_SE * p.se(t))
}

/// What to run next, or the answer, from the probes so far (in the order they were run).
pub fn step(s: &Search2, probes: &[Probe]) -> Step {
    let grids = [Grid::of(s.lo[0], s.hi[0]), Grid::of(s.lo[1], s.hi[1])];
    let on_grid = |v: Vector2<f64>| {
        (0..2)
            .map(|i| grids[i].round(v[i]).clamp(s.lo[i], s.hi[i]))
            .collect::<Vec<f64>>()
    };
    let lo = Vector2::new(s.lo[0], s.lo[1]);
    let hi = Vector2::new(s.hi[0], s.hi[1]);
    let centre = (lo + hi) / 2.0;
    let h = (hi - lo) / 4.0;
    if probes.len() < 3 {
        return Step::Probe(vec![
            on_grid(centre),
            on_grid(centre + Vector2::new(h.x, 0.0)),
            on_grid(centre + Vector2::new(0.0, h.y)),
        ]);
    }
    let mut k = 3;
    let mut at_edge = 0;
    loop {
        let done = &probes[..k];
        if let Some(m) = done.iter().rposition(|p| meets(s, p)) {
            // The probe that met the targets was picked for its noise; the answer is read
            // off a fresh probe at its Newton step instead.
            let Some((c, _)) = newton_at(s, done, m) else {
                return answer(
                    s,
                    done,
                    m,
                    "the probes near the answer do not span a plane",
                    false,
                );
            };
            let c = on_grid(c);
            let met = "a probe met both targets within the seed noise";
            if (k + 1) * s.seeds > s.max_runs {
                let why = format!(
                    "{met}; the run limit (--max-runs) left no room for a fresh probe at its step"
                );
                return answer(s, done, m, &why, false);
            }
            if done.iter().any(|p| p.at == c) {
                let why = format!("{met}; its step lands on a probe already run (no fresh one)");
                return answer(s, done, m, &why, false);
            }
            return match probes.get(k) {
                None => Step::Probe(vec![c]),
                Some(_) => answer(
                    s,
                    &probes[..=k],
                    k,
                    &format!("{met}, and a fresh one at its step"),
                    true,
                ),
            };
        }
        let best = best(s, done);
        if (k + 1) * s.seeds > s.max_runs {
            return answer(
                s,
                done,
                best,
                "the run limit (--max-runs) was reached",
                false,
            );
        }
        let from = done.len().saturating_sub(PLANE_PROBES);
        let Some(pl) = planes(&done[from..]) else {
            return answer(s, done, best, "the last probes do not span a plane", false);
        };
        let Some(inv) = pl.j.try_inverse() else {
            return answer(
                s,
                done,
                best,
                "the targets do not depend on the parameters independently",
                false,
            );
        };
        let target = Vector2::new(s.target[0], s.target[1]);
        let newton = pl.x0 + inv * (target - pl.g0);
        let inside = (0..2).all(|i| (s.lo[i]..=s.hi[i]).contains(&newton[i]));
        at_edge = if inside { 0 } else { at_edge + 1 };
        if at_edge >= EDGE_STEPS {
            return Step::Unreachable(format!(
                "{EDGE_STEPS} steps in a row went past the ranges' edge: the targets are \
                 not met together inside the ranges (the nearest probe: {:?} gave {:.3} and {:.3})",
                probes[best].at,
                probes[best].mean(0),
                probes[best].mean(1)
            ));
        }
        let next = on_grid(newton);
        if done.iter().any(|p| p.at == next) {
            return answer(
                s,
                done,
                best,
                "the next step lands on a probe already run",
                false,
            );
        }
        let Some(_) = probes.get(k) else {
            return Step::Probe(vec![next]);
        };
        k += 1;
    }
}

/// The probe nearest both targets, in seed standard errors.
fn best(s: &Search2, probes: &[Probe]) -> usize {
    let miss = |p: &Probe| {
        (0..2)
            .map(|t| ((p.mean(t) - s.target[t]) / p.se(t)).powi(2))
            .sum::<f64>()
    };
    (0..probes.len())
        .min_by(|&a, &b| miss(&probes[a]).total_cmp(&miss(&probes[b])))
        .unwrap_or(0)
}

/// One Newton step from probe `m` on the planes through it and its nearest probes (near in
/// units of each range, so that neither field's unit decides): where the planes meet the
/// targets, and the planes' inverse slopes.
fn newton_at(s: &Search2, probes: &[Probe], m: usize) -> Option<(Vector2<f64>, Matrix2<f64>)> {
    let here = at(&probes[m]);
    let scale = Vector2::new(s.hi[0] - s.lo[0], s.hi[1] - s.lo[1]);
    let dist = |p: &Probe| (at(p) - here).component_div(&scale).norm();
    let mut near: Vec<&Probe> = probes.iter().filter(|p| p.at != probes[m].at).collect();
    near.sort_by(|p, q| dist(p).total_cmp(&dist(q)));
    let mut fit: Vec<Probe> = near
        .into_iter()
        .take(PLANE_PROBES - 1)
        .rev()
        .cloned()
        .collect();
    fit.push(probes[m].clone());
    let inv = planes(&fit)?.j.try_inverse()?;
    let mean = Vector2::new(probes[m].mean(0), probes[m].mean(1));
    Some((
        here + inv * (Vector2::new(s.target[0], s.target[1]) - mean),
        inv,
    ))
}

/// The answer at probe `m`: one Newton step from it ([`newton_at`]), and the seed noise
/// carried through the planes' inverse slopes.
fn answer(s: &Search2, probes: &[Probe], m: usize, stop: &str, met: bool) -> Step {
    let Some((value, inv)) = newton_at(s, probes, m) else {
        return Step::Unreachable("the probes near the answer do not span a plane, or the targets do not depend on the parameters independently".into());
    };
    let seeds = s.seeds as f64;
    // The two targets are read off the same runs: their seed noise is correlated.
    let c01 = pooled_cov(probes, 0, 1) / seeds;
    let noise = Matrix2::new(
        pooled_var(probes, 0) / seeds + s.target_var[0],
        c01,
        c01,
        pooled_var(probes, 1) / seeds + s.target_var[1],
    );
    let cov = inv * noise * inv.transpose();
    let dof = probes.len() * (s.seeds - 1);
    let t = t95(dof);
    let u: Vec<f64> = (0..2).map(|i| cov[(i, i)].sqrt()).collect();
    let inside = (0..2).all(|i| (s.lo[i]..=s.hi[i]).contains(&value[i]));
    Step::Done(Answer {
        value: vec![value.x, value.y],
        interval_95: (0..2)
            .map(|i| [value[i] - t * u[i], value[i] + t * u[i]])
            .collect(),
        standard_uncertainty: u,
        converged: met && inside,
        stop: if inside {
            stop.to_string()
        } else {
            format!("{stop}; the answer lies outside the ranges")
        },
        covariance: vec![[cov[(0, 0)], cov[(0, 1)]], [cov[(1, 0)], cov[(1, 1)]]],
        line: None,
    })
}
