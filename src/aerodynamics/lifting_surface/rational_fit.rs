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
//!
//! **No s̄² term with lags.** What is fitted here is the lifting-surface *correction*
//! ΔQ = Q_3D − Q_PT1. First-order piston theory has no s̄² (apparent-mass) term, and linear
//! supersonic theory tends to it as the frequency grows (Lighthill, "Oscillating airfoils at
//! high Mach number", J. Aero. Sci. 20, 1953; Ashley & Zartarian, "Piston theory — a new
//! aerodynamic tool for the aeroelastician", J. Aero. Sci. 23, 1956), so ΔQ grows more
//! slowly than k². A fitted A₂ k², however small over the samples, dominates beyond them:
//! the modes above the boxes' frequency range (the fit covers k ≤ k_max only) then see a
//! spurious mass coupling that destabilised single kHz modes at vanishing q∞ in the random
//! fin campaign. With L ≥ 1 the lag terms carry the low-frequency curvature
//! (A_{2+l} k²/γ_l² for k ≪ γ_l) and A₂ = 0; with L = 0 the quasi-steady form
//! A₀ + A₁ s̄ + A₂ s̄² is Roger's, the only one that has a curvature at all.

use nalgebra::{Complex, DMatrix};
use std::fmt;

/// Most lag terms supported (the time-domain state grows by n per lag).
pub const MAX_LAGS: usize = 4;
/// Default lag terms (see the fit-error study of `coupling::loads::correction`).
pub const DEFAULT_LAGS: usize = 2;

/// Why no fit was made.
#[derive(Clone, Debug, PartialEq)]
pub enum FitError {
    /// A reduced frequency is not finite and positive, or two are equal.
    Frequencies { k: f64 },
    /// A lag root is not finite and positive, or two are equal.
    LagRoots { gamma: f64 },
    /// Fewer equations (2 per sample) than unknowns ([`fitted_terms`]).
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
                fitted_terms(*lags),
                fitted_terms(*lags).div_ceil(2)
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

/// Coefficient matrices fitted by least squares for `lags` lag terms: A₁ and A₂ without
/// lags, A₁ and the A_{2+l} with them (A₂ = 0, module docs).
pub fn fitted_terms(lags: usize) -> usize {
    if lags == 0 {
        2
    } else {
        1 + lags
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
    /// Fits `samples[j]` = Q(i k\[j\]) (k\[j\] > 0) with A₀ = `steady` = Q(0) and the lag roots
    /// `lags` (A₂ = 0 when there are lags, module docs).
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
        let unknowns = fitted_terms(lags.len());
        if 2 * k.len() < unknowns {
            return Err(FitError::TooFewSamples {
                samples: k.len(),
                lags: lags.len(),
            });
        }
        // Design matrix: rows (Re at k_j, Im at k_j), columns A₁, then A₂ (no lags) or the
        // A_{2+l}.
        let eqs = 2 * k.len();
        let mut x = DMatrix::<f64>::zeros(eqs, unknowns);
        for (j, &kj) in k.iter().enumerate() {
            let (re, im) = (2 * j, 2 * j + 1);
            x[(im, 0)] = kj;
            if lags.is_empty() {
                x[(re, 1)] = -kj * kj;
            }
            for (l, &g) in lags.iter().enumerate() {
                let d = kj * kj + g * g;
                x[(re, 1 + l)] = kj * kj / d;
                x[(im, 1 + l)] = kj * g / d;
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
        let mut fitted = scale
            .iter()
            .enumerate()
            .map(|(u, s)| DMatrix::from_fn(rows, cols, |r, c| solution[(u, c * rows + r)] / s));
        // A₀, A₁, then A₂ fitted (no lags) or zero, then the A_{2+l}
        let mut coefficients = vec![steady.clone()];
        coefficients.extend(fitted.next());
        if !lags.is_empty() {
            coefficients.push(DMatrix::zeros(rows, cols));
        }
        coefficients.extend(fitted);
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

    /// Data that is itself of the fitted form with the same lag roots (A₂ = 0 with lags) is
    /// reproduced to round-off, for every lag count 0–4.
    #[test]
    fn reproduces_a_rational_function_exactly() {
        for lags in 0..=4 {
            let gammas = lag_roots(lags, 1.2);
            let truth = RationalFit {
                lags: gammas.clone(),
                coefficients: (0..3 + lags)
                    .map(|t| {
                        DMatrix::from_fn(3, 2, |r, c| {
                            if t == 2 && lags > 0 {
                                0.0
                            } else {
                                ((r + 2 * c + 1) as f64 * (0.7 + 0.3 * t as f64)).sin()
                            }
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
    /// with more lag terms: the error falls with each lag added to the first (one lag has
    /// as many coefficients as the quasi-steady form, A₁ and A₃ for A₁ and A₂) over k ≤ 1.
    #[test]
    fn error_falls_with_the_lag_count() {
        let k = grid(12, 1.0);
        let q = |kj: f64| DMatrix::from_element(1, 1, Complex::new(0.0, -kj * 2.0).exp());
        let samples: Vec<_> = k.iter().map(|&kj| q(kj)).collect();
        let steady = DMatrix::from_element(1, 1, 1.0);
        let error = |lags: usize| {
            let fit = RationalFit::fit(&steady, &k, &samples, &lag_roots(lags, 1.0)).unwrap();
            let err = fit.relative_error(&k, &samples);
            eprintln!("e^(-2ik), {lags} lags: relative error {err:.3e}");
            err
        };
        let quasi_steady = error(0);
        let mut previous = error(1);
        for lags in 2..=MAX_LAGS {
            let err = error(lags);
            assert!(err < previous, "{lags} lags: {err} not below {previous}");
            previous = err;
        }
        // four lags are an order of magnitude better than none
        assert!(
            previous < 0.1 * quasi_steady,
            "{previous} vs {quasi_steady}"
        );
    }

    /// With lags the fit grows at most linearly beyond its samples (no s̄² term): fitted to a
    /// delay e^{−2ik} (|Q| = 1) over k ≤ 1, it is ten times larger at k = 1000 than at
    /// k = 100, not a hundred times; without lags the quadratic term is there.
    #[test]
    fn lags_extrapolate_at_most_linearly() {
        let k = grid(12, 1.0);
        let samples: Vec<_> = k
            .iter()
            .map(|&kj| DMatrix::from_element(1, 1, Complex::new(0.0, -kj * 2.0).exp()))
            .collect();
        let steady = DMatrix::from_element(1, 1, 1.0);
        let growth = |fit: &RationalFit| {
            fit.at(Complex::new(0.0, 1000.0))[(0, 0)].norm()
                / fit.at(Complex::new(0.0, 100.0))[(0, 0)].norm()
        };
        for lags in 1..=MAX_LAGS {
            let fit = RationalFit::fit(&steady, &k, &samples, &lag_roots(lags, 1.0)).unwrap();
            assert_eq!(fit.coefficients[2][(0, 0)], 0.0, "{lags} lags");
            let g = growth(&fit);
            assert!((g - 10.0).abs() < 0.1, "{lags} lags: growth {g}");
        }
        let quasi_steady = RationalFit::fit(&steady, &k, &samples, &[]).unwrap();
        let g = growth(&quasi_steady);
        assert!((g - 100.0).abs() < 1.0, "no lags: growth {g}");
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
        let e = RationalFit::fit(&steady, &[0.5, 1.0], &s, &[0.1, 0.2, 0.3, 0.4]).unwrap_err();
        assert_eq!(
            e,
            FitError::TooFewSamples {
                samples: 2,
                lags: 4
            }
        );
        assert!(e.to_string().contains("at least 3"), "{e}");
    }
}
