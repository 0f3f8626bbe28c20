//! One angle estimate of a variant against the reference's: its seed mean and sample sd,
//! the error of the mean and its standard error, independent or paired (`SeKind`), and
//! what the seed count can detect.
//!
//! Independent: two sets of heaps, se = sqrt(sd_ref^2 / N_ref + sd^2 / N). Paired: the
//! variant's seed-s value is a measurement of the reference's seed-s heap (or that very
//! heap again), so the seed-to-seed spread of the heaps is common to both and cancels: the
//! error is the mean of the per-seed differences d_s = variant_s - reference_s and its se
//! is the sample sd of d over sqrt(N). Differences that are all exactly 0 give se 0 (not
//! 0/0: nothing divides by the sd), and an error of 0 is within any multiple of it.

use serde::Serialize;

use super::analysis::ACCURATE_WITHIN_SE;
use super::SeKind;

/// Mean and sample sd of one estimate over a variant's seeds, and its error against the
/// reference (deg).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Estimate {
    pub mean: f64,
    pub sd: f64,
    /// Independent: mean - the reference's mean; paired: the mean of the per-seed
    /// differences (the same while every seed has both).
    pub error: f64,
    /// Independent: sqrt(sd_ref^2 / N_ref + sd^2 / N); paired: sd(differences) / sqrt(N).
    pub standard_error: f64,
    /// The smallest bias these seed counts detect (two standard errors).
    pub detectable: f64,
    /// Seeds per variant (with as many for the reference) that would detect 0.5 deg.
    pub seeds_for_half_degree: f64,
}

/// Mean and sample sd (NaN for an empty list; the sd NaN for one value).
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        f64::NAN
    };
    (m, sd)
}

/// Seeds that make two standard errors 0.5 deg, for a per-seed variance `var` of the
/// compared quantity (se = sqrt(var / N)); rounded up, but not past a whole number that
/// rounding error only grazed, and at least 2; NaN where the variance is unknown.
fn seeds_for_half_degree(var: f64) -> f64 {
    if var.is_nan() {
        return f64::NAN;
    }
    let seeds = (ACCURATE_WITHIN_SE * var.sqrt() / 0.5).powi(2);
    (seeds - 1e-9).ceil().max(2.0)
}

/// One estimate of a variant against the reference's values, the two sets independent.
pub fn estimate(values: &[f64], reference: &[f64]) -> Estimate {
    let (m, sd) = mean_sd(values);
    let (mr, sdr) = mean_sd(reference);
    let (n, nr) = (values.len() as f64, reference.len() as f64);
    let se = (sdr * sdr / nr + sd * sd / n).sqrt();
    Estimate {
        mean: m,
        sd,
        error: m - mr,
        standard_error: se,
        detectable: ACCURATE_WITHIN_SE * se,
        // Equal seed counts N on both sides: 2 sqrt(sd_ref^2 + sd^2) / sqrt(N) = 0.5 deg.
        seeds_for_half_degree: seeds_for_half_degree(sdr * sdr + sd * sd),
    }
}

/// One estimate of a variant against the reference's values, paired by seed: `values` and
/// `reference` as (seed, value); the differences over the seeds both have. Mean and sd are
/// the variant's own over all its values.
pub fn paired_estimate(values: &[(u64, f64)], reference: &[(u64, f64)]) -> Estimate {
    let own: Vec<f64> = values.iter().map(|&(_, v)| v).collect();
    let (m, sd) = mean_sd(&own);
    let diffs: Vec<f64> = values
        .iter()
        .filter_map(|&(seed, v)| {
            let (_, r) = reference.iter().find(|&&(s, _)| s == seed)?;
            Some(v - r)
        })
        .collect();
    let (error, sd_diff) = mean_sd(&diffs);
    let se = sd_diff / (diffs.len() as f64).sqrt();
    Estimate {
        mean: m,
        sd,
        error,
        standard_error: se,
        detectable: ACCURATE_WITHIN_SE * se,
        seeds_for_half_degree: seeds_for_half_degree(sd_diff * sd_diff),
    }
}

/// The estimate of `kind` from (seed, value) lists.
pub fn estimate_of(kind: SeKind, values: &[(u64, f64)], reference: &[(u64, f64)]) -> Estimate {
    match kind {
        SeKind::Paired => paired_estimate(values, reference),
        SeKind::Independent => {
            let plain = |v: &[(u64, f64)]| v.iter().map(|&(_, x)| x).collect::<Vec<f64>>();
            estimate(&plain(values), &plain(reference))
        }
    }
}
