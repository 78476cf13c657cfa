//! Four fins in flight, through the FMI C ABI as a missile simulation drives them
//! (`cargo bench --bench flight`): every input of every fin moves at every 1 ms
//! communication step and `flutter_margin` is read after every step.
//!
//! The fin: the ATM planform with a 3 mm section on the spindle mount (or clamped). Fin k
//! of four (k = 0…3) sees, at time t \[s\],
//!
//! * α = 1° + 1° sin(2π·3 t + k), δ = 1° sin(2π·5 t + k/2) (the airframe and the autopilot);
//! * Mach 2.2 + 0.3 t and q = 50 kPa + 10 kPa/s · t (boost), or both held (`held`);
//!
//! at the default internal Δt, and once with `solver.dt` = 0.25 ms (4 sub-steps per step).
//!
//! The four instances run on two threads of two fins each (a missile's four fins on the
//! two cores of this machine); each timed iteration is 1 s of simulated time on all four
//! (wall time: ≤ 1 s is real time). Every iteration starts from the same FMU states
//! (fmi2SetFMUstate, not timed), so each one flies the same second; the lifting-surface
//! correction's Mach stations that second needs were then built by an earlier iteration
//! (they are a cache shared with the saved state: a repeated flight, a master's retry).
//! The `cold` case flies the second on four new instances each iteration (their set-up
//! not timed), so it also builds those stations, as the first flight through a Mach range
//! does. With
//! `AEROFIN_FLIGHT_SUMMARY=1` fin 0 first flies untimed seconds alone that print where its
//! second goes (fmi2SetReal, fmi2DoStep, fmi2GetReal), the outputs' spread and the
//! step-to-step change of C_N.

use aerofin::fmi::exports::{
    fmi2DoStep, fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2FreeInstance,
    fmi2GetFMUstate, fmi2GetReal, fmi2Instantiate, fmi2SetFMUstate, fmi2SetInteger, fmi2SetReal,
    fmi2SetupExperiment,
};
use aerofin::fmi::model_description::guid;
use aerofin::fmi::types::{fmi2CallbackFunctions, fmi2Component, fmi2FMUstate};
use aerofin::model::variables::vr;
use criterion::{criterion_group, criterion_main, Criterion};
use std::f64::consts::PI;
use std::ffi::CString;
use std::time::{Duration, Instant};

const H: f64 = 1e-3;
const STEPS: usize = 1000;

/// How the flight condition moves.
#[derive(Clone, Copy)]
enum Trajectory {
    /// Mach and q ramp (boost), α and δ oscillate.
    Boost,
    /// Mach 2.2 and q 50 kPa held, α and δ oscillate.
    Held,
}

/// The inputs (Mach, q, α, δ) of fin `k` at time `t`.
fn inputs(trajectory: Trajectory, k: usize, t: f64) -> [f64; 4] {
    let k = k as f64;
    let alpha = (1.0 + (2.0 * PI * 3.0 * t + k).sin()).to_radians();
    let delta = (2.0 * PI * 5.0 * t + 0.5 * k).sin().to_radians();
    match trajectory {
        Trajectory::Boost => [2.2 + 0.3 * t, 50e3 + 10e3 * t, alpha, delta],
        Trajectory::Held => [2.2, 50e3, alpha, delta],
    }
}

/// One fin's FMU instance and its start state.
struct Fin {
    comp: fmi2Component,
    start: fmi2FMUstate,
    k: usize,
}

// SAFETY: an instance is used by one thread at a time (the FMI rule for one instance; the
// library keeps no global state).
unsafe impl Send for Fin {}

impl Fin {
    fn new(k: usize, spindle: bool, trajectory: Trajectory, dt: f64) -> Self {
        let name = CString::new(format!("fin{k}")).unwrap();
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
        let mut start: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `comp` is a live instance; the pointers outlive each call.
        unsafe {
            assert_eq!(fmi2SetReal(comp, &vr::THICKNESS, 1, &0.003) as i32, 0);
            assert_eq!(fmi2SetReal(comp, &vr::DT, 1, &dt) as i32, 0);
            if spindle {
                assert_eq!(fmi2SetInteger(comp, &vr::MOUNT_KIND, 1, &2) as i32, 0);
            }
            let vrs = [vr::MACH, vr::Q, vr::ALPHA, vr::DELTA];
            let u = inputs(trajectory, k, 0.0);
            assert_eq!(fmi2SetReal(comp, vrs.as_ptr(), 4, u.as_ptr()) as i32, 0);
            assert_eq!(fmi2SetupExperiment(comp, 0, 0.0, 0.0, 0, 0.0) as i32, 0);
            assert_eq!(fmi2EnterInitializationMode(comp) as i32, 0);
            assert_eq!(fmi2ExitInitializationMode(comp) as i32, 0);
            let mut margin = 0.0;
            assert_eq!(
                fmi2GetReal(comp, &vr::FLUTTER_MARGIN, 1, &mut margin) as i32,
                0
            );
            assert_eq!(fmi2GetFMUstate(comp, &mut start) as i32, 0);
        }
        Self { comp, start, k }
    }

    /// 1 s of flight from the start state; `record` receives (C_N, flutter margin) after
    /// every step. With `calls`, the time spent in fmi2SetReal, fmi2DoStep and fmi2GetReal
    /// is added to it.
    fn fly(
        &mut self,
        trajectory: Trajectory,
        mut calls: Option<&mut [Duration; 3]>,
        mut record: impl FnMut(f64, f64),
    ) {
        let vrs = [vr::MACH, vr::Q, vr::ALPHA, vr::DELTA];
        let outs = [vr::CN, vr::FLUTTER_MARGIN];
        let mut y = [0.0; 2];
        // SAFETY: a live instance and its own state; the pointers outlive each call.
        unsafe {
            assert_eq!(fmi2SetFMUstate(self.comp, self.start) as i32, 0);
            for s in 0..STEPS {
                let t = s as f64 * H;
                let u = inputs(trajectory, self.k, t);
                let t0 = calls.is_some().then(Instant::now);
                assert_eq!(
                    fmi2SetReal(self.comp, vrs.as_ptr(), 4, u.as_ptr()) as i32,
                    0
                );
                let t1 = calls.is_some().then(Instant::now);
                assert_eq!(
                    fmi2DoStep(self.comp, t, H, 1) as i32,
                    0,
                    "fin {} at {t}",
                    self.k
                );
                let t2 = calls.is_some().then(Instant::now);
                assert_eq!(
                    fmi2GetReal(self.comp, outs.as_ptr(), 2, y.as_mut_ptr()) as i32,
                    0
                );
                if let (Some(c), Some(t0), Some(t1), Some(t2)) = (calls.as_deref_mut(), t0, t1, t2)
                {
                    let t3 = Instant::now();
                    c[0] += t1 - t0;
                    c[1] += t2 - t1;
                    c[2] += t3 - t2;
                }
                record(y[0], y[1]);
            }
        }
    }
}

impl Drop for Fin {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once (with its state).
        unsafe {
            aerofin::fmi::exports::fmi2FreeFMUstate(self.comp, &mut self.start);
            fmi2FreeInstance(self.comp);
        }
    }
}

/// Prints the spread of the margin and the largest step-to-step change of C_N against its
/// median over one second of fin 0, and where that fin's second went: the time in
/// fmi2SetReal (a new flight condition: the loads re-evaluated, the correction interpolated,
/// a new Mach station built), fmi2DoStep and fmi2GetReal (the flutter outputs). The second
/// is flown twice: the first time it also builds the Mach stations the second finds built.
fn summary(label: &str, fin: &mut Fin, trajectory: Trajectory) {
    let mut cn = Vec::with_capacity(STEPS);
    let mut margin = Vec::with_capacity(STEPS);
    for pass in ["first", "again"] {
        let mut calls = [Duration::ZERO; 3];
        fin.fly(trajectory, Some(&mut calls), |_, _| {});
        let [set, step, get] = calls.map(|d| d.as_secs_f64());
        println!(
            "{label}, fin 0 alone, {pass}: fmi2SetReal {set:.3} s, fmi2DoStep {step:.3} s, \
             fmi2GetReal {get:.3} s per simulated second"
        );
    }
    fin.fly(trajectory, None, |c, m| {
        cn.push(c);
        margin.push(m);
    });
    let mut jumps: Vec<f64> = cn.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    jumps.sort_by(f64::total_cmp);
    let median = jumps[jumps.len() / 2];
    let largest = jumps[jumps.len() - 1];
    let (lo, hi) = margin
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &m| {
            (a.min(m), b.max(m))
        });
    println!(
        "{label}: C_N {:.5e} .. {:.5e}, largest/median step change {:.2}; margin {lo:.5} .. {hi:.5}",
        cn[0],
        cn[STEPS - 1],
        largest / median
    );
}

fn flight(c: &mut Criterion) {
    let mut group = c.benchmark_group("flight");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(30));
    for (label, spindle, trajectory, dt, cold) in [
        ("spindle, boost", true, Trajectory::Boost, 0.0, false),
        ("spindle, boost, cold", true, Trajectory::Boost, 0.0, true),
        (
            "spindle, held Mach and q",
            true,
            Trajectory::Held,
            0.0,
            false,
        ),
        ("clamped, boost", false, Trajectory::Boost, 0.0, false),
        (
            "spindle, boost, solver.dt 0.25 ms",
            true,
            Trajectory::Boost,
            2.5e-4,
            false,
        ),
    ] {
        let mut fins: Option<Vec<Fin>> = None;
        group.bench_function(
            format!(
                "four fins ({label}), 1 s simulated on 2 threads, margin read every step, wall"
            ),
            |b| {
                // (built at the first call, so that only the cases a filter selects are set up)
                let fins = fins.get_or_insert_with(|| {
                    let mut fins: Vec<Fin> = (0..4)
                        .map(|k| Fin::new(k, spindle, trajectory, dt))
                        .collect();
                    if std::env::var_os("AEROFIN_FLIGHT_SUMMARY").is_some() {
                        summary(label, &mut fins[0], trajectory);
                    }
                    fins
                });
                b.iter_custom(|iterations| {
                    let mut elapsed = Duration::ZERO;
                    for _ in 0..iterations {
                        if cold {
                            *fins = (0..4)
                                .map(|k| Fin::new(k, spindle, trajectory, dt))
                                .collect();
                        }
                        let start = Instant::now();
                        std::thread::scope(|scope| {
                            for pair in fins.chunks_mut(2) {
                                scope.spawn(move || {
                                    for fin in pair {
                                        fin.fly(trajectory, None, |_, _| {});
                                    }
                                });
                            }
                        });
                        elapsed += start.elapsed();
                    }
                    elapsed
                })
            },
        );
    }
    group.finish();
}

criterion_group!(benches, flight);
criterion_main!(benches);
