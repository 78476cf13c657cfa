//! The README's flutter envelope as a user runs it (`cargo bench -p aerofin-cli --bench
//! envelope`): `aerofin envelope --mach 1.5:3.5:0.5 --alpha 0,2,4` on the embedded ATM
//! wing, the whole process (modes, one lifting-surface correction per Mach number, the 15
//! flutter searches on the available cores), and one `aerofin flutter` at M 2.51, α 0.5°
//! for scale. Wall time: the sizing figure of a rig (issue 14: the envelope ≤ 2 s on two
//! cores).

use criterion::{criterion_group, criterion_main, Criterion};
use std::process::Command;
use std::time::Duration;

fn run(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_aerofin"))
        .args(args)
        .output()
        .expect("aerofin runs");
    assert!(
        out.status.success(),
        "aerofin {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn envelope(c: &mut Criterion) {
    let mut group = c.benchmark_group("cli");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(15));
    group.bench_function(
        "aerofin envelope --mach 1.5:3.5:0.5 --alpha 0,2,4 (15 points, all cores)",
        |b| b.iter(|| run(&["envelope", "--mach", "1.5:3.5:0.5", "--alpha", "0,2,4"])),
    );
    group.bench_function("aerofin flutter --mach 2.51 --alpha 0.5", |b| {
        b.iter(|| run(&["flutter", "--mach", "2.51", "--alpha", "0.5"]))
    });
    group.finish();
}

criterion_group!(benches, envelope);
criterion_main!(benches);
