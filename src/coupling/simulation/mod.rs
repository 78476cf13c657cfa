//! The time-domain simulation of one fin: the safe Rust API under the FMU and the
//! command-line tool.
//!
//! A [`Simulation`] owns the (shared, immutable) aeroelastic model, the flight condition,
//! the state of the chosen formulation and its stepper. [`Simulation::advance`] sub-steps
//! the formulation at the internal Δt over a communication interval and is transactional:
//! on error the simulation is exactly as before the call. The flutter point follows the
//! flight ([`crate::coupling::stability::flutter_tracking`]); the ZW margin and the smallest
//! damping ratio are the expansion about their last linearisation, and the limit cycle is
//! that linearisation's ([`flutter_outputs`]). The modal stepper's Newton matrix is
//! re-formed when the inputs move by more than [`FLUTTER_MACH_TOLERANCE`] /
//! [`FLUTTER_ALPHA_TOLERANCE_RAD`] / [`STABILITY_Q_TOLERANCE`].

pub mod flutter_outputs;
pub mod output_derivatives;
mod snapshot;
pub mod state_space;

use crate::aerodynamics::gas::free_stream::{
    lowest_dynamic_pressure, FlowCondition, FlowError, FreeStream,
};
use crate::aerodynamics::loads::{AeroSettings, Coefficients, Resultants};
use crate::coupling::equilibrium::{
    full_equilibrium, modal_coordinates, modal_equilibrium, EquilibriumError, EquilibriumParams,
};
use crate::coupling::loads::correction::{CorrectionError, CorrectionOperators, ModalCorrection};
use crate::coupling::loads::cubic_loads::CubicLoads;
use crate::coupling::loads::mach_stations::MachStations;
use crate::coupling::marching::full_order::FullNewmark;
use crate::coupling::marching::lti::LtiStepper;
use crate::coupling::marching::modal::{LoadEvaluations, ModalNewmark};
use crate::coupling::marching::newmark::{
    default_time_step, modal_time_step, NewmarkParams, State, StepError,
};
use crate::coupling::model::aeroelastic::AeroelasticModel;
use crate::coupling::model::modal_terms::ModalTerms;
use crate::coupling::scratch::Scratch;
use crate::coupling::stability::flutter::FlutterLocation;
use crate::coupling::stability::flutter_tracking::FlutterTracker;
use crate::coupling::stability::lco::LcoError;
use crate::coupling::stability::linearisation::{linearise, StabilityError};
use crate::geometry::Fin;
use crate::structure::modes::ModesError;
use flutter_outputs::StabilityPoint;
use std::fmt;
use std::sync::Arc;

/// Mach-number change that triggers new Jacobians of the modal stepper's Newton matrix.
pub const FLUTTER_MACH_TOLERANCE: f64 = 0.01;
/// The same for the incidence \[rad\] (0.5°).
pub const FLUTTER_ALPHA_TOLERANCE_RAD: f64 = 8.726_646_259_971_648e-3;
/// Dynamic-pressure range of the flutter search \[Pa\].
pub const FLUTTER_Q_MAX: f64 = 500e3;

/// Time-domain formulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Formulation {
    /// Nonlinear, modal coordinates (default).
    #[default]
    Modal,
    /// Nonlinear, all free DOF.
    FullOrder,
    /// Linearised about the static equilibrium, exact discretisation.
    Linearised,
}

/// The SE/LPT loads of the modal formulation's sub-iteration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum LoadModel {
    /// Evaluated exactly at every sub-iteration (default).
    #[default]
    Exact,
    /// The reduced-order cubic model of [`crate::coupling::loads::cubic_loads`], fitted about the static
    /// equilibrium of a flight condition (Mach, q, α) with its measured error within
    /// `tolerance` (relative to the largest loads in its trust region), the exact loads
    /// outside the trust region. A fit costs [`fit_evaluations`] exact evaluations and up
    /// to [`crate::coupling::loads::cubic_loads::RADIUS_TRIALS`] least-squares solves (0.1–0.4 s for 6
    /// modes). The model is fitted when the simulation is built (its cost is part of the
    /// set-up) and, after a new Mach, q or α (which drops it; the actuator command δ does
    /// not), once the sub-iteration has spent one fit's worth of exact evaluations at the
    /// new condition (a held condition: after ~0.2 s of simulated time; a condition that
    /// changes every communication step is never fitted again and costs nothing extra), so
    /// that fitting never costs more than it could have saved.
    Cubic { tolerance: f64 },
}

/// Settings of a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationSettings {
    pub formulation: Formulation,
    pub aero: AeroSettings,
    /// Modal structural damping ratio ζ_s.
    pub structural_damping: f64,
    /// Internal time step \[s\]; 0: T_min/π².
    pub dt: f64,
    pub coupling_tolerance: f64,
    pub max_coupling_iterations: usize,
    /// Start at the static equilibrium (true) or undeformed.
    pub start_at_equilibrium: bool,
    /// Static temperature \[K\]; None: standard atmosphere.
    pub static_temperature: Option<f64>,
    /// Initial modal velocity disturbance [1/s] of mode `perturb_mode` (1-based).
    pub initial_modal_velocity: f64,
    pub perturb_mode: usize,
    /// The loads of the modal sub-iteration (ignored by the other formulations).
    pub load_model: LoadModel,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        Self {
            formulation: Formulation::Modal,
            aero: AeroSettings::default(),
            structural_damping: 0.0,
            dt: 0.0,
            coupling_tolerance: 1e-10,
            max_coupling_iterations: 50,
            start_at_equilibrium: true,
            static_temperature: None,
            initial_modal_velocity: 0.0,
            perturb_mode: 1,
            load_model: LoadModel::Exact,
        }
    }
}

/// The inputs: flight condition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inputs {
    pub mach: f64,
    /// Dynamic pressure \[Pa\].
    pub q: f64,
    /// Incidence \[rad\].
    pub alpha: f64,
    /// Commanded fin deflection δ \[rad\] (the actuator's command of a spindle-mounted fin;
    /// ignored by a clamped one).
    pub delta: f64,
}

impl Inputs {
    /// A flight condition without actuator command (δ = 0).
    pub fn new(mach: f64, q: f64, alpha: f64) -> Self {
        Self {
            mach,
            q,
            alpha,
            delta: 0.0,
        }
    }
}

/// Flutter outputs at the current Mach number and incidence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlutterOutputs {
    /// 1 − q/q_F (1 when no flutter below [`FLUTTER_Q_MAX`]).
    pub margin: f64,
    /// q_F \[Pa\] (0 when none found). When a mode is unstable already at the lowest q the
    /// search resolves (`location` [`FlutterLocation::AtOrBelowLowest`]), that q,
    /// [`lowest_dynamic_pressure`] (P∞ = 0.3734 Pa, 86 km): the flutter point is at or
    /// below it, and `margin` = 1 − q/q_F is an upper bound of the margin.
    pub q_flutter: f64,
    /// How q_F was found (None when none was).
    pub location: Option<FlutterLocation>,
    pub frequency_hz: f64,
    /// Normalised ZW margin of the coupling pair at the current q.
    pub zw_margin: f64,
    /// Smallest aeroelastic damping ratio at the current q.
    pub min_damping_ratio: f64,
    /// Free-play limit-cycle amplitude of the fin rotation at the current inputs \[rad\]
    /// (describing function; the largest stable one, 0 when none or without free-play).
    pub lco_amplitude: f64,
}

/// Everything a user reads at a communication point.
#[derive(Clone, Debug, PartialEq)]
pub struct Outputs {
    pub time: f64,
    pub tip_deflection: f64,
    pub tip_le_deflection: f64,
    pub tip_te_deflection: f64,
    pub tip_twist: f64,
    pub hinge_moment: f64,
    pub coefficients: Coefficients,
    /// Pitch θ of a spindle-mounted fin \[rad\] (0 when clamped).
    pub fin_rotation: f64,
    /// Actuator moment on the fin −k_θ D(θ − δ) − c_θ θ̇ [N·m] (0 when clamped).
    pub actuator_moment: f64,
    /// Modal coordinates.
    pub x: Vec<f64>,
}

impl Outputs {
    /// Whether every output value (scalars and modal coordinates) is finite.
    pub fn is_finite(&self) -> bool {
        let c = &self.coefficients;
        [
            self.tip_deflection,
            self.tip_le_deflection,
            self.tip_te_deflection,
            self.tip_twist,
            self.hinge_moment,
            self.fin_rotation,
            self.actuator_moment,
            c.cn,
            c.ca,
            c.cm,
            c.cl,
            c.cd,
            c.ch,
        ]
        .iter()
        .chain(&self.x)
        .all(|v| v.is_finite())
    }
}

/// Why a simulation could not be built or advanced.
#[derive(Clone, Debug, PartialEq)]
pub enum SimulationError {
    Flow(FlowError),
    Modes(ModesError),
    Equilibrium(EquilibriumError),
    Step {
        time: f64,
        error: StepError,
    },
    Stability(StabilityError),
    /// The lifting-surface correction could not be built.
    Correction(CorrectionError),
    /// The free-play limit-cycle analysis failed.
    Lco(LcoError),
    /// New inputs would give outputs that are not all finite (at the current state).
    NonFiniteOutputs {
        time: f64,
    },
    /// A setting outside its range: name, value, allowed range.
    Setting {
        name: &'static str,
        value: f64,
        range: &'static str,
    },
}

impl fmt::Display for SimulationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimulationError::Flow(e) => write!(f, "{e}"),
            SimulationError::Modes(e) => write!(f, "{e}"),
            SimulationError::Equilibrium(e) => write!(f, "{e}"),
            SimulationError::Step { time, error } => write!(f, "at t = {time} s: {error}"),
            SimulationError::Stability(e) => write!(f, "{e}"),
            SimulationError::Correction(e) => write!(f, "{e}"),
            SimulationError::Lco(e) => write!(f, "{e}"),
            SimulationError::NonFiniteOutputs { time } => write!(
                f,
                "at t = {time} s the outputs at this flight condition would not be finite"
            ),
            SimulationError::Setting { name, value, range } => {
                write!(f, "{name} = {value} is outside {range}")
            }
        }
    }
}

impl std::error::Error for SimulationError {}

/// One per simulation, on the per-step path: the modal variant stays inline.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
enum Stepper {
    Modal(ModalNewmark),
    Full(Box<FullNewmark>),
    Linear(LtiStepper),
}

impl Stepper {
    /// Makes `self` a copy of `other`; without allocation for two modal steppers of the
    /// same simulation ([`ModalNewmark::copy_from`]).
    fn copy_from(&mut self, other: &Stepper) {
        if let (Stepper::Modal(a), Stepper::Modal(b)) = (&mut *self, other) {
            a.copy_from(b);
        } else {
            *self = other.clone();
        }
    }
}

/// A running simulation.
#[derive(Clone, Debug)]
pub struct Simulation {
    model: Arc<AeroelasticModel>,
    settings: SimulationSettings,
    dt: f64,
    time: f64,
    inputs: Inputs,
    fs: FreeStream,
    /// Modal (or full-order) state.
    state: State,
    stepper: Stepper,
    resultants: Resultants<f64>,
    /// The flutter point followed through the flight ([`crate::coupling::stability::flutter_tracking`]).
    flutter: FlutterTracker,
    /// Inputs at which the stepper's Jacobians were formed.
    stepper_inputs: Inputs,
    /// The last linearisation for the ZW margin, the damping and the limit cycle, and its
    /// expansion.
    stability: Option<StabilityPoint>,
    /// The lifting-surface correction at the current Mach number (None with strip
    /// aerodynamics), interpolated from `stations` whenever Mach changes.
    correction: Option<Arc<ModalCorrection>>,
    /// The correction at Mach stations ([`crate::coupling::loads::mach_stations`]), anchored at the Mach
    /// number the simulation was built at.
    stations: Option<MachStations>,
    /// When to fit the reduced-order load model, and what was fitted.
    reduced: ReducedLoads,
    /// Scratch of the transactional step: the state and stepper that
    /// [`Simulation::advance`] tries a communication step on, kept from step to step so
    /// that their buffers are reused (a step then allocates nothing).
    spare: Scratch<(State, Stepper)>,
}

/// Exact load evaluations that one fit of the reduced-order load model of `n` modes makes
/// (its first trust radius; [`CubicLoads::fit`] makes up to
/// [`crate::coupling::loads::cubic_loads::RADIUS_TRIALS`]): the exact evaluations at one flight condition
/// after which [`LoadModel::Cubic`] fits.
pub fn fit_evaluations(n: usize) -> u64 {
    crate::coupling::loads::cubic_loads::fit_evaluations(2 * n) as u64
}

/// The reduced-order load model at `fs` about `centre` (None: no fit within `tolerance`).
fn fit_reduced_loads(
    model: &AeroelasticModel,
    fs: &FreeStream,
    centre: &[f64],
    tolerance: f64,
) -> Option<Arc<CubicLoads>> {
    CubicLoads::fit(model, fs, centre, tolerance).map(Arc::new)
}

/// The centre of the reduced-order load model: the static equilibrium at `fs` from the
/// undeformed fin (so that the same condition gives the same model bit for bit; the
/// equilibrium [`Simulation::with_model`] linearises about) at actuator command `delta`
/// with the correction `ops`; None if there is none.
fn reduced_loads_centre(
    model: &AeroelasticModel,
    fs: &FreeStream,
    ops: Option<&CorrectionOperators>,
    delta: f64,
) -> Option<Vec<f64>> {
    let terms = ModalTerms {
        correction: ops,
        delta,
        actuator_stiffness: None,
    };
    let zeros = vec![0.0; model.mode_count()];
    modal_equilibrium(model, fs, terms, &zeros, EquilibriumParams::default())
        .ok()
        .map(|eq| eq.x)
}

/// The bookkeeping of [`LoadModel::Cubic`]: when to fit (its docs) and what was fitted.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct ReducedLoads {
    /// (Mach, q, α) of the current flight condition and the sub-iteration's exact
    /// evaluations when it was set.
    condition: (f64, f64, f64),
    exact_at_condition: u64,
    /// None: not fitted yet at the condition; Some(Some(δ)): fitted, about the equilibrium
    /// at actuator command δ; Some(None): tried, no fit within the tolerance.
    fit: Option<Option<f64>>,
}

impl ReducedLoads {
    fn at(inputs: Inputs, exact: u64) -> Self {
        Self {
            condition: (inputs.mach, inputs.q, inputs.alpha),
            exact_at_condition: exact,
            fit: None,
        }
    }
}

/// Relative change of q that triggers new Jacobians of the modal stepper's Newton matrix
/// (1 %, and at least 10 Pa).
pub const STABILITY_Q_TOLERANCE: f64 = 0.01;

/// Whether two flight conditions are within the recompute tolerances (Mach
/// [`FLUTTER_MACH_TOLERANCE`], incidence [`FLUTTER_ALPHA_TOLERANCE_RAD`], q
/// [`STABILITY_Q_TOLERANCE`] relative).
fn close_inputs(a: Inputs, b: Inputs) -> bool {
    (a.mach - b.mach).abs() <= FLUTTER_MACH_TOLERANCE
        && (a.alpha - b.alpha).abs() <= FLUTTER_ALPHA_TOLERANCE_RAD
        && (a.q - b.q).abs() <= STABILITY_Q_TOLERANCE * a.q.abs().max(1e3)
}

/// How q_F was found at Mach `mach` by a search that starts at q = 0: its lowest resolved
/// q is [`lowest_dynamic_pressure`], and a q_F equal to it is exactly the at-or-below
/// result (a crossing's q_F is the unstable end of a bracket whose stable end is at least
/// that q). Derived, so that a restored state needs no extra field.
fn location_of(q_flutter: Option<f64>, mach: f64) -> Option<FlutterLocation> {
    q_flutter.map(|q| {
        if q == lowest_dynamic_pressure(mach) {
            FlutterLocation::AtOrBelowLowest
        } else {
            FlutterLocation::Crossing
        }
    })
}

fn validate(settings: &SimulationSettings, n: usize) -> Result<(), SimulationError> {
    let bad = |name, value: f64, range| Err(SimulationError::Setting { name, value, range });
    if !(settings.structural_damping.is_finite()
        && (0.0..1.0).contains(&settings.structural_damping))
    {
        return bad(
            "solver.structural_damping",
            settings.structural_damping,
            "[0, 1)",
        );
    }
    if !(settings.dt.is_finite() && settings.dt >= 0.0) {
        return bad("solver.dt", settings.dt, "[0, inf) s (0: T_min/pi^2)");
    }
    if !(settings.coupling_tolerance.is_finite()
        && settings.coupling_tolerance > 0.0
        && settings.coupling_tolerance < 1.0)
    {
        return bad(
            "solver.coupling_tolerance",
            settings.coupling_tolerance,
            "(0, 1)",
        );
    }
    if settings.max_coupling_iterations == 0 || settings.max_coupling_iterations > 10_000 {
        return bad(
            "solver.max_coupling_iterations",
            settings.max_coupling_iterations as f64,
            "[1, 10000]",
        );
    }
    if !settings.initial_modal_velocity.is_finite() {
        return bad(
            "solver.initial_modal_velocity",
            settings.initial_modal_velocity,
            "finite values",
        );
    }
    if let crate::aerodynamics::Aerodynamics::LiftingSurface { boxes, lags } =
        settings.aero.aerodynamics
    {
        use crate::aerodynamics::lifting_surface::{MAX_CHORDWISE_BOXES, MIN_CHORDWISE_BOXES};
        // the default extrapolation needs a coarse grid of half the boxes
        if !(2 * MIN_CHORDWISE_BOXES..=MAX_CHORDWISE_BOXES).contains(&boxes) {
            return bad(
                "solver.lifting_surface_boxes",
                boxes as f64,
                "[8, 400] boxes along the root chord",
            );
        }
        if lags > crate::aerodynamics::lifting_surface::rational_fit::MAX_LAGS {
            return bad("solver.lag_terms", lags as f64, "[0, 4]");
        }
    }
    if let LoadModel::Cubic { tolerance } = settings.load_model {
        if !(tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0) {
            return bad("solver.reduced_loads_tolerance", tolerance, "(0, 1)");
        }
    }
    if settings.perturb_mode == 0 || settings.perturb_mode > n {
        return bad(
            "solver.perturb_mode",
            settings.perturb_mode as f64,
            "[1, modes]",
        );
    }
    Ok(())
}

impl Simulation {
    /// Builds the model of `fin` and starts a simulation at `inputs`.
    pub fn new(
        fin: &Fin,
        settings: SimulationSettings,
        inputs: Inputs,
    ) -> Result<Self, SimulationError> {
        let model =
            Arc::new(AeroelasticModel::new(fin, settings.aero).map_err(SimulationError::Modes)?);
        Self::with_model(model, settings, inputs)
    }

    /// Starts a simulation on an already built model.
    pub fn with_model(
        model: Arc<AeroelasticModel>,
        settings: SimulationSettings,
        inputs: Inputs,
    ) -> Result<Self, SimulationError> {
        Self::start(model, settings, inputs, None)
    }

    /// A new simulation of this one's model with other `settings` and `inputs`, the one
    /// [`Simulation::with_model`] starts, bitwise. The lifting-surface correction's Mach
    /// stations built so far are reused when they are anchored at the new Mach number and
    /// static temperature (a second simulation of the same fin at the same flight
    /// condition then does not build the correction again); otherwise they are built anew.
    pub fn restart(
        &self,
        settings: SimulationSettings,
        inputs: Inputs,
    ) -> Result<Self, SimulationError> {
        let stations = self.stations.as_ref().filter(|t| {
            t.origin() == inputs.mach && t.static_temperature() == settings.static_temperature
        });
        Self::start(self.model.clone(), settings, inputs, stations.cloned())
    }

    /// [`Simulation::with_model`], with the Mach stations `stations` (anchored at
    /// `inputs.mach` and the settings' static temperature) when they are already built.
    fn start(
        model: Arc<AeroelasticModel>,
        settings: SimulationSettings,
        inputs: Inputs,
        stations: Option<MachStations>,
    ) -> Result<Self, SimulationError> {
        let n = model.mode_count();
        validate(&settings, n)?;
        let fs = free_stream(&settings, inputs)?;
        let dt = if settings.dt > 0.0 {
            settings.dt
        } else if settings.formulation == Formulation::FullOrder {
            default_time_step(&model)
        } else {
            modal_time_step(&model)
        };
        let params = NewmarkParams {
            dt,
            tolerance: settings.coupling_tolerance,
            max_iterations: settings.max_coupling_iterations,
            structural_damping: settings.structural_damping,
        };
        let eq_params = EquilibriumParams::default();
        let zeros = vec![0.0; n];
        let mut stations = match stations {
            Some(t) => Some(t),
            None => MachStations::new(&model, inputs.mach, settings.static_temperature)
                .map_err(SimulationError::Correction)?,
        };
        let correction = stations
            .as_mut()
            .map(|t| t.at(&model, inputs.mach))
            .transpose()
            .map_err(SimulationError::Correction)?;
        let ops = correction.as_ref().map(|c| c.operators(&fs));
        let lags = ops.as_ref().map_or(0, |o| o.lag_state_len());
        // the equilibrium the modal formulations start from (the reduced-order loads' centre)
        let mut centre = None;
        let (state, mut stepper, resultants) = match settings.formulation {
            Formulation::Modal | Formulation::Linearised => {
                let lin = linearise(
                    &model,
                    &fs,
                    ModalTerms {
                        correction: ops.as_ref(),
                        delta: inputs.delta,
                        actuator_stiffness: None,
                    },
                    &zeros,
                    settings.structural_damping,
                    eq_params,
                )
                .map_err(SimulationError::Equilibrium)?;
                let mut state = State::with_lags(n, lags);
                if settings.start_at_equilibrium {
                    state.u.clone_from(&lin.equilibrium.x);
                }
                state.v[settings.perturb_mode - 1] = settings.initial_modal_velocity;
                let mut modal =
                    ModalNewmark::new(&model, params, Some((&lin.equilibrium.k_aero, &lin.c_aero)))
                        .with_correction(ops.clone());
                modal.set_delta(inputs.delta);
                let resultants = modal
                    .initial_acceleration(&model, &fs, &mut state)
                    .map_err(|e| SimulationError::Equilibrium(EquilibriumError::Aerodynamics(e)))?;
                let stepper = if settings.formulation == Formulation::Linearised {
                    Stepper::Linear(LtiStepper::new(&lin, dt))
                } else {
                    Stepper::Modal(modal)
                };
                centre = Some(lin.equilibrium.x);
                (state, stepper, resultants)
            }
            Formulation::FullOrder => {
                let ndof = model.structure.dof_count();
                let mut state = State::with_lags(ndof, lags);
                if settings.start_at_equilibrium {
                    let eq = full_equilibrium(
                        &model,
                        &fs,
                        ModalTerms {
                            correction: ops.as_ref(),
                            delta: inputs.delta,
                            actuator_stiffness: None,
                        },
                        eq_params,
                    )
                    .map_err(SimulationError::Equilibrium)?;
                    state.u = eq.u;
                }
                let k = settings.perturb_mode - 1;
                let v0 = settings.initial_modal_velocity;
                state
                    .v
                    .iter_mut()
                    .zip(model.modes.shape(k))
                    .for_each(|(v, p)| *v = v0 * p);
                let mut full = FullNewmark::new(&model, params)
                    .map_err(|error| SimulationError::Step { time: 0.0, error })?
                    .with_correction(ops.clone());
                full.set_delta(inputs.delta);
                let resultants = full
                    .initial_acceleration(&model, &fs, &mut state)
                    .map_err(|e| SimulationError::Equilibrium(EquilibriumError::Aerodynamics(e)))?;
                (state, Stepper::Full(Box::new(full)), resultants)
            }
        };
        let mut reduced = ReducedLoads::at(inputs, 0);
        if let (LoadModel::Cubic { tolerance }, Stepper::Modal(m), Some(centre)) =
            (settings.load_model, &mut stepper, &centre)
        {
            // at the start: the fit's cost falls into the set-up, not into a step
            if fs.dynamic_pressure > 0.0 {
                let fit = fit_reduced_loads(&model, &fs, centre, tolerance);
                reduced.fit = Some(fit.is_some().then_some(inputs.delta));
                m.set_reduced_loads(fit);
            }
        }
        Ok(Self {
            model,
            settings,
            dt,
            time: 0.0,
            inputs,
            fs,
            state,
            stepper,
            resultants,
            flutter: FlutterTracker::default(),
            stepper_inputs: inputs,
            stability: None,
            correction,
            stations,
            reduced,
            spare: Scratch::default(),
        })
    }

    /// The shared model.
    pub fn model(&self) -> &Arc<AeroelasticModel> {
        &self.model
    }

    /// Internal time step \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Current time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    pub fn settings(&self) -> &SimulationSettings {
        &self.settings
    }

    /// Sets the time origin (FMI start time).
    pub fn set_time(&mut self, t: f64) {
        self.time = t;
    }

    /// Changes the flight condition (held until the next change). Validated: on error the
    /// simulation is unchanged. The loads at the current state are re-evaluated so that the
    /// outputs belong to the new inputs and an out-of-envelope condition is caught here;
    /// outputs that would not be finite are [`SimulationError::NonFiniteOutputs`].
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<(), SimulationError> {
        if inputs == self.inputs {
            return Ok(());
        }
        let fs = free_stream(&self.settings, inputs)?;
        let mut trial = self.clone();
        trial.fs = fs;
        trial.inputs = inputs;
        trial.refresh_loads()?;
        if !trial.outputs().is_finite() {
            return Err(SimulationError::NonFiniteOutputs { time: trial.time });
        }
        // (the step's scratch stays with the simulation)
        trial.spare = std::mem::take(&mut self.spare);
        *self = trial;
        Ok(())
    }

    /// Interpolates the correction at a new Mach number, re-forms the stepper's Jacobians
    /// (modal, beyond the recompute tolerances) or linearisation (LTI) at the current inputs
    /// and the correction's operators, and re-evaluates the loads.
    fn refresh_loads(&mut self) -> Result<(), SimulationError> {
        if let Some(table) = &mut self.stations {
            if self
                .correction
                .as_ref()
                .is_some_and(|c| c.mach != self.inputs.mach)
            {
                self.correction = Some(
                    table
                        .at(&self.model, self.inputs.mach)
                        .map_err(SimulationError::Correction)?,
                );
            }
        }
        let ops = self.operators();
        let delta = self.inputs.delta;
        let terms = ModalTerms {
            correction: ops.as_ref(),
            delta,
            actuator_stiffness: None,
        };
        match &mut self.stepper {
            Stepper::Modal(modal) => {
                // The Newton matrix only sets the convergence rate, not the answer: its
                // SE/LPT Jacobians are re-formed when the inputs moved beyond the recompute
                // tolerances (the correction in it is exact at every input). A reduced-order
                // load model sets the answer: a new Mach, q or α drops it.
                // (the Jacobians at the current state, not at an equilibrium: a fin in
                // motion is not at one)
                let changed = !close_inputs(self.inputs, self.stepper_inputs);
                let kept = modal.reduced_loads().cloned();
                if changed {
                    modal
                        .refresh_jacobians(&self.model, &self.fs, &self.state.u, &self.state.v)
                        .map_err(|e| {
                            SimulationError::Equilibrium(EquilibriumError::Aerodynamics(e))
                        })?;
                    self.stepper_inputs = self.inputs;
                }
                let condition = (self.inputs.mach, self.inputs.q, self.inputs.alpha);
                if condition == self.reduced.condition {
                    modal.set_reduced_loads(kept);
                } else {
                    self.reduced = ReducedLoads::at(self.inputs, modal.evaluations.exact);
                    modal.set_reduced_loads(None);
                }
                modal.set_delta(delta);
                modal.set_correction(ops.clone());
                // The inputs are held over the next communication step (zero-order hold):
                // the acceleration the step starts from is the one consistent with them
                // (the displacement and velocity are continuous, the acceleration jumps with
                // the loads), so that the step's predictor starts from the new loads.
                self.resultants = modal
                    .initial_acceleration(&self.model, &self.fs, &mut self.state)
                    .map_err(|e| SimulationError::Equilibrium(EquilibriumError::Aerodynamics(e)))?;
            }
            Stepper::Linear(lti) => {
                let lin = linearise(
                    &self.model,
                    &self.fs,
                    terms,
                    &self.state.u,
                    self.settings.structural_damping,
                    EquilibriumParams::default(),
                )
                .map_err(SimulationError::Equilibrium)?;
                *lti = LtiStepper::new(&lin, self.dt);
                self.stepper_inputs = self.inputs;
                self.resultants = self.linear_resultants(&self.stepper, &self.state)?;
            }
            Stepper::Full(full) => {
                full.set_delta(delta);
                full.set_correction(ops.clone());
                let mut probe = self.state.clone();
                self.resultants = full
                    .initial_acceleration(&self.model, &self.fs, &mut probe)
                    .map_err(|e| SimulationError::Equilibrium(EquilibriumError::Aerodynamics(e)))?;
            }
        }
        Ok(())
    }

    /// The terms beside SE/LPT at the current inputs: the correction's operators `ops`, the
    /// actuator command.
    fn terms<'a>(&self, ops: Option<&'a CorrectionOperators>) -> ModalTerms<'a> {
        ModalTerms {
            correction: ops,
            delta: self.inputs.delta,
            actuator_stiffness: None,
        }
    }

    /// The correction's operators at the current flight condition.
    fn operators(&self) -> Option<CorrectionOperators> {
        self.correction.as_ref().map(|c| c.operators(&self.fs))
    }

    /// The reduced-order load model in use (modal formulation with [`LoadModel::Cubic`]
    /// and a fit within its tolerance), and the sub-iteration's load evaluations so far
    /// (exact and by the model; None for the other formulations).
    pub fn load_evaluations(&self) -> Option<(Option<&CubicLoads>, LoadEvaluations)> {
        match &self.stepper {
            Stepper::Modal(m) => Some((m.reduced_loads().map(|m| &**m), m.evaluations)),
            _ => None,
        }
    }

    /// The lifting-surface correction in use (None with strip aerodynamics).
    pub fn correction(&self) -> Option<&Arc<ModalCorrection>> {
        self.correction.as_ref()
    }

    /// Resultants of a state of the linearised formulation: the nonlinear SE/LPT loads at
    /// the state plus the correction (its acceleration from the LTI system).
    fn linear_resultants(
        &self,
        stepper: &Stepper,
        state: &State,
    ) -> Result<Resultants<f64>, SimulationError> {
        let mut ws = self.model.workspace::<f64>();
        let mut r = self
            .model
            .modal_loads(&self.fs, &state.u, &state.v, &mut ws)
            .map_err(|e| SimulationError::Equilibrium(EquilibriumError::Aerodynamics(e)))?;
        if let (Some(ops), Stepper::Linear(lti)) = (self.operators(), stepper) {
            let n = self.model.mode_count();
            let mut a = vec![0.0; n];
            lti.acceleration(&state.u, &state.v, &state.lag, &mut a);
            let mut f = vec![0.0; n + crate::coupling::loads::correction::RESULTANT_ROWS];
            ops.force(&state.u, &state.v, &a, &state.lag, &mut f);
            ops.correct_resultants(&f, self.model.aero.hinge_x, &mut r);
        }
        Ok(r)
    }

    /// Advances by `h` \[s\] in sub-steps of at most Δt. Transactional: on error (including
    /// outputs at the end that would not be finite, [`StepError::NonFinite`]) the simulation
    /// is exactly as before the call.
    pub fn advance(&mut self, h: f64) -> Result<(), SimulationError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(SimulationError::Setting {
                name: "communication step",
                value: h,
                range: "(0, inf) s",
            });
        }
        let mut spare = match self.spare.0.take() {
            Some(mut spare) => {
                spare.0.copy_from(&self.state);
                spare.1.copy_from(&self.stepper);
                spare
            }
            None => Box::new((self.state.clone(), self.stepper.clone())),
        };
        let result = self.advance_on(h, &mut spare);
        self.spare.0 = Some(spare);
        result
    }

    /// [`Simulation::advance`] on `spare`, a copy of the state and stepper: swapped in when
    /// the step succeeds (the previous ones are left in `spare`).
    fn advance_on(&mut self, h: f64, spare: &mut (State, Stepper)) -> Result<(), SimulationError> {
        let steps = (h / self.dt * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        let sub = h / steps as f64;
        let (trial_state, trial_stepper) = (&mut spare.0, &mut spare.1);
        let mut resultants = self.resultants;
        let t0 = self.time;
        for s in 0..steps {
            let fail = |error| SimulationError::Step {
                time: t0 + s as f64 * sub,
                error,
            };
            match &mut *trial_stepper {
                Stepper::Modal(m) => {
                    resultants = modal_step(&self.model, &self.fs, m, trial_state, sub, 0)
                        .map_err(|(offset, error)| SimulationError::Step {
                            time: t0 + s as f64 * sub + offset,
                            error,
                        })?;
                }
                Stepper::Full(f) => {
                    if f.params.dt != sub {
                        f.set_dt(&self.model, sub).map_err(fail)?;
                    }
                    resultants = f.step(&self.model, &self.fs, trial_state).map_err(fail)?.1;
                }
                Stepper::Linear(l) => {
                    if l.dt != sub {
                        let ops = self.operators();
                        let lin = linearise(
                            &self.model,
                            &self.fs,
                            self.terms(ops.as_ref()),
                            &l.x_eq,
                            self.settings.structural_damping,
                            EquilibriumParams::default(),
                        )
                        .map_err(SimulationError::Equilibrium)?;
                        *l = LtiStepper::new(&lin, sub);
                    }
                    l.step(&mut trial_state.u, &mut trial_state.v, &mut trial_state.lag);
                    if !trial_state
                        .u
                        .iter()
                        .chain(&trial_state.v)
                        .chain(&trial_state.lag)
                        .all(|v| v.is_finite())
                    {
                        return Err(fail(StepError::NonFinite));
                    }
                }
            }
        }
        if let Stepper::Linear(_) = *trial_stepper {
            resultants =
                self.linear_resultants(trial_stepper, trial_state)
                    .map_err(|e| match e {
                        SimulationError::Equilibrium(EquilibriumError::Aerodynamics(e)) => {
                            SimulationError::Step {
                                time: t0 + h,
                                error: StepError::Aerodynamics(e),
                            }
                        }
                        e => e,
                    })?;
        }
        // Commit only outputs that are all finite (a response can overflow in the outputs
        // before the state: the coefficients divide by q, the twist by the chord).
        std::mem::swap(&mut self.state, trial_state);
        std::mem::swap(&mut self.stepper, trial_stepper);
        let previous = std::mem::replace(&mut self.resultants, resultants);
        self.time = t0 + h;
        if !self.outputs_are_finite() {
            std::mem::swap(&mut self.state, trial_state);
            std::mem::swap(&mut self.stepper, trial_stepper);
            self.resultants = previous;
            self.time = t0;
            return Err(SimulationError::Step {
                time: t0 + h,
                error: StepError::NonFinite,
            });
        }
        self.fit_loads_when_due();
        Ok(())
    }

    /// Fits the reduced-order load model ([`LoadModel::Cubic`]) once the sub-iteration has
    /// spent [`fit_evaluations`] exact evaluations at the flight condition.
    fn fit_loads_when_due(&mut self) {
        let LoadModel::Cubic { tolerance } = self.settings.load_model else {
            return;
        };
        let Stepper::Modal(m) = &self.stepper else {
            return;
        };
        let spent = m
            .evaluations
            .exact
            .saturating_sub(self.reduced.exact_at_condition);
        if self.reduced.fit.is_some()
            || self.fs.dynamic_pressure == 0.0
            || spent < fit_evaluations(self.model.mode_count())
        {
            return;
        }
        let delta = self.inputs.delta;
        let ops = self.operators();
        let fit = reduced_loads_centre(&self.model, &self.fs, ops.as_ref(), delta)
            .and_then(|centre| fit_reduced_loads(&self.model, &self.fs, &centre, tolerance));
        self.reduced.fit = Some(fit.is_some().then_some(delta));
        if let Stepper::Modal(m) = &mut self.stepper {
            m.set_reduced_loads(fit);
        }
    }

    /// Modal coordinates of the current state.
    pub fn modal_displacements(&self) -> Vec<f64> {
        match self.stepper {
            Stepper::Full(_) => modal_coordinates(&self.model, &self.state.u),
            _ => self.state.u.clone(),
        }
    }

    /// Modal accelerations of the current state (the modal formulation's; the full-order
    /// formulation's are per degree of freedom).
    pub fn modal_accelerations(&self) -> &[f64] {
        &self.state.a
    }

    /// The lag states of the lifting-surface correction (L n, lag-major; empty without it).
    pub fn lag_states(&self) -> &[f64] {
        &self.state.lag
    }

    /// The free stream of the current inputs.
    pub fn free_stream(&self) -> &FreeStream {
        &self.fs
    }

    /// Modal velocities of the current state.
    pub fn modal_velocities(&self) -> Vec<f64> {
        match self.stepper {
            Stepper::Full(_) => modal_coordinates(&self.model, &self.state.v),
            _ => self.state.v.clone(),
        }
    }

    /// The outputs at the current time.
    pub fn outputs(&self) -> Outputs {
        let mut out = self.scalar_outputs();
        self.modal_coordinates_into(&mut out.x);
        out
    }

    /// The outputs at the current time into `out`, reusing its buffer of modal coordinates
    /// (no allocation in the modal formulations once it holds them).
    pub fn outputs_into(&self, out: &mut Outputs) {
        let mut x = std::mem::take(&mut out.x);
        self.modal_coordinates_into(&mut x);
        *out = self.scalar_outputs();
        out.x = x;
    }

    /// Whether every output at the current time is finite ([`Outputs::is_finite`]), without
    /// forming the modal coordinates.
    fn outputs_are_finite(&self) -> bool {
        self.scalar_outputs().is_finite()
            && match self.stepper {
                Stepper::Full(_) => modal_coordinates(&self.model, &self.state.u)
                    .iter()
                    .all(|v| v.is_finite()),
                _ => self.state.u.iter().all(|v| v.is_finite()),
            }
    }

    /// The modal coordinates of the current state into `x`.
    fn modal_coordinates_into(&self, x: &mut Vec<f64>) {
        x.clear();
        match self.stepper {
            Stepper::Full(_) => x.extend(modal_coordinates(&self.model, &self.state.u)),
            _ => x.extend_from_slice(&self.state.u),
        }
    }

    /// The outputs at the current time with an empty `x`.
    fn scalar_outputs(&self) -> Outputs {
        let (theta, rate) = match (&self.stepper, self.model.structure.pitch_dof) {
            (Stepper::Full(_), Some(p)) => (self.state.u[p], self.state.v[p]),
            _ => (
                self.model.pitch_of(&self.state.u),
                self.model.pitch_of(&self.state.v),
            ),
        };
        let actuator_moment = self
            .model
            .mount
            .as_ref()
            .map_or(0.0, |m| m.moment(theta, rate, self.inputs.delta));
        let tip = match self.stepper {
            Stepper::Full(_) => {
                let mesh = &self.model.structure.mesh;
                let w = |node: usize| mesh.free_dof(node, 0).map_or(0.0, |r| self.state.u[r]);
                let (a, b, wb) = mesh.tip_mid_chord();
                let le = mesh.node(0, mesh.n_s);
                let te = mesh.node(mesh.n_c, mesh.n_s);
                let chord = mesh.x[te] - mesh.x[le];
                crate::coupling::model::aeroelastic::TipResponse {
                    mid_chord: (1.0 - wb) * w(a) + wb * w(b),
                    leading_edge: w(le),
                    trailing_edge: w(te),
                    twist: ((w(le) - w(te)) / chord).atan(),
                }
            }
            _ => self.model.tip_response(&self.state.u),
        };
        Outputs {
            time: self.time,
            tip_deflection: tip.mid_chord,
            tip_le_deflection: tip.leading_edge,
            tip_te_deflection: tip.trailing_edge,
            tip_twist: tip.twist,
            hinge_moment: self.resultants.hinge_moment,
            coefficients: self.model.aero.coefficients(&self.fs, &self.resultants),
            fin_rotation: theta,
            actuator_moment,
            x: Vec::new(),
        }
    }
}

/// How often a modal sub-step whose coupling iteration does not converge is halved before
/// the failure is final (down to Δt/16).
pub const MAX_STEP_HALVINGS: u32 = 4;

/// One modal sub-step of `dt`; on non-convergence of the coupling iteration, the same
/// interval as two steps of dt/2 (recursively, at most [`MAX_STEP_HALVINGS`] times), and
/// the stepper back at `dt` afterwards. A smooth problem never needs it. Near a singularity
/// of the loads within the step (local flow reaching sonic behind a shock, where the
/// pressure's derivative is infinite) the iteration stalls instead of reaching it; the
/// shorter steps either pass or end at the typed out-of-envelope error that names the cause
/// (issue 11's campaign, seed 0x110001000011a6: subsonic flow at strip 38 within half the
/// step). The error carries the time offset of the failing step within `dt`.
fn modal_step(
    model: &AeroelasticModel,
    fs: &FreeStream,
    m: &mut ModalNewmark,
    state: &mut State,
    dt: f64,
    halvings: u32,
) -> Result<Resultants<f64>, (f64, StepError)> {
    if m.params.dt != dt {
        m.set_dt(dt);
    }
    match m.step(model, fs, state) {
        Ok((_, r)) => Ok(r),
        Err(e @ StepError::NotConverged { .. }) if halvings >= MAX_STEP_HALVINGS => Err((0.0, e)),
        Err(StepError::NotConverged { .. }) => {
            // `state` is unchanged by the failed step.
            let half = 0.5 * dt;
            modal_step(model, fs, m, state, half, halvings + 1)?;
            let r = modal_step(model, fs, m, state, half, halvings + 1)
                .map_err(|(offset, e)| (half + offset, e))?;
            m.set_dt(dt);
            Ok(r)
        }
        Err(e) => Err((0.0, e)),
    }
}

fn free_stream(
    settings: &SimulationSettings,
    inputs: Inputs,
) -> Result<FreeStream, SimulationError> {
    FreeStream::new(FlowCondition {
        mach: inputs.mach,
        dynamic_pressure: inputs.q,
        alpha: inputs.alpha,
        static_temperature: settings.static_temperature,
    })
    .map_err(SimulationError::Flow)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coupling::stability::linearisation::tests::small_model;

    /// `restart` gives the simulation `with_model` starts, bit for bit, sharing the
    /// correction at the same Mach number and building its own at another.
    #[test]
    fn restart_is_with_model() {
        let first = Simulation::with_model(
            Arc::new(small_model(4)),
            SimulationSettings::default(),
            Inputs::new(2.51, 60e3, 0.01),
        )
        .unwrap();
        let settings = SimulationSettings {
            initial_modal_velocity: 0.05,
            perturb_mode: 2,
            ..SimulationSettings::default()
        };
        for mach in [2.51, 2.8] {
            let inputs = Inputs::new(mach, 60e3, 0.01);
            let mut restarted = first.restart(settings, inputs).unwrap();
            let mut fresh =
                Simulation::with_model(first.model().clone(), settings, inputs).unwrap();
            let shared = Arc::ptr_eq(restarted.correction().unwrap(), first.correction().unwrap());
            assert_eq!(shared, mach == 2.51, "M {mach}: correction shared {shared}");
            for _ in 0..5 {
                restarted.advance(1e-3).unwrap();
                fresh.advance(1e-3).unwrap();
            }
            assert_eq!(restarted.outputs(), fresh.outputs(), "M {mach}");
            assert_eq!(restarted.state.v, fresh.state.v, "M {mach}");
        }
    }

    /// The transactional step on the reused scratch ([`ModalNewmark::copy_from`]) is the
    /// step on a fresh clone, bit for bit: two simulations through the same moving inputs,
    /// one of them losing its scratch before every step; and a failed step (a detached
    /// shock at a large incidence) leaves the simulation as it was.
    #[test]
    fn the_reused_scratch_steps_as_a_clone() {
        let settings = SimulationSettings {
            initial_modal_velocity: 0.5,
            ..SimulationSettings::default()
        };
        let start = Inputs::new(2.51, 60e3, 0.01);
        let mut reused = Simulation::with_model(Arc::new(small_model(4)), settings, start).unwrap();
        let mut cloned = reused.clone();
        for k in 0..40 {
            let t = k as f64 * 1e-3;
            let inputs = Inputs::new(2.51 + 0.01 * t, 60e3 + 1e5 * t, 0.01 + 0.2 * t);
            reused.set_inputs(inputs).unwrap();
            cloned.set_inputs(inputs).unwrap();
            cloned.spare = Scratch::default();
            reused.advance(1e-3).unwrap();
            cloned.advance(1e-3).unwrap();
            assert_eq!(reused.outputs(), cloned.outputs(), "step {k}");
            assert_eq!(reused.state, cloned.state, "step {k}");
        }
        let before = (reused.outputs(), reused.state.clone());
        let mut failing = reused.clone();
        failing.spare = std::mem::take(&mut reused.spare);
        failing.fs.mach = 1.05;
        assert!(failing.advance(1e-3).is_err());
        failing.fs = reused.fs;
        assert_eq!((failing.outputs(), failing.state.clone()), before);
    }
}
