//! Heap allocations of `fmi2DoStep` through the C ABI (the standard: hot loops allocate
//! nothing). A counting global allocator counts the allocations of the calling thread; on
//! the default fin (modal formulation, default loads), once running, a 1 ms communication
//! step makes none, with the inputs held and with every input moving at every step (Mach,
//! q and α as in `cargo bench --bench flight`, α kept within the linear-plate validity so
//! that nothing is logged: a log message allocates). `fmi2SetReal` of a new flight
//! condition may allocate (a new correction at a new Mach number, the Jacobians); its count
//! is printed.

use aerofin::fmi::exports::{
    fmi2DoStep, fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2FreeInstance,
    fmi2GetReal, fmi2Instantiate, fmi2SetReal, fmi2SetupExperiment,
};
use aerofin::fmi::model_description::guid;
use aerofin::fmi::types::fmi2CallbackFunctions;
use aerofin::model::variables::vr;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::CString;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the count is a thread-local cell.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: the caller's layout, passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: a pointer of this allocator, i.e. of the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: as for `dealloc`.
        unsafe { System.realloc(ptr, layout, size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn do_step_allocates_nothing_once_running() {
    let name = CString::new("fin").unwrap();
    let guid = CString::new(guid(&aerofin::model::INFO)).unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let inputs = [vr::MACH, vr::Q, vr::ALPHA];
    let outputs = [vr::CN, vr::TIP_DEFLECTION];
    let h = 1e-3;
    // SAFETY: a live instance; the pointers outlive each call.
    unsafe {
        let c = fmi2Instantiate(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) as i32, 0);
        assert_eq!(fmi2EnterInitializationMode(c) as i32, 0);
        assert_eq!(fmi2ExitInitializationMode(c) as i32, 0);
        let mut t = 0.0;
        let mut y = [0.0; 2];
        for (label, moving) in [("held", false), ("moving", true)] {
            let (mut set, mut step, mut get) = (0, 0, 0);
            for k in 0..300 {
                let s = t;
                let u = if moving {
                    [
                        2.51 + 0.3 * s,
                        50e3 + 1e4 * s,
                        (0.5 + 0.5 * (2.0 * std::f64::consts::PI * 3.0 * s).sin()).to_radians(),
                    ]
                } else {
                    [2.51, 50e3, 0.5f64.to_radians()]
                };
                let a0 = allocations();
                assert_eq!(fmi2SetReal(c, inputs.as_ptr(), 3, u.as_ptr()) as i32, 0);
                let a1 = allocations();
                assert_eq!(fmi2DoStep(c, t, h, 1) as i32, 0, "{label} step {k}");
                let a2 = allocations();
                assert_eq!(
                    fmi2GetReal(c, outputs.as_ptr(), 2, y.as_mut_ptr()) as i32,
                    0
                );
                let a3 = allocations();
                t += h;
                // (the first steps of each phase fill the step's scratch)
                if k >= 10 {
                    set += a1 - a0;
                    step += a2 - a1;
                    get += a3 - a2;
                }
            }
            eprintln!(
                "{label}: allocations in 290 steps: fmi2SetReal {set}, fmi2DoStep {step}, \
                 fmi2GetReal (C_N, tip deflection) {get}"
            );
            assert_eq!(step, 0, "{label}: fmi2DoStep allocated");
            assert_eq!(get, 0, "{label}: fmi2GetReal of plain outputs allocated");
        }
        fmi2FreeInstance(c);
    }
}
