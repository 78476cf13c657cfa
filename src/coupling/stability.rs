//! Linearised stability: the LTI aeroelastic system about a static equilibrium, its
//! eigenvalues, the Zimmerman–Weissenburger flutter margin and the flutter point by root
//! tracking over dynamic pressure (physics.md §7; the dissertation §2.9 and §4.5).
//!
//! About an equilibrium x_e, with K_a = ∂Q/∂x and C_a = ∂Q/∂ẋ exact (dual numbers):
//! ẍ + (C_s − C_a) ẋ + (Ω² − K_a) x = 0, C_s = diag(2 ζ_s ω). The state matrix
//! A = [[0, I], [−(Ω² − K_a), −(C_s − C_a)]] has eigenvalues λ = −ζ ω_n ± i ω_d.
//!
//! With the lifting-surface correction ([`super::correction`]) in its time-domain form,
//! M ẍ + D ẋ + S x = Σ_l L_l x_l, ẋ_l = ẋ − λ_l x_l, with M = I − q(b/U)² A₂,
//! D = C_s − C_a − q(b/U) A₁, S = Ω² − K_a − q A₀, L_l = q A_{2+l}: the state
//! z = [x; ẋ; x_1 … x_L] has the (2 + L) n × (2 + L) n matrix
//! A = [[0, I, 0…], [−M⁻¹S, −M⁻¹D, M⁻¹L_1 …], [0, I, −λ_1 I, …], …].

use super::aeroelastic::{AeroelasticModel, D8, DUAL_WIDTH};
use super::correction::{CorrectionOperators, ModalCorrection};
use super::equilibrium::{
    modal_equilibrium, EquilibriumError, EquilibriumParams, ModalEquilibrium,
};
use crate::aerodynamics::gas::free_stream::{FlowCondition, FlowError, FreeStream};
use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use nalgebra::{Complex, DMatrix};
use std::fmt;

/// Damping ratio below −this counts as unstable in the sweep (round-off of the eigen
/// solver leaves |ζ| ~ 1e−15 for the undamped structure in still air).
pub const UNSTABLE_DAMPING: f64 = 1e-9;

/// The LTI system about an equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearisation {
    /// Modal count n.
    pub n: usize,
    /// Equilibrium.
    pub equilibrium: ModalEquilibrium,
    /// ∂Q/∂ẋ of the SE/LPT loads (row-major n × n).
    pub c_aero: Vec<f64>,
    /// Stiffness S and damping D of the LTI system (row-major n × n; module docs).
    pub stiffness: Vec<f64>,
    pub damping: Vec<f64>,
    /// Mass M = I − q(b/U)² A₂ (row-major n × n; the identity without the correction).
    pub mass: Vec<f64>,
    /// The correction's lag terms (λ_l \[1/s\], L_l row-major n × n).
    pub lags: Vec<(f64, Vec<f64>)>,
}

/// One aeroelastic mode of the LTI system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroelasticMode {
    /// Eigenvalue λ = σ + i ω_d [1/s] (the member of the pair with ω_d ≥ 0).
    pub eigenvalue: Complex<f64>,
    /// Damped frequency ω_d / 2π \[Hz\].
    pub frequency_hz: f64,
    /// Damping ratio ζ = −σ / |λ|.
    pub damping_ratio: f64,
}

impl AeroelasticMode {
    fn from_eigenvalue(l: Complex<f64>) -> Self {
        let mag = l.norm();
        Self {
            eigenvalue: l,
            frequency_hz: l.im / (2.0 * std::f64::consts::PI),
            damping_ratio: if mag > 0.0 { -l.re / mag } else { 0.0 },
        }
    }
}

/// Errors of the stability analysis.
#[derive(Clone, Debug, PartialEq)]
pub enum StabilityError {
    Flow(FlowError),
    Equilibrium {
        q: f64,
        error: EquilibriumError,
    },
    /// The QR iteration of the state matrix did not converge within its cap.
    Eigenvalues {
        size: usize,
        max_iterations: usize,
    },
}

impl fmt::Display for StabilityError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StabilityError::Flow(e) => write!(f, "stability analysis: {e}"),
            StabilityError::Equilibrium { q, error } => {
                write!(f, "stability analysis at q = {q:.1} Pa: {error}")
            }
            StabilityError::Eigenvalues {
                size,
                max_iterations,
            } => write!(
                f,
                "stability analysis: the eigenvalues of the {size} x {size} state matrix did not converge in {max_iterations} QR iterations"
            ),
        }
    }
}

impl std::error::Error for StabilityError {}

/// Linearises about the static equilibrium at `fs` (found from `x0` by Newton), with the
/// lifting-surface correction's operators at `fs` if given.
pub fn linearise(
    model: &AeroelasticModel,
    fs: &FreeStream,
    correction: Option<&CorrectionOperators>,
    x0: &[f64],
    structural_damping: f64,
    params: EquilibriumParams,
) -> Result<Linearisation, EquilibriumError> {
    let n = model.mode_count();
    let eq = modal_equilibrium(model, fs, correction, x0, params)?;
    // K_aero at x_e is the equilibrium's own (its final dual pass is at x_e, the pass that
    // `jacobians` would repeat: the same numbers): only C_aero needs evaluating, in ⌈n/8⌉
    // velocity-only passes instead of ⌈2n/8⌉ (equal to round-off: the constant-input path
    // of the shock relations rounds differently in the last bits).
    let k_aero = &eq.k_aero;
    let c_aero = damping_jacobian(model, fs, &eq.x).map_err(EquilibriumError::Aerodynamics)?;
    let w = model.omega();
    let mut stiffness = vec![0.0; n * n];
    let mut damping = vec![0.0; n * n];
    let mut mass = vec![0.0; n * n];
    for (r, w_r) in w.iter().enumerate() {
        for c in 0..n {
            let diag = r == c;
            let i = r * n + c;
            let (kc, cc, mc) = correction.map_or((0.0, 0.0, 0.0), |k| {
                (k.stiffness[i], k.damping[i], k.mass[i])
            });
            stiffness[i] = if diag { w_r * w_r } else { 0.0 } - k_aero[i] - kc;
            damping[i] = if diag {
                2.0 * structural_damping * w_r
            } else {
                0.0
            } - c_aero[i]
                - cc;
            mass[i] = f64::from(u8::from(diag)) - mc;
        }
    }
    let lags = correction.map_or_else(Vec::new, |k| {
        k.lags
            .iter()
            .map(|(rate, m)| (*rate, m[..n * n].to_vec()))
            .collect()
    });
    Ok(Linearisation {
        n,
        equilibrium: eq,
        c_aero,
        stiffness,
        damping,
        mass,
        lags,
    })
}

/// C_aero = ∂Q/∂ẋ at (x, ẋ = 0) (row-major n × n), by forward-mode dual numbers seeded in
/// the velocity directions only (the velocity columns of
/// [`AeroelasticModel::jacobians`]).
fn damping_jacobian(
    model: &AeroelasticModel,
    fs: &FreeStream,
    x: &[f64],
) -> Result<Vec<f64>, OutOfEnvelope> {
    let n = model.mode_count();
    let mut ws = model.workspace::<D8>();
    let xd: Vec<D8> = x.iter().map(|&v| D8::constant(v)).collect();
    let mut xdd = vec![D8::constant(0.0); n];
    let mut c_aero = vec![0.0; n * n];
    for start in (0..n).step_by(DUAL_WIDTH) {
        for (k, v) in xdd.iter_mut().enumerate() {
            *v = D8::constant(0.0);
            if (start..start + DUAL_WIDTH).contains(&k) {
                v.eps[k - start] = 1.0;
            }
        }
        model.modal_loads(fs, &xd, &xdd, &mut ws)?;
        for row in 0..n {
            for slot in 0..DUAL_WIDTH {
                let dir = start + slot;
                if dir < n {
                    c_aero[row * n + dir] = ws.q[row].eps[slot];
                }
            }
        }
    }
    Ok(c_aero)
}

impl Linearisation {
    /// Size of the state z = [x; ẋ; x_1 … x_L]: (2 + L) n.
    pub fn state_size(&self) -> usize {
        (2 + self.lags.len()) * self.n
    }

    /// The state matrix A of ż = A z, z = [x; ẋ; x_1 … x_L] (module docs); 2n × 2n without
    /// the correction.
    pub fn state_matrix(&self) -> DMatrix<f64> {
        let n = self.n;
        let size = self.state_size();
        // The ẍ rows, M⁻¹ [−S, −D, L_1, …], in the columns of z.
        let mut rows = DMatrix::<f64>::zeros(n, size);
        for r in 0..n {
            for c in 0..n {
                rows[(r, c)] = -self.stiffness[r * n + c];
                rows[(r, n + c)] = -self.damping[r * n + c];
                for (l, (_, lm)) in self.lags.iter().enumerate() {
                    rows[(r, (2 + l) * n + c)] = lm[r * n + c];
                }
            }
        }
        if !self.mass_is_identity() {
            let m = DMatrix::from_row_slice(n, n, &self.mass);
            rows = m
                .lu()
                .solve(&rows)
                .unwrap_or_else(|| DMatrix::from_element(n, size, f64::NAN));
        }
        let mut a = DMatrix::<f64>::zeros(size, size);
        for r in 0..n {
            a[(r, n + r)] = 1.0;
            for c in 0..size {
                a[(n + r, c)] = rows[(r, c)];
            }
        }
        for (l, (rate, _)) in self.lags.iter().enumerate() {
            let base = (2 + l) * n;
            for r in 0..n {
                a[(base + r, n + r)] = 1.0;
                a[(base + r, base + r)] = -rate;
            }
        }
        a
    }

    fn mass_is_identity(&self) -> bool {
        let n = self.n;
        self.mass
            .iter()
            .enumerate()
            .all(|(i, &m)| m == f64::from(u8::from(i / n == i % n)))
    }

    /// The n aeroelastic modes (eigenvalues with ω_d ≥ 0; real pairs count as two
    /// zero-frequency modes), sorted by frequency. The eigenvalues come from nalgebra's
    /// real Schur form (Francis double-shift QR) capped at [`EIGEN_ITERATIONS_PER_ROW`]
    /// iterations per row of the state matrix, so a matrix the QR iteration cannot reduce
    /// is an error rather than a hang.
    pub fn modes(&self) -> Result<Vec<AeroelasticMode>, StabilityError> {
        let size = 2 * self.n;
        let max_iterations = EIGEN_ITERATIONS_PER_ROW * size;
        let eig =
            nalgebra::linalg::Schur::try_new(self.state_matrix(), f64::EPSILON, max_iterations)
                .ok_or(StabilityError::Eigenvalues {
                    size,
                    max_iterations,
                })?
                .complex_eigenvalues();
        let mut upper: Vec<Complex<f64>> = eig.iter().copied().filter(|l| l.im > 0.0).collect();
        let mut real: Vec<Complex<f64>> = eig.iter().copied().filter(|l| l.im == 0.0).collect();
        real.sort_by(|a, b| b.re.total_cmp(&a.re));
        // Each real pair stands for one overdamped mode: keep the less stable member.
        upper.extend(real.iter().step_by(2).copied());
        upper.truncate(self.n);
        let mut modes: Vec<AeroelasticMode> = upper
            .into_iter()
            .map(AeroelasticMode::from_eigenvalue)
            .collect();
        modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        Ok(modes)
    }
}

/// Cap of the QR iteration of [`Linearisation::modes`] per row of the state matrix (the
/// Francis iteration typically needs two to four per eigenvalue; Golub & Van Loan,
/// *Matrix Computations*, 4th ed., §7.5.6).
pub const EIGEN_ITERATIONS_PER_ROW: usize = 100;

/// The normalised Zimmerman–Weissenburger flutter margin of two modes λ = σ ± i ω
/// (the dissertation eq. 2.53), divided by ((ω1² + ω2²)/2)²: positive stable, zero at
/// flutter.
pub fn zimmerman_weissenburger(a: Complex<f64>, b: Complex<f64>) -> f64 {
    let (s1, w1, s2, w2) = (a.re, a.im, b.re, b.im);
    let dw = (w2 * w2 - w1 * w1) / 2.0;
    let sw = (w2 * w2 + w1 * w1) / 2.0;
    let ms = (s2 + s1) / 2.0;
    let fm = (dw + (s2 * s2 - s1 * s1) / 2.0).powi(2) + 4.0 * s1 * s2 * (sw + 2.0 * ms * ms)
        - (((s2 - s1) / (s2 + s1)) * dw + 2.0 * ms * ms).powi(2);
    fm / (sw * sw)
}

/// Settings of the flutter search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlutterParams {
    /// Sweep range of dynamic pressure \[Pa\] and number of sweep points.
    pub q_min: f64,
    pub q_max: f64,
    pub steps: usize,
    /// Relative tolerance on the flutter dynamic pressure.
    pub q_tolerance: f64,
    /// Modal structural damping ratio ζ_s.
    pub structural_damping: f64,
    /// Static temperature \[K\] (None: standard atmosphere at each P∞).
    pub static_temperature: Option<f64>,
    pub equilibrium: EquilibriumParams,
}

impl Default for FlutterParams {
    fn default() -> Self {
        Self {
            q_min: 0.0,
            q_max: 200e3,
            steps: 21,
            q_tolerance: 1e-7,
            structural_damping: 0.0,
            static_temperature: None,
            equilibrium: EquilibriumParams::default(),
        }
    }
}

/// The modal parameters at one dynamic pressure of the sweep, in tracked order (index k
/// continues structural mode k from q = 0).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    pub q: f64,
    pub modes: Vec<AeroelasticMode>,
    /// Normalised ZW margin of the coupling pair (NaN before the pair is known).
    pub zw_margin: f64,
}

/// Result of a flutter analysis at one (M, α).
#[derive(Clone, Debug, PartialEq)]
pub struct FlutterResult {
    pub mach: f64,
    pub alpha: f64,
    /// Flutter dynamic pressure \[Pa\] (None: stable over the range).
    pub q_flutter: Option<f64>,
    /// Flutter frequency \[Hz\].
    pub frequency_hz: Option<f64>,
    /// The (tracked, 0-based) mode that goes unstable and its coalescence partner.
    pub coupling_modes: Option<(usize, usize)>,
    /// Where the ZW margin of the coupling pair crosses zero \[Pa\].
    pub q_zw_zero: Option<f64>,
    pub sweep: Vec<SweepPoint>,
}

/// Tracks the aeroelastic modes over q and finds the flutter point.
pub struct FlutterAnalysis<'a> {
    model: &'a AeroelasticModel,
    mach: f64,
    alpha: f64,
    params: FlutterParams,
    correction: Option<&'a ModalCorrection>,
}

impl<'a> FlutterAnalysis<'a> {
    pub fn new(model: &'a AeroelasticModel, mach: f64, alpha: f64, params: FlutterParams) -> Self {
        Self {
            model,
            mach,
            alpha,
            params,
            correction: None,
        }
    }

    /// The analysis with the lifting-surface correction (built at this Mach number; None:
    /// strip theory alone).
    pub fn with_correction(mut self, correction: Option<&'a ModalCorrection>) -> Self {
        self.correction = correction;
        self
    }

    fn free_stream(&self, q: f64) -> Result<FreeStream, StabilityError> {
        FreeStream::new(FlowCondition {
            mach: self.mach,
            dynamic_pressure: q,
            alpha: self.alpha,
            static_temperature: self.params.static_temperature,
        })
        .map_err(StabilityError::Flow)
    }

    /// Linearisation at q from a warm start.
    pub fn at(&self, q: f64, x0: &[f64]) -> Result<Linearisation, StabilityError> {
        let fs = self.free_stream(q)?;
        let ops = self.correction.map(|c| c.operators(&fs));
        linearise(
            self.model,
            &fs,
            ops.as_ref(),
            x0,
            self.params.structural_damping,
            self.params.equilibrium,
        )
        .map_err(|error| StabilityError::Equilibrium { q, error })
    }

    /// Linearisation at q from the predicted equilibrium `guess`; if Newton fails from
    /// there, again from `fallback` (the start the search used before the predictor).
    fn at_with_guess(
        &self,
        q: f64,
        guess: &[f64],
        fallback: &[f64],
    ) -> Result<Linearisation, StabilityError> {
        match self.at(q, guess) {
            Ok(lin) => Ok(lin),
            Err(e) if guess == fallback => Err(e),
            Err(_) => self.at(q, fallback),
        }
    }

    /// Runs the sweep, the bracketing and the refinement.
    ///
    /// * Sweep: `steps` points on [q_min, q_max]; each equilibrium is started from the
    ///   previous one. (A linear extrapolation of the two previous ones saves no Newton
    ///   iteration at the default 10 kPa spacing: the update-size test still needs three.)
    /// * Bracket: the first sweep interval at whose upper end a tracked mode has
    ///   ζ < −[`UNSTABLE_DAMPING`].
    /// * Refinement of Re λ_k = 0 by Brent's method (Brent, *Algorithms for Minimization
    ///   without Derivatives*, 1973, ch. 4) to a bracket of relative width `q_tolerance`;
    ///   q_F is its unstable end. Each equilibrium starts from the interpolation of the two
    ///   nearest ones already found (one or two Newton iterations instead of three near the
    ///   root; the converged equilibrium is the same to its tolerance), falling back to the
    ///   bracket's lower end if Newton fails from there.
    /// * ZW zero: the margin of the pair (k, partner) vanishes exactly where Re λ_k = 0
    ///   (eq. 2.53 with σ₁ = 0 reduces to \[A\]² − \[A\]²), so when its first sign change in
    ///   the sweep lies in the bracket's interval and it has opposite signs at the two ends
    ///   of the final Re λ_k bracket, that bracket (width ≤ `q_tolerance`) is its zero's
    ///   bracket and q_ZW is its end with ZW ≤ 0. Otherwise Brent on the margin over its
    ///   first sign-change interval.
    pub fn run(&self) -> Result<FlutterResult, StabilityError> {
        let p = &self.params;
        let n = self.model.mode_count();
        let mut sweep: Vec<SweepPoint> = Vec::with_capacity(p.steps);
        let mut previous: Option<Vec<AeroelasticMode>> = None;
        let mut bracket = None;
        // Equilibria found so far: (q, x_e), in evaluation order.
        let mut found: Vec<(f64, Vec<f64>)> = Vec::new();
        for s in 0..p.steps {
            let q = p.q_min + (p.q_max - p.q_min) * s as f64 / (p.steps.max(2) - 1) as f64;
            let last = found
                .last()
                .map_or_else(|| vec![0.0; n], |(_, x)| x.clone());
            let lin = self.at(q, &last)?;
            let modes = track(previous.as_deref(), lin.modes()?);
            if bracket.is_none() {
                if let Some(k) = modes
                    .iter()
                    .position(|m| m.damping_ratio < -UNSTABLE_DAMPING)
                {
                    bracket = Some(match sweep.last() {
                        Some(prev) => (prev.q, q, k),
                        None => (q, q, k),
                    });
                }
            }
            sweep.push(SweepPoint {
                q,
                modes: modes.clone(),
                zw_margin: f64::NAN,
            });
            previous = Some(modes);
            found.push((q, lin.equilibrium.x));
        }
        let Some((q_lo, q_hi, k)) = bracket else {
            return Ok(FlutterResult {
                mach: self.mach,
                alpha: self.alpha,
                q_flutter: None,
                frequency_hz: None,
                coupling_modes: None,
                q_zw_zero: None,
                sweep,
            });
        };
        let lo_index = sweep.iter().position(|s| s.q == q_lo).unwrap_or(0);
        let x_lo = found[lo_index].1.clone();
        let reference = sweep[lo_index].modes.clone();
        // The linearisation at q, started from the nearest equilibria found so far.
        let evaluate =
            |q: f64, found: &mut Vec<(f64, Vec<f64>)>| -> Result<Linearisation, StabilityError> {
                let guess = interpolate(found, q);
                let lin = self.at_with_guess(q, &guess, &x_lo)?;
                found.push((q, lin.equilibrium.x.clone()));
                Ok(lin)
            };
        // Refine the crossing of Re λ_k = 0.
        let (neg, pos) = if q_lo == q_hi {
            let lin = evaluate(q_lo, &mut found)?;
            let m = track(Some(&reference), lin.modes()?);
            let e = (q_lo, m[k].eigenvalue.re, m);
            (e.clone(), e)
        } else {
            let mut growth = |q: f64| -> Result<(f64, Vec<AeroelasticMode>), StabilityError> {
                let lin = evaluate(q, &mut found)?;
                let modes = track(Some(&reference), lin.modes()?);
                Ok((modes[k].eigenvalue.re, modes))
            };
            // The bracket's ends are sweep points: their tracked modes are already known
            // (tracked from `reference`, the lower end itself).
            let hi_index = lo_index + 1;
            let end = |i: usize| -> Evaluation {
                let m = sweep[i].modes.clone();
                (sweep[i].q, m[k].eigenvalue.re, m)
            };
            find_root(&mut growth, end(lo_index), end(hi_index), p.q_tolerance)?
        };
        let (q_f, modes_f) = (pos.0, pos.2.clone());
        let frequency = modes_f[k].frequency_hz;
        let partner = (0..modes_f.len())
            .filter(|&j| j != k)
            .min_by(|&a, &b| {
                let d = |j: usize| (modes_f[j].frequency_hz - frequency).abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap_or(k);
        let zw =
            |m: &[AeroelasticMode]| zimmerman_weissenburger(m[k].eigenvalue, m[partner].eigenvalue);
        for point in &mut sweep {
            point.zw_margin = zw(&point.modes);
        }
        // ZW zero crossing: its first sign change in the sweep.
        let mut q_zw = None;
        if let Some(i) = sweep
            .windows(2)
            .position(|w| w[0].zw_margin > 0.0 && w[1].zw_margin <= 0.0)
        {
            let (w0, w1) = (&sweep[i], &sweep[i + 1]);
            if w0.q == q_lo && w1.q == q_hi && zw(&neg.2) > 0.0 && zw(&pos.2) <= 0.0 {
                q_zw = Some(pos.0);
            } else {
                let reference = w0.modes.clone();
                let end = |w: &SweepPoint| -> Evaluation { (w.q, -w.zw_margin, w.modes.clone()) };
                let (a, b) = (end(w0), end(w1));
                let mut margin = |q: f64| -> Result<(f64, Vec<AeroelasticMode>), StabilityError> {
                    let lin = evaluate(q, &mut found)?;
                    let modes = track(Some(&reference), lin.modes()?);
                    Ok((-zw(&modes), modes))
                };
                q_zw = Some(find_root(&mut margin, a, b, p.q_tolerance)?.1 .0);
            }
        }
        Ok(FlutterResult {
            mach: self.mach,
            alpha: self.alpha,
            q_flutter: Some(q_f),
            frequency_hz: Some(frequency),
            coupling_modes: Some((k, partner)),
            q_zw_zero: q_zw,
            sweep,
        })
    }
}

/// Linear extrapolation (or interpolation) of the equilibria `a`, `b` to q.
fn extrapolate(a: &(f64, Vec<f64>), b: &(f64, Vec<f64>), q: f64) -> Vec<f64> {
    if a.0 == b.0 {
        return b.1.clone();
    }
    let t = (q - a.0) / (b.0 - a.0);
    a.1.iter()
        .zip(&b.1)
        .map(|(xa, xb)| xa + t * (xb - xa))
        .collect()
}

/// A start for the equilibrium at q: the linear interpolation of the two found equilibria
/// nearest to q (the nearest one alone if there is only one).
fn interpolate(found: &[(f64, Vec<f64>)], q: f64) -> Vec<f64> {
    let mut order: Vec<usize> = (0..found.len()).collect();
    order.sort_by(|&i, &j| (found[i].0 - q).abs().total_cmp(&(found[j].0 - q).abs()));
    match order.as_slice() {
        [] => Vec::new(),
        [i] => found[*i].1.clone(),
        [i, j, ..] => extrapolate(&found[*j], &found[*i], q),
    }
}

/// One evaluation of the function being zeroed: (q, f(q), the modes at q).
type Evaluation = (f64, f64, Vec<AeroelasticMode>);

/// Root of f on [a, b] (both ends given already evaluated) by Brent's method (inverse quadratic interpolation, secant and
/// bisection, always bracketing; Brent 1973, ch. 4), with the sides "f > 0" and "f ≤ 0".
/// Stops when the bracket is narrower than `rel_tol`·max(|q|, 1); returns the end with
/// f ≤ 0 and the end with f > 0 (both the point itself if an iterate hits f = 0 exactly). Without a sign change on [a, b] both are the
/// end the root must be nearest to (a if f > 0 on both, b if f ≤ 0 on both).
fn find_root(
    f: &mut dyn FnMut(f64) -> Result<(f64, Vec<AeroelasticMode>), StabilityError>,
    mut a: Evaluation,
    mut b: Evaluation,
    rel_tol: f64,
) -> Result<(Evaluation, Evaluation), StabilityError> {
    let positive = |e: &Evaluation| e.1 > 0.0;
    if positive(&a) == positive(&b) {
        let e = if positive(&a) { a } else { b };
        return Ok((e.clone(), e));
    }
    let mut c = a.clone();
    let mut d = b.0 - a.0;
    let mut e = d;
    for _ in 0..100 {
        if positive(&b) == positive(&c) {
            c = a.clone();
            d = b.0 - a.0;
            e = d;
        }
        if c.1.abs() < b.1.abs() {
            std::mem::swap(&mut b, &mut c);
            a = c.clone();
        }
        let tol1 = (0.5 * rel_tol * b.0.abs().max(1.0)).max(2.0 * f64::EPSILON * b.0.abs());
        let xm = 0.5 * (c.0 - b.0);
        if b.1 == 0.0 {
            // An exact zero is the root.
            return Ok((b.clone(), b));
        }
        if xm.abs() <= tol1 {
            break;
        }
        if e.abs() >= tol1 && a.1.abs() > b.1.abs() {
            let s = b.1 / a.1;
            let (mut p, mut q);
            if a.0 == c.0 {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = a.1 / c.1;
                let r = b.1 / c.1;
                p = s * (2.0 * xm * qq * (qq - r) - (b.0 - a.0) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            let min1 = 3.0 * xm * q - (tol1 * q).abs();
            let min2 = (e * q).abs();
            if 2.0 * p < min1.min(min2) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b.clone();
        let next = if d.abs() > tol1 {
            b.0 + d
        } else {
            b.0 + tol1.copysign(xm)
        };
        let (fv, m) = f(next)?;
        b = (next, fv, m);
    }
    Ok(if positive(&b) { (c, b) } else { (b, c) })
}

/// Orders `modes` to continue `previous` (greedy nearest eigenvalue, closest pairs first);
/// without a previous set, by frequency.
pub fn track(
    previous: Option<&[AeroelasticMode]>,
    modes: Vec<AeroelasticMode>,
) -> Vec<AeroelasticMode> {
    let Some(prev) = previous else { return modes };
    let n = prev.len().min(modes.len());
    let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(n * n);
    for (i, p) in prev.iter().enumerate().take(n) {
        for (j, m) in modes.iter().enumerate().take(n) {
            pairs.push(((p.eigenvalue - m.eigenvalue).norm(), i, j));
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<Option<AeroelasticMode>> = vec![None; n];
    let mut used = vec![false; n];
    for (_, i, j) in pairs {
        if out[i].is_none() && !used[j] {
            out[i] = Some(modes[j]);
            used[j] = true;
        }
    }
    out.into_iter()
        .map(|m| m.expect("complete assignment"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aerodynamics::loads::AeroSettings;
    use crate::geometry::Fin;

    fn small_model(modes: usize) -> AeroelasticModel {
        let mut def = *Fin::default().definition();
        def.mesh.chordwise = 10;
        def.mesh.spanwise = 22;
        def.modes = modes;
        AeroelasticModel::new(&Fin::new(def).unwrap(), AeroSettings::default()).unwrap()
    }

    /// `linearise` takes K_aero from the equilibrium and C_aero from its own velocity-only
    /// dual passes: the matrices of `jacobians` with damping at the equilibrium, K bitwise
    /// and C to round-off (with no displacement direction seeded the shock relations take
    /// their constant-input path, which rounds differently in the last bits).
    #[test]
    fn linearisation_equals_the_full_jacobians() {
        for modes in [4, 6] {
            let model = small_model(modes);
            let fs = FreeStream::new(FlowCondition {
                mach: 2.51,
                dynamic_pressure: 100e3,
                alpha: 2f64.to_radians(),
                static_temperature: None,
            })
            .unwrap();
            let n = model.mode_count();
            let lin = linearise(
                &model,
                &fs,
                None,
                &vec![0.0; n],
                0.01,
                EquilibriumParams::default(),
            )
            .unwrap();
            let mut ws = model.workspace::<D8>();
            let (mut k, mut c) = (vec![0.0; n * n], vec![0.0; n * n]);
            model
                .jacobians(
                    &fs,
                    &lin.equilibrium.x,
                    &vec![0.0; n],
                    &mut ws,
                    true,
                    &mut k,
                    &mut c,
                )
                .unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&lin.equilibrium.k_aero), bits(&k), "{modes} modes");
            let norm = c.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let diff = c
                .iter()
                .zip(&lin.c_aero)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(diff <= 1e-13 * norm, "{modes} modes: {diff:e} of {norm:e}");
            assert!(c.iter().any(|v| *v != 0.0));
        }
    }

    /// A state matrix the QR iteration cannot reduce (a NaN entry) gives the typed error
    /// naming the size and the cap, instead of iterating forever; the same linearisation
    /// with finite entries gives n modes.
    #[test]
    fn eigenvalues_of_a_non_finite_state_matrix_are_an_error() {
        let model = small_model(4);
        let fs = FreeStream::new(FlowCondition {
            mach: 2.51,
            dynamic_pressure: 50e3,
            alpha: 0.5f64.to_radians(),
            static_temperature: None,
        })
        .unwrap();
        let mut lin = linearise(
            &model,
            &fs,
            None,
            &[0.0; 4],
            0.0,
            EquilibriumParams::default(),
        )
        .unwrap();
        assert_eq!(lin.modes().unwrap().len(), 4);
        lin.stiffness[1] = f64::NAN;
        let err = lin.modes().unwrap_err();
        assert_eq!(
            err,
            StabilityError::Eigenvalues {
                size: 8,
                max_iterations: 8 * EIGEN_ITERATIONS_PER_ROW
            }
        );
        assert!(err.to_string().contains("8 x 8 state matrix"), "{err}");
    }

    /// Brent's method brackets the root to the tolerance, with the sides as documented,
    /// in far fewer evaluations than bisection (≈ 40 from these brackets) would need.
    #[test]
    fn find_root_brackets_to_the_tolerance() {
        type Case = (fn(f64) -> f64, f64, f64);
        let cases: [Case; 4] = [
            (|q| q * q * q - 2.0e15, 0.0, 2e5),
            (|q| (q - 121_430.8) * 1e-3, 1.2e5, 1.3e5),
            (|q| (q / 1e5).exp() - 3.0, 0.0, 2e5),
            (|q| (q - 1.2e5).powi(3) + 1e9 * (q - 1.2e5), 1e5, 2e5),
        ];
        for (i, (func, a, b)) in cases.into_iter().enumerate() {
            let mut calls = 0;
            let mut f = |q: f64| -> Result<(f64, Vec<AeroelasticMode>), StabilityError> {
                calls += 1;
                Ok((func(q), Vec::new()))
            };
            let ea = (a, func(a), Vec::new());
            let eb = (b, func(b), Vec::new());
            let (neg, pos) = find_root(&mut f, ea, eb, 1e-7).unwrap();
            let exact = pos.1 == 0.0 && pos.0 == neg.0;
            assert!(
                neg.1 <= 0.0 && (pos.1 > 0.0 || exact),
                "case {i}: {neg:?} {pos:?}"
            );
            assert!(
                (pos.0 - neg.0).abs() <= 1e-7 * pos.0.abs().max(1.0),
                "case {i}: {} {}",
                neg.0,
                pos.0
            );
            assert!(calls <= 15, "case {i}: {calls} evaluations");
        }
        // q³ − 2e15: root 2e15^(1/3).
        let mut h = |q: f64| -> Result<(f64, Vec<AeroelasticMode>), StabilityError> {
            Ok((q * q * q - 2.0e15, Vec::new()))
        };
        let ends = ((0.0, -2.0e15, Vec::new()), (2e5, 8e15 - 2.0e15, Vec::new()));
        let (neg, pos) = find_root(&mut h, ends.0, ends.1, 1e-7).unwrap();
        let root = 2.0e15f64.cbrt();
        assert!(neg.0 <= root && root <= pos.0, "{} {root} {}", neg.0, pos.0);
        // No sign change: the end the root must be nearest to.
        let mut one = |q: f64| -> Result<(f64, Vec<AeroelasticMode>), StabilityError> {
            Ok((q + 1.0, Vec::new()))
        };
        let (neg, pos) = find_root(
            &mut one,
            (1.0, 2.0, Vec::new()),
            (2.0, 3.0, Vec::new()),
            1e-7,
        )
        .unwrap();
        assert_eq!((neg.0, pos.0), (1.0, 1.0));
    }
}
