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

use super::aeroelastic::{AeroelasticModel, ModalWorkspace, D8};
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

/// Displacement, velocity, acceleration (modal coordinates or free DOF).
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
}

impl State {
    pub fn zeros(n: usize) -> Self {
        Self {
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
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
    newton: LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    ws: ModalWorkspace<f64>,
    /// Dual-number workspace of a Jacobian refresh (allocated at the first one).
    dual_ws: Option<Box<ModalWorkspace<D8>>>,
    next: State,
    residual: nalgebra::DVector<f64>,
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
        let newton = newton_matrix(params.dt, &c, &k, jacobians.as_ref()).lu();
        Self {
            params,
            c,
            k,
            jacobians,
            newton,
            ws: model.workspace(),
            dual_ws: None,
            next: State::zeros(n),
            residual: nalgebra::DVector::zeros(n),
            rate: 1.0,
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

    /// Changes the time step (re-forms the Newton matrix only).
    pub fn set_dt(&mut self, dt: f64) {
        self.params.dt = dt;
        self.newton = newton_matrix(dt, &self.c, &self.k, self.jacobians.as_ref()).lu();
        self.rate = 1.0;
    }

    /// Generalised forces at a state (for the initial acceleration).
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

    /// Consistent acceleration a = Q − C v − K x of a state (modal mass is the identity).
    pub fn initial_acceleration(
        &mut self,
        model: &AeroelasticModel,
        fs: &FreeStream,
        state: &mut State,
    ) -> Result<Resultants<f64>, OutOfEnvelope> {
        let r = model.modal_loads(fs, &state.u, &state.v, &mut self.ws)?;
        for i in 0..state.a.len() {
            state.a[i] = self.ws.q[i] - self.c[i] * state.v[i] - self.k[i] * state.u[i];
        }
        Ok(r)
    }

    /// Advances `state` by one step; on error `state` (and the rate η) is unchanged. Returns
    /// the sub-iteration count (= load evaluations) and the resultants of the last load
    /// evaluation (module docs). Allocation-free.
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
        // Q ≈ Q_n + K_a Δx + C_a Δv with Q_n = a_n + C v_n + K x_n (the converged equation of
        // motion), from a⁺ = a_n. Exact for the LTI part, so the sub-iteration only has to
        // remove the nonlinear remainder. Uses nothing but the state: a restored state
        // continues bitwise.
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
            let mut scale = 0.0;
            for i in 0..n {
                self.residual[i] =
                    next.a[i] + self.c[i] * next.v[i] + self.k[i] * next.u[i] - self.ws.q[i];
                scale += next.a[i] * next.a[i]
                    + (self.k[i] * next.u[i]).powi(2)
                    + self.ws.q[i] * self.ws.q[i];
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
                for i in 0..n {
                    (state.u[i], state.v[i]) =
                        kinematics(dt, state.u[i], state.v[i], state.a[i], next.a[i]);
                }
                state.a.copy_from_slice(&next.a);
                return Ok((it, r));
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
                    for i in 0..n {
                        (next.u[i], next.v[i]) =
                            kinematics(dt, state.u[i], state.v[i], state.a[i], next.a[i]);
                    }
                    let ws = self
                        .dual_ws
                        .get_or_insert_with(|| Box::new(model.workspace::<D8>()));
                    model
                        .jacobians(fs, &next.u, &next.v, ws, true, ka, ca)
                        .map_err(StepError::Aerodynamics)?;
                    self.newton = newton_matrix(dt, &self.c, &self.k, self.jacobians.as_ref()).lu();
                    previous_rel = f64::NAN;
                }
            }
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

/// J = I + γΔt (C − C_a) + βΔt² (Ω² − K_a).
fn newton_matrix(
    dt: f64,
    c: &[f64],
    k: &[f64],
    jacobians: Option<&(Vec<f64>, Vec<f64>)>,
) -> DMatrix<f64> {
    let n = c.len();
    let (g, b) = (GAMMA_N, BETA_N);
    DMatrix::from_fn(n, n, |r, col| {
        let diag = if r == col {
            1.0 + g * dt * c[r] + b * dt * dt * k[r]
        } else {
            0.0
        };
        match jacobians {
            Some((ka, ca)) => diag - g * dt * ca[r * n + col] - b * dt * dt * ka[r * n + col],
            None => diag,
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
        })
    }

    /// Consistent initial acceleration M a = F − C v − K u.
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
        for (i, a) in state.a.iter_mut().enumerate() {
            *a = (self.forces[i] - self.k_pred[i] - self.damping[i]) / self.mass[i];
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
        for it in 1..=self.params.max_iterations {
            for (i, a) in next.a.iter().enumerate() {
                next.u[i] = self.pred[i] + b * dt * dt * a;
                next.v[i] = state.v[i] + (1.0 - g) * dt * state.a[i] + g * dt * a;
            }
            let r = self
                .loads
                .evaluate(model, fs, &next.u, &next.v, &mut self.forces)
                .map_err(StepError::Aerodynamics)?;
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
