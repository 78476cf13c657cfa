//! The full-order Newmark stepper (physics.md §5): all free DOF of the plate model, the
//! fixed point (M + βΔt² K) a⁺ = F(u⁺, v⁺) − C v⁺ − K ũ with the sparse matrix factorised
//! once (structural damping, if any, is the modal C on the retained modes, applied on the
//! right-hand side); the lifting-surface correction acts on the retained modes.

use crate::aerodynamics::gas::free_stream::FreeStream;
use crate::aerodynamics::loads::{AeroWorkspace, Resultants};
use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use crate::coupling::loads::correction::{CorrectionOperators, RESULTANT_ROWS};
use crate::coupling::marching::contact_events::{step_with_contacts, Pitch, SplitStep};
use crate::coupling::marching::newmark::{NewmarkParams, State, StepError, BETA_N, GAMMA_N};
use crate::coupling::model::actuator::{Contact, DeadZone};
use crate::coupling::model::aeroelastic::AeroelasticModel;
use crate::structure::sparse::{SpdFactor, SymmetricMatrix};
use nalgebra::DMatrix;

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
