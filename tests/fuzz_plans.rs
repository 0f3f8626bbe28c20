//! The fuzz harness's calibration target (issue 25): the one-field search driven by any
//! probe results (wild, flat, noisy, non-finite) over any range, target and run limit. No
//! input may panic; every probe it asks for lies in the range on its grid and is new to the
//! search, the run limit is kept, and an answer called converged is finite, inside the
//! range and inside its own 95% interval, its runs at the answer met. The same seeded cases
//! each time; `REPOSE_FUZZ_SECONDS=60 cargo test --release --test fuzz_plans -- --nocapture`
//! runs longer.

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use repose::calibrate::search::{self, Search1};
use repose::calibrate::{Probe, Step};

mod common;
use common::fuzzing::{fuzz, Seen};

/// A response: a base value and slope, a kink, a plateau, noise, and in one case in five
/// every `wild`-th value no number (a run whose result came out non-finite).
#[derive(Clone, Debug)]
struct Response {
    base: f64,
    slope: f64,
    knee: f64,
    plateau: f64,
    noise: f64,
    wild: u32,
}

fn response() -> impl Strategy<Value = Response> {
    (
        -1e3..1e3f64,
        prop_oneof![Just(0.0), -1e4..1e4f64, -1e-6..1e-6f64],
        0.0..1.0f64,
        0.0..1.0f64,
        prop_oneof![Just(0.0), 0.0..2.0f64, 0.0..1e3f64],
        prop_oneof![4 => Just(0u32), 1 => 1u32..5],
    )
        .prop_map(|(base, slope, knee, plateau, noise, wild)| Response {
            base,
            slope,
            knee,
            plateau,
            noise,
            wild,
        })
}

fn search_of() -> impl Strategy<Value = Search1> {
    (
        prop_oneof![-1e3..1e3f64, 1e-9..1e-3f64, 1e5..1e9f64],
        prop_oneof![1e-6..1.0f64, 1.0..1e6f64],
        -2e3..2e3f64,
        prop_oneof![Just(0.0), 0.0..10.0f64],
        2usize..6,
        0usize..120,
    )
        .prop_map(|(lo, width, target, target_var, seeds, extra)| Search1 {
            lo,
            hi: lo + width * lo.abs().max(1.0),
            target,
            target_var,
            seeds,
            max_runs: 4 * seeds + extra,
        })
}

/// The response's value at `x` (of `0..1` across the range) for seed `k` of probe `n`.
fn value(r: &Response, t: f64, n: usize, k: usize) -> f64 {
    if r.wild > 0 && ((n * 7 + k) as u32).is_multiple_of(r.wild) {
        return [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300][(n + k) % 4];
    }
    // A deterministic scatter, so that a case replays.
    let h = ((n * 31 + k * 17) as f64 * 0.618_034).fract() - 0.5;
    clean(r, t) + r.noise * h
}

/// The response's value at `t` without its noise.
fn clean(r: &Response, t: f64) -> f64 {
    r.base + r.slope * t.min(r.knee) + r.plateau * r.slope * (t - r.knee).max(0.0)
}

fn drive(s: &Search1, r: &Response) -> Result<Seen, TestCaseError> {
    let mut probes: Vec<Probe> = Vec::new();
    for _ in 0..200 {
        match search::step(s, &probes) {
            Step::Probe(points) => {
                for at in points {
                    let x = at[0];
                    prop_assert!(
                        x.is_finite() && s.lo <= x && x <= s.hi,
                        "probe {x} outside {}..{}",
                        s.lo,
                        s.hi
                    );
                    prop_assert!(
                        !probes.iter().any(|p| p.at[0] == x),
                        "probe {x} asked for twice"
                    );
                    let t = (x - s.lo) / (s.hi - s.lo);
                    let n = probes.len();
                    let values = (0..s.seeds).map(|k| value(r, t, n, k)).collect();
                    probes.push(Probe {
                        at,
                        values: vec![values],
                    });
                }
                prop_assert!(
                    probes.len() * s.seeds <= s.max_runs.max(2 * s.seeds),
                    "{} probes of {} seeds past the limit of {} runs",
                    probes.len(),
                    s.seeds,
                    s.max_runs
                );
            }
            Step::Done(a) => {
                if a.converged {
                    let (v, [lo, hi]) = (a.value[0], a.interval_95[0]);
                    prop_assert!(v.is_finite() && s.lo <= v && v <= s.hi, "answer {v}");
                    prop_assert!(lo <= v && v <= hi, "answer {v} outside [{lo}, {hi}]");
                    let line = a.line.as_ref().expect("one field reports its line");
                    prop_assert!(
                        line.at_answer.last().is_some_and(|c| c.met),
                        "converged without runs at the answer that met the target"
                    );
                }
                return Ok(Seen::Stepped);
            }
            Step::Unreachable(why) => {
                prop_assert!(!why.is_empty());
                return Ok(Seen::Refused);
            }
        }
    }
    Err(TestCaseError::fail("the search asked for probes 200 times"))
}

#[test]
fn fuzz_calibration_searches() {
    fuzz(
        "calibration-search",
        1.0,
        (search_of(), response(), -0.2..1.2f64),
        |(s, r, share)| {
            // A target most often within the response's reach: a share of its rise.
            let end = clean(&r, 1.0);
            let target = r.base + share * (end - r.base);
            let s = Search1 {
                target: if target.is_finite() { target } else { s.target },
                ..s
            };
            drive(&s, &r)
        },
    );
}
