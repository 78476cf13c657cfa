//! One 1 ms communication step of the default fin through the FMI C ABI against the same
//! physics through the Rust API (`cargo bench --bench fmu_step`), and the sizing of a rig:
//! one instance and four instances on four threads of one process (a missile's four fins),
//! 1 s of simulated time each in 1 ms communication steps (wall time; on a machine with
//! fewer cores than instances the threads share them). The FMI functions are called as
//! the exported `extern "C"` functions of the library (the same code a host reaches
//! through dlopen).
//!
//! `reduced/`: fmi2DoStep(1 ms) with exact loads and with the reduced-order load model
//! (`solver.reduced_loads_tolerance` = 1e−8), from the equilibrium and in a developed
//! oscillation of ~1 mm at the tip (`solver.initial_modal_velocity` = 0.16 1/s, mode 1),
//! side by side; each instance is first run 0.25 s (the model is fitted after ~0.2 s), and
//! every 100 timed steps start again from that state (fmi2SetFMUstate, not timed), so the
//! oscillation does not decay over the benchmark. The rig again with the reduced-order
//! loads.

use aerofin::coupling::simulation::{Inputs, Simulation, SimulationSettings};
use aerofin::fmi::exports::{
    fmi2DoStep, fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2FreeFMUstate,
    fmi2FreeInstance, fmi2GetFMUstate, fmi2Instantiate, fmi2SetFMUstate, fmi2SetReal,
    fmi2SetupExperiment,
};
use aerofin::fmi::model_description::guid;
use aerofin::fmi::types::fmi2CallbackFunctions;
use aerofin::geometry::Fin;
use aerofin::model::variables::vr;
use criterion::{criterion_group, criterion_main, Criterion};
use std::ffi::CString;
use std::time::{Duration, Instant};

const H: f64 = 1e-3;

/// An instance at the FMU's start values, initialised and in step mode.
struct Instance(aerofin::fmi::types::fmi2Component);

// SAFETY: an instance is used by one thread at a time (the FMI rule for one instance; the
// library keeps no global state).
unsafe impl Send for Instance {}

impl Instance {
    fn new(name: &str) -> Self {
        Self::with(name, &[])
    }

    /// An instance with the Real parameters `(value reference, value)` set before
    /// initialisation.
    fn with(name: &str, parameters: &[(u32, f64)]) -> Self {
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid(&aerofin::model::INFO)).unwrap();
        let callbacks = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        // SAFETY: valid NUL-terminated strings and a callback struct that outlive the call.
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
        // SAFETY: `comp` is a live instance.
        unsafe {
            for (vr, value) in parameters {
                assert_eq!(fmi2SetReal(comp, vr, 1, value) as i32, 0);
            }
            assert_eq!(fmi2SetupExperiment(comp, 0, 0.0, 0.0, 0, 0.0) as i32, 0);
            assert_eq!(fmi2EnterInitializationMode(comp) as i32, 0);
            assert_eq!(fmi2ExitInitializationMode(comp) as i32, 0);
        }
        Self(comp)
    }

    /// `steps` communication steps of `H` from `t`; the time reached.
    fn run(&mut self, mut t: f64, steps: usize) -> f64 {
        for _ in 0..steps {
            // SAFETY: a live instance in step mode.
            let s = unsafe { fmi2DoStep(self.0, t, H, 1) };
            assert_eq!(s as i32, 0);
            t += H;
        }
        t
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { fmi2FreeInstance(self.0) };
    }
}

/// 1 s of simulated time on each of `count` instances, one thread each, with the Real
/// parameters `parameters` (`label` names them), after a warm-up of `warm` steps.
fn rig(c: &mut Criterion, count: usize, parameters: &[(u32, f64)], label: &str, warm: usize) {
    let steps = (1.0 / H).round() as usize;
    let mut instances: Vec<(Instance, f64)> = (0..count)
        .map(|i| {
            let mut instance = Instance::with(&format!("fin{i}"), parameters);
            let t = instance.run(0.0, warm);
            (instance, t)
        })
        .collect();
    let mut group = c.benchmark_group("rig");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    group.bench_function(
        format!("{count} instance(s) on {count} thread(s), 1 s simulated each (1000 x fmi2DoStep(1 ms)){label}, wall"),
        |b| {
            b.iter_custom(|iterations| {
                let start = Instant::now();
                for _ in 0..iterations {
                    std::thread::scope(|scope| {
                        for (instance, t) in instances.iter_mut() {
                            scope.spawn(move || *t = instance.run(*t, steps));
                        }
                    });
                }
                start.elapsed()
            })
        },
    );
    group.finish();
}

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

    let mut fmu = Instance::new("bench");
    let mut t = 0.0;
    c.bench_function("FMI C ABI: fmi2DoStep(1 ms), default fin", |b| {
        b.iter(|| t = fmu.run(t, 1))
    });
}

fn rigs(c: &mut Criterion) {
    rig(c, 1, &[], "", 0);
    rig(c, 4, &[], "", 0);
    let reduced = [(vr::REDUCED_LOADS_TOLERANCE, 1e-8)];
    rig(c, 1, &reduced, ", reduced-order loads", 250);
    rig(c, 4, &reduced, ", reduced-order loads", 250);
}

/// fmi2DoStep(1 ms), exact and reduced-order loads, from the equilibrium and in a 1 mm
/// oscillation (module docs).
fn reduced(c: &mut Criterion) {
    let mut group = c.benchmark_group("reduced");
    for (case, v0) in [("equilibrium", 0.0), ("1 mm oscillation", 0.16)] {
        for (loads, tolerance) in [("exact", 0.0), ("reduced-order 1e-8", 1e-8)] {
            let mut fmu = Instance::with(
                "bench",
                &[
                    (vr::INITIAL_MODAL_VELOCITY, v0),
                    (vr::REDUCED_LOADS_TOLERANCE, tolerance),
                ],
            );
            let t0 = fmu.run(0.0, 250);
            let mut state: aerofin::fmi::types::fmi2FMUstate = std::ptr::null_mut();
            // SAFETY: a live instance; `state` is written by the call.
            assert_eq!(unsafe { fmi2GetFMUstate(fmu.0, &mut state) } as i32, 0);
            group.bench_function(format!("fmi2DoStep(1 ms), {case}, {loads} loads"), |b| {
                b.iter_custom(|iterations| {
                    let mut total = Duration::ZERO;
                    let mut left = iterations as usize;
                    while left > 0 {
                        let chunk = left.min(100);
                        // SAFETY: `state` is a live state of this instance.
                        assert_eq!(unsafe { fmi2SetFMUstate(fmu.0, state) } as i32, 0);
                        let start = Instant::now();
                        fmu.run(t0, chunk);
                        total += start.elapsed();
                        left -= chunk;
                    }
                    total
                })
            });
            // SAFETY: `state` came from fmi2GetFMUstate of this instance.
            assert_eq!(unsafe { fmi2FreeFMUstate(fmu.0, &mut state) } as i32, 0);
        }
    }
    group.finish();
}

criterion_group!(benches, step, reduced, rigs);
criterion_main!(benches);
