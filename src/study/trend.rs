//! What the study says a swept parameter does, and the verdict on our points: the swept
//! fields the study has findings on ([`Field`], classified once from a parameter's scene
//! path), the trend it reports for each ([`Expect`]), the points of a one-parameter sweep
//! ([`Point`]) and whether they show that trend ([`verdict`]) against the noise.

use super::results::SweepResults;
use super::tables::table1_frictions;
use crate::sweep;

/// A swept scene field the study reports on (docs/procedure.md 3), from its `--set` path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// `materials.<m>.youngs_modulus_pa`.
    YoungsModulus,
    /// `materials.<m>.restitution`.
    Restitution,
    /// `materials.<m>.sliding_friction`.
    SlidingFriction,
    /// `materials.<m>.rolling_friction`.
    RollingFriction,
    /// A field of `base` (its diameter).
    Base,
    /// A field the study has no finding on.
    Other,
}

impl Field {
    /// The field a parameter's path names.
    pub fn of(path: &str) -> Field {
        if path.starts_with("materials.") {
            match path.rsplit('.').next() {
                Some("youngs_modulus_pa") => return Field::YoungsModulus,
                Some("restitution") => return Field::Restitution,
                Some("sliding_friction") => return Field::SlidingFriction,
                Some("rolling_friction") => return Field::RollingFriction,
                _ => {}
            }
        }
        if path.starts_with("base.") {
            Field::Base
        } else {
            Field::Other
        }
    }

    /// The study's trend along the field (docs/procedure.md 3).
    pub fn expectation(self) -> Option<Expect> {
        match self {
            Field::YoungsModulus | Field::Base => Some(Expect::None),
            Field::Restitution => Some(Expect::Falls(3.0)),
            Field::SlidingFriction => Some(Expect::Rises(40.0)),
            Field::RollingFriction => Some(Expect::Plateau(7.0)),
            Field::Other => None,
        }
    }

    /// The field spans decades: charted on a log axis.
    pub fn log_axis(self) -> bool {
        self == Field::YoungsModulus
    }

    /// The study's eq. 13 at `x` along this field, the other friction at Table 1.
    pub fn eq13_at(self, x: f64) -> f64 {
        let (mu_s, mu_r) = table1_frictions();
        match self {
            Field::SlidingFriction => super::fit::STUDY.eval(x, mu_r),
            Field::RollingFriction => super::fit::STUDY.eval(mu_s, x),
            _ => super::fit::STUDY.eval(mu_s, mu_r),
        }
    }
}

/// What the study says a parameter does, for the verdict.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expect {
    /// No significant effect.
    None,
    /// Falls, by under this many degrees.
    Falls(f64),
    /// Rises (mu_s: nearly doubles, to about this angle at the largest value).
    Rises(f64),
    /// Rises, then stops rising above this value.
    Plateau(f64),
}

impl From<crate::sweep::Trend> for Expect {
    fn from(t: crate::sweep::Trend) -> Expect {
        use crate::sweep::Trend;
        match t {
            Trend::None => Expect::None,
            Trend::FallsUnderDeg(d) => Expect::Falls(d),
            Trend::RisesToDeg(a) => Expect::Rises(a),
            Trend::PlateauAbove(x) => Expect::Plateau(x),
        }
    }
}

/// One point of a 1-D sweep: the value and its seeds' results.
#[derive(Clone, Debug)]
pub struct Point {
    pub x: f64,
    pub angles: Vec<f64>,
    pub profiles: Vec<f64>,
    pub azimuth_spreads: Vec<f64>,
    pub kept: Vec<f64>,
}

impl Point {
    pub fn mean(&self) -> f64 {
        mean(&self.angles)
    }
    /// Sample standard deviation over the seeds (0 for one seed).
    pub fn sd(&self) -> f64 {
        sd(&self.angles)
    }
}

/// Mean over the seeds (NaN for none): `measure::mean_spread`, as the azimuths use.
pub fn mean(v: &[f64]) -> f64 {
    crate::measure::mean_spread(v).map_or(f64::NAN, |m| m.0)
}

/// Sample standard deviation over the seeds (0 for one or none).
pub fn sd(v: &[f64]) -> f64 {
    crate::measure::mean_spread(v).map_or(0.0, |m| m.1)
}

/// The points of the one-parameter sweep `s` (done runs with an angle), sorted by value.
pub fn points_1d(s: &SweepResults) -> Vec<Point> {
    let mut pts: Vec<Point> = Vec::new();
    for (values, r) in s.done() {
        let (Some(x), Some(a)) = (values[0], r.angle_deg) else {
            continue;
        };
        let i = match pts.iter().position(|p| p.x == x) {
            Some(i) => i,
            None => {
                pts.push(Point {
                    x,
                    angles: vec![],
                    profiles: vec![],
                    azimuth_spreads: vec![],
                    kept: vec![],
                });
                pts.len() - 1
            }
        };
        let p = &mut pts[i];
        p.angles.push(a);
        p.profiles.extend(r.angle_profile_deg);
        p.azimuth_spreads.extend(r.angle_spread_deg);
        p.kept.extend(r.particles_final.map(|n| n as f64));
    }
    pts.sort_by(|a, b| a.x.partial_cmp(&b.x).unwrap());
    pts
}

/// The noise a change must clear: the pooled seed spread where there are several seeds,
/// else the mean spread over azimuths, and never under 1 deg (the seed spread measured on
/// the default heap is 1.2 deg).
pub fn noise(points: &[Point]) -> f64 {
    let seed_sds: Vec<f64> = points
        .iter()
        .filter(|p| p.angles.len() > 1)
        .map(|p| p.sd())
        .collect();
    let az: Vec<f64> = points
        .iter()
        .flat_map(|p| p.azimuth_spreads.iter().copied())
        .collect();
    let base = if !seed_sds.is_empty() {
        (seed_sds.iter().map(|s| s * s).sum::<f64>() / seed_sds.len() as f64).sqrt()
    } else {
        mean(&az)
    };
    if base.is_finite() {
        base.max(1.0)
    } else {
        1.0
    }
}

/// A value in a chart's unit, to 12 significant digits (3e8 Pa x 1e-9 is 0.3 GPa, not
/// 0.30000000000000004).
pub fn shown(v: f64) -> String {
    sweep::toml_number(format!("{v:.11e}").parse().unwrap_or(v))
}

/// The numbers every verdict reads: the noise, the means and their ends, the range shown.
struct Summary<'a> {
    points: &'a [Point],
    noise: f64,
    means: Vec<f64>,
    first: f64,
    last: f64,
    x0: String,
    x1: String,
}

/// The verdict line for a finding: (reproduced?, text with our numbers).
pub fn verdict(expect: Expect, points: &[Point], x_label: &str) -> (bool, String) {
    let means: Vec<f64> = points.iter().map(|p| p.mean()).collect();
    let s = Summary {
        points,
        noise: noise(points),
        first: means[0],
        last: means[means.len() - 1],
        means,
        x0: shown(points[0].x),
        x1: shown(points[points.len() - 1].x),
    };
    match expect {
        Expect::None => no_effect(&s, x_label),
        Expect::Falls(limit) => falls(&s, limit),
        Expect::Rises(target) => rises(&s, target),
        Expect::Plateau(above) => plateau(&s, above),
    }
}

fn no_effect(s: &Summary, x_label: &str) -> (bool, String) {
    let (lo, hi) = s
        .means
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &m| {
            (a.min(m), b.max(m))
        });
    let (n, x0, x1) = (s.noise, &s.x0, &s.x1);
    let ok = hi - lo <= 2.0 * n;
    (
        ok,
        format!(
            "the mean angle stays within {lo:.1}-{hi:.1} deg over {x_label} {x0}-{x1} (range {:.1} deg against a noise of {n:.1} deg): {}",
            hi - lo,
            if ok { "no significant effect, as the study" } else { "a real effect, unlike the study" }
        ),
    )
}

fn falls(s: &Summary, limit: f64) -> (bool, String) {
    let (n, ms, first, last, x0, x1) = (s.noise, &s.means, s.first, s.last, &s.x0, &s.x1);
    let d = last - first;
    let ok = d < 0.0 && -d < limit;
    let how = if d >= 0.0 {
        format!("it rises by {d:.1} deg")
    } else if -d < limit {
        format!("it falls by {:.1} deg, under {limit} deg", -d)
    } else {
        format!("it falls by {:.1} deg, more than {limit} deg", -d)
    };
    let sig = if d.abs() <= 2.0 * n {
        " (within twice the noise, "
    } else {
        " (beyond twice the noise, "
    };
    // Where it changes most: the largest step between neighbouring values.
    let k = (1..ms.len())
        .max_by(|&a, &b| {
            (ms[a] - ms[a - 1])
                .abs()
                .partial_cmp(&(ms[b] - ms[b - 1]).abs())
                .unwrap()
        })
        .unwrap_or(1);
    (
        ok,
        format!(
            "from {first:.1} deg at {x0} to {last:.1} deg at {x1}: {how}{sig}{n:.1} deg); the largest step is {:+.1} deg, from {} to {}",
            ms[k] - ms[k - 1],
            shown(s.points[k - 1].x),
            shown(s.points[k].x)
        ),
    )
}

fn rises(s: &Summary, target: f64) -> (bool, String) {
    let (first, last, x0, x1) = (s.first, s.last, &s.x0, &s.x1);
    let mu_s = table1_frictions().0;
    let i_ref = s
        .points
        .iter()
        .position(|p| (p.x - mu_s).abs() < 1e-9)
        .unwrap_or(0);
    let ratio = last / first;
    let ok = last - first > 2.0 * s.noise;
    (
        ok,
        format!(
            "from {first:.1} deg at {x0} to {last:.1} deg at {x1} (x{ratio:.2}; {:.1} deg at Table 1's {}); the study: about {target} deg at {x1}. {}",
            s.means[i_ref],
            shown(s.points[i_ref].x),
            if ok { "The rise is reproduced" } else { "No significant rise" }
        ),
    )
}

fn plateau(s: &Summary, above: f64) -> (bool, String) {
    let (n, ms, x0) = (s.noise, &s.means, &s.x0);
    let k = s
        .points
        .iter()
        .enumerate()
        .min_by(|a, b| {
            (a.1.x - above)
                .abs()
                .partial_cmp(&(b.1.x - above).abs())
                .unwrap()
        })
        .map(|(i, _)| i)
        .unwrap();
    let rise = ms[k] - s.first;
    let after = ms[k..].iter().fold(f64::NEG_INFINITY, |a, &m| a.max(m)) - ms[k];
    let ok = rise > 2.0 * n && after <= 2.0 * n;
    (
        ok,
        format!(
            "rises by {rise:.1} deg from {x0} to {} and {} beyond (noise {n:.1} deg): {}",
            shown(s.points[k].x),
            if after < 0.05 {
                "not at all".to_string()
            } else {
                format!("by at most {after:.1} deg")
            },
            if ok {
                "rises, then levels off, as the study"
            } else {
                "not the study's shape"
            }
        ),
    )
}
