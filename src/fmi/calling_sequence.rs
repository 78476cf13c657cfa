//! The Co-Simulation calling sequence (FMI 2.0 section 4.2.4, "State Machine of Calling
//! Sequence from Master to Slave"): the states an instance can be in, the calls, and the
//! table of which call is allowed in which state.

/// The states of the Co-Simulation state machine (FMI 2.0 section 4.2.4) that this FMU can
/// be in. *stepInProgress* and *stepCanceled* never occur: steps are synchronous.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Phase {
    /// *instantiated*: after `fmi2Instantiate` or `fmi2Reset`.
    Instantiated,
    /// *initializationMode*: after `fmi2EnterInitializationMode`.
    InitializationMode,
    /// *stepComplete*: after `fmi2ExitInitializationMode` or a successful `fmi2DoStep`.
    StepComplete,
    /// *stepFailed*: after `fmi2DoStep` returned `fmi2Discard`.
    StepFailed,
    /// *terminated*: after `fmi2Terminate`.
    Terminated,
    /// *error*: after a call returned `fmi2Error` from a model failure.
    Error,
}

impl Phase {
    pub(super) const ALL: [Phase; 6] = [
        Phase::Instantiated,
        Phase::InitializationMode,
        Phase::StepComplete,
        Phase::StepFailed,
        Phase::Terminated,
        Phase::Error,
    ];

    /// The state's name in the standard.
    pub const fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initializationMode",
            Phase::StepComplete => "stepComplete",
            Phase::StepFailed => "stepFailed",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
        }
    }

    const fn bit(self) -> u8 {
        1 << (self as u8)
    }

    pub(super) fn from_u8(x: u8) -> Option<Self> {
        Self::ALL.get(usize::from(x)).copied()
    }
}

pub(super) const I: u8 = Phase::Instantiated.bit();
pub(super) const N: u8 = Phase::InitializationMode.bit();
pub(super) const C: u8 = Phase::StepComplete.bit();
pub(super) const F: u8 = Phase::StepFailed.bit();
pub(super) const T: u8 = Phase::Terminated.bit();
pub(super) const E: u8 = Phase::Error.bit();

/// The FMI functions that act on an instance, with the states they are allowed in (the
/// table at the end of FMI 2.0 section 4.2.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Call {
    /// The C function's name.
    pub const fn name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::GetReal => "fmi2GetReal",
            Call::GetInteger => "fmi2GetInteger",
            Call::GetBoolean => "fmi2GetBoolean",
            Call::GetString => "fmi2GetString",
            Call::SetReal => "fmi2SetReal",
            Call::SetInteger => "fmi2SetInteger",
            Call::SetBoolean => "fmi2SetBoolean",
            Call::SetString => "fmi2SetString",
            Call::GetFmuState => "fmi2GetFMUstate",
            Call::SetFmuState => "fmi2SetFMUstate",
            Call::FreeFmuState => "fmi2FreeFMUstate",
            Call::SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
            Call::SerializeFmuState => "fmi2SerializeFMUstate",
            Call::DeSerializeFmuState => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2GetStatus",
            Call::GetRealStatus => "fmi2GetRealStatus",
            Call::GetIntegerStatus => "fmi2GetIntegerStatus",
            Call::GetBooleanStatus => "fmi2GetBooleanStatus",
            Call::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states in which the standard allows this call, as a bit mask of [`Phase`]s.
    pub const fn allowed(self) -> u8 {
        match self {
            Call::SetDebugLogging | Call::Reset => I | N | C | F | T | E,
            Call::SetupExperiment | Call::EnterInitializationMode => I,
            Call::ExitInitializationMode => N,
            Call::Terminate => C | F,
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => {
                N | C | F | T | E
            }
            Call::SetReal | Call::SetInteger | Call::SetBoolean | Call::SetString => I | N | C,
            Call::GetFmuState
            | Call::SetFmuState
            | Call::FreeFmuState
            | Call::SerializedFmuStateSize
            | Call::SerializeFmuState
            | Call::DeSerializeFmuState => I | N | C | F | T | E,
            Call::GetDirectionalDerivative => N | C | F | T | E,
            Call::SetRealInputDerivatives => I | N | C,
            Call::GetRealOutputDerivatives => C | F | T | E,
            Call::DoStep => C,
            // Only in stepInProgress, which this FMU never enters.
            Call::CancelStep => 0,
            Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => C | F | T,
        }
    }

    /// Whether the call is allowed in `phase`.
    pub const fn allowed_in(self, phase: Phase) -> bool {
        self.allowed() & phase.bit() != 0
    }
}

pub(super) fn allowed_list(mask: u8) -> String {
    let names: Vec<&str> = Phase::ALL
        .iter()
        .filter(|p| mask & p.bit() != 0)
        .map(|p| p.name())
        .collect();
    if names.is_empty() {
        "stepInProgress only, which this FMU never enters (steps are synchronous)".to_string()
    } else {
        names.join(", ")
    }
}
