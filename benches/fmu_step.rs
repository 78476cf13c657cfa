//! One 1 ms communication step of the default fin through the FMI C ABI against the same
//! physics through the Rust API (`cargo bench --bench fmu_step`), and the sizing of a rig:
//! one instance and four instances on four threads of one process (a missile's four fins),
//! 1 s of simulated time each in 1 ms communication steps (wall time; on a machine with
//! fewer cores than instances the threads share them). The FMI functions are called as
//! the exported `extern "C"` functions of the library (the same code a host reaches
//! through dlopen).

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
use std::time::{Duration, Instant};

const H: f64 = 1e-3;

/// An instance at the FMU's start values, initialised and in step mode.
struct Instance(aerofin::fmi::types::fmi2Component);

// SAFETY: an instance is used by one thread at a time (the FMI rule for one instance; the
// library keeps no global state).
unsafe impl Send for Instance {}

impl Instance {
    fn new(name: &str) -> Self {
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

/// 1 s of simulated time on each of `count` instances, one thread each.
fn rig(c: &mut Criterion, count: usize) {
    let steps = (1.0 / H).round() as usize;
    let mut instances: Vec<(Instance, f64)> = (0..count)
        .map(|i| (Instance::new(&format!("fin{i}")), 0.0))
        .collect();
    let mut group = c.benchmark_group("rig");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    group.bench_function(
        format!("{count} instance(s) on {count} thread(s), 1 s simulated each (1000 x fmi2DoStep(1 ms)), wall"),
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
    rig(c, 1);
    rig(c, 4);
}

criterion_group!(benches, step, rigs);
criterion_main!(benches);
