//! The AeroelasticFin model behind the FMU: FMI variables mapped onto the safe Rust API
//! ([`crate::coupling::simulation::Simulation`]). Thin glue: parameters become a
//! [`Fin`] and [`SimulationSettings`] at `fmi2ExitInitializationMode`; inputs go to
//! [`Simulation::set_inputs`]; each `fmi2DoStep` is one [`Simulation::advance`].
//!
//! # Fault behaviour (what a master sees when the physics goes wrong)
//!
//! * **Leaving the linear plate's validity.** The structure is a small-deflection
//!   (linear Mindlin) plate: it neglects the membrane stretching that stiffens a plate once
//!   its deflection is of the order of its thickness. When the tip deflection (leading edge,
//!   mid-chord or trailing edge) at a communication point first exceeds
//!   [`LINEAR_VALIDITY_THICKNESS_MULTIPLE`] × `section.thickness` (5 t; 10 mm for the ATM
//!   wing, 4.5 % of its span), the model logs one message of category `logStatusWarning`
//!   (with status `fmi2Warning` in the logger callback) naming the deflection, the limit and
//!   the time. It is logged **once per instance** (until `fmi2Reset`; FMU states taken from
//!   the instance share the flag, so a master that restores a state and retries is not told
//!   again; a state deserialised from bytes starts afresh). `fmi2DoStep` still returns
//!   `fmi2OK`: the step is computed correctly for the model's equations and the master must
//!   not reject or repeat it (FMI 2.0 section 2.1.3: `fmi2Warning` says "things are not quite
//!   right, but the computation can continue"; returning it from every later step would make
//!   masters that stop on warnings stop on a result that is valid for the stated model, and
//!   returning it only once would say nothing the log does not). The multiple was chosen
//!   above the static deflections of the nominal envelope (1.4 t at the start values, about
//!   2.8 t at q = 60 kPa, α = 1°) so that normal use stays quiet, while post-flutter growth
//!   crosses it within a few cycles, long before the shock detaches.
//! * **A response that would become non-finite** (a sub-step that overflows, loads that
//!   cannot be evaluated at a non-finite iterate, or outputs that would not be finite) ends
//!   the step with `fmi2Error`; the model is left at the last good communication point (the
//!   step is transactional: [`Simulation::advance`] commits only at its end, and the outputs
//!   are checked before the step is accepted).
//! * **Sub-iteration non-convergence**, or a state the method cannot handle (detached shock),
//!   gives `fmi2Discard` with the reason (for non-convergence: the iteration count and the
//!   relative update, i.e. the residual) in the message; nothing is committed.
//! * **A communication step that needs more than [`MAX_SUBSTEPS_PER_DO_STEP`] internal
//!   steps** is discarded before any work (a master that passes `h = 1e300`, or a
//!   `solver.dt` of 1e-300 s, gets an answer instead of a hung process); a shorter
//!   communication step can be retried.

use crate::aerodynamics::strip::piston_coefficients::CoefficientSet;
use crate::aerodynamics::strip::piston_theory::{PistonDownwash, PistonOrder};
use crate::aerodynamics::Aerodynamics;
use crate::coupling::simulation::{
    FlutterOutputs, Formulation, Inputs, Outputs, Simulation, SimulationError, SimulationSettings,
};
use crate::fmi::state::{Reader, StateFormatError, Writer};
use crate::fmi::variables::{DefaultExperiment, ModelInfo, Start};
use crate::fmi::{CoSimModel, Experiment, LogCategory, Logger, ModelError, ValueReference};
use crate::geometry::fin::{
    FinDefinition, Hinge, Material, MeshDensity, Mount, MountKind, Planform, Section,
};
use crate::geometry::Fin;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use variables::{vr, MAX_MODES, VARIABLES};

pub mod documentation;
pub mod variables;

/// What the AeroelasticFin FMU declares of itself (`modelDescription.xml`, the GUID, the
/// glue's checks): its identity, the variable table, the enumeration types, the default
/// experiment (0.1 s in 1 ms communication steps) and the documentation.
pub static INFO: ModelInfo = ModelInfo {
    model_identifier: "AeroelasticFin",
    model_name: "AeroelasticFin",
    description: "Supersonic aeroelastic missile fin: Mindlin-Reissner plate \
        finite elements in normal modes, shock-expansion strips with local piston theory, \
        Newmark time marching with strong coupling",
    variables: VARIABLES,
    enumeration_types: variables::ENUMERATION_TYPES,
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 0.1,
        step_size: 1e-3,
    },
    documentation_html: documentation::HTML_BODY,
};

/// Format version of the model's part of a serialised FMU state.
const STATE_VERSION: u8 = 5;

/// Tip deflection, in multiples of `section.thickness`, beyond which the linear
/// (small-deflection) plate model is considered outside its validity; crossing it is logged
/// once per instance as a `logStatusWarning` message (see the module documentation).
pub const LINEAR_VALIDITY_THICKNESS_MULTIPLE: f64 = 5.0;

/// The most internal (sub-)steps one `fmi2DoStep` may take. Beyond it the step is
/// discarded before any work: at about 100 µs per sub-step on the default 20 × 44 mesh, a
/// single call is bounded by a couple of minutes.
pub const MAX_SUBSTEPS_PER_DO_STEP: f64 = 1e6;

/// A stored value of an input or parameter (`None` for computed variables).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    None,
}

/// The FMU's model: variable values plus, after initialisation, the simulation.
#[derive(Clone, Debug)]
pub struct FinModel {
    values: Vec<Value>,
    sim: Option<Simulation>,
    /// Flutter outputs at the current inputs (recomputed lazily when inputs change).
    flutter: Option<FlutterOutputs>,
    outputs: Option<Outputs>,
    frequencies_hz: Vec<f64>,
    mass: f64,
    start_time: f64,
    /// Whether the linear-validity warning was logged. Shared (not copied) by the FMU
    /// states taken from this model, so that it is logged once per instance.
    validity_warned: Arc<AtomicBool>,
}

/// Degrees of an FMU angle [rad]: the shortest decimal value (at most 12 decimals) that
/// converts back to the same radians, so 30° set as rad gives the fin file's 30.0.
fn degrees(rad: f64) -> f64 {
    let deg = rad.to_degrees();
    (0..=12)
        .map(|d| {
            let p = 10f64.powi(d);
            (deg * p).round() / p
        })
        .find(|d| d.to_radians() == rad)
        // No decimal of at most 12 places converts back: the plain conversion.
        .unwrap_or(deg)
}

fn not_a(kind: &str, vr: ValueReference) -> ModelError {
    ModelError::error(format!(
        "value reference {vr} is not a {kind} variable of the model"
    ))
}

impl FinModel {
    fn slot(&self, vr: ValueReference) -> Option<usize> {
        INFO.index_of(vr).map(|i| i - 1)
    }

    fn real(&self, vr: ValueReference) -> f64 {
        match self.slot(vr).map(|i| self.values[i]) {
            Some(Value::Real(x)) => x,
            _ => f64::NAN,
        }
    }

    fn integer(&self, vr: ValueReference) -> i32 {
        match self.slot(vr).map(|i| self.values[i]) {
            Some(Value::Integer(x)) => x,
            _ => 0,
        }
    }

    fn boolean(&self, vr: ValueReference) -> bool {
        matches!(
            self.slot(vr).map(|i| self.values[i]),
            Some(Value::Boolean(true))
        )
    }

    fn inputs(&self) -> Inputs {
        Inputs {
            mach: self.real(vr::MACH),
            q: self.real(vr::Q),
            alpha: self.real(vr::ALPHA),
            delta: self.real(vr::DELTA),
        }
    }

    /// The fin of the parameters (angles: rad in the FMU, degrees in the definition).
    fn fin(&self) -> Result<Fin, ModelError> {
        // Cannot fail: the glue rejects values below each Integer variable's min (>= 1) in
        // fmi2SetInteger and in a deserialised state.
        let count = |vr| usize::try_from(self.integer(vr)).unwrap_or(0);
        let def = FinDefinition {
            planform: Planform {
                root_chord: self.real(vr::ROOT_CHORD),
                tip_chord: self.real(vr::TIP_CHORD),
                span: self.real(vr::SPAN),
                sweep_le: degrees(self.real(vr::SWEEP_LE)),
            },
            section: Section {
                thickness: self.real(vr::THICKNESS),
                le_bevel: self.real(vr::LE_BEVEL),
                te_bevel: self.real(vr::TE_BEVEL),
            },
            material: Material {
                youngs_modulus: self.real(vr::YOUNGS_MODULUS),
                poisson_ratio: self.real(vr::POISSON_RATIO),
                density: self.real(vr::DENSITY),
            },
            mesh: MeshDensity {
                chordwise: count(vr::MESH_CHORDWISE),
                spanwise: count(vr::MESH_SPANWISE),
            },
            modes: count(vr::MODES),
            aero_vectors: count(vr::AERO_VECTORS),
            hinge: Hinge {
                x_root: self.real(vr::HINGE_X_ROOT),
            },
            mount: match self.integer(vr::MOUNT_KIND) {
                1 => Mount::default(),
                2 => Mount {
                    kind: MountKind::Spindle,
                    hinge_stiffness: Some(self.real(vr::HINGE_STIFFNESS)),
                    hinge_damping: Some(self.real(vr::HINGE_DAMPING)),
                    freeplay: Some(self.real(vr::FREEPLAY)),
                    spindle_inertia: Some(self.real(vr::SPINDLE_INERTIA)),
                },
                v => {
                    return Err(ModelError::error(format!(
                        "mount.kind = {v} is not one of 1 (Clamped), 2 (Spindle)"
                    )))
                }
            },
        };
        Fin::new(def).map_err(|e| ModelError::error(e.to_string()))
    }

    fn settings(&self) -> Result<SimulationSettings, ModelError> {
        let piston_order = PistonOrder::from_number(i64::from(self.integer(vr::PISTON_ORDER)))
            .ok_or_else(|| ModelError::error("solver.piston_order must be 1, 2 or 3"))?;
        let coefficients = match self.integer(vr::PISTON_COEFFICIENTS) {
            1 => CoefficientSet::VanDyke,
            2 => CoefficientSet::Lighthill,
            3 => CoefficientSet::Nastran,
            4 => CoefficientSet::ShockCorrected,
            v => {
                return Err(ModelError::error(format!(
                    "solver.piston_coefficients = {v} is not one of 1..4"
                )))
            }
        };
        let formulation = match self.integer(vr::FORMULATION) {
            1 => Formulation::Modal,
            2 => Formulation::FullOrder,
            3 => Formulation::Linearised,
            v => {
                return Err(ModelError::error(format!(
                    "solver.formulation = {v} is not one of 1..3"
                )))
            }
        };
        let piston_downwash = match self.integer(vr::PISTON_DOWNWASH) {
            1 => PistonDownwash::Motion,
            2 => PistonDownwash::SurfaceInclination,
            v => {
                return Err(ModelError::error(format!(
                    "solver.piston_downwash = {v} is not one of 1..2"
                )))
            }
        };
        let aerodynamics = match self.integer(vr::AERODYNAMICS) {
            1 => Aerodynamics::LiftingSurface {
                boxes: usize::try_from(self.integer(vr::LIFTING_SURFACE_BOXES)).unwrap_or(0),
                lags: usize::try_from(self.integer(vr::LAG_TERMS)).unwrap_or(0),
            },
            2 => Aerodynamics::Strip,
            v => {
                return Err(ModelError::error(format!(
                    "solver.aerodynamics = {v} is not one of 1..2"
                )))
            }
        };
        let t = self.real(vr::STATIC_TEMPERATURE);
        Ok(SimulationSettings {
            formulation,
            aero: crate::aerodynamics::loads::AeroSettings {
                piston_order,
                coefficients,
                piston_downwash,
                aerodynamics,
            },
            structural_damping: self.real(vr::STRUCTURAL_DAMPING),
            dt: self.real(vr::DT),
            coupling_tolerance: self.real(vr::COUPLING_TOLERANCE),
            // (Both counts have min 1 in the variable table, enforced by the glue.)
            max_coupling_iterations: usize::try_from(self.integer(vr::MAX_COUPLING_ITERATIONS))
                .unwrap_or(0),
            start_at_equilibrium: self.boolean(vr::START_AT_EQUILIBRIUM),
            static_temperature: (t > 0.0).then_some(t),
            initial_modal_velocity: self.real(vr::INITIAL_MODAL_VELOCITY),
            perturb_mode: usize::try_from(self.integer(vr::PERTURB_MODE)).unwrap_or(0),
            load_model: match self.real(vr::REDUCED_LOADS_TOLERANCE) {
                t if t > 0.0 => crate::coupling::simulation::LoadModel::Cubic { tolerance: t },
                _ => crate::coupling::simulation::LoadModel::Exact,
            },
        })
    }

    /// Builds the simulation from the current parameters and inputs.
    fn build(&mut self) -> Result<(), ModelError> {
        let fin = self.fin()?;
        let settings = self.settings()?;
        let mut sim = Simulation::new(&fin, settings, self.inputs())
            .map_err(|e| ModelError::error(e.to_string()))?;
        sim.set_time(self.start_time);
        let outputs = sim.outputs();
        let frequencies_hz = sim.model().modes.frequencies_hz();
        let mass = sim.model().structure.total_mass;
        if !(outputs.is_finite()
            && mass.is_finite()
            && frequencies_hz.iter().all(|f| f.is_finite()))
        {
            return Err(ModelError::error(
                "the initial state is not finite (outputs, natural frequencies or mass); \
                 check the fin definition and solver.initial_modal_velocity",
            ));
        }
        self.frequencies_hz = frequencies_hz;
        self.mass = mass;
        self.outputs = Some(outputs);
        self.flutter = None;
        self.sim = Some(sim);
        Ok(())
    }

    fn flutter_outputs(&mut self) -> Result<FlutterOutputs, ModelError> {
        if let Some(f) = self.flutter {
            return Ok(f);
        }
        let sim = self
            .sim
            .as_mut()
            .ok_or_else(|| ModelError::error("the model is not initialised"))?;
        let f = sim
            .flutter_outputs()
            .map_err(|e| ModelError::discard(e.to_string()))?;
        if ![
            f.margin,
            f.q_flutter,
            f.frequency_hz,
            f.zw_margin,
            f.min_damping_ratio,
            f.lco_amplitude,
        ]
        .iter()
        .all(|v| v.is_finite())
        {
            return Err(ModelError::discard(format!(
                "the flutter analysis gave non-finite outputs ({f:?})"
            )));
        }
        self.flutter = Some(f);
        Ok(f)
    }

    fn output(&mut self, r: ValueReference) -> Result<f64, ModelError> {
        if self.sim.is_none() {
            self.build()?;
        }
        let nx = MAX_MODES as u32;
        if (vr::F_FIRST..vr::F_FIRST + nx).contains(&r) {
            // f[k] beyond the retained modes is 0 (documented in the variable table).
            return Ok(self
                .frequencies_hz
                .get((r - vr::F_FIRST) as usize)
                .copied()
                .unwrap_or(0.0));
        }
        if r == vr::MASS {
            return Ok(self.mass);
        }
        if matches!(
            r,
            vr::FLUTTER_MARGIN
                | vr::Q_FLUTTER
                | vr::FLUTTER_FREQUENCY
                | vr::ZW_FLUTTER_MARGIN
                | vr::MIN_DAMPING_RATIO
                | vr::LCO_AMPLITUDE
        ) {
            let f = self.flutter_outputs()?;
            return Ok(match r {
                vr::FLUTTER_MARGIN => f.margin,
                vr::Q_FLUTTER => f.q_flutter,
                vr::FLUTTER_FREQUENCY => f.frequency_hz,
                vr::ZW_FLUTTER_MARGIN => f.zw_margin,
                vr::LCO_AMPLITUDE => f.lco_amplitude,
                _ => f.min_damping_ratio,
            });
        }
        let o = self
            .outputs
            .as_ref()
            .ok_or_else(|| ModelError::error("no outputs"))?;
        let c = &o.coefficients;
        Ok(match r {
            vr::TIP_DEFLECTION => o.tip_deflection,
            vr::TIP_LE_DEFLECTION => o.tip_le_deflection,
            vr::TIP_TE_DEFLECTION => o.tip_te_deflection,
            vr::TIP_TWIST => o.tip_twist,
            vr::HINGE_MOMENT => o.hinge_moment,
            vr::CN => c.cn,
            vr::CA => c.ca,
            vr::CM => c.cm,
            vr::CL => c.cl,
            vr::CD => c.cd,
            vr::CH => c.ch,
            vr::FIN_ROTATION => o.fin_rotation,
            vr::ACTUATOR_MOMENT => o.actuator_moment,
            _ if (vr::X_FIRST..vr::X_FIRST + nx).contains(&r) => {
                // x[k] beyond the retained modes is 0 (as f[k]).
                o.x.get((r - vr::X_FIRST) as usize).copied().unwrap_or(0.0)
            }
            _ => return Err(not_a("Real", r)),
        })
    }
}

/// The status of a failed [`Simulation::advance`]: a response that became non-finite
/// (directly, or as loads that cannot be evaluated at a non-finite iterate) is an error;
/// everything else (non-convergence of the sub-iteration, a detached shock, ...) leaves a
/// valid state and is discarded.
fn step_error(e: SimulationError) -> ModelError {
    use crate::aerodynamics::strip::shock_expansion::EnvelopeLimit;
    use crate::coupling::marching::newmark::StepError;
    let non_finite = match &e {
        SimulationError::Step { error, .. } => match error {
            StepError::NonFinite => true,
            StepError::Aerodynamics(a) => a.limit == EnvelopeLimit::NonFinite,
            _ => false,
        },
        _ => false,
    };
    if non_finite {
        ModelError::error(e.to_string())
    } else {
        ModelError::discard(e.to_string())
    }
}

/// Checks a value read from a serialised state against the variable table: the kind of
/// the variable, finiteness, `min`/`max` and enumeration items (what the glue checks in
/// `fmi2Set*`).
fn check_stored_value(v: &crate::fmi::variables::Variable, value: Value) -> Result<(), String> {
    use crate::fmi::variables::Kind;
    let x = match (v.start, value) {
        (Some(Start::Real(_)), Value::Real(x)) => x,
        (Some(Start::Integer(_)), Value::Integer(i)) => {
            if let Kind::Enumeration(t) = v.kind {
                if t.item(i).is_none() {
                    return Err(format!("{} = {i} is not an item of {}", v.name, t.name));
                }
            }
            f64::from(i)
        }
        (Some(Start::Boolean(_)), Value::Boolean(_))
        | (Some(Start::String(_)) | None, Value::None) => return Ok(()),
        _ => return Err(format!("{} has a value of the wrong kind", v.name)),
    };
    if !x.is_finite() {
        return Err(format!("{} = {x} is not finite", v.name));
    }
    if v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m) {
        return Err(format!("{} = {x} is outside its min/max", v.name));
    }
    Ok(())
}

impl FinModel {
    /// The running simulation (after `fmi2ExitInitializationMode`), read-only, for tests
    /// and diagnostics (e.g. the modal velocities of the still-air energy check in
    /// `tests/long_run.rs`).
    pub fn simulation(&self) -> Option<&Simulation> {
        self.sim.as_ref()
    }

    /// Logs the linear-validity warning the first time the tip deflection exceeds
    /// [`LINEAR_VALIDITY_THICKNESS_MULTIPLE`] × thickness (see the module documentation).
    fn check_validity(&self, o: &Outputs, log: &mut dyn Logger) {
        let limit = LINEAR_VALIDITY_THICKNESS_MULTIPLE * self.real(vr::THICKNESS);
        let w = o
            .tip_deflection
            .abs()
            .max(o.tip_le_deflection.abs())
            .max(o.tip_te_deflection.abs());
        if w > limit && !self.validity_warned.swap(true, Ordering::Relaxed) {
            log.log(
                LogCategory::StatusWarning,
                &format!(
                    "tip deflection {w:.4e} m at t = {} s exceeds {LINEAR_VALIDITY_THICKNESS_MULTIPLE} \
                     x section.thickness = {limit:.4e} m: the linear (small-deflection) plate \
                     model is outside its validity (membrane stiffening is neglected), so the \
                     response from here on is that of the linear-plate model (beyond flutter \
                     onset, or a static load too large for this fin: lower incidence or q, or a \
                     stiffer section). Logged once per instance.",
                    o.time
                ),
            );
        }
    }
}

/// Logs (category logEvents) the reduced-order load model the simulation has just fitted
/// (`solver.reduced_loads_tolerance` > 0), if any.
fn log_reduced_loads(sim: &Simulation, log: &mut dyn Logger) {
    let requested = sim.settings().load_model != crate::coupling::simulation::LoadModel::Exact;
    if let (true, Some((None, _))) = (requested, sim.load_evaluations()) {
        log.log(
            LogCategory::Events,
            &format!(
                "t = {} s: no reduced-order load model at this flight condition (still air, no \
                 fit within solver.reduced_loads_tolerance, or more than {} modes): exact loads",
                sim.time(),
                crate::coupling::loads::cubic_loads::MAX_MODES
            ),
        );
    }
    if let Some((Some(m), e)) = sim.load_evaluations() {
        let fs = m.free_stream();
        log.log(
            LogCategory::Events,
            &format!(
                "t = {} s: reduced-order load model fitted at Mach {}, q {} Pa, alpha {} rad: \
                 trust radius {:.3e} rad of local incidence, measured error {:.2e}; load \
                 evaluations so far {} exact, {} reduced-order",
                sim.time(),
                fs.mach,
                fs.dynamic_pressure,
                fs.alpha,
                m.radius,
                m.error(),
                e.exact,
                e.reduced
            ),
        );
    }
}

impl CoSimModel for FinModel {
    const TRANSACTIONAL_STEP: bool = true;

    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new() -> Self {
        let values = VARIABLES
            .iter()
            .map(|v| match v.start {
                Some(Start::Real(x)) => Value::Real(x),
                Some(Start::Integer(i)) => Value::Integer(i),
                Some(Start::Boolean(b)) => Value::Boolean(b),
                Some(Start::String(_)) | None => Value::None,
            })
            .collect();
        Self {
            values,
            sim: None,
            flutter: None,
            outputs: None,
            frequencies_hz: Vec::new(),
            mass: 0.0,
            start_time: 0.0,
            validity_warned: Arc::new(AtomicBool::new(false)),
        }
    }

    fn get_real(&mut self, vr: ValueReference) -> Result<f64, ModelError> {
        match self.slot(vr).map(|i| self.values[i]) {
            Some(Value::Real(x)) => Ok(x),
            Some(Value::None) => self.output(vr),
            _ => Err(not_a("Real", vr)),
        }
    }

    fn set_real(&mut self, r: ValueReference, value: f64) -> Result<(), ModelError> {
        let Some(i) = self
            .slot(r)
            .filter(|&i| matches!(self.values[i], Value::Real(_)))
        else {
            return Err(not_a("settable Real", r));
        };
        let name = INFO.variable(r).map_or("?", |v| v.name);
        if !value.is_finite() {
            return Err(ModelError::error(format!("{name} = {value} is not finite")));
        }
        if matches!(r, vr::MACH | vr::Q | vr::ALPHA | vr::DELTA) {
            let mut inputs = self.inputs();
            match r {
                vr::MACH => inputs.mach = value,
                vr::Q => inputs.q = value,
                vr::ALPHA => inputs.alpha = value,
                _ => inputs.delta = value,
            }
            if let Some(sim) = &mut self.sim {
                // Validated and applied transactionally (an out-of-envelope flow, or outputs
                // that would not be finite, are rejected). An invalid value (M <= 1, q < 0,
                // |alpha| too large) is an error; a valid one the method cannot handle at
                // this state (detached shock, no equilibrium, non-finite outputs) is
                // discarded. Either way nothing changes.
                sim.set_inputs(inputs).map_err(|e| {
                    let message = format!("{name} = {value}: {e}; the value is not applied");
                    match e {
                        SimulationError::Flow(_) => ModelError::error(message),
                        _ => ModelError::discard(message),
                    }
                })?;
                let mut outputs = self.outputs.take().unwrap_or_else(|| sim.outputs());
                sim.outputs_into(&mut outputs);
                self.outputs = Some(outputs);
                self.flutter = None;
            } else if r == vr::MACH && value <= 1.0 {
                return Err(ModelError::error(format!(
                    "Mach = {value} is not supersonic: Mach must be > 1"
                )));
            } else if r == vr::Q && value < 0.0 {
                return Err(ModelError::error(format!("q = {value} Pa must be >= 0")));
            }
        } else {
            self.sim = None;
        }
        self.values[i] = Value::Real(value);
        Ok(())
    }

    /// Inputs set together (one `fmi2SetReal` of several of Mach, q, alpha, delta after
    /// initialisation) are applied as one new flight condition: one
    /// [`Simulation::set_inputs`], validated and transactional as for one input.
    fn set_reals(
        &mut self,
        vrs: &[ValueReference],
        value: &dyn Fn(usize) -> f64,
    ) -> Option<Result<(), ModelError>> {
        let is_input = |r: &ValueReference| matches!(*r, vr::MACH | vr::Q | vr::ALPHA | vr::DELTA);
        if self.sim.is_none() || !vrs.iter().all(is_input) {
            return None;
        }
        let mut inputs = self.inputs();
        for (i, &r) in vrs.iter().enumerate() {
            let x = value(i);
            if !x.is_finite() {
                let name = INFO.variable(r).map_or("?", |v| v.name);
                return Some(Err(ModelError::error(format!(
                    "{name} = {x} is not finite"
                ))));
            }
            match r {
                vr::MACH => inputs.mach = x,
                vr::Q => inputs.q = x,
                vr::ALPHA => inputs.alpha = x,
                _ => inputs.delta = x,
            }
        }
        let sim = self.sim.as_mut()?;
        if let Err(e) = sim.set_inputs(inputs) {
            let message = format!(
                "Mach = {}, q = {} Pa, alpha = {} rad, delta = {} rad: {e}; the values are not applied",
                inputs.mach, inputs.q, inputs.alpha, inputs.delta
            );
            return Some(Err(match e {
                SimulationError::Flow(_) => ModelError::error(message),
                _ => ModelError::discard(message),
            }));
        }
        let mut outputs = self.outputs.take().unwrap_or_else(|| sim.outputs());
        sim.outputs_into(&mut outputs);
        self.outputs = Some(outputs);
        self.flutter = None;
        for (i, &r) in vrs.iter().enumerate() {
            if let Some(slot) = self.slot(r) {
                self.values[slot] = Value::Real(value(i));
            }
        }
        Some(Ok(()))
    }

    fn get_integer(&mut self, vr: ValueReference) -> Result<i32, ModelError> {
        match self.slot(vr).map(|i| self.values[i]) {
            Some(Value::Integer(x)) => Ok(x),
            _ => Err(not_a("Integer", vr)),
        }
    }

    fn set_integer(&mut self, vr: ValueReference, value: i32) -> Result<(), ModelError> {
        match self.slot(vr) {
            Some(i) if matches!(self.values[i], Value::Integer(_)) => {
                self.values[i] = Value::Integer(value);
                self.sim = None;
                Ok(())
            }
            _ => Err(not_a("Integer", vr)),
        }
    }

    fn get_boolean(&mut self, vr: ValueReference) -> Result<bool, ModelError> {
        match self.slot(vr).map(|i| self.values[i]) {
            Some(Value::Boolean(x)) => Ok(x),
            _ => Err(not_a("Boolean", vr)),
        }
    }

    fn set_boolean(&mut self, vr: ValueReference, value: bool) -> Result<(), ModelError> {
        match self.slot(vr) {
            Some(i) if matches!(self.values[i], Value::Boolean(_)) => {
                self.values[i] = Value::Boolean(value);
                self.sim = None;
                Ok(())
            }
            _ => Err(not_a("Boolean", vr)),
        }
    }

    /// The exact derivatives of the outputs with respect to the inputs at the current state
    /// ([`crate::coupling::simulation::output_derivatives`]): the loads' outputs in Mach, q, alpha (dual
    /// numbers), the actuator moment in delta; the state's outputs (tip deflections and
    /// twist, x[k], fin rotation) have none. q_flutter and flutter_frequency are the flutter
    /// tracker's first-order expansion in Mach and alpha ([`crate::coupling::stability::flutter_tracking`]):
    /// their derivatives are its sensitivities, and flutter_margin = 1 - q/q_flutter's follow;
    /// the ZW margin and the smallest damping ratio are the first-order expansion about
    /// their last linearisation ([`crate::coupling::simulation::flutter_outputs`]): their
    /// derivatives are its sensitivities in Mach, q and alpha; the limit cycle is held
    /// within the same ranges: zero.
    fn directional_derivative(
        &mut self,
        unknowns: &[ValueReference],
        knowns: &[ValueReference],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        use crate::coupling::simulation::output_derivatives::{output_jacobian, DerivativeError};
        if self.sim.is_none() {
            self.build()?;
        }
        let flutter = [vr::FLUTTER_MARGIN, vr::Q_FLUTTER, vr::FLUTTER_FREQUENCY];
        // q_F and f_F follow the tracker's first-order expansion in (Mach, alpha); the
        // margin 1 - q/q_F: -1/q_F in q, q/q_F^2 times q_F's sensitivity in Mach and alpha
        let (q_f, g) = if unknowns.iter().any(|u| flutter.contains(u)) {
            let f = self.flutter_outputs()?;
            let sim = self
                .sim
                .as_mut()
                .ok_or_else(|| ModelError::error("the model is not initialised"))?;
            let g = sim
                .flutter_sensitivities()
                .map_err(|e| ModelError::discard(e.to_string()))?;
            (f.q_flutter, g)
        } else {
            (0.0, [0.0; 4])
        };
        let stability = [vr::ZW_FLUTTER_MARGIN, vr::MIN_DAMPING_RATIO];
        let s = if unknowns.iter().any(|u| stability.contains(u)) {
            self.flutter_outputs()?;
            self.sim
                .as_mut()
                .ok_or_else(|| ModelError::error("the model is not initialised"))?
                .stability_sensitivities()
                .map_err(|e| ModelError::discard(e.to_string()))?
        } else {
            [0.0; 6]
        };
        let q = self.inputs().q;
        let margin = if q_f > 0.0 {
            let k = q / (q_f * q_f);
            [k * g[0], -1.0 / q_f, k * g[1], 0.0]
        } else {
            [0.0; 4]
        };
        let sim = self
            .sim
            .as_mut()
            .ok_or_else(|| ModelError::error("the model is not initialised"))?;
        let j = output_jacobian(sim).map_err(|e| match e {
            DerivativeError::Formulation => ModelError::error(e.to_string()),
            _ => ModelError::discard(e.to_string()),
        })?;
        let column = |k: ValueReference| match k {
            vr::MACH => Some(0),
            vr::Q => Some(1),
            vr::ALPHA => Some(2),
            vr::DELTA => Some(3),
            _ => None,
        };
        for (o, &u) in out.iter_mut().zip(unknowns) {
            let row = match u {
                vr::HINGE_MOMENT => j.hinge_moment,
                vr::CN => j.cn,
                vr::CA => j.ca,
                vr::CM => j.cm,
                vr::CL => j.cl,
                vr::CD => j.cd,
                vr::CH => j.ch,
                vr::ACTUATOR_MOMENT => j.actuator_moment,
                vr::FLUTTER_MARGIN => margin,
                vr::Q_FLUTTER => [g[0], 0.0, g[1], 0.0],
                vr::FLUTTER_FREQUENCY => [g[2], 0.0, g[3], 0.0],
                vr::ZW_FLUTTER_MARGIN => [s[0], s[1], s[2], 0.0],
                vr::MIN_DAMPING_RATIO => [s[3], s[4], s[5], 0.0],
                _ => [0.0; 4],
            };
            let mut sum = 0.0;
            for (&k, &s) in knowns.iter().zip(seed) {
                let c = column(k).ok_or_else(|| {
                    ModelError::error(format!("value reference {k} is not an input"))
                })?;
                sum += row[c] * s;
            }
            *o = sum;
        }
        Ok(())
    }

    fn enter_initialization(&mut self, experiment: &Experiment) -> Result<(), ModelError> {
        self.start_time = experiment.start_time;
        self.sim = None;
        Ok(())
    }

    fn exit_initialization(&mut self, log: &mut dyn Logger) -> Result<(), ModelError> {
        if self.sim.is_none() {
            self.build()?;
        }
        if let Some(o) = &self.outputs {
            self.check_validity(o, log);
        }
        if log.enabled(LogCategory::Events) {
            if let Some(sim) = &self.sim {
                log.log(
                    LogCategory::Events,
                    &format!(
                        "model ready: {} modes, f1 = {:.3} Hz, mass = {:.5} kg, internal dt = {:.4e} s",
                        self.frequencies_hz.len(),
                        self.frequencies_hz.first().copied().unwrap_or(0.0),
                        self.mass,
                        sim.dt()
                    ),
                );
                log_reduced_loads(sim, log);
            }
        }
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, log: &mut dyn Logger) -> Result<(), ModelError> {
        let sim = self
            .sim
            .as_mut()
            .ok_or_else(|| ModelError::error("the model is not initialised"))?;
        // The sub-step count of Simulation::advance, checked before any work.
        let dt = sim.dt();
        let substeps = (h / dt * (1.0 - 1e-12)).ceil();
        if substeps.is_nan() || substeps > MAX_SUBSTEPS_PER_DO_STEP {
            return Err(ModelError::discard(format!(
                "communicationStepSize = {h} s needs {substeps:e} internal steps of \
                 {dt:e} s (solver.dt), more than the limit of {MAX_SUBSTEPS_PER_DO_STEP:e} \
                 per fmi2DoStep; retry with a communication step of at most {:e} s",
                MAX_SUBSTEPS_PER_DO_STEP * dt
            )));
        }
        // Transactional: on error (outputs that would not be finite included) the
        // simulation is at the last good communication point.
        // (a model is only ever fitted where there is none: a step that ends with one it
        // did not start with fitted it)
        let fitted = |sim: &Simulation| matches!(sim.load_evaluations(), Some((Some(_), _)));
        let before = fitted(sim);
        sim.advance(h).map_err(step_error)?;
        if fitted(sim) && !before {
            log_reduced_loads(sim, log);
        }
        // (into the previous outputs' buffers: a step allocates nothing)
        let mut outputs = self.outputs.take().unwrap_or_else(|| sim.outputs());
        sim.outputs_into(&mut outputs);
        self.check_validity(&outputs, log);
        self.outputs = Some(outputs);
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        let mut w = Writer::new(out);
        w.u8(STATE_VERSION);
        w.u32(self.values.len() as u32);
        for v in &self.values {
            match *v {
                Value::Real(x) => {
                    w.u8(0);
                    w.f64(x);
                }
                Value::Integer(i) => {
                    w.u8(1);
                    w.i32(i);
                }
                Value::Boolean(b) => {
                    w.u8(2);
                    w.bool(b);
                }
                Value::None => w.u8(3),
            }
        }
        w.f64(self.start_time);
        match &self.sim {
            None => w.bool(false),
            Some(sim) => {
                w.bool(true);
                let mut data = Vec::new();
                sim.write_state(&mut data);
                w.u32(data.len() as u32);
                data.iter().for_each(|x| w.f64(*x));
            }
        }
    }

    fn deserialize(bytes: &[u8]) -> Result<Self, ModelError> {
        let mut model = Self::new();
        let data = (|| -> Result<Option<Vec<f64>>, StateFormatError> {
            let mut r = Reader::new(bytes);
            if r.u8("model version")? != STATE_VERSION {
                return Err(StateFormatError::InvalidValue {
                    field: "model version",
                });
            }
            let n = r.u32("value count")? as usize;
            if n != VARIABLES.len() {
                return Err(StateFormatError::InvalidValue {
                    field: "value count",
                });
            }
            for slot in model.values.iter_mut() {
                *slot = match r.u8("value tag")? {
                    0 => Value::Real(r.f64("real value")?),
                    1 => Value::Integer(r.i32("integer value")?),
                    2 => Value::Boolean(r.bool("boolean value")?),
                    3 => Value::None,
                    _ => return Err(StateFormatError::InvalidValue { field: "value tag" }),
                };
            }
            model.start_time = r.f64("start time")?;
            if !model.start_time.is_finite() {
                return Err(StateFormatError::InvalidValue {
                    field: "start time",
                });
            }
            let data = if r.bool("initialized")? {
                let len = r.u32("simulation state length")? as usize;
                if len > bytes.len() {
                    return Err(StateFormatError::InvalidValue {
                        field: "simulation state length",
                    });
                }
                Some(
                    (0..len)
                        .map(|_| r.f64("simulation state"))
                        .collect::<Result<Vec<f64>, _>>()?,
                )
            } else {
                None
            };
            r.finish()?;
            Ok(data)
        })()
        .map_err(|e| ModelError::error(e.to_string()))?;
        // The bytes passed the container's checksum, but they may still have been made by
        // hand: every value must be one that fmi2Set* would have accepted.
        for (v, value) in VARIABLES.iter().zip(&model.values) {
            check_stored_value(v, *value).map_err(|m| {
                ModelError::error(format!("serialized FMU state: {m}; nothing loaded"))
            })?;
        }
        if let Some(data) = data {
            model.build()?;
            let sim = model
                .sim
                .as_mut()
                .ok_or_else(|| ModelError::error("state restore failed"))?;
            sim.read_state(&data).map_err(ModelError::error)?;
            let outputs = sim.outputs();
            if !outputs.is_finite() {
                return Err(ModelError::error(
                    "serialized FMU state gives non-finite outputs; nothing loaded",
                ));
            }
            model.outputs = Some(outputs);
            // Inputs restored into the simulation are the authoritative ones.
            let inputs = sim.inputs();
            for (vr_, v) in [
                (vr::MACH, inputs.mach),
                (vr::Q, inputs.q),
                (vr::ALPHA, inputs.alpha),
                (vr::DELTA, inputs.delta),
            ] {
                if let Some(i) = model.slot(vr_) {
                    model.values[i] = Value::Real(v);
                }
            }
        }
        Ok(model)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::NullLogger;

    #[test]
    fn all_real_outputs_after_a_step() {
        let mut m = FinModel::new();
        m.set_real(vr::INITIAL_MODAL_VELOCITY, 0.3).unwrap();
        m.enter_initialization(&Experiment::default()).unwrap();
        m.exit_initialization(&mut NullLogger).unwrap();
        m.set_real(vr::Q, 60e3).unwrap();
        m.do_step(0.0, 1e-3, &mut NullLogger).unwrap();
        for v in VARIABLES {
            if let Some(Start::Real(_)) | None = v.start {
                if let Err(e) = m.get_real(v.value_reference) {
                    panic!("{}: {e}", v.name);
                }
            }
        }
    }
}
