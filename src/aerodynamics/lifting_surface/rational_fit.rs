//! Rational function approximation of a matrix of unsteady aerodynamic forces given at
//! real reduced frequencies (Roger, "Airplane math modeling methods for active control
//! design", AGARD CP-228, 1977; Tiffany & Adams, NASA TP-2776, 1988):
//!
//! Q(s̄) ≈ A₀ + A₁ s̄ + A₂ s̄² + Σ_{l=1}^{L} A_{2+l} s̄/(s̄ + γ_l),  s̄ = s b/U (reduced Laplace
//! variable; on the imaginary axis s̄ = i k, k = ω b/U),
//!
//! so that at s̄ = ik
//!
//! Re Q = A₀ − A₂ k² + Σ A_{2+l} k²/(k² + γ_l²),  Im Q = A₁ k + Σ A_{2+l} k γ_l/(k² + γ_l²).
//!
//! A₀ is the steady value Q(0), taken exactly; the lag roots γ_l > 0 are fixed ([`lag_roots`]);
//! A₁, A₂ and the A_{2+l} follow by linear least squares over the samples k_j > 0, one
//! design matrix for every element of Q (real and imaginary parts stacked, columns scaled to
//! unit norm, solved by SVD). In the time domain each lag term is a first-order filter
//! ẋ_l = −(γ_l U/b) x_l + ẋ of the coordinate rate, so that Q(t) x = A₀ x + A₁ (b/U) ẋ +
//! A₂ (b/U)² ẍ + Σ A_{2+l} x_l.

use nalgebra::{Complex, DMatrix};
use std::fmt;

/// Most lag terms supported (the time-domain state grows by n per lag).
pub const MAX_LAGS: usize = 4;
/// Default lag terms (see the fit-error study of `coupling::correction`).
pub const DEFAULT_LAGS: usize = 2;

/// Why no fit was made.
#[derive(Clone, Debug, PartialEq)]
pub enum FitError {
    /// A reduced frequency is not finite and positive, or two are equal.
    Frequencies { k: f64 },
    /// A lag root is not finite and positive, or two are equal.
    LagRoots { gamma: f64 },
    /// Fewer equations (2 per sample) than unknowns (2 + lags).
    TooFewSamples { samples: usize, lags: usize },
    /// The samples and the steady matrix do not have the same shape.
    Shape,
}

impl fmt::Display for FitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FitError::Frequencies { k } => write!(
                f,
                "rational fit: reduced frequency k = {k} must be finite, > 0 and distinct"
            ),
            FitError::LagRoots { gamma } => write!(
                f,
                "rational fit: lag root gamma = {gamma} must be finite, > 0 and distinct"
            ),
            FitError::TooFewSamples { samples, lags } => write!(
                f,
                "rational fit: {samples} reduced frequencies cannot determine {} coefficients \
                 ({lags} lag terms); at least {} are needed",
                2 + lags,
                (2 + lags).div_ceil(2)
            ),
            FitError::Shape => write!(f, "rational fit: the sampled matrices differ in shape"),
        }
    }
}

impl std::error::Error for FitError {}

/// Lag roots for `count` lag terms over reduced frequencies up to `k_max`: spread
/// geometrically over [0.1 k_max, k_max] (one term: 0.3 k_max; a common choice that places
/// the filters' corner frequencies inside the fitted range, Tiffany & Adams §3).
pub fn lag_roots(count: usize, k_max: f64) -> Vec<f64> {
    match count {
        0 => Vec::new(),
        1 => vec![0.3 * k_max],
        _ => (0..count)
            .map(|l| k_max * 0.1f64.powf(1.0 - l as f64 / (count - 1) as f64))
            .collect(),
    }
}

/// A fitted rational function approximation.
#[derive(Clone, Debug, PartialEq)]
pub struct RationalFit {
    /// Lag roots γ_l \[1\] (in units of U/b).
    pub lags: Vec<f64>,
    /// A₀, A₁, A₂, A_{2+l}: real matrices of the shape of Q.
    pub coefficients: Vec<DMatrix<f64>>,
}

impl RationalFit {
    /// Fits `samples[j]` = Q(i k[j]) (k[j] > 0) with A₀ = `steady` = Q(0) and the lag roots
    /// `lags`.
    pub fn fit(
        steady: &DMatrix<f64>,
        k: &[f64],
        samples: &[DMatrix<Complex<f64>>],
        lags: &[f64],
    ) -> Result<Self, FitError> {
        let (rows, cols) = steady.shape();
        if samples.len() != k.len() || samples.iter().any(|s| s.shape() != (rows, cols)) {
            return Err(FitError::Shape);
        }
        for (i, &kj) in k.iter().enumerate() {
            if !(kj.is_finite() && kj > 0.0) || k[..i].contains(&kj) {
                return Err(FitError::Frequencies { k: kj });
            }
        }
        for (i, &g) in lags.iter().enumerate() {
            if !(g.is_finite() && g > 0.0) || lags[..i].contains(&g) {
                return Err(FitError::LagRoots { gamma: g });
            }
        }
        let unknowns = 2 + lags.len();
        if 2 * k.len() < unknowns {
            return Err(FitError::TooFewSamples {
                samples: k.len(),
                lags: lags.len(),
            });
        }
        // Design matrix: rows (Re at k_j, Im at k_j), columns A₁, A₂, A_{2+l}.
        let eqs = 2 * k.len();
        let mut x = DMatrix::<f64>::zeros(eqs, unknowns);
        for (j, &kj) in k.iter().enumerate() {
            let (re, im) = (2 * j, 2 * j + 1);
            x[(im, 0)] = kj;
            x[(re, 1)] = -kj * kj;
            for (l, &g) in lags.iter().enumerate() {
                let d = kj * kj + g * g;
                x[(re, 2 + l)] = kj * kj / d;
                x[(im, 2 + l)] = kj * g / d;
            }
        }
        let scale: Vec<f64> = (0..unknowns).map(|c| x.column(c).norm()).collect();
        for (c, s) in scale.iter().enumerate() {
            x.column_mut(c).scale_mut(1.0 / s);
        }
        // Right-hand sides: every element, the steady part removed from the real rows.
        let elements = rows * cols;
        let mut y = DMatrix::<f64>::zeros(eqs, elements);
        for (j, s) in samples.iter().enumerate() {
            for c in 0..cols {
                for r in 0..rows {
                    let e = c * rows + r;
                    y[(2 * j, e)] = s[(r, c)].re - steady[(r, c)];
                    y[(2 * j + 1, e)] = s[(r, c)].im;
                }
            }
        }
        let svd = x.svd(true, true);
        let solution = svd
            .solve(&y, 1e-14 * svd.singular_values.max())
            .map_err(|_| FitError::Shape)?;
        let mut coefficients = vec![steady.clone()];
        for (u, s) in scale.iter().enumerate() {
            coefficients.push(DMatrix::from_fn(rows, cols, |r, c| {
                solution[(u, c * rows + r)] / s
            }));
        }
        Ok(Self {
            lags: lags.to_vec(),
            coefficients,
        })
    }

    /// Number of lag terms L.
    pub fn lag_count(&self) -> usize {
        self.lags.len()
    }

    /// The approximation at the reduced Laplace variable s̄.
    pub fn at(&self, s: Complex<f64>) -> DMatrix<Complex<f64>> {
        let a = &self.coefficients;
        let mut terms = vec![Complex::new(1.0, 0.0), s, s * s];
        terms.extend(self.lags.iter().map(|&g| s / (s + g)));
        let (rows, cols) = a[0].shape();
        DMatrix::from_fn(rows, cols, |r, c| {
            a.iter().zip(&terms).map(|(m, t)| t * m[(r, c)]).sum()
        })
    }

    /// Largest error of the fit over the samples, relative to the largest sampled
    /// magnitude, max_j ‖fit(i k_j) − Q_j‖_F / max_j ‖Q_j‖_F.
    pub fn relative_error(&self, k: &[f64], samples: &[DMatrix<Complex<f64>>]) -> f64 {
        let scale = samples.iter().map(|s| s.norm()).fold(0.0, f64::max);
        let worst = k
            .iter()
            .zip(samples)
            .map(|(&kj, s)| (self.at(Complex::new(0.0, kj)) - s).norm())
            .fold(0.0, f64::max);
        if scale > 0.0 {
            worst / scale
        } else {
            worst
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize, k_max: f64) -> Vec<f64> {
        (1..=n).map(|j| k_max * j as f64 / n as f64).collect()
    }

    /// Data that is itself of the rational form with the same lag roots is reproduced to
    /// round-off, for every lag count 0–4.
    #[test]
    fn reproduces_a_rational_function_exactly() {
        for lags in 0..=4 {
            let gammas = lag_roots(lags, 1.2);
            let truth = RationalFit {
                lags: gammas.clone(),
                coefficients: (0..3 + lags)
                    .map(|t| {
                        DMatrix::from_fn(3, 2, |r, c| {
                            ((r + 2 * c + 1) as f64 * (0.7 + 0.3 * t as f64)).sin()
                        })
                    })
                    .collect(),
            };
            let k = grid(10, 1.2);
            let samples: Vec<_> = k
                .iter()
                .map(|&kj| truth.at(Complex::new(0.0, kj)))
                .collect();
            let fit = RationalFit::fit(&truth.coefficients[0], &k, &samples, &gammas).unwrap();
            let err = fit.relative_error(&k, &samples);
            eprintln!("{lags} lags: relative error {err:.2e}");
            assert!(err < 1e-11, "{lags} lags: {err}");
            for (a, b) in fit.coefficients.iter().zip(&truth.coefficients) {
                assert!((a - b).norm() < 1e-8 * (1.0 + b.norm()), "{lags} lags");
            }
        }
    }

    /// A time delay e^{−ik τ} (the character of a travelling wave) is approximated better
    /// with more lag terms; the error falls with each added lag over k ≤ 1.
    #[test]
    fn error_falls_with_the_lag_count() {
        let k = grid(12, 1.0);
        let q = |kj: f64| DMatrix::from_element(1, 1, Complex::new(0.0, -kj * 2.0).exp());
        let samples: Vec<_> = k.iter().map(|&kj| q(kj)).collect();
        let steady = DMatrix::from_element(1, 1, 1.0);
        let mut previous = f64::INFINITY;
        let mut first = f64::NAN;
        for lags in 0..=4 {
            let fit = RationalFit::fit(&steady, &k, &samples, &lag_roots(lags, 1.0)).unwrap();
            let err = fit.relative_error(&k, &samples);
            eprintln!("e^(-2ik), {lags} lags: relative error {err:.3e}");
            assert!(err < previous, "{lags} lags: {err} not below {previous}");
            if lags == 0 {
                first = err;
            }
            previous = err;
        }
        // four lags are more than an order of magnitude better than none
        assert!(previous < 0.05 * first, "{previous} vs {first}");
    }

    #[test]
    fn invalid_input_is_a_typed_error() {
        let steady = DMatrix::from_element(1, 1, 1.0);
        let s = vec![DMatrix::from_element(1, 1, Complex::new(1.0, 0.0)); 2];
        assert_eq!(
            RationalFit::fit(&steady, &[0.0, 1.0], &s, &[]),
            Err(FitError::Frequencies { k: 0.0 })
        );
        assert_eq!(
            RationalFit::fit(&steady, &[0.5, 1.0], &s, &[0.3, 0.3]),
            Err(FitError::LagRoots { gamma: 0.3 })
        );
        let e = RationalFit::fit(&steady, &[0.5, 1.0], &s, &[0.1, 0.2, 0.3]).unwrap_err();
        assert_eq!(
            e,
            FitError::TooFewSamples {
                samples: 2,
                lags: 3
            }
        );
        assert!(e.to_string().contains("at least 3"), "{e}");
    }
}
