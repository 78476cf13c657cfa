//! The checks of every `fmi2Set*`/`fmi2Get*` against the variable table (FMI 2.0 section
//! 2.1.7, section 2.2.7 and the table of section 4.2.4): whether a variable may be set in
//! the current state, whether a value has the variable's type and lies within its bounds,
//! and the lookup of a value reference.

use super::calling_sequence::{Call, Phase};
use super::model_api::{CoSimModel, ModelError};
use super::variables::ValueReference;
use super::variables::{BaseType, Causality, Initial, Kind, ModelInfo, Variability, Variable};

/// A scalar value in transit between the C API and the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scalar {
    /// `fmi2Real`.
    Real(f64),
    /// `fmi2Integer` (also enumerations).
    Integer(i32),
    /// `fmi2Boolean`.
    Boolean(bool),
}

pub(super) fn settable(v: &Variable, phase: Phase) -> Result<(), String> {
    // FMI 2.0 section 4.2.4 table, footnotes on fmi2SetXXX.
    let ok = match phase {
        Phase::Instantiated => {
            v.causality == Causality::Input
                || (v.variability != Variability::Constant
                    && matches!(v.initial, Some(Initial::Exact | Initial::Approx)))
        }
        Phase::InitializationMode => {
            v.causality == Causality::Input
                || (v.variability != Variability::Constant
                    && matches!(v.initial, Some(Initial::Exact)))
        }
        Phase::StepComplete => {
            v.causality == Causality::Input
                || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        _ => false,
    };
    if ok {
        return Ok(());
    }
    let why = match v.causality {
        Causality::Output | Causality::CalculatedParameter => format!(
            "it is a {} computed by the model and cannot be set",
            v.causality.name()
        ),
        Causality::Parameter => format!(
            "it is a parameter with variability {}, which may be set only before \
             fmi2ExitInitializationMode",
            v.variability.name()
        ),
        Causality::Input => "inputs cannot be set in this state".to_string(),
    };
    Err(format!(
        "cannot set {} (value reference {}) in state {}: {}",
        v.name,
        v.value_reference,
        phase.name(),
        why
    ))
}

pub(super) fn check_value(v: &Variable, value: Scalar) -> Result<(), String> {
    let (x, shown) = match value {
        Scalar::Real(x) => {
            if !x.is_finite() {
                return Err(format!(
                    "{} = {x} rejected: the value must be finite",
                    v.name
                ));
            }
            (x, format!("{x}"))
        }
        Scalar::Integer(i) => {
            if let Kind::Enumeration(t) = v.kind {
                if t.item(i).is_none() {
                    let items: Vec<String> = t
                        .items
                        .iter()
                        .map(|it| format!("{} = {}", it.value, it.name))
                        .collect();
                    return Err(format!(
                        "{} = {i} is not an item of enumeration {} (items: {})",
                        v.name,
                        t.name,
                        items.join(", ")
                    ));
                }
            }
            (f64::from(i), i.to_string())
        }
        Scalar::Boolean(_) => return Ok(()),
    };
    if let Some(min) = v.min {
        if x < min {
            return Err(format!(
                "{} = {shown} rejected: below its minimum {}",
                v.name,
                super::model_description::format_bound(v, min)
            ));
        }
    }
    if let Some(max) = v.max {
        if x > max {
            return Err(format!(
                "{} = {shown} rejected: above its maximum {}",
                v.name,
                super::model_description::format_bound(v, max)
            ));
        }
    }
    Ok(())
}

pub(super) fn lookup(
    info: &ModelInfo,
    call: Call,
    base: BaseType,
    vr: ValueReference,
) -> Result<&'static Variable, String> {
    let v = info
        .variable(vr)
        .ok_or_else(|| format!("{}: unknown value reference {vr}", call.name()))?;
    if v.kind.base_type() != base {
        return Err(format!(
            "{}: value reference {vr} ({}) is a {} variable, not {}",
            call.name(),
            v.name,
            v.kind.element(),
            base.name()
        ));
    }
    Ok(v)
}

pub(super) fn model_get<M: CoSimModel>(
    model: &mut M,
    base: BaseType,
    vr: ValueReference,
) -> Result<Scalar, ModelError> {
    match base {
        BaseType::Real => model.get_real(vr).map(Scalar::Real),
        BaseType::Integer => model.get_integer(vr).map(Scalar::Integer),
        BaseType::Boolean => model.get_boolean(vr).map(Scalar::Boolean),
        BaseType::String => Err(ModelError::error("strings are not scalars")),
    }
}

pub(super) fn model_set<M: CoSimModel>(
    model: &mut M,
    vr: ValueReference,
    v: Scalar,
) -> Result<(), ModelError> {
    match v {
        Scalar::Real(x) => model.set_real(vr, x),
        Scalar::Integer(i) => model.set_integer(vr, i),
        Scalar::Boolean(b) => model.set_boolean(vr, b),
    }
}
