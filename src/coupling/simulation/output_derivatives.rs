//! Exact derivatives of the FMU's outputs with respect to its inputs (Mach, q∞, α, δ) at
//! the current state, the state held: what `fmi2GetDirectionalDerivative` /
//! `fmi3GetDirectionalDerivative` return, and what the outputs do when an input is set
//! between steps ([`Simulation::set_inputs`] re-evaluates the loads at the held state).
//!
//! At a held state (x, ẋ, ẍ, x_l) of the modal formulation the outputs depend on the
//! inputs through
//!
//! * the SE/LPT loads R(M∞, P∞, a∞, α; w, ẇ) = P∞ G(M∞, α, w, ẇ/a∞): every pressure of the
//!   method is P∞ times a function of the local flow (shock-expansion ratios p/P∞, local
//!   piston theory in ẇ/a_SE, a_SE = a∞ √(T/T∞)), so
//!   R(M, P, a) = (P/P₀) R(M, P₀, a₀; w, ẇ a₀/a), evaluated at the current free stream
//!   (P₀, a₀) with dual numbers in M∞ (the march's upstream state,
//!   [`AeroModel::evaluate_at_flow`]), tan α and the velocity scale a₀/a;
//! * the free stream: P∞ = 2q/(γM²); a∞ = √(γ R T(P∞)), d ln a∞ = ½ (d ln T/d ln P) d ln P∞
//!   (the standard atmosphere's exact slope,
//!   [`crate::aerodynamics::gas::atmosphere::log_temperature_slope_at_pressure`]; 0 with a
//!   given static temperature); U∞ = M∞ a∞;
//! * the lifting-surface correction's force rows F_z, M_y,
//!   q∞ [A₀ x + (b/U) A₁ ẋ + (b/U)² A₂ ẍ + Σ A_{2+l} x_l + A₀,α α] (lifting-surface.md), its
//!   coefficients A(M∞) interpolated between Mach stations ([`crate::coupling::loads::mach_stations`]) with
//!   the exact slope dA/dM of the interpolation ([`Simulation::correction_slope`]);
//! * the coefficients C = F/(q∞ S) (C_L, C_D through cos α, sin α);
//! * the actuator moment −k_θ D(θ − δ) − c_θ θ̇ (δ only).
//!
//! The tip deflections and twist, the modal coordinates and the fin rotation are functions
//! of the state alone: zero derivatives. Only the modal formulation (the FMU's default) is
//! served: the full-order one recomputes the acceleration when an input changes and the
//! linearised one its equilibrium, whose derivatives are not formed here.

use crate::aerodynamics::dual::Scalar;
use crate::aerodynamics::gas::atmosphere::{log_temperature_slope_at_pressure, AtmosphereError};
use crate::aerodynamics::gas::free_stream::GAMMA;
#[cfg(doc)]
use crate::aerodynamics::loads::AeroModel;
use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use crate::coupling::loads::correction::ModalCorrection;
use crate::coupling::model::aeroelastic::D8;
use crate::coupling::simulation::{Formulation, Simulation};
use std::fmt;

/// The inputs, in the column order of [`OutputJacobian`]'s rows.
pub const INPUTS: [&str; 4] = ["Mach", "q", "alpha", "delta"];

/// ∂(output)/∂(Mach, q [Pa], α [rad], δ [rad]) of the outputs that depend on the inputs at
/// a held state (units: the output's per the input's).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct OutputJacobian {
    pub hinge_moment: [f64; 4],
    pub cn: [f64; 4],
    pub ca: [f64; 4],
    pub cm: [f64; 4],
    pub cl: [f64; 4],
    pub cd: [f64; 4],
    pub ch: [f64; 4],
    pub actuator_moment: [f64; 4],
}

/// Why the derivatives could not be formed.
#[derive(Clone, Debug, PartialEq)]
pub enum DerivativeError {
    /// Not the modal formulation.
    Formulation,
    /// q∞ = 0: there is no flow to differentiate (the loads are zero by definition).
    StillAir,
    /// The standard atmosphere has no temperature at this pressure.
    Atmosphere(AtmosphereError),
    /// The SE/LPT loads are outside their envelope at the state.
    Aerodynamics(OutOfEnvelope),
    /// The lifting-surface correction's Mach stations could not be built.
    Correction(String),
}

impl fmt::Display for DerivativeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DerivativeError::Formulation => write!(
                f,
                "directional derivatives are provided for solver.formulation = modal (the \
                 default) only"
            ),
            DerivativeError::StillAir => write!(
                f,
                "directional derivatives need q > 0 Pa (in still air there is no flow)"
            ),
            DerivativeError::Atmosphere(e) => write!(f, "directional derivatives: {e}"),
            DerivativeError::Aerodynamics(e) => write!(f, "directional derivatives: {e}"),
            DerivativeError::Correction(e) => write!(f, "directional derivatives: {e}"),
        }
    }
}

impl std::error::Error for DerivativeError {}

fn seeded(value: f64, direction: usize) -> D8 {
    let mut d = D8::constant(value);
    d.eps[direction] = 1.0;
    d
}

fn row(d: D8) -> [f64; 4] {
    [d.eps[0], d.eps[1], d.eps[2], d.eps[3]]
}

/// The outputs at the held state as dual numbers in (Mach, q, α, δ) (module docs), and
/// their values: (hinge moment, C_N, C_A, C_M, C_L, C_D, C_H, actuator moment).
/// `slope`: dA/dM of the correction's coefficients (None: held, for the values alone).
fn outputs(sim: &Simulation, slope: Option<&ModalCorrection>) -> Result<[D8; 8], DerivativeError> {
    if sim.settings().formulation != Formulation::Modal {
        return Err(DerivativeError::Formulation);
    }
    let fs = sim.free_stream();
    if fs.dynamic_pressure == 0.0 {
        return Err(DerivativeError::StillAir);
    }
    let model = sim.model();
    let inputs = sim.inputs();
    let n = model.mode_count();
    let (mach, q, alpha, delta) = (
        seeded(inputs.mach, 0),
        seeded(inputs.q, 1),
        seeded(inputs.alpha, 2),
        seeded(inputs.delta, 3),
    );
    // P/P₀ and a/a₀ (module docs)
    let p = q * 2.0 / (mach * mach * GAMMA);
    let pressure_ratio = p * (1.0 / fs.pressure);
    let kappa = match sim.settings().static_temperature {
        Some(_) => 0.0,
        None => {
            log_temperature_slope_at_pressure(fs.pressure).map_err(DerivativeError::Atmosphere)?
        }
    };
    let sound_ratio = pressure_ratio.chain(1.0, 0.5 * kappa);
    let velocity_ratio = mach * (1.0 / inputs.mach) * sound_ratio;
    let x = sim.modal_displacements();
    let v = sim.modal_velocities();
    let mesh = &model.structure.mesh;
    let scale = D8::constant(1.0) / sound_ratio;
    let w: Vec<D8> = (0..mesh.node_count())
        .map(|node| D8::constant((0..n).map(|k| model.mode_w(node, k) * x[k]).sum()))
        .collect();
    let wdot: Vec<D8> = (0..mesh.node_count())
        .map(|node| scale * (0..n).map(|k| model.mode_w(node, k) * v[k]).sum::<f64>())
        .collect();
    let tan_alpha = alpha.chain(inputs.alpha.tan(), 1.0 / inputs.alpha.cos().powi(2));
    let mut ws = model.aero.workspace::<D8>();
    let r = model
        .aero
        .evaluate_at_flow(fs, mach, tan_alpha, &w, &wdot, &mut ws)
        .map_err(DerivativeError::Aerodynamics)?;
    let (mut fz, fx, mut my) = (
        r.normal_force * pressure_ratio,
        r.axial_force * pressure_ratio,
        r.pitching_moment * pressure_ratio,
    );
    if let Some(c) = sim.correction() {
        let a = sim.modal_accelerations();
        let lag = sim.lag_states();
        let tau = D8::constant(c.reference_length / fs.velocity) / velocity_ratio;
        let coef = &c.fit.coefficients;
        // a coefficient row · s as a dual in Mach: A(M) s + (dA/dM s) dM
        let unit_mach = seeded(0.0, 0);
        for (row, sum) in [(n, &mut fz), (n + 1, &mut my)] {
            let dot = |k: usize, s: &[f64]| -> D8 {
                let value: f64 = (0..n).map(|j| coef[k][(row, j)] * s[j]).sum();
                let rate: f64 = slope.map_or(0.0, |d| {
                    (0..n).map(|j| d.fit.coefficients[k][(row, j)] * s[j]).sum()
                });
                D8::constant(value) + unit_mach * rate
            };
            let incidence = D8::constant(coef[0][(row, c.modes)])
                + unit_mach * slope.map_or(0.0, |d| d.fit.coefficients[0][(row, c.modes)]);
            let mut bracket =
                dot(0, &x) + tau * dot(1, &v) + tau * tau * dot(2, a) + alpha * incidence;
            for l in 0..coef.len() - 3 {
                bracket = bracket + dot(3 + l, &lag[l * n..(l + 1) * n]);
            }
            *sum = *sum + q * bracket;
        }
    }
    let aero = &model.aero;
    let hinge = my + fz * aero.hinge_x;
    let inv_qs = D8::constant(1.0) / (q * aero.reference_area);
    let (cn, ca) = (fz * inv_qs, fx * inv_qs);
    let cm = my * inv_qs * (1.0 / aero.reference_length);
    let ch = hinge * inv_qs * (1.0 / aero.reference_length);
    let (s, co) = inputs.alpha.sin_cos();
    let (sin, cos) = (alpha.chain(s, co), alpha.chain(co, -s));
    let actuator = match &model.mount {
        Some(m) => {
            let theta = model.pitch_of(&x);
            let e = D8::constant(theta) - delta;
            let d = e.chain(m.actuator.deflection(e.re), m.actuator.slope(e.re));
            -d * m.actuator.stiffness - m.damping * model.pitch_of(&v)
        }
        None => D8::constant(0.0),
    };
    Ok([
        hinge,
        cn,
        ca,
        cm,
        cn * cos - ca * sin,
        cn * sin + ca * cos,
        ch,
        actuator,
    ])
}

/// The derivatives of the outputs with respect to (Mach, q, α, δ) at the simulation's
/// current state (module docs).
pub fn output_jacobian(sim: &mut Simulation) -> Result<OutputJacobian, DerivativeError> {
    let slope = sim
        .correction_slope()
        .map_err(|e| DerivativeError::Correction(e.to_string()))?;
    let [hinge, cn, ca, cm, cl, cd, ch, actuator] = outputs(sim, slope.as_deref())?;
    Ok(OutputJacobian {
        hinge_moment: row(hinge),
        cn: row(cn),
        ca: row(ca),
        cm: row(cm),
        cl: row(cl),
        cd: row(cd),
        ch: row(ch),
        actuator_moment: row(actuator),
    })
}

/// The values the derivatives are formed at (hinge moment, C_N, C_A, C_M, C_L, C_D, C_H,
/// actuator moment): equal to the simulation's outputs (a check of the derivatives'
/// model against the one the FMU evaluates).
pub fn output_values(sim: &Simulation) -> Result<[f64; 8], DerivativeError> {
    Ok(outputs(sim, None)?.map(|d| d.re))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::simulation::{Inputs, SimulationSettings};
    use crate::coupling::stability::linearisation::tests::small_model;

    /// The derivatives' model of the outputs is the simulation's (values equal to 1e-12 at
    /// a state a few steps on, with the correction's lag states), and its α column equals a
    /// central difference of the simulation's outputs (step 1e-7 rad, the state held).
    #[test]
    fn values_are_the_simulations_and_alpha_column_against_central_differences() {
        let inputs = Inputs::new(2.51, 60e3, 1f64.to_radians());
        let model = std::sync::Arc::new(small_model(4));
        let mut sim = Simulation::with_model(model, SimulationSettings::default(), inputs).unwrap();
        sim.set_inputs(Inputs::new(2.51, 60e3, 1.5f64.to_radians()))
            .unwrap();
        for _ in 0..3 {
            sim.advance(1e-3).unwrap();
        }
        // the outputs re-evaluated at the state (after a step they are the last coupling
        // iterate's, within the coupling tolerance of the state's)
        let held = sim.inputs();
        sim.set_inputs(Inputs { q: 61e3, ..held }).unwrap();
        sim.set_inputs(held).unwrap();
        let o = sim.outputs();
        let c = &o.coefficients;
        let want = [
            o.hinge_moment,
            c.cn,
            c.ca,
            c.cm,
            c.cl,
            c.cd,
            c.ch,
            o.actuator_moment,
        ];
        let got = output_values(&sim).unwrap();
        for (a, b) in got.iter().zip(&want) {
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-12), "{a} vs {b}");
        }
        let j = output_jacobian(&mut sim).unwrap();
        let h = 1e-7;
        let at = |da: f64| {
            let mut s = sim.clone();
            let mut i = s.inputs();
            i.alpha += da;
            s.set_inputs(i).unwrap();
            s.outputs().coefficients.cn
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        let err = (j.cn[2] - fd).abs() / j.cn[2].abs();
        eprintln!(
            "dCN/dalpha {} vs central difference {fd}: {err:.2e}",
            j.cn[2]
        );
        assert!(err <= 1e-6);
    }
}
