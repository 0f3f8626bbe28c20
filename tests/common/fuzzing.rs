//! The fuzz harness's runner (proptest), shared by tests/fuzz.rs (scenes, overrides,
//! pictures, checkpoints) and tests/fuzz_plans.rs (calibration searches): seeded rounds of
//! cases, the count of what each case came to.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use proptest::strategy::Strategy;
use proptest::test_runner::{
    Config, RngAlgorithm, TestCaseError, TestCaseResult, TestRng, TestRunner,
};

/// Cases of each target in one round; the suite runs one round.
pub const CASES: u32 = 500;
/// Run `test` on `strategy`'s cases: one round of [`CASES`], or rounds until
/// `REPOSE_FUZZ_SECONDS` / `share` seconds pass. Each round has its own seed, so a failure
/// names the round that found it.
pub fn fuzz<S: Strategy>(
    name: &str,
    share: f64,
    strategy: S,
    test: impl Fn(S::Value) -> Result<Seen, TestCaseError>,
) {
    let seen: [AtomicUsize; 3] = Default::default();
    let test = |v: S::Value| -> TestCaseResult {
        seen[test(v)? as usize].fetch_add(1, Ordering::Relaxed);
        Ok(())
    };
    let budget_s: Option<f64> = std::env::var("REPOSE_FUZZ_SECONDS")
        .ok()
        .map(|s| s.parse::<f64>().expect("REPOSE_FUZZ_SECONDS: seconds") * share);
    let start = Instant::now();
    let mut round: u64 = 0;
    loop {
        let mut seed = [0u8; 32];
        seed[..8].copy_from_slice(&round.to_le_bytes());
        for (i, b) in name.bytes().enumerate().take(24) {
            seed[8 + i] = b;
        }
        let config = Config {
            cases: CASES,
            failure_persistence: None,
            max_shrink_iters: 2000,
            ..Config::default()
        };
        let mut runner =
            TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed));
        if let Err(e) = runner.run(&strategy, test) {
            panic!("fuzz {name}, round {round}: {e}");
        }
        round += 1;
        match budget_s {
            Some(b) if start.elapsed().as_secs_f64() < b => {}
            _ => break,
        }
    }
    let [refused, read, stepped] = seen.map(|n| n.into_inner());
    eprintln!(
        "fuzz {name}: {} cases, no panic, {:.1} s ({refused} refused with a message, {} \
         read or accepted, {stepped} of those stepped)",
        round * CASES as u64,
        start.elapsed().as_secs_f64(),
        read + stepped
    );
}

/// What a case came to.
#[derive(Clone, Copy)]
pub enum Seen {
    /// Refused, with a message.
    Refused = 0,
    /// Read, or accepted by the validator and `repose check`.
    Read = 1,
    /// Accepted, built into a solver (or restored into one) and stepped.
    Stepped = 2,
}
