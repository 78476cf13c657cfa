//! The flutter point: the lowest dynamic pressure at which an aeroelastic mode of the
//! linearisation ([`crate::coupling::stability::linearisation`]) crosses to negative
//! damping, by a sweep over q and Brent's method on the crossing mode's damping
//! (physics.md §7; the dissertation §4.5), or by the p-k method with the harmonic
//! lifting-surface forces.

use crate::aerodynamics::gas::free_stream::{lowest_dynamic_pressure, FlowCondition, FreeStream};
use crate::coupling::equilibrium::EquilibriumParams;
use crate::coupling::loads::correction::{HarmonicCorrection, ModalCorrection};
use crate::coupling::model::aeroelastic::AeroelasticModel;
use crate::coupling::model::modal_terms::ModalTerms;
use crate::coupling::stability::eigen::eigen;
use nalgebra::{Complex, DMatrix};

use crate::coupling::equilibrium::scaled_tangent;
use crate::coupling::stability::linearisation::{
    linearise_from, AeroelasticMode, Linearisation, StabilityError,
};
use crate::coupling::stability::zimmerman_weissenburger::zimmerman_weissenburger;

/// Iteration cap of the p-k method per mode and q.
pub const PK_ITERATIONS: usize = 50;
/// Relative consistency of the reduced frequency at which the p-k iteration stops.
pub const PK_TOLERANCE: f64 = 1e-10;

/// Damping ratio below −this counts as unstable in the sweep (round-off of the eigen
/// solver leaves |ζ| ~ 1e−15 for the undamped structure in still air).
pub const UNSTABLE_DAMPING: f64 = 1e-9;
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
    /// How the modes at each q are found (eigenvalues of the state matrix, or the p-k
    /// iteration on the harmonic lifting-surface forces).
    pub method: FlutterMethod,
    /// The actuator command δ \[rad\] of a spindle-mounted fin (its static equilibrium).
    pub delta: f64,
    /// A linear actuator spring k_e [N·m/rad] in place of the dead zone (the describing
    /// function); None: the mount's own k_θ as a linear spring, so that with free-play the
    /// search finds the *linear* flutter boundary (the describing function's A → ∞ limit;
    /// below it free-play gives limit cycles, [`crate::coupling::stability::lco`]). Linearised on the piece of
    /// the dead zone instead, a fin whose equilibrium lies in the gap has a rigid pitch of
    /// zero stiffness in still air, a double zero eigenvalue whose rounding (±10⁻⁴ 1/s)
    /// would read as flutter at q = 0.
    pub actuator_stiffness: Option<f64>,
}

/// How the flutter analysis finds the aeroelastic modes at one q.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FlutterMethod {
    /// Eigenvalues of the (augmented) state matrix: the lifting-surface correction in its
    /// rational-function form with lag states (default).
    #[default]
    Eigen,
    /// The p-k method (Hassig, J. Aircraft 8(11), 1971) directly on the harmonic
    /// correction ΔQ(ik) (no fit error): for each mode, the state matrix with
    /// −q ΔQ(ik) split into a stiffness Re ΔQ and a damping (b/(U k)) Im ΔQ at the mode's
    /// own reduced frequency, iterated until k = ω_d b/U is consistent.
    Pk,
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
            method: FlutterMethod::Eigen,
            delta: 0.0,
            actuator_stiffness: None,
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

/// Where the flutter point lies in the searched range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlutterLocation {
    /// Re λ of the unstable mode crosses zero inside the range: `q_flutter` is the unstable
    /// end of a bracket of relative width `q_tolerance`.
    Crossing,
    /// The mode is unstable already at the lowest dynamic pressure the search resolves
    /// ([`FlutterResult::q_lowest`]): the flutter point is at or below that q, and
    /// `q_flutter` is that q.
    AtOrBelowLowest,
}

/// Result of a flutter analysis at one (M, α).
#[derive(Clone, Debug, PartialEq)]
pub struct FlutterResult {
    pub mach: f64,
    pub alpha: f64,
    /// Flutter dynamic pressure \[Pa\] (None: stable over the range); an upper bound when
    /// `location` is [`FlutterLocation::AtOrBelowLowest`].
    pub q_flutter: Option<f64>,
    /// How `q_flutter` was found (None: stable over the range).
    pub location: Option<FlutterLocation>,
    /// Flutter frequency \[Hz\].
    pub frequency_hz: Option<f64>,
    /// The (tracked, 0-based) mode that goes unstable and its coalescence partner.
    pub coupling_modes: Option<(usize, usize)>,
    /// Where the ZW margin of the coupling pair crosses zero \[Pa\] (the lowest resolved q
    /// when the margin is negative there already).
    pub q_zw_zero: Option<f64>,
    /// The lowest dynamic pressure the search evaluates above still air \[Pa\]
    /// ([`FlutterAnalysis::q_lowest`]).
    pub q_lowest: f64,
    /// The largest relative residual ‖A v − λ v‖ / (‖A‖ ‖v‖) of the eigenpairs of every
    /// state matrix the search solved (each one passed [`crate::coupling::stability::eigen::RESIDUAL_THRESHOLD`]).
    pub max_eigen_residual: f64,
    pub sweep: Vec<SweepPoint>,
    /// The limit of the method that ended the sweep above the lowest crossing (a detached
    /// shock, subsonic flow behind a shock, an expansion past ν_max, static divergence),
    /// as its message; None when the sweep ended at q_max (or at the bracket,
    /// [`FlutterAnalysis::lowest_crossing`]).
    pub sweep_limit: Option<String>,
}

/// Tracks the aeroelastic modes over q and finds the flutter point.
pub struct FlutterAnalysis<'a> {
    model: &'a AeroelasticModel,
    mach: f64,
    alpha: f64,
    params: FlutterParams,
    correction: Option<&'a ModalCorrection>,
    /// The exact harmonic correction of the p-k method (a copy of the solver: its solves
    /// need a workspace), with the last (k, ΔQ) it evaluated.
    harmonic: std::cell::RefCell<Option<PkForces>>,
}

/// The p-k method's harmonic correction and the last (k, ΔQ(ik)) it evaluated.
type PkForces = (HarmonicCorrection, Option<(f64, DMatrix<Complex<f64>>)>);

impl<'a> FlutterAnalysis<'a> {
    pub fn new(model: &'a AeroelasticModel, mach: f64, alpha: f64, params: FlutterParams) -> Self {
        Self {
            model,
            mach,
            alpha,
            params,
            correction: None,
            harmonic: std::cell::RefCell::new(None),
        }
    }

    /// The analysis with the lifting-surface correction (built at this Mach number; None:
    /// strip theory alone).
    pub fn with_correction(mut self, correction: Option<&'a ModalCorrection>) -> Self {
        self.correction = correction;
        self.harmonic = std::cell::RefCell::new(
            correction
                .filter(|_| self.params.method == FlutterMethod::Pk)
                .and_then(|c| c.harmonic())
                .map(|h| (h, None)),
        );
        self
    }

    /// The lowest dynamic pressure the search evaluates above still air \[Pa\]: `q_min`, but
    /// at least [`lowest_dynamic_pressure`] at this Mach number, where P∞ = 2q/(γM²) reaches
    /// the 1976 U.S. Standard Atmosphere's lowest pressure (0.3734 Pa, 86 km). Below it the
    /// standard atmosphere gives no temperature; with a given static temperature the same
    /// bound applies, which keeps the aerodynamic damping (∝ q) of every mode far above the
    /// round-off of the eigenvalues (at 86 km it is ~10⁻⁵ of its value at 100 kPa). Still
    /// air (q = 0) is evaluated when `q_min` = 0: it is the reference of the mode tracking.
    pub fn q_lowest(&self) -> f64 {
        self.params.q_min.max(lowest_dynamic_pressure(self.mach))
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
        self.at_from(q, x0, None)
    }

    /// [`FlutterAnalysis::at`] with the equilibrium's first SE/LPT tangent given
    /// ([`linearise_from`]).
    pub fn at_from(
        &self,
        q: f64,
        x0: &[f64],
        tangent: Option<&[f64]>,
    ) -> Result<Linearisation, StabilityError> {
        let fs = self.free_stream(q)?;
        let ops = self.correction.map(|c| c.operators(&fs));
        linearise_from(
            self.model,
            &fs,
            ModalTerms {
                correction: ops.as_ref(),
                delta: self.params.delta,
                actuator_stiffness: self.params.actuator_stiffness.or(self
                    .model
                    .mount
                    .as_ref()
                    .map(|m| m.actuator.stiffness)),
            },
            x0,
            tangent,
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

    /// Checks the settings: 0 ≤ q_min < q_max, q_max ≥ [`FlutterAnalysis::q_lowest`], at
    /// least two sweep points, 0 < q_tolerance < 1, 0 ≤ ζ_s < 1 (a typed
    /// [`StabilityError::Setting`] naming the first one outside).
    fn check_settings(&self) -> Result<(), StabilityError> {
        let p = &self.params;
        let q_lowest = self.q_lowest();
        let bad =
            |name, value: f64, range: String| Err(StabilityError::Setting { name, value, range });
        if !(p.q_min.is_finite() && p.q_min >= 0.0) {
            return bad("q_min", p.q_min, "[0, inf) Pa".into());
        }
        if !(p.q_max.is_finite() && p.q_max > p.q_min && p.q_max >= q_lowest) {
            return bad(
                "q_max",
                p.q_max,
                format!(
                    "(q_min, inf) = ({}, inf) Pa with q_max >= {q_lowest} Pa, the lowest q the \
                     search resolves at Mach {} (P = 2q/(gamma M^2) at the standard \
                     atmosphere's lowest pressure, 0.3734 Pa)",
                    p.q_min, self.mach
                ),
            );
        }
        if p.steps < 2 {
            return bad("steps", p.steps as f64, "[2, inf) sweep points".into());
        }
        if !(p.q_tolerance > 0.0 && p.q_tolerance < 1.0) {
            return bad("q_tolerance", p.q_tolerance, "(0, 1)".into());
        }
        if !(p.structural_damping >= 0.0 && p.structural_damping < 1.0) {
            return bad("structural_damping", p.structural_damping, "[0, 1)".into());
        }
        Ok(())
    }

    /// The modes at the linearisation `lin` by the p-k method, each continued from its
    /// estimate in `previous` (the structural modes without one), in that order.
    ///
    /// At q the modal equations with the SE/LPT loads linearised (quasi-steady: K_a, C_a)
    /// and the harmonic correction are [p² + p (C_s − C_a) + Ω² − K_a − q ΔQ(ik)] x = 0.
    /// For mode j, from its estimate λ_j: k = |Im λ_j| b/U, ΔQ(ik) split into the
    /// stiffness Re ΔQ and the damping (b/(U k)) Im ΔQ (exact at p = iω), the eigenvalues
    /// of that quasi-steady state matrix, λ_j ← the one nearest to λ_j, until k is
    /// consistent to [`PK_TOLERANCE`] (at k = 0 the damping is the limit Im ΔQ/k at a tiny
    /// k).
    fn pk_modes(
        &self,
        lin: &Linearisation,
        previous: Option<&[AeroelasticMode]>,
        max_residual: &std::cell::Cell<f64>,
    ) -> Result<Vec<AeroelasticMode>, StabilityError> {
        let n = lin.n;
        let q = lin.dynamic_pressure;
        let w = self.model.omega();
        let zeta = self.params.structural_damping;
        let fs = self.free_stream(q)?;
        let mut cell = self.harmonic.borrow_mut();
        let Some((harmonic, cache)) = cell.as_mut() else {
            return Err(StabilityError::Setting {
                name: "method",
                value: 0.0,
                range: "p-k needs the lifting-surface correction".into(),
            });
        };
        let b = harmonic.reference_length();
        let k_floor = 1e-6 * harmonic.max_reduced_frequency();
        let mut delta_q = |k: f64| -> Result<DMatrix<Complex<f64>>, StabilityError> {
            if let Some((kc, m)) = cache.as_ref() {
                if *kc == k {
                    return Ok(m.clone());
                }
            }
            let m = harmonic.at(k).map_err(StabilityError::Correction)?;
            *cache = Some((k, m.clone()));
            Ok(m)
        };
        let mut out = Vec::with_capacity(n);
        for j in 0..n {
            let mut lambda = previous.map_or(Complex::new(0.0, w[j]), |p| p[j].eigenvalue);
            let mut k = (lambda.im.abs() * b / fs.velocity).max(k_floor);
            let mut converged = false;
            for _ in 0..PK_ITERATIONS {
                let dq = delta_q(k)?;
                let omega = k * fs.velocity / b;
                let a = DMatrix::from_fn(2 * n, 2 * n, |r, c| match (r < n, c < n) {
                    (true, true) => 0.0,
                    (true, false) => f64::from(u8::from(c - n == r)),
                    (false, true) => {
                        let (i, col) = (r - n, c);
                        let diag = if i == col { w[i] * w[i] } else { 0.0 };
                        -(diag - lin.equilibrium.k_aero[i * n + col] - q * dq[(i, col)].re)
                    }
                    (false, false) => {
                        let (i, col) = (r - n, c - n);
                        let diag = if i == col { 2.0 * zeta * w[i] } else { 0.0 };
                        -(diag - lin.c_aero[i * n + col] - q * dq[(i, col)].im / omega)
                    }
                });
                let e = eigen(&a).map_err(StabilityError::Eigen)?;
                max_residual.set(max_residual.get().max(e.max_residual()));
                let next = e
                    .values
                    .iter()
                    .copied()
                    .filter(|l| l.im >= 0.0)
                    .min_by(|x, y| (x - lambda).norm().total_cmp(&(y - lambda).norm()))
                    .unwrap_or(lambda);
                let k_next = (next.im.abs() * b / fs.velocity).max(k_floor);
                lambda = next;
                if (k_next - k).abs() <= PK_TOLERANCE * k_next.max(k_floor) {
                    converged = true;
                    break;
                }
                k = k_next;
            }
            if !converged {
                return Err(StabilityError::PkNotConverged {
                    q,
                    mode: j,
                    iterations: PK_ITERATIONS,
                    reduced_frequency: k,
                });
            }
            out.push(AeroelasticMode::from_eigenvalue(lambda));
        }
        Ok(out)
    }

    /// Runs the sweep, the bracketing and the refinement.
    ///
    /// * Sweep: `steps` points on [q_min, q_max], each raised to at least
    ///   [`FlutterAnalysis::q_lowest`] except still air (q = 0); each equilibrium is started
    ///   from the previous one. (A linear extrapolation of the two previous ones saves no
    ///   Newton iteration at the default 10 kPa spacing: the update-size test still needs
    ///   three.)
    /// * A limit of the method at a sweep point above the bracket (the static equilibrium
    ///   detaches a shock, meets subsonic flow or an expansion past ν_max, or diverges:
    ///   [`StabilityError::is_method_limit`]) ends the sweep there, as
    ///   [`FlutterResult::sweep_limit`]; the crossing below it stands. Below the bracket it is
    ///   the search's answer (an error).
    /// * Bracket: the first sweep interval at whose upper end a tracked mode has
    ///   ζ < −[`UNSTABLE_DAMPING`]. If its lower end is still air, it is replaced by q_lowest;
    ///   if the mode is unstable (Re λ > 0) already there, or at the first sweep point, the
    ///   result is [`FlutterLocation::AtOrBelowLowest`] at q_lowest: nothing below q_lowest
    ///   is ever evaluated.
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
    ///   first sign-change interval (its lower end raised to q_lowest as above).
    pub fn run(&self) -> Result<FlutterResult, StabilityError> {
        self.search(false)
    }

    /// [`FlutterAnalysis::run`] with the sweep ended at its first unstable point: the same
    /// bracket, hence the same lowest crossing, bit for bit (q_F, location, frequency,
    /// coupling modes). The sweep points above the bracket enter `run`'s refinement only as
    /// Newton starts, and never as one of the two nearest equilibria of a q inside the
    /// bracket (the bracket's lower end is nearer). The result's sweep stops at the bracket,
    /// and its ZW zero is that of the shorter sweep (None if the margin changes sign only
    /// above the bracket). What the flight's flutter outputs need, at about half the
    /// linearisations when q_F ≈ q_max/2.
    pub fn lowest_crossing(&self) -> Result<FlutterResult, StabilityError> {
        self.search(true)
    }

    /// The search of [`FlutterAnalysis::run`]; with `to_bracket` the sweep ends at the
    /// bracket ([`FlutterAnalysis::lowest_crossing`]).
    fn search(&self, to_bracket: bool) -> Result<FlutterResult, StabilityError> {
        self.check_settings()?;
        let p = &self.params;
        let n = self.model.mode_count();
        let q_low = self.q_lowest();
        let max_residual = std::cell::Cell::new(0.0f64);
        // The tracked modes of a linearisation, its eigen-residuals recorded.
        let modes_of_lin = |lin: &Linearisation,
                            previous: Option<&[AeroelasticMode]>|
         -> Result<Vec<AeroelasticMode>, StabilityError> {
            if self.harmonic.borrow().is_some() {
                return self.pk_modes(lin, previous, &max_residual);
            }
            let e = lin.eigen()?;
            max_residual.set(max_residual.get().max(e.max_residual()));
            Ok(track(previous, lin.modes_from(&e)))
        };
        let mut sweep: Vec<SweepPoint> = Vec::with_capacity(p.steps);
        let mut previous: Option<Vec<AeroelasticMode>> = None;
        // (index of the first unstable sweep point, the unstable tracked mode)
        let mut bracket = None;
        // Equilibria found so far: (q, x_e), in evaluation order.
        let mut found: Vec<(f64, Vec<f64>)> = Vec::new();
        let mut tangent_from: Option<(f64, Vec<f64>)> = None;
        let mut sweep_limit = None;
        for s in 0..p.steps {
            let grid = p.q_min + (p.q_max - p.q_min) * s as f64 / (p.steps - 1) as f64;
            let q = if grid == 0.0 { 0.0 } else { grid.max(q_low) };
            let last = found
                .last()
                .map_or_else(|| vec![0.0; n], |(_, x)| x.clone());
            // the last point's SE/LPT tangent scaled to this q: one dual-number pass fewer
            // per point; it sets the equilibrium's convergence rate, not its answer
            let tangent = scaled_tangent(tangent_from.take(), q);
            let lin = match self.at_from(q, &last, tangent.as_deref()) {
                Ok(lin) => lin,
                // above the lowest crossing a limit of the method ends the sweep, not the
                // search: the crossing below it stands
                Err(e) if bracket.is_some() && e.is_method_limit() => {
                    sweep_limit = Some(e.to_string());
                    break;
                }
                Err(e) => return Err(e),
            };
            tangent_from = Some((q, lin.equilibrium.k_aero.clone()));
            let modes = modes_of_lin(&lin, previous.as_deref())?;
            if bracket.is_none() {
                if let Some(k) = modes
                    .iter()
                    .position(|m| m.damping_ratio < -UNSTABLE_DAMPING)
                {
                    bracket = Some((s, k));
                }
            }
            sweep.push(SweepPoint {
                q,
                modes: modes.clone(),
                zw_margin: f64::NAN,
            });
            previous = Some(modes);
            found.push((q, lin.equilibrium.x));
            if to_bracket && bracket.is_some() {
                break;
            }
        }
        let Some((hi_index, k)) = bracket else {
            return Ok(FlutterResult {
                mach: self.mach,
                alpha: self.alpha,
                q_flutter: None,
                location: None,
                frequency_hz: None,
                coupling_modes: None,
                q_zw_zero: None,
                q_lowest: q_low,
                max_eigen_residual: max_residual.get(),
                sweep,
                sweep_limit,
            });
        };
        let lo_index = hi_index.saturating_sub(1);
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
        // The modes at q, tracked from the bracket's lower end.
        let modes_at = |q: f64,
                        found: &mut Vec<(f64, Vec<f64>)>|
         -> Result<Vec<AeroelasticMode>, StabilityError> {
            let lin = evaluate(q, found)?;
            modes_of_lin(&lin, Some(&reference))
        };
        // Re λ of mode k as the function to zero.
        let growth_of = |q: f64, modes: Vec<AeroelasticMode>, k: usize| -> Evaluation {
            (q, modes[k].eigenvalue.re, modes)
        };
        let unstable = |modes: &[AeroelasticMode]| {
            modes
                .iter()
                .position(|m| m.damping_ratio < -UNSTABLE_DAMPING)
        };
        // The bracket's ends are sweep points: their tracked modes are already known
        // (tracked from `reference`, the lower end itself).
        let end = |i: usize, k: usize| growth_of(sweep[i].q, sweep[i].modes.clone(), k);
        let mut k = k;
        // The stable end of the bracket (Ok), raised from still air to q_lowest, or the
        // evaluation at the lowest resolved q if a mode is unstable there already (Err):
        // at the first sweep point, at a sweep point raised to q_lowest, or at q_lowest.
        let lower = if hi_index == 0 || sweep[hi_index].q <= q_low {
            Err(end(hi_index, k))
        } else if sweep[lo_index].q < q_low {
            let modes = modes_at(q_low, &mut found)?;
            if modes[k].eigenvalue.re > 0.0 {
                Err(growth_of(q_low, modes, k))
            } else if let Some(j) = unstable(&modes) {
                k = j;
                Err(growth_of(q_low, modes, j))
            } else {
                Ok(growth_of(q_low, modes, k))
            }
        } else {
            Ok(end(lo_index, k))
        };
        let (location, neg, pos) = match lower {
            Err(e) => (FlutterLocation::AtOrBelowLowest, e.clone(), e),
            Ok(lo) => {
                // Brent on Re λ_k; if another mode is unstable at the stable end of the
                // result, it crosses lower in the interval: refine that one on the interval
                // below (at most once per mode).
                let mut hi = end(hi_index, k);
                let mut lo = lo;
                let mut rebrackets = 0;
                let (neg, pos) = loop {
                    let mode = k;
                    let mut f = |q: f64| -> Result<(f64, Vec<AeroelasticMode>), StabilityError> {
                        let m = modes_at(q, &mut found)?;
                        Ok((m[mode].eigenvalue.re, m))
                    };
                    let (neg, pos) = find_root(&mut f, lo.clone(), hi, p.q_tolerance)?;
                    match unstable(&neg.2) {
                        Some(j) if rebrackets < n => {
                            rebrackets += 1;
                            k = j;
                            hi = growth_of(neg.0, neg.2, j);
                            lo = growth_of(lo.0, lo.2, j);
                        }
                        _ => break (neg, pos),
                    }
                };
                (FlutterLocation::Crossing, neg, pos)
            }
        };
        let (q_f, modes_f) = (pos.0, pos.2.clone());
        let frequency = modes_f[k].frequency_hz;
        let partner = (0..modes_f.len())
            .filter(|&j| j != k)
            .min_by(|&a, &b| {
                let d = |j: usize| (modes_f[j].frequency_hz - frequency).abs();
                d(a).total_cmp(&d(b))
            })
            // A single retained mode is its own partner.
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
            if i + 1 == hi_index
                && location == FlutterLocation::Crossing
                && zw(&neg.2) > 0.0
                && zw(&pos.2) <= 0.0
            {
                q_zw = Some(pos.0);
            } else {
                let reference = w0.modes.clone();
                let mut margin = |q: f64| -> Result<(f64, Vec<AeroelasticMode>), StabilityError> {
                    let lin = evaluate(q, &mut found)?;
                    let modes = modes_of_lin(&lin, Some(&reference))?;
                    Ok((-zw(&modes), modes))
                };
                let b = (w1.q, -w1.zw_margin, w1.modes.clone());
                let a = if w0.q < q_low && w1.q > q_low {
                    let (f, m) = margin(q_low)?;
                    (q_low, f, m)
                } else {
                    (w0.q, -w0.zw_margin, w0.modes.clone())
                };
                q_zw = Some(if a.1 > 0.0 || w1.q <= q_low {
                    // Negative at the lowest resolved q already.
                    q_low
                } else {
                    find_root(&mut margin, a, b, p.q_tolerance)?.1 .0
                });
            }
        }
        Ok(FlutterResult {
            mach: self.mach,
            alpha: self.alpha,
            q_flutter: Some(q_f),
            location: Some(location),
            frequency_hz: Some(frequency),
            coupling_modes: Some((k, partner)),
            q_zw_zero: q_zw,
            q_lowest: q_low,
            max_eigen_residual: max_residual.get(),
            sweep,
            sweep_limit,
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
    use crate::coupling::stability::linearisation::tests::small_model;
    use crate::geometry::Fin;

    /// The soft (polyamide-like) fin of issue 11: E 3 GPa, ρ 1200 kg/m³, c_r 0.345 m, c_t
    /// 0.203 m, b 0.766 m, Λ 44.8°, t 3.25 mm, bevels 29.1/21.1 mm, 8 × 24, 6 modes;
    /// `youngs_modulus` overrides E.
    fn soft_fin(youngs_modulus: f64) -> AeroelasticModel {
        soft_fin_with(youngs_modulus, AeroSettings::default())
    }

    fn soft_fin_with(youngs_modulus: f64, settings: AeroSettings) -> AeroelasticModel {
        let mut def = *Fin::default().definition();
        def.planform.root_chord = 0.345;
        def.planform.tip_chord = 0.203;
        def.planform.span = 0.766;
        def.planform.sweep_le = 44.8;
        def.section.thickness = 3.25e-3;
        def.section.le_bevel = 0.0291;
        def.section.te_bevel = 0.0211;
        def.material.youngs_modulus = youngs_modulus;
        def.material.density = 1200.0;
        def.mesh.chordwise = 8;
        def.mesh.spanwise = 24;
        AeroelasticModel::new(&Fin::new(def).unwrap(), settings).unwrap()
    }

    const SOFT_MACH: f64 = 3.849;

    fn soft_search(
        model: &AeroelasticModel,
        alpha_deg: f64,
        params: FlutterParams,
    ) -> FlutterResult {
        FlutterAnalysis::new(model, SOFT_MACH, alpha_deg.to_radians(), params)
            .run()
            .unwrap()
    }

    /// Issue 11's soft fin at M 3.849, α 3.926° over 0–500 kPa: the search used to take
    /// Brent's minimum step (½ · 1e−7 Pa) from the still-air end of the first bracket and
    /// fail on the atmosphere table at P∞ = 4.8e−9 Pa. Now the bracket's lower end is
    /// q_lowest = γ/2 M² · 0.3734 Pa = 3.87 Pa, where every mode is damped (the aerodynamic
    /// damping derivative dζ/dq is positive for all six), and the flutter point is the
    /// crossing of mode 2 coalescing with mode 1 near 0.9 kPa, every mode stable at the stable
    /// end of the final bracket.
    #[test]
    fn soft_fin_flutters_at_a_low_but_resolved_q() {
        let model = soft_fin(3e9);
        let params = FlutterParams {
            q_max: 500e3,
            steps: 26,
            ..FlutterParams::default()
        };
        let r = soft_search(&model, 3.926, params);
        let q_low = lowest_dynamic_pressure(SOFT_MACH);
        assert_eq!(r.q_lowest, q_low);
        assert!((q_low - 3.872).abs() < 1e-3, "{q_low}");
        let q = r.q_flutter.unwrap();
        eprintln!(
            "soft fin: q_F = {q:.2} Pa, {:.3} Hz, modes {:?}, max eigen residual {:.2e}",
            r.frequency_hz.unwrap(),
            r.coupling_modes,
            r.max_eigen_residual
        );
        assert_eq!(r.location, Some(FlutterLocation::Crossing));
        assert_eq!(r.coupling_modes, Some((1, 0)));
        assert!((800.0..1000.0).contains(&q), "{q}");
        let analysis = FlutterAnalysis::new(&model, SOFT_MACH, 3.926f64.to_radians(), params);
        let at_low = analysis.at(q_low, &[0.0; 6]).unwrap().modes().unwrap();
        assert!(at_low.iter().all(|m| m.damping_ratio > 0.0), "{at_low:?}");
        let below = analysis
            .at(q * (1.0 - 1e-6), &[0.0; 6])
            .unwrap()
            .modes()
            .unwrap();
        assert!(below.iter().all(|m| m.damping_ratio >= 0.0), "{below:?}");
        // The same with a given static temperature (no atmosphere table): the same bound.
        let with_t = soft_search(
            &model,
            3.926,
            FlutterParams {
                static_temperature: Some(230.0),
                ..params
            },
        );
        assert_eq!(with_t.location, Some(FlutterLocation::Crossing));
        assert!(with_t.q_flutter.unwrap() > q_low);
    }

    /// A mode unstable already at the lowest q the search resolves is flutter "at or below"
    /// that q: at q_min = 1 kPa for the soft fin (above its 0.9 kPa flutter point), and at
    /// γ/2 M² · 0.3734 Pa for the same fin in a rubber-like material (E = 3 MPa), which
    /// flutters below the 86 km pressure of the standard atmosphere. (Its 20 kPa sweep finds
    /// mode 3 unstable first; at q_lowest mode 2 is unstable already, and the result names
    /// it.)
    #[test]
    fn flutter_at_or_below_the_lowest_resolved_q() {
        let r = soft_search(
            &soft_fin(3e9),
            3.926,
            FlutterParams {
                q_min: 1e3,
                q_max: 500e3,
                steps: 26,
                ..FlutterParams::default()
            },
        );
        assert_eq!(r.location, Some(FlutterLocation::AtOrBelowLowest));
        assert_eq!((r.q_flutter, r.q_lowest), (Some(1e3), 1e3));
        assert_eq!(r.sweep[0].q, 1e3);
        let rubber = soft_fin(3e6);
        for (q_max, steps) in [
            (500e3, 26),
            (20.0, 11),
            (2.0 * lowest_dynamic_pressure(SOFT_MACH), 2),
        ] {
            let r = soft_search(
                &rubber,
                0.5,
                FlutterParams {
                    q_max,
                    steps,
                    ..FlutterParams::default()
                },
            );
            let q_low = lowest_dynamic_pressure(SOFT_MACH);
            assert_eq!(
                r.location,
                Some(FlutterLocation::AtOrBelowLowest),
                "{q_max}"
            );
            assert_eq!(r.q_flutter, Some(q_low), "{q_max}");
            assert_eq!(r.coupling_modes.map(|m| m.0), Some(1), "{q_max}");
            assert!(r.sweep.iter().all(|p| p.q == 0.0 || p.q >= q_low));
        }
        // Sweep points below q_lowest are raised to it.
        let r = soft_search(
            &rubber,
            0.5,
            FlutterParams {
                q_max: 30.0,
                steps: 31,
                ..FlutterParams::default()
            },
        );
        let q_low = lowest_dynamic_pressure(SOFT_MACH);
        assert_eq!(r.sweep[1].q, q_low);
        assert_eq!(r.sweep[4].q, 4.0);
    }

    /// The soft fin's shape in a material 10 times softer (E = 300 MPa), M 3.849, α 0.5°:
    /// mode 2 flutters at 90 Pa with mode 1 and is stable again by 20 kPa, the first sweep
    /// point, where mode 3 is the first unstable one. Brent on mode 3 alone finds its
    /// crossing near 19.8 kPa, where mode 2 is unstable; the refinement then brackets mode 2
    /// below it, so q_F is the lowest crossing (the same as a 2001-point sweep finds).
    /// (The scenario is that of local piston theory about the surface inclination, the
    /// dissertation's w0, with which it was found; it tests the search, not the physics.)
    #[test]
    fn the_lowest_crossing_wins_over_the_first_unstable_mode_of_the_sweep() {
        let model = soft_fin_with(
            3e8,
            AeroSettings {
                piston_downwash:
                    crate::aerodynamics::strip::piston_theory::PistonDownwash::SurfaceInclination,
                ..AeroSettings::default()
            },
        );
        let coarse = soft_search(
            &model,
            0.5,
            FlutterParams {
                q_max: 500e3,
                steps: 26,
                ..FlutterParams::default()
            },
        );
        assert_eq!(coarse.location, Some(FlutterLocation::Crossing));
        assert_eq!(coarse.coupling_modes, Some((1, 0)));
        let q = coarse.q_flutter.unwrap();
        assert!((85.0..95.0).contains(&q), "{q}");
        // The sweep's first unstable point has mode 3 unstable and mode 2 stable.
        let first = coarse.sweep.iter().find(|p| p.q > 0.0).unwrap();
        assert!(first.modes[2].damping_ratio < 0.0 && first.modes[1].damping_ratio > 0.0);
        let fine = soft_search(
            &model,
            0.5,
            FlutterParams {
                q_max: 200.0,
                steps: 41,
                ..FlutterParams::default()
            },
        );
        let qf = fine.q_flutter.unwrap();
        assert!((q - qf).abs() <= 1e-6 * q, "{q} vs {qf}");
    }

    /// The search ended at the bracket finds the lowest crossing of the full search bit for
    /// bit (location, coupling modes, q_F, frequency), with fewer sweep points; a crossing
    /// at or below the lowest resolved q and a fin that does not flutter in range likewise. Cases: the small ATM model with and without the
    /// correction, the soft fin whose first unstable sweep point is not the lowest crossing,
    /// and the soft fin at or below q_lowest.
    #[test]
    fn the_lowest_crossing_is_the_full_searchs() {
        let atm = small_model(4);
        let strips = AeroelasticModel::new(
            &Fin::new({
                let mut def = *Fin::default().definition();
                def.mesh.chordwise = 10;
                def.mesh.spanwise = 22;
                def.modes = 4;
                def
            })
            .unwrap(),
            AeroSettings {
                aerodynamics: crate::aerodynamics::Aerodynamics::Strip,
                ..AeroSettings::default()
            },
        )
        .unwrap();
        let soft = soft_fin_with(
            3e8,
            AeroSettings {
                piston_downwash:
                    crate::aerodynamics::strip::piston_theory::PistonDownwash::SurfaceInclination,
                ..AeroSettings::default()
            },
        );
        let low = FlutterParams {
            q_max: 500e3,
            steps: 26,
            ..FlutterParams::default()
        };
        let none = FlutterParams {
            q_max: 20e3,
            ..FlutterParams::default()
        };
        let correction = ModalCorrection::for_model(&atm, 2.51, None).unwrap();
        let cases: [(&AeroelasticModel, f64, f64, FlutterParams, bool); 5] = [
            (&atm, 2.51, 0.5, FlutterParams::default(), true),
            (&strips, 2.51, 2.0, FlutterParams::default(), false),
            (&strips, 2.51, 2.0, none, false),
            (&soft, SOFT_MACH, 0.5, low, false),
            (
                &soft_fin(3e9),
                SOFT_MACH,
                3.926,
                FlutterParams { q_min: 1e3, ..low },
                false,
            ),
        ];
        let mut seen = Vec::new();
        for (model, mach, alpha_deg, params, corrected) in cases {
            let analysis = FlutterAnalysis::new(model, mach, alpha_deg.to_radians(), params)
                .with_correction(if corrected { correction.as_ref() } else { None });
            let full = analysis.run().unwrap();
            let lowest = analysis.lowest_crossing().unwrap();
            let case = format!("M {mach} α {alpha_deg}°: {:?}", full.location);
            seen.push(full.location);
            assert_eq!(lowest.location, full.location, "{case}");
            assert_eq!(lowest.coupling_modes, full.coupling_modes, "{case}");
            match (full.q_flutter, lowest.q_flutter) {
                (Some(a), Some(b)) => {
                    assert_eq!(a.to_bits(), b.to_bits(), "{case}: {a} vs {b}");
                    assert_eq!(full.frequency_hz, lowest.frequency_hz, "{case}");
                    assert!(lowest.sweep.len() < full.sweep.len(), "{case}");
                }
                (None, None) => assert_eq!(lowest.sweep.len(), full.sweep.len()),
                other => panic!("{case}: {other:?}"),
            }
        }
        let crossing = Some(FlutterLocation::Crossing);
        let below = Some(FlutterLocation::AtOrBelowLowest);
        assert_eq!(seen, [crossing, crossing, None, crossing, below]);
    }

    /// Settings outside their ranges are typed errors naming the setting.
    #[test]
    fn search_settings_are_checked() {
        let model = small_model(2);
        let q_low = lowest_dynamic_pressure(2.51);
        for (params, name) in [
            (
                FlutterParams {
                    q_min: -1.0,
                    ..FlutterParams::default()
                },
                "q_min",
            ),
            (
                FlutterParams {
                    q_min: f64::NAN,
                    ..FlutterParams::default()
                },
                "q_min",
            ),
            (
                FlutterParams {
                    q_max: 0.5 * q_low,
                    ..FlutterParams::default()
                },
                "q_max",
            ),
            (
                FlutterParams {
                    q_min: 5e3,
                    q_max: 5e3,
                    ..FlutterParams::default()
                },
                "q_max",
            ),
            (
                FlutterParams {
                    steps: 1,
                    ..FlutterParams::default()
                },
                "steps",
            ),
            (
                FlutterParams {
                    q_tolerance: 0.0,
                    ..FlutterParams::default()
                },
                "q_tolerance",
            ),
            (
                FlutterParams {
                    structural_damping: -0.01,
                    ..FlutterParams::default()
                },
                "structural_damping",
            ),
        ] {
            match FlutterAnalysis::new(&model, 2.51, 0.0, params).run() {
                Err(StabilityError::Setting { name: n, .. }) => assert_eq!(n, name),
                other => panic!("{name}: {other:?}"),
            }
        }
        let e = FlutterAnalysis::new(
            &model,
            2.51,
            0.0,
            FlutterParams {
                q_max: 1.0,
                ..FlutterParams::default()
            },
        )
        .run()
        .unwrap_err();
        assert!(e.to_string().contains("q_max = 1 is outside"), "{e}");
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
