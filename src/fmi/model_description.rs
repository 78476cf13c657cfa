//! Everything `modelDescription.xml` says, as data (no XML here: the `fmu-build` crate
//! writes the file with `quick-xml` from these items), and the GUID derived from it.
//!
//! FMI 2.0 references: section 2.2.1 "Definition of an FMU (fmiModelDescription)",
//! 2.2.2 "Definition of Units (UnitDefinitions)", 2.2.4 "Definition of Log Categories",
//! 2.2.5 "Definition of a Default Experiment", 2.2.8 "Definition of the Model Structure",
//! 4.3.1 "Co-Simulation" capability flags.

use super::model_api::LogCategory;
use super::variables::{Causality, Initial, Kind, ModelInfo, Start, Variable};
use std::fmt::Write as _;

/// `fmiVersion`.
pub const FMI_VERSION: &str = "2.0";
/// `version` of the model (the crate version).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
/// `license`.
pub const LICENSE: &str = "MIT";
/// `generationTool`.
pub const GENERATION_TOOL: &str = concat!("aerofin fmu-build ", env!("CARGO_PKG_VERSION"));
/// `variableNamingConvention`.
pub const VARIABLE_NAMING_CONVENTION: &str = "structured";

/// The `<CoSimulation>` element's capability flags (FMI 2.0 section 4.3.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Capabilities {
    /// `needsExecutionTool`.
    pub needs_execution_tool: bool,
    /// `canHandleVariableCommunicationStepSize`.
    pub can_handle_variable_communication_step_size: bool,
    /// `canInterpolateInputs`.
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`.
    pub max_output_derivative_order: u32,
    /// `canRunAsynchronuously` (sic, the standard's spelling).
    pub can_run_asynchronuously: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub can_be_instantiated_only_once_per_process: bool,
    /// `canNotUseMemoryManagementFunctions`.
    pub can_not_use_memory_management_functions: bool,
    /// `canGetAndSetFMUstate`.
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate`.
    pub can_serialize_fmu_state: bool,
    /// `providesDirectionalDerivative`.
    pub provides_directional_derivative: bool,
}

impl Capabilities {
    /// The flags as (attribute name, value) pairs, in the order they are written.
    pub fn attributes(&self) -> [(&'static str, String); 10] {
        let b = |x: bool| x.to_string();
        [
            ("needsExecutionTool", b(self.needs_execution_tool)),
            (
                "canHandleVariableCommunicationStepSize",
                b(self.can_handle_variable_communication_step_size),
            ),
            ("canInterpolateInputs", b(self.can_interpolate_inputs)),
            (
                "maxOutputDerivativeOrder",
                self.max_output_derivative_order.to_string(),
            ),
            ("canRunAsynchronuously", b(self.can_run_asynchronuously)),
            (
                "canBeInstantiatedOnlyOncePerProcess",
                b(self.can_be_instantiated_only_once_per_process),
            ),
            (
                "canNotUseMemoryManagementFunctions",
                b(self.can_not_use_memory_management_functions),
            ),
            ("canGetAndSetFMUstate", b(self.can_get_and_set_fmu_state)),
            ("canSerializeFMUstate", b(self.can_serialize_fmu_state)),
            (
                "providesDirectionalDerivative",
                b(self.provides_directional_derivative),
            ),
        ]
    }
}

/// The capability flags of this FMU.
pub const CAPABILITIES: Capabilities = Capabilities {
    needs_execution_tool: false,
    can_handle_variable_communication_step_size: true,
    can_interpolate_inputs: false,
    max_output_derivative_order: 0,
    can_run_asynchronuously: false,
    can_be_instantiated_only_once_per_process: false,
    can_not_use_memory_management_functions: true,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    provides_directional_derivative: true,
};

/// Exponents of the SI base units and the affine map to them (`<BaseUnit>`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseUnit {
    /// Exponent of kg.
    pub kg: i32,
    /// Exponent of m.
    pub m: i32,
    /// Exponent of s.
    pub s: i32,
    /// Exponent of A.
    pub a: i32,
    /// Exponent of K.
    pub k: i32,
    /// Exponent of mol.
    pub mol: i32,
    /// Exponent of cd.
    pub cd: i32,
    /// Exponent of rad.
    pub rad: i32,
    /// `factor`.
    pub factor: f64,
    /// `offset`.
    pub offset: f64,
}

impl BaseUnit {
    const ONE: BaseUnit = BaseUnit {
        kg: 0,
        m: 0,
        s: 0,
        a: 0,
        k: 0,
        mol: 0,
        cd: 0,
        rad: 0,
        factor: 1.0,
        offset: 0.0,
    };

    /// The non-default attributes, in the standard's order.
    pub fn attributes(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        for (name, e) in [
            ("kg", self.kg),
            ("m", self.m),
            ("s", self.s),
            ("A", self.a),
            ("K", self.k),
            ("mol", self.mol),
            ("cd", self.cd),
            ("rad", self.rad),
        ] {
            if e != 0 {
                out.push((name, e.to_string()));
            }
        }
        if self.factor != 1.0 {
            out.push(("factor", format_real(self.factor)));
        }
        if self.offset != 0.0 {
            out.push(("offset", format_real(self.offset)));
        }
        out
    }
}

/// A `<DisplayUnit>`: `display = factor * value + offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayUnit {
    /// `name`.
    pub name: &'static str,
    /// `factor`.
    pub factor: f64,
    /// `offset`.
    pub offset: f64,
}

/// A `<Unit>` of `<UnitDefinitions>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitDefinition {
    /// `name`, referenced by the variables' `unit`.
    pub name: &'static str,
    /// The SI definition.
    pub base: BaseUnit,
    /// Display units.
    pub display_units: &'static [DisplayUnit],
}

const fn unit(name: &'static str, base: BaseUnit) -> UnitDefinition {
    UnitDefinition {
        name,
        base,
        display_units: &[],
    }
}

/// `deg` per `rad`.
pub const DEG_PER_RAD: f64 = 57.295_779_513_082_32;

/// Every unit the variables use.
pub static UNITS: &[UnitDefinition] = &[
    unit("1", BaseUnit::ONE),
    unit(
        "m",
        BaseUnit {
            m: 1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "s",
        BaseUnit {
            s: 1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "1/s",
        BaseUnit {
            s: -1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "Hz",
        BaseUnit {
            s: -1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "kg",
        BaseUnit {
            kg: 1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "K",
        BaseUnit {
            k: 1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "Pa",
        BaseUnit {
            kg: 1,
            m: -1,
            s: -2,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "N.m",
        BaseUnit {
            kg: 1,
            m: 2,
            s: -2,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "N.m/rad",
        BaseUnit {
            kg: 1,
            m: 2,
            s: -2,
            rad: -1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "N.m.s/rad",
        BaseUnit {
            kg: 1,
            m: 2,
            s: -1,
            rad: -1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "kg.m2",
        BaseUnit {
            kg: 1,
            m: 2,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "kg/m3",
        BaseUnit {
            kg: 1,
            m: -3,
            ..BaseUnit::ONE
        },
    ),
    UnitDefinition {
        name: "rad",
        base: BaseUnit {
            rad: 1,
            ..BaseUnit::ONE
        },
        display_units: &[DisplayUnit {
            name: "deg",
            factor: DEG_PER_RAD,
            offset: 0.0,
        }],
    },
];

/// One `<Unknown>` of the model structure.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Unknown {
    /// 1-based index in `<ModelVariables>`.
    pub index: usize,
    /// `dependencies` (1-based indices); `None` omits the attribute, which in FMI 2.0
    /// means "depends on all knowns".
    pub dependencies: Option<Vec<usize>>,
}

/// `<ModelStructure>` (FMI 2.0 section 2.2.8). Co-Simulation has no derivatives.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelStructure {
    /// `<Outputs>`: every output, in index order.
    pub outputs: Vec<Unknown>,
    /// `<InitialUnknowns>`: outputs with `initial = calculated/approx` and every calculated
    /// parameter, in index order.
    pub initial_unknowns: Vec<Unknown>,
}

/// The model structure implied by the variable table.
///
/// Every output is declared to depend (`dependenciesKind = "dependent"`) on every input: the
/// loads feed through from Mach, q and alpha directly, and the others are conservatively
/// declared so, which is always correct. Initial unknowns omit `dependencies` (they depend
/// on the inputs and on the fin and solver parameters).
pub fn model_structure(info: &ModelInfo) -> ModelStructure {
    let inputs: Vec<usize> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Input)
        .map(|(i, _)| i + 1)
        .collect();
    let mut outputs = Vec::new();
    let mut initial_unknowns = Vec::new();
    for (i, v) in info.variables.iter().enumerate() {
        let index = i + 1;
        if v.causality == Causality::Output {
            outputs.push(Unknown {
                index,
                dependencies: Some(inputs.clone()),
            });
        }
        let initial_unknown = match v.causality {
            Causality::Output => matches!(v.initial, Some(Initial::Approx | Initial::Calculated)),
            Causality::CalculatedParameter => true,
            _ => false,
        };
        if initial_unknown {
            initial_unknowns.push(Unknown {
                index,
                dependencies: None,
            });
        }
    }
    ModelStructure {
        outputs,
        initial_unknowns,
    }
}

/// Formats a `Real` as the shortest text that reads back to the same `f64` (valid
/// `xs:double`: `0.1`, `2780.0`, `1e-10`).
pub fn format_real(x: f64) -> String {
    format!("{x:?}")
}

/// The start value as attribute text.
pub fn format_start(start: Start) -> String {
    match start {
        Start::Real(x) => format_real(x),
        Start::Integer(i) => i.to_string(),
        Start::Boolean(b) => b.to_string(),
        Start::String(s) => s.to_string(),
    }
}

/// The min/max as attribute text for the variable's type.
pub fn format_bound(v: &Variable, x: f64) -> String {
    match v.kind {
        Kind::Real => format_real(x),
        // Integer bounds are stored as f64, exactly (|x| < 2^31).
        _ => format!("{}", x as i64),
    }
}

/// The canonical text the GUID is the hash of: one line per interface fact (model identity,
/// FMI version, capability flags, log categories, units, enumeration types, and every
/// variable's name, value reference, type, causality, variability, initial, start, min,
/// max, unit and display unit). Descriptions, the version and the documentation are left
/// out: they do not change how a master must drive the binary.
pub fn canonical_text(info: &ModelInfo) -> String {
    let mut s = String::with_capacity(8192);
    // `write!` into a String cannot fail.
    let _ = writeln!(s, "fmiVersion={FMI_VERSION}");
    let _ = writeln!(s, "modelIdentifier={}", info.model_identifier);
    let _ = writeln!(s, "interface=CoSimulation");
    for (name, value) in CAPABILITIES.attributes() {
        let _ = writeln!(s, "capability {name}={value}");
    }
    for c in LogCategory::ALL {
        let _ = writeln!(s, "logCategory {}", c.name());
    }
    for u in UNITS {
        let _ = write!(s, "unit {}", u.name);
        for (k, v) in u.base.attributes() {
            let _ = write!(s, " {k}={v}");
        }
        for d in u.display_units {
            let _ = write!(
                s,
                " display {} {} {}",
                d.name,
                format_real(d.factor),
                format_real(d.offset)
            );
        }
        s.push('\n');
    }
    for t in info.enumeration_types {
        let _ = write!(s, "enumeration {}", t.name);
        for item in t.items {
            let _ = write!(s, " {}={}", item.name, item.value);
        }
        s.push('\n');
    }
    for v in info.variables {
        let declared = match v.kind {
            Kind::Enumeration(t) => t.name,
            _ => "",
        };
        let _ = writeln!(
            s,
            "variable {}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}|{}",
            v.name,
            v.value_reference,
            v.kind.element(),
            declared,
            v.causality.name(),
            v.variability.name(),
            v.initial.map_or("", |i| i.name()),
            v.start.map(format_start).unwrap_or_default(),
            v.min.map(|x| format_bound(v, x)).unwrap_or_default(),
            v.max.map(|x| format_bound(v, x)).unwrap_or_default(),
            v.unit.unwrap_or(""),
            v.display_unit.unwrap_or(""),
        );
    }
    s
}

/// 128-bit FNV-1a hash.
pub fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;
    bytes
        .iter()
        .fold(OFFSET, |h, &b| (h ^ u128::from(b)).wrapping_mul(PRIME))
}

/// The 128-bit hash of [`canonical_text`], from which the GUID is formatted.
pub fn guid_hash(info: &ModelInfo) -> u128 {
    fnv1a_128(canonical_text(info).as_bytes())
}

/// The GUID of the model description, `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`: the 128-bit
/// FNV-1a hash of [`canonical_text`] in hexadecimal. `fmi2Instantiate` compares the host's
/// `fmuGUID` with it; the generator writes it into `modelDescription.xml`.
pub fn guid(info: &ModelInfo) -> String {
    guid_from_hash(guid_hash(info))
}

/// Formats a 128-bit hash as a GUID (see [`guid`]).
pub fn guid_from_hash(hash: u128) -> String {
    let h = format!("{hash:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &h[0..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..32]
    )
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::fmi::variables::{DefaultExperiment, Variable};

    /// A small model of two inputs, two outputs, a parameter and a calculated parameter:
    /// the generic layer is tested on it, not on a particular model.
    pub(crate) static TEST_VARIABLES: &[Variable] = &[
        Variable::real("u1", 0, "first input").input(1.0).unit("m"),
        Variable::real("u2", 1, "second input")
            .input(0.0)
            .unit("rad")
            .display("deg"),
        Variable::real("y1", 10, "first output").output().unit("Pa"),
        Variable::real("y2", 11, "second output").output(),
        Variable::real("p", 20, "a parameter")
            .parameter(Start::Real(2.0))
            .min(0.0),
        Variable::real("c", 30, "a calculated parameter")
            .calculated_parameter()
            .unit("Hz"),
    ];

    pub(crate) static TEST_INFO: ModelInfo = ModelInfo {
        model_identifier: "Test",
        model_name: "Test",
        description: "test model",
        variables: TEST_VARIABLES,
        enumeration_types: &[],
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 1.0,
            step_size: 0.1,
        },
        documentation_html: "",
    };

    #[test]
    fn fnv1a_128_reference_values() {
        // Published FNV-1a 128-bit test vectors.
        assert_eq!(fnv1a_128(b""), 0x6c62272e07bb014262b821756295c58d);
        assert_eq!(fnv1a_128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
    }

    #[test]
    fn guid_is_well_formed_and_deterministic() {
        assert_eq!(TEST_INFO.check(), Ok(()));
        let g = guid(&TEST_INFO);
        assert_eq!(g.len(), 38);
        assert!(g.starts_with('{') && g.ends_with('}'));
        for (i, c) in g[1..37].char_indices() {
            if [8, 13, 18, 23].contains(&i) {
                assert_eq!(c, '-');
            } else {
                assert!(c.is_ascii_hexdigit() && !c.is_ascii_uppercase());
            }
        }
        assert_eq!(g, guid(&TEST_INFO));
        // a change of the interface changes it
        let mut other = TEST_INFO;
        other.model_identifier = "Other";
        assert_ne!(g, guid(&other));
    }

    #[test]
    fn deg_factor() {
        assert_eq!(DEG_PER_RAD, 180.0 / std::f64::consts::PI);
        assert_eq!(format_real(DEG_PER_RAD), "57.29577951308232");
    }

    #[test]
    fn model_structure_lists_outputs_and_initial_unknowns() {
        let ms = model_structure(&TEST_INFO);
        let n_out = TEST_VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .count();
        assert_eq!(ms.outputs.len(), n_out);
        assert_eq!(ms.outputs[0].dependencies, Some(vec![1, 2]));
        let n_calc = TEST_VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::CalculatedParameter)
            .count();
        assert_eq!(ms.initial_unknowns.len(), n_out + n_calc);
        assert!(ms
            .initial_unknowns
            .windows(2)
            .all(|w| w[0].index < w[1].index));
    }

    #[test]
    fn real_formatting_round_trips() {
        for x in [
            0.1,
            2780.0,
            1e-10,
            73.1e9,
            std::f64::consts::FRAC_PI_6,
            -1.0,
        ] {
            let t = format_real(x);
            assert_eq!(t.parse::<f64>().ok(), Some(x), "{t}");
        }
    }
}
