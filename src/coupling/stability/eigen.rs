//! Eigenvalues and right eigenvectors of a general dense real matrix, checked by their
//! residuals: the solver behind the aeroelastic modes of the state matrix
//! ([`crate::coupling::stability::linearisation::Linearisation::modes`]), the spectral radius of the static
//! fixed-point operator and the roots of the ARMA characteristic polynomial.
//!
//! # Algorithm
//!
//! 1. **Input check.** A non-square matrix or a non-finite entry is a typed error
//!    ([`EigenError::NotSquare`], [`EigenError::NonFinite`]); nothing is iterated on it.
//! 2. **Balancing** (Parlett & Reinsch, "Balancing a matrix for calculation of eigenvalues
//!    and eigenvectors", Numer. Math. 13, 1969; in the form of LAPACK's `dgebal` since
//!    3.5.0, which compares 2-norms of rows and columns, James, Langou & Lowery, "On matrix
//!    balancing and eigenvector computation", arXiv:1401.5766, 2014): B = D⁻¹ A D with D
//!    diagonal, its entries powers of two (so B is exact in floating point), chosen until no
//!    row/column pair can reduce ‖row‖ + ‖column‖ by 5 %. The aeroelastic state matrix
//!    [[0, I], [−(Ω² − K_a), −(C_s − C_a)]] has entries from 1 to ω_max² (≈ 10⁸ 1/s²);
//!    balanced, they are of the order of the eigenvalues ω.
//! 3. **Real Schur form and eigenvectors** of B by faer (`faer::Mat::eigen`, faer 0.24):
//!    Householder reduction to upper Hessenberg form, then the Francis double-shift QR
//!    iteration of LAPACK's `dlahqr` (small matrices) or the multishift QR with aggressive
//!    early deflation of `dhseqr`/`dlaqr0` (Braman, Byers & Mathias, SIAM J. Matrix Anal.
//!    Appl. 23, 2002), both with *exceptional shifts* after every 10 (`dlahqr`) or 6
//!    (`dlaqr0`) iterations without a deflation; eigenvectors of the quasi-triangular
//!    factor by back substitution (`dtrevc`), transformed back by the Schur vectors. The
//!    exceptional shifts are what the plain Francis iteration lacks: on a spectrum
//!    symmetric about the origin, such as ±iω of the undamped structure at q = 0 (the state
//!    matrix [[0, I], [−Ω², 0]]), the standard double shift can cycle without deflating
//!    (nalgebra 0.33's `Schur`, which this module replaces, did so on the 12 × 12 state
//!    matrix of the 16 × 40 magnesium plate of issue 11).
//! 4. **Residual check** of every pair of the balanced matrix, which is exactly similar to A:
//!    ρ = ‖B u − λ u‖₂ / (‖B‖_F ‖u‖₂). A backward-stable eigensolver gives ρ of the order of
//!    n ε (Golub & Van Loan, *Matrix Computations*, 4th ed., §7.5.6; LAPACK's test programs
//!    accept ρ / (n ε) < 30, [`RESIDUAL_THRESHOLD`]); a larger one is an error
//!    ([`EigenError::Residual`]) rather than a silently wrong eigenvalue. ρ ≤ τ means λ is an
//!    exact eigenvalue of B + E with ‖E‖_F ≤ τ ‖B‖_F, i.e. of A + D E D⁻¹: a perturbation
//!    small relative to the balanced entries, which is the accuracy balancing buys. The same
//!    residual measured on A, ‖A v − λ v‖ / (‖A‖ ‖v‖) with v = D u, can be larger by up to
//!    the condition number of D (on an overdamped 14 × 14 state matrix with D from 1.5e−5 to
//!    1: 3e−13 for ρ = 1e−16, issue 11's campaign), so it is not the test. A defective
//!    (Jordan) eigenvalue is computed only to about ε^(1/k) for a block of size k, but its
//!    residual is still small: the pair is the exact eigenpair of a nearby matrix, which is
//!    what the check certifies.
//! 5. **Back to A:** v = D u, scaled to unit 2-norm.
//!
//! # Why not faer's eigendecomposition alone (`docs/numerics.md`)
//!
//! Steps 2 and 4 are this module's, step 3 is faer's. On the random-fin campaign's state
//! matrices (`tests/numerics_vs_crates.rs`: 101 matrices, 4 × 4 to 96 × 96, clamped and
//! spindle, with and without the lifting-surface correction), faer's `Mat::eigen` applied
//! to A alone gives eigenvalues off mpmath's by up to 6.8e−7 relative (median 1.2e−10, 873
//! of 1687 values above 1e−10; the 86 matrices up to 40 × 40), this module by up to 7.9e−14
//! (median 7.5e−16, none above 1e−10). faer alone leaves 2 of the 101 matrices above the
//! residual bound 30 n ε on A itself and 99 above it on the balanced B, this module none;
//! and it is no faster: 0.41 ms per matrix, this module 0.40 ms with the balancing and the
//! checks (`cargo bench --bench numerics`, `eigen/*`; ours/faer 0.66–1.01 in four runs on
//! the shared machine). The flutter search solves one state matrix per sweep point and per
//! step of its root refinement, and decides on the sign of the small damping Re λ: the
//! module is kept.
//!
//! The order of the eigenvalues is that of the diagonal blocks of the Schur form, each
//! complex-conjugate pair adjacent with the positive imaginary part first. Real eigenvalues
//! have an imaginary part of exactly zero.

use nalgebra::{Complex, DMatrix};
use std::fmt;

/// Acceptance threshold of the residual check: ρ ≤ `RESIDUAL_THRESHOLD` · n · ε (the
/// threshold of LAPACK's eigenvalue test programs, e.g. `dchkhs`/`dget22`).
pub const RESIDUAL_THRESHOLD: f64 = 30.0;

/// B u for a complex vector u.
fn times(b: &DMatrix<f64>, u: &[Complex<f64>]) -> Vec<Complex<f64>> {
    (0..b.nrows())
        .map(|i| {
            u.iter()
                .enumerate()
                .fold(Complex::new(0.0, 0.0), |bu, (j, uj)| bu + uj * b[(i, j)])
        })
        .collect()
}

/// ρ = ‖B u − λ u‖₂ / (‖B‖_F ‖u‖₂) (module documentation, step 4).
fn relative_residual(
    b: &DMatrix<f64>,
    norm_b: f64,
    lambda: Complex<f64>,
    u: &[Complex<f64>],
) -> f64 {
    let (mut r2, mut u2) = (0.0, 0.0);
    for (bu, ui) in times(b, u).into_iter().zip(u) {
        r2 += (bu - lambda * ui).norm_sqr();
        u2 += ui.norm_sqr();
    }
    if r2 == 0.0 {
        0.0
    } else {
        r2.sqrt() / (norm_b * u2.sqrt())
    }
}

/// Inverse iterations with the shift λ + n ε ‖B‖_F (LAPACK's `dhsein`, which computes
/// the eigenvectors this way, and Wilkinson, *The Algebraic Eigenvalue Problem*, §9.35):
/// for an eigenvalue of a tight cluster, such as the n lag states of one aerodynamic lag
/// root (−γ U/b for every mode, nearly defective), back substitution in the Schur form
/// divides by differences of nearly equal diagonal entries and can leave a residual
/// orders of magnitude above n ε; each solve with (B − λ̃ I) amplifies the component
/// along the eigenvector by 1/|λ̃ − λ| and the residual of the normalised result is of
/// the order of the shift's perturbation. Starts from `u` (from ones where it is not
/// finite); at most three solves; the vector with the smallest residual and that residual,
/// or `None` if (B − λ̃ I) is exactly singular or nothing finite came out.
fn inverse_iteration(
    b: &DMatrix<f64>,
    norm_b: f64,
    lambda: Complex<f64>,
    u: &[Complex<f64>],
) -> Option<(nalgebra::DVector<Complex<f64>>, f64)> {
    let n = b.nrows();
    let perturbation = n as f64 * f64::EPSILON * norm_b;
    let shift = lambda + Complex::new(perturbation, 0.0);
    let lu = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(b[(i, j)], 0.0)
            - if i == j {
                shift
            } else {
                Complex::new(0.0, 0.0)
            }
    })
    .lu();
    let mut x = if u.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
        nalgebra::DVector::from_column_slice(u)
    } else {
        nalgebra::DVector::from_element(n, Complex::new(1.0, 0.0))
    };
    let mut best: Option<(nalgebra::DVector<Complex<f64>>, f64)> = None;
    for _ in 0..3 {
        x = lu.solve(&x)?;
        let len = x.norm();
        if !(len.is_finite() && len > 0.0) {
            break;
        }
        x.unscale_mut(len);
        let r = relative_residual(b, norm_b, lambda, x.as_slice());
        if best.as_ref().is_none_or(|(_, rb)| r < *rb) {
            best = Some((x.clone(), r));
        }
    }
    best
}

/// Radix of the balancing factors (exact scaling in binary floating point).
const RADIX: f64 = 2.0;
/// A row/column pair is rescaled only if that reduces ‖row‖ + ‖column‖ below this fraction
/// of its value (LAPACK `dgebal`'s `FACTOR`).
const BALANCE_FACTOR: f64 = 0.95;

/// Why the eigen-decomposition failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EigenError {
    /// The matrix is not square.
    NotSquare { rows: usize, cols: usize },
    /// An entry is NaN or infinite (0-based row and column).
    NonFinite { row: usize, col: usize, value: f64 },
    /// The QR iteration reached its iteration cap (faer's `EvdError::NoConvergence`).
    NoConvergence { size: usize },
    /// An eigenpair failed the residual check (index in the output order).
    Residual {
        size: usize,
        index: usize,
        eigenvalue: Complex<f64>,
        residual: f64,
        tolerance: f64,
    },
}

impl fmt::Display for EigenError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            EigenError::NotSquare { rows, cols } => {
                write!(f, "eigenvalues of a {rows} x {cols} matrix: the matrix must be square")
            }
            EigenError::NonFinite { row, col, value } => write!(
                f,
                "eigenvalues: matrix entry ({}, {}) = {value} is not finite",
                row + 1,
                col + 1
            ),
            EigenError::NoConvergence { size } => write!(
                f,
                "eigenvalues of the {size} x {size} matrix: the QR iteration reached its iteration cap"
            ),
            EigenError::Residual {
                size,
                index,
                eigenvalue,
                residual,
                tolerance,
            } => write!(
                f,
                "eigenvalues of the {size} x {size} matrix: eigenpair {} (lambda = {} {:+}i) has relative residual {residual:.3e} > {tolerance:.3e}",
                index + 1,
                eigenvalue.re,
                eigenvalue.im
            ),
        }
    }
}

impl std::error::Error for EigenError {}

/// Eigenvalues, right eigenvectors and their residuals.
#[derive(Clone, Debug, PartialEq)]
pub struct Eigen {
    /// Eigenvalues; conjugate pairs adjacent, positive imaginary part first.
    pub values: Vec<Complex<f64>>,
    /// Right eigenvectors of unit 2-norm, column k belonging to `values[k]`.
    pub vectors: DMatrix<Complex<f64>>,
    /// Relative residual ‖B u − λ u‖₂ / (‖B‖_F ‖u‖₂) of each pair in the balanced
    /// coordinates (B = D⁻¹ A D, u = D⁻¹ v; module documentation, step 4).
    pub residuals: Vec<f64>,
    /// The bound every residual passed, [`RESIDUAL_THRESHOLD`] · n · ε.
    pub tolerance: f64,
}

impl Eigen {
    /// The largest residual (0 for an empty matrix).
    pub fn max_residual(&self) -> f64 {
        self.residuals.iter().copied().fold(0.0, f64::max)
    }
}

/// Balances `a` in place (B = D⁻¹ A D, see the module documentation) and returns the
/// diagonal of D (powers of two).
pub fn balance(a: &mut DMatrix<f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut scale = vec![1.0; n];
    // Safe range of the scaling, as dgebal: sfmin1 = safe minimum / precision.
    let sfmin1 = f64::MIN_POSITIVE / (f64::EPSILON * 0.5);
    let sfmax1 = 1.0 / sfmin1;
    let sfmin2 = sfmin1 * RADIX;
    let sfmax2 = 1.0 / sfmin2;
    loop {
        let mut converged = true;
        for (i, scale_i) in scale.iter_mut().enumerate() {
            let mut c = a.column(i).norm();
            let mut r = a.row(i).norm();
            let mut ca = a.column(i).amax();
            let mut ra = a.row(i).amax();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut g = r / RADIX;
            let mut f: f64 = 1.0;
            while c < g && f.max(c).max(ca) < sfmax2 && r.min(g).min(ra) > sfmin2 {
                f *= RADIX;
                c *= RADIX;
                ca *= RADIX;
                r /= RADIX;
                g /= RADIX;
                ra /= RADIX;
            }
            g = c / RADIX;
            while g >= r && r.max(ra) < sfmax2 && f.min(c).min(g).min(ca) > sfmin2 {
                f /= RADIX;
                c /= RADIX;
                g /= RADIX;
                ca /= RADIX;
                r *= RADIX;
                ra *= RADIX;
            }
            if c + r >= BALANCE_FACTOR * s {
                continue;
            }
            if (f < 1.0 && *scale_i < 1.0 && f * *scale_i <= sfmin1)
                || (f > 1.0 && *scale_i > 1.0 && *scale_i >= sfmax1 / f)
            {
                continue;
            }
            *scale_i *= f;
            converged = false;
            a.row_mut(i).scale_mut(1.0 / f);
            a.column_mut(i).scale_mut(f);
        }
        if converged {
            return scale;
        }
    }
}

/// Eigenvalues and right eigenvectors of the real square matrix `a`, every pair checked by
/// its residual (see the module documentation).
pub fn eigen(a: &DMatrix<f64>) -> Result<Eigen, EigenError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(EigenError::NotSquare {
            rows: n,
            cols: a.ncols(),
        });
    }
    if let Some(k) = a.iter().position(|v| !v.is_finite()) {
        // Column-major storage: index k is (k mod n, k div n).
        return Err(EigenError::NonFinite {
            row: k % n,
            col: k / n,
            value: a[k],
        });
    }
    let tolerance = RESIDUAL_THRESHOLD * n.max(1) as f64 * f64::EPSILON;
    let mut b = a.clone();
    let d = balance(&mut b);
    let fb = faer::Mat::<f64>::from_fn(n, n, |i, j| b[(i, j)]);
    let evd = fb
        .eigen()
        .map_err(|_| EigenError::NoConvergence { size: n })?;
    let (s, u) = (evd.S(), evd.U());
    let mut values: Vec<Complex<f64>> = (0..n).map(|k| s[k]).collect();
    let norm_b = b.norm();
    let mut u = DMatrix::from_fn(n, n, |i, k| u[(i, k)]);
    let mut residuals = Vec::with_capacity(n);
    for (k, value) in values.iter_mut().enumerate() {
        let lambda = *value;
        let mut residual = relative_residual(&b, norm_b, lambda, u.column(k).as_slice());
        if residual.is_nan() || residual > tolerance {
            if let Some((v, r)) = inverse_iteration(&b, norm_b, lambda, u.column(k).as_slice()) {
                if r < residual || residual.is_nan() {
                    u.set_column(k, &v);
                    residual = r;
                }
            }
        }
        if residual.is_nan() || residual > tolerance {
            // The Rayleigh quotient λ' = u* B u / u* u minimises ‖B u − λ u‖ over λ for the
            // vector: where the QR value is a few ε|λ| off (a close pair), it restores the
            // pair's backward error.
            let v = u.column(k);
            let (num, den) = times(&b, v.as_slice())
                .into_iter()
                .zip(v.iter())
                .fold((Complex::new(0.0, 0.0), 0.0), |(num, den), (bu, vi)| {
                    (num + vi.conj() * bu, den + vi.norm_sqr())
                });
            let rayleigh = num / den;
            let r = relative_residual(&b, norm_b, rayleigh, v.as_slice());
            if r < residual {
                *value = rayleigh;
                residual = r;
            }
        }
        if residual.is_nan() || residual > tolerance {
            return Err(EigenError::Residual {
                size: n,
                index: k,
                eigenvalue: lambda,
                residual,
                tolerance,
            });
        }
        residuals.push(residual);
    }
    let mut vectors = DMatrix::from_fn(n, n, |i, k| u[(i, k)] * d[i]);
    for mut v in vectors.column_iter_mut() {
        let len = v.norm();
        if len > 0.0 {
            v.unscale_mut(len);
        }
    }
    Ok(Eigen {
        values,
        vectors,
        residuals,
        tolerance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64, for reproducible random matrices.
    struct Rng(u64);
    impl Rng {
        fn unit(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn normal(&mut self) -> f64 {
            // Box–Muller.
            let (u1, u2) = (self.unit().max(1e-300), self.unit());
            (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        }
    }

    /// The state matrix [[0, I], [−Ω², 0]] of n undamped oscillators.
    fn undamped(omega: &[f64]) -> DMatrix<f64> {
        let n = omega.len();
        DMatrix::from_fn(2 * n, 2 * n, |r, c| match (r < n, c < n) {
            (true, false) if c - n == r => 1.0,
            (false, true) if r - n == c => -omega[c] * omega[c],
            _ => 0.0,
        })
    }

    /// The eigenvalues, sorted by (imaginary, real) part, for comparison with a known set.
    fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
        v.sort_by(|a, b| a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re)));
        v
    }

    /// The 12 × 12 state matrix at q = 0 of issue 11's magnesium plate (16 × 40, 6 modes;
    /// its natural frequencies as `aerofin modes --json` prints them). nalgebra's Francis
    /// iteration without exceptional shifts did not converge on it in 1200 iterations (the
    /// test shows that, so that it keeps testing the case that failed); this solver returns
    /// ±iω to 1e−12 with every residual below the threshold.
    #[test]
    fn magnesium_plate_state_matrix_at_still_air() {
        let f = [
            39.60334623911342,
            236.76599182273566,
            274.2902933442334,
            669.093922608076,
            839.6392578105363,
            1277.6237802548064,
        ];
        let omega: Vec<f64> = f.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
        let a = undamped(&omega);
        assert!(
            nalgebra::linalg::Schur::try_new(a.clone(), f64::EPSILON, 1200).is_none(),
            "nalgebra's Schur now converges on the case of issue 11"
        );
        let e = eigen(&a).unwrap();
        let got = sorted(e.values.clone());
        let mut want: Vec<Complex<f64>> = omega
            .iter()
            .flat_map(|&w| [Complex::new(0.0, w), Complex::new(0.0, -w)])
            .collect();
        want = sorted(want);
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() <= 1e-12 * w.norm(), "{g} vs {w}");
        }
        eprintln!(
            "issue 11 plate, 12 x 12 at q = 0: max residual {:.2e} (tolerance {:.2e})",
            e.max_residual(),
            e.tolerance
        );
    }

    /// [[0, I], [−Ω², 0]] for random and for clustered/repeated frequencies from 1 to 10⁴
    /// rad/s, n = 1 … 16: the spectrum ±iω, real parts below 1e−12 ω, residuals below the
    /// threshold.
    #[test]
    fn undamped_oscillators_have_imaginary_spectra() {
        let mut rng = Rng(11);
        for n in 1..=16 {
            for kind in 0..3 {
                let omega: Vec<f64> = (0..n)
                    .map(|k| match kind {
                        0 => 10f64.powf(4.0 * rng.unit()),
                        1 => 100.0 * (1.0 + 1e-6 * k as f64),
                        _ => 50.0 * (1 + k / 2) as f64,
                    })
                    .collect();
                let e = eigen(&undamped(&omega)).unwrap();
                let mut got: Vec<f64> = e.values.iter().map(|l| l.im.abs()).collect();
                got.sort_by(f64::total_cmp);
                let mut want: Vec<f64> = omega.iter().flat_map(|&w| [w, w]).collect();
                want.sort_by(f64::total_cmp);
                for ((g, w), l) in got.iter().zip(&want).zip(&e.values) {
                    // Repeated frequencies: semisimple, so accurate to ε, not √ε.
                    assert!((g - w).abs() <= 1e-10 * w, "n {n} kind {kind}: {g} vs {w}");
                    assert!(l.re.abs() <= 1e-10 * w, "n {n} kind {kind}: {l}");
                }
            }
        }
    }

    /// Random dense matrices (normal entries, n = 1 … 40, and the same with rows and columns
    /// scaled over 10 decades, which balancing undoes): eigenvalues sum to the trace, every
    /// residual passes, conjugate pairs come adjacent with the positive imaginary part first.
    #[test]
    fn random_matrices() {
        let mut rng = Rng(7);
        let mut worst: f64 = 0.0;
        for n in 1..=40 {
            for graded in [false, true] {
                let s: Vec<f64> = (0..n)
                    .map(|_| {
                        if graded {
                            10f64.powf(10.0 * rng.unit() - 5.0)
                        } else {
                            1.0
                        }
                    })
                    .collect();
                let a = DMatrix::from_fn(n, n, |i, j| rng.normal() * s[i] / s[j]);
                let e = eigen(&a).unwrap();
                let trace: f64 = a.trace();
                let sum: Complex<f64> = e.values.iter().sum();
                let scale = a.norm() * n as f64;
                assert!(
                    (sum.re - trace).abs() <= 1e-11 * scale,
                    "n {n}: {sum} vs {trace}"
                );
                assert!(sum.im.abs() <= 1e-11 * scale, "n {n}: {sum}");
                let mut k = 0;
                while k < n {
                    let l = e.values[k];
                    if l.im != 0.0 {
                        assert!(l.im > 0.0 && e.values[k + 1] == l.conj(), "n {n}: {l}");
                        k += 2;
                    } else {
                        k += 1;
                    }
                }
                worst = worst.max(e.max_residual() / (n as f64 * f64::EPSILON));
            }
        }
        eprintln!("random matrices: max residual / (n eps) = {worst:.2}");
    }

    /// A heavily overdamped state matrix [[0, I], [−K, −C]] (K = Q diag(k) Qᵀ,
    /// C = Q diag(c) Qᵀ, Q a random rotation; c up to 7e7 1/s, k up to 5e6 1/s²: roots from
    /// −7e7 to −0.01 1/s, like the fins in near-sonic local flow of issue 11's campaign):
    /// every residual passes, and each root of λ² + c λ + k = 0 is found to 1e−6 relative,
    /// the slow ones included.
    #[test]
    fn overdamped_state_matrix() {
        let n = 7;
        let mut rng = Rng(3);
        // A random rotation by Gram–Schmidt.
        let mut q = DMatrix::from_fn(n, n, |_, _| rng.normal());
        for j in 0..n {
            for k in 0..j {
                let d = q.column(j).dot(&q.column(k));
                let ck = q.column(k).clone_owned();
                q.column_mut(j).axpy(-d, &ck, 1.0);
            }
            let len = q.column(j).norm();
            q.column_mut(j).unscale_mut(len);
        }
        let c: Vec<f64> = (0..n).map(|k| 1e7 * (k + 1) as f64).collect();
        let kk: Vec<f64> = (0..n).map(|k| 1e5 * ((k + 1) * (k + 1)) as f64).collect();
        let kmat =
            &q * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(kk.clone())) * q.transpose();
        let cmat =
            &q * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(c.clone())) * q.transpose();
        let a = DMatrix::from_fn(2 * n, 2 * n, |r, col| match (r < n, col < n) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(col - n == r)),
            (false, true) => -kmat[(r - n, col)],
            (false, false) => -cmat[(r - n, col - n)],
        });
        let e = eigen(&a).unwrap();
        for (ck, kk) in c.iter().zip(&kk) {
            let disc = (ck * ck - 4.0 * kk).sqrt();
            for root in [-(ck + disc) / 2.0, -2.0 * kk / (ck + disc)] {
                let best = e
                    .values
                    .iter()
                    .map(|l| (l - Complex::new(root, 0.0)).norm() / root.abs())
                    .fold(f64::INFINITY, f64::min);
                assert!(best <= 1e-6, "root {root}: relative error {best:e}");
            }
        }
    }

    /// Jordan blocks: the eigenvalue of a k × k block J_k(μ) is computed to about ε^(1/k)
    /// (the perturbation bound of a defective eigenvalue), and the residuals still pass. A
    /// 2 × 2 block with a rotation gives a defective complex pair.
    #[test]
    fn defective_matrices() {
        for k in 1..=6 {
            let mu = 3.0;
            let j = DMatrix::from_fn(k, k, |r, c| {
                if r == c {
                    mu
                } else if c == r + 1 {
                    1.0
                } else {
                    0.0
                }
            });
            // A similarity with a random orthogonal-ish matrix hides the structure.
            let mut rng = Rng(k as u64);
            let p = DMatrix::from_fn(k, k, |_, _| rng.normal()) + DMatrix::identity(k, k) * 4.0;
            let a = &p * j * p.clone().try_inverse().unwrap();
            let e = eigen(&a).unwrap();
            let bound = 100.0 * f64::EPSILON.powf(1.0 / k as f64) * mu;
            for l in &e.values {
                assert!((l - Complex::new(mu, 0.0)).norm() <= bound, "k {k}: {l}");
            }
        }
        // [[J2(iw)]] realified: a 4 × 4 matrix with a defective pair ±iω.
        let w = 5.0;
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, w, 1.0, 0.0, //
                -w, 0.0, 0.0, 1.0, //
                0.0, 0.0, 0.0, w, //
                0.0, 0.0, -w, 0.0,
            ],
        );
        let e = eigen(&a).unwrap();
        for l in &e.values {
            assert!((l.im.abs() - w).abs() <= 1e-6 && l.re.abs() <= 1e-6, "{l}");
        }
        // The zero matrix and a nilpotent shift matrix: all eigenvalues zero, residual zero.
        for a in [
            DMatrix::<f64>::zeros(5, 5),
            DMatrix::from_fn(5, 5, |r, c| f64::from(u8::from(c == r + 1))),
        ] {
            let e = eigen(&a).unwrap();
            assert!(e.values.iter().all(|l| l.norm() == 0.0), "{:?}", e.values);
        }
    }

    /// Balancing: D is made of powers of two and B = D⁻¹ A D exactly; on the state matrix
    /// of widely spread frequencies it brings the entries to the order of ω (from ω²
    /// and 1); it leaves a balanced (symmetric) matrix alone.
    #[test]
    fn balancing() {
        let omega = [10.0, 1e3, 1e4];
        let a = undamped(&omega);
        let mut b = a.clone();
        let d = balance(&mut b);
        for (i, s) in d.iter().enumerate() {
            assert_eq!(s.log2().fract(), 0.0, "D[{i}] = {s}");
        }
        for i in 0..6 {
            for j in 0..6 {
                assert_eq!(b[(i, j)], a[(i, j)] * d[j] / d[i]);
            }
        }
        let before = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let after = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(after <= 2.0 * 1e4 && before == 1e8, "{before} -> {after}");
        let mut s = DMatrix::from_fn(4, 4, |i, j| 1.0 / (1 + i + j) as f64);
        assert_eq!(balance(&mut s), vec![1.0; 4]);
    }

    /// Non-finite entries and non-square matrices are typed errors naming the entry.
    #[test]
    fn invalid_input_is_a_typed_error() {
        let mut a = DMatrix::<f64>::identity(3, 3);
        a[(2, 1)] = f64::NAN;
        assert!(matches!(
            eigen(&a),
            Err(EigenError::NonFinite { row: 2, col: 1, .. })
        ));
        a[(2, 1)] = f64::INFINITY;
        let e = eigen(&a).unwrap_err();
        assert!(e.to_string().contains("(3, 2) = inf"), "{e}");
        assert_eq!(
            eigen(&DMatrix::<f64>::zeros(2, 3)),
            Err(EigenError::NotSquare { rows: 2, cols: 3 })
        );
        let empty = eigen(&DMatrix::<f64>::zeros(0, 0)).unwrap();
        assert!(empty.values.is_empty());
    }
}
