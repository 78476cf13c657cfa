//! One 1 ms communication step of the default fin through the FMI C ABI against the same
//! physics through the Rust API (`cargo bench --bench fmu_step`). The FMI functions are
//! called as the exported `extern "C"` functions of the library (the same code a host
//! reaches through dlopen).

use aerofin::coupling::simulation::{Inputs, Simulation, SimulationSettings};
use aerofin::fmi::exports::{
    fmi2DoStep, fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2FreeInstance,
    fmi2Instantiate, fmi2SetupExperiment,
};
use aerofin::fmi::model_description::guid;
use aerofin::fmi::types::fmi2CallbackFunctions;
use aerofin::geometry::Fin;
use criterion::{criterion_group, criterion_main, Criterion};
use std::ffi::CString;

const H: f64 = 1e-3;

fn step(c: &mut Criterion) {
    // The FMU's start values: M 2.51, q 50 kPa, α 0.5°, static equilibrium start.
    let inputs = Inputs {
        mach: 2.51,
        q: 50e3,
        alpha: 0.5f64.to_radians(),
        delta: 0.0,
    };
    let mut sim = Simulation::new(&Fin::default(), SimulationSettings::default(), inputs)
        .expect("simulation");
    c.bench_function("Rust API: Simulation::advance(1 ms), default fin", |b| {
        b.iter(|| sim.advance(H).expect("step"))
    });

    let name = CString::new("bench").unwrap();
    let guid = CString::new(guid(&aerofin::model::INFO)).unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    // SAFETY: valid NUL-terminated strings and a callback struct that outlive the calls.
    let comp = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        )
    };
    assert!(!comp.is_null());
    unsafe {
        assert_eq!(fmi2SetupExperiment(comp, 0, 0.0, 0.0, 0, 0.0) as i32, 0);
        assert_eq!(fmi2EnterInitializationMode(comp) as i32, 0);
        assert_eq!(fmi2ExitInitializationMode(comp) as i32, 0);
    }
    let mut t = 0.0;
    c.bench_function("FMI C ABI: fmi2DoStep(1 ms), default fin", |b| {
        b.iter(|| {
            // SAFETY: `comp` is a live instance in step mode.
            let s = unsafe { fmi2DoStep(comp, t, H, 1) };
            assert_eq!(s as i32, 0);
            t += H;
        })
    });
    unsafe { fmi2FreeInstance(comp) };
}

criterion_group!(benches, step);
criterion_main!(benches);
