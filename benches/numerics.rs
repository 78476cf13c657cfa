//! The time columns of docs/numerics.md (issue 23, item 4): ours beside the crate on the
//! same inputs as `tests/numerics_vs_crates.rs`.
//!
//! * `eigen/ours` and `eigen/faer_alone`: every state matrix of the random-fin sample
//!   (`tests/numerics/state_matrices.rs`) through `coupling::stability::eigen::eigen` and through
//!   faer's `Mat::eigen` alone (the faer matrix built outside the timing).
//! * `dual/ours_dual8` and `dual/num_dual_svec8`: the strip-station kernel
//!   (`tests/numerics/dual_kernel.rs`) at 1000 inputs with 8 derivative directions.
//! * `bessel/ours_all_orders` and `bessel/puruspe_jn`: J_0 … J_N at the 48 arguments of
//!   `tests/numerics/bessel_reference.txt` (3033 values), ours in one backward recurrence
//!   per argument, puruspe one call per order.
//!
//! `cargo bench --bench numerics`; divide the medians by the counts printed first.

#[path = "../tests/numerics/bessel_reference.rs"]
mod bessel_reference;
// The kernel's read-out (value, derivatives) is the test's: only the timing is taken here.
#[allow(dead_code)]
#[path = "../tests/numerics/dual_kernel.rs"]
mod dual_kernel;
// The matrices' labels are the test's, and the campaign generator's test module is compiled
// here without its tests.
#[allow(dead_code, unused_imports)]
#[path = "../tests/numerics/state_matrices.rs"]
mod state_matrices;

use aerofin::aerodynamics::dual::Dual;
use aerofin::aerodynamics::lifting_surface::bessel::bessel_j_orders;
use aerofin::coupling::stability::eigen::eigen;
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use num_dual::DualSVec64;
use std::time::Duration;

fn eigen_solvers(c: &mut Criterion) {
    let matrices = state_matrices::state_matrices();
    let faer_matrices: Vec<faer::Mat<f64>> = matrices
        .iter()
        .map(|m| faer::Mat::from_fn(m.a.nrows(), m.a.ncols(), |i, j| m.a[(i, j)]))
        .collect();
    println!("eigen: {} state matrices per iteration", matrices.len());
    let mut g = c.benchmark_group("eigen");
    g.bench_function("ours", |b| {
        b.iter(|| {
            for m in &matrices {
                black_box(eigen(black_box(&m.a)).ok());
            }
        })
    });
    g.bench_function("faer_alone", |b| {
        b.iter(|| {
            for m in &faer_matrices {
                black_box(black_box(m).eigen().ok());
            }
        })
    });
    g.finish();
}

fn dual_numbers(c: &mut Criterion) {
    let inputs = dual_kernel::inputs(1000, 0x0023_0004_0000_0001);
    println!("dual: {} kernel evaluations per iteration", inputs.len());
    let mut g = c.benchmark_group("dual");
    g.bench_function("ours_dual8", |b| {
        b.iter(|| {
            for x in &inputs {
                black_box(dual_kernel::kernel::<Dual<8>>(black_box(x)));
            }
        })
    });
    g.bench_function("num_dual_svec8", |b| {
        b.iter(|| {
            for x in &inputs {
                black_box(dual_kernel::kernel::<DualSVec64<8>>(black_box(x)));
            }
        })
    });
    g.finish();
}

fn bessel(c: &mut Criterion) {
    let references = bessel_reference::references();
    let count: usize = references.iter().map(|r| r.values.len()).sum();
    println!(
        "bessel: {count} values at {} arguments per iteration",
        references.len()
    );
    let mut out = vec![0.0; references.iter().map(|r| r.values.len()).max().unwrap_or(0)];
    let mut g = c.benchmark_group("bessel");
    g.bench_function("ours_all_orders", |b| {
        b.iter(|| {
            for r in &references {
                let j = &mut out[..r.values.len()];
                bessel_j_orders(black_box(r.z), j);
                black_box(&j);
            }
        })
    });
    g.bench_function("puruspe_jn", |b| {
        b.iter(|| {
            for r in &references {
                for n in 0..r.values.len() {
                    black_box(puruspe::Jn(n as u32, black_box(r.z)));
                }
            }
        })
    });
    g.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
}

criterion_group! {
    name = benches;
    config = config();
    targets = eigen_solvers, dual_numbers, bessel
}
criterion_main!(benches);
