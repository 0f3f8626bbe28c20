//! The statistics of `repose tradeoff` against hand-computed values: independent and
//! paired standard errors, the verdicts, the Pareto front.

use repose::tradeoff::analysis::{estimate, paired_estimate, verdict, Health, Verdict};
use repose::tradeoff::pareto;

/// Reference 40, 41, 42 (mean 41, sd 1): a variant shifted by 3 has error 3 with standard
/// error sqrt(1/3 + 1/3) = 0.8165, beyond two of them: biased; shifted by 0.5, accurate.
#[test]
fn errors_and_verdicts_from_the_seed_spread() {
    let r = [40.0, 41.0, 42.0];
    let far = estimate(&[43.0, 44.0, 45.0], &r);
    assert!((far.error - 3.0).abs() < 1e-12);
    assert!((far.standard_error - (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
    assert!((far.detectable - 2.0 * (2.0f64 / 3.0).sqrt()).abs() < 1e-12);
    // 0.5 deg at two standard errors: N = (2 sqrt(1 + 1) / 0.5)^2 = 32.
    assert_eq!(far.seeds_for_half_degree, 32.0);
    let near = estimate(&[40.5, 41.5, 42.5], &r);
    let same = estimate(&r, &r);
    let fine = Health {
        peak_overlap_ratio: 0.01,
        ..Health::default()
    };
    let with = |f: fn(&mut Health)| {
        let mut h = fine;
        f(&mut h);
        h
    };
    assert_eq!(verdict(&[far, same], &fine), Verdict::Biased);
    assert_eq!(verdict(&[near, same], &fine), Verdict::Accurate);
    assert_eq!(verdict(&[near, far], &fine), Verdict::Biased);
    // A drum's one estimate (the dynamic angle) decides alone.
    assert_eq!(verdict(&[near], &fine), Verdict::Accurate);
    assert_eq!(verdict(&[far], &fine), Verdict::Biased);
    let stopped = with(|h| h.runs_failed = true);
    assert_eq!(verdict(&[near, same], &stopped), Verdict::Failed);
    let overlap = with(|h| h.peak_overlap_ratio = 0.06);
    assert_eq!(verdict(&[near, same], &overlap), Verdict::Failed);
    // Energy gained or a particle through a wall fails it, whatever the angles; not knowing
    // (an older result.json) does not.
    let gain = with(|h| h.energy_gain = Some(true));
    assert_eq!(verdict(&[near, same], &gain), Verdict::Failed);
    assert_eq!(gain.failure().as_deref(), Some("mechanical energy rose"));
    let lost = with(|h| h.lost_through_walls = Some(2));
    assert_eq!(verdict(&[near, same], &lost), Verdict::Failed);
    assert_eq!(
        lost.failure().as_deref(),
        Some("2 particles lost through a wall")
    );
    let known_clean = with(|h| {
        h.energy_gain = Some(false);
        h.lost_through_walls = Some(0);
    });
    assert_eq!(verdict(&[near, same], &known_clean), Verdict::Accurate);
    assert_eq!(fine.failure(), None);
}

/// Made-up (cost, error) points: the front keeps those nothing beats on both cost and
/// |error| (a sign does not help), cheapest first, ties kept, non-finite points out.
#[test]
fn pareto_front_of_made_up_points() {
    let points = [
        (10.0, 0.0),     // 0: the most accurate: on it
        (5.0, -0.5),     // 1: cheaper, |error| 0.5: on it
        (5.0, 0.7),      // 2: as cheap as 1, further off: dominated
        (2.0, 0.5),      // 3: cheaper than 1 at the same |error|: dominates 1
        (1.0, 3.0),      // 4: the cheapest: on it
        (20.0, 0.1),     // 5: dearer than 0 and further off: dominated
        (1.0, 3.0),      // 6: equal to 4: both on it
        (f64::NAN, 0.0), // 7: no cost: never on it
        (0.5, f64::NAN), // 8: no error: never on it, dominates nothing
        (3.0, -0.2),     // 9: between 3 and 0: on it
    ];
    assert_eq!(pareto::front(&points), vec![4, 6, 3, 9, 0]);
    assert_eq!(pareto::front(&[]), Vec::<usize>::new());
    assert_eq!(pareto::front(&[(1.0, -2.0)]), vec![0]);
}

/// Paired by seed: reference 40, 41, 42 and a variant 0.1, 0.3, 0.2 above it seed by seed
/// (given in another order): the differences have mean 0.2 and sd 0.1, so the error is
/// 0.2 +- 0.1 / sqrt 3 = 0.0577, biased; the independent formula would see 0.2 +- 0.82 and
/// call it accurate. The seed spread of the heaps cancels in the pairing.
#[test]
fn paired_errors_from_the_per_seed_differences() {
    let r = [(1, 40.0), (2, 41.0), (3, 42.0)];
    let v = [(3, 42.2), (1, 40.1), (2, 41.3)];
    let p = paired_estimate(&v, &r);
    assert!((p.mean - 41.2).abs() < 1e-12, "{p:?}");
    assert!((p.sd - 1.11f64.sqrt()).abs() < 1e-12, "{p:?}");
    assert!((p.error - 0.2).abs() < 1e-12, "{p:?}");
    assert!(
        (p.standard_error - 0.1 / 3f64.sqrt()).abs() < 1e-12,
        "{p:?}"
    );
    assert!((p.detectable - 0.2 / 3f64.sqrt()).abs() < 1e-12, "{p:?}");
    // 0.5 deg at two standard errors of the differences: N = (2 * 0.1 / 0.5)^2 = 0.16 -> 2.
    assert_eq!(p.seeds_for_half_degree, 2.0);
    let plain: Vec<f64> = v.iter().map(|x| x.1).collect();
    let i = estimate(&plain, &r.map(|x| x.1));
    assert!((i.error - 0.2).abs() < 1e-12);
    assert!(i.standard_error > 0.8, "{i:?}");
    let same = estimate(&[40.0, 41.0, 42.0], &[40.0, 41.0, 42.0]);
    let fine = Health::default();
    assert_eq!(verdict(&[p, same], &fine), Verdict::Biased);
    assert_eq!(verdict(&[i, same], &fine), Verdict::Accurate);

    // Only the seeds both have pair: seed 2 missing from the variant.
    let gap = paired_estimate(&[(1, 40.5), (3, 42.1)], &r);
    assert!((gap.error - 0.3).abs() < 1e-12, "{gap:?}");
    assert!((gap.standard_error - 0.2).abs() < 1e-12, "{gap:?}");
}

/// The same heaps to the bit (the skin, a re-measure at the reference's settings): every
/// difference 0, so error 0 with a paired standard error of exactly 0, everything finite
/// (no 0/0), and the verdict accurate; one seed moved by 0.01 deg is within its own noise.
#[test]
fn paired_differences_all_zero_are_accurate_not_nan() {
    let r = [(1, 40.25), (2, 41.5), (3, 39.75), (4, 42.0), (5, 40.0)];
    let z = paired_estimate(&r, &r);
    assert_eq!(z.error, 0.0);
    assert_eq!(z.standard_error, 0.0);
    assert_eq!(z.detectable, 0.0);
    assert_eq!(z.seeds_for_half_degree, 2.0);
    for x in [z.mean, z.sd, z.error, z.standard_error, z.detectable] {
        assert!(x.is_finite(), "{z:?}");
    }
    let fine = Health::default();
    assert_eq!(verdict(&[z, z], &fine), Verdict::Accurate);
    let mut moved = r;
    moved[2].1 += 0.01;
    let m = paired_estimate(&moved, &r);
    assert!((m.error - 0.002).abs() < 1e-12, "{m:?}");
    // sd of (0, 0, 0.01, 0, 0) = 0.01 / sqrt 5; over sqrt 5: 0.002, the error: within two.
    assert!((m.standard_error - 0.002).abs() < 1e-12, "{m:?}");
    assert_eq!(verdict(&[m, z], &fine), Verdict::Accurate);
    // No seed in common: unknown, not 0.
    let none = paired_estimate(&[(9, 40.0)], &r);
    assert!(
        none.error.is_nan() && none.standard_error.is_nan(),
        "{none:?}"
    );
}
