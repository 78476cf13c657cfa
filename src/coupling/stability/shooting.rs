//! Free-play limit cycles as periodic orbits of the modal model, by shooting, with their
//! stability from the Floquet multipliers (`docs/freeplay.md`).
//!
//! The describing function ([`super::lco`]) keeps one harmonic of the dead-zone moment and
//! the linearised loads; near the linear flutter q the cycle is not sinusoidal and it
//! underestimates the amplitude. Here the cycle is the periodic solution of the nonlinear
//! modal equations themselves, marched by the same Newmark stepper as `aerofin simulate`
//! ([`ModalNewmark`], the contact crossings located inside the steps), so that the orbit
//! and the time history are solutions of the same discrete equations.
//!
//! **Period map.** The state z = [x; ẋ; x_lag] (the modal displacements and velocities and
//! the lag states of the lifting-surface correction) is marched over one period T in N
//! equal steps Δt = T/N, N = M ⌈max(`steps_per_period`, ⌈T/Δt_max⌉) / M⌉, from a
//! consistent acceleration: P(z, T), the composition of M segment maps P_i over T/M each
//! (the acceleration at a segment's end is consistent, so restarting a segment from it
//! changes nothing).
//!
//! **Multiple shooting** (Seydel, *Practical Bifurcation and Stability Analysis*, 3rd ed.,
//! §7.3; Nayfeh & Balachandran, *Applied Nonlinear Dynamics*, §5.5; Ascher, Mattheij &
//! Russell, *Numerical Solution of Boundary Value Problems for ODEs*, §4.3): find the segment
//! states z_0 … z_{M−1} and T with r_i = P_i(z_i, T) − z_{i+1 mod M} = 0 and the phase
//! condition pᵀ ẋ_0 = θ̇(0) = 0 (the orbit starts at an extremum of the pitch θ = pᵀ x).
//! Newton's method on the M m + 1 unknowns, with the block-bidiagonal Jacobian of the
//! segments' Jacobians Φ_i = ∂P_i/∂z_i, the −I of the next state and ∂r_i/∂T, all by
//! forward differences (m + 1 segment integrations each: one period's worth per unknown of
//! z, as for single shooting, M = 1). A segment's map is less nonlinear than a period's,
//! which widens the region from which Newton converges. The step is limited to a change of
//! T of `MAX_PERIOD_STEP` and halved until ‖r‖₂ falls (Dennis & Schnabel, *Numerical Methods
//! for Unconstrained Optimization*, §6.3: Newton's step is a descent direction of ‖r‖₂).
//! By default ([`Segments::SingleThenMultiple`]) single shooting is tried first and
//! multiple shooting only where it fails from a start: from the same seed the two may reach
//! different orbits (on the ATM spindle fin at 35.748 kPa two unstable ones 1.4 % apart,
//! docs/freeplay.md), and this way every orbit single shooting finds stays the answer.
//!
//! **Stability** (Floquet): the eigenvalues μ of the monodromy matrix Φ = Φ_{M−1} ⋯ Φ_0
//! (the Φ_i by central differences at the orbit). One of them is 1 (the shift along the
//! orbit of an autonomous system); the orbit is stable when every other |μ| < 1. The
//! multiplier closest to 1 is taken as the trivial one and reported separately, as the
//! check of the monodromy matrix.
//!
//! **Seed.** The stable cycle is reached by marching from a disturbed equilibrium (the
//! state of `aerofin simulate --perturb-velocity`) for `settle` seconds; over a further
//! window the guess of T is the mean spacing of the upward crossings of θ − δ through its
//! mid-range, the guess of z_0 the state at the largest θ − δ after the first crossing, and
//! the other segment states the march on from it. When Newton fails from the seed, it is
//! tried again from a march of 2 and then 3 × `settle` (a slow transient). A branch over q
//! is followed by natural continuation: each orbit is the Newton guess of the next q
//! ([`Seed::Orbit`]). (The describing function's cycle, the flutter mode of the fin on the
//! spring k_eff(A), was tried as a seed and did not converge even where it is 1.3 % from the
//! orbit: its period is 4 % short and its modes lack the orbit's phase lags; docs/freeplay.md.)
//!
//! **Energy** ([`Shooting::energy_balance`]). Multiplying the modal equations
//! ẍ + C ẋ + (Ω² − k_θ p pᵀ) x = Q − k_θ D(θ − δ) p (mass-normalised modes,
//! C = diag(2 ζ_s ω) + c_θ p pᵀ) by ẋ and integrating over one period T:
//! Δ(½ ẋᵀẋ + ½ xᵀ(Ω² − k_θ p pᵀ) x) = ∮ Q · dx + ∮ M_act dθ − ∮ Σ 2 ζ_s ω_k ẋ_k dx_k, with
//! M_act = −k_θ D(θ − δ) − c_θ θ̇ the actuator moment. On a periodic orbit the left side is
//! 0: the flow's net work over the cycle is what the damping dissipates (the actuator's
//! dead-zone spring is conservative, ∮ k_θ D dθ = 0), and with no damping it is 0 — the
//! cycle is where the aerodynamic work changes sign with amplitude (the energy argument of
//! the describing function: Lee, Price & Wong, *Prog. Aerosp. Sci.* 35, 1999). The
//! works are summed by the trapezoidal rule over the march's steps, the rule consistent
//! with the average-acceleration Newmark kinematics (Hughes, *The Finite Element Method*,
//! ch. 9: for a linear system the discrete energy balance is then exact), so the
//! residual measures the coupling tolerance, the orbit's closure and the contact
//! crossings inside the steps.

use crate::aerodynamics::gas::free_stream::{FlowCondition, FlowError, FreeStream};
use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use crate::coupling::equilibrium::{EquilibriumError, EquilibriumParams};
use crate::coupling::loads::correction::{ModalCorrection, RESULTANT_ROWS};
use crate::coupling::marching::modal::ModalNewmark;
use crate::coupling::marching::newmark::{modal_time_step, NewmarkParams, State, StepError};
use crate::coupling::model::aeroelastic::AeroelasticModel;
use crate::coupling::model::modal_terms::ModalTerms;
use crate::coupling::stability::linearisation::linearise;
use nalgebra::{Complex, DMatrix, DVector};
use std::fmt;

/// Settings of the shooting method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShootingParams {
    /// Fewest steps per period N (the step is also at most the marching Δt of
    /// [`modal_time_step`]). The Floquet multipliers need a finer step than the amplitude:
    /// on the ATM spindle fin at 53.6 kPa the trivial multiplier is 1.0117 at the marching
    /// Δt (245 steps), 0.990 at 490 and 0.9990 at 980 steps, while the amplitude moves by
    /// 0.04 % and 0.01 % (docs/freeplay.md).
    pub steps_per_period: usize,
    /// Relative tolerance of the coupling sub-iteration inside each step.
    pub coupling_tolerance: f64,
    /// Sub-iteration cap of each step.
    pub max_coupling_iterations: usize,
    /// Converged when ‖P(z, T) − z‖∞ ≤ `tolerance` ‖z‖∞.
    pub tolerance: f64,
    /// Newton iteration cap.
    pub max_iterations: usize,
    /// Forward-difference step of the monodromy matrix, relative to the largest value of
    /// each block (x, ẋ, lag states) of z, and of ∂P/∂T relative to T.
    pub perturbation: f64,
    /// Modal structural damping ratio ζ_s.
    pub structural_damping: f64,
    /// Static temperature T∞ \[K\] (None: the standard atmosphere at P∞).
    pub static_temperature: Option<f64>,
    /// Actuator command δ \[rad\].
    pub delta: f64,
    /// Marching time before the seed is taken \[s\].
    pub settle: f64,
    /// Initial modal velocity of mode 1 of the seed march \[1/s\].
    pub disturbance: f64,
    /// Single or multiple shooting (module docs).
    pub segments: Segments,
}

/// Single shooting, multiple shooting of M segments, or single shooting and, where it
/// fails from a start, multiple shooting from the same start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Segments {
    Single,
    Multiple(usize),
    SingleThenMultiple(usize),
}

impl Segments {
    /// The segment counts tried in turn.
    fn counts(self) -> Vec<usize> {
        match self {
            Segments::Single => vec![1],
            Segments::Multiple(m) => vec![m],
            Segments::SingleThenMultiple(m) if m > 1 => vec![1, m],
            Segments::SingleThenMultiple(_) => vec![1],
        }
    }

    /// The largest segment count.
    fn most(self) -> usize {
        self.counts().into_iter().max().unwrap_or(1)
    }
}

impl Default for ShootingParams {
    fn default() -> Self {
        Self {
            steps_per_period: 512,
            coupling_tolerance: 1e-10,
            max_coupling_iterations: 50,
            tolerance: 1e-8,
            max_iterations: 20,
            perturbation: 1e-6,
            structural_damping: 0.0,
            static_temperature: None,
            delta: 0.0,
            settle: 2.5,
            disturbance: 1.0,
            segments: Segments::SingleThenMultiple(8),
        }
    }
}

/// Why there is no periodic orbit.
#[derive(Clone, Debug, PartialEq)]
pub enum ShootingError {
    /// The fin has no free-play.
    NoFreeplay,
    /// A setting outside its range.
    Setting {
        name: &'static str,
        value: f64,
        range: &'static str,
    },
    Flow(FlowError),
    Equilibrium(EquilibriumError),
    /// The loads left their envelope during the seed march or a period.
    Aerodynamics(OutOfEnvelope),
    /// A time step failed at time `time` \[s\] of a period (or of the seed march).
    Step {
        time: f64,
        error: StepError,
    },
    /// The seed march found no oscillation of θ through the gap (the fin settled: no
    /// stable limit cycle at this q to start from).
    NoOscillation {
        q: f64,
    },
    /// Newton's method did not converge.
    NotConverged {
        q: f64,
        iterations: usize,
        residual: f64,
    },
    /// The shooting Jacobian was singular.
    Singular {
        q: f64,
    },
}

impl fmt::Display for ShootingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShootingError::NoFreeplay => write!(
                f,
                "shooting: the fin has no free-play (mount.kind = spindle with mount.freeplay > 0 is needed)"
            ),
            ShootingError::Setting { name, value, range } => {
                write!(f, "shooting: {name} = {value} is outside {range}")
            }
            ShootingError::Flow(e) => write!(f, "shooting: {e}"),
            ShootingError::Equilibrium(e) => write!(f, "shooting: {e}"),
            ShootingError::Aerodynamics(e) => write!(f, "shooting: {e}"),
            ShootingError::Step { time, error } => {
                write!(f, "shooting: at t = {time:.6e} s of the period: {error}")
            }
            ShootingError::NoOscillation { q } => write!(
                f,
                "shooting at q = {q:.1} Pa: the seed march settled without oscillating through the free-play (no stable limit cycle to start from)"
            ),
            ShootingError::NotConverged {
                q,
                iterations,
                residual,
            } => write!(
                f,
                "shooting at q = {q:.1} Pa: Newton did not converge in {iterations} iterations (relative residual {residual:.3e})"
            ),
            ShootingError::Singular { q } => {
                write!(f, "shooting at q = {q:.1} Pa: singular shooting Jacobian")
            }
        }
    }
}

impl std::error::Error for ShootingError {}

impl ShootingError {
    /// Whether Newton's method failed from its start (it did not converge, its Jacobian
    /// was singular, or it led to a state whose step failed): another start may succeed.
    pub fn is_newton_failure(&self) -> bool {
        matches!(
            self,
            ShootingError::NotConverged { .. }
                | ShootingError::Singular { .. }
                | ShootingError::Step { .. }
        )
    }
}

/// A periodic orbit of the modal model.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicOrbit {
    /// Dynamic pressure \[Pa\].
    pub q: f64,
    /// Period T \[s\].
    pub period: f64,
    /// Amplitude of the relative rotation, max |θ − δ| over the steps of the orbit \[rad\].
    pub amplitude: f64,
    /// Largest and smallest θ − δ over the orbit \[rad\] (equal and opposite for a
    /// symmetric cycle).
    pub max_rotation: f64,
    pub min_rotation: f64,
    /// The start z = [x; ẋ; x_lag] (θ̇ = 0 there).
    pub state: Vec<f64>,
    /// Floquet multipliers without the trivial one, by decreasing modulus.
    pub multipliers: Vec<Complex<f64>>,
    /// The multiplier taken as the trivial one (1 in exact arithmetic).
    pub trivial_multiplier: Complex<f64>,
    /// Every non-trivial |μ| < 1.
    pub stable: bool,
    /// Newton iterations and the final relative residual ‖P(z, T) − z‖∞ / ‖z‖∞.
    pub iterations: usize,
    pub residual: f64,
    /// Period integrations spent (seed march excluded) and steps per period.
    pub integrations: usize,
    pub steps_per_period: usize,
    /// Shooting segments M of the solve that converged (1: single shooting).
    pub segments: usize,
}

/// The energy balance of a periodic orbit over one period (module docs, **Energy**): the
/// work done on the fin by each force \[J per unit modal mass, i.e. the modal
/// coordinates' units squared per s²\], and the change of the fin's energy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleEnergy {
    /// ∮ Q · dx: the aerodynamic generalised forces (SE/LPT and the lifting-surface
    /// correction).
    pub aerodynamic: f64,
    /// Σ |Q · Δx| over the steps: the energy the flow exchanges with the fin within the
    /// cycle, in either direction (the scale of the balance).
    pub aerodynamic_exchanged: f64,
    /// ∮ M_act dθ, M_act = −k_θ D(θ − δ) − c_θ θ̇: the actuator (its spring alone does no
    /// work over a closed orbit; its damping dissipates).
    pub actuator: f64,
    /// The actuator's spring part alone, −∮ k_θ D(θ − δ) dθ.
    pub actuator_spring: f64,
    /// −∮ Σ 2 ζ_s ω_k ẋ_k dx_k: the structural damping.
    pub structural_damping: f64,
    /// Change over the period of the kinetic energy ½ ẋᵀẋ and the in-gap strain energy
    /// ½ xᵀ(Ω² − k_θ p pᵀ)x (0 on a closed orbit).
    pub energy_change: f64,
    /// aerodynamic + actuator + structural_damping − energy_change, relative to
    /// `aerodynamic_exchanged`.
    pub relative_residual: f64,
}

/// Seed marches tried (of `settle`, 2 `settle`, … seconds) before Newton's failure is
/// reported.
const SEED_ATTEMPTS: usize = 3;

/// Records Newton's failure `e` as the one to report, unless it is a step that failed at a
/// state Newton led to and Newton's own non-convergence is on record (that says more).
fn keep_failure(last: &mut Option<ShootingError>, e: ShootingError) {
    if !matches!(
        (&*last, &e),
        (
            Some(ShootingError::NotConverged { .. }),
            ShootingError::Step { .. }
        )
    ) {
        *last = Some(e);
    }
}

/// Largest change of the period in one Newton step, relative to the period.
const MAX_PERIOD_STEP: f64 = 0.05;

/// Most halvings of a Newton step.
const BACKTRACKS: usize = 6;

/// Length of the seed march's window after the settling time \[s\].
const SEED_WINDOW: f64 = 0.2;

/// Where Newton's method starts (module docs, **Seed**).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Seed<'s> {
    /// A march from the disturbed equilibrium (a stable, periodic cycle only).
    March,
    /// A state z = [x; ẋ; x_lag] and period \[s\], e.g. the orbit at a nearby q.
    Orbit { state: &'s [f64], period: f64 },
}

/// The shooting solver of one fin at (M, α).
pub struct Shooting<'a> {
    model: &'a AeroelasticModel,
    mach: f64,
    alpha: f64,
    correction: Option<&'a ModalCorrection>,
    params: ShootingParams,
    pitch: Vec<f64>,
    dt_max: f64,
}

/// The solver's set-up at one q: the free stream and the stepper.
struct AtQ {
    q: f64,
    fs: FreeStream,
    stepper: ModalNewmark,
    n: usize,
    lags: usize,
    /// Segments M of the current Newton solve, and the steps its maps have marched.
    segments: usize,
    steps: usize,
}

impl<'a> Shooting<'a> {
    /// The solver of `model` (a spindle with free-play) at Mach `mach`, incidence `alpha`
    /// \[rad\], with the lifting-surface correction at that Mach number if given.
    pub fn new(
        model: &'a AeroelasticModel,
        mach: f64,
        alpha: f64,
        correction: Option<&'a ModalCorrection>,
        params: ShootingParams,
    ) -> Result<Self, ShootingError> {
        let Some(mount) = model.mount.as_ref().filter(|m| m.actuator.has_freeplay()) else {
            return Err(ShootingError::NoFreeplay);
        };
        let checks: [(&'static str, f64, bool, &'static str); 6] = [
            (
                "steps_per_period",
                params.steps_per_period as f64,
                (8..=100_000).contains(&params.steps_per_period),
                "[8, 100000]",
            ),
            (
                "tolerance",
                params.tolerance,
                params.tolerance > 0.0 && params.tolerance < 1e-2,
                "(0, 1e-2)",
            ),
            (
                "perturbation",
                params.perturbation,
                params.perturbation > 0.0 && params.perturbation < 1e-2,
                "(0, 1e-2)",
            ),
            (
                "settle",
                params.settle,
                params.settle.is_finite() && params.settle >= 0.0 && params.settle <= 100.0,
                "[0, 100] s",
            ),
            (
                "max_iterations",
                params.max_iterations as f64,
                (1..=1000).contains(&params.max_iterations),
                "[1, 1000]",
            ),
            (
                "segments",
                params.segments.most() as f64,
                (1..=64).contains(&params.segments.most())
                    && params.segments.most() <= params.steps_per_period,
                "[1, 64] and at most steps_per_period",
            ),
        ];
        if let Some(&(name, value, _, range)) = checks.iter().find(|c| !c.2) {
            return Err(ShootingError::Setting { name, value, range });
        }
        Ok(Self {
            model,
            mach,
            alpha,
            correction,
            params,
            pitch: mount.pitch.clone(),
            dt_max: modal_time_step(model),
        })
    }

    fn at_q(&self, q: f64) -> Result<AtQ, ShootingError> {
        let p = &self.params;
        let fs = FreeStream::new(FlowCondition {
            mach: self.mach,
            dynamic_pressure: q,
            alpha: self.alpha,
            static_temperature: p.static_temperature,
        })
        .map_err(ShootingError::Flow)?;
        let ops = self.correction.map(|c| c.operators(&fs));
        let n = self.model.mode_count();
        let lin = linearise(
            self.model,
            &fs,
            ModalTerms {
                correction: ops.as_ref(),
                delta: p.delta,
                actuator_stiffness: None,
            },
            &vec![0.0; n],
            p.structural_damping,
            EquilibriumParams::default(),
        )
        .map_err(ShootingError::Equilibrium)?;
        let params = NewmarkParams {
            dt: self.dt_max,
            tolerance: p.coupling_tolerance,
            max_iterations: p.max_coupling_iterations,
            structural_damping: p.structural_damping,
        };
        let lags = ops.as_ref().map_or(0, |o| o.lag_state_len());
        let mut stepper = ModalNewmark::new(
            self.model,
            params,
            Some((&lin.equilibrium.k_aero, &lin.c_aero)),
        )
        .with_correction(ops);
        stepper.set_delta(p.delta);
        Ok(AtQ {
            q,
            fs,
            stepper,
            n,
            lags,
            segments: 1,
            steps: 0,
        })
    }

    /// θ − δ of a modal displacement.
    fn rotation(&self, x: &[f64]) -> f64 {
        self.pitch.iter().zip(x).map(|(p, x)| p * x).sum::<f64>() - self.params.delta
    }

    /// Steps of one of the `segments` segments of a period T.
    fn segment_steps(&self, period: f64, segments: usize) -> usize {
        let total = self
            .params
            .steps_per_period
            .max((period / self.dt_max).ceil() as usize);
        total.div_ceil(segments)
    }

    /// The segment map P_i(z, T): the march of z over T / `segments` into `out`; returns the
    /// largest and smallest θ − δ over its steps.
    fn segment_map(
        &self,
        s: &mut AtQ,
        z: &[f64],
        period: f64,
        state: &mut State,
        out: &mut [f64],
    ) -> Result<(f64, f64), ShootingError> {
        let n = s.n;
        let steps = self.segment_steps(period, s.segments);
        let dt = period / (steps * s.segments) as f64;
        s.stepper.set_dt(dt);
        state.u.copy_from_slice(&z[..n]);
        state.v.copy_from_slice(&z[n..2 * n]);
        state.lag.copy_from_slice(&z[2 * n..]);
        s.stepper
            .initial_acceleration(self.model, &s.fs, state)
            .map_err(ShootingError::Aerodynamics)?;
        let e0 = self.rotation(&state.u);
        let (mut hi, mut lo) = (e0, e0);
        for k in 0..steps {
            s.stepper
                .step(self.model, &s.fs, state)
                .map_err(|error| ShootingError::Step {
                    time: k as f64 * dt,
                    error,
                })?;
            let e = self.rotation(&state.u);
            hi = hi.max(e);
            lo = lo.min(e);
        }
        out[..n].copy_from_slice(&state.u);
        out[n..2 * n].copy_from_slice(&state.v);
        out[2 * n..].copy_from_slice(&state.lag);
        s.steps += steps;
        Ok((hi, lo))
    }

    /// Every segment map, P_i(z_i, T) for the states `zs` = [z_0; …; z_{M−1}], into `out`;
    /// the largest and smallest θ − δ over the period.
    fn segment_maps(
        &self,
        s: &mut AtQ,
        zs: &[f64],
        period: f64,
        state: &mut State,
        out: &mut [f64],
    ) -> Result<(f64, f64), ShootingError> {
        let m = 2 * s.n + s.lags;
        let (mut hi, mut lo) = (f64::NEG_INFINITY, f64::INFINITY);
        for (z, o) in zs.chunks_exact(m).zip(out.chunks_exact_mut(m)) {
            let (h, l) = self.segment_map(s, z, period, state, o)?;
            hi = hi.max(h);
            lo = lo.min(l);
        }
        Ok((hi, lo))
    }

    /// The segment states [z_0; …; z_{M−1}] of a trajectory from z_0: each the march of the
    /// last over T / M.
    fn along(&self, s: &mut AtQ, z0: &[f64], period: f64) -> Result<Vec<f64>, ShootingError> {
        let m = 2 * s.n + s.lags;
        let mut zs = vec![0.0; m * s.segments];
        zs[..m].copy_from_slice(z0);
        let mut state = State::with_lags(s.n, s.lags);
        for i in 1..s.segments {
            let (done, rest) = zs.split_at_mut(i * m);
            self.segment_map(s, &done[(i - 1) * m..], period, &mut state, &mut rest[..m])?;
        }
        Ok(zs)
    }

    /// The seed (z, T) of the stable cycle at q by marching (module docs).
    fn seed(&self, s: &mut AtQ, settle: f64) -> Result<(Vec<f64>, f64), ShootingError> {
        let (n, lags) = (s.n, s.lags);
        let dt = self.dt_max;
        s.stepper.set_dt(dt);
        let mut state = State::with_lags(n, lags);
        state.v[0] = self.params.disturbance;
        s.stepper
            .initial_acceleration(self.model, &s.fs, &mut state)
            .map_err(ShootingError::Aerodynamics)?;
        let settle = (settle / dt).ceil() as usize;
        let g = self
            .model
            .mount
            .as_ref()
            .map_or(0.0, |m| m.actuator.freeplay);
        let mut step = |state: &mut State, k: usize| {
            s.stepper
                .step(self.model, &s.fs, state)
                .map(|_| ())
                .map_err(|error| ShootingError::Step {
                    time: k as f64 * dt,
                    error,
                })
        };
        for k in 0..settle {
            step(&mut state, k)?;
        }
        // θ − δ over a window: the period is the mean spacing of its upward crossings of the
        // mid-range, the start the step of the largest θ − δ after the first of them
        let at_settle = state.clone();
        let window = (SEED_WINDOW / dt).ceil() as usize;
        let mut e = Vec::with_capacity(window);
        for k in settle..settle + window {
            step(&mut state, k)?;
            e.push(self.rotation(&state.u));
        }
        let (hi, lo) = e
            .iter()
            .fold((f64::NEG_INFINITY, f64::INFINITY), |(h, l), &x| {
                (h.max(x), l.min(x))
            });
        let mid = 0.5 * (hi + lo);
        let up: Vec<usize> = (1..e.len())
            .filter(|&k| e[k - 1] < mid && e[k] >= mid)
            .collect();
        if hi - lo <= 2.0 * g || up.len() < 3 {
            return Err(ShootingError::NoOscillation { q: s.q });
        }
        let period = (up[up.len() - 1] - up[0]) as f64 * dt / (up.len() - 1) as f64;
        let peak = (up[0]..up[1])
            .max_by(|&a, &b| e[a].total_cmp(&e[b]))
            .unwrap_or(up[0]);
        state = at_settle;
        for k in 0..=peak {
            step(&mut state, settle + k)?;
        }
        let mut z = Vec::with_capacity(2 * n + lags);
        z.extend(&state.u);
        z.extend(&state.v);
        z.extend(&state.lag);
        Ok((z, period))
    }

    /// The periodic orbit at q from `seed`. From [`Seed::March`], when Newton fails, from a
    /// longer march (the cycle may still be settling).
    pub fn orbit_at(&self, q: f64, seed: Seed) -> Result<PeriodicOrbit, ShootingError> {
        let mut s = self.at_q(q)?;
        match seed {
            Seed::Orbit { state, period } => {
                if state.len() != 2 * s.n + s.lags || !(period.is_finite() && period > 0.0) {
                    return Err(ShootingError::Setting {
                        name: "seed orbit",
                        value: period,
                        range: "a state of 2 n + lag states and a period > 0 s",
                    });
                }
                self.solve(&mut s, state, period)
            }
            Seed::March => {
                let mut last = None;
                for attempt in 1..=SEED_ATTEMPTS {
                    let (z, period) = self.seed(&mut s, self.params.settle * attempt as f64)?;
                    match self.solve(&mut s, &z, period) {
                        Ok(o) => return Ok(o),
                        Err(e) if e.is_newton_failure() => keep_failure(&mut last, e),
                        Err(e) => return Err(e),
                    }
                }
                Err(last.unwrap_or(ShootingError::NoOscillation { q }))
            }
        }
    }

    /// Newton's method from (z_0, T): single shooting, and where it fails, multiple
    /// shooting of `segments` from the same start (module docs).
    fn solve(&self, s: &mut AtQ, z0: &[f64], period: f64) -> Result<PeriodicOrbit, ShootingError> {
        let mut last = None;
        for segments in self.params.segments.counts() {
            s.segments = segments;
            let result = self
                .along(s, z0, period)
                .and_then(|zs| self.newton(s, zs, period));
            match result {
                Ok(o) => return Ok(o),
                Err(e) if e.is_newton_failure() => keep_failure(&mut last, e),
                Err(e) => return Err(e),
            }
        }
        Err(last.unwrap_or(ShootingError::NoOscillation { q: s.q }))
    }

    /// The energy balance of `orbit` over one period (module docs, **Energy**): one more
    /// march of the period in the orbit's steps, with the loads evaluated at each step's
    /// end.
    pub fn energy_balance(&self, orbit: &PeriodicOrbit) -> Result<CycleEnergy, ShootingError> {
        let mut s = self.at_q(orbit.q)?;
        let (n, lags) = (s.n, s.lags);
        if orbit.state.len() != 2 * n + lags {
            return Err(ShootingError::Setting {
                name: "orbit state length",
                value: orbit.state.len() as f64,
                range: "2 n + lag states of this fin",
            });
        }
        let Some(mount) = self.model.mount.as_ref() else {
            return Err(ShootingError::NoFreeplay);
        };
        let delta = self.params.delta;
        let zeta = self.params.structural_damping;
        let omega = self.model.omega();
        let k_theta = mount.actuator.stiffness;
        let ops = self.correction.map(|c| c.operators(&s.fs));
        let mut ws = self.model.workspace::<f64>();
        let mut correction = vec![0.0; n + RESULTANT_ROWS];
        let mut state = State::with_lags(n, lags);
        state.u.copy_from_slice(&orbit.state[..n]);
        state.v.copy_from_slice(&orbit.state[n..2 * n]);
        state.lag.copy_from_slice(&orbit.state[2 * n..]);
        let steps = orbit.steps_per_period;
        s.stepper.set_dt(orbit.period / steps as f64);
        s.stepper
            .initial_acceleration(self.model, &s.fs, &mut state)
            .map_err(ShootingError::Aerodynamics)?;
        // the forces at a state: Q (n), structural damping (n), θ, M_act, −k_θ D
        let mut forces = |state: &State, q: &mut [f64], d: &mut [f64]| {
            self.model
                .modal_loads(&s.fs, &state.u, &state.v, &mut ws)
                .map_err(ShootingError::Aerodynamics)?;
            q.copy_from_slice(&ws.q);
            if let Some(ops) = &ops {
                ops.force(&state.u, &state.v, &state.a, &state.lag, &mut correction);
                for (q, c) in q.iter_mut().zip(&correction) {
                    *q += c;
                }
            }
            for ((d, w), v) in d.iter_mut().zip(omega).zip(&state.v) {
                *d = -2.0 * zeta * w * v;
            }
            let theta = self.model.pitch_of(&state.u);
            let rate = self.model.pitch_of(&state.v);
            let spring = -k_theta * mount.actuator.deflection(theta - delta);
            Ok::<_, ShootingError>((theta, mount.moment(theta, rate, delta), spring))
        };
        let energy = |state: &State| {
            let theta = self.model.pitch_of(&state.u);
            0.5 * state.v.iter().map(|v| v * v).sum::<f64>()
                + 0.5
                    * omega
                        .iter()
                        .zip(&state.u)
                        .map(|(w, x)| w * w * x * x)
                        .sum::<f64>()
                - 0.5 * k_theta * theta * theta
        };
        let e0 = energy(&state);
        let (mut q0, mut d0) = (vec![0.0; n], vec![0.0; n]);
        let (mut q1, mut d1) = (vec![0.0; n], vec![0.0; n]);
        let (mut theta0, mut m0, mut spring0) = forces(&state, &mut q0, &mut d0)?;
        let mut x0 = state.u.clone();
        let mut e = CycleEnergy {
            aerodynamic: 0.0,
            aerodynamic_exchanged: 0.0,
            actuator: 0.0,
            actuator_spring: 0.0,
            structural_damping: 0.0,
            energy_change: 0.0,
            relative_residual: 0.0,
        };
        for k in 0..steps {
            s.stepper
                .step(self.model, &s.fs, &mut state)
                .map_err(|error| ShootingError::Step {
                    time: k as f64 * orbit.period / steps as f64,
                    error,
                })?;
            let (theta1, m1, spring1) = forces(&state, &mut q1, &mut d1)?;
            let mut aero = 0.0;
            for i in 0..n {
                let dx = state.u[i] - x0[i];
                aero += 0.5 * (q0[i] + q1[i]) * dx;
                e.structural_damping += 0.5 * (d0[i] + d1[i]) * dx;
            }
            e.aerodynamic += aero;
            e.aerodynamic_exchanged += aero.abs();
            e.actuator += 0.5 * (m0 + m1) * (theta1 - theta0);
            e.actuator_spring += 0.5 * (spring0 + spring1) * (theta1 - theta0);
            (theta0, m0, spring0) = (theta1, m1, spring1);
            std::mem::swap(&mut q0, &mut q1);
            std::mem::swap(&mut d0, &mut d1);
            x0.copy_from_slice(&state.u);
        }
        e.energy_change = energy(&state) - e0;
        e.relative_residual = (e.aerodynamic + e.actuator + e.structural_damping - e.energy_change)
            / e.aerodynamic_exchanged.max(f64::MIN_POSITIVE);
        Ok(e)
    }

    /// Newton's method from the segment states `zs` = [z_0; …; z_{M−1}] and T (module
    /// docs).
    fn newton(
        &self,
        s: &mut AtQ,
        mut zs: Vec<f64>,
        mut period: f64,
    ) -> Result<PeriodicOrbit, ShootingError> {
        let q = s.q;
        let (n, lags) = (s.n, s.lags);
        let m = 2 * n + lags;
        let segments = s.segments;
        let size = segments * m + 1;
        let mut state = State::with_lags(n, lags);
        let mut pz = vec![0.0; segments * m];
        let mut trial_pz = vec![0.0; segments * m];
        let mut pzh = vec![0.0; m];
        let mut pzm = vec![0.0; m];
        let mut jac = DMatrix::<f64>::zeros(size, size);
        let mut phis = vec![DMatrix::<f64>::zeros(m, m); segments];
        let mut rhs = DVector::<f64>::zeros(size);
        let mut zh = vec![0.0; m];
        let p = self.params;
        let block_scale = |z: &[f64]| -> [f64; 3] {
            let inf = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            [inf(&z[..n]), inf(&z[n..2 * n]), inf(&z[2 * n..])]
        };
        // r_i = P_i(z_i, T) − z_{i+1 mod M} into `r`; returns the relative residual
        // max ‖r_i‖∞ / max ‖z_i‖∞ and ‖r‖₂, the line search's merit (Newton's step is a
        // descent direction of it)
        let residuals = |zs: &[f64], pz: &[f64], r: &mut [f64]| -> (f64, f64) {
            for i in 0..segments {
                let next = (i + 1) % segments;
                for k in 0..m {
                    r[i * m + k] = pz[i * m + k] - zs[next * m + k];
                }
            }
            let scale = zs.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            let worst = r.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            (worst / scale, r.iter().map(|x| x * x).sum::<f64>().sqrt())
        };
        let mut r = vec![0.0; segments * m];
        let mut trial_r = vec![0.0; segments * m];
        let mut range = self.segment_maps(s, &zs, period, &mut state, &mut pz)?;
        let (mut residual, mut merit) = residuals(&zs, &pz, &mut r);
        let mut trial = vec![0.0; segments * m];
        for iteration in 1..=p.max_iterations {
            // each segment's Jacobian Φ_i by differences: forward for the Newton steps,
            // central at the orbit for the Floquet multipliers
            let converged = residual <= p.tolerance;
            for (i, phi) in phis.iter_mut().enumerate() {
                let z = &zs[i * m..(i + 1) * m];
                let blocks = block_scale(z);
                for j in 0..m {
                    let b = if j < n {
                        0
                    } else if j < 2 * n {
                        1
                    } else {
                        2
                    };
                    let h = p.perturbation * blocks[b].max(f64::MIN_POSITIVE.sqrt());
                    zh.copy_from_slice(z);
                    zh[j] += h;
                    self.segment_map(s, &zh, period, &mut state, &mut pzh)?;
                    if converged {
                        zh[j] = z[j] - h;
                        self.segment_map(s, &zh, period, &mut state, &mut pzm)?;
                        for k in 0..m {
                            phi[(k, j)] = (pzh[k] - pzm[k]) / (2.0 * h);
                        }
                    } else {
                        for k in 0..m {
                            phi[(k, j)] = (pzh[k] - pz[i * m + k]) / h;
                        }
                    }
                }
            }
            if converged {
                // the monodromy matrix Φ = Φ_{M−1} ⋯ Φ_0
                let phi = phis
                    .iter()
                    .skip(1)
                    .fold(phis[0].clone(), |acc, phi_i| phi_i * acc);
                return Ok(self.finish(
                    s,
                    zs[..m].to_vec(),
                    period,
                    &phi,
                    range,
                    iteration - 1,
                    residual,
                ));
            }
            let ht = p.perturbation * period;
            jac.fill(0.0);
            for (i, phi) in phis.iter().enumerate() {
                let z = &zs[i * m..(i + 1) * m];
                self.segment_map(s, z, period + ht, &mut state, &mut pzh)?;
                let next = (i + 1) % segments;
                for k in 0..m {
                    let row = i * m + k;
                    for j in 0..m {
                        jac[(row, i * m + j)] = phi[(k, j)];
                    }
                    jac[(row, next * m + k)] -= 1.0;
                    jac[(row, size - 1)] = (pzh[k] - pz[row]) / ht;
                    rhs[row] = -r[row];
                }
            }
            for (k, pk) in self.pitch.iter().enumerate() {
                jac[(size - 1, n + k)] = *pk;
            }
            rhs[size - 1] = -self
                .pitch
                .iter()
                .zip(&zs[n..2 * n])
                .map(|(p, v)| p * v)
                .sum::<f64>();
            let Some(step) = jac.clone().lu().solve(&rhs) else {
                return Err(ShootingError::Singular { q });
            };
            // backtracking: halve the step until ‖r‖₂ falls (Dennis & Schnabel, *Numerical
            // Methods for Unconstrained Optimization*, §6.3), from a step whose change of the
            // period is at most MAX_PERIOD_STEP (a longer one may jump to another orbit)
            let mut lambda = (MAX_PERIOD_STEP * period / step[size - 1].abs()).min(1.0);
            let mut accepted = false;
            for _ in 0..=BACKTRACKS {
                for ((t, z), d) in trial.iter_mut().zip(&zs).zip(step.iter()) {
                    *t = z + lambda * d;
                }
                let t_period = period + lambda * step[size - 1];
                if t_period.is_finite() && t_period > 0.0 {
                    if let Ok(rg) =
                        self.segment_maps(s, &trial, t_period, &mut state, &mut trial_pz)
                    {
                        let (res, trial_merit) = residuals(&trial, &trial_pz, &mut trial_r);
                        if trial_merit < merit {
                            merit = trial_merit;
                            zs.copy_from_slice(&trial);
                            pz.copy_from_slice(&trial_pz);
                            r.copy_from_slice(&trial_r);
                            period = t_period;
                            residual = res;
                            range = rg;
                            accepted = true;
                            break;
                        }
                    }
                }
                lambda *= 0.5;
            }
            if !accepted {
                return Err(ShootingError::NotConverged {
                    q,
                    iterations: iteration,
                    residual,
                });
            }
        }
        Err(ShootingError::NotConverged {
            q,
            iterations: p.max_iterations,
            residual,
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        s: &AtQ,
        z: Vec<f64>,
        period: f64,
        phi: &DMatrix<f64>,
        (hi, lo): (f64, f64),
        iterations: usize,
        residual: f64,
    ) -> PeriodicOrbit {
        let mut mu: Vec<Complex<f64>> = phi.complex_eigenvalues().iter().copied().collect();
        let trivial = (0..mu.len())
            .min_by(|&a, &b| {
                (mu[a] - Complex::new(1.0, 0.0))
                    .norm()
                    .total_cmp(&(mu[b] - Complex::new(1.0, 0.0)).norm())
            })
            .map(|i| mu.remove(i))
            .unwrap_or(Complex::new(1.0, 0.0));
        mu.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        let stable = mu.iter().all(|m| m.norm() < 1.0);
        let steps_per_period = self.segment_steps(period, s.segments) * s.segments;
        PeriodicOrbit {
            q: s.q,
            period,
            amplitude: hi.abs().max(lo.abs()),
            max_rotation: hi,
            min_rotation: lo,
            state: z,
            multipliers: mu,
            trivial_multiplier: trivial,
            stable,
            iterations,
            residual,
            integrations: s.steps.div_ceil(steps_per_period),
            steps_per_period,
            segments: s.segments,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aerodynamics::loads::AeroSettings;
    use crate::geometry::Fin;

    const MACH: f64 = 2.51;

    fn spindle_fin(freeplay: f64) -> Fin {
        let text = include_str!("../../../examples/fins/atm_spindle.json")
            .replace("\"freeplay\": 0.005", &format!("\"freeplay\": {freeplay}"));
        Fin::from_json(&text).unwrap()
    }

    /// Typed errors: a fin without free-play, and settings outside their ranges.
    #[test]
    fn errors_name_the_problem() {
        let mut def = *spindle_fin(0.0).definition();
        def.mesh.chordwise = 6;
        def.mesh.spanwise = 8;
        let model =
            AeroelasticModel::new(&Fin::new(def).unwrap(), AeroSettings::default()).unwrap();
        let e = Shooting::new(&model, MACH, 0.0, None, ShootingParams::default()).err();
        assert_eq!(e, Some(ShootingError::NoFreeplay));
        def.mount.freeplay = Some(0.005);
        let model =
            AeroelasticModel::new(&Fin::new(def).unwrap(), AeroSettings::default()).unwrap();
        let params = ShootingParams {
            steps_per_period: 2,
            ..ShootingParams::default()
        };
        let e = Shooting::new(&model, MACH, 0.0, None, params)
            .err()
            .unwrap();
        assert!(e.to_string().contains("steps_per_period = 2"), "{e}");
        for segments in [Segments::Multiple(0), Segments::SingleThenMultiple(65)] {
            let params = ShootingParams {
                segments,
                ..ShootingParams::default()
            };
            let e = Shooting::new(&model, MACH, 0.0, None, params)
                .err()
                .unwrap();
            assert!(e.to_string().contains("segments"), "{e}");
        }
    }
}
