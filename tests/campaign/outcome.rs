//! Classification of the outcome of each stage by the *type* of its result or error.
//!
//! * Results: the stage answered (for `flutter`: a crossing, flutter at or below the lowest
//!   resolved q, or no flutter in the range).
//! * Answers: a typed physics or definition error that names its cause: a detached shock,
//!   subsonic flow behind a shock, an expansion past the Prandtl–Meyer maximum, static
//!   divergence (singular aeroelastic stiffness), an input outside the method's validity
//!   (a [`FinError`] or [`FlowError`]). Expected for some valid inputs; not a defect.
//! * Defects: a numerical failure (normal modes, eigenvalues, an equilibrium or coupling
//!   iteration that does not converge without a physical cause), a non-finite value, a
//!   panic, a flutter search outside the standard atmosphere, or an FMU that disagrees with
//!   the Rust API it wraps. Each is a bug to fix.

use aerofin::aerodynamics::gas::free_stream::FlowError;
use aerofin::aerodynamics::lifting_surface::LiftingSurfaceError;
use aerofin::aerodynamics::strip::shock_expansion::{EnvelopeLimit, OutOfEnvelope};
use aerofin::coupling::equilibrium::EquilibriumError;
use aerofin::coupling::loads::correction::CorrectionError;
use aerofin::coupling::marching::newmark::StepError;
use aerofin::coupling::simulation::SimulationError;
use aerofin::coupling::stability::flutter::{FlutterLocation, FlutterResult};
use aerofin::coupling::stability::linearisation::StabilityError;
use aerofin::geometry::fin::FinError;
use aerofin::structure::modes::ModesError;

/// The class of a stage's outcome.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Class {
    // ---- results ----
    Ok,
    /// `flutter`: Re λ crosses zero inside the range.
    FlutterCrossing,
    /// `flutter`: unstable at the lowest resolved q already.
    FlutterAtOrBelowLowest,
    /// `flutter`: stable over the range.
    NoFlutterInRange,
    /// Not run: a stage it needs failed.
    Skipped,
    // ---- answers ----
    DetachedShock,
    SubsonicBehindShock,
    ExpansionPastMaximumTurn,
    StaticDivergence,
    DefinitionOutsideValidity,
    FlowOutsideValidity,
    // ---- defects ----
    Defect(Defect),
}

/// What kind of defect.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Defect {
    NormalModes,
    Eigenvalues,
    EquilibriumNotConverged,
    CouplingNotConverged,
    NonFinite,
    Panic,
    /// The flutter search left the standard atmosphere, or rejected its own settings.
    FlutterSearchRange,
    /// The FMU's status or values differ from the Rust API's.
    FmuMismatch,
    /// The lifting-surface correction could not be built (boxes, frequency range, fit).
    Correction,
    /// The p-k iteration of a mode did not converge.
    FlutterNotConverged,
}

impl Class {
    pub fn is_defect(self) -> bool {
        matches!(self, Class::Defect(_))
    }
    pub fn is_answer(self) -> bool {
        matches!(
            self,
            Class::DetachedShock
                | Class::SubsonicBehindShock
                | Class::ExpansionPastMaximumTurn
                | Class::StaticDivergence
                | Class::DefinitionOutsideValidity
                | Class::FlowOutsideValidity
        )
    }
    pub fn name(self) -> String {
        match self {
            Class::Ok => "ok".into(),
            Class::FlutterCrossing => "flutter (crossing)".into(),
            Class::FlutterAtOrBelowLowest => "flutter at or below the lowest q".into(),
            Class::NoFlutterInRange => "no flutter in the q range".into(),
            Class::Skipped => "skipped (a stage it needs failed)".into(),
            Class::DetachedShock => "answer: detached shock".into(),
            Class::SubsonicBehindShock => "answer: subsonic flow behind a shock".into(),
            Class::ExpansionPastMaximumTurn => "answer: expansion past nu_max".into(),
            Class::StaticDivergence => "answer: static divergence".into(),
            Class::DefinitionOutsideValidity => "answer: fin definition outside validity".into(),
            Class::FlowOutsideValidity => "answer: flight condition outside validity".into(),
            Class::Defect(d) => format!("DEFECT: {d:?}"),
        }
    }
}

pub fn envelope(e: &OutOfEnvelope) -> Class {
    match e.limit {
        EnvelopeLimit::Detached { .. } => Class::DetachedShock,
        EnvelopeLimit::Subsonic => Class::SubsonicBehindShock,
        EnvelopeLimit::MaximumTurn { .. } => Class::ExpansionPastMaximumTurn,
        EnvelopeLimit::NonFinite => Class::Defect(Defect::NonFinite),
    }
}

pub fn fin(_: &FinError) -> Class {
    Class::DefinitionOutsideValidity
}

pub fn modes(_: &ModesError) -> Class {
    Class::Defect(Defect::NormalModes)
}

pub fn flow(_: &FlowError) -> Class {
    Class::FlowOutsideValidity
}

pub fn equilibrium(e: &EquilibriumError) -> Class {
    match e {
        EquilibriumError::Aerodynamics(o) => envelope(o),
        EquilibriumError::SingularJacobian { .. } | EquilibriumError::Divergence { .. } => {
            Class::StaticDivergence
        }
        EquilibriumError::NotConverged { .. } => Class::Defect(Defect::EquilibriumNotConverged),
    }
}

pub fn step(e: &StepError) -> Class {
    match e {
        StepError::Aerodynamics(o) => envelope(o),
        StepError::NotConverged { .. } => Class::Defect(Defect::CouplingNotConverged),
        StepError::NonFinite => Class::Defect(Defect::NonFinite),
    }
}

pub fn stability(e: &StabilityError) -> Class {
    match e {
        // The search chooses its q: leaving the atmosphere is its defect.
        StabilityError::Flow(FlowError::Atmosphere(_)) => Class::Defect(Defect::FlutterSearchRange),
        StabilityError::Flow(f) => flow(f),
        StabilityError::Equilibrium { error, .. } => equilibrium(error),
        StabilityError::Eigen(_) => Class::Defect(Defect::Eigenvalues),
        StabilityError::Setting { .. } => Class::Defect(Defect::FlutterSearchRange),
        StabilityError::Correction(c) => correction(c),
        StabilityError::PkNotConverged { .. } => Class::Defect(Defect::FlutterNotConverged),
    }
}

pub fn simulation(e: &SimulationError) -> Class {
    match e {
        SimulationError::Flow(f) => flow(f),
        SimulationError::Modes(m) => modes(m),
        SimulationError::Equilibrium(q) => equilibrium(q),
        SimulationError::Step { error, .. } => step(error),
        SimulationError::Stability(s) => stability(s),
        SimulationError::NonFiniteOutputs { .. } => Class::Defect(Defect::NonFinite),
        SimulationError::Correction(c) => correction(c),
        // The campaign does not run the limit-cycle analysis.
        SimulationError::Lco(_) => Class::Defect(Defect::FlutterSearchRange),
        // The campaign passes valid settings.
        SimulationError::Setting { .. } => Class::Defect(Defect::FlutterSearchRange),
    }
}

/// The lifting-surface correction: a planform or Mach number it cannot take is outside
/// the method's validity (the fin and flow validity of [`FinError`] and [`FlowError`]
/// should have caught it first); anything else is a numerical failure.
pub fn correction(e: &CorrectionError) -> Class {
    match e {
        CorrectionError::LiftingSurface(LiftingSurfaceError::Planform { .. }) => {
            Class::DefinitionOutsideValidity
        }
        CorrectionError::LiftingSurface(LiftingSurfaceError::Mach { .. }) => {
            Class::FlowOutsideValidity
        }
        _ => Class::Defect(Defect::Correction),
    }
}

pub fn flutter_result(r: &FlutterResult) -> Class {
    let finite = r.sweep.iter().all(|p| {
        p.q.is_finite()
            && p.modes.iter().all(|m| {
                m.frequency_hz.is_finite()
                    && m.damping_ratio.is_finite()
                    && m.eigenvalue.re.is_finite()
            })
    }) && r.q_flutter.is_none_or(f64::is_finite)
        && r.frequency_hz.is_none_or(f64::is_finite);
    if !finite {
        return Class::Defect(Defect::NonFinite);
    }
    match r.location {
        None => Class::NoFlutterInRange,
        Some(FlutterLocation::Crossing) => Class::FlutterCrossing,
        Some(FlutterLocation::AtOrBelowLowest) => Class::FlutterAtOrBelowLowest,
    }
}
