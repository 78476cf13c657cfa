//! Test harness: builds the FMU's shared library, loads it with `dlopen`, resolves every
//! `fmi2*` function with `dlsym`, and drives it exactly as a C host would.
//!
//! # How the library is found
//! [`library`] runs `cargo build --release --workspace --lib --message-format=json` once per
//! test process (cargo does not hold the build lock while tests run, and the release
//! profile has its own lock). It builds the whole workspace so that every build of the
//! cdylib in the test command has one feature set: cargo names a cdylib without a hash, so
//! two feature sets would overwrite each other and recompile it at every switch. It uses
//! the same target directory as the running test (derived from the test executable's path,
//! `<target>/<profile>/deps/<test>`) and takes the path of `libaerofin.so` from cargo's
//! `compiler-artifact` message.
//!
//! # The logger callback
//! `fmi2CallbackLogger` is C-variadic: `logger(env, instanceName, status, category, message,
//! ...)`. Stable Rust cannot define a variadic function, so [`logger`] is declared with a
//! fixed sixth parameter that receives the first variadic argument. This is sound on x86-64
//! System V (Linux), where the first six integer/pointer arguments of a call are passed in
//! the same registers (rdi, rsi, rdx, rcx, r8, r9) whether the callee is variadic or not, and
//! the extra `al` register a variadic caller sets is simply ignored. The library always
//! passes the format `"%s"` with the message as that first variadic argument, so the sixth
//! parameter *is* the message; the logger records the format too, so tests can check that
//! it is `"%s"`. The tests are therefore compiled for x86-64 Linux only.

#![allow(dead_code)]

use aerofin::fmi::model_description;
use std::ffi::{c_void, CStr, CString};
use std::os::raw::{c_char, c_int, c_uint};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

pub const OK: c_int = 0;
pub const WARNING: c_int = 1;
pub const DISCARD: c_int = 2;
pub const ERROR: c_int = 3;

pub type Component = *mut c_void;
pub type State = *mut c_void;
pub type Vr = c_uint;

/// The logger as this host declares it (see the module documentation).
pub type LoggerFn = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const c_char,
);

/// `fmi2CallbackFunctions` as a host lays it out.
#[repr(C)]
pub struct Callbacks {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: *mut c_void,
    pub free_memory: *mut c_void,
    pub step_finished: *mut c_void,
    pub component_environment: *mut c_void,
}

/// One message received by the logger.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    pub instance: String,
    pub status: c_int,
    pub category: String,
    pub format: String,
    pub message: String,
}

/// Where the logger stores messages; `componentEnvironment` points to one of these.
#[derive(Default)]
pub struct LogSink {
    pub records: Mutex<Vec<Record>>,
}

impl LogSink {
    pub fn take(&self) -> Vec<Record> {
        std::mem::take(&mut *self.records.lock().unwrap())
    }
    pub fn messages(&self) -> Vec<String> {
        self.records
            .lock()
            .unwrap()
            .iter()
            .map(|r| r.message.clone())
            .collect()
    }
    /// Whether any message contains every one of `parts`.
    pub fn has(&self, parts: &[&str]) -> bool {
        self.messages()
            .iter()
            .any(|m| parts.iter().all(|p| m.contains(p)))
    }
    pub fn clear(&self) {
        self.records.lock().unwrap().clear();
    }
}

unsafe fn string(p: *const c_char) -> String {
    if p.is_null() {
        "(null)".into()
    } else {
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The logger callback (fixed-arity receiver of the variadic call; see the module docs).
pub unsafe extern "C" fn logger(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    arg1: *const c_char,
) {
    let record = unsafe {
        Record {
            instance: string(instance),
            status,
            category: string(category),
            format: string(format),
            message: string(arg1),
        }
    };
    if let Some(sink) = unsafe { env.cast::<LogSink>().as_ref() } {
        sink.records.lock().unwrap().push(record);
    }
}

macro_rules! api {
    ($( $field:ident : $sym:literal : fn($($arg:ty),*) $(-> $ret:ty)? ;)*) => {
        /// Every exported function, resolved with dlsym.
        pub struct Api {
            $( pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?, )*
        }
        /// The symbol names, in the order of [`Api`].
        pub const SYMBOLS: &[&str] = &[$($sym),*];
        impl Api {
            unsafe fn load(handle: *mut c_void) -> Self {
                Api {
                    $( $field: {
                        let name = CString::new($sym).unwrap();
                        let p = unsafe { libc::dlsym(handle, name.as_ptr()) };
                        assert!(!p.is_null(), "dlsym({}) failed", $sym);
                        unsafe { std::mem::transmute::<*mut c_void, unsafe extern "C" fn($($arg),*) $(-> $ret)?>(p) }
                    }, )*
                }
            }
        }
    };
}

api! {
    get_types_platform: "fmi2GetTypesPlatform": fn() -> *const c_char;
    get_version: "fmi2GetVersion": fn() -> *const c_char;
    set_debug_logging: "fmi2SetDebugLogging": fn(Component, c_int, usize, *const *const c_char) -> c_int;
    instantiate: "fmi2Instantiate": fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> Component;
    free_instance: "fmi2FreeInstance": fn(Component);
    setup_experiment: "fmi2SetupExperiment": fn(Component, c_int, f64, f64, c_int, f64) -> c_int;
    enter_initialization_mode: "fmi2EnterInitializationMode": fn(Component) -> c_int;
    exit_initialization_mode: "fmi2ExitInitializationMode": fn(Component) -> c_int;
    terminate: "fmi2Terminate": fn(Component) -> c_int;
    reset: "fmi2Reset": fn(Component) -> c_int;
    get_real: "fmi2GetReal": fn(Component, *const Vr, usize, *mut f64) -> c_int;
    get_integer: "fmi2GetInteger": fn(Component, *const Vr, usize, *mut c_int) -> c_int;
    get_boolean: "fmi2GetBoolean": fn(Component, *const Vr, usize, *mut c_int) -> c_int;
    get_string: "fmi2GetString": fn(Component, *const Vr, usize, *mut *const c_char) -> c_int;
    set_real: "fmi2SetReal": fn(Component, *const Vr, usize, *const f64) -> c_int;
    set_integer: "fmi2SetInteger": fn(Component, *const Vr, usize, *const c_int) -> c_int;
    set_boolean: "fmi2SetBoolean": fn(Component, *const Vr, usize, *const c_int) -> c_int;
    set_string: "fmi2SetString": fn(Component, *const Vr, usize, *const *const c_char) -> c_int;
    get_fmu_state: "fmi2GetFMUstate": fn(Component, *mut State) -> c_int;
    set_fmu_state: "fmi2SetFMUstate": fn(Component, State) -> c_int;
    free_fmu_state: "fmi2FreeFMUstate": fn(Component, *mut State) -> c_int;
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize": fn(Component, State, *mut usize) -> c_int;
    serialize_fmu_state: "fmi2SerializeFMUstate": fn(Component, State, *mut c_char, usize) -> c_int;
    deserialize_fmu_state: "fmi2DeSerializeFMUstate": fn(Component, *const c_char, usize, *mut State) -> c_int;
    get_directional_derivative: "fmi2GetDirectionalDerivative": fn(Component, *const Vr, usize, *const Vr, usize, *const f64, *mut f64) -> c_int;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives": fn(Component, *const Vr, usize, *const c_int, *const f64) -> c_int;
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives": fn(Component, *const Vr, usize, *const c_int, *mut f64) -> c_int;
    do_step: "fmi2DoStep": fn(Component, f64, f64, c_int) -> c_int;
    cancel_step: "fmi2CancelStep": fn(Component) -> c_int;
    get_status: "fmi2GetStatus": fn(Component, c_int, *mut c_int) -> c_int;
    get_real_status: "fmi2GetRealStatus": fn(Component, c_int, *mut f64) -> c_int;
    get_integer_status: "fmi2GetIntegerStatus": fn(Component, c_int, *mut c_int) -> c_int;
    get_boolean_status: "fmi2GetBooleanStatus": fn(Component, c_int, *mut c_int) -> c_int;
    get_string_status: "fmi2GetStringStatus": fn(Component, c_int, *mut *const c_char) -> c_int;
}

/// The loaded library.
pub struct Fmu {
    pub path: PathBuf,
    pub api: Api,
}

// SAFETY: the Api holds plain function pointers into a library that stays loaded for the
// whole test process.
unsafe impl Sync for Fmu {}
unsafe impl Send for Fmu {}

fn target_dir() -> Option<PathBuf> {
    // <target>/<profile>/deps/<test-binary>
    let exe = std::env::current_exe().ok()?;
    let deps = exe.parent()?;
    if deps.file_name()? != "deps" {
        return None;
    }
    Some(deps.parent()?.parent()?.to_path_buf())
}

fn artifact(json: &str) -> Option<PathBuf> {
    json.lines()
        .filter(|l| l.contains(r#""reason":"compiler-artifact""#))
        .find_map(|l| {
            let end = l.find(r#"libaerofin.so""#)? + "libaerofin.so".len();
            let start = l[..end].rfind('"')? + 1;
            Some(PathBuf::from(&l[start..end]))
        })
}

fn build() -> PathBuf {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = std::process::Command::new(cargo);
    cmd.args([
        "build",
        "--release",
        "--workspace",
        "--lib",
        "--message-format=json-render-diagnostics",
    ])
    .current_dir(env!("CARGO_MANIFEST_DIR"))
    .stderr(std::process::Stdio::inherit());
    if let Some(dir) = target_dir() {
        cmd.arg("--target-dir").arg(dir);
    }
    let out = cmd.output().expect("cannot run cargo");
    assert!(out.status.success(), "cargo build --release --lib failed");
    artifact(&String::from_utf8_lossy(&out.stdout)).expect("no libaerofin.so artifact")
}

/// The library, built and loaded once per test process.
pub fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let path = build();
        let c_path = CString::new(path.to_str().unwrap()).unwrap();
        // SAFETY: loading our own library; it has no constructors with side effects.
        let handle = unsafe { libc::dlopen(c_path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        assert!(!handle.is_null(), "dlopen({}) failed", path.display());
        // SAFETY: the symbols have the FMI 2.0 prototypes declared in `api!`.
        let api = unsafe { Api::load(handle) };
        Fmu { path, api }
    })
}

pub fn library_path() -> &'static Path {
    &fmu().path
}

/// One instance with its own log sink, freed on drop.
pub struct Instance {
    pub c: Component,
    /// The instance's `componentEnvironment`: boxed, so its address is stable.
    pub log: Box<LogSink>,
}

// SAFETY: an FMU instance may be driven from any thread, one call at a time.
unsafe impl Send for Instance {}

pub fn guid() -> String {
    model_description::guid(&aerofin::model::INFO)
}

/// Instantiates with explicit arguments; on a null result, the log of the attempt.
pub fn try_instantiate(
    name: &str,
    fmu_type: c_int,
    guid: Option<&str>,
    resources: Option<&str>,
    logging_on: bool,
) -> Result<Instance, Box<LogSink>> {
    let log = Box::<LogSink>::default();
    let callbacks = Box::new(Callbacks {
        logger: Some(logger),
        allocate_memory: std::ptr::null_mut(),
        free_memory: std::ptr::null_mut(),
        step_finished: std::ptr::null_mut(),
        component_environment: (&*log as *const LogSink).cast_mut().cast(),
    });
    let name = CString::new(name).unwrap();
    let guid = guid.map(|g| CString::new(g).unwrap());
    let resources = resources.map(|r| CString::new(r).unwrap());
    let c = unsafe {
        (fmu().api.instantiate)(
            name.as_ptr(),
            fmu_type,
            guid.as_ref().map_or(std::ptr::null(), |g| g.as_ptr()),
            resources.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
            &*callbacks,
            0,
            c_int::from(logging_on),
        )
    };
    // The FMU copies the callbacks struct, so it may be dropped right away.
    drop(callbacks);
    if c.is_null() {
        Err(log)
    } else {
        Ok(Instance { c, log })
    }
}

impl Instance {
    /// A Co-Simulation instance with the right GUID.
    pub fn new(name: &str) -> Instance {
        Self::with_logging(name, false)
    }

    pub fn with_logging(name: &str, logging_on: bool) -> Instance {
        let g = guid();
        match try_instantiate(
            name,
            1,
            Some(&g),
            Some("file:///tmp/aerofin-test/resources/"),
            logging_on,
        ) {
            Ok(i) => i,
            Err(log) => panic!("fmi2Instantiate returned null: {:?}", log.messages()),
        }
    }

    fn api(&self) -> &'static Api {
        &fmu().api
    }

    pub fn setup(&self, start: f64, stop: Option<f64>) -> c_int {
        unsafe {
            (self.api().setup_experiment)(
                self.c,
                0,
                0.0,
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter_init(&self) -> c_int {
        unsafe { (self.api().enter_initialization_mode)(self.c) }
    }
    pub fn exit_init(&self) -> c_int {
        unsafe { (self.api().exit_initialization_mode)(self.c) }
    }
    /// setup(0, stop) + enter + exit, asserting OK.
    pub fn initialize(&self, stop: Option<f64>) {
        assert_eq!(self.setup(0.0, stop), OK);
        assert_eq!(self.enter_init(), OK);
        assert_eq!(self.exit_init(), OK, "{:?}", self.log.messages());
    }
    pub fn do_step(&self, t: f64, h: f64) -> c_int {
        unsafe { (self.api().do_step)(self.c, t, h, 1) }
    }
    pub fn terminate(&self) -> c_int {
        unsafe { (self.api().terminate)(self.c) }
    }
    pub fn reset(&self) -> c_int {
        unsafe { (self.api().reset)(self.c) }
    }
    pub fn set_real(&self, vr: &[Vr], v: &[f64]) -> c_int {
        assert_eq!(vr.len(), v.len());
        unsafe { (self.api().set_real)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn set_integer(&self, vr: &[Vr], v: &[c_int]) -> c_int {
        unsafe { (self.api().set_integer)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn set_boolean(&self, vr: &[Vr], v: &[c_int]) -> c_int {
        unsafe { (self.api().set_boolean)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) }
    }
    pub fn get_real(&self, vr: &[Vr]) -> (c_int, Vec<f64>) {
        let mut out = vec![f64::NAN; vr.len()];
        let s = unsafe { (self.api().get_real)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn real(&self, vr: Vr) -> f64 {
        let (s, v) = self.get_real(&[vr]);
        assert_eq!(s, OK, "{:?}", self.log.messages());
        v[0]
    }
    pub fn get_integer(&self, vr: &[Vr]) -> (c_int, Vec<c_int>) {
        let mut out = vec![0; vr.len()];
        let s =
            unsafe { (self.api().get_integer)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn get_boolean(&self, vr: &[Vr]) -> (c_int, Vec<c_int>) {
        let mut out = vec![0; vr.len()];
        let s =
            unsafe { (self.api().get_boolean)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn get_state(&self, state: &mut State) -> c_int {
        unsafe { (self.api().get_fmu_state)(self.c, state) }
    }
    pub fn set_state(&self, state: State) -> c_int {
        unsafe { (self.api().set_fmu_state)(self.c, state) }
    }
    pub fn free_state(&self, state: &mut State) -> c_int {
        unsafe { (self.api().free_fmu_state)(self.c, state) }
    }
    pub fn serialize(&self, state: State) -> (c_int, Vec<u8>) {
        let mut size = 0usize;
        let s = unsafe { (self.api().serialized_fmu_state_size)(self.c, state, &mut size) };
        if s != OK {
            return (s, Vec::new());
        }
        let mut buf = vec![0u8; size];
        let s = unsafe {
            (self.api().serialize_fmu_state)(self.c, state, buf.as_mut_ptr().cast(), size)
        };
        (s, buf)
    }
    pub fn deserialize(&self, bytes: &[u8], state: &mut State) -> c_int {
        unsafe {
            (self.api().deserialize_fmu_state)(self.c, bytes.as_ptr().cast(), bytes.len(), state)
        }
    }
    pub fn status(&self, kind: c_int) -> (c_int, c_int) {
        let mut v = -1;
        let s = unsafe { (self.api().get_status)(self.c, kind, &mut v) };
        (s, v)
    }
    pub fn real_status(&self, kind: c_int) -> (c_int, f64) {
        let mut v = f64::NAN;
        let s = unsafe { (self.api().get_real_status)(self.c, kind, &mut v) };
        (s, v)
    }
    pub fn boolean_status(&self, kind: c_int) -> (c_int, c_int) {
        let mut v = -1;
        let s = unsafe { (self.api().get_boolean_status)(self.c, kind, &mut v) };
        (s, v)
    }
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> c_int {
        let c: Vec<CString> = categories
            .iter()
            .map(|s| CString::new(*s).unwrap())
            .collect();
        let p: Vec<*const c_char> = c.iter().map(|s| s.as_ptr()).collect();
        unsafe { (self.api().set_debug_logging)(self.c, c_int::from(on), p.len(), p.as_ptr()) }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        unsafe { (fmu().api.free_instance)(self.c) }
    }
}

/// Every Real output and calculated parameter of the table, by value reference.
pub fn real_unknowns() -> Vec<Vr> {
    use aerofin::fmi::variables::{Causality, Kind};
    use aerofin::model::variables::VARIABLES;
    VARIABLES
        .iter()
        .filter(|v| {
            v.kind == Kind::Real
                && matches!(
                    v.causality,
                    Causality::Output | Causality::CalculatedParameter
                )
        })
        .map(|v| v.value_reference)
        .collect()
}

/// Bit patterns, for bitwise comparisons.
pub fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}
