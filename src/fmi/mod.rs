//! The FMI 2.0 and FMI 3.0 Co-Simulation layer: the C ABI of the FMU over the safe model API.
//!
//! Generic: nothing here names a particular model's variables; the fin's table and glue are
//! `crate::model`, as the Reference-FMUs keep `fmi2Functions.c` apart from each model's
//! `config.h`/`model.c`.
//!
//! The standard is "Functional Mock-up Interface for Model Exchange and Co-Simulation,
//! version 2.0" (Modelica Association, 2014; section numbers below refer to it, and to
//! 2.0.x where the errata clarified it).
//!
//! * [`model_api`]: the [`CoSimModel`] trait that the physics implements, [`ModelError`],
//!   [`Logger`] — the seam between physics and FMI.
//! * [`variables`]: scalar variables as data, and [`ModelInfo`], what a model declares of
//!   itself (its variable table is the one source of every `ScalarVariable`).
//! * [`model_description`]: what the FMI layer adds to `modelDescription.xml` (units,
//!   capability flags, log categories), the model structure and the GUID.
//! * [`instance`]: one FMU instance: its calls through the calling sequence, the model's
//!   values, FMU states; over [`calling_sequence`] (the state machine and which call is
//!   allowed where), [`value_checks`] (every value against the variable table) and
//!   [`logging`] (the host's callback and the log categories).
//! * [`state`]: the versioned, checksummed format of serialised FMU states.
//! * [`resource`]: parsing of `fmuResourceLocation`.
//! * [`types`]: the C types of `fmi2TypesPlatform.h`/`fmi2FunctionTypes.h`.
//! * [`exports`]: the `#[no_mangle] extern "C"` functions of FMI 2.0.
//! * [`types3`], [`exports3`]: the same for FMI 3.0 Co-Simulation, over the same
//!   [`instance`] (the FMI 3.0 calling sequence of a Co-Simulation FMU without event mode,
//!   clocks or configuration mode maps one to one on FMI 2.0's).

pub mod calling_sequence;
pub mod exports;
pub mod exports3;
pub mod instance;
pub mod logging;
pub mod model_api;
pub mod model_description;
pub mod resource;
pub mod state;
pub mod types;
pub mod types3;
pub mod value_checks;
pub mod variables;

pub use model_api::{
    CoSimModel, Experiment, LogCategory, Logger, ModelError, NullLogger, Severity,
};
pub use variables::{DefaultExperiment, ModelInfo, ValueReference};
