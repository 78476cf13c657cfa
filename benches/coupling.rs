//! One coupled time step per formulation and one complete flutter search
//! (`cargo bench --bench coupling`; issue 4, "Speed").
//!
//! ATM wing, 20 × 44 grid, 6 modes, third-order LPT (Donovan / Van Dyke), M = 2.51,
//! α = 0.5°, default Δt = T_min/π², default coupling tolerance (1e−10) and iteration cap.
//!
//! * modal and full-order Newmark steps at q = 100 kPa from a disturbed state: the static
//!   equilibrium with ẋ₂ = 1e−2 1/s (the disturbance; |x₂ − x₂,eq| ≈ 1e−5, a
//!   hundredth of a millimetre at the tip) and 1 1/s (a developed oscillation,
//!   |x₂ − x₂,eq| ≈ 1e−3, about 1 mm at the tip; the full order with the same velocity
//!   field Φ₂), advanced 100 steps so that the acceleration is consistent. Every timed
//!   step starts again from that state (`iter_batched`), so the state does not decay
//!   towards the equilibrium over the benchmark and the sub-iteration count stays
//!   representative.
//! * the modal stepper as the FMU runs it, with the default (lifting-surface-corrected)
//!   loads: `Simulation::advance(Δt)` over 1 s of simulated time from ẋ₂ = 1e−2 and
//!   0.3 1/s (≈ 7 600 steps), the target (≤ 1 s;
//!   stretch ≤ 0.2 s).
//! * one linearised (LTI, exact discretisation) step.
//! * one complete flutter search with `FlutterParams::default()` (strips), the
//!   lifting-surface correction's build at one Mach number, and the search with it;
//! * 0.1 s of a spindle-mounted fin's free-play limit cycle (k_θ = 800 N·m/rad,
//!   g = 0.005 rad, 53.6 kPa, α = 0), steps split at the contacts, and the same 0.1 s of
//!   the fin without the free-play and of the clamped fin (per step: the time over the
//!   steps the bench prints).
//! * the reduced-order load model: one hundred `Simulation::advance(1 ms)` with exact and
//!   cubic loads, from the equilibrium and in a 1 mm oscillation (`reduced_loads`).
//!
//! Every benchmark runs twice: `wall/…` measures wall-clock time (criterion's default),
//! `cpu/…` the CPU time of the benchmarking thread (`CLOCK_THREAD_CPUTIME_ID`). On a
//! machine shared with other jobs the wall time includes the time the thread waits for a
//! core; the thread's CPU time does not, and is what the wall time would be on an idle
//! machine (up to cache and memory-bandwidth contention). Select one with
//! `cargo bench --bench coupling -- cpu/` (or `wall/`).

use aerofin::aerodynamics::gas::free_stream::{FlowCondition, FreeStream};
use aerofin::aerodynamics::loads::AeroSettings;
use aerofin::coupling::equilibrium::{full_equilibrium, EquilibriumParams};
use aerofin::coupling::loads::correction::ModalCorrection;
use aerofin::coupling::marching::full_order::FullNewmark;
use aerofin::coupling::marching::lti::LtiStepper;
use aerofin::coupling::marching::modal::ModalNewmark;
use aerofin::coupling::marching::newmark::{default_time_step, NewmarkParams, State};
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::model::modal_terms::ModalTerms;
use aerofin::coupling::simulation::{Inputs, LoadModel, Simulation, SimulationSettings};
use aerofin::coupling::stability::flutter::{FlutterAnalysis, FlutterParams};
use aerofin::coupling::stability::linearisation::linearise;
use aerofin::geometry::fin::{Mount, MountKind};
use aerofin::geometry::Fin;
use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{black_box, criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use std::sync::Arc;
use std::time::Duration;

const MACH: f64 = 2.51;
const Q: f64 = 100e3;
/// Initial modal velocity of mode 2 [1/s].
const V0: f64 = 1.0;
/// Steps taken from the disturbance before timing.
const WARM_STEPS: usize = 100;

fn alpha() -> f64 {
    0.5f64.to_radians()
}

/// CPU time of the calling thread [ns].
fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a Linux constant.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Criterion measurement: CPU time of the benchmarking thread.
struct ThreadCpuTime;

impl Measurement for ThreadCpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns() - start
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &CpuFormatter
    }
}

/// Formats nanoseconds of CPU time.
struct CpuFormatter;

impl ValueFormatter for CpuFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (factor, unit) = if typical < 1e3 {
            (1.0, "ns cpu")
        } else if typical < 1e6 {
            (1e-3, "µs cpu")
        } else if typical < 1e9 {
            (1e-6, "ms cpu")
        } else {
            (1e-9, "s cpu")
        };
        values.iter_mut().for_each(|v| *v *= factor);
        unit
    }
    fn scale_throughputs(&self, _typical: f64, t: &Throughput, values: &mut [f64]) -> &'static str {
        let per = match *t {
            Throughput::Bytes(n) | Throughput::BytesDecimal(n) | Throughput::Elements(n) => {
                n as f64
            }
        };
        values.iter_mut().for_each(|v| *v = per * 1e9 / *v);
        "/s cpu"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

fn wall(c: &mut Criterion<WallTime>) {
    coupling(c, "wall");
}

fn cpu(c: &mut Criterion<ThreadCpuTime>) {
    coupling(c, "cpu");
}

fn coupling<M: Measurement + 'static>(c: &mut Criterion<M>, clock: &str) {
    let fin = Fin::default();
    let model = Arc::new(AeroelasticModel::new(&fin, AeroSettings::default()).expect("modes"));
    let n = model.mode_count();
    let fs = FreeStream::new(FlowCondition {
        mach: MACH,
        dynamic_pressure: Q,
        alpha: alpha(),
        static_temperature: None,
    })
    .expect("free stream");
    let dt = default_time_step(&model);
    let defaults = SimulationSettings::default();
    let params = NewmarkParams {
        dt,
        tolerance: defaults.coupling_tolerance,
        max_iterations: defaults.max_coupling_iterations,
        structural_damping: 0.0,
    };
    let lin = linearise(
        &model,
        &fs,
        ModalTerms::default(),
        &vec![0.0; n],
        0.0,
        EquilibriumParams::default(),
    )
    .expect("linearisation");

    // Modal Newmark with the quasi-Newton matrix from the exact Jacobians at equilibrium.
    let mut k_a = vec![0.0; n * n];
    for r in 0..n {
        for col in 0..n {
            let diag = if r == col {
                model.omega()[r].powi(2)
            } else {
                0.0
            };
            k_a[r * n + col] = diag - lin.stiffness[r * n + col];
        }
    }
    let modal0 = ModalNewmark::new(&model, params, Some((&k_a, &lin.c_aero)));
    for v0 in [1e-2, V0] {
        let mut modal = modal0.clone();
        let mut state = State::zeros(n);
        state.u.clone_from(&lin.equilibrium.x);
        state.v[1] = v0;
        modal
            .initial_acceleration(&model, &fs, &mut state)
            .expect("loads");
        let mut iterations = 0;
        for _ in 0..WARM_STEPS {
            iterations = modal.step(&model, &fs, &mut state).expect("step").0;
        }
        eprintln!(
            "modal, ẋ₂(0) = {v0}: Δt = {dt:.4e} s, |x₂ − x₂,eq| = {:.2e}, {iterations} sub-iterations per step",
            (state.u[1] - lin.equilibrium.x[1]).abs()
        );
        let mut group = c.benchmark_group(format!("{clock}/modal"));
        group.bench_function(
            format!("modal Newmark step (20x44, 6 modes, LPT 3, 100 kPa, xdot2(0) = {v0})"),
            |b| {
                b.iter_batched(
                    || state.clone(),
                    |mut s| black_box(modal.step(&model, &fs, &mut s).expect("step")),
                    BatchSize::SmallInput,
                )
            },
        );
        group.finish();
    }

    // Full order: all free DOF, sparse factor of M + βΔt²K.
    let mut full = FullNewmark::new(&model, params).expect("factor");
    let eq = full_equilibrium(
        &model,
        &fs,
        ModalTerms::default(),
        EquilibriumParams::default(),
    )
    .expect("equilibrium");
    let mut fstate = State::zeros(model.structure.dof_count());
    fstate.u = eq.u;
    fstate
        .v
        .iter_mut()
        .zip(model.modes.shape(1))
        .for_each(|(v, p)| *v = V0 * p);
    full.initial_acceleration(&model, &fs, &mut fstate)
        .expect("loads");
    let mut full_iterations = 0;
    for _ in 0..WARM_STEPS {
        full_iterations = full.step(&model, &fs, &mut fstate).expect("step").0;
    }
    eprintln!(
        "full order: {} DOF, {full_iterations} sub-iterations per step",
        fstate.u.len()
    );
    let mut group = c.benchmark_group(format!("{clock}/full order"));
    group.sample_size(20);
    group.bench_function("full-order Newmark step (20x44, LPT 3, 100 kPa)", |b| {
        b.iter_batched(
            || fstate.clone(),
            |mut s| black_box(full.step(&model, &fs, &mut s).expect("step")),
            BatchSize::SmallInput,
        )
    });
    group.finish();

    // Linearised: z ← e^{AΔt} z.
    let mut lti = LtiStepper::new(&lin, dt);
    let mut x = lin.equilibrium.x.clone();
    let mut v = vec![0.0; n];
    v[1] = V0;
    let mut group = c.benchmark_group(format!("{clock}/linearised"));
    group.bench_function("linearised (LTI) step (6 modes)", |b| {
        b.iter(|| {
            lti.step(black_box(&mut x), black_box(&mut v), &mut []);
        })
    });
    group.finish();

    // 1 s of simulated time through the Simulation facade.
    let inputs = Inputs {
        mach: MACH,
        q: Q,
        alpha: alpha(),
        delta: 0.0,
    };
    let mut group = c.benchmark_group(format!("{clock}/simulated second"));
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    // With the default (corrected) loads ẋ₂ = 1 1/s takes the leading edge past the
    // shock-expansion envelope within 15 ms at 100 kPa; 0.3 1/s is a developed oscillation
    // (26 mm at the tip) that stays inside.
    for v0 in [1e-2, 0.3] {
        let settings = SimulationSettings {
            initial_modal_velocity: v0,
            perturb_mode: 2,
            ..SimulationSettings::default()
        };
        let start = Simulation::with_model(model.clone(), settings, inputs).expect("simulation");
        let steps = (1.0 / start.dt()).ceil() as usize;
        eprintln!(
            "1 s of simulated time = {steps} steps of {:.4e} s",
            start.dt()
        );
        bench_advance(
            &mut group,
            format!("Simulation::advance(dt) x 1 s, modal, 100 kPa, xdot2(0) = {v0}"),
            &start,
            steps,
        );
    }
    group.finish();

    // One flutter search.
    let mut group = c.benchmark_group(format!("{clock}/flutter"));
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    group.bench_function("flutter search M 2.51 α 0.5° (default params)", |b| {
        b.iter(|| {
            black_box(
                FlutterAnalysis::new(&model, MACH, alpha(), FlutterParams::default())
                    .run()
                    .expect("flutter"),
            )
        })
    });
    // The lifting-surface correction: built once per Mach number (the FMU rebuilds it when
    // Mach moves by more than its tolerance), and the search with its lag states.
    group.bench_function(
        "lifting-surface correction build M 2.51 (24 boxes, 2 lags)",
        |b| {
            b.iter(|| {
                black_box(ModalCorrection::for_model(&model, MACH, None).expect("correction"))
            })
        },
    );
    let correction = ModalCorrection::for_model(&model, MACH, None).expect("correction");
    group.bench_function("flutter search M 2.51 α 0.5° with the correction", |b| {
        b.iter(|| {
            black_box(
                FlutterAnalysis::new(&model, MACH, alpha(), FlutterParams::default())
                    .with_correction(correction.as_ref())
                    .run()
                    .expect("flutter"),
            )
        })
    });
    group.finish();

    // A spindle-mounted fin with free-play (k_θ = 800 N·m/rad, g = 0.005 rad) in its limit
    // cycle at 53.6 kPa: 0.1 s of simulated time, every step split at the contacts.
    let mut def = *fin.definition();
    def.mount = Mount {
        kind: MountKind::Spindle,
        hinge_stiffness: Some(800.0),
        freeplay: Some(0.005),
        ..Mount::default()
    };
    let spindle = Fin::new(def).expect("spindle fin");
    let settings = SimulationSettings {
        initial_modal_velocity: 5.0,
        perturb_mode: 1,
        ..SimulationSettings::default()
    };
    let inputs = Inputs {
        mach: MACH,
        q: 53.6e3,
        alpha: 0.0,
        delta: 0.0,
    };
    let mut group = c.benchmark_group(format!("{clock}/free-play"));
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    // The same 0.1 s without the free-play (the linear actuator, the same modes and Δt)
    // and of the clamped fin, from the same disturbance: the cost of a step against the
    // cost of the contacts (issue 13: within 20 %). Per step: the time over the steps.
    def.mount.freeplay = None;
    let linear = Fin::new(def).expect("spindle fin");
    for (name, fin) in [
        ("spindle, free-play LCO", &spindle),
        ("spindle, no free-play", &linear),
        ("clamped", &fin),
    ] {
        let mut start = Simulation::new(fin, settings, inputs).expect("simulation");
        start.advance(0.5).expect("into the limit cycle");
        let steps = (0.1 / start.dt()).ceil() as usize;
        eprintln!("{name}: {steps} steps of {:.4e} s", start.dt());
        bench_advance(
            &mut group,
            format!("Simulation::advance(dt) x 0.1 s, {name}"),
            &start,
            steps,
        );
    }
    group.finish();
    reduced_loads(c, clock);
}

/// The reduced-order load model (issue 14): 0.1 s as one hundred `Simulation::advance(1 ms)`
/// (the FMU's communication step) of the clamped ATM wing at 50 kPa with the default
/// (corrected) loads, exact and with `LoadModel::Cubic { tolerance: 1e-8 }`, from the
/// equilibrium (ẋ₁(0) = 1e−3 1/s) and in a developed oscillation of 1 mm at the tip
/// (ẋ₁(0) = 0.16 1/s, timed from t = 0.1 s). Each sample starts from a copy of the state
/// (the model's fit is made once, before).
fn reduced_loads<M: Measurement>(c: &mut Criterion<M>, clock: &str) {
    let inputs = Inputs {
        mach: 2.51,
        q: 50e3,
        alpha: alpha(),
        delta: 0.0,
    };
    let mut group = c.benchmark_group(format!("{clock}/reduced loads"));
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    for (case, v0, warm) in [("equilibrium", 1e-3, 0.0), ("1 mm oscillation", 0.16, 0.1)] {
        for (loads, load_model) in [
            ("exact", LoadModel::Exact),
            ("cubic 1e-8", LoadModel::Cubic { tolerance: 1e-8 }),
        ] {
            let settings = SimulationSettings {
                initial_modal_velocity: v0,
                load_model,
                ..SimulationSettings::default()
            };
            let mut start = Simulation::new(&Fin::default(), settings, inputs).expect("sim");
            if warm > 0.0 {
                start.advance(warm).expect("warm-up");
            }
            group.bench_function(format!("100 x advance(1 ms), {case}, {loads} loads"), |b| {
                b.iter_batched(
                    || start.clone(),
                    |mut sim| {
                        for _ in 0..100 {
                            sim.advance(1e-3).expect("step");
                        }
                        black_box(sim.outputs().x[1])
                    },
                    BatchSize::LargeInput,
                )
            });
        }
    }
    group.finish();
}

/// Times `steps` calls of `Simulation::advance(dt)`, each sample from a copy of `start`.
fn bench_advance<M: Measurement>(
    group: &mut criterion::BenchmarkGroup<'_, M>,
    name: String,
    start: &Simulation,
    steps: usize,
) {
    group.bench_function(name, |b| {
        b.iter_batched(
            || start.clone(),
            |mut sim| {
                let h = sim.dt();
                for _ in 0..steps {
                    sim.advance(h).expect("step");
                }
                black_box(sim.outputs().x[1])
            },
            BatchSize::LargeInput,
        )
    });
}

criterion_group!(wall_clock, wall);
criterion_group! {
    name = cpu_clock;
    config = Criterion::default().with_measurement(ThreadCpuTime);
    targets = cpu
}
criterion_main!(wall_clock, cpu_clock);
