//! One probe of a calibration: the varied parameters' values and, for each target, the
//! values its seeds' runs gave; and the grid probe values are rounded to (so that a run's
//! folder name stays short and a resumed calibration lands on the same runs).

use serde::{Deserialize, Serialize};

/// The runs of one point of the parameter space, one per seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    /// The varied parameters' values, in `--vary` order.
    pub at: Vec<f64>,
    /// For each target (in `--target` order), each seed's value (in seed order).
    pub values: Vec<Vec<f64>>,
}

impl Probe {
    /// The seed mean of target `t`.
    pub fn mean(&self, t: usize) -> f64 {
        let v = &self.values[t];
        v.iter().sum::<f64>() / v.len() as f64
    }

    /// The sample variance (n - 1) of target `t` over the seeds (NaN for one seed).
    pub fn var(&self, t: usize) -> f64 {
        let v = &self.values[t];
        let m = self.mean(t);
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() as f64 - 1.0)
    }

    /// The standard error of the seed mean of target `t`.
    pub fn se(&self, t: usize) -> f64 {
        (self.var(t) / self.values[t].len() as f64).sqrt()
    }

    /// Each seed's value of target `t` as (value of parameter `p`, value) points.
    pub fn points(&self, p: usize, t: usize) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.values[t].iter().map(move |&y| (self.at[p], y))
    }
}

/// The pooled seed variance of target `t` over `probes` (each probe's sample variance
/// weighted by its n - 1).
pub fn pooled_var(probes: &[Probe], t: usize) -> f64 {
    pooled_cov(probes, t, t)
}

/// The pooled seed covariance of targets `t` and `u` over `probes` (two targets read off
/// the same runs share their noise).
pub fn pooled_cov(probes: &[Probe], t: usize, u: usize) -> f64 {
    let (mut ss, mut dof) = (0.0, 0.0);
    for p in probes {
        let n = p.values[t].len();
        if n > 1 {
            let (mt, mu) = (p.mean(t), p.mean(u));
            ss += (0..n)
                .map(|j| (p.values[t][j] - mt) * (p.values[u][j] - mu))
                .sum::<f64>();
            dof += (n - 1) as f64;
        }
    }
    ss / dof
}

/// The grid of a range: probe values are rounded to a thousandth of the range's decade
/// (0.0001 for 0.1..1, 1e5 for 1e8..1e9), so that they print short and exactly.
#[derive(Clone, Copy, Debug)]
pub struct Grid {
    decimals: i32,
}

impl Grid {
    pub fn of(lo: f64, hi: f64) -> Grid {
        let decade = (hi - lo).abs().log10().floor() as i32;
        Grid {
            decimals: 3 - decade,
        }
    }

    /// The grid's spacing.
    pub fn step(&self) -> f64 {
        10f64.powi(-self.decimals)
    }

    /// `x` on the grid, as the shortest decimal that reads back to it.
    pub fn round(&self, x: f64) -> f64 {
        if self.decimals >= 0 {
            format!("{:.*}", self.decimals as usize, x)
                .parse()
                .unwrap_or(x)
        } else {
            let s = self.step();
            (x / s).round() * s
        }
    }
}
