//! Newmark-β time marching with strong (sub-iterated) fluid–structure coupling
//! (physics.md §5; the dissertation §4.4, eqs. 4.60–4.71; Newmark, J. Eng. Mech. Div. ASCE
//! 85, 1959).
//!
//! Average acceleration (γ_N = 1/2, β_N = 1/4: unconditionally stable, no numerical
//! damping, period error ΔT/T ≈ (ωΔt)²/12):
//!
//! u⁺ = ũ + β Δt² a⁺,  ũ = u + Δt v + (½ − β) Δt² a;   v⁺ = ṽ + γ Δt a⁺,  ṽ = v + (1 − γ) Δt a.
//!//!
//! This module holds the scheme: its parameters, the state, the kinematics, the step
//! errors and the default time steps. The steppers are [`crate::coupling::marching::modal`]
//! (modal coordinates, quasi-Newton sub-iteration) and
//! [`crate::coupling::marching::full_order`] (all free DOF); both split their steps at
//! free-play contacts ([`crate::coupling::marching::contact_events`]).

use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use crate::coupling::model::aeroelastic::AeroelasticModel;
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

    /// Makes `self` equal to `other`, reusing its buffers (no allocation when they hold
    /// `other`'s lengths already).
    pub fn copy_from(&mut self, other: &State) {
        self.u.clone_from(&other.u);
        self.v.clone_from(&other.v);
        self.a.clone_from(&other.a);
        self.lag.clone_from(&other.lag);
    }
}

/// Newmark kinematics of one coordinate: (u⁺, v⁺) from (u, v, a) and the new acceleration,
/// u⁺ = u + Δt v + (½ − β) Δt² a + β Δt² a⁺,  v⁺ = v + (1 − γ) Δt a + γ Δt a⁺.
#[inline]
pub(super) fn kinematics(dt: f64, u: f64, v: f64, a: f64, a_new: f64) -> (f64, f64) {
    let (g, b) = (GAMMA_N, BETA_N);
    (
        u + dt * v + (0.5 - b) * dt * dt * a + b * dt * dt * a_new,
        v + (1.0 - g) * dt * a + g * dt * a_new,
    )
}
