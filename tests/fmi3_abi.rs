//! The FMI 3.0 Co-Simulation functions through the C ABI (`dlopen`/`dlsym` of the built
//! library, as a C host): version, instantiation and its token check, the calling
//! sequence, the outputs equal to the FMI 2.0 functions' bit for bit, the FMU state
//! (get/set/serialise/deserialise) bit for bit, `fmi3DoStep`'s output arguments, and the
//! errors of the capabilities the FMU does not declare (FMI 3.0 sections 2.3 and 4.2).
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

mod common;

use aerofin::model::variables::vr;
use std::ffi::{c_void, CStr, CString};
use std::os::raw::{c_char, c_int, c_uint};
use std::sync::Mutex;

type Inst = *mut c_void;
type Log = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// The messages an instance logged (its `instanceEnvironment`).
#[derive(Default)]
struct Messages(Mutex<Vec<(c_int, String)>>);

unsafe extern "C" fn log(env: *mut c_void, status: c_int, _cat: *const c_char, msg: *const c_char) {
    // SAFETY: env is the &Messages passed at instantiation; msg is NUL-terminated.
    let (sink, text) = unsafe { (&*(env as *const Messages), CStr::from_ptr(msg)) };
    sink.0
        .lock()
        .unwrap()
        .push((status, text.to_string_lossy().into_owned()));
}

/// The fmi3 functions this test calls.
struct Api {
    version: unsafe extern "C" fn() -> *const c_char,
    instantiate: unsafe extern "C" fn(
        *const c_char,
        *const c_char,
        *const c_char,
        u8,
        u8,
        u8,
        u8,
        *const c_uint,
        usize,
        *mut c_void,
        Option<Log>,
        *const c_void,
    ) -> Inst,
    free: unsafe extern "C" fn(Inst),
    enter_init: unsafe extern "C" fn(Inst, u8, f64, f64, u8, f64) -> c_int,
    exit_init: unsafe extern "C" fn(Inst) -> c_int,
    get_f64: unsafe extern "C" fn(Inst, *const c_uint, usize, *mut f64, usize) -> c_int,
    set_f64: unsafe extern "C" fn(Inst, *const c_uint, usize, *const f64, usize) -> c_int,
    get_f32: unsafe extern "C" fn(Inst, *const c_uint, usize, *mut f32, usize) -> c_int,
    get_i64: unsafe extern "C" fn(Inst, *const c_uint, usize, *mut i64, usize) -> c_int,
    do_step: unsafe extern "C" fn(Inst, f64, f64, u8, *mut u8, *mut u8, *mut u8, *mut f64) -> c_int,
    get_state: unsafe extern "C" fn(Inst, *mut *mut c_void) -> c_int,
    set_state: unsafe extern "C" fn(Inst, *mut c_void) -> c_int,
    free_state: unsafe extern "C" fn(Inst, *mut *mut c_void) -> c_int,
    state_size: unsafe extern "C" fn(Inst, *mut c_void, *mut usize) -> c_int,
    serialize: unsafe extern "C" fn(Inst, *mut c_void, *mut u8, usize) -> c_int,
    deserialize: unsafe extern "C" fn(Inst, *const u8, usize, *mut *mut c_void) -> c_int,
    enter_event_mode: unsafe extern "C" fn(Inst) -> c_int,
    directional: unsafe extern "C" fn(
        Inst,
        *const c_uint,
        usize,
        *const c_uint,
        usize,
        *const f64,
        usize,
        *mut f64,
        usize,
    ) -> c_int,
    terminate: unsafe extern "C" fn(Inst) -> c_int,
}

fn api() -> &'static Api {
    static API: std::sync::OnceLock<Api> = std::sync::OnceLock::new();
    API.get_or_init(|| {
        let path = CString::new(common::library_path().to_str().unwrap()).unwrap();
        // SAFETY: our own library, already loaded by the harness (same handle).
        let h = unsafe { libc::dlopen(path.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        assert!(!h.is_null());
        /// The symbol `name` as the function pointer type `F`.
        ///
        /// # Safety
        /// `F` must be the symbol's prototype (a function pointer).
        unsafe fn sym<F: Copy>(h: *mut c_void, name: &str) -> F {
            let n = CString::new(name).unwrap();
            // SAFETY: dlsym on a live handle.
            let p = unsafe { libc::dlsym(h, n.as_ptr()) };
            assert!(!p.is_null(), "{name} is not exported");
            assert_eq!(std::mem::size_of::<F>(), std::mem::size_of::<*mut c_void>());
            // SAFETY: per the contract, F is a function pointer of the symbol's prototype.
            unsafe { std::mem::transmute_copy(&p) }
        }
        // SAFETY: each symbol has the FMI 3.0 prototype of its field.
        unsafe {
            Api {
                version: sym(h, "fmi3GetVersion"),
                instantiate: sym(h, "fmi3InstantiateCoSimulation"),
                free: sym(h, "fmi3FreeInstance"),
                enter_init: sym(h, "fmi3EnterInitializationMode"),
                exit_init: sym(h, "fmi3ExitInitializationMode"),
                get_f64: sym(h, "fmi3GetFloat64"),
                set_f64: sym(h, "fmi3SetFloat64"),
                get_f32: sym(h, "fmi3GetFloat32"),
                get_i64: sym(h, "fmi3GetInt64"),
                do_step: sym(h, "fmi3DoStep"),
                get_state: sym(h, "fmi3GetFMUState"),
                set_state: sym(h, "fmi3SetFMUState"),
                free_state: sym(h, "fmi3FreeFMUState"),
                state_size: sym(h, "fmi3SerializedFMUStateSize"),
                serialize: sym(h, "fmi3SerializeFMUState"),
                deserialize: sym(h, "fmi3DeserializeFMUState"),
                enter_event_mode: sym(h, "fmi3EnterEventMode"),
                directional: sym(h, "fmi3GetDirectionalDerivative"),
                terminate: sym(h, "fmi3Terminate"),
            }
        }
    })
}

/// An FMI 3.0 instance with its messages, freed on drop.
struct Fmi3 {
    c: Inst,
    messages: Box<Messages>,
}

impl Fmi3 {
    fn try_new(token: &str) -> Result<Self, Box<Messages>> {
        let messages = Box::<Messages>::default();
        let name = CString::new("fin3").unwrap();
        let token = CString::new(token).unwrap();
        let resources = CString::new("/tmp/aerofin test/resources/").unwrap();
        // SAFETY: valid strings and callback; the environment outlives the instance.
        let c = unsafe {
            (api().instantiate)(
                name.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                0,
                0,
                0,
                0,
                std::ptr::null(),
                0,
                (&*messages as *const Messages).cast_mut().cast(),
                Some(log),
                std::ptr::null(),
            )
        };
        if c.is_null() {
            Err(messages)
        } else {
            Ok(Self { c, messages })
        }
    }

    fn reals(&self, vrs: &[c_uint]) -> Vec<f64> {
        let mut out = vec![0.0; vrs.len()];
        // SAFETY: arrays of the stated lengths.
        let s = unsafe {
            (api().get_f64)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        };
        assert_eq!(s, common::OK, "{:?}", self.last());
        out
    }

    fn step(&self, t: f64, h: f64) -> f64 {
        let (mut event, mut term, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        // SAFETY: valid instance and output pointers.
        let s = unsafe {
            (api().do_step)(
                self.c, t, h, 0, &mut event, &mut term, &mut early, &mut last,
            )
        };
        assert_eq!(s, common::OK, "{:?}", self.last());
        assert_eq!((event, term, early), (0, 0, 0));
        last
    }

    fn last(&self) -> Option<(c_int, String)> {
        self.messages.0.lock().unwrap().last().cloned()
    }
}

impl Drop for Fmi3 {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { (api().free)(self.c) };
    }
}

const OUTPUTS: [c_uint; 6] = [
    vr::TIP_DEFLECTION,
    vr::TIP_TWIST,
    vr::HINGE_MOMENT,
    vr::CN,
    vr::CM,
    vr::X_FIRST,
];

#[test]
fn version_and_token() {
    // SAFETY: a static string.
    let v = unsafe { CStr::from_ptr((api().version)()) };
    assert_eq!(v.to_str().unwrap(), "3.0");
    let Err(messages) = Fmi3::try_new("{not-the-token}") else {
        panic!("a wrong instantiation token was accepted");
    };
    let m = messages.0.lock().unwrap();
    assert!(
        m.iter().any(|(s, t)| *s == common::ERROR
            && t.starts_with("fmi3InstantiateCoSimulation: GUID mismatch")),
        "{m:?}"
    );
}

/// The same inputs through fmi3 and fmi2: every output equal bit for bit over 30 steps,
/// and `lastSuccessfulTime` the end of each step.
#[test]
fn outputs_equal_the_fmi2_functions_bitwise() {
    let token = common::guid();
    let f3 = Fmi3::try_new(&token).unwrap_or_else(|m| panic!("{:?}", m.0.lock().unwrap()));
    let f2 = common::Instance::new("fin2");
    let inputs = [(vr::Q, 80e3), (vr::ALPHA, 1f64.to_radians())];
    // SAFETY: valid instance.
    assert_eq!(
        unsafe { (api().enter_init)(f3.c, 0, 0.0, 0.0, 0, 0.0) },
        common::OK
    );
    assert_eq!(f2.setup(0.0, None), common::OK);
    assert_eq!(f2.enter_init(), common::OK);
    for (r, v) in inputs {
        // SAFETY: one value.
        assert_eq!(unsafe { (api().set_f64)(f3.c, &r, 1, &v, 1) }, common::OK);
        assert_eq!(f2.set_real(&[r], &[v]), common::OK);
    }
    // SAFETY: valid instance.
    assert_eq!(
        unsafe { (api().exit_init)(f3.c) },
        common::OK,
        "{:?}",
        f3.last()
    );
    assert_eq!(f2.exit_init(), common::OK);
    let (mut t, h) = (0.0, 1e-3);
    for k in 0..30 {
        if k == 10 {
            let v = 2f64.to_radians();
            // SAFETY: one value.
            assert_eq!(
                unsafe { (api().set_f64)(f3.c, &vr::ALPHA, 1, &v, 1) },
                common::OK
            );
            assert_eq!(f2.set_real(&[vr::ALPHA], &[v]), common::OK);
        }
        let last = f3.step(t, h);
        assert_eq!(f2.do_step(t, h), common::OK);
        t += h;
        assert_eq!(last, t);
        let a = f3.reals(&OUTPUTS);
        let b: Vec<f64> = OUTPUTS.iter().map(|&r| f2.real(r)).collect();
        assert_eq!(
            a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            b.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            "step {k}"
        );
    }
    eprintln!(
        "fmi3 == fmi2 bit for bit over 30 steps; final tip deflection {:e} m",
        f3.reals(&[vr::TIP_DEFLECTION])[0]
    );
    // SAFETY: valid instance.
    assert_eq!(unsafe { (api().terminate)(f3.c) }, common::OK);
}

/// Get, serialise, step, deserialise, set, the same steps: bit for bit.
#[test]
fn fmu_state_round_trip_bitwise() {
    let f = Fmi3::try_new(&common::guid()).unwrap_or_else(|m| panic!("{:?}", m.0.lock().unwrap()));
    let api = api();
    // SAFETY: valid instance and pointers throughout.
    unsafe {
        assert_eq!((api.enter_init)(f.c, 0, 0.0, 0.0, 0, 0.0), common::OK);
        assert_eq!((api.exit_init)(f.c), common::OK);
    }
    let (mut t, h) = (0.0, 1e-3);
    for _ in 0..10 {
        f.step(t, h);
        t += h;
    }
    let mut state: *mut c_void = std::ptr::null_mut();
    let mut size = 0usize;
    let bytes = unsafe {
        assert_eq!((api.get_state)(f.c, &mut state), common::OK);
        assert_eq!((api.state_size)(f.c, state, &mut size), common::OK);
        let mut b = vec![0u8; size];
        assert_eq!(
            (api.serialize)(f.c, state, b.as_mut_ptr(), size),
            common::OK
        );
        b
    };
    let t0 = t;
    let run = |t: &mut f64| -> Vec<u64> {
        let mut out = Vec::new();
        for _ in 0..10 {
            f.step(*t, h);
            *t += h;
            out.extend(f.reals(&OUTPUTS).iter().map(|v| v.to_bits()));
        }
        out
    };
    let first = run(&mut t);
    let mut restored: *mut c_void = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            (api.deserialize)(f.c, bytes.as_ptr(), bytes.len(), &mut restored),
            common::OK
        );
        assert_eq!((api.set_state)(f.c, restored), common::OK);
    }
    let mut t = t0;
    let second = run(&mut t);
    assert_eq!(first, second);
    unsafe {
        assert_eq!((api.free_state)(f.c, &mut state), common::OK);
        assert_eq!((api.free_state)(f.c, &mut restored), common::OK);
        assert!(state.is_null() && restored.is_null());
    }
    eprintln!("fmi3 state of {size} bytes: 10 steps after deserialise equal bit for bit");
}

/// Errors with messages in FMI 3.0 terms: wrong nValues, a type without variables, a
/// Real through the enumeration function, event mode; a null instance.
#[test]
fn errors_of_undeclared_capabilities() {
    let f = Fmi3::try_new(&common::guid()).unwrap_or_else(|m| panic!("{:?}", m.0.lock().unwrap()));
    let api = api();
    unsafe {
        assert_eq!((api.enter_init)(f.c, 0, 0.0, 0.0, 0, 0.0), common::OK);
        let mut two = [0.0f64; 2];
        let s = (api.get_f64)(f.c, &vr::CN, 1, two.as_mut_ptr(), 2);
        assert_eq!(s, common::ERROR);
        assert!(
            f.last().unwrap().1.contains("nValues = 2"),
            "{:?}",
            f.last()
        );
        let mut x = 0.0f32;
        assert_eq!((api.get_f32)(f.c, &vr::CN, 1, &mut x, 1), common::ERROR);
        assert!(f
            .last()
            .unwrap()
            .1
            .starts_with("fmi3GetFloat32: the FMU has no Float32"));
        let mut i = 0i64;
        assert_eq!((api.get_i64)(f.c, &vr::MACH, 1, &mut i, 1), common::ERROR);
        assert!(
            f.last().unwrap().1.contains("use fmi3GetInt32"),
            "{:?}",
            f.last()
        );
        assert_eq!((api.enter_event_mode)(f.c), common::ERROR);
        assert!(f.last().unwrap().1.contains("hasEventMode = false"));
        // the calling sequence: fmi3DoStep before exiting initialization
        let s = (api.do_step)(
            f.c,
            0.0,
            1e-3,
            0,
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
        );
        assert_eq!(s, common::ERROR);
        let (_, m) = f.last().unwrap();
        assert!(m.starts_with("fmi3DoStep: illegal call sequence"), "{m}");
        assert!(!m.contains("fmi2"), "{m}");
        assert_eq!((api.exit_init)(std::ptr::null_mut()), common::ERROR);
    }
}

/// fmi3GetDirectionalDerivative equals fmi2GetDirectionalDerivative bit for bit (every
/// output on a seed in all four inputs at once) at the same state; nSeed is checked.
#[test]
fn directional_derivatives_equal_fmi2() {
    let f3 = Fmi3::try_new(&common::guid()).unwrap_or_else(|m| panic!("{:?}", m.0.lock().unwrap()));
    let f2 = common::Instance::new("fin2");
    let api = api();
    unsafe {
        assert_eq!((api.enter_init)(f3.c, 0, 0.0, 0.0, 0, 0.0), common::OK);
        assert_eq!((api.exit_init)(f3.c), common::OK);
    }
    f2.initialize(None);
    let (mut t, h) = (0.0, 1e-3);
    for _ in 0..3 {
        f3.step(t, h);
        assert_eq!(f2.do_step(t, h), common::OK);
        t += h;
    }
    let outputs: Vec<c_uint> = aerofin::model::INFO
        .variables
        .iter()
        .filter(|v| v.causality == aerofin::fmi::variables::Causality::Output)
        .filter(|v| v.kind.base_type() == aerofin::fmi::variables::BaseType::Real)
        .map(|v| v.value_reference)
        .collect();
    let knowns = [vr::MACH, vr::Q, vr::ALPHA, vr::DELTA];
    let seed = [0.3, 1e-4, 2.0, 0.5];
    let (mut a, mut b) = (vec![0.0; outputs.len()], vec![0.0; outputs.len()]);
    unsafe {
        let s = (api.directional)(
            f3.c,
            outputs.as_ptr(),
            outputs.len(),
            knowns.as_ptr(),
            4,
            seed.as_ptr(),
            4,
            a.as_mut_ptr(),
            a.len(),
        );
        assert_eq!(s, common::OK, "{:?}", f3.last());
        let s = (common::fmu().api.get_directional_derivative)(
            f2.c,
            outputs.as_ptr(),
            outputs.len(),
            knowns.as_ptr(),
            4,
            seed.as_ptr(),
            b.as_mut_ptr(),
        );
        assert_eq!(s, common::OK);
        assert_eq!(
            (api.directional)(
                f3.c,
                outputs.as_ptr(),
                1,
                knowns.as_ptr(),
                4,
                seed.as_ptr(),
                3,
                a.as_mut_ptr(),
                1
            ),
            common::ERROR
        );
    }
    assert!(
        f3.last().unwrap().1.contains("nSeed = 3"),
        "{:?}",
        f3.last()
    );
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
    assert!(a.iter().any(|&d| d != 0.0));
}
