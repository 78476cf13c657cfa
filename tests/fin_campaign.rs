//! Random-fin campaign (issue 11): seeded valid fins, from magnesium to steel, tapered and
//! swept, 6 × 6 to 24 × 60 elements and 2–16 modes, at M 1.2–5, α 0–5° and q up to
//! 150 kPa (see `campaign/generator.rs`), each through `modes`, `steady`, `flutter`, a short
//! `simulate` and the FMU's C ABI (`campaign/stages.rs`). Every outcome is classified by the
//! type of its result or error (`campaign/outcome.rs`): results, answers (typed physics or
//! definition errors naming their cause) and defects (numerical failures, non-finite values,
//! panics, FMU/API mismatches). The tests fail on any defect, naming its seed.
//!
//! * `bounded_campaign` (in the test command): [`BOUNDED_SAMPLES`] samples, 78 s on this
//!   2-core machine alone (the regression sample alone 127 s; the binary in the test
//!   command, beside the fuzz build, 259 s);
//!   `AEROFIN_CAMPAIGN_SAMPLES`, `AEROFIN_CAMPAIGN_SEED` and `AEROFIN_CAMPAIGN_THREADS`
//!   override the count, the first seed and the worker threads.
//! * `long_campaign` (ignored): [`LONG_SAMPLES`] samples from another first seed, run once
//!   for the record:
//!   `cargo test --release --test fin_campaign long_campaign -- --ignored --nocapture`.
//! * `regression_seeds_sample` (in the test command) and `regression_seeds_all` (ignored):
//!   the samples that failed before the fixes of issue 11 (`campaign/regression_seeds.txt`).
//!
//! Each prints the outcome table (class × stage) and the wall time.
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

mod campaign;
mod common;

use std::time::Instant;

/// Samples of the bounded campaign.
const BOUNDED_SAMPLES: u64 = 400;
/// First seed of the bounded campaign.
const BOUNDED_SEED: u64 = 0x0011_0000_0000_0000;
/// Samples and first seed of the long campaign.
const LONG_SAMPLES: u64 = 5000;
const LONG_SEED: u64 = 0x0011_0001_0000_0000;

/// Every seed whose sample failed before the fixes of issue 11, with the stage and defect
/// class it had (`campaign/regression_seeds.txt`).
const REGRESSION_SEEDS: &str = include_str!("campaign/regression_seeds.txt");

/// The regression seeds and their pre-fix classes.
fn regression_seeds() -> Vec<(u64, String)> {
    REGRESSION_SEEDS
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let (seed, class) = l.split_once(' ').unwrap_or((l, ""));
            let seed = u64::from_str_radix(seed.trim_start_matches("0x"), 16)
                .unwrap_or_else(|e| panic!("regression seed {seed}: {e}"));
            (seed, class.to_string())
        })
        .collect()
}

fn env_u64(name: &str) -> Option<u64> {
    let v = std::env::var(name).ok()?;
    match v.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16).ok(),
        None => v.parse().ok(),
    }
}

fn threads() -> usize {
    env_u64("AEROFIN_CAMPAIGN_THREADS")
        .map(|t| t as usize)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Runs the seeds, prints the table and the defects, and fails on any defect.
fn campaign(name: &str, seeds: &[u64]) {
    // Build and load the library before the clock starts.
    common::fmu();
    let started = Instant::now();
    let reports = campaign::run(seeds, threads());
    let wall = started.elapsed().as_secs_f64();
    let slowest = reports
        .iter()
        .max_by(|a, b| a.seconds.total_cmp(&b.seconds))
        .map_or((0, 0.0), |r| (r.seed, r.seconds));
    eprintln!(
        "\n{name}: {} samples (seeds {:#x}..), {} threads, wall time {wall:.1} s, slowest sample {:#x} {:.2} s\n{}",
        reports.len(),
        seeds.first().copied().unwrap_or(0),
        threads(),
        slowest.0,
        slowest.1,
        campaign::table(&reports)
    );
    let defects = campaign::defects(&reports);
    for (seed, d) in &defects {
        eprintln!("seed {seed:#x}: {d}");
    }
    assert!(
        defects.is_empty(),
        "{name}: {} defects (first: seed {:#x}: {})",
        defects.len(),
        defects[0].0,
        defects[0].1
    );
}

#[test]
fn bounded_campaign() {
    let n = env_u64("AEROFIN_CAMPAIGN_SAMPLES").unwrap_or(BOUNDED_SAMPLES);
    let first = env_u64("AEROFIN_CAMPAIGN_SEED").unwrap_or(BOUNDED_SEED);
    let seeds: Vec<u64> = (0..n).map(|k| first.wrapping_add(k)).collect();
    campaign("bounded campaign", &seeds);
}

/// Samples whose flutter sweep reaches a limit of the method (here a detached shock of the
/// deflected fin) above a flutter crossing: the search answers with the crossing and ends
/// its sweep there (`FlutterResult::sweep_limit`), and the FMU's flutter outputs, whose
/// search stops at the crossing, equal it bit for bit. (Before, the search failed with the
/// limit while the FMU answered: five FMU/API mismatches of the bounded and regression
/// samples.)
#[test]
fn a_limit_above_the_crossing_ends_the_sweep() {
    let seeds = [
        0x0011_0000_0000_0107,
        0x0011_0000_0000_0164,
        0x0011_0001_0000_0205,
        0x0011_0001_0000_071d,
        0x0011_0001_0000_0fa4,
    ];
    common::fmu();
    let reports = campaign::run(&seeds, threads());
    assert!(
        campaign::defects(&reports).is_empty(),
        "{:?}",
        campaign::defects(&reports)
    );
    for r in &reports {
        assert_eq!(
            r.classes[2],
            campaign::outcome::Class::FlutterCrossing,
            "{:#x}",
            r.seed
        );
        assert_eq!(r.classes[4], campaign::outcome::Class::Ok, "{:#x}", r.seed);
    }
}

#[test]
#[ignore = "long: 5000 samples, 12 minutes on two cores"]
fn long_campaign() {
    let n = env_u64("AEROFIN_CAMPAIGN_SAMPLES").unwrap_or(LONG_SAMPLES);
    let first = env_u64("AEROFIN_CAMPAIGN_SEED").unwrap_or(LONG_SEED);
    let seeds: Vec<u64> = (0..n).map(|k| first.wrapping_add(k)).collect();
    campaign("long campaign", &seeds);
}

/// The regression seeds outside the bounded campaign's range (which runs the others): every
/// one found during the fixes or whose defect was not the eigenvalue iteration's, and every
/// tenth of those (1 594 of the 1 823: the QR iteration without exceptional shifts of
/// issue 11).
#[test]
fn regression_seeds_sample() {
    let bounded = BOUNDED_SEED..BOUNDED_SEED + BOUNDED_SAMPLES;
    let mut eigen = 0;
    let seeds: Vec<u64> = regression_seeds()
        .into_iter()
        .filter(|(seed, _)| !bounded.contains(seed))
        .filter(|(_, class)| {
            if class.contains("Eigenvalues") && !class.contains("during the fixes") {
                eigen += 1;
                eigen % 10 == 1
            } else {
                true
            }
        })
        .map(|(seed, _)| seed)
        .collect();
    campaign("regression seeds (sample)", &seeds);
}

#[test]
#[ignore = "1 823 samples, about 10 minutes on two cores"]
fn regression_seeds_all() {
    let seeds: Vec<u64> = regression_seeds().into_iter().map(|(s, _)| s).collect();
    campaign("regression seeds (all)", &seeds);
}
