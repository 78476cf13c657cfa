//! The modal Newmark stepper with strong coupling (physics.md §5; the dissertation §4.4,
//! eqs. 4.60–4.71): the step solves R(a⁺) = M a⁺ + C v⁺ + K u⁺ − F(u⁺, v⁺) = 0 in modal
//! coordinates by iterating the loads.
//!
//! Modal (M = I, C = diag 2ζω, K = Ω²): quasi-Newton with the matrix
//! J = I + γΔt (C − C_a) + βΔt² (Ω² − K_a), K_a, C_a the exact aerodynamic Jacobians at the
//! reference state (when given), or the dissertation's fixed point with the structural
//! part only (J = I + γΔt C + βΔt² Ω²). Both converge to the same solution of R = 0; the
//! Jacobian only changes the iteration count.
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
use crate::aerodynamics::loads::Resultants;
use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use crate::coupling::loads::correction::{CorrectionOperators, RESULTANT_ROWS};
use crate::coupling::loads::cubic_loads::{CubicLoads, CubicScratch};
use crate::coupling::marching::contact_events::{step_with_contacts, Pitch, SplitStep};
use crate::coupling::marching::newmark::{
    kinematics, NewmarkParams, State, StepError, BETA_N, GAMMA_N,
};
use crate::coupling::model::actuator::Contact;
use crate::coupling::model::aeroelastic::ModalMount;
use crate::coupling::model::aeroelastic::{AeroelasticModel, ModalWorkspace, D8};
use crate::coupling::scratch::Scratch;
use nalgebra::DMatrix;
use std::sync::Arc;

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

/// `dst` made equal to `src`: by `copy` where both hold a value, else by a clone.
fn copy_option<T: Clone>(dst: &mut Option<T>, src: &Option<T>, copy: impl FnOnce(&mut T, &T)) {
    match (dst.as_mut(), src) {
        (Some(d), Some(s)) => copy(d, s),
        _ => *dst = src.clone(),
    }
}

impl DenseLu {
    /// Makes `self` equal to `other`, reusing its buffers.
    fn copy_from(&mut self, other: &DenseLu) {
        self.n = other.n;
        self.lu.clone_from(&other.lu);
        self.pivot.clone_from(&other.pivot);
        self.regular = other.regular;
    }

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

impl NewtonMatrices {
    /// Makes `self` equal to `other`, reusing its buffers.
    fn copy_from(&mut self, other: &NewtonMatrices) {
        self.dt = other.dt;
        self.contact.copy_from(&other.contact);
        copy_option(&mut self.gap, &other.gap, DenseLu::copy_from);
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
    /// a copy of the stepper does not copy it: it is ~9× the size of the f64 one).
    dual_ws: Scratch<ModalWorkspace<D8>>,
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

impl ModalNewmark {
    /// Makes `self` a copy of `other`, as `other.clone()` would be, reusing its buffers: no
    /// allocation when `self` is already a copy of a stepper of the same model at the same
    /// kind of flight condition (the transactional step of
    /// [`crate::coupling::simulation::Simulation::advance`] tries each step on such a copy).
    /// The load workspaces are scratch that no step reads before writing, and are kept.
    pub fn copy_from(&mut self, other: &ModalNewmark) {
        self.params = other.params;
        self.c.clone_from(&other.c);
        self.k.clone_from(&other.k);
        copy_option(&mut self.mount, &other.mount, |a, b| {
            a.pitch.clone_from(&b.pitch);
            a.actuator = b.actuator;
            a.damping = b.damping;
        });
        self.delta = other.delta;
        copy_option(&mut self.jacobians, &other.jacobians, |a, b| {
            a.0.clone_from(&b.0);
            a.1.clone_from(&b.1);
        });
        copy_option(
            &mut self.correction,
            &other.correction,
            CorrectionOperators::copy_from,
        );
        self.newton.copy_from(&other.newton);
        self.split.copy_from(&other.split);
        self.matrix.clone_from(&other.matrix);
        self.step_derivative.clone_from(&other.step_derivative);
        self.next.copy_from(&other.next);
        self.saved.copy_from(&other.saved);
        self.residual.clone_from(&other.residual);
        self.start_force.clone_from(&other.start_force);
        self.force.clone_from(&other.force);
        self.rate = other.rate;
        let same_reduced = match (&self.reduced, &other.reduced) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (None, None) => true,
            _ => false,
        };
        if !same_reduced {
            self.reduced = other.reduced.clone();
            self.reduced_scratch = other.reduced_scratch.clone();
        }
        self.evaluations = other.evaluations;
    }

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
            dual_ws: Scratch::default(),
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
