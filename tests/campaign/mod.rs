//! The random-fin campaign (issue 11) as a test tool: a seeded generator of valid fins and
//! flight conditions ([`generator`]), the stages a user runs on each ([`stages`]), and the
//! classification of every outcome by the type of its result or error ([`outcome`]).
//! Driven by `tests/fin_campaign.rs`.

pub mod generator;
pub mod outcome;
pub mod stages;

use outcome::Class;
use stages::{Report, STAGES};
use std::collections::BTreeMap;

/// Runs the samples of `seeds` on `threads` worker threads; the reports in seed order.
pub fn run(seeds: &[u64], threads: usize) -> Vec<Report> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let reports = std::sync::Mutex::new(Vec::with_capacity(seeds.len()));
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(&seed) = seeds.get(i) else { break };
                let r = stages::run(&generator::sample(seed));
                reports
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .push((i, r));
            });
        }
    });
    let mut r = reports.into_inner().unwrap_or_else(|e| e.into_inner());
    r.sort_by_key(|(i, _)| *i);
    r.into_iter().map(|(_, r)| r).collect()
}

/// The outcome table (class × stage counts) as text.
pub fn table(reports: &[Report]) -> String {
    let mut counts: BTreeMap<Class, [usize; 5]> = BTreeMap::new();
    for r in reports {
        for (k, c) in r.classes.iter().enumerate() {
            counts.entry(*c).or_default()[k] += 1;
        }
    }
    let mut s = format!("{:<44}", "class \\ stage");
    for st in STAGES {
        s += &format!(" {st:>9}");
    }
    s += "\n";
    for (c, n) in &counts {
        s += &format!("{:<44}", c.name());
        for v in n {
            s += &format!(" {v:>9}");
        }
        s += "\n";
    }
    let mut totals = [[0usize; 5]; 3];
    for r in reports {
        for (k, c) in r.classes.iter().enumerate() {
            let kind = if c.is_defect() {
                2
            } else if c.is_answer() {
                1
            } else {
                0
            };
            totals[kind][k] += 1;
        }
    }
    for (kind, row) in ["= results (and skipped)", "= answers", "= defects"]
        .iter()
        .zip(totals)
    {
        s += &format!("{kind:<44}");
        for v in row {
            s += &format!(" {v:>9}");
        }
        s += "\n";
    }
    s
}

/// The defects of `reports`: (seed, message) per defective stage.
pub fn defects(reports: &[Report]) -> Vec<(u64, String)> {
    reports
        .iter()
        .filter(|r| r.defects().next().is_some())
        .flat_map(|r| r.details.iter().map(move |d| (r.seed, d.clone())))
        .collect()
}
