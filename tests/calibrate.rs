//! The calibration's search, on responses of known root with seeded Gaussian seed noise:
//! the 95% interval holds the root as often as it claims (within the trials' own scatter),
//! the target out of reach and a flat response are said so, the run limit is kept; the
//! two-field search meets two targets; the question is refused where it has no one answer.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use repose::calibrate::fit::{fit_line, fit_quadratic, t95};
use repose::calibrate::plane::{self, Search2};
use repose::calibrate::probe::Grid;
use repose::calibrate::search::{self, Search1};
use repose::calibrate::{Calibration, Probe, Step, Target, Varied};

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let (u, v): (f64, f64) = (rng.gen_range(1e-12..1.0), rng.gen());
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// The study's sliding-friction curve of the default heap (docs/study/data/sliding-friction.csv,
/// seed means): steep, then a plateau.
fn paper_curve(x: f64) -> f64 {
    let (xs, ms) = (
        [0.1, 0.2, 0.35, 0.5, 0.75, 1.0],
        [21.3, 32.1, 40.96, 42.5, 42.95, 42.8],
    );
    let k = xs.windows(2).position(|w| x <= w[1]).unwrap_or(4);
    ms[k] + (ms[k + 1] - ms[k]) * (x - xs[k]) / (xs[k + 1] - xs[k])
}

/// How a probe's seeds scatter about the response.
#[derive(Clone, Copy, Debug)]
enum Noise {
    /// Each run's own Gaussian noise.
    Independent,
    /// Seed k's fill carries the same offset into every probe (0.5 sd: +0.45, -0.55,
    /// +0.15 for seeds 1-3), as the same seeds run at every probe could; the rest is each
    /// run's own noise (total sd 1).
    SharedSeed,
}

/// Run the one-field search on `f` with seed sd `sd`; the answer and the runs it took.
fn search1(
    f: &dyn Fn(f64) -> f64,
    s: &Search1,
    sd: f64,
    rng: &mut ChaCha8Rng,
) -> (Step, Vec<Probe>) {
    search1_with(f, s, sd, Noise::Independent, rng)
}

fn search1_with(
    f: &dyn Fn(f64) -> f64,
    s: &Search1,
    sd: f64,
    noise: Noise,
    rng: &mut ChaCha8Rng,
) -> (Step, Vec<Probe>) {
    let mut probes = Vec::new();
    loop {
        match search::step(s, &probes) {
            Step::Probe(points) => {
                for at in points {
                    let values = (0..s.seeds)
                        .map(|k| {
                            let e = match noise {
                                Noise::Independent => gauss(rng),
                                Noise::SharedSeed => {
                                    0.5 * [0.9, -1.1, 0.3][k % 3] + 0.87 * gauss(rng)
                                }
                            };
                            f(at[0]) + sd * e
                        })
                        .collect();
                    probes.push(Probe {
                        at,
                        values: vec![values],
                    });
                }
            }
            done => return (done, probes),
        }
    }
}

fn s1(lo: f64, hi: f64, target: f64) -> Search1 {
    Search1 {
        lo,
        hi,
        target,
        target_var: 0.0,
        seeds: 3,
        max_runs: 60,
    }
}

/// A steep rise into a plateau, as the tiny heap's angle over sliding friction (21 deg at
/// 0.1, 45 at 0.3, 47 beyond): the knee a straight line through a wide pair cuts across.
fn knee_curve(x: f64) -> f64 {
    47.0 - 26.0 * (-(x - 0.1) / 0.08).exp()
}

/// Where the increasing `f` meets `target` in 0.1..1, by bisection.
fn root_of(f: &dyn Fn(f64) -> f64, target: f64) -> f64 {
    let (mut a, mut b) = (0.1, 1.0);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if f(m) < target {
            a = m
        } else {
            b = m
        }
    }
    0.5 * (a + b)
}

/// Over 300 calibrations each, on a straight response, the paper's curve (steep part and
/// knee) and a steep rise into a plateau (the tiny heap's), the converged answers' 95%
/// interval holds the root at least 89% of the time (at a true 95%, 300 trials scatter by
/// 1.3%; the search's adaptive probes cost a few percent, docs/calibrate.md), at least 9 in
/// 10 converge, none lies over 8 of its standard uncertainties from the root (a Gaussian
/// 8 sigma; an interval fitted to probes a grid step apart was 500 times too narrow), the
/// error's rms is within 1.6 of the mean reported uncertainty, and 9 in 10 calibrations
/// take at most 18 probes (54 runs at 3 seeds, under the default limit of 60); with the
/// seeds' noise independent and with a shared offset per seed.
/// An interval from the seed noise alone, from the searched probes alone, or read off the
/// line through the confirming pair without runs at the answer (coverage 0.11-0.7 at the
/// knee, issue 25) fails the first.
#[test]
fn the_95_percent_interval_holds_the_root_as_often_as_it_says() {
    let linear = |x: f64| 20.0 + 25.0 * x;
    // (name, response, target, seed sd)
    type Case<'a> = (&'a str, &'a dyn Fn(f64) -> f64, f64, f64);
    let cases: [Case; 7] = [
        ("linear", &linear, 30.0, 1.0),
        // 35 deg on the paper's curve: between 0.2 (32.1) and 0.35 (40.96); 39 nearer the knee.
        ("paper", &paper_curve, 35.0, 1.0),
        ("paper", &paper_curve, 39.0, 1.0),
        ("knee", &knee_curve, 30.0, 0.5),
        ("knee", &knee_curve, 40.0, 0.5),
        ("knee", &knee_curve, 44.0, 0.5),
        ("knee", &knee_curve, 45.0, 0.5),
    ];
    for ((name, f, target, sd), noise) in cases
        .iter()
        .flat_map(|c| [(*c, Noise::Independent), (*c, Noise::SharedSeed)])
    {
        let root = root_of(f, target);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut held, mut sq, mut u_sum, mut counts, mut multi) = (0, 0.0, 0.0, Vec::new(), 0);
        let (mut converged, mut worst_z) = (0, 0.0f64);
        let trials = 300;
        for _ in 0..trials {
            let (step, probes) = search1_with(f, &s1(0.1, 1.0, target), sd, noise, &mut rng);
            let Step::Done(a) = step else {
                panic!("{name} {target}: no answer: {step:?}")
            };
            counts.push(probes.len());
            multi += usize::from(a.line.as_ref().unwrap().crossings >= 5);
            if !a.converged {
                continue;
            }
            converged += 1;
            let [lo, hi] = a.interval_95[0];
            held += usize::from(lo <= root && root <= hi);
            worst_z = worst_z.max(((a.value[0] - root) / a.standard_uncertainty[0]).abs());
            sq += (a.value[0] - root).powi(2);
            u_sum += a.standard_uncertainty[0];
        }
        counts.sort();
        let p90 = counts[trials * 9 / 10];
        let coverage = held as f64 / converged as f64;
        let rms = (sq / converged as f64).sqrt();
        let u_mean = u_sum / converged as f64;
        eprintln!(
            "{name} {target} ({noise:?}): {converged} of {trials} converged, coverage {coverage:.3}, worst {worst_z:.1} u off, rms {rms:.5}, mean u {u_mean:.5}, 9 in 10 within {p90} probes, {multi} crossing the target 5 times or more"
        );
        assert!(
            worst_z <= 8.0,
            "{name} {target} ({noise:?}): a converged answer {worst_z:.1} of its u off the root"
        );
        assert!(
            coverage >= 0.89,
            "{name} {target} ({noise:?}): the 95% interval held the root {coverage:.3} of the time"
        );
        assert!(
            converged * 10 >= trials * 9,
            "{name} {target} ({noise:?}): only {converged} of {trials} converged"
        );
        assert!(
            rms <= 1.6 * u_mean,
            "{name} {target}: rms error {rms:.5} against mean u {u_mean:.5}"
        );
        assert!(
            p90 <= 18,
            "{name} {target}: 1 in 10 calibrations took over {p90} probes"
        );
    }
}

#[test]
fn a_target_outside_the_ranges_reach_is_said_so_with_both_ends() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (step, probes) = search1(&paper_curve, &s1(0.1, 1.0, 50.0), 0.5, &mut rng);
    let Step::Unreachable(why) = step else {
        panic!("{step:?}")
    };
    assert_eq!(probes.len(), 2, "only the ends are run");
    assert!(why.contains("target 50 is not between them"), "{why}");
}

#[test]
fn the_run_limit_is_kept_and_the_answer_then_is_not_called_converged() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let s = Search1 {
        max_runs: 15,
        ..s1(0.1, 1.0, 35.0)
    };
    // Little noise: the bracket would shrink for many probes.
    let (step, probes) = search1(&paper_curve, &s, 0.05, &mut rng);
    let Step::Done(a) = step else {
        panic!("{step:?}")
    };
    assert!(probes.len() * 3 <= 15, "{} probes", probes.len());
    assert!(!a.converged);
    assert!(a.stop.contains("--max-runs"), "{}", a.stop);
}

/// A target met on a plateau (the angle rises 0.7 deg over the last 0.7 of the range, under
/// the noise of one probe, sd 2 deg a seed): the end of the range may fall under the target
/// by its noise (then it is out of reach, said so); where the search answers, it is called
/// converged only when its 95% interval holds the root, and otherwise says why. At least half
/// the 20 calibrations answer.
#[test]
fn a_target_on_a_plateau_is_not_called_converged() {
    let plateau = |x: f64| {
        if x < 0.3 {
            30.0 + 40.0 * x
        } else {
            42.0 + (x - 0.3)
        }
    };
    let mut answered = 0;
    for seed in 0..20 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        match search1(&plateau, &s1(0.1, 1.0, 42.2), 2.0, &mut rng).0 {
            Step::Done(a) => {
                answered += 1;
                // Converged only where its interval holds the root (0.5); otherwise it says
                // why (no told slope, no pair that tells it, crossings again and again).
                let [lo, hi] = a.interval_95[0];
                if a.converged {
                    assert!(lo <= 0.5 && 0.5 <= hi, "seed {seed}: {a:?}");
                } else {
                    assert!(a.stop.contains("; "), "seed {seed}: {}", a.stop);
                }
            }
            Step::Unreachable(why) => assert!(why.contains("not between them"), "{why}"),
            s => panic!("{s:?}"),
        }
    }
    assert!(answered >= 10, "{answered} of 20 answered");
}

/// The bracket an answer reports is the narrowest the probes give: its ends two probes either
/// side of the target, no probe between them (issue 25: with --max-runs 12 a calibration
/// reported the range's ends while a probe inside put the crossing below it).
#[test]
fn the_reported_bracket_is_the_narrowest_the_probes_give() {
    for (max_runs, seed) in [12, 30, 60]
        .into_iter()
        .flat_map(|m| (0..20).map(move |s| (m, s)))
    {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let s = Search1 {
            max_runs,
            ..s1(0.1, 1.0, 35.0)
        };
        let (step, probes) = search1(&paper_curve, &s, 1.0, &mut rng);
        let Step::Done(a) = step else { continue };
        let [lo, hi] = a.line.as_ref().unwrap().bracket;
        let mean_at = |x: f64| probes.iter().find(|p| p.at[0] == x).map(|p| p.mean(0));
        let (ml, mh) = (mean_at(lo).unwrap(), mean_at(hi).unwrap());
        assert!(
            (ml < 35.0) != (mh < 35.0),
            "{max_runs}/{seed}: [{lo}, {hi}]: {ml} {mh}"
        );
        assert!(
            !probes.iter().any(|p| p.at[0] > lo && p.at[0] < hi),
            "{max_runs}/{seed}: a probe inside the reported bracket [{lo}, {hi}]"
        );
    }
}

/// Two fields against two targets: targets met by a known pair, both 95% intervals holding
/// it in at least 340 of 400 calibrations (two independent 95% intervals hold together 90%
/// of the time, 360 +- 6; this search gives 362), in at most 14 probes.
#[test]
fn two_fields_meet_two_targets() {
    let f = |a: f64, b: f64| [30.0 + 20.0 * a + 5.0 * b, 100.0 - 10.0 * a + 40.0 * b];
    let root = [0.35, 0.6];
    let t = f(root[0], root[1]);
    let s = Search2 {
        lo: [0.1, 0.1],
        hi: [1.0, 1.0],
        target: t,
        target_var: [0.0, 0.0],
        seeds: 3,
        max_runs: 60,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut held, mut most) = (0, 0);
    for _ in 0..400 {
        let mut probes: Vec<Probe> = Vec::new();
        let a = loop {
            match plane::step(&s, &probes) {
                Step::Probe(points) => {
                    for at in points {
                        let v = f(at[0], at[1]);
                        let values = (0..2)
                            .map(|k| (0..3).map(|_| v[k] + gauss(&mut rng)).collect())
                            .collect();
                        probes.push(Probe { at, values });
                    }
                }
                Step::Done(a) => break a,
                s => panic!("{s:?}"),
            }
        };
        most = most.max(probes.len());
        held += usize::from(
            (0..2).all(|i| a.interval_95[i][0] <= root[i] && root[i] <= a.interval_95[i][1]),
        );
    }
    eprintln!("two fields: both intervals held the root {held} of 400 times, within {most} probes");
    assert!(
        held >= 340,
        "both intervals held the root {held} of 400 times"
    );
    assert!(most <= 14, "{most} probes");
}

fn question(vary: usize, targets: usize) -> Calibration {
    Calibration {
        scene: "tests/data/tiny-heap.toml".into(),
        sets: vec![],
        vary: (0..vary)
            .map(|i| Varied {
                path: format!("materials.particle.f{i}"),
                also: Vec::new(),
                lo: 0.1,
                hi: 1.0,
            })
            .collect(),
        targets: (0..targets)
            .map(|i| Target {
                field: ["angle_deg", "particles_final"][i].into(),
                value: 1.0,
                var: 0.0,
                from: "given".into(),
                scene: None,
            })
            .collect(),
        seeds: vec![1, 2, 3],
        max_runs: 60,
        pictures: false,
    }
}

#[test]
fn a_question_without_one_answer_is_refused_with_the_reason() {
    let err = |c: &Calibration| format!("{:#}", c.check().unwrap_err());
    assert!(err(&question(2, 1)).contains("every point of a curve meets it"));
    assert!(err(&question(1, 2)).contains("met together only by chance"));
    let mut c = question(1, 1);
    c.seeds = vec![1];
    assert!(err(&c).contains("at least 2 seeds"));
    c.seeds = vec![1, 1, 2];
    assert!(err(&c).contains("at least 2 seeds"));
    let mut c = question(1, 1);
    c.max_runs = 11;
    assert!(err(&c).contains("at least 4 probes of 3 seeds (12 runs)"));
    let mut c = question(1, 1);
    c.vary[0].hi = 0.1;
    assert!(err(&c).contains("LO < HI"));
    assert!(question(1, 1).check().is_ok() && question(2, 2).check().is_ok());
    // Issue 25: a target no number of result.json, an angle past (0, 90): refused here,
    // before any run (they were refused after the first probes' runs).
    let mut c = question(1, 1);
    c.targets[0].field = "angle_dg".into();
    assert!(err(&c).contains("not a number of result.json a calibration can aim at"));
    for deg in [0.0, 90.0, 95.0, -5.0] {
        let mut c = question(1, 1);
        c.targets[0].value = deg;
        assert!(err(&c).contains("between 0 and 90 deg"), "{deg}");
    }
}

#[test]
fn probe_values_lie_on_a_short_grid_and_the_line_inverts_exactly() {
    assert_eq!(Grid::of(0.1, 1.0).round(0.26171875), 0.2617);
    assert_eq!(Grid::of(0.1, 1.0).step(), 1e-4);
    // 1e8..1e9: the decade 1e8, its thousandth 1e5.
    assert_eq!(Grid::of(1e8, 1e9).round(314_159_265.0), 314_200_000.0);
    let line = fit_line(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0), (3.0, 7.0)]).unwrap();
    let (x, u) = line.inverse(4.0, 0.0).unwrap();
    assert!((x - 1.5).abs() < 1e-12 && u.abs() < 1e-12, "{x} {u}");
    // With a target variance only: u = sd / slope.
    let (_, u) = line.inverse(4.0, 0.25).unwrap();
    assert!((u - 0.25).abs() < 1e-12, "{u}");
    assert!((t95(2) - 4.302_652_7).abs() < 1e-6, "{}", t95(2));
    assert!((t95(100_000) - 1.959_98).abs() < 1e-4);
}

proptest::proptest! {
    // Seeded (the same cases every run) and nothing persisted.
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 2000,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(14),
        ..proptest::prelude::ProptestConfig::default()
    })]
    /// Any response (noise, plateaus, jumps, values far apart), any range and target: the
    /// search ends within its run limit, never probes outside the range, and never panics
    /// (a pair wider than the range once did).
    #[test]
    fn any_response_ends_inside_its_range_and_run_limit(
        lo in -1e3f64..1e3,
        width in 1e-6f64..1e4,
        target in -50f64..50.0,
        scale in 0f64..100.0,
        noise in 0f64..20.0,
        jump in -50f64..50.0,
        seed in 0u64..1000,
        max_runs in 12usize..90,
    ) {
        let hi = lo + width;
        let f = move |x: f64| scale * (x - lo) / width + if x > lo + width / 2.0 { jump } else { 0.0 };
        let s = Search1 { lo, hi, target, target_var: 0.0, seeds: 3, max_runs };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (_, probes) = search1(&f, &s, noise, &mut rng);
        proptest::prop_assert!(probes.len() * 3 <= max_runs.max(6), "{} probes", probes.len());
        for (i, p) in probes.iter().enumerate() {
            proptest::prop_assert!((lo..=hi).contains(&p.at[0]), "{} outside {lo}..{hi}", p.at[0]);
            // Every probe is new: a value run twice would count its runs twice.
            proptest::prop_assert!(probes[..i].iter().all(|q| q.at != p.at), "{} run twice", p.at[0]);
        }
    }

    /// The same of the two-field search on any affine response with noise.
    #[test]
    fn any_plane_ends_inside_its_ranges_and_run_limit(
        lo in proptest::array::uniform2(-1e3f64..1e3),
        width in proptest::array::uniform2(1e-6f64..1e4),
        target in proptest::array::uniform2(-50f64..50.0),
        j in proptest::array::uniform4(-100f64..100.0),
        noise in 0f64..20.0,
        seed in 0u64..1000,
        max_runs in 12usize..90,
    ) {
        let hi = [lo[0] + width[0], lo[1] + width[1]];
        let s = Search2 { lo, hi, target, target_var: [0.0; 2], seeds: 3, max_runs };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut probes: Vec<Probe> = Vec::new();
        while let Step::Probe(points) = plane::step(&s, &probes) {
            for at in points {
                let u = [(at[0] - lo[0]) / width[0], (at[1] - lo[1]) / width[1]];
                let v = [j[0] * u[0] + j[1] * u[1], j[2] * u[0] + j[3] * u[1]];
                let values = (0..2).map(|k| (0..3).map(|_| v[k] + noise * gauss(&mut rng)).collect()).collect();
                probes.push(Probe { at, values });
            }
            proptest::prop_assert!(probes.len() * 3 <= max_runs.max(9), "{} probes", probes.len());
        }
        for (k, p) in probes.iter().enumerate() {
            for i in 0..2 {
                proptest::prop_assert!((lo[i]..=hi[i]).contains(&p.at[i]), "{:?} outside", p.at);
            }
            proptest::prop_assert!(probes[..k].iter().all(|q| q.at != p.at), "{:?} run twice", p.at);
        }
    }
}

/// The local curve the answer is read from: an exact parabola's coefficients and the root
/// nearest its centre come back (a root picked from the far branch, or a slope taken at the
/// centre instead of the root, would miss), and its uncertainty grows with the scatter.
#[test]
fn the_local_quadratic_meets_the_target_where_the_curve_does() {
    // y = 40 + 30 (x - 0.3) - 200 (x - 0.3)^2 meets 41 at x - 0.3 = 0.0349 and 0.1151.
    let f = |x: f64| 40.0 + 30.0 * (x - 0.3) - 200.0 * (x - 0.3).powi(2);
    let xs = [0.2, 0.25, 0.3, 0.35, 0.4];
    let exact: Vec<(f64, f64)> = xs.iter().flat_map(|&x| [(x, f(x)), (x, f(x))]).collect();
    let q = fit_quadratic(&exact, 0.3).unwrap();
    for (got, want) in q.coef.iter().zip([40.0, 30.0, -200.0]) {
        assert!((got - want).abs() < 1e-9, "{:?}", q.coef);
    }
    let d = (30.0 - (900.0f64 - 800.0).sqrt()) / 400.0;
    let (x, u) = q.root_near(41.0, 0.0).unwrap();
    assert!((x - 0.3 - d).abs() < 1e-9, "root {x}, want {}", 0.3 + d);
    assert!(u < 1e-6, "an exact curve's root is exact: u {u}");
    let noisy: Vec<(f64, f64)> = xs
        .iter()
        .flat_map(|&x| [(x, f(x) + 0.3), (x, f(x) - 0.3)])
        .collect();
    let (xn, un) = fit_quadratic(&noisy, 0.3)
        .unwrap()
        .root_near(41.0, 0.0)
        .unwrap();
    // The scatter 0.3 over a slope of 30 - 400 d = 16: about 0.3 / 16 / sqrt(n) in x.
    assert!((xn - x).abs() < 1e-9 && un > 0.003 && un < 0.03, "u {un}");
    assert!(
        fit_quadratic(&exact[..4], 0.3).is_none(),
        "two x values make no curve"
    );
}
