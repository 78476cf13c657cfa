//! Scalar variables as data: the types a model's variable table is written in, and
//! [`ModelInfo`], what a model declares about itself (its identity, its variable table,
//! its enumeration types, its default experiment and documentation).
//!
//! `modelDescription.xml` (`<ModelVariables>`, `<ModelStructure>`), the documentation's
//! variable table, the GUID, and the glue's checks in `fmi2Set*`/`fmi2Get*` are all derived
//! from the model's table; nothing here names a particular model's variables (the fin's
//! table is `crate::model::variables`).
//!
//! FMI 2.0 references: section 2.2.7 "Definition of Model Variables" (causality,
//! variability, initial, and the table of their allowed combinations), section 2.2.3
//! "Definition of Types" (enumerations), section 2.2.8 "Definition of the Model Structure".
//!
//! The table is ordered by value reference (a unit test checks it), so lookup is a binary
//! search, and a variable's index in `<ModelVariables>` (1-based, used by the model
//! structure) is its position in the table plus one.

/// A value reference (FMI 2.0 section 2.2.7, attribute `valueReference`).
pub type ValueReference = u32;

/// `causality` (FMI 2.0 section 2.2.7). The values a Co-Simulation FMU of this crate uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Causality {
    /// `parameter`: independent, set by the user.
    Parameter,
    /// `calculatedParameter`: computed from parameters during initialization.
    CalculatedParameter,
    /// `input`.
    Input,
    /// `output`.
    Output,
}

impl Causality {
    /// The attribute value.
    pub const fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

/// `variability` (FMI 2.0 section 2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variability {
    /// `constant`.
    Constant,
    /// `fixed`: set only before the end of initialization.
    Fixed,
    /// `tunable`: may also change between steps.
    Tunable,
    /// `discrete`.
    Discrete,
    /// `continuous` (Real only).
    Continuous,
}

impl Variability {
    /// The attribute value.
    pub const fn name(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// `initial` (FMI 2.0 section 2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Initial {
    /// `exact`: the start value is the initial value.
    Exact,
    /// `approx`: the start value is an iteration start.
    Approx,
    /// `calculated`: computed during initialization; no start value.
    Calculated,
}

impl Initial {
    /// The attribute value.
    pub const fn name(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// One item of an enumeration type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnumerationItem {
    /// `name`.
    pub name: &'static str,
    /// `value`.
    pub value: i32,
    /// `description`.
    pub description: &'static str,
}

/// An enumeration `SimpleType` of `<TypeDefinitions>` (FMI 2.0 section 2.2.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnumerationType {
    /// The type's `name`, referenced by `declaredType`.
    pub name: &'static str,
    /// `description`.
    pub description: &'static str,
    /// The items.
    pub items: &'static [EnumerationItem],
}

impl EnumerationType {
    /// The item with this value, if any.
    pub fn item(&self, value: i32) -> Option<&'static EnumerationItem> {
        self.items.iter().find(|i| i.value == value)
    }
}

/// The type of a variable (the element inside `<ScalarVariable>`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// `<Real>`.
    Real,
    /// `<Integer>`.
    Integer,
    /// `<Boolean>`.
    Boolean,
    /// `<String>`.
    String,
    /// `<Enumeration declaredType=...>`.
    Enumeration(&'static EnumerationType),
}

/// The base type of the C API through which a variable is accessed (`fmi2GetReal`, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BaseType {
    /// `fmi2GetReal`/`fmi2SetReal`.
    Real,
    /// `fmi2GetInteger`/`fmi2SetInteger` (also enumerations).
    Integer,
    /// `fmi2GetBoolean`/`fmi2SetBoolean`.
    Boolean,
    /// `fmi2GetString`/`fmi2SetString`.
    String,
}

impl BaseType {
    /// The type's name as used in messages and in the XML element.
    pub const fn name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }
}

impl Kind {
    /// The C-API base type.
    pub const fn base_type(self) -> BaseType {
        match self {
            Kind::Real => BaseType::Real,
            Kind::Integer | Kind::Enumeration(_) => BaseType::Integer,
            Kind::Boolean => BaseType::Boolean,
            Kind::String => BaseType::String,
        }
    }

    /// The XML element name.
    pub const fn element(self) -> &'static str {
        match self {
            Kind::Real => "Real",
            Kind::Integer => "Integer",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
            Kind::Enumeration(_) => "Enumeration",
        }
    }
}

/// A start value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// For `Real`.
    Real(f64),
    /// For `Integer` and `Enumeration`.
    Integer(i32),
    /// For `Boolean`.
    Boolean(bool),
    /// For `String`.
    String(&'static str),
}

/// One `ScalarVariable`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    /// `name` (structured naming convention: `planform.span`, `x[3]`).
    pub name: &'static str,
    /// `valueReference`.
    pub value_reference: ValueReference,
    /// The type.
    pub kind: Kind,
    /// `causality`.
    pub causality: Causality,
    /// `variability`.
    pub variability: Variability,
    /// `initial`; `None` where the attribute is not allowed (inputs).
    pub initial: Option<Initial>,
    /// `start`; `None` where not allowed (`initial = calculated`).
    pub start: Option<Start>,
    /// `min` (Real and Integer).
    pub min: Option<f64>,
    /// `max` (Real and Integer).
    pub max: Option<f64>,
    /// `unit` (Real), a unit of `model_description::UNITS`.
    pub unit: Option<&'static str>,
    /// `displayUnit` (Real), a display unit of `unit`.
    pub display_unit: Option<&'static str>,
    /// `description`.
    pub description: &'static str,
}

impl Variable {
    pub const fn new(
        kind: Kind,
        name: &'static str,
        vr: ValueReference,
        desc: &'static str,
    ) -> Self {
        Self {
            name,
            value_reference: vr,
            kind,
            causality: Causality::Output,
            variability: Variability::Continuous,
            initial: Some(Initial::Calculated),
            start: None,
            min: None,
            max: None,
            unit: None,
            display_unit: None,
            description: desc,
        }
    }
    pub const fn real(name: &'static str, vr: ValueReference, desc: &'static str) -> Self {
        Self::new(Kind::Real, name, vr, desc)
    }
    pub const fn integer(name: &'static str, vr: ValueReference, desc: &'static str) -> Self {
        Self::new(Kind::Integer, name, vr, desc)
    }
    pub const fn boolean(name: &'static str, vr: ValueReference, desc: &'static str) -> Self {
        Self::new(Kind::Boolean, name, vr, desc)
    }
    pub const fn enumeration(
        ty: &'static EnumerationType,
        name: &'static str,
        vr: ValueReference,
        desc: &'static str,
    ) -> Self {
        Self::new(Kind::Enumeration(ty), name, vr, desc)
    }
    /// A continuous input with a start value.
    pub const fn input(mut self, start: f64) -> Self {
        self.causality = Causality::Input;
        self.variability = Variability::Continuous;
        self.initial = None;
        self.start = Some(Start::Real(start));
        self
    }
    /// A continuous output, calculated during initialization.
    pub const fn output(mut self) -> Self {
        self.causality = Causality::Output;
        self.variability = Variability::Continuous;
        self.initial = Some(Initial::Calculated);
        self.start = None;
        self
    }
    /// A fixed parameter with an exact start value.
    pub const fn parameter(mut self, start: Start) -> Self {
        self.causality = Causality::Parameter;
        self.variability = Variability::Fixed;
        self.initial = Some(Initial::Exact);
        self.start = Some(start);
        self
    }
    /// A fixed calculated parameter.
    pub const fn calculated_parameter(mut self) -> Self {
        self.causality = Causality::CalculatedParameter;
        self.variability = Variability::Fixed;
        self.initial = Some(Initial::Calculated);
        self.start = None;
        self
    }
    pub const fn unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }
    pub const fn display(mut self, display_unit: &'static str) -> Self {
        self.display_unit = Some(display_unit);
        self
    }
    pub const fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }
    pub const fn max(mut self, max: f64) -> Self {
        self.max = Some(max);
        self
    }
}

/// Whether this combination of causality, variability and initial is one FMI 2.0 allows
/// (section 2.2.7, the table of combinations and the table of allowed `initial` values),
/// and whether the start value is present exactly when required.
pub fn combination_is_valid(v: &Variable) -> bool {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    let initial_ok = match (v.causality, v.variability) {
        (C::Parameter, V::Fixed | V::Tunable) => matches!(v.initial, Some(I::Exact)),
        (C::CalculatedParameter, V::Fixed | V::Tunable) => {
            matches!(v.initial, Some(I::Approx | I::Calculated))
        }
        (C::Input, V::Discrete | V::Continuous) => v.initial.is_none(),
        (C::Output, V::Constant) => matches!(v.initial, Some(I::Exact)),
        (C::Output, V::Discrete | V::Continuous) => v.initial.is_some(),
        _ => false,
    };
    let continuous_ok = v.variability != V::Continuous || v.kind == Kind::Real;
    let start_required = matches!(v.causality, C::Input | C::Parameter)
        || matches!(v.initial, Some(I::Exact | I::Approx));
    let start_ok = if start_required {
        v.start.is_some()
    } else {
        v.start.is_none()
    };
    let start_type_ok = matches!(
        (v.start, v.kind.base_type()),
        (None, _)
            | (Some(Start::Real(_)), BaseType::Real)
            | (Some(Start::Integer(_)), BaseType::Integer)
            | (Some(Start::Boolean(_)), BaseType::Boolean)
            | (Some(Start::String(_)), BaseType::String)
    );
    initial_ok && continuous_ok && start_ok && start_type_ok
}

/// What a model declares about itself: everything of `modelDescription.xml` that is the
/// model's (the FMI layer adds its capability flags, log categories and units).
#[derive(Clone, Copy, Debug)]
pub struct ModelInfo {
    /// `modelIdentifier`: the name of the shared library.
    pub model_identifier: &'static str,
    /// `modelName`.
    pub model_name: &'static str,
    /// `description`.
    pub description: &'static str,
    /// The variable table, ordered by value reference.
    pub variables: &'static [Variable],
    /// The enumeration types the table uses (`<TypeDefinitions>`).
    pub enumeration_types: &'static [&'static EnumerationType],
    /// `<DefaultExperiment>`.
    pub default_experiment: DefaultExperiment,
    /// The model's section of `documentation/index.html`: an HTML fragment (method,
    /// validity, validation) inserted verbatim.
    pub documentation_html: &'static str,
}

/// `<DefaultExperiment>` (FMI 2.0 section 2.2.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    /// `startTime` \[s\].
    pub start_time: f64,
    /// `stopTime` \[s\].
    pub stop_time: f64,
    /// `stepSize` \[s\] (the communication step a master should use).
    pub step_size: f64,
}

impl ModelInfo {
    /// The variable with this value reference (binary search: the table is ordered).
    pub fn variable(&self, value_reference: ValueReference) -> Option<&'static Variable> {
        let table = self.variables;
        table
            .binary_search_by_key(&value_reference, |v| v.value_reference)
            .ok()
            .map(|i| &table[i])
    }

    /// The variable with this name.
    pub fn by_name(&self, name: &str) -> Option<&'static Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The 1-based index of a variable in `<ModelVariables>`.
    pub fn index_of(&self, value_reference: ValueReference) -> Option<usize> {
        self.variables
            .binary_search_by_key(&value_reference, |v| v.value_reference)
            .ok()
            .map(|i| i + 1)
    }

    /// The table's own consistency, as the FMI layer relies on it: ordered by value
    /// reference, unique names, every combination allowed by FMI 2.0, start values within
    /// their bounds and enumeration items, display units only with units. The first
    /// violation, named.
    pub fn check(&self) -> Result<(), String> {
        for w in self.variables.windows(2) {
            if w[0].value_reference >= w[1].value_reference {
                return Err(format!("{} and {} out of order", w[0].name, w[1].name));
            }
        }
        let mut names: Vec<&str> = self.variables.iter().map(|v| v.name).collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("{} appears twice", w[0]));
        }
        for v in self.variables {
            if !combination_is_valid(v) {
                return Err(format!("{} has an invalid combination", v.name));
            }
            let start = match v.start {
                Some(Start::Real(x)) => Some(x),
                Some(Start::Integer(i)) => Some(f64::from(i)),
                _ => None,
            };
            if let Some(s) = start {
                if !s.is_finite() || v.min.is_some_and(|m| s < m) || v.max.is_some_and(|m| s > m) {
                    return Err(format!("{}: start {s} outside its bounds", v.name));
                }
            }
            if let (Kind::Enumeration(t), Some(Start::Integer(i))) = (v.kind, v.start) {
                if t.item(i).is_none() {
                    return Err(format!(
                        "{}: start {i} is not an item of {}",
                        v.name, t.name
                    ));
                }
                if !self.enumeration_types.iter().any(|e| e.name == t.name) {
                    return Err(format!("{}: type {} is not declared", v.name, t.name));
                }
            }
            if v.display_unit.is_some() && v.unit.is_none() {
                return Err(format!("{}: displayUnit without unit", v.name));
            }
        }
        Ok(())
    }
}
