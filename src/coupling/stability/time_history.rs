//! Stability metrics of a sampled response history (physics.md §7, last bullet; the
//! dissertation §2.9, eqs. 2.54–2.62): the flutter margin for discrete-time systems (FMDS)
//! from an autoregressive fit, the envelope-function shape parameter S*, and the growth
//! rate (damping) from the envelope of successive peaks.
//!
//! All functions take a uniformly sampled signal `y` (sample k at t_k = k Δt, Δt > 0 in
//! seconds, t measured from the first sample) that is the *deviation from the equilibrium*
//! (subtract the static equilibrium first: a constant offset is a root at z = 1 of the
//! autoregressive model and a bias of every envelope). Units of `y` are arbitrary.
//!
//! # FMDS (Torii & Matsuzaki, J. Aircraft 38(1), 2001; the dissertation eqs. 2.54–2.57)
//!
//! A response dominated by two modes is modelled as ARMA(4, m):
//!
//! y_k + a₁ y_{k−1} + a₂ y_{k−2} + a₃ y_{k−3} + a₄ y_{k−4} = e_k + c₁ e_{k−1} + … + c_m e_{k−m}.
//!
//! Only the AR part enters the stability analysis: its characteristic polynomial
//! P(z) = z⁴ + a₁z³ + a₂z² + a₃z + a₄ has the roots z_i = e^{λ_i Δt} of the two modes
//! λ = σ ± iω. The MA polynomial describes the excitation; for a free response (an
//! initial-condition disturbance, no turbulence) it is absent, e ≡ 0 apart from the
//! unmodelled modes, and the ordinary least-squares estimate of (a₁…a₄) from
//! Σ_k (y_k + Σ_i a_i y_{k−i})² → min is consistent. [`fit_ar4`] solves that problem by
//! SVD (not the normal equations: with dense sampling the z_i crowd near 1 and the
//! regression is ill-conditioned).
//!
//! Stability of a discrete system means |z_i| < 1. Jury's inners criterion (E. I. Jury,
//! Proc. IRE 50, 1962, 1493–1500) for the quartic P(z) = Σ_j p_j z^j (p₄ = 1, p₃ = a₁,
//! p₂ = a₂, p₁ = a₃, p₀ = a₄) with
//!
//! X₃ = [[p₄, p₃, p₂], [0, p₄, p₃], [0, 0, p₄]],  Y₃ = [[0, 0, p₀], [0, p₀, p₁], [p₀, p₁, p₂]]
//!
//! for n = 4: P(1) > 0, P(−1) > 0, and X₃ ± Y₃ positive innerwise, i.e. det(X₃ ± Y₃) > 0
//! and their 1 × 1 inners p₄ ± p₀ > 0 (checked against the root moduli over a grid of
//! quartics with real and complex roots in the unit tests; dropping det(X₃ + Y₃) fails for
//! real roots outside the circle). The minus determinant factorises over the roots
//! (Schur–Cohn; checked in the unit tests):
//!
//! F⁻ = det(X₃ − Y₃) = ∏_{i<j} (1 − z_i z_j)
//!    = (1 − |z₁|²)(1 − |z₂|²) |1 − z₁z₂|² |1 − z₁z̄₂|²   (two complex pairs z₁, z̄₁, z₂, z̄₂).
//!
//! It is positive when both modes are stable, changes sign when one pair crosses the unit
//! circle (|z| = 1, flutter) and is positive again when both are (then |p₀| = |z₁z₂|² > 1
//! flags it); P(1) = |1 − z₁|²|1 − z₂|² and P(−1) = |1 + z₁|²|1 + z₂|² do not vanish for a
//! complex pair on the circle (they catch real roots crossing at ±1, i.e. divergence).
//! F⁻ is therefore the flutter margin for discrete systems, FMDS = F⁻ (> 0 stable, 0 at
//! flutter), the discrete analogue of the Zimmerman–Weissenburger margin: with
//! 1 − z_i z_j = −(λ_i + λ_j) Δt + O(Δt²),
//!
//! FMDS / Δt⁶ → ∏_{i<j} −(λ_i + λ_j) = 4 σ₁σ₂ |λ₁ + λ₂|² |λ₁ + λ̄₂|²  (Δt → 0),
//!
//! the Orlando product (Hurwitz determinant Δ₃ of the continuous quartic). [`Fmds`]
//! reports FMDS itself and the sampling-independent normalisation
//! FMDS / (Δt⁶ ω̄⁶), ω̄² = (|λ₁|² + |λ₂|²)/2.
//!
//! Sampling: the roots are resolvable when the dominant period spans roughly 5–30 samples;
//! decimate a densely sampled record (e.g. the Newmark history at T_min/π²) before the fit.
//!
//! # Envelope shape parameter (the dissertation eqs. 2.58–2.62; Cooper, Emmett, Wright &
//! Schofield, J. Aircraft 30(5), 1993)
//!
//! With the envelope E(t) ≥ 0 of the response over a record of length t_max (t from the
//! start of the record), its centroid is t̄ = ∫₀^{t_max} t E dt / ∫₀^{t_max} E dt and
//!
//! S* = t_max / t̄ − 2.
//!
//! A constant envelope (neutral stability) has t̄ = t_max/2 and S* = 0; a decaying one has
//! its centroid early, S* > 0; a growing one S* < 0. For E = e^{σt}, with d = −σ t_max,
//! t̄ = t_max (1/d − 1/(eᵈ − 1)), so S* = 1/(1/d − 1/(eᵈ − 1)) − 2 = d/3 + d²/18 + O(d³): near
//! flutter S* is proportional to the damping, which is what makes it extrapolable.
//! Here t_max is the record length (the dissertation's "maximum time" of the record), not
//! the time of the envelope's peak.
//!
//! Two envelopes are offered ([`EnvelopeMethod`]):
//! * analytic signal: E = |y + i H\[y\]|, H the discrete Hilbert transform (DFT, zero the
//!   negative frequencies, double the positive ones; Bluestein's algorithm for any N). The
//!   DFT treats the record as periodic, so E carries Gibbs ripple near both ends where
//!   y(0) ≠ y(t_max); the centroid integral uses the trapezoidal rule on the samples.
//! * peaks: the half-cycle peaks of [`half_cycle_peaks`] joined log-linearly
//!   (E = A_i (A_{i+1}/A_i)^{(t − t_i)/(t_{i+1} − t_i)}, exact for an exponential envelope)
//!   and integrated in closed form; the record runs from the first to the last peak.
//!
//! # Growth rate by an envelope fit
//!
//! [`growth_rate`]: the half-cycle peaks (largest |y| between successive sign changes,
//! refined by a parabola through the three samples around it) inside a stated window
//! [t₀, t₁]; the least-squares line ln A_i = c + σ t_i gives the growth rate σ [1/s]
//! (σ > 0 growing, σ < 0 decaying) and its standard error; the mean spacing of the sign
//! changes gives the damped frequency ω_d, and ζ = −σ / √(σ² + ω_d²). For
//! y = A e^{σt} sin(ω_d t + φ) the extrema are π/ω_d apart with |y| = A e^{σ t_i} |sin ψ|,
//! ψ a fixed phase, so ln A_i is exactly linear in t_i: the estimate is exact up to the
//! parabolic refinement. With several modes the fit returns the rate of the envelope, i.e.
//! of the dominant mode once the others have decayed within the window.

use crate::coupling::stability::eigen::{eigen, EigenError};
use nalgebra::{Complex, DMatrix, DVector, Matrix3};
use std::f64::consts::PI;
use std::fmt;

/// Why a metric could not be computed.
#[derive(Clone, Debug, PartialEq)]
pub enum TimeHistoryError {
    /// Too few samples (or peaks) for the method.
    TooShort { needed: usize, got: usize },
    /// A sample is NaN or infinite.
    NonFinite { index: usize },
    /// Δt is not a finite positive number.
    InvalidStep { dt: f64 },
    /// The window [start, end] is empty or not finite.
    InvalidWindow { start: f64, end: f64 },
    /// The AR(4) regression is rank deficient (e.g. a single-mode signal, for which only
    /// two of the four roots are determined): ratio of the smallest to the largest
    /// singular value.
    RankDeficient { singular_value_ratio: f64 },
    /// The envelope is identically zero.
    ZeroSignal,
    /// The roots of the AR polynomial could not be computed (non-finite coefficients).
    Roots(EigenError),
}

impl fmt::Display for TimeHistoryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TimeHistoryError::TooShort { needed, got } => {
                write!(f, "time history too short: {got} given, {needed} needed")
            }
            TimeHistoryError::NonFinite { index } => {
                write!(f, "time history: sample {index} is not finite")
            }
            TimeHistoryError::InvalidStep { dt } => {
                write!(f, "time history: sampling interval {dt} is not positive")
            }
            TimeHistoryError::InvalidWindow { start, end } => {
                write!(f, "time history: window [{start}, {end}] s is empty")
            }
            TimeHistoryError::RankDeficient {
                singular_value_ratio,
            } => write!(
                f,
                "AR(4) regression is rank deficient (singular value ratio {singular_value_ratio:.3e}): the record does not hold two modes"
            ),
            TimeHistoryError::ZeroSignal => write!(f, "time history: the envelope is zero"),
            TimeHistoryError::Roots(e) => write!(f, "AR(4) polynomial roots: {e}"),
        }
    }
}

impl std::error::Error for TimeHistoryError {}

fn check(y: &[f64], dt: f64, needed: usize) -> Result<(), TimeHistoryError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(TimeHistoryError::InvalidStep { dt });
    }
    if y.len() < needed {
        return Err(TimeHistoryError::TooShort {
            needed,
            got: y.len(),
        });
    }
    if let Some(index) = y.iter().position(|v| !v.is_finite()) {
        return Err(TimeHistoryError::NonFinite { index });
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// FMDS
// ---------------------------------------------------------------------------------------

/// Singular-value ratio below which the AR(4) regression counts as rank deficient
/// (a few hundred units of round-off of the SVD).
const RANK_TOLERANCE: f64 = 1e3 * f64::EPSILON;

/// The least-squares AR(4) model of a record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArModel {
    /// (a₁, a₂, a₃, a₄) of y_k + Σ a_i y_{k−i} = e_k.
    pub coefficients: [f64; 4],
    /// RMS of the one-step prediction residual e_k, and of y (same units as y).
    pub residual_rms: f64,
    pub signal_rms: f64,
    /// Smallest / largest singular value of the regression matrix.
    pub singular_value_ratio: f64,
}

/// Least-squares AR(4) fit (the AR part of the ARMA(4, m) model; see the module notes).
pub fn fit_ar4(y: &[f64]) -> Result<ArModel, TimeHistoryError> {
    check(y, 1.0, 9)?;
    let rows = y.len() - 4;
    let scale = y.iter().map(|v| v.abs()).fold(0.0, f64::max);
    if scale == 0.0 {
        return Err(TimeHistoryError::ZeroSignal);
    }
    let a = DMatrix::from_fn(rows, 4, |r, c| y[r + 3 - c] / scale);
    let b = DVector::from_fn(rows, |r, _| -y[r + 4] / scale);
    let svd = a.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    let ratio = smin / smax;
    if ratio.is_nan() || ratio <= RANK_TOLERANCE {
        return Err(TimeHistoryError::RankDeficient {
            singular_value_ratio: ratio,
        });
    }
    let x = svd
        .solve(&b, 0.0)
        .map_err(|_| TimeHistoryError::RankDeficient {
            singular_value_ratio: ratio,
        })?;
    let residual = &a * &x - &b;
    let coefficients = [x[0], x[1], x[2], x[3]];
    Ok(ArModel {
        coefficients,
        residual_rms: scale * (residual.norm_squared() / rows as f64).sqrt(),
        signal_rms: (y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64).sqrt(),
        singular_value_ratio: ratio,
    })
}

/// Jury's stability conditions of P(z) = z⁴ + a₁z³ + a₂z² + a₃z + a₄ (module notes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JuryConditions {
    /// P(1) and P(−1).
    pub p_at_one: f64,
    pub p_at_minus_one: f64,
    /// 1 + a₄ and 1 − a₄ (the 1 × 1 inners of X₃ ± Y₃).
    pub inner_plus: f64,
    pub inner_minus: f64,
    /// det(X₃ + Y₃).
    pub det_plus: f64,
    /// det(X₃ − Y₃) = ∏_{i<j}(1 − z_i z_j): the FMDS.
    pub det_minus: f64,
}

impl JuryConditions {
    /// Of the quartic with coefficients (a₁, a₂, a₃, a₄).
    pub fn new(a: [f64; 4]) -> Self {
        let [a1, a2, a3, a4] = a;
        // p4 = 1, p3 = a1, p2 = a2, p1 = a3, p0 = a4.
        let x = Matrix3::new(1.0, a1, a2, 0.0, 1.0, a1, 0.0, 0.0, 1.0);
        let y = Matrix3::new(0.0, 0.0, a4, 0.0, a4, a3, a4, a3, a2);
        Self {
            p_at_one: 1.0 + a1 + a2 + a3 + a4,
            p_at_minus_one: 1.0 - a1 + a2 - a3 + a4,
            inner_plus: 1.0 + a4,
            inner_minus: 1.0 - a4,
            det_plus: (x + y).determinant(),
            det_minus: (x - y).determinant(),
        }
    }

    /// All roots strictly inside the unit circle: Jury's conditions for n = 4 (module
    /// notes).
    pub fn stable(&self) -> bool {
        self.p_at_one > 0.0
            && self.p_at_minus_one > 0.0
            && self.inner_plus > 0.0
            && self.inner_minus > 0.0
            && self.det_plus > 0.0
            && self.det_minus > 0.0
    }
}

/// The flutter margin for discrete systems of a record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fmds {
    /// FMDS = det(X₃ − Y₃) (> 0 stable, 0 at flutter; dimensionless, scales as Δt⁶).
    pub fmds: f64,
    /// FMDS / (Δt⁶ ω̄⁶), ω̄² = (|λ₁|² + |λ₂|²)/2: the sampling-independent form.
    pub normalised: f64,
    pub ar: ArModel,
    pub jury: JuryConditions,
    /// Sampling interval of the record \[s\].
    pub dt: f64,
    /// Roots z_i of P(z), and the continuous eigenvalues λ_i = ln z_i / Δt [1/s], sorted by
    /// |Im λ| (conjugates adjacent, Im ≥ 0 first).
    pub roots: [Complex<f64>; 4],
    pub eigenvalues: [Complex<f64>; 4],
}

/// FMDS of a record sampled at `dt` \[s\] (module notes).
pub fn fmds(y: &[f64], dt: f64) -> Result<Fmds, TimeHistoryError> {
    check(y, dt, 9)?;
    let ar = fit_ar4(y)?;
    let jury = JuryConditions::new(ar.coefficients);
    let mut roots = quartic_roots(ar.coefficients).map_err(TimeHistoryError::Roots)?;
    let mut eigenvalues = roots.map(|z| z.ln() / dt);
    let mut order = [0usize, 1, 2, 3];
    order.sort_by(|&i, &j| {
        let (a, b) = (eigenvalues[i], eigenvalues[j]);
        a.im.abs()
            .total_cmp(&b.im.abs())
            .then(b.im.total_cmp(&a.im))
    });
    roots = order.map(|i| roots[i]);
    eigenvalues = order.map(|i| eigenvalues[i]);
    let w2 = eigenvalues.iter().map(|l| l.norm_sqr()).sum::<f64>() / 4.0;
    Ok(Fmds {
        fmds: jury.det_minus,
        normalised: jury.det_minus / (dt.powi(6) * w2.powi(3)),
        ar,
        jury,
        dt,
        roots,
        eigenvalues,
    })
}

/// Roots of z⁴ + a₁z³ + a₂z² + a₃z + a₄ as the eigenvalues of its companion matrix C
/// ([`crate::coupling::stability::eigen::eigen`]: balanced Francis QR with exceptional shifts, residuals checked,
/// so spectra symmetric about the origin such as z⁴ + a₂z² + a₄ need no special case).
pub fn quartic_roots(a: [f64; 4]) -> Result<[Complex<f64>; 4], EigenError> {
    let [a1, a2, a3, a4] = a;
    let companion = DMatrix::from_row_slice(
        4,
        4,
        &[
            -a1, -a2, -a3, -a4, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
        ],
    );
    let e = eigen(&companion)?.values;
    Ok([e[0], e[1], e[2], e[3]])
}

// ---------------------------------------------------------------------------------------
// DFT, analytic signal
// ---------------------------------------------------------------------------------------

/// In-place radix-2 FFT (length a power of two): X_k = Σ x_n e^{∓2πi nk/N} (− forward).
fn fft_pow2(a: &mut [Complex<f64>], inverse: bool) {
    let n = a.len();
    debug_assert!(n.is_power_of_two());
    let mut j = 0usize;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            a.swap(i, j);
        }
    }
    let sign = if inverse { 1.0 } else { -1.0 };
    let mut len = 2;
    while len <= n {
        let ang = sign * 2.0 * PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                // Twiddles computed directly (no recurrence drift).
                let w = Complex::from_polar(1.0, ang * k as f64);
                let u = a[start + k];
                let v = a[start + k + len / 2] * w;
                a[start + k] = u + v;
                a[start + k + len / 2] = u - v;
            }
        }
        len <<= 1;
    }
}

/// Forward DFT of any length (Bluestein's chirp-z algorithm for non-powers of two).
pub fn dft(x: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let n = x.len();
    if n <= 1 {
        return x.to_vec();
    }
    if n.is_power_of_two() {
        let mut a = x.to_vec();
        fft_pow2(&mut a, false);
        return a;
    }
    // nk = (n² + k² − (k − n)²)/2: X_k = b̄_k Σ_n (x_n b̄_n) b_{k−n}, b_m = e^{iπ m²/N}.
    let chirp = |m: usize| -> Complex<f64> {
        let m2 = ((m as u128 * m as u128) % (2 * n as u128)) as f64;
        Complex::from_polar(1.0, PI * m2 / n as f64)
    };
    let b: Vec<Complex<f64>> = (0..n).map(chirp).collect();
    let m = (2 * n - 1).next_power_of_two();
    let mut fa = vec![Complex::new(0.0, 0.0); m];
    let mut fb = vec![Complex::new(0.0, 0.0); m];
    for i in 0..n {
        fa[i] = x[i] * b[i].conj();
    }
    fb[0] = b[0];
    for i in 1..n {
        fb[i] = b[i];
        fb[m - i] = b[i];
    }
    fft_pow2(&mut fa, false);
    fft_pow2(&mut fb, false);
    for (a, b) in fa.iter_mut().zip(&fb) {
        *a *= *b;
    }
    fft_pow2(&mut fa, true);
    (0..n).map(|k| fa[k] * b[k].conj() / m as f64).collect()
}

/// Inverse DFT x_n = (1/N) Σ X_k e^{2πi nk/N}.
pub fn idft(x: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let n = x.len() as f64;
    let conj: Vec<Complex<f64>> = x.iter().map(|v| v.conj()).collect();
    dft(&conj).into_iter().map(|v| v.conj() / n).collect()
}

/// The discrete analytic signal y + i H\[y\] (Marple, IEEE Trans. Signal Process. 47, 1999):
/// DFT, keep X₀ (and X_{N/2} for even N), double 0 < k < N/2, zero the rest, inverse DFT.
pub fn analytic_signal(y: &[f64]) -> Vec<Complex<f64>> {
    let n = y.len();
    let x: Vec<Complex<f64>> = y.iter().map(|&v| Complex::new(v, 0.0)).collect();
    let mut spec = dft(&x);
    for (k, s) in spec.iter_mut().enumerate() {
        let h = if k == 0 || (n % 2 == 0 && k == n / 2) {
            1.0
        } else if k < n.div_ceil(2) {
            2.0
        } else {
            0.0
        };
        *s *= h;
    }
    idft(&spec)
}

/// The analytic-signal envelope |y + i H\[y\]| of every sample.
pub fn analytic_envelope(y: &[f64]) -> Vec<f64> {
    analytic_signal(y).into_iter().map(|z| z.norm()).collect()
}

// ---------------------------------------------------------------------------------------
// Peaks, growth rate
// ---------------------------------------------------------------------------------------

/// One half-cycle peak: time \[s\] from the first sample and |y| there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    pub time: f64,
    pub amplitude: f64,
}

/// The peaks of the complete half-cycles of `y` (between successive sign changes; the
/// partial half-cycles before the first and after the last change are dropped), each the
/// largest |y| refined by the parabola through it and its neighbours; and the interpolated
/// times of the sign changes \[s\].
pub fn half_cycle_peaks(y: &[f64], dt: f64) -> Result<(Vec<Peak>, Vec<f64>), TimeHistoryError> {
    check(y, dt, 3)?;
    let positive = |v: f64| v >= 0.0;
    let mut crossings = Vec::new(); // index k: sign of y[k] differs from y[k−1]
    for k in 1..y.len() {
        if positive(y[k]) != positive(y[k - 1]) {
            crossings.push(k);
        }
    }
    let times: Vec<f64> = crossings
        .iter()
        .map(|&k| {
            let (a, b) = (y[k - 1], y[k]);
            (k as f64 - 1.0 + a / (a - b)) * dt
        })
        .collect();
    let mut peaks = Vec::with_capacity(crossings.len().saturating_sub(1));
    for w in crossings.windows(2) {
        let (lo, hi) = (w[0], w[1]); // half-cycle samples lo..hi (exclusive)
        let (mut km, mut am) = (lo, y[lo].abs());
        for (k, v) in y.iter().enumerate().take(hi).skip(lo) {
            if v.abs() > am {
                km = k;
                am = v.abs();
            }
        }
        let (mut t, mut a) = (km as f64 * dt, am);
        if km > lo && km + 1 < hi {
            let (f0, f1, f2) = (y[km - 1].abs(), am, y[km + 1].abs());
            let den = f0 - 2.0 * f1 + f2;
            if den < 0.0 {
                let d = 0.5 * (f0 - f2) / den;
                t = (km as f64 + d) * dt;
                a = f1 - 0.25 * (f0 - f2) * d;
            }
        }
        peaks.push(Peak {
            time: t,
            amplitude: a,
        });
    }
    Ok((peaks, times))
}

/// Growth rate of a record from the log of its half-cycle peak amplitudes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrowthRate {
    /// σ [1/s]: > 0 growing, < 0 decaying.
    pub sigma: f64,
    /// Standard error of σ from the fit residuals [1/s] (0 for an exact fit).
    pub sigma_std_error: f64,
    /// Damped frequency from the sign changes in the window \[Hz\].
    pub frequency_hz: f64,
    /// ζ = −σ / √(σ² + ω_d²).
    pub damping_ratio: f64,
    /// Peaks used.
    pub peaks: usize,
    /// Window \[s\] (from the first sample).
    pub window: (f64, f64),
}

/// Envelope growth-rate fit over `window` = [t₀, t₁] \[s\] (module notes).
pub fn growth_rate(y: &[f64], dt: f64, window: (f64, f64)) -> Result<GrowthRate, TimeHistoryError> {
    let (t0, t1) = window;
    if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
        return Err(TimeHistoryError::InvalidWindow { start: t0, end: t1 });
    }
    let (peaks, crossings) = half_cycle_peaks(y, dt)?;
    let used: Vec<&Peak> = peaks
        .iter()
        .filter(|p| p.time >= t0 && p.time <= t1 && p.amplitude > 0.0)
        .collect();
    if used.len() < 3 {
        return Err(TimeHistoryError::TooShort {
            needed: 3,
            got: used.len(),
        });
    }
    let n = used.len() as f64;
    let tm = used.iter().map(|p| p.time).sum::<f64>() / n;
    let lm = used.iter().map(|p| p.amplitude.ln()).sum::<f64>() / n;
    let stt: f64 = used.iter().map(|p| (p.time - tm).powi(2)).sum();
    let stl: f64 = used
        .iter()
        .map(|p| (p.time - tm) * (p.amplitude.ln() - lm))
        .sum();
    let sigma = stl / stt;
    let ssr: f64 = used
        .iter()
        .map(|p| (p.amplitude.ln() - lm - sigma * (p.time - tm)).powi(2))
        .sum();
    let sigma_std_error = if used.len() > 2 {
        (ssr / (n - 2.0) / stt).sqrt()
    } else {
        0.0
    };
    let inside: Vec<f64> = crossings
        .iter()
        .copied()
        .filter(|t| *t >= t0 && *t <= t1)
        .collect();
    let frequency_hz = if inside.len() >= 2 {
        (inside.len() - 1) as f64 / (2.0 * (inside[inside.len() - 1] - inside[0]))
    } else {
        // Peaks are half a period apart.
        (used.len() - 1) as f64 / (2.0 * (used[used.len() - 1].time - used[0].time))
    };
    let wd = 2.0 * PI * frequency_hz;
    Ok(GrowthRate {
        sigma,
        sigma_std_error,
        frequency_hz,
        damping_ratio: -sigma / (sigma * sigma + wd * wd).sqrt(),
        peaks: used.len(),
        window,
    })
}

// ---------------------------------------------------------------------------------------
// Shape parameter
// ---------------------------------------------------------------------------------------

/// How the envelope is formed (module notes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EnvelopeMethod {
    /// |y + i H\[y\]| over the whole record.
    #[default]
    Analytic,
    /// Half-cycle peaks joined log-linearly, from the first to the last peak.
    Peaks,
}

/// The envelope-function shape parameter of a record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeParameter {
    /// S* = t_max / t̄ − 2 (> 0 stable, 0 neutral, < 0 unstable).
    pub s_star: f64,
    /// Record length t_max \[s\] and envelope centroid t̄ \[s\], both from the record start.
    pub t_max: f64,
    pub centroid: f64,
}

/// S* of a record sampled at `dt` \[s\] (module notes).
pub fn shape_parameter(
    y: &[f64],
    dt: f64,
    method: EnvelopeMethod,
) -> Result<ShapeParameter, TimeHistoryError> {
    check(y, dt, 3)?;
    let (t_max, centroid) = match method {
        EnvelopeMethod::Analytic => {
            let e = analytic_envelope(y);
            let n = e.len();
            let (mut m0, mut m1) = (0.0, 0.0);
            for (k, ek) in e.iter().enumerate() {
                let w = if k == 0 || k == n - 1 { 0.5 } else { 1.0 };
                m0 += w * ek;
                m1 += w * ek * k as f64 * dt;
            }
            if m0 <= 0.0 {
                return Err(TimeHistoryError::ZeroSignal);
            }
            ((n - 1) as f64 * dt, m1 / m0)
        }
        EnvelopeMethod::Peaks => {
            let (peaks, _) = half_cycle_peaks(y, dt)?;
            if peaks.len() < 2 {
                return Err(TimeHistoryError::TooShort {
                    needed: 2,
                    got: peaks.len(),
                });
            }
            let origin = peaks[0].time;
            let (mut m0, mut m1) = (0.0, 0.0);
            for w in peaks.windows(2) {
                let (a, b) = (w[0], w[1]);
                let h = b.time - a.time;
                if a.amplitude <= 0.0 || b.amplitude <= 0.0 || h <= 0.0 {
                    continue;
                }
                let ta = a.time - origin;
                // E(ta + s) = A e^{r s}, s ∈ [0, h], r = ln(B/A)/h.
                let r = (b.amplitude / a.amplitude).ln() / h;
                let (i0, i1) = exp_moments(r, h);
                m0 += a.amplitude * i0;
                m1 += a.amplitude * (ta * i0 + i1);
            }
            if m0 <= 0.0 {
                return Err(TimeHistoryError::ZeroSignal);
            }
            (peaks[peaks.len() - 1].time - origin, m1 / m0)
        }
    };
    Ok(ShapeParameter {
        s_star: t_max / centroid - 2.0,
        t_max,
        centroid,
    })
}

/// ∫₀ʰ e^{rs} ds and ∫₀ʰ s e^{rs} ds, with series for small |r h| (no cancellation).
fn exp_moments(r: f64, h: f64) -> (f64, f64) {
    let x = r * h;
    if x.abs() < 1e-3 {
        // e^{x u} = Σ (x u)^j / j!, integrated over u ∈ [0, 1]: Σ x^j/(j+1)!, Σ x^j/(j!(j+2)).
        let (mut i0, mut i1, mut term) = (0.0, 0.0, 1.0);
        for j in 0..8 {
            if j > 0 {
                term *= x / j as f64;
            }
            i0 += term / (j + 1) as f64;
            i1 += term / (j + 2) as f64;
        }
        (h * i0, h * h * i1)
    } else {
        let e = x.exp();
        let i0 = (e - 1.0) / r;
        let i1 = (h * e) / r - (e - 1.0) / (r * r);
        (i0, i1)
    }
}

/// S* of the exact exponential envelope e^{σt} on [0, t_max] (module notes):
/// 1/(1/d − 1/(eᵈ − 1)) − 2, d = −σ t_max. For checks and for converting S* to a damping.
pub fn exponential_shape_parameter(sigma: f64, t_max: f64) -> f64 {
    let d = -sigma * t_max;
    if d.abs() < 1e-4 {
        // 1/d − 1/(eᵈ − 1) = 1/2 − d/12 + d³/720 − …
        return 1.0 / (0.5 - d / 12.0 + d.powi(3) / 720.0) - 2.0;
    }
    1.0 / (1.0 / d - 1.0 / d.exp_m1()) - 2.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Σ A_j e^{σ_j t} sin(ω_j t + φ_j) sampled at dt.
    fn modes(n: usize, dt: f64, m: &[(f64, f64, f64, f64)]) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                m.iter()
                    .map(|&(a, s, w, p)| a * (s * t).exp() * (w * t + p).sin())
                    .sum()
            })
            .collect()
    }

    #[test]
    fn dft_matches_the_definition_for_any_length() {
        for n in [1usize, 2, 5, 7, 12, 16, 31, 100] {
            let x: Vec<Complex<f64>> = (0..n)
                .map(|k| Complex::new((k as f64 * 0.7).sin() + 0.1 * k as f64, (k as f64).cos()))
                .collect();
            let fast = dft(&x);
            for (k, fk) in fast.iter().enumerate() {
                let exact: Complex<f64> = (0..n)
                    .map(|j| x[j] * Complex::from_polar(1.0, -2.0 * PI * (j * k) as f64 / n as f64))
                    .sum();
                assert!(
                    (fk - exact).norm() < 1e-10 * (1.0 + exact.norm()),
                    "n {n} k {k}"
                );
            }
            let back = idft(&fast);
            for k in 0..n {
                assert!((back[k] - x[k]).norm() < 1e-12 * (1.0 + x[k].norm()));
            }
        }
    }

    #[test]
    fn analytic_envelope_of_a_periodic_sinusoid_is_its_amplitude() {
        // 7 whole periods over 300 samples: the periodic extension is smooth, H[sin] = −cos.
        let n = 300;
        let y: Vec<f64> = (0..n)
            .map(|k| 2.5 * (2.0 * PI * 7.0 * k as f64 / n as f64 + 0.3).sin())
            .collect();
        for e in analytic_envelope(&y) {
            assert!((e - 2.5).abs() < 1e-10, "{e}");
        }
    }

    #[test]
    fn jury_minus_determinant_is_the_schur_cohn_product() {
        // Random quartics from two conjugate pairs, stable and unstable.
        for &(r1, t1, r2, t2) in &[
            (0.95, 0.3, 0.9, 0.5),
            (1.02, 0.3, 0.9, 0.5),
            (0.7, 2.0, 1.1, 0.2),
            (1.05, 1.0, 1.01, 0.4),
        ] {
            let z1 = Complex::from_polar(r1, t1);
            let z2 = Complex::from_polar(r2, t2);
            let z = [z1, z1.conj(), z2, z2.conj()];
            // (z − z1)(z − z̄1) = z² − 2 Re z1 z + |z1|².
            let (b1, c1) = (-2.0 * z1.re, z1.norm_sqr());
            let (b2, c2) = (-2.0 * z2.re, z2.norm_sqr());
            let a = [b1 + b2, c1 + c2 + b1 * b2, b1 * c2 + b2 * c1, c1 * c2];
            let j = JuryConditions::new(a);
            let mut prod = Complex::new(1.0, 0.0);
            for i in 0..4 {
                for k in i + 1..4 {
                    prod *= Complex::new(1.0, 0.0) - z[i] * z[k];
                }
            }
            assert!(prod.im.abs() < 1e-12);
            assert!(
                (j.det_minus - prod.re).abs() < 1e-12,
                "{} vs {}",
                j.det_minus,
                prod.re
            );
            let inside = r1 < 1.0 && r2 < 1.0;
            assert_eq!(j.stable(), inside, "{r1} {r2}");
            // Exactly one pair outside: the FMDS alone changes sign.
            let one_out = (r1 > 1.0) != (r2 > 1.0);
            assert_eq!(j.det_minus < 0.0, one_out);
            assert!(j.p_at_one > 0.0 && j.p_at_minus_one > 0.0);
        }
    }

    #[test]
    fn jury_conditions_agree_with_the_root_moduli() {
        // Products of two quadratics z² + b z + c over a grid that includes real and complex
        // pairs inside and outside the unit circle.
        let mut counts = [0usize; 2];
        let mut unconverged = 0;
        for ib in 0..=16 {
            for ic in 0..=16 {
                for jb in (0..=16).step_by(3) {
                    for jc in (0..=16).step_by(3) {
                        let (b1, c1) = (-2.2 + 0.275 * ib as f64, -1.3 + 0.1625 * ic as f64);
                        let (b2, c2) = (-2.2 + 0.275 * jb as f64, -1.3 + 0.1625 * jc as f64);
                        let a = [b1 + b2, c1 + c2 + b1 * b2, b1 * c2 + b2 * c1, c1 * c2];
                        let Ok(roots) = quartic_roots(a) else {
                            unconverged += 1;
                            continue;
                        };
                        let rmax = roots.iter().map(|z| z.norm()).fold(0.0, f64::max);
                        if (rmax - 1.0).abs() < 1e-6 {
                            continue; // on the boundary: either answer is right
                        }
                        let stable = JuryConditions::new(a).stable();
                        assert_eq!(stable, rmax < 1.0, "{a:?}: max |z| = {rmax}");
                        counts[usize::from(stable)] += 1;
                    }
                }
            }
        }
        assert!(counts[0] > 100 && counts[1] > 100, "{counts:?}");
        assert_eq!(unconverged, 0);
    }

    #[test]
    fn fmds_identifies_two_modes_and_flips_sign_with_the_damping() {
        // Two modes (20 and 31 Hz) sampled 12 to 18 times per period.
        let dt = 1.0 / 600.0;
        let (w1, w2) = (2.0 * PI * 31.0, 2.0 * PI * 20.0);
        let mut previous: Option<f64> = None;
        for &s1 in &[-3.0, -1.0, -0.2, 0.2, 1.0, 3.0] {
            let s2 = -4.0;
            let y = modes(1200, dt, &[(1.0, s1, w1, 0.2), (0.7, s2, w2, 1.1)]);
            let f = fmds(&y, dt).unwrap();
            // The identified eigenvalues are the two modes.
            let mut found: Vec<Complex<f64>> = f
                .eigenvalues
                .iter()
                .copied()
                .filter(|l| l.im > 0.0)
                .collect();
            found.sort_by(|a, b| a.im.total_cmp(&b.im));
            assert_eq!(found.len(), 2);
            assert!((found[0] - Complex::new(s2, w2)).norm() < 1e-6, "{found:?}");
            assert!((found[1] - Complex::new(s1, w1)).norm() < 1e-6, "{found:?}");
            // FMDS = the Schur–Cohn product of the exact roots; its continuous limit.
            let l = [
                Complex::new(s1, w1),
                Complex::new(s1, -w1),
                Complex::new(s2, w2),
                Complex::new(s2, -w2),
            ];
            let one = Complex::new(1.0, 0.0);
            let mut exact = one;
            for i in 0..4 {
                for k in i + 1..4 {
                    exact *= one - ((l[i] + l[k]) * dt).exp();
                }
            }
            let exact = exact.re;
            assert!(
                (f.fmds - exact).abs() < 1e-6 * exact.abs(),
                "{} vs {exact}",
                f.fmds
            );
            assert_eq!(f.fmds > 0.0, s1 < 0.0, "s1 = {s1}: FMDS {}", f.fmds);
            assert_eq!(f.jury.stable(), s1 < 0.0);
            // Monotone through the flutter point as the damping of mode 1 falls.
            if let Some(p) = previous {
                assert!(f.fmds < p);
            }
            previous = Some(f.fmds);
        }
    }

    #[test]
    fn fmds_normalisation_tends_to_the_orlando_product() {
        let (s1, w1, s2, w2) = (-0.5, 2.0 * PI * 31.0, -4.0, 2.0 * PI * 20.0);
        let cont = 4.0
            * s1
            * s2
            * Complex::new(s1 + s2, w1 + w2).norm_sqr()
            * Complex::new(s1 + s2, w1 - w2).norm_sqr();
        let wbar2 = (s1 * s1 + w1 * w1 + s2 * s2 + w2 * w2) / 2.0;
        let exact = cont / wbar2.powi(3);
        let mut errors = Vec::new();
        for &dt in &[1.0 / 300.0, 1.0 / 600.0, 1.0 / 1200.0] {
            let y = modes(
                (0.8 / dt) as usize,
                dt,
                &[(1.0, s1, w1, 0.2), (0.7, s2, w2, 1.1)],
            );
            let f = fmds(&y, dt).unwrap();
            errors.push((f.normalised - exact).abs() / exact);
        }
        // First-order convergence in Δt (1 − e^{xΔt} = −xΔt (1 + xΔt/2 + …)).
        assert!(
            errors[1] < 0.6 * errors[0] && errors[2] < 0.6 * errors[1],
            "{errors:?}"
        );
    }

    #[test]
    fn fmds_rejects_a_single_mode() {
        let y = modes(500, 1e-3, &[(1.0, -1.0, 2.0 * PI * 20.0, 0.0)]);
        assert!(matches!(
            fmds(&y, 1e-3),
            Err(TimeHistoryError::RankDeficient { .. })
        ));
    }

    #[test]
    fn growth_rate_of_damped_and_growing_sinusoids() {
        let dt = 1e-4;
        for &(sigma, f) in &[
            (-8.0, 110.0),
            (-0.5, 110.0),
            (0.0, 60.0),
            (0.7, 110.0),
            (5.0, 27.0),
        ] {
            let w = 2.0 * PI * f;
            let y = modes(4000, dt, &[(1e-3, sigma, w, 0.4)]);
            let g = growth_rate(&y, dt, (0.05, 0.35)).unwrap();
            let wd = w;
            let zeta = -sigma / (sigma * sigma + wd * wd).sqrt();
            assert!((g.sigma - sigma).abs() < 1e-3, "σ {} vs {sigma}", g.sigma);
            assert!(
                (g.frequency_hz - f).abs() < 1e-3 * f,
                "f {} vs {f}",
                g.frequency_hz
            );
            assert!((g.damping_ratio - zeta).abs() < 1e-5);
            assert!(g.peaks >= 2 * (0.3 * f) as usize - 1);
        }
    }

    #[test]
    fn growth_rate_of_two_modes_follows_the_surviving_one() {
        // A strongly damped 190 Hz mode on top of a slowly growing 110 Hz one.
        let dt = 1e-4;
        let y = modes(
            4000,
            dt,
            &[
                (1.0, 0.8, 2.0 * PI * 110.0, 0.0),
                (0.3, -60.0, 2.0 * PI * 190.0, 0.5),
            ],
        );
        let g = growth_rate(&y, dt, (0.12, 0.4)).unwrap();
        assert!((g.sigma - 0.8).abs() < 0.01, "{}", g.sigma);
        assert!(g.sigma > 0.0);
    }

    #[test]
    fn growth_rate_rejects_bad_windows_and_short_records() {
        let y = modes(400, 1e-3, &[(1.0, 0.0, 2.0 * PI * 10.0, 0.1)]);
        assert!(matches!(
            growth_rate(&y, 1e-3, (0.3, 0.1)),
            Err(TimeHistoryError::InvalidWindow { .. })
        ));
        assert!(matches!(
            growth_rate(&y, 1e-3, (0.0, 0.05)),
            Err(TimeHistoryError::TooShort { .. })
        ));
        assert!(matches!(
            growth_rate(&y, 0.0, (0.0, 0.3)),
            Err(TimeHistoryError::InvalidStep { .. })
        ));
    }

    #[test]
    fn shape_parameter_of_exponential_envelopes() {
        let dt = 1e-4;
        let f = 110.0;
        let mut last = f64::INFINITY;
        for &sigma in &[-10.0, -3.0, -0.5, 0.5, 3.0, 10.0] {
            // Peaks: the record from the first to the last peak carries the exact envelope.
            let y = modes(3001, dt, &[(1.0, sigma, 2.0 * PI * f, 0.0)]);
            let p = shape_parameter(&y, dt, EnvelopeMethod::Peaks).unwrap();
            let exact = exponential_shape_parameter(sigma, p.t_max);
            assert!(
                (p.s_star - exact).abs() < 1e-6,
                "σ {sigma}: {} vs {exact}",
                p.s_star
            );
            assert_eq!(p.s_star > 0.0, sigma < 0.0);
            // Analytic: Gibbs ripple at the ends of the record, confined to a fixed number
            // of cycles: the sign is right and the error halves with each doubling of the
            // number of cycles in the record.
            let mut previous_error = f64::INFINITY;
            for cycles in [1.0, 2.0, 4.0, 8.0] {
                let yy = modes(3001, dt, &[(1.0, sigma, 2.0 * PI * f * cycles, 0.0)]);
                let a = shape_parameter(&yy, dt, EnvelopeMethod::Analytic).unwrap();
                let exact = exponential_shape_parameter(sigma, a.t_max);
                assert_eq!(a.s_star > 0.0, sigma < 0.0, "σ {sigma}: {}", a.s_star);
                let error = (a.s_star - exact).abs();
                assert!(
                    error < 0.6 * previous_error,
                    "σ {sigma}: {error} after {previous_error}"
                );
                previous_error = error;
            }
            assert!(p.s_star < last);
            last = p.s_star;
        }
        // Neutral: S* = 0; small damping: S* = d/3 + d²/18 + c d³ with |c| < 0.01, on both
        // branches of the evaluation (series below |d| = 1e−4).
        assert!(exponential_shape_parameter(0.0, 1.0).abs() < 1e-15);
        for d in [-0.1f64, -1e-3, -5e-5, 5e-5, 1e-3, 0.1] {
            let s = exponential_shape_parameter(-d, 1.0);
            let series = d / 3.0 + d * d / 18.0;
            assert!(
                (s - series).abs() <= 0.01 * d.abs().powi(3) + 1e-14,
                "d {d}: {s} vs {series}"
            );
        }
    }

    #[test]
    fn shape_parameter_of_two_modes_changes_sign_with_the_damping_of_one() {
        let dt = 2e-4;
        for &s1 in &[-2.0, 2.0] {
            let y = modes(
                5000,
                dt,
                &[
                    (1.0, s1, 2.0 * PI * 110.0, 0.0),
                    (0.5, -30.0, 2.0 * PI * 150.0, 0.7),
                ],
            );
            // Once mode 2 has decayed (t > 0.2 s) S* follows mode 1.
            let tail = &y[1000..];
            for m in [EnvelopeMethod::Analytic, EnvelopeMethod::Peaks] {
                let p = shape_parameter(tail, dt, m).unwrap();
                assert_eq!(p.s_star > 0.0, s1 < 0.0, "{m:?} {s1}: {}", p.s_star);
            }
        }
    }
}
