//! The crate-versus-ours measurements of docs/numerics.md (issue 23, item 4): the accuracy,
//! failure and allocation columns of its table; the time columns are
//! `cargo bench --bench numerics`.
//!
//! * Eigen-solver: `coupling::stability::eigen::eigen` (balancing, faer's real Schur form and
//!   eigenvectors, the residual check with its inverse-iteration and Rayleigh-quotient
//!   repairs) beside faer's `Mat::eigen` alone, on the random-fin campaign's state matrices
//!   (`numerics/state_matrices.rs`).
//! * Dual numbers: `aerodynamics::dual::Dual<8>` beside num-dual's `DualSVec64<8>` on one
//!   strip station's shock–expansion and piston formulas (`numerics/dual_kernel.rs`).
//! * Bessel functions: `lifting_surface::bessel::bessel_j_orders` beside puruspe's `Jn`,
//!   against mpmath at every order the Mach box takes (`numerics/bessel_reference.txt`).
//!
//! Each test prints its numbers (`-- --nocapture`) and fails where ours loses what the
//! module documentation claims for it.
//!
//! `cargo test --release --test numerics_vs_crates -- --nocapture --test-threads 1`

#[path = "numerics/bessel_reference.rs"]
mod bessel_reference;
#[path = "numerics/dual_kernel.rs"]
mod dual_kernel;
#[path = "numerics/eigen_reference.rs"]
mod eigen_reference;
#[path = "numerics/state_matrices.rs"]
mod state_matrices;

use aerofin::aerodynamics::dual::Dual;
use aerofin::aerodynamics::lifting_surface::bessel::bessel_j_orders;
use aerofin::coupling::stability::eigen::{balance, eigen, RESIDUAL_THRESHOLD};
use nalgebra::{Complex, DMatrix};
use num_dual::DualSVec64;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts the allocations of the calling thread.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

/// Allocations of this thread so far.
fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

/// ‖M v − λ v‖₂ / (‖M‖_F ‖v‖₂).
fn residual(m: &DMatrix<f64>, lambda: Complex<f64>, v: &[Complex<f64>]) -> f64 {
    let n = m.nrows();
    let (mut r2, mut v2) = (0.0, 0.0);
    for i in 0..n {
        let mv = (0..n).fold(Complex::new(0.0, 0.0), |s, j| s + v[j] * m[(i, j)]);
        r2 += (mv - lambda * v[i]).norm_sqr();
        v2 += v[i].norm_sqr();
    }
    r2.sqrt() / (m.norm() * v2.sqrt())
}

/// One solver's eigenpairs of A: values and vectors (columns), or why there are none.
type Pairs = Result<(Vec<Complex<f64>>, DMatrix<Complex<f64>>), String>;

fn ours(a: &DMatrix<f64>) -> Pairs {
    eigen(a)
        .map(|e| (e.values, e.vectors))
        .map_err(|e| e.to_string())
}

fn faer_alone(a: &DMatrix<f64>) -> Pairs {
    let n = a.nrows();
    let evd = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)])
        .eigen()
        .map_err(|e| format!("{e:?}"))?;
    let (s, u) = (evd.S(), evd.U());
    Ok((
        (0..n).map(|k| s[k]).collect(),
        DMatrix::from_fn(n, n, |i, k| u[(i, k)]),
    ))
}

/// Largest residuals of the pairs on A and on the balanced B = D⁻¹ A D (with u = D⁻¹ v),
/// or `None` where a value or vector is not finite.
fn residuals(a: &DMatrix<f64>, b: &DMatrix<f64>, d: &[f64], pairs: &Pairs) -> Option<(f64, f64)> {
    let (values, vectors) = pairs.as_ref().ok()?;
    let (mut on_a, mut on_b) = (0.0f64, 0.0f64);
    for (k, &lambda) in values.iter().enumerate() {
        let v: Vec<Complex<f64>> = vectors.column(k).iter().copied().collect();
        let u: Vec<Complex<f64>> = v.iter().zip(d).map(|(vi, di)| vi / *di).collect();
        let (ra, rb) = (residual(a, lambda, &v), residual(b, lambda, &u));
        if !(ra.is_finite() && rb.is_finite() && lambda.re.is_finite() && lambda.im.is_finite()) {
            return None;
        }
        on_a = on_a.max(ra);
        on_b = on_b.max(rb);
    }
    Some((on_a, on_b))
}

/// For each eigenvalue λ of `x`, matched to the nearest unused μ of `exact` (the reference,
/// or the other solver's), |λ − μ| / |μ|.
fn errors(x: &[Complex<f64>], exact: &[Complex<f64>]) -> Vec<f64> {
    let mut unused: Vec<Complex<f64>> = exact.to_vec();
    x.iter()
        .map(|l| {
            let (k, d) = unused
                .iter()
                .map(|m| (l - m).norm())
                .enumerate()
                .min_by(|p, q| p.1.total_cmp(&q.1))
                .expect("as many values as the reference");
            let mu = unused.swap_remove(k);
            d / mu.norm().max(f64::MIN_POSITIVE)
        })
        .collect()
}

/// The largest entry of `v` (0 if empty).
fn largest(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

/// The median of `v` (sorted in place).
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// State matrices up to this size go into the mpmath reference (`eigen_reference.py`).
const REFERENCE_SIZE: usize = 40;

/// Writes the state matrices up to [`REFERENCE_SIZE`] for `eigen_reference.py`: per matrix
/// a line `matrix <seed> <corrected> <n>`, then its n rows (shortest round-trip decimals).
fn write_matrices(matrices: &[state_matrices::StateMatrix], path: &std::path::Path) {
    let mut text = String::new();
    for m in matrices.iter().filter(|m| m.a.nrows() <= REFERENCE_SIZE) {
        let n = m.a.nrows();
        text += &format!("matrix {:#x} {} {n}\n", m.seed, m.corrected);
        for i in 0..n {
            let row: Vec<String> = (0..n).map(|j| format!("{:e}", m.a[(i, j)])).collect();
            text += &row.join(" ");
            text += "\n";
        }
    }
    std::fs::write(path, text).expect("the matrix file is writable");
}

#[test]
fn eigen_solver_vs_faer_alone() {
    let matrices = state_matrices::state_matrices();
    let sizes: Vec<usize> = matrices.iter().map(|m| m.a.nrows()).collect();
    let corrected = matrices.iter().filter(|m| m.corrected).count();
    let spindle = matrices.iter().filter(|m| m.spindle).count();
    println!(
        "{} state matrices ({corrected} with the lifting-surface correction, {spindle} on a spindle), {} x {} to {} x {}",
        matrices.len(),
        sizes.iter().min().unwrap_or(&0),
        sizes.iter().min().unwrap_or(&0),
        sizes.iter().max().unwrap_or(&0),
        sizes.iter().max().unwrap_or(&0)
    );
    assert!(matrices.len() >= 50, "too few state matrices for the table");
    if let Some(path) = std::env::var_os("AEROFIN_NUMERICS_MATRICES") {
        write_matrices(&matrices, std::path::Path::new(&path));
    }
    // per solver: failures (error or non-finite), over 30 n ε on B, on A; residuals on A, B
    let mut failures = [0usize; 2];
    let mut above_b = [0usize; 2];
    let mut above_a = [0usize; 2];
    let mut res_a: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    let mut res_b: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    let mut agreement = Vec::new();
    let mut worst_seed = (0.0, 0);
    for m in &matrices {
        let n = m.a.nrows();
        let tolerance = RESIDUAL_THRESHOLD * n as f64 * f64::EPSILON;
        let mut b = m.a.clone();
        let d = balance(&mut b);
        let (p_ours, p_faer) = (ours(&m.a), faer_alone(&m.a));
        for (s, p) in [&p_ours, &p_faer].into_iter().enumerate() {
            match residuals(&m.a, &b, &d, p) {
                None => failures[s] += 1,
                Some((ra, rb)) => {
                    above_a[s] += usize::from(ra > tolerance);
                    above_b[s] += usize::from(rb > tolerance);
                    res_a[s].push(ra);
                    res_b[s].push(rb);
                }
            }
        }
        if let (Ok((x, _)), Ok((y, _))) = (&p_ours, &p_faer) {
            let dis = largest(&errors(x, y));
            if dis > worst_seed.0 {
                worst_seed = (dis, m.seed);
            }
            agreement.push(dis);
        }
        assert!(
            p_ours.is_ok(),
            "ours failed on seed {:#x}: {:?}",
            m.seed,
            p_ours.err()
        );
    }
    for (s, name) in ["ours (balanced)", "faer alone"].iter().enumerate() {
        let (max_a, max_b) = (largest(&res_a[s]), largest(&res_b[s]));
        println!(
            "{name:<16} failures {} | residual on A: max {max_a:.2e}, median {:.2e}, {} matrices above 30 n eps | on B = D^-1 A D: max {max_b:.2e}, median {:.2e}, {} above",
            failures[s],
            median(&mut res_a[s].clone()),
            above_a[s],
            median(&mut res_b[s].clone()),
            above_b[s]
        );
    }
    println!(
        "eigenvalues ours vs faer alone: max |dl|/|l| {:.2e} (seed {:#x}), median {:.2e}",
        worst_seed.0,
        worst_seed.1,
        median(&mut agreement)
    );
    // Ours never fails and passes its own bound on B (that is its contract) ...
    assert_eq!(failures[0], 0);
    assert_eq!(above_b[0], 0);
    // ... and its worst backward error in the balanced coordinates is no larger than that
    // of faer's pairs measured there.
    assert!(largest(&res_b[0]) <= largest(&res_b[1]));
}

#[test]
fn eigen_accuracy_vs_mpmath() {
    let references = eigen_reference::references();
    let count: usize = references.iter().map(|r| r.values.len()).sum();
    // per solver: every eigenvalue's error, and the matrices where it is the less accurate
    let mut all: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    let mut worse = [0usize; 2];
    for r in &references {
        let (Ok((x, _)), Ok((y, _))) = (ours(&r.a), faer_alone(&r.a)) else {
            panic!("a solver failed on the reference matrix {}", r.seed);
        };
        let (ex, ey) = (errors(&x, &r.values), errors(&y, &r.values));
        let (wx, wy) = (largest(&ex), largest(&ey));
        worse[0] += usize::from(wx > wy);
        worse[1] += usize::from(wy > wx);
        all[0].extend(ex);
        all[1].extend(ey);
    }
    for (s, name) in ["ours (balanced)", "faer alone"].iter().enumerate() {
        let max = largest(&all[s]);
        let above = all[s].iter().filter(|e| **e > 1e-10).count();
        println!(
            "{name:<16} eigenvalues vs mpmath ({} matrices up to 40 x 40, {count} values): |dl|/|l| max {max:.2e}, median {:.2e}, {above} values above 1e-10; the less accurate solver on {} matrices",
            references.len(),
            median(&mut all[s].clone()),
            worse[s]
        );
    }
    assert!(largest(&all[0]) <= largest(&all[1]));
    assert!(worse[0] <= worse[1]);
}

#[test]
fn dual_numbers_vs_num_dual() {
    let inputs = dual_kernel::inputs(1000, 0x0023_0004_0000_0001);
    let mut worst: f64 = 0.0;
    let mut ours: Vec<Dual<8>> = Vec::with_capacity(inputs.len());
    let mut theirs: Vec<DualSVec64<8>> = Vec::with_capacity(inputs.len());
    let before = allocations();
    for x in &inputs {
        ours.push(dual_kernel::kernel(x));
    }
    let ours_allocations = allocations() - before;
    let before = allocations();
    for x in &inputs {
        theirs.push(dual_kernel::kernel(x));
    }
    let theirs_allocations = allocations() - before;
    use dual_kernel::KernelScalar;
    for (x, y) in ours.iter().zip(&theirs) {
        let (xv, yv) = (x.value(), y.value());
        assert!(xv.is_finite(), "kernel value {xv}");
        worst = worst.max((xv - yv).abs() / xv.abs().max(1.0));
        for (dx, dy) in x.derivatives().iter().zip(y.derivatives()) {
            worst = worst.max((dx - dy).abs() / dx.abs().max(1.0));
        }
    }
    println!(
        "dual kernel, 1000 inputs x (value + 8 derivatives): largest relative difference ours vs num-dual {worst:.2e}; allocations: ours {ours_allocations}, num-dual DualSVec64 {theirs_allocations}"
    );
    assert!(worst <= 1e-13, "ours and num-dual differ by {worst:e}");
    assert_eq!(ours_allocations, 0);
}

#[test]
fn bessel_vs_puruspe_and_mpmath() {
    let references = bessel_reference::references();
    let (mut ours_abs, mut theirs_abs) = (0.0f64, 0.0f64);
    let (mut ours_rel, mut theirs_rel) = (0.0f64, 0.0f64);
    let (mut count, mut worst_theirs) = (0, (0.0, 0));
    for r in &references {
        let mut j = vec![0.0; r.values.len()];
        bessel_j_orders(r.z, &mut j);
        for (n, (&exact, &ours)) in r.values.iter().zip(&j).enumerate() {
            let theirs = puruspe::Jn(n as u32, r.z);
            count += 1;
            let (eo, et) = ((ours - exact).abs(), (theirs - exact).abs());
            ours_abs = ours_abs.max(eo);
            if et.is_nan() || et > theirs_abs {
                theirs_abs = if et.is_nan() { f64::NAN } else { et };
                worst_theirs = (r.z, n);
            }
            if exact.abs() >= 1e-3 {
                ours_rel = ours_rel.max(eo / exact.abs());
                theirs_rel = theirs_rel.max(et / exact.abs());
            }
        }
    }
    println!(
        "J_n(z) vs mpmath, {count} values (z 0.01-100, every order of the Mach box): largest absolute error ours {ours_abs:.2e}, puruspe {theirs_abs:.2e} (J_{}({})); relative where |J| >= 1e-3: ours {ours_rel:.2e}, puruspe {theirs_rel:.2e}",
        worst_theirs.1, worst_theirs.0
    );
    assert!(ours_abs <= 1e-14, "ours: absolute error {ours_abs:e}");
    assert!(ours_abs < theirs_abs || theirs_abs.is_nan());
}
