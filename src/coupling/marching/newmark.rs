//! Newmark-β time marching with strong (sub-iterated) fluid–structure coupling
//! (physics.md §5; the dissertation §4.4, eqs. 4.60–4.71; Newmark, J. Eng. Mech. Div. ASCE
//! 85, 1959).
//!
//! Average acceleration (γ_N = 1/2, β_N = 1/4: unconditionally stable, no numerical
//! damping, period error ΔT/T ≈ (ωΔt)²/12):
//!
//! u⁺ = ũ + β Δt² a⁺,  ũ = u + Δt v + (½ − β) Δt² a;   v⁺ = ṽ + γ Δt a⁺,  ṽ = v + (1 − γ) Δt a.
//!
//! The step solves R(a⁺) = M a⁺ + C v⁺ + K u⁺ − F(u⁺, v⁺) = 0 by iterating the loads:
//!
//! * modal (M = I, C = diag 2ζω, K = Ω²): quasi-Newton with the matrix
//!   J = I + γΔt (C − C_a) + βΔt² (Ω² − K_a), K_a, C_a the exact aerodynamic Jacobians at
//!   the reference state (when given), or the dissertation's fixed point with the
//!   structural part only (J = I + γΔt C + βΔt² Ω²). Both converge to the same solution of
//!   R = 0; the Jacobian only changes the iteration count.
//! * full order: the fixed point (M + βΔt² K) a⁺ = F(u⁺, v⁺) − C v⁺ − K ũ with the sparse
//!   matrix factorised once (structural damping, if any, is the modal C on the retained
//!   modes, applied on the right-hand side).
//!
//! Stopping rule of the modal iteration (the simplified-Newton rule of Hairer & Wanner,
//! *Solving Ordinary Differential Equations II*, 2nd ed., §IV.8, eqs. 8.10–8.13): with
//! ‖δ_k‖ the relative size of the k-th acceleration update and θ_k = ‖δ_k‖/‖δ_{k−1}‖ the
//! observed contraction, the error of the updated iterate is estimated by η_k ‖δ_k‖,
//! η_k = θ_k/(1 − θ_k); for the first update, before any θ of this step is known,
//! η_1 = max(η_old, ε)^0.8 with η_old from the last step that measured one (1 initially).
//! The step accepts the updated iterate when η_k ‖δ_k‖ ≤ tolerance (or, from the second
//! update on, ‖δ_k‖ ≤ tolerance, the rule of the fixed point). Near a smooth solution the
//! quasi-Newton contraction is ~1e−6 (βΔt²‖K − K_a‖ with the Jacobians at the reference),
//! so one load evaluation per step suffices where a test of ‖δ_k‖ alone needs two. The
//! resultants returned are those of the last load evaluation, within the tolerance of the
//! committed state; η is part of the state a restored simulation needs to continue
//! bitwise.
//!
//! Jacobian refresh (the same section of Hairer & Wanner: recompute the Jacobian when the
//! simplified iteration diverges): when an update is not smaller than the one before
//! (θ_k ≥ 1), K_a and C_a are re-formed at the current iterate (exact, dual numbers) and
//! the iteration continues as Newton's method from there; the refreshed Jacobians stay the
//! stepper's (they are part of its state). A smooth problem never needs it; where the loads'
//! derivatives change by orders of magnitude within one step (local flow barely supersonic
//! behind a shock near detachment, where the piston coefficients grow as (M_SE² − 1)^(−7/2),
//! issue 11's campaign seed 0x1100000000020d) the frozen-Jacobian iteration stalls, and
//! the refreshed one converges or reaches the typed out-of-envelope error of the loads.
//!
//! A step whose iteration does not converge within the cap is an error and the state is
//! left as it was.
//!
//! With a reduced-order load model set ([`ModalNewmark::set_reduced_loads`],
//! [`crate::coupling::loads::cubic_loads`]), the modal sub-iteration takes its loads from the model while the
//! iterate lies in the model's trust region and evaluates them exactly otherwise; the
//! iteration and its stopping rule are the same.

use crate::aerodynamics::gas::free_stream::FreeStream;
use crate::aerodynamics::loads::{AeroWorkspace, Resultants};
use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use crate::coupling::loads::correction::{CorrectionOperators, RESULTANT_ROWS};
use crate::coupling::loads::cubic_loads::{CubicLoads, CubicScratch};
use crate::coupling::model::actuator::{crossing_fraction, Contact, DeadZone};
use crate::coupling::model::aeroelastic::ModalMount;
use crate::coupling::model::aeroelastic::{AeroelasticModel, ModalWorkspace, D8};
use crate::structure::sparse::{SpdFactor, SymmetricMatrix};
use nalgebra::DMatrix;
use std::fmt;
use std::sync::Arc;

/// Newmark parameters γ_N, β_N (average acceleration).
pub const GAMMA_N: f64 = 0.5;
pub const BETA_N: f64 = 0.25;

/// Settings of the coupled time step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewmarkParams {
    /// Time step \[s\].
    pub dt: f64,
    /// Relative tolerance on the acceleration update.
    pub tolerance: f64,
    /// Sub-iteration cap.
    pub max_iterations: usize,
    /// Modal structural damping ratio ζ_s.
    pub structural_damping: f64,
}

/// The default Δt = T_min/π², T_min the shortest retained period (physics.md §5).
pub fn default_time_step(model: &AeroelasticModel) -> f64 {
    let w_max = model.omega().iter().copied().fold(0.0, f64::max);
    2.0 * std::f64::consts::PI / w_max / (std::f64::consts::PI * std::f64::consts::PI)
}

/// The default Δt of the modal formulation: T_min/π² over the modes of the fin. On a
/// spindle with a linear actuator spring the highest vector of the basis carries the rigid
/// pitch (`docs/mount.md`): its own frequency is not a mode of the fin (1675 Hz against the
/// clamped 3 mm ATM fin's highest retained 1154 Hz; the correction's frequency range leaves
/// it out too, [`crate::coupling::loads::correction`]), and it is left out, which takes 2.3× fewer steps on
/// that fin (its command response is then resolved less: docs/validation.md). With
/// free-play its contact transitions excite that vector, and it is kept
/// ([`default_time_step`]), as in the full-order formulation.
pub fn modal_time_step(model: &AeroelasticModel) -> f64 {
    let linear_spindle = model
        .mount
        .as_ref()
        .is_some_and(|m| !m.actuator.has_freeplay());
    let mut omega = model.omega().to_vec();
    if !linear_spindle || omega.len() < 2 {
        return default_time_step(model);
    }
    omega.sort_by(f64::total_cmp);
    let w_max = omega[omega.len() - 2];
    2.0 * std::f64::consts::PI / w_max / (std::f64::consts::PI * std::f64::consts::PI)
}

/// Why a step failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepError {
    /// Loads could not be evaluated at an iterate.
    Aerodynamics(OutOfEnvelope),
    /// The sub-iteration did not converge.
    NotConverged {
        iterations: usize,
        relative_update: f64,
    },
    /// The response became non-finite.
    NonFinite,
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            StepError::Aerodynamics(e) => write!(f, "time step: {e}"),
            StepError::NotConverged { iterations, relative_update } => write!(
                f,
                "time step: strong coupling did not converge in {iterations} sub-iterations (relative update {relative_update:.3e})"
            ),
            StepError::NonFinite => write!(f, "time step: the response became non-finite"),
        }
    }
}

impl std::error::Error for StepError {}

/// Displacement, velocity, acceleration (modal coordinates or free DOF), and the lag states
/// of the lifting-surface correction (L n values, lag-major; empty without it).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct State {
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    pub lag: Vec<f64>,
}

impl State {
    /// At rest, without lag states.
    pub fn zeros(n: usize) -> Self {
        Self::with_lags(n, 0)
    }

    /// At rest, with `lags` lag-state values (all zero: the fluid at rest).
    pub fn with_lags(n: usize, lags: usize) -> Self {
        Self {
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            lag: vec![0.0; lags],
        }
    }
}

/// A dense LU factorisation with partial pivoting of an n × n matrix (n ≤ a few dozen),
/// stored in place, for the Newton matrices of the modal step: re-formed without
/// allocation (the crossing of a free-play contact inside a step needs new ones).
#[derive(Clone, Debug, PartialEq)]
struct DenseLu {
    n: usize,
    lu: Vec<f64>,
    pivot: Vec<usize>,
    /// Whether the matrix was non-singular (and finite).
    regular: bool,
}

impl DenseLu {
    fn new(n: usize) -> Self {
        Self {
            n,
            lu: vec![0.0; n * n],
            pivot: vec![0; n],
            regular: false,
        }
    }

    /// Factorises the row-major matrix `a` (n × n). Allocation-free.
    fn factor(&mut self, a: &[f64]) {
        let n = self.n;
        self.lu.copy_from_slice(a);
        self.regular = true;
        for k in 0..n {
            let p = (k..n)
                .max_by(|&i, &j| {
                    self.lu[i * n + k]
                        .abs()
                        .total_cmp(&self.lu[j * n + k].abs())
                })
                .unwrap_or(k);
            self.pivot[k] = p;
            if p != k {
                for c in 0..n {
                    self.lu.swap(k * n + c, p * n + c);
                }
            }
            let d = self.lu[k * n + k];
            if d == 0.0 || !d.is_finite() {
                self.regular = false;
                return;
            }
            for i in k + 1..n {
                let f = self.lu[i * n + k] / d;
                self.lu[i * n + k] = f;
                for c in k + 1..n {
                    self.lu[i * n + c] -= f * self.lu[k * n + c];
                }
            }
        }
    }

    /// Solves A x = b in place; false for a singular matrix.
    fn solve(&self, b: &mut [f64]) -> bool {
        if !self.regular {
            return false;
        }
        let n = self.n;
        for k in 0..n {
            b.swap(k, self.pivot[k]);
        }
        for i in 0..n {
            let row = &self.lu[i * n..i * n + i];
            let s: f64 = row.iter().zip(&b[..i]).map(|(l, x)| l * x).sum();
            b[i] -= s;
        }
        for i in (0..n).rev() {
            let row = &self.lu[i * n + i + 1..(i + 1) * n];
            let s: f64 = row.iter().zip(&b[i + 1..]).map(|(u, x)| u * x).sum();
            b[i] = (b[i] - s) / self.lu[i * n + i];
        }
        true
    }
}

/// The Newton matrices of one step length: the contact state's, and the in-gap state's for
/// a spindle with free-play.
#[derive(Clone, Debug, PartialEq)]
struct NewtonMatrices {
    dt: f64,
    contact: DenseLu,
    gap: Option<DenseLu>,
}

/// The dual-number workspace of the Jacobian refreshes: scratch whose contents never
/// outlive a refresh, so a clone starts without one (the stepper is cloned for every
/// transactional step and input change; the workspace is ~9× the size of the f64 one).
#[derive(Debug, Default)]
struct DualScratch(Option<Box<ModalWorkspace<D8>>>);

impl Clone for DualScratch {
    fn clone(&self) -> Self {
        Self(None)
    }
}

/// Modal Newmark stepper with its per-instance caches.
#[derive(Clone, Debug)]
pub struct ModalNewmark {
    pub params: NewmarkParams,
    /// Structural damping (row-major n × n, [`AeroelasticModel::modal_damping`]) and
    /// stiffness Ω² (contact state for a spindle).
    c: Vec<f64>,
    k: Vec<f64>,
    /// The spindle mount and the actuator command δ \[rad\].
    mount: Option<ModalMount>,
    delta: f64,
    /// Aerodynamic Jacobians (K_a, C_a) of the Newton matrix, if any.
    jacobians: Option<(Vec<f64>, Vec<f64>)>,
    /// The lifting-surface correction at the current flight condition, if any.
    correction: Option<CorrectionOperators>,
    /// The Newton matrices of Δt, and of the parts of a step split at a free-play contact.
    newton: NewtonMatrices,
    split: NewtonMatrices,
    /// Scratch: a matrix, the correction's ∂ΔQ/∂a⁺.
    matrix: Vec<f64>,
    step_derivative: Vec<f64>,
    ws: ModalWorkspace<f64>,
    /// Dual-number workspace of a Jacobian refresh (allocated at the first one; scratch, so
    /// a copy of the stepper does not copy it).
    dual_ws: DualScratch,
    next: State,
    /// The state at the start of a step that is split at a contact.
    saved: State,
    residual: Vec<f64>,
    /// Correction forces (modes, F_z, M_y) at the step start and at the iterate.
    start_force: Vec<f64>,
    force: Vec<f64>,
    /// η = θ/(1 − θ) of the last step that measured the contraction θ of the iteration
    /// (1 before any; module docs).
    rate: f64,
    /// The reduced-order load model at the flight condition, if any (the sub-iteration's
    /// loads inside its trust region; the exact loads outside).
    reduced: Option<Arc<CubicLoads>>,
    reduced_scratch: CubicScratch,
    /// Load evaluations of the sub-iteration so far: exact, and by the reduced-order model.
    pub evaluations: LoadEvaluations,
}

/// Load evaluations of the sub-iteration: exact (including every fallback from the
/// reduced-order model) and by the reduced-order model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadEvaluations {
    pub exact: u64,
    pub reduced: u64,
}

/// Most parts one step is split into at free-play contacts.
const MAX_SPLITS: usize = 4;

impl ModalNewmark {
    /// A stepper; `jacobians` = (K_a, C_a) row-major n × n for the quasi-Newton matrix,
    /// `None` for the structural fixed point.
    pub fn new(
        model: &AeroelasticModel,
        params: NewmarkParams,
        jacobians: Option<(&[f64], &[f64])>,
    ) -> Self {
        let n = model.mode_count();
        let c = model.modal_damping(params.structural_damping);
        let k: Vec<f64> = model.omega().iter().map(|w| w * w).collect();
        let mount = model.mount.clone();
        let gap = mount
            .as_ref()
            .filter(|m| m.actuator.has_freeplay())
            .map(|_| DenseLu::new(n));
        let matrices = NewtonMatrices {
            dt: params.dt,
            contact: DenseLu::new(n),
            gap,
        };
        let mut s = Self {
            params,
            c,
            k,
            mount,
            delta: 0.0,
            jacobians: jacobians.map(|(a, b)| (a.to_vec(), b.to_vec())),
            correction: None,
            newton: matrices.clone(),
            split: matrices,
            matrix: vec![0.0; n * n],
            step_derivative: vec![0.0; n * n],
            ws: model.workspace(),
            dual_ws: DualScratch(None),
            next: State::zeros(n),
            saved: State::zeros(n),
            residual: vec![0.0; n],
            start_force: Vec::new(),
            force: Vec::new(),
            rate: 1.0,
            reduced: None,
            reduced_scratch: CubicScratch::default(),
            evaluations: LoadEvaluations::default(),
        };
        s.reform();
        s
    }

    /// The stepper with the lifting-surface correction `correction` (None: strip theory
    /// alone); re-forms the Newton matrix, which then contains the correction exactly.
    pub fn with_correction(mut self, correction: Option<CorrectionOperators>) -> Self {
        self.set_correction(correction);
        self
    }

    /// Replaces the correction operators (a new flight condition); re-forms the Newton
    /// matrix.
    pub fn set_correction(&mut self, correction: Option<CorrectionOperators>) {
        let n = self.k.len();
        let rows = n + RESULTANT_ROWS;
        let lags = correction.as_ref().map_or(0, |c| c.lag_state_len());
        self.next.lag = vec![0.0; lags];
        self.saved.lag = vec![0.0; lags];
        self.start_force = vec![0.0; rows];
        self.force = vec![0.0; rows];
        self.correction = correction;
        self.reform();
    }

    /// Sets the actuator command δ \[rad\] (a spindle mount; ignored when clamped).
    pub fn set_delta(&mut self, delta: f64) {
        self.delta = delta;
    }

    /// Sets (or with None removes) the reduced-order load model of the sub-iteration; it
    /// must belong to the flight condition the stepper is stepped at.
    pub fn set_reduced_loads(&mut self, model: Option<Arc<CubicLoads>>) {
        self.reduced_scratch = model.as_ref().map(|m| m.scratch()).unwrap_or_default();
        self.reduced = model;
    }

    /// The reduced-order load model, if any.
    pub fn reduced_loads(&self) -> Option<&Arc<CubicLoads>> {
        self.reduced.as_ref()
    }

    /// The correction operators, if any.
    pub fn correction(&self) -> Option<&CorrectionOperators> {
        self.correction.as_ref()
    }

    /// Length of the lag state this stepper expects in [`State::lag`].
    pub fn lag_state_len(&self) -> usize {
        self.correction.as_ref().map_or(0, |c| c.lag_state_len())
    }

    fn reform(&mut self) {
        let dt = self.params.dt;
        self.form(dt, false);
    }

    /// Forms the Newton matrices of a step of `dt` into `self.newton` (or `self.split`):
    /// J = I + γΔt (C − C_a) + βΔt² (Ω² − K_a) − D, D = ∂ΔQ/∂a⁺ of the correction
    /// ([`CorrectionOperators::step_derivative_into`]), and in the gap
    /// J − βΔt² k_θ p pᵀ. Allocation-free.
    fn form(&mut self, dt: f64, split: bool) {
        let n = self.k.len();
        let (g, b) = (GAMMA_N, BETA_N);
        if let Some(c) = &self.correction {
            c.step_derivative_into(dt, BETA_N, GAMMA_N, &mut self.step_derivative);
        }
        for r in 0..n {
            for col in 0..n {
                let i = r * n + col;
                let diag = if r == col {
                    1.0 + b * dt * dt * self.k[r]
                } else {
                    0.0
                };
                let structural = diag + g * dt * self.c[i];
                let aero = match &self.jacobians {
                    Some((ka, ca)) => structural - g * dt * ca[i] - b * dt * dt * ka[i],
                    None => structural,
                };
                self.matrix[i] = match self.correction {
                    Some(_) => aero - self.step_derivative[i],
                    None => aero,
                };
            }
        }
        let target = if split {
            &mut self.split
        } else {
            &mut self.newton
        };
        target.dt = dt;
        target.contact.factor(&self.matrix);
        if let (Some(gap), Some(m)) = (target.gap.as_mut(), &self.mount) {
            let k = m.actuator.stiffness;
            for r in 0..n {
                for col in 0..n {
                    self.matrix[r * n + col] -= b * dt * dt * k * m.pitch[r] * m.pitch[col];
                }
            }
            gap.factor(&self.matrix);
        }
    }

    /// The convergence-rate factor η carried from step to step (part of the state: a
    /// restored state continues bitwise only with it).
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// Restores the convergence-rate factor η (finite, ≥ 0).
    pub fn set_rate(&mut self, rate: f64) {
        self.rate = rate;
    }

    /// The aerodynamic Jacobians (K_a, C_a) of the Newton matrix.
    pub fn jacobians(&self) -> Option<&(Vec<f64>, Vec<f64>)> {
        self.jacobians.as_ref()
    }

    /// Re-forms the aerodynamic Jacobians (K_a, C_a) of the Newton matrix at the state
    /// (x, ẋ) of the flight condition `fs` (exact, dual numbers) and the Newton matrices
    /// with them; the Newton matrix only sets the convergence rate, not the answer.
    /// Without Jacobians (the structural fixed point) nothing changes.
    pub fn refresh_jacobians(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        x: &[f64],
        xdot: &[f64],
    ) -> Result<(), OutOfEnvelope> {
        let Some((ka, ca)) = &mut self.jacobians else {
            return Ok(());
        };
        let ws = self
            .dual_ws
            .0
            .get_or_insert_with(|| Box::new(model.workspace::<D8>()));
        model.jacobians(fs, x, xdot, ws, true, ka, ca)?;
        self.reform();
        Ok(())
    }

    /// Changes the time step (re-forms the Newton matrix only).
    pub fn set_dt(&mut self, dt: f64) {
        self.params.dt = dt;
        self.reform();
        self.rate = 1.0;
    }

    /// Generalised forces at a state (SE/LPT only).
    pub fn loads(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        x: &[f64],
        v: &[f64],
    ) -> Result<(Vec<f64>, Resultants<f64>), OutOfEnvelope> {
        let r = model.modal_loads(fs, x, v, &mut self.ws)?;
        Ok((self.ws.q.clone(), r))
    }

    /// The resultants of a state: SE/LPT plus the correction's F_z and M_y.
    pub fn resultants(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        state: &State,
    ) -> Result<Resultants<f64>, OutOfEnvelope> {
        let r = model.modal_loads(fs, &state.u, &state.v, &mut self.ws)?;
        Ok(self.corrected(model, state, r))
    }

    /// `r` with the correction's normal force and pitching moment at `state` added.
    fn corrected(
        &mut self,
        model: &AeroelasticModel,
        state: &State,
        mut r: Resultants<f64>,
    ) -> Resultants<f64> {
        if let Some(c) = &self.correction {
            c.force(&state.u, &state.v, &state.a, &state.lag, &mut self.force);
            c.correct_resultants(&self.force, model.aero.hinge_x, &mut r);
        }
        r
    }

    /// The structural and actuator force C v + Ω² u + k_θ p [D(θ − δ) − θ] into `out`;
    /// returns the contact state (Contact::Positive for a clamped fin).
    fn structural(&self, u: &[f64], v: &[f64], out: &mut [f64]) -> Contact {
        let n = u.len();
        for i in 0..n {
            let mut f = self.k[i] * u[i];
            for (c, v) in self.c[i * n..(i + 1) * n].iter().zip(v) {
                f += c * v;
            }
            out[i] = f;
        }
        match &self.mount {
            Some(m) => {
                // add_force adds −k_θ p [D − θ], the force on the right-hand side
                for o in out.iter_mut() {
                    *o = -*o;
                }
                let contact = m.add_force(u, self.delta, None, out);
                for o in out.iter_mut() {
                    *o = -*o;
                }
                contact
            }
            None => Contact::Positive,
        }
    }

    /// Consistent acceleration of a state, (I − M_c) a = Q + ΔQ(a = 0) − C v − Ω² x −
    /// k_θ p [D(θ − δ) − θ] (modal mass is the identity; M_c the correction's apparent
    /// mass).
    pub fn initial_acceleration(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        state: &mut State,
    ) -> Result<Resultants<f64>, OutOfEnvelope> {
        let r = model.modal_loads(fs, &state.u, &state.v, &mut self.ws)?;
        let n = state.a.len();
        let mut s = vec![0.0; n];
        self.structural(&state.u, &state.v, &mut s);
        for ((a, q), s) in state.a.iter_mut().zip(&self.ws.q).zip(&s) {
            *a = q - s;
        }
        if let Some(c) = &self.correction {
            let zero = vec![0.0; n];
            c.force(&state.u, &state.v, &zero, &state.lag, &mut self.force);
            let m = DMatrix::from_fn(n, n, |r, col| {
                f64::from(u8::from(r == col)) - c.mass[r * n + col]
            });
            let rhs = nalgebra::DVector::from_fn(n, |i, _| state.a[i] + self.force[i]);
            if let Some(a) = m.lu().solve(&rhs) {
                state.a.copy_from_slice(a.as_slice());
            }
        }
        Ok(self.corrected(model, state, r))
    }

    /// Advances `state` by one step; on error `state` (and the rate η) is unchanged. Returns
    /// the sub-iteration count (= load evaluations) and the resultants of the last load
    /// evaluation (module docs), with the correction's at the committed state.
    ///
    /// With free-play, a step whose pitch crosses a contact boundary |θ − δ| = g is split
    /// at the crossing, so that each part has a smooth force law and the method keeps its
    /// order (up to `MAX_SPLITS` parts); the linear predictor, which costs no load
    /// evaluation, locates the crossing before the step is taken, so that a crossing costs
    /// about one load evaluation more than a step without one (`step_with_contacts`).
    /// Allocation-free.
    pub fn step(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        state: &mut State,
    ) -> Result<(usize, Resultants<f64>), StepError> {
        let dt = self.params.dt;
        let Some(zone) = self
            .mount
            .as_ref()
            .map(|m| m.actuator)
            .filter(|a| a.has_freeplay())
        else {
            return self.advance(model, fs, state, dt, false);
        };
        let delta = self.delta;
        let mut saved = std::mem::take(&mut self.saved);
        let r = step_with_contacts(
            zone,
            delta,
            dt,
            state,
            &mut saved,
            &mut ModalSplit {
                stepper: self,
                model,
                fs,
                predicted: None,
            },
        );
        self.saved = saved;
        r
    }

    /// The linear predictor of a step of `dt` from `state` into `self.next.a` (module docs);
    /// no load evaluation.
    fn predictor(&mut self, state: &State, dt: f64, split: bool) -> Result<(), StepError> {
        if split && self.split.dt != dt {
            self.form(dt, true);
        }
        let n = state.u.len();
        // Linear predictor: one Newton step on the loads linearised about the current state,
        // Q ≈ Q_n + K_a Δx + C_a Δv with Q_n = a_n + C v_n + K x_n − ΔQ_n (the converged
        // equation of motion), from a⁺ = a_n; the correction ΔQ and the actuator are taken
        // exactly. Exact for the LTI part, so the sub-iteration only has to remove the
        // nonlinear remainder. Uses nothing but the state: a restored state continues
        // bitwise.
        {
            let next = &mut self.next;
            for i in 0..n {
                next.u[i] = state.u[i] + dt * state.v[i] + 0.5 * dt * dt * state.a[i];
                next.v[i] = state.v[i] + dt * state.a[i];
            }
        }
        // R(a_n) − R_n: the structure and actuator at the predictor less at the start
        let (mut s0, mut s1) = (
            std::mem::take(&mut self.start_force),
            std::mem::take(&mut self.force),
        );
        let rows = n + RESULTANT_ROWS;
        s0.resize(rows, 0.0);
        s1.resize(rows, 0.0);
        self.structural(&state.u, &state.v, &mut s0[..n]);
        let contact = self.structural(&self.next.u, &self.next.v, &mut s1[..n]);
        for i in 0..n {
            let mut r = s1[i] - s0[i];
            if let Some((ka, ca)) = &self.jacobians {
                for j in 0..n {
                    r -= ka[i * n + j] * (self.next.u[j] - state.u[j])
                        + ca[i * n + j] * (self.next.v[j] - state.v[j]);
                }
            }
            self.residual[i] = r;
        }
        (self.start_force, self.force) = (s0, s1);
        if let Some(c) = &self.correction {
            // − (ΔQ(predictor) − ΔQ_n)
            c.force(
                &state.u,
                &state.v,
                &state.a,
                &state.lag,
                &mut self.start_force,
            );
            c.advance_lags(dt, &state.lag, &state.v, &self.next.v, &mut self.next.lag);
            c.force(
                &self.next.u,
                &self.next.v,
                &state.a,
                &self.next.lag,
                &mut self.force,
            );
            for i in 0..n {
                self.residual[i] -= self.force[i] - self.start_force[i];
            }
        }
        if !self.solve(contact, split) {
            return Err(StepError::NonFinite);
        }
        for i in 0..n {
            self.next.a[i] = state.a[i] - self.residual[i];
        }
        Ok(())
    }

    /// One Newmark step of `dt` (the stepper's Δt, or a part of it with `split`).
    fn advance(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        state: &mut State,
        dt: f64,
        split: bool,
    ) -> Result<(usize, Resultants<f64>), StepError> {
        self.predictor(state, dt, split)?;
        self.iterate(model, fs, state, dt, split)
    }

    /// The sub-iteration of a step of `dt` from the [`Self::predictor`] of the same
    /// `state`, `dt` and `split` in `self.next.a`.
    fn iterate(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        state: &mut State,
        dt: f64,
        split: bool,
    ) -> Result<(usize, Resultants<f64>), StepError> {
        let n = state.u.len();
        let mut previous_rel = f64::NAN;
        for it in 1..=self.params.max_iterations {
            for i in 0..n {
                (self.next.u[i], self.next.v[i]) =
                    kinematics(dt, state.u[i], state.v[i], state.a[i], self.next.a[i]);
            }
            let reduced = self.reduced.as_ref().and_then(|m| {
                m.evaluate(
                    &self.next.u,
                    &self.next.v,
                    &mut self.reduced_scratch,
                    &mut self.ws.q,
                )
            });
            let r = match reduced {
                Some(r) => {
                    self.evaluations.reduced += 1;
                    r
                }
                None => {
                    self.evaluations.exact += 1;
                    model
                        .modal_loads(fs, &self.next.u, &self.next.v, &mut self.ws)
                        .map_err(StepError::Aerodynamics)?
                }
            };
            if let Some(c) = &self.correction {
                c.advance_lags(dt, &state.lag, &state.v, &self.next.v, &mut self.next.lag);
                c.force(
                    &self.next.u,
                    &self.next.v,
                    &self.next.a,
                    &self.next.lag,
                    &mut self.force,
                );
            }
            let correction = self.correction.is_some();
            let mut structural = std::mem::take(&mut self.start_force);
            let contact = self.structural(&self.next.u, &self.next.v, &mut structural[..n]);
            let mut scale = 0.0;
            for (i, s) in structural.iter().enumerate().take(n) {
                let q = if correction {
                    self.ws.q[i] + self.force[i]
                } else {
                    self.ws.q[i]
                };
                let a = self.next.a[i];
                self.residual[i] = a + s - q;
                // the elastic force Ω² u too: on a spindle at rest in still air the
                // structural force is the difference of Ω² u and the actuator's k_θ p δ,
                // which cancel, and the residual's round-off is that of the terms
                let elastic = self.k[i] * self.next.u[i];
                scale += a * a + s * s + q * q + elastic * elastic;
            }
            self.start_force = structural;
            if !self.solve(contact, split) {
                return Err(StepError::NonFinite);
            }
            let mut update = 0.0;
            for i in 0..n {
                self.next.a[i] -= self.residual[i];
                update += self.residual[i] * self.residual[i];
                // the updated acceleration too: a step from rest (a = Ω²x = Q = 0) that
                // a new actuator command starts has no other scale
                scale += self.next.a[i] * self.next.a[i];
            }
            let rel = (update / scale.max(f64::MIN_POSITIVE)).sqrt();
            if !rel.is_finite() || !self.next.a.iter().all(|a| a.is_finite()) {
                return Err(StepError::NonFinite);
            }
            // Error estimate of the updated iterate, η‖δ_k‖ (module docs).
            // (Before any θ of this step, or after a Jacobian refresh, from the last rate.)
            let theta = rel / previous_rel;
            let eta = if previous_rel.is_nan() {
                self.rate.max(f64::EPSILON).powf(0.8)
            } else if theta < 1.0 {
                theta / (1.0 - theta)
            } else {
                f64::INFINITY
            };
            let tol = self.params.tolerance;
            if eta * rel <= tol || (it > 1 && rel <= tol) || update == 0.0 {
                if !previous_rel.is_nan() && eta.is_finite() {
                    self.rate = eta;
                }
                // Commit the updated iterate.
                let next = &mut self.next;
                for i in 0..n {
                    (next.u[i], next.v[i]) =
                        kinematics(dt, state.u[i], state.v[i], state.a[i], next.a[i]);
                }
                if let Some(c) = &self.correction {
                    c.advance_lags(dt, &state.lag, &state.v, &next.v, &mut next.lag);
                    state.lag.copy_from_slice(&next.lag);
                }
                state.u.copy_from_slice(&next.u);
                state.v.copy_from_slice(&next.v);
                state.a.copy_from_slice(&next.a);
                return Ok((it, self.corrected(model, state, r)));
            }
            if it == self.params.max_iterations {
                return Err(StepError::NotConverged {
                    iterations: it,
                    relative_update: rel,
                });
            }
            previous_rel = rel;
            if theta >= 1.0 {
                if let Some((ka, ca)) = &mut self.jacobians {
                    // Diverging (θ ≥ 1): Newton from the current iterate (module docs).
                    let next = &mut self.next;
                    for i in 0..n {
                        (next.u[i], next.v[i]) =
                            kinematics(dt, state.u[i], state.v[i], state.a[i], next.a[i]);
                    }
                    let ws = self
                        .dual_ws
                        .0
                        .get_or_insert_with(|| Box::new(model.workspace::<D8>()));
                    model
                        .jacobians(fs, &next.u, &next.v, ws, true, ka, ca)
                        .map_err(StepError::Aerodynamics)?;
                    self.form(dt, split);
                    previous_rel = f64::NAN;
                }
            }
        }
        Err(StepError::NotConverged {
            iterations: 0,
            relative_update: f64::NAN,
        })
    }

    /// Solves the Newton system for `self.residual` in place with the matrix of the contact
    /// state.
    fn solve(&mut self, contact: Contact, split: bool) -> bool {
        let m = if split { &self.split } else { &self.newton };
        let lu = match (&m.gap, contact) {
            (Some(gap), Contact::Gap) => gap,
            _ => &m.contact,
        };
        lu.solve(&mut self.residual)
    }
}

/// Accuracy, relative to the free-play half-width g, to which a part of a step split at a
/// free-play contact ends on the contact boundary (the energy a kink left inside a step
/// adds is of the order of k_θ times the square of the overshoot: negligible at this).
const CONTACT_TOLERANCE: f64 = 1e-10;

/// Most evaluations of a part's end while its length is corrected to end on a contact
/// boundary.
const CROSSING_ITERATIONS: usize = 12;

/// The pitch DOF of a state: angle θ \[rad\], rate θ̇ \[rad/s\], acceleration θ̈ \[rad/s²\].
#[derive(Clone, Copy, Debug)]
struct Pitch {
    angle: f64,
    rate: f64,
    acceleration: f64,
}

/// A Newmark stepper whose steps [`step_with_contacts`] splits at free-play contacts.
trait SplitStep {
    /// What a step returns besides its iteration count (the resultants).
    type Loads;
    /// The pitch DOF of `state`.
    fn pitch(&self, state: &State) -> Pitch;
    /// One step of `h` from `state` into `state` (`split`: a part of the stepper's Δt);
    /// the iteration count and the loads.
    fn advance(
        &mut self,
        state: &mut State,
        h: f64,
        split: bool,
    ) -> Result<(usize, Self::Loads), StepError>;
    /// The pitch at the end of a step of `h` from `state` without a load evaluation (the
    /// stepper's linear predictor), or None if it has none.
    fn predict(&mut self, state: &State, h: f64, split: bool) -> Option<Pitch>;
}

/// d(θ⁺ − δ)/dτ of a part of length τ h ending at `end`, from `start`: the Newmark
/// displacement θ⁺(h) = θ + h θ̇ + h² [(½ − β) θ̈ + β θ̈⁺(h)] differentiated in h with
/// dθ̈⁺/dh ≈ (θ̈⁺ − θ̈)/h, at the part's length τ h: h [θ̇ + τ h ((1 − 3β) θ̈ + 3β θ̈⁺)].
/// The slope of the first correction only: near a contact θ̈⁺ depends on τ through the
/// actuator force and the implicit step, so this (like θ̇⁺ h alone) misses the slope by a
/// few per cent, and corrections by it alone contract only linearly (by ~1/30 each on the
/// ATM spindle's limit cycle); [`locate`] continues with secants.
fn part_slope(start: Pitch, end: Pitch, part: f64, h: f64) -> f64 {
    let b = BETA_N;
    let length = part * h;
    h * (start.rate + length * ((1.0 - 3.0 * b) * start.acceleration + 3.0 * b * end.acceleration))
}

/// Secant iteration on the fraction τ of `h` at which the pitch `end(τ)` of a part from
/// `start` reaches `level` (e = θ − δ), safeguarded by bisection in (0, 1), until it lies
/// within `tolerance` of it or after [`CROSSING_ITERATIONS`] evaluations. The slope of the
/// first correction is `slope` if given (a secant of an earlier search) or [`part_slope`],
/// of the later ones the secant of the last two evaluations. Returns the τ of the last
/// evaluation of `end` and the last slope.
fn locate<E>(
    start: Pitch,
    (delta, level, tolerance): (f64, f64, f64),
    h: f64,
    (mut tau, mut slope): (f64, Option<f64>),
    mut end: impl FnMut(f64) -> Result<Pitch, E>,
) -> Result<(f64, Option<f64>), E> {
    let f0 = start.angle - delta - level;
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut previous: Option<(f64, f64)> = None;
    for it in 1..=CROSSING_ITERATIONS {
        let p = end(tau)?;
        let f = p.angle - delta - level;
        if f.abs() <= tolerance || it == CROSSING_ITERATIONS {
            break;
        }
        if (f > 0.0) == (f0 > 0.0) {
            lo = tau;
        } else {
            hi = tau;
        }
        let secant = match previous {
            Some((t, g)) if t != tau && g != f => (f - g) / (tau - t),
            _ => slope.unwrap_or_else(|| part_slope(start, p, tau, h)),
        };
        slope = Some(secant);
        previous = Some((tau, f));
        tau -= f / secant;
        if !(tau > lo && tau < hi) {
            tau = 0.5 * (lo + hi);
        }
    }
    Ok((tau, slope))
}

/// One step of `dt` by `stepper`, split where the pitch θ crosses a contact boundary
/// |θ − δ| = g of the dead zone `zone`, so that every part has one smooth force law, up to
/// [`MAX_SPLITS`] parts. For each part the stepper's linear predictor (no load evaluation)
/// tells first where the part ends: if in another contact state than it starts, the
/// crossing is located on the predictor ([`crossing_fraction`] on the cubic Hermite
/// interpolant of (θ, θ̇), then secants, [`locate`]) and the part is stepped to it;
/// otherwise the part is stepped whole, and if its end lies in another contact state after
/// all (or the stepper has no predictor) it is redone up to the crossing, located from the
/// step's end. Either way the part that ends on the boundary is corrected by secants on
/// its length (the first with the predictor's last secant) until its end lies on the
/// boundary to [`CONTACT_TOLERANCE`] × g: one or two parts where the predictor misses the
/// step's end by the nonlinear remainder (1e−9 … 1e−7 g on the ATM spindle). A start on a
/// boundary counts as the state it moves into. `saved` is scratch. On error `state` is
/// undefined (the caller's copy is unchanged:
/// [`crate::coupling::simulation::Simulation::advance`] is transactional).
fn step_with_contacts<S: SplitStep>(
    zone: DeadZone,
    delta: f64,
    dt: f64,
    state: &mut State,
    saved: &mut State,
    stepper: &mut S,
) -> Result<(usize, S::Loads), StepError> {
    let copy = |to: &mut State, from: &State| {
        to.u.copy_from_slice(&from.u);
        to.v.copy_from_slice(&from.v);
        to.a.copy_from_slice(&from.a);
        to.lag.copy_from_slice(&from.lag);
    };
    if saved.u.len() != state.u.len() || saved.lag.len() != state.lag.len() {
        *saved = state.clone();
    }
    let g = zone.freeplay;
    let tolerance = CONTACT_TOLERANCE * g;
    // the boundary between the contact states c0 and c1 that a part from c0 meets first
    let boundary = |c0: Contact, c1: Contact| match (c0, c1) {
        (Contact::Positive, _) => g,
        (Contact::Negative, _) => -g,
        (Contact::Gap, Contact::Positive) => g,
        (Contact::Gap, _) => -g,
    };
    let mut remaining = dt;
    let mut total = 0;
    for part in 0..MAX_SPLITS {
        copy(saved, state);
        let split = remaining != dt;
        let start = stepper.pitch(saved);
        // a start on a boundary is in the state it moves into
        let c0 = zone.contact(start.angle - delta + 2.0 * tolerance * start.rate.signum());
        let last = part + 1 == MAX_SPLITS;
        let ends_in = |p: Pitch| zone.contact(p.angle - delta);
        let hermite = |end: Pitch, level: f64| {
            crossing_fraction(
                (start.angle, start.rate),
                (end.angle, end.rate),
                remaining,
                delta,
                level,
            )
        };
        // where the predictor puts the crossing, if it sees one
        let predicted = match stepper.predict(saved, remaining, split) {
            Some(end) if !last && ends_in(end) != c0 => {
                let level = boundary(c0, ends_in(end));
                match hermite(end, level) {
                    Some(tau) => locate(
                        start,
                        (delta, level, tolerance),
                        remaining,
                        (tau, None),
                        |tau| stepper.predict(saved, tau * remaining, true).ok_or(()),
                    )
                    .ok()
                    .map(|crossing| (level, crossing)),
                    None => None,
                }
            }
            _ => None,
        };
        let (level, crossing) = match predicted {
            Some(crossing) => crossing,
            None => {
                let (it, r) = stepper.advance(state, remaining, split)?;
                total += it;
                let end = stepper.pitch(state);
                let c1 = ends_in(end);
                if c1 == c0 || last {
                    return Ok((total, r));
                }
                let level = boundary(c0, c1);
                let Some(tau) = hermite(end, level) else {
                    return Ok((total, r));
                };
                (level, (tau, None))
            }
        };
        let (tau, _) = locate(
            start,
            (delta, level, tolerance),
            remaining,
            crossing,
            |tau| {
                copy(state, saved);
                let (it, _) = stepper.advance(state, tau * remaining, true)?;
                total += it;
                Ok(stepper.pitch(state))
            },
        )?;
        remaining -= tau * remaining;
    }
    stepper
        .advance(state, remaining, true)
        .map(|(it, r)| (total + it, r))
}

/// The modal stepper at a flight condition, as [`step_with_contacts`] splits its steps.
struct ModalSplit<'a> {
    stepper: &'a mut ModalNewmark,
    model: &'a AeroelasticModel,
    fs: &'a FreeStream,
    /// (h, split) of the last prediction: [`step_with_contacts`] steps the state it
    /// predicted, by the same h, next, so that step starts from the prediction instead of
    /// forming it again.
    predicted: Option<(f64, bool)>,
}

impl SplitStep for ModalSplit<'_> {
    type Loads = Resultants<f64>;

    fn pitch(&self, s: &State) -> Pitch {
        Pitch {
            angle: self.model.pitch_of(&s.u),
            rate: self.model.pitch_of(&s.v),
            acceleration: self.model.pitch_of(&s.a),
        }
    }

    fn advance(
        &mut self,
        state: &mut State,
        h: f64,
        split: bool,
    ) -> Result<(usize, Resultants<f64>), StepError> {
        if self.predicted.take() == Some((h, split)) {
            self.stepper.iterate(self.model, self.fs, state, h, split)
        } else {
            self.stepper.advance(self.model, self.fs, state, h, split)
        }
    }

    fn predict(&mut self, state: &State, h: f64, split: bool) -> Option<Pitch> {
        self.predicted = None;
        self.stepper.predictor(state, h, split).ok()?;
        self.predicted = Some((h, split));
        let next = &mut self.stepper.next;
        for i in 0..state.u.len() {
            (next.u[i], next.v[i]) = kinematics(h, state.u[i], state.v[i], state.a[i], next.a[i]);
        }
        Some(self.pitch(&self.stepper.next))
    }
}

/// The full-order stepper at a flight condition, as [`step_with_contacts`] splits its
/// steps (no predictor: its fixed point starts from the loads).
struct FullSplit<'a> {
    stepper: &'a mut FullNewmark,
    model: &'a AeroelasticModel,
    fs: &'a FreeStream,
    pitch_dof: usize,
}

impl SplitStep for FullSplit<'_> {
    type Loads = Resultants<f64>;

    fn pitch(&self, s: &State) -> Pitch {
        let p = self.pitch_dof;
        Pitch {
            angle: s.u[p],
            rate: s.v[p],
            acceleration: s.a[p],
        }
    }

    fn advance(
        &mut self,
        state: &mut State,
        h: f64,
        split: bool,
    ) -> Result<(usize, Resultants<f64>), StepError> {
        self.stepper.advance(self.model, self.fs, state, h, split)
    }

    fn predict(&mut self, _: &State, _: f64, _: bool) -> Option<Pitch> {
        None
    }
}

/// Newmark kinematics of one coordinate: (u⁺, v⁺) from (u, v, a) and the new acceleration,
/// u⁺ = u + Δt v + (½ − β) Δt² a + β Δt² a⁺,  v⁺ = v + (1 − γ) Δt a + γ Δt a⁺.
#[inline]
fn kinematics(dt: f64, u: f64, v: f64, a: f64, a_new: f64) -> (f64, f64) {
    let (g, b) = (GAMMA_N, BETA_N);
    (
        u + dt * v + (0.5 - b) * dt * dt * a + b * dt * dt * a_new,
        v + (1.0 - g) * dt * a + g * dt * a_new,
    )
}

/// Full-order Newmark stepper (all free DOF, sparse).
#[derive(Clone, Debug)]
pub struct FullNewmark {
    pub params: NewmarkParams,
    /// The step matrices of Δt, and of the part of a step split at a free-play contact.
    factors: StepFactors,
    split: StepFactors,
    /// Stiffness (the in-gap K of a spindle: without the actuator spring).
    stiffness: SymmetricMatrix,
    mass: Vec<f64>,
    actuator: Option<FullActuator>,
    /// Actuator command δ \[rad\].
    delta: f64,
    loads: NodalLoads,
    next: State,
    saved: State,
    /// ũ, K ũ, the damping force C v⁺ and the nodal forces F [m, N, N, N] (free DOF).
    pred: Vec<f64>,
    k_pred: Vec<f64>,
    damping: Vec<f64>,
    forces: Vec<f64>,
    /// The lifting-surface correction, projected on the retained modes.
    correction: Option<ProjectedCorrection>,
}

/// The lifting-surface correction of the full-order model: applied on the retained modes
/// (the correction is known only there), F_c = M Φ ΔQ(p, ṗ, p̈, lags) with the modal
/// coordinates p = Φᵀ M u of the state; the lag states are driven by ṗ.
#[derive(Clone, Debug)]
struct ProjectedCorrection {
    ops: CorrectionOperators,
    /// Modal p, ṗ, p̈ of the iterate, ṗ at the step start.
    p: Vec<f64>,
    pv: Vec<f64>,
    pa: Vec<f64>,
    pv_start: Vec<f64>,
    lag_next: Vec<f64>,
    /// ΔQ (modes, F_z, M_y).
    force: Vec<f64>,
}

/// Modal coordinates φ_kᵀ M x of a free-DOF vector into `out`.
fn project(model: &AeroelasticModel, mass: &[f64], x: &[f64], out: &mut [f64]) {
    for (k, o) in out.iter_mut().enumerate() {
        *o = model
            .modes
            .shape(k)
            .iter()
            .zip(x)
            .zip(mass)
            .map(|((p, x), m)| p * x * m)
            .sum();
    }
}

impl ProjectedCorrection {
    fn new(ops: CorrectionOperators) -> Self {
        let n = ops.modes;
        Self {
            p: vec![0.0; n],
            pv: vec![0.0; n],
            pa: vec![0.0; n],
            pv_start: vec![0.0; n],
            lag_next: vec![0.0; ops.lag_state_len()],
            force: vec![0.0; n + RESULTANT_ROWS],
            ops,
        }
    }

    /// ΔQ at the full-order (u, v, a) with the lag states after a step of `dt` from
    /// `lag` (dt = 0: `lag` itself); adds M Φ ΔQ to `out`.
    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        model: &AeroelasticModel,
        mass: &[f64],
        (u, v, a): (&[f64], &[f64], &[f64]),
        lag: &[f64],
        dt: f64,
        out: &mut [f64],
    ) {
        project(model, mass, u, &mut self.p);
        project(model, mass, v, &mut self.pv);
        project(model, mass, a, &mut self.pa);
        if dt > 0.0 {
            self.ops
                .advance_lags(dt, lag, &self.pv_start, &self.pv, &mut self.lag_next);
        } else {
            self.lag_next.copy_from_slice(lag);
        }
        self.ops
            .force(&self.p, &self.pv, &self.pa, &self.lag_next, &mut self.force);
        for (k, f) in self.force.iter().take(self.ops.modes).enumerate() {
            out.iter_mut()
                .zip(model.modes.shape(k))
                .zip(mass)
                .for_each(|((o, p), m)| *o += f * m * p);
        }
    }

    fn correct(&self, model: &AeroelasticModel, mut r: Resultants<f64>) -> Resultants<f64> {
        self.ops
            .correct_resultants(&self.force, model.aero.hinge_x, &mut r);
        r
    }
}

/// The aerodynamic forces on the DOF of the full-order model.
#[derive(Clone, Debug)]
struct NodalLoads {
    ws: AeroWorkspace<f64>,
    /// Nodal w \[m\] and ẇ [m/s] of every node (0 on the clamp; the spindle's root follows
    /// its pitch).
    w: Vec<f64>,
    wdot: Vec<f64>,
}

impl NodalLoads {
    /// Nodal forces F(u, v) into `out` (on the w DOF; the spindle's root share on the pitch
    /// DOF, [`StructuralModel::node_dof`]) and the resultants.
    fn evaluate(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        u: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<Resultants<f64>, OutOfEnvelope> {
        let s = &model.structure;
        let mesh = &s.mesh;
        for (node, (w, wdot)) in self.w.iter_mut().zip(&mut self.wdot).enumerate() {
            *w = s.node_w(node, u);
            *wdot = s.node_w(node, v);
        }
        let res = model.aero.evaluate(fs, &self.w, &self.wdot, &mut self.ws)?;
        out.iter_mut().for_each(|f| *f = 0.0);
        let nc1 = mesh.n_c + 1;
        for (i, f) in self.ws.forces.iter().enumerate() {
            if let Some(r) = mesh.free_dof(i + nc1, 0) {
                out[r] = *f;
            }
        }
        if s.pitch_dof.is_some() {
            for (i, f) in self.ws.root_forces.iter().enumerate() {
                if let Some((r, c)) = s.node_dof(i, 0) {
                    out[r] += c * f;
                }
            }
        }
        Ok(res)
    }
}

/// The spindle's pitch DOF and hinge damping c_θ \[N·m·s/rad\], if any.
fn hinge_damping(model: &AeroelasticModel) -> Option<(usize, f64)> {
    match (model.structure.pitch_dof, model.structure.spindle) {
        (Some(p), Some(s)) if s.hinge_damping > 0.0 => Some((p, s.hinge_damping)),
        _ => None,
    }
}

/// Structural damping force C v \[N\] into `out` (overwritten): the modal damping
/// M Φ diag(2ζω) Φᵀ M v, and the hinge damping c_θ θ̇ of a spindle on its pitch DOF.
fn damping_force(model: &AeroelasticModel, zeta: f64, mass: &[f64], v: &[f64], out: &mut [f64]) {
    out.iter_mut().for_each(|o| *o = 0.0);
    if let (Some(p), Some(s)) = (model.structure.pitch_dof, model.structure.spindle) {
        out[p] = s.hinge_damping * v[p];
    }
    if zeta == 0.0 {
        return;
    }
    for (k, w) in model.omega().iter().enumerate() {
        let phi = model.modes.shape(k);
        let p: f64 = phi
            .iter()
            .zip(v)
            .zip(mass)
            .map(|((p, v), m)| p * v * m)
            .sum();
        let c = 2.0 * zeta * w * p;
        out.iter_mut()
            .zip(phi)
            .zip(mass)
            .for_each(|((o, p), m)| *o += c * m * p);
    }
}

/// The spindle's actuator on the full-order pitch DOF.
#[derive(Clone, Copy, Debug, PartialEq)]
struct FullActuator {
    pitch_dof: usize,
    dead_zone: DeadZone,
}

/// The step matrices M + γΔt c_θ e_θ e_θᵀ + βΔt² K of one step length, factorised: with the
/// actuator spring (contact; the clamped fin's only one) and without it (in the gap of a
/// free-play spindle). The hinge damping c_θ is implicit: the pitch DOF's own mass (the root
/// line's and I_s) is small, and γΔt c_θ can exceed it by orders of magnitude, where an
/// explicit damping force would make the fixed point diverge.
#[derive(Clone, Debug)]
struct StepFactors {
    dt: f64,
    contact: SpdFactor,
    gap: Option<SpdFactor>,
}

impl StepFactors {
    fn new(model: &AeroelasticModel, dt: f64, freeplay: bool) -> Result<Self, StepError> {
        let s = &model.structure;
        let b = BETA_N * dt * dt;
        let mut diagonal = s.mass.clone();
        if let Some((p, c)) = hinge_damping(model) {
            diagonal[p] += GAMMA_N * dt * c;
        }
        let factor = |k: &SymmetricMatrix| {
            SpdFactor::new(&SymmetricMatrix::combine(b, k, 0.0, k).plus_diagonal(&diagonal))
                .map_err(|_| StepError::NonFinite)
        };
        Ok(Self {
            dt,
            contact: factor(&s.contact_stiffness())?,
            gap: if freeplay {
                Some(factor(&s.stiffness)?)
            } else {
                None
            },
        })
    }
}

impl FullNewmark {
    pub fn new(model: &AeroelasticModel, params: NewmarkParams) -> Result<Self, StepError> {
        let s = &model.structure;
        let actuator = match (s.pitch_dof, s.spindle) {
            (Some(pitch_dof), Some(sp)) => Some(FullActuator {
                pitch_dof,
                dead_zone: DeadZone {
                    stiffness: sp.hinge_stiffness,
                    freeplay: sp.freeplay,
                },
            }),
            _ => None,
        };
        let freeplay = actuator.is_some_and(|a| a.dead_zone.has_freeplay());
        let factors = StepFactors::new(model, params.dt, freeplay)?;
        let n = s.dof_count();
        let nodes = s.mesh.node_count();
        Ok(Self {
            params,
            split: factors.clone(),
            factors,
            stiffness: s.stiffness.clone(),
            mass: s.mass.clone(),
            actuator,
            delta: 0.0,
            loads: NodalLoads {
                ws: model.aero.workspace(),
                w: vec![0.0; nodes],
                wdot: vec![0.0; nodes],
            },
            next: State::zeros(n),
            saved: State::zeros(n),
            pred: vec![0.0; n],
            k_pred: vec![0.0; n],
            damping: vec![0.0; n],
            forces: vec![0.0; n],
            correction: None,
        })
    }

    /// The stepper with the lifting-surface correction projected on the retained modes
    /// (None: strip theory alone).
    pub fn with_correction(mut self, correction: Option<CorrectionOperators>) -> Self {
        self.set_correction(correction);
        self
    }

    /// Replaces the correction operators (a new flight condition).
    pub fn set_correction(&mut self, correction: Option<CorrectionOperators>) {
        let lags = correction.as_ref().map_or(0, |c| c.lag_state_len());
        self.next.lag = vec![0.0; lags];
        self.saved.lag = vec![0.0; lags];
        self.correction = correction.map(ProjectedCorrection::new);
    }

    /// Sets the actuator command δ \[rad\] (a spindle mount; ignored when clamped).
    pub fn set_delta(&mut self, delta: f64) {
        self.delta = delta;
    }

    /// Changes the time step (refactorises the step matrices).
    pub fn set_dt(&mut self, model: &AeroelasticModel, dt: f64) -> Result<(), StepError> {
        self.factors = StepFactors::new(model, dt, self.factors.gap.is_some())?;
        self.params.dt = dt;
        Ok(())
    }

    /// The actuator force −k_θ D(θ − δ) on the pitch DOF, added into `out` (nothing for the
    /// clamped fin).
    fn add_actuator(&self, u: &[f64], out: &mut [f64]) {
        if let Some(a) = &self.actuator {
            out[a.pitch_dof] -=
                a.dead_zone.stiffness * a.dead_zone.deflection(u[a.pitch_dof] - self.delta);
        }
    }

    /// Consistent initial acceleration M a = F + M Φ ΔQ − C v − K u − k_θ D(θ − δ) e_θ; the
    /// correction's apparent mass acts on the modal part p̈ = Φᵀ M a, solved exactly:
    /// a = a₀ + Φ (p̈ − Φᵀ M a₀), (I − M_c) p̈ = Φᵀ M a₀, a₀ from ΔQ at p̈ = 0.
    pub fn initial_acceleration(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        state: &mut State,
    ) -> Result<Resultants<f64>, OutOfEnvelope> {
        let r = self
            .loads
            .evaluate(model, fs, &state.u, &state.v, &mut self.forces)?;
        self.stiffness.mul_vec(&state.u, &mut self.k_pred);
        let zeta = self.params.structural_damping;
        damping_force(model, zeta, &self.mass, &state.v, &mut self.damping);
        let zero = vec![0.0; state.a.len()];
        if let Some(c) = &mut self.correction {
            c.add(
                model,
                &self.mass,
                (&state.u, &state.v, &zero),
                &state.lag,
                0.0,
                &mut self.forces,
            );
        }
        let mut forces = std::mem::take(&mut self.forces);
        self.add_actuator(&state.u, &mut forces);
        self.forces = forces;
        for (i, a) in state.a.iter_mut().enumerate() {
            *a = (self.forces[i] - self.k_pred[i] - self.damping[i]) / self.mass[i];
        }
        if let Some(c) = &mut self.correction {
            let n = c.ops.modes;
            let mut p0 = vec![0.0; n];
            project(model, &self.mass, &state.a, &mut p0);
            let m = DMatrix::from_fn(n, n, |r, col| {
                f64::from(u8::from(r == col)) - c.ops.mass[r * n + col]
            });
            if let Some(pa) = m.lu().solve(&nalgebra::DVector::from_column_slice(&p0)) {
                for k in 0..n {
                    let d = pa[k] - p0[k];
                    state
                        .a
                        .iter_mut()
                        .zip(model.modes.shape(k))
                        .for_each(|(a, p)| *a += d * p);
                }
            }
            c.add(
                model,
                &self.mass,
                (&state.u, &state.v, &state.a),
                &state.lag,
                0.0,
                &mut vec![0.0; zero.len()],
            );
            return Ok(c.correct(model, r));
        }
        Ok(r)
    }

    /// Advances `state` by one step; on error `state` is unchanged. A step whose pitch
    /// crosses a free-play contact boundary is split at the crossing, as in
    /// [`ModalNewmark::step`]. Allocation-free (but for the step matrices of a split part).
    pub fn step(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        state: &mut State,
    ) -> Result<(usize, Resultants<f64>), StepError> {
        let dt = self.params.dt;
        let Some(act) = self.actuator.filter(|a| a.dead_zone.has_freeplay()) else {
            return self.advance(model, fs, state, dt, false);
        };
        let delta = self.delta;
        let mut saved = std::mem::take(&mut self.saved);
        let r = step_with_contacts(
            act.dead_zone,
            delta,
            dt,
            state,
            &mut saved,
            &mut FullSplit {
                stepper: self,
                model,
                fs,
                pitch_dof: act.pitch_dof,
            },
        );
        self.saved = saved;
        r
    }

    /// One step of `dt` (the stepper's Δt, or a part of it with `split`).
    fn advance(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        state: &mut State,
        dt: f64,
        split: bool,
    ) -> Result<(usize, Resultants<f64>), StepError> {
        if split && self.split.dt != dt {
            let freeplay = self.factors.gap.is_some();
            self.split = StepFactors::new(model, dt, freeplay)?;
        }
        let (g, b) = (GAMMA_N, BETA_N);
        let zeta = self.params.structural_damping;
        for (i, p) in self.pred.iter_mut().enumerate() {
            *p = state.u[i] + dt * state.v[i] + (0.5 - b) * dt * dt * state.a[i];
        }
        // K ũ with the in-gap K; the actuator spring is added per iterate by its state
        self.stiffness.mul_vec(&self.pred, &mut self.k_pred);
        let next = &mut self.next;
        next.a.copy_from_slice(&state.a);
        if let Some(c) = &mut self.correction {
            project(model, &self.mass, &state.v, &mut c.pv_start);
        }
        for it in 1..=self.params.max_iterations {
            for (i, a) in next.a.iter().enumerate() {
                next.u[i] = self.pred[i] + b * dt * dt * a;
                next.v[i] = state.v[i] + (1.0 - g) * dt * state.a[i] + g * dt * a;
            }
            let r = self
                .loads
                .evaluate(model, fs, &next.u, &next.v, &mut self.forces)
                .map_err(StepError::Aerodynamics)?;
            if let Some(c) = &mut self.correction {
                c.add(
                    model,
                    &self.mass,
                    (&next.u, &next.v, &next.a),
                    &state.lag,
                    dt,
                    &mut self.forces,
                );
            }
            // the accelerations the loads alone would give, ‖M⁻¹ F‖_M: the scale of the
            // update where the fin is near rest (at an equilibrium a ≈ 0, and an update
            // relative to a alone would measure rounding against rounding)
            let load_scale: f64 = self
                .forces
                .iter()
                .zip(&self.mass)
                .filter(|(_, &m)| m > 0.0)
                .map(|(f, m)| f * f / m)
                .sum();
            damping_force(model, zeta, &self.mass, &next.v, &mut self.damping);
            if let Some((p, c)) = hinge_damping(model) {
                // c_θ θ̇⁺ = c_θ (θ̇̃ + γΔt θ̈⁺): the second part is in the step matrix
                self.damping[p] -= c * g * dt * next.a[p];
            }
            // The fixed point (M + γΔt C_θ + βΔt²K_s) a⁺ = F − C v⁺ + γΔt C_θ a⁺ − K_s ũ + f_s,
            // solved in place in `forces`: C_θ = c_θ e_θ e_θᵀ (the hinge damping, implicit),
            // K_s with the actuator spring in contact and its constant part
            // f_s = k_θ (δ ± g) e_θ, K_s = K in the gap (exact for the dead zone).
            for (i, f) in self.forces.iter_mut().enumerate() {
                *f -= self.damping[i] + self.k_pred[i];
            }
            let mut in_gap = false;
            if let Some(a) = self.actuator {
                let p = a.pitch_dof;
                let zone = a.dead_zone;
                let contact = zone.contact(next.u[p] - self.delta);
                in_gap = contact == Contact::Gap && self.factors.gap.is_some();
                if !in_gap {
                    let shift = match contact {
                        Contact::Positive => zone.freeplay,
                        Contact::Negative => -zone.freeplay,
                        Contact::Gap => 0.0,
                    };
                    self.forces[p] += zone.stiffness * (self.delta + shift - self.pred[p]);
                }
            }
            let factors = if split {
                &mut self.split
            } else {
                &mut self.factors
            };
            let factor = match (&mut factors.gap, in_gap) {
                (Some(gap), true) => gap,
                _ => &mut factors.contact,
            };
            factor.solve_in_place(&mut self.forces);
            let (mut update, mut scale) = (0.0, load_scale);
            for ((a_new, a), m) in self.forces.iter().zip(&mut next.a).zip(&self.mass) {
                update += (a_new - *a).powi(2) * m;
                scale += a_new * a_new * m;
                *a = *a_new;
            }
            let rel = (update / scale.max(f64::MIN_POSITIVE)).sqrt();
            if !rel.is_finite() {
                return Err(StepError::NonFinite);
            }
            if rel <= self.params.tolerance || update == 0.0 {
                for (i, a) in next.a.iter().enumerate() {
                    state.u[i] = self.pred[i] + b * dt * dt * a;
                    state.v[i] += (1.0 - g) * dt * state.a[i] + g * dt * a;
                }
                state.a.copy_from_slice(&next.a);
                if let Some(c) = &mut self.correction {
                    // the lag states and ΔQ of the committed state
                    c.add(
                        model,
                        &self.mass,
                        (&state.u, &state.v, &state.a),
                        &state.lag,
                        dt,
                        &mut self.damping,
                    );
                    state.lag.copy_from_slice(&c.lag_next);
                    return Ok((it, c.correct(model, r)));
                }
                return Ok((it, r));
            }
            if it == self.params.max_iterations {
                return Err(StepError::NotConverged {
                    iterations: it,
                    relative_update: rel,
                });
            }
        }
        Err(StepError::NotConverged {
            iterations: 0,
            relative_update: f64::NAN,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stiffness k₀ of the spring that acts in the gap too \[1/s²\].
    const SPRING: f64 = 100.0;

    /// A unit-inertia oscillator on a spring and a dead-zone spring, θ̈ + k₀ θ + k D(θ) = 0
    /// (the aerodynamic stiffness and the actuator of a fin), stepped exactly
    /// by average-acceleration Newmark (the implicit equation is piecewise linear: the
    /// contact state of the end point is the one consistent with its own force law).
    /// The predictor is the step with its end displaced by `predictor_error` × h² (as the
    /// modal stepper's linear predictor misses the converged step by the nonlinear
    /// remainder); `None`: a stepper without a predictor.
    struct DeadZoneOscillator {
        zone: DeadZone,
        predictor_error: Option<f64>,
        advances: usize,
    }

    impl DeadZoneOscillator {
        fn end(&self, s: &State, h: f64) -> (f64, f64, f64) {
            let (u, v, a) = (s.u[0], s.v[0], s.a[0]);
            let tilde = u + h * v + (0.5 - BETA_N) * h * h * a;
            let b = BETA_N * h * h;
            let (k0, k, g) = (SPRING, self.zone.stiffness, self.zone.freeplay);
            let contact = |shift: f64| -(k0 * tilde + k * (tilde - shift)) / (1.0 + (k0 + k) * b);
            let a_new = [-k0 * tilde / (1.0 + k0 * b), contact(g), contact(-g)]
                .into_iter()
                .find(|&a_new| {
                    let e = tilde + b * a_new;
                    let force = k0 * e + k * self.zone.deflection(e);
                    (a_new + force).abs() <= 1e-12 * (1.0 + a_new.abs())
                })
                .expect("a consistent contact state");
            let (u_new, v_new) = kinematics(h, u, v, a, a_new);
            (u_new, v_new, a_new)
        }
    }

    impl SplitStep for DeadZoneOscillator {
        type Loads = ();

        fn pitch(&self, s: &State) -> Pitch {
            Pitch {
                angle: s.u[0],
                rate: s.v[0],
                acceleration: s.a[0],
            }
        }

        fn advance(&mut self, s: &mut State, h: f64, _: bool) -> Result<(usize, ()), StepError> {
            self.advances += 1;
            (s.u[0], s.v[0], s.a[0]) = self.end(s, h);
            Ok((1, ()))
        }

        fn predict(&mut self, s: &State, h: f64, _: bool) -> Option<Pitch> {
            let error = self.predictor_error?;
            let (angle, rate, acceleration) = self.end(s, h);
            Some(Pitch {
                angle: angle + error * h * h,
                rate,
                acceleration,
            })
        }
    }

    /// Marches the oscillator from θ = 0, θ̇ = 1 through `steps` steps of `dt`; the
    /// final (θ, θ̇) and the step count.
    fn march(predictor_error: Option<f64>, dt: f64, steps: usize) -> ((f64, f64), usize) {
        let zone = DeadZone {
            stiffness: 400.0,
            freeplay: 0.01,
        };
        let mut osc = DeadZoneOscillator {
            zone,
            predictor_error,
            advances: 0,
        };
        let mut state = State::zeros(1);
        state.v[0] = 1.0;
        let mut saved = State::zeros(1);
        for _ in 0..steps {
            step_with_contacts(zone, 0.0, dt, &mut state, &mut saved, &mut osc).expect("step");
        }
        ((state.u[0], state.v[0]), osc.advances)
    }

    #[test]
    fn part_slope_is_exact_for_constant_acceleration() {
        // θ(t) = θ0 + θ̇ t + a t²/2: dθ/dτ at t = τ h is h (θ̇ + a τ h)
        let p = Pitch {
            angle: 0.3,
            rate: -2.0,
            acceleration: 7.0,
        };
        let (tau, h) = (0.4, 1e-3);
        let expected = h * (p.rate + p.acceleration * tau * h);
        assert!((part_slope(p, p, tau, h) - expected).abs() <= 1e-15 * expected.abs());
    }

    #[test]
    fn locate_reaches_the_level_superlinearly() {
        // a cubic end point: the first correction by the analytic slope, the rest secants
        let start = Pitch {
            angle: 0.0,
            rate: 1.0,
            acceleration: 0.0,
        };
        let h = 1.0;
        let mut evaluations = 0;
        let tau = locate(start, (0.0, 0.3, 1e-12), h, (0.35, None), |tau: f64| {
            evaluations += 1;
            Ok::<_, ()>(Pitch {
                angle: tau + 0.2 * tau.powi(3),
                rate: 1.0 + 0.6 * tau * tau,
                acceleration: 1.2 * tau,
            })
        })
        .expect("located")
        .0;
        let f = tau + 0.2 * tau.powi(3) - 0.3;
        // from 0.055 off: secant errors 2.5e−3, 4.5e−5, 3.7e−8, 5e−13 (a fixed slope as
        // far off as the first would contract by ~0.03 per step and need 8)
        assert!(f.abs() <= 1e-12, "f = {f:e}");
        assert!(evaluations <= 5, "{evaluations} evaluations");
    }

    #[test]
    fn the_predictor_saves_steps_and_keeps_the_answer() {
        // 0.5 s of an oscillation through the gap and into both contacts (k₀ = 100,
        // k = 400, g = 0.01, θ̇(0) = 1: amplitude 0.053 rad): with an exact predictor, with one that misses by
        // 1e−3 h² rad (5e−5 of the contact accelerations; the step corrects it) and
        // without one, the same end state to the contact tolerance, and fewer steps with
        // a predictor
        let (dt, steps) = (2e-3, 250);
        let (without, n_without) = march(None, dt, steps);
        let mut counts = Vec::new();
        for error in [0.0, 1e-3] {
            let (with, n_with) = march(Some(error), dt, steps);
            assert!(
                (with.0 - without.0).abs() <= 1e-11 && (with.1 - without.1).abs() <= 1e-9,
                "{with:?} vs {without:?}"
            );
            assert!(n_with < n_without, "{n_with} vs {n_without} steps");
            counts.push(n_with);
        }
        // the contacts were met, and the inexact predictor cost steps
        assert!(n_without > steps + 5, "{n_without}");
        assert!(counts[1] > counts[0], "{counts:?}");
    }
}
