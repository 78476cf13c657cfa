//! The fin's continuous-time linear state-space model (A, B, C, D) about its static
//! equilibrium, for control design (the servo-elastic problem: the actuator loop around a
//! flexible fin with aerodynamic lags).
//!
//! About the equilibrium (x_e, ẋ = 0, x_l = 0) at the trim (M, q∞, α₀, δ₀) the perturbation
//! state z = [x − x_e; ẋ; x_1 … x_L] (modal displacements, modal velocities, the lag states
//! of the lifting-surface correction, [`crate::coupling::loads::correction`]) and the input
//! u = [α − α₀; δ − δ₀] \[rad\] obey
//!
//! ż = A z + B u,  y − y_e = C z + D u,
//!
//! with A the augmented state matrix of the flutter analysis ([`Linearisation::state_matrix`]
//! of [`linearise`], so that its eigenvalues are those of `aerofin flutter` at the same
//! condition)
//! and B, C, D the exact derivatives of the modal equations and the outputs at the
//! equilibrium, by forward-mode dual numbers ([`crate::aerodynamics::dual`]) through the
//! SE/LPT loads (α enters them only as tan α, [`AeroModel::evaluate_at_incidence`]), the
//! correction (linear: its operators and the rigid-incidence column q∞ A₀,α) and the
//! actuator. The modal equations are (physics.md §5–§7, lifting-surface.md):
//!
//! (I − q(b/U)² A₂) ẍ = Q(x, ẋ; α) − Ω² x − C_s ẋ + f_act(x, δ) + q[A₀ x + (b/U) A₁ ẋ
//!                      + Σ_l A_{2+l} x_l + A₀,α α],  ẋ_l = ẋ − λ_l x_l,
//!
//! f_act = −p k_θ [D(θ − δ) − θ] for a spindle-mounted fin (mount.md; θ = pᵀ x: the fin's
//! pitch is a direction of the modal basis, not a state of its own), D the actuator's dead
//! zone on the piece the equilibrium lies on (as [`linearise`] and the FMU's linearised
//! formulation): without free-play, or in contact, the linear spring k_θ of the flutter
//! analysis, so that A is the flutter analysis's state matrix; in the gap
//! (|θ − δ| < g) the actuator carries nothing and B's δ column is zero.
//!
//! The outputs ([`OUTPUTS`]) are those of the FMU ([`crate::coupling::simulation::Outputs`]) as
//! functions of the state and the input: the tip deflections (Φ x at the tip), the tip
//! twist atan((w_LE − w_TE)/c), the resultants of SE/LPT plus the correction's normal force
//! and pitching moment rows (which contain ẍ: their C and D rows include the acceleration
//! rows of [A B]), C_N = F_z/(q S), C_M = M_y/(q S c̄), C_H = M_h/(q S c̄),
//! M_h = M_y + x_h F_z, the fin rotation θ = pᵀ x and the actuator moment
//! −k_θ D(θ − δ) − c_θ θ̇ (both zero for a clamped fin).

use crate::aerodynamics::dual::Scalar;
use crate::aerodynamics::gas::free_stream::{FlowCondition, FlowError, FreeStream};
#[cfg(doc)]
use crate::aerodynamics::loads::AeroModel;
use crate::aerodynamics::loads::AeroWorkspace;
use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use crate::coupling::equilibrium::EquilibriumParams;
use crate::coupling::loads::correction::{CorrectionOperators, ModalCorrection, RESULTANT_ROWS};
use crate::coupling::model::aeroelastic::{AeroelasticModel, D8, DUAL_WIDTH};
use crate::coupling::model::modal_terms::ModalTerms;
use crate::coupling::stability::linearisation::{linearise, Linearisation, StabilityError};
use nalgebra::DMatrix;
use std::fmt;

/// A named signal of the state-space model with its unit.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Signal {
    pub name: String,
    pub unit: String,
}

impl Signal {
    fn new(name: impl Into<String>, unit: &str) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
        }
    }
}

/// The outputs of the model, in row order of C and D: (name, unit). The names are the FMU's
/// output variables.
pub const OUTPUTS: [(&str, &str); 10] = [
    ("tip_deflection", "m"),
    ("tip_le_deflection", "m"),
    ("tip_te_deflection", "m"),
    ("tip_twist", "rad"),
    ("hinge_moment", "N*m"),
    ("CN", "1"),
    ("CM", "1"),
    ("CH", "1"),
    ("fin_rotation", "rad"),
    ("actuator_moment", "N*m"),
];

/// The inputs, in column order of B and D.
pub const INPUTS: [(&str, &str); 2] = [("alpha", "rad"), ("delta", "rad")];

/// Unit of a mass-normalised modal coordinate (u = Φ x with Φᵀ M Φ = I).
pub const MODAL_UNIT: &str = "m*kg^(1/2)";
/// Unit of a modal velocity.
pub const MODAL_RATE_UNIT: &str = "m*kg^(1/2)/s";

/// The trim (operating point) of the linear model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trim {
    pub mach: f64,
    /// Dynamic pressure \[Pa\].
    pub q: f64,
    /// Incidence α₀ \[rad\].
    pub alpha: f64,
    /// Actuator command δ₀ \[rad\] (spindle mount; ignored when clamped).
    pub delta: f64,
}

/// Settings of the linear model (those of the flutter analysis that apply at one q).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StateSpaceParams {
    /// Modal structural damping ratio ζ_s, in [0, 1).
    pub structural_damping: f64,
    /// Static temperature \[K\] (None: the standard atmosphere at P∞).
    pub static_temperature: Option<f64>,
    pub equilibrium: EquilibriumParams,
}

/// Why the linear model could not be formed.
#[derive(Clone, Debug, PartialEq)]
pub enum StateSpaceError {
    /// The flight condition is invalid (Mach, q, α, temperature).
    Flow(FlowError),
    /// The equilibrium or the state matrix could not be found.
    Stability(StabilityError),
    /// The SE/LPT loads are outside their envelope at the equilibrium.
    Aerodynamics(OutOfEnvelope),
    /// A setting outside its range: its name, value and the allowed range.
    Setting {
        name: &'static str,
        value: f64,
        range: &'static str,
    },
    /// The correction's mass matrix I − q(b/U)² A₂ is singular at this q.
    SingularMass { q: f64 },
}

impl fmt::Display for StateSpaceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StateSpaceError::Flow(e) => write!(f, "linear model: {e}"),
            StateSpaceError::Stability(e) => write!(f, "linear model: {e}"),
            StateSpaceError::Aerodynamics(e) => write!(f, "linear model at the equilibrium: {e}"),
            StateSpaceError::Setting { name, value, range } => {
                write!(f, "linear model: {name} = {value} is outside {range}")
            }
            StateSpaceError::SingularMass { q } => write!(
                f,
                "linear model at q = {q} Pa: the mass matrix I - q (b/U)^2 A2 of the \
                 lifting-surface correction is singular"
            ),
        }
    }
}

impl std::error::Error for StateSpaceError {}

/// The linear state-space model about a trim (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    pub states: Vec<Signal>,
    pub inputs: Vec<Signal>,
    pub outputs: Vec<Signal>,
    /// ż = A z + B u, y − y_e = C z + D u.
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub trim: Trim,
    /// The equilibrium's modal displacements x_e.
    pub x_equilibrium: Vec<f64>,
    /// The outputs at the equilibrium y_e (units of [`OUTPUTS`]).
    pub y_equilibrium: Vec<f64>,
    /// The flutter analysis's linearisation whose state matrix is A.
    pub linearisation: Linearisation,
}

/// Derivatives of the plant at one point: ∂[ż; y]/∂z and ∂[ż; y]/∂u.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantJacobian {
    /// ∂ż/∂z, ∂ż/∂u, ∂y/∂z, ∂y/∂u.
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

/// The nonlinear right-hand side and outputs of the fin at one flight condition, as
/// functions of (x, ẋ, x_l, α, δ) in any [`Scalar`] (module docs): f64 for values, dual
/// numbers for exact derivatives.
pub struct Plant<'a> {
    model: &'a AeroelasticModel,
    fs: FreeStream,
    ops: Option<CorrectionOperators>,
    /// q∞ A₀,α: the correction's force per radian of rigid incidence (length n + 2).
    incidence: Vec<f64>,
    /// (I − q(b/U)² A₂)⁻¹ (row-major n × n).
    mass_inverse: Vec<f64>,
    /// C_s + c_θ p pᵀ (row-major n × n).
    structural: Vec<f64>,
}

/// Values of [`Plant::evaluate`]: ẍ (n), ẋ_l (L n), outputs ([`OUTPUTS`]).
#[derive(Clone, Debug)]
pub struct PlantValues<T> {
    pub acceleration: Vec<T>,
    pub lag_rate: Vec<T>,
    pub outputs: Vec<T>,
}

impl<'a> Plant<'a> {
    /// The plant at `fs` (its α is the reference of [`Plant::evaluate`]'s absolute α only
    /// through q∞, U∞: the incidence is an argument), with the lifting-surface correction
    /// (built at this Mach number) if given.
    pub fn new(
        model: &'a AeroelasticModel,
        correction: Option<&ModalCorrection>,
        fs: FreeStream,
        structural_damping: f64,
    ) -> Result<Self, StateSpaceError> {
        let n = model.mode_count();
        let ops = correction.map(|c| c.operators(&fs));
        let incidence = correction.map_or_else(
            || vec![0.0; n + RESULTANT_ROWS],
            |c| {
                (0..n + RESULTANT_ROWS)
                    .map(|r| fs.dynamic_pressure * c.fit.coefficients[0][(r, c.modes)])
                    .collect()
            },
        );
        let mass = DMatrix::from_fn(n, n, |r, c| {
            f64::from(u8::from(r == c)) - ops.as_ref().map_or(0.0, |o| o.mass[r * n + c])
        });
        let inverse = mass.try_inverse().ok_or(StateSpaceError::SingularMass {
            q: fs.dynamic_pressure,
        })?;
        let mass_inverse = (0..n * n).map(|i| inverse[(i / n, i % n)]).collect();
        Ok(Self {
            model,
            fs,
            ops,
            incidence,
            mass_inverse,
            structural: model.modal_damping(structural_damping),
        })
    }

    /// Number of lag terms L of the correction.
    pub fn lag_count(&self) -> usize {
        self.ops.as_ref().map_or(0, |o| o.lag_count())
    }

    /// Size of the state z: (2 + L) n.
    pub fn state_size(&self) -> usize {
        (2 + self.lag_count()) * self.model.mode_count()
    }

    /// ẍ, ẋ_l and the outputs at modal displacements `x`, velocities `v`, lag states `lag`
    /// (L n, lag-major), incidence `alpha` \[rad\] and command `delta` \[rad\].
    pub fn evaluate<T: Scalar>(
        &self,
        x: &[T],
        v: &[T],
        lag: &[T],
        alpha: T,
        delta: T,
        ws: &mut AeroWorkspace<T>,
    ) -> Result<PlantValues<T>, OutOfEnvelope> {
        let model = self.model;
        let n = model.mode_count();
        let mesh = &model.structure.mesh;
        let nodes = mesh.node_count();
        let zero = T::cst(0.0);
        let w_at = |node: usize, s: &[T]| -> T {
            (0..n).fold(zero, |acc, k| acc + s[k] * model.mode_w(node, k))
        };
        let w: Vec<T> = (0..nodes).map(|node| w_at(node, x)).collect();
        let wdot: Vec<T> = (0..nodes).map(|node| w_at(node, v)).collect();
        let (ta, sec2) = (alpha.re().tan(), 1.0 / alpha.re().cos().powi(2));
        let r = model
            .aero
            .evaluate_at_incidence(&self.fs, alpha.chain(ta, sec2), &w, &wdot, ws)?;
        // Q = Φᵀ F (aeroelastic.rs, modal_loads), the root line with a spindle's pitch
        let nc1 = mesh.n_c + 1;
        let mut q = vec![zero; n];
        for (i, f) in ws.forces.iter().enumerate() {
            for (k, qk) in q.iter_mut().enumerate() {
                *qk = *qk + *f * model.mode_w(i + nc1, k);
            }
        }
        if model.mount.is_some() {
            for (i, f) in ws.root_forces.iter().enumerate() {
                for (k, qk) in q.iter_mut().enumerate() {
                    *qk = *qk + *f * model.mode_w(i, k);
                }
            }
        }
        // the correction's force without its mass term, rows n + 2
        let lags = self.lag_count();
        let mut corr = vec![zero; n + RESULTANT_ROWS];
        if let Some(o) = &self.ops {
            for (row, c) in corr.iter_mut().enumerate() {
                let mut f = alpha * self.incidence[row];
                for k in 0..n {
                    let i = row * n + k;
                    f = f + x[k] * o.stiffness[i] + v[k] * o.damping[i];
                    for (l, (_, lm)) in o.lags.iter().enumerate() {
                        f = f + lag[l * n + k] * lm[i];
                    }
                }
                *c = f;
            }
        }
        let omega = model.omega();
        let pitch = |k: usize| model.mount.as_ref().map_or(0.0, |m| m.pitch[k]);
        let theta = (0..n).fold(zero, |acc, k| acc + x[k] * pitch(k));
        let rate = (0..n).fold(zero, |acc, k| acc + v[k] * pitch(k));
        let k_theta = model.mount.as_ref().map_or(0.0, |m| m.actuator.stiffness);
        // D(θ − δ) of the dead zone, on the piece the point lies on (exact there)
        let e = theta - delta;
        let dead_zone = model.mount.as_ref().map_or(zero, |m| {
            e.chain(m.actuator.deflection(e.re()), m.actuator.slope(e.re()))
        });
        let beyond = (dead_zone - theta) * k_theta;
        let mut g = vec![zero; n];
        for (r, gr) in g.iter_mut().enumerate() {
            let mut f = q[r] - x[r] * (omega[r] * omega[r]) + corr[r];
            for (vc, c) in v.iter().zip(&self.structural[r * n..(r + 1) * n]) {
                f = f - *vc * *c;
            }
            // the actuator beyond Ω² x: −p k_θ [D(θ − δ) − θ]
            f = f - beyond * pitch(r);
            *gr = f;
        }
        let acceleration: Vec<T> = (0..n)
            .map(|r| (0..n).fold(zero, |acc, c| acc + g[c] * self.mass_inverse[r * n + c]))
            .collect();
        let mut lag_rate = vec![zero; lags * n];
        if let Some(o) = &self.ops {
            for (l, (rate_l, _)) in o.lags.iter().enumerate() {
                for k in 0..n {
                    lag_rate[l * n + k] = v[k] - lag[l * n + k] * *rate_l;
                }
            }
        }
        // resultants: SE/LPT plus the correction's F_z, M_y rows with the mass term
        let (mut fz, mut my) = (r.normal_force, r.pitching_moment);
        if let Some(o) = &self.ops {
            for (row, sum) in [(n, &mut fz), (n + 1, &mut my)] {
                let mut f = corr[row];
                for (k, a) in acceleration.iter().enumerate() {
                    f = f + *a * o.mass[row * n + k];
                }
                *sum = *sum + f;
            }
        }
        let aero = &model.aero;
        let hinge = my + fz * aero.hinge_x;
        let qs = self.fs.dynamic_pressure * aero.reference_area;
        let coefficient = |f: T, length: f64| {
            if qs == 0.0 {
                zero
            } else {
                f * (1.0 / (qs * length))
            }
        };
        let le = mesh.node(0, mesh.n_s);
        let te = mesh.node(mesh.n_c, mesh.n_s);
        let (a, b, wb) = mesh.tip_mid_chord();
        let chord = mesh.x[te] - mesh.x[le];
        let ratio = (w[le] - w[te]) * (1.0 / chord);
        let twist = ratio.chain(ratio.re().atan(), 1.0 / (1.0 + ratio.re() * ratio.re()));
        let damping = model.mount.as_ref().map_or(0.0, |m| m.damping);
        let actuator_moment = if model.mount.is_some() {
            -dead_zone * k_theta - rate * damping
        } else {
            zero
        };
        let outputs = vec![
            w[a] * (1.0 - wb) + w[b] * wb,
            w[le],
            w[te],
            twist,
            hinge,
            coefficient(fz, 1.0),
            coefficient(my, aero.reference_length),
            coefficient(hinge, aero.reference_length),
            theta,
            actuator_moment,
        ];
        Ok(PlantValues {
            acceleration,
            lag_rate,
            outputs,
        })
    }

    /// The exact Jacobians of [ẍ-rows; ż; y] at (x, ẋ, x_l, α, δ) with respect to
    /// z = [x; ẋ; x_l] and u = [α; δ], by dual numbers in passes of [`DUAL_WIDTH`]
    /// directions. Also returns the values there.
    pub fn jacobian(
        &self,
        x: &[f64],
        v: &[f64],
        lag: &[f64],
        alpha: f64,
        delta: f64,
    ) -> Result<(PlantJacobian, PlantValues<f64>), OutOfEnvelope> {
        let n = self.model.mode_count();
        let size = self.state_size();
        let outputs = OUTPUTS.len();
        let directions = size + INPUTS.len();
        let mut jac = PlantJacobian {
            a: DMatrix::zeros(size, size),
            b: DMatrix::zeros(size, INPUTS.len()),
            c: DMatrix::zeros(outputs, size),
            d: DMatrix::zeros(outputs, INPUTS.len()),
        };
        let mut ws = self.model.aero.workspace::<D8>();
        let mut values = None;
        for start in (0..directions).step_by(DUAL_WIDTH) {
            let seed = |value: f64, dir: usize| {
                let mut d = D8::constant(value);
                if (start..start + DUAL_WIDTH).contains(&dir) {
                    d.eps[dir - start] = 1.0;
                }
                d
            };
            let xd: Vec<D8> = x.iter().enumerate().map(|(k, &s)| seed(s, k)).collect();
            let vd: Vec<D8> = v.iter().enumerate().map(|(k, &s)| seed(s, n + k)).collect();
            let ld: Vec<D8> = lag
                .iter()
                .enumerate()
                .map(|(k, &s)| seed(s, 2 * n + k))
                .collect();
            let p = self.evaluate(
                &xd,
                &vd,
                &ld,
                seed(alpha, size),
                seed(delta, size + 1),
                &mut ws,
            )?;
            // ż = [ẋ; ẍ; ẋ_l]
            let rates: Vec<D8> = vd
                .iter()
                .chain(&p.acceleration)
                .chain(&p.lag_rate)
                .copied()
                .collect();
            for slot in 0..DUAL_WIDTH {
                let dir = start + slot;
                if dir >= directions {
                    break;
                }
                let (state_rows, output_rows, col) = if dir < size {
                    (&mut jac.a, &mut jac.c, dir)
                } else {
                    (&mut jac.b, &mut jac.d, dir - size)
                };
                for (r, z) in rates.iter().enumerate() {
                    state_rows[(r, col)] = z.eps[slot];
                }
                for (r, y) in p.outputs.iter().enumerate() {
                    output_rows[(r, col)] = y.eps[slot];
                }
            }
            values.get_or_insert_with(|| PlantValues {
                acceleration: p.acceleration.iter().map(|d| d.re).collect(),
                lag_rate: p.lag_rate.iter().map(|d| d.re).collect(),
                outputs: p.outputs.iter().map(|d| d.re).collect(),
            });
        }
        Ok((jac, values.expect("at least one pass")))
    }
}

/// The names and units of the state z = [x; ẋ; x_l] for `n` modes and `lags` lag terms:
/// `x1`…, `xdot1`…, `lag1_1`… (lag term l, mode k: `lag{l}_{k}`).
pub fn state_signals(n: usize, lags: usize) -> Vec<Signal> {
    let mut s: Vec<Signal> = (1..=n)
        .map(|k| Signal::new(format!("x{k}"), MODAL_UNIT))
        .collect();
    s.extend((1..=n).map(|k| Signal::new(format!("xdot{k}"), MODAL_RATE_UNIT)));
    for l in 1..=lags {
        s.extend((1..=n).map(|k| Signal::new(format!("lag{l}_{k}"), MODAL_UNIT)));
    }
    s
}

/// The linear model about the static equilibrium at `trim` (module docs), with the
/// lifting-surface correction `correction` (built at `trim.mach`; None: strip theory).
pub fn state_space(
    model: &AeroelasticModel,
    correction: Option<&ModalCorrection>,
    trim: Trim,
    params: StateSpaceParams,
) -> Result<StateSpace, StateSpaceError> {
    if !(params.structural_damping >= 0.0 && params.structural_damping < 1.0) {
        return Err(StateSpaceError::Setting {
            name: "structural_damping",
            value: params.structural_damping,
            range: "[0, 1)",
        });
    }
    if !trim.delta.is_finite() {
        return Err(StateSpaceError::Setting {
            name: "delta",
            value: trim.delta,
            range: "finite values (rad)",
        });
    }
    let fs = FreeStream::new(FlowCondition {
        mach: trim.mach,
        dynamic_pressure: trim.q,
        alpha: trim.alpha,
        static_temperature: params.static_temperature,
    })
    .map_err(StateSpaceError::Flow)?;
    let n = model.mode_count();
    let plant = Plant::new(model, correction, fs, params.structural_damping)?;
    let lin = linearise(
        model,
        &fs,
        ModalTerms {
            correction: plant.ops.as_ref(),
            delta: trim.delta,
            actuator_stiffness: None,
        },
        &vec![0.0; n],
        params.structural_damping,
        params.equilibrium,
    )
    .map_err(|error| {
        StateSpaceError::Stability(StabilityError::Equilibrium { q: trim.q, error })
    })?;
    let zeros = vec![0.0; n];
    let lag = vec![0.0; plant.lag_count() * n];
    let (jac, values) = plant
        .jacobian(&lin.equilibrium.x, &zeros, &lag, trim.alpha, trim.delta)
        .map_err(StateSpaceError::Aerodynamics)?;
    let signals = |list: &[(&str, &str)]| -> Vec<Signal> {
        list.iter().map(|(n, u)| Signal::new(*n, u)).collect()
    };
    Ok(StateSpace {
        states: state_signals(n, plant.lag_count()),
        inputs: signals(&INPUTS),
        outputs: signals(&OUTPUTS),
        a: lin.state_matrix(),
        b: jac.b,
        c: jac.c,
        d: jac.d,
        trim,
        x_equilibrium: lin.equilibrium.x.clone(),
        y_equilibrium: values.outputs,
        linearisation: lin,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aerodynamics::loads::AeroSettings;
    use crate::aerodynamics::Aerodynamics;
    use crate::geometry::Fin;

    /// Strip theory on a small mesh: the dual-number A equals the flutter analysis's state
    /// matrix, B's and D's columns equal central differences of the plant (step 1e-6 rad),
    /// and the trim's outputs are the plant's at the equilibrium.
    #[test]
    fn strip_model_against_central_differences() {
        let mut def = *Fin::default().definition();
        def.mesh.chordwise = 10;
        def.mesh.spanwise = 22;
        def.modes = 4;
        let settings = AeroSettings {
            aerodynamics: Aerodynamics::Strip,
            ..AeroSettings::default()
        };
        let model = AeroelasticModel::new(&Fin::new(def).unwrap(), settings).unwrap();
        let trim = Trim {
            mach: 2.51,
            q: 40e3,
            alpha: 2f64.to_radians(),
            delta: 0.0,
        };
        let ss = state_space(&model, None, trim, StateSpaceParams::default()).unwrap();
        assert_eq!(ss.a.nrows(), 8);
        let fs = FreeStream::new(FlowCondition {
            mach: trim.mach,
            dynamic_pressure: trim.q,
            alpha: trim.alpha,
            static_temperature: None,
        })
        .unwrap();
        let plant = Plant::new(&model, None, fs, 0.0).unwrap();
        let v = vec![0.0; 4];
        let (jac, _) = plant
            .jacobian(&ss.x_equilibrium, &v, &[], trim.alpha, 0.0)
            .unwrap();
        let scale = ss.a.amax();
        assert!((&jac.a - &ss.a).amax() <= 1e-12 * scale);
        let mut ws = model.aero.workspace::<f64>();
        let h = 1e-6;
        let at = |s: f64, ws: &mut AeroWorkspace<f64>| {
            let p = plant
                .evaluate(&ss.x_equilibrium, &v, &[], trim.alpha + s, 0.0, ws)
                .unwrap();
            [p.acceleration, p.outputs].concat()
        };
        let (plus, minus) = (at(h, &mut ws), at(-h, &mut ws));
        let mut worst: f64 = 0.0;
        for (r, (p, m)) in plus.iter().zip(&minus).enumerate() {
            let fd = (p - m) / (2.0 * h);
            let exact = if r < 4 {
                ss.b[(4 + r, 0)]
            } else {
                ss.d[(r - 4, 0)]
            };
            if exact != 0.0 {
                worst = worst.max((fd - exact).abs() / exact.abs());
            }
        }
        eprintln!("strip model: d[ẍ; y]/dα against central differences {worst:.2e}");
        assert!(worst <= 1e-6);
        // δ does nothing on a clamped fin
        assert_eq!(ss.b.column(1).amax(), 0.0);
        assert_eq!(ss.d.column(1).amax(), 0.0);
    }
}
