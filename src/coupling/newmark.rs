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
//! A step whose iteration does not converge within the cap is an error and the state is
//! left as it was.

use super::aeroelastic::{AeroelasticModel, ModalWorkspace};
use super::correction::{CorrectionOperators, RESULTANT_ROWS};
use crate::aerodynamics::gas::free_stream::FreeStream;
use crate::aerodynamics::loads::{AeroWorkspace, Resultants};
use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use crate::structure::sparse::{SpdFactor, SymmetricMatrix};
use nalgebra::{DMatrix, LU};
use std::fmt;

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
#[derive(Clone, Debug, PartialEq)]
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

/// Modal Newmark stepper with its per-instance caches.
#[derive(Clone, Debug)]
pub struct ModalNewmark {
    pub params: NewmarkParams,
    c: Vec<f64>,
    k: Vec<f64>,
    /// Aerodynamic Jacobians (K_a, C_a) of the Newton matrix, if any.
    jacobians: Option<(Vec<f64>, Vec<f64>)>,
    /// The lifting-surface correction at the current flight condition, if any.
    correction: Option<CorrectionOperators>,
    newton: LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    ws: ModalWorkspace<f64>,
    next: State,
    residual: nalgebra::DVector<f64>,
    /// Correction forces (modes, F_z, M_y) at the step start and at the iterate.
    start_force: Vec<f64>,
    force: Vec<f64>,
    /// η = θ/(1 − θ) of the last step that measured the contraction θ of the iteration
    /// (1 before any; module docs).
    rate: f64,
}

impl ModalNewmark {
    /// A stepper; `jacobians` = (K_a, C_a) row-major n × n for the quasi-Newton matrix,
    /// `None` for the structural fixed point.
    pub fn new(
        model: &AeroelasticModel,
        params: NewmarkParams,
        jacobians: Option<(&[f64], &[f64])>,
    ) -> Self {
        let n = model.mode_count();
        let w = model.omega();
        let c: Vec<f64> = w
            .iter()
            .map(|w| 2.0 * params.structural_damping * w)
            .collect();
        let k: Vec<f64> = w.iter().map(|w| w * w).collect();
        let jacobians = jacobians.map(|(a, b)| (a.to_vec(), b.to_vec()));
        let newton = newton_matrix(params.dt, &c, &k, jacobians.as_ref(), None).lu();
        Self {
            params,
            c,
            k,
            jacobians,
            correction: None,
            newton,
            ws: model.workspace(),
            next: State::zeros(n),
            residual: nalgebra::DVector::zeros(n),
            start_force: Vec::new(),
            force: Vec::new(),
            rate: 1.0,
        }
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
        self.start_force = vec![0.0; rows];
        self.force = vec![0.0; rows];
        self.correction = correction;
        self.reform();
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
        let d = self
            .correction
            .as_ref()
            .map(|c| c.step_derivative(self.params.dt, BETA_N, GAMMA_N));
        self.newton = newton_matrix(
            self.params.dt,
            &self.c,
            &self.k,
            self.jacobians.as_ref(),
            d.as_deref(),
        )
        .lu();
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

    /// Consistent acceleration of a state, (I − M_c) a = Q + ΔQ(a = 0) − C v − K x (modal
    /// mass is the identity; M_c the correction's apparent mass).
    pub fn initial_acceleration(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        state: &mut State,
    ) -> Result<Resultants<f64>, OutOfEnvelope> {
        let r = model.modal_loads(fs, &state.u, &state.v, &mut self.ws)?;
        let n = state.a.len();
        for i in 0..n {
            state.a[i] = self.ws.q[i] - self.c[i] * state.v[i] - self.k[i] * state.u[i];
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
    /// Allocation-free.
    pub fn step(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        state: &mut State,
    ) -> Result<(usize, Resultants<f64>), StepError> {
        let n = state.u.len();
        let dt = self.params.dt;
        let next = &mut self.next;
        // Linear predictor: one Newton step on the loads linearised about the current state,
        // Q ≈ Q_n + K_a Δx + C_a Δv with Q_n = a_n + C v_n + K x_n − ΔQ_n (the converged
        // equation of motion), from a⁺ = a_n; the correction ΔQ is linear and taken
        // exactly. Exact for the LTI part, so the sub-iteration only has to remove the
        // nonlinear remainder. Uses nothing but the state: a restored state continues
        // bitwise.
        for i in 0..n {
            let x = state.u[i] + dt * state.v[i] + 0.5 * dt * dt * state.a[i];
            let v = state.v[i] + dt * state.a[i];
            next.u[i] = x - state.u[i];
            next.v[i] = v - state.v[i];
        }
        for i in 0..n {
            let mut r = self.c[i] * next.v[i] + self.k[i] * next.u[i];
            if let Some((ka, ca)) = &self.jacobians {
                for j in 0..n {
                    r -= ka[i * n + j] * next.u[j] + ca[i * n + j] * next.v[j];
                }
            }
            self.residual[i] = r;
        }
        if let Some(c) = &self.correction {
            // ΔQ(predictor) − ΔQ_n
            c.force(
                &state.u,
                &state.v,
                &state.a,
                &state.lag,
                &mut self.start_force,
            );
            for i in 0..n {
                next.u[i] += state.u[i];
                next.v[i] += state.v[i];
            }
            c.advance_lags(dt, &state.lag, &state.v, &next.v, &mut next.lag);
            c.force(&next.u, &next.v, &state.a, &next.lag, &mut self.force);
            for i in 0..n {
                self.residual[i] -= self.force[i] - self.start_force[i];
            }
        }
        if !self.newton.solve_mut(&mut self.residual) {
            return Err(StepError::NonFinite);
        }
        for i in 0..n {
            next.a[i] = state.a[i] - self.residual[i];
        }
        let mut previous_rel = f64::NAN;
        for it in 1..=self.params.max_iterations {
            for i in 0..n {
                (next.u[i], next.v[i]) =
                    kinematics(dt, state.u[i], state.v[i], state.a[i], next.a[i]);
            }
            let r = model
                .modal_loads(fs, &next.u, &next.v, &mut self.ws)
                .map_err(StepError::Aerodynamics)?;
            if let Some(c) = &self.correction {
                c.advance_lags(dt, &state.lag, &state.v, &next.v, &mut next.lag);
                c.force(&next.u, &next.v, &next.a, &next.lag, &mut self.force);
            }
            let correction = self.correction.is_some();
            let mut scale = 0.0;
            for i in 0..n {
                let q = if correction {
                    self.ws.q[i] + self.force[i]
                } else {
                    self.ws.q[i]
                };
                self.residual[i] = next.a[i] + self.c[i] * next.v[i] + self.k[i] * next.u[i] - q;
                scale += next.a[i] * next.a[i] + (self.k[i] * next.u[i]).powi(2) + q * q;
            }
            if !self.newton.solve_mut(&mut self.residual) {
                return Err(StepError::NonFinite);
            }
            let mut update = 0.0;
            for i in 0..n {
                next.a[i] -= self.residual[i];
                update += self.residual[i] * self.residual[i];
            }
            let rel = (update / scale.max(f64::MIN_POSITIVE)).sqrt();
            if !rel.is_finite() || !next.a.iter().all(|a| a.is_finite()) {
                return Err(StepError::NonFinite);
            }
            // Error estimate of the updated iterate, η‖δ_k‖ (module docs).
            let eta = if it == 1 {
                self.rate.max(f64::EPSILON).powf(0.8)
            } else {
                let theta = rel / previous_rel;
                if theta < 1.0 {
                    theta / (1.0 - theta)
                } else {
                    f64::INFINITY
                }
            };
            let tol = self.params.tolerance;
            if eta * rel <= tol || (it > 1 && rel <= tol) || update == 0.0 {
                if it > 1 && eta.is_finite() {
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
        }
        Err(StepError::NotConverged {
            iterations: 0,
            relative_update: f64::NAN,
        })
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

/// J = I + γΔt (C − C_a) + βΔt² (Ω² − K_a) − D, D = ∂ΔQ/∂a⁺ of the correction
/// ([`CorrectionOperators::step_derivative`]).
fn newton_matrix(
    dt: f64,
    c: &[f64],
    k: &[f64],
    jacobians: Option<&(Vec<f64>, Vec<f64>)>,
    correction: Option<&[f64]>,
) -> DMatrix<f64> {
    let n = c.len();
    let (g, b) = (GAMMA_N, BETA_N);
    DMatrix::from_fn(n, n, |r, col| {
        let diag = if r == col {
            1.0 + g * dt * c[r] + b * dt * dt * k[r]
        } else {
            0.0
        };
        let structural = match jacobians {
            Some((ka, ca)) => diag - g * dt * ca[r * n + col] - b * dt * dt * ka[r * n + col],
            None => diag,
        };
        match correction {
            Some(d) => structural - d[r * n + col],
            None => structural,
        }
    })
}

/// Full-order Newmark stepper (all free DOF, sparse).
#[derive(Clone, Debug)]
pub struct FullNewmark {
    pub params: NewmarkParams,
    factor: SpdFactor,
    stiffness: SymmetricMatrix,
    mass: Vec<f64>,
    loads: NodalLoads,
    next: State,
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

/// The aerodynamic forces on the free DOF of the full-order model.
#[derive(Clone, Debug)]
struct NodalLoads {
    ws: AeroWorkspace<f64>,
    /// Nodal w \[m\] and ẇ [m/s] of every node (0 on the clamp).
    w: Vec<f64>,
    wdot: Vec<f64>,
}

impl NodalLoads {
    /// Nodal forces F(u, v) on the w DOF into `out` (0 elsewhere) and the resultants.
    fn evaluate(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        u: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<Resultants<f64>, OutOfEnvelope> {
        let mesh = &model.structure.mesh;
        for (node, (w, wdot)) in self.w.iter_mut().zip(&mut self.wdot).enumerate() {
            let r = mesh.free_dof(node, 0);
            *w = r.map_or(0.0, |r| u[r]);
            *wdot = r.map_or(0.0, |r| v[r]);
        }
        let res = model.aero.evaluate(fs, &self.w, &self.wdot, &mut self.ws)?;
        out.iter_mut().for_each(|f| *f = 0.0);
        let nc1 = mesh.n_c + 1;
        for (i, f) in self.ws.forces.iter().enumerate() {
            if let Some(r) = mesh.free_dof(i + nc1, 0) {
                out[r] = *f;
            }
        }
        Ok(res)
    }
}

/// Modal structural damping force C v = M Φ diag(2ζω) Φᵀ M v \[N\] into `out` (overwritten).
fn damping_force(model: &AeroelasticModel, zeta: f64, mass: &[f64], v: &[f64], out: &mut [f64]) {
    out.iter_mut().for_each(|o| *o = 0.0);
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

impl FullNewmark {
    pub fn new(model: &AeroelasticModel, params: NewmarkParams) -> Result<Self, StepError> {
        let s = &model.structure;
        let b = BETA_N * params.dt * params.dt;
        let scaled =
            SymmetricMatrix::combine(b, &s.stiffness, 0.0, &s.stiffness).plus_diagonal(&s.mass);
        let factor = SpdFactor::new(&scaled).map_err(|_| StepError::NonFinite)?;
        let n = s.dof_count();
        let nodes = s.mesh.node_count();
        Ok(Self {
            params,
            factor,
            stiffness: s.stiffness.clone(),
            mass: s.mass.clone(),
            loads: NodalLoads {
                ws: model.aero.workspace(),
                w: vec![0.0; nodes],
                wdot: vec![0.0; nodes],
            },
            next: State::zeros(n),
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
        self.next.lag = vec![0.0; correction.as_ref().map_or(0, |c| c.lag_state_len())];
        self.correction = correction.map(ProjectedCorrection::new);
    }

    /// Consistent initial acceleration M a = F + M Φ ΔQ − C v − K u; the correction's
    /// apparent mass acts on the modal part p̈ = Φᵀ M a, solved exactly:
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

    /// Advances `state` by one step; on error `state` is unchanged. Allocation-free.
    pub fn step(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        state: &mut State,
    ) -> Result<(usize, Resultants<f64>), StepError> {
        let (dt, g, b) = (self.params.dt, GAMMA_N, BETA_N);
        let zeta = self.params.structural_damping;
        for (i, p) in self.pred.iter_mut().enumerate() {
            *p = state.u[i] + dt * state.v[i] + (0.5 - b) * dt * dt * state.a[i];
        }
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
            damping_force(model, zeta, &self.mass, &next.v, &mut self.damping);
            // The fixed point (M + βΔt²K) a⁺ = F − C v⁺ − K ũ, solved in place in `forces`.
            for (i, f) in self.forces.iter_mut().enumerate() {
                *f -= self.damping[i] + self.k_pred[i];
            }
            self.factor.solve_in_place(&mut self.forces);
            let (mut update, mut scale) = (0.0, 0.0);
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
