//! One sample through every stage a user meets, each classified by [`super::outcome`]:
//!
//! 1. `modes`: the fin and its normal modes (what `aerofin modes` computes);
//! 2. `steady`: the static aeroelastic equilibrium through [`Simulation`] (`aerofin steady`),
//!    with the generalised forces there;
//! 3. `flutter`: the flutter search with the command line's (and the FMU's) default range,
//!    q from 0 to 500 kPa (capped at sea-level P∞ with the standard atmosphere), 26 points
//!    (`aerofin flutter`);
//! 4. `simulate`: 20 steps of the default Δt from the equilibrium with ẋ₁(0) = 0.01 1/s
//!    (`aerofin simulate --perturb-velocity 0.01`);
//! 5. `fmu`: through the C ABI of the built library (`tests/common`): instantiate, the fin,
//!    aerodynamic settings and flight condition as start values (angles in rad), initialise,
//!    10 steps of 0.1 ms, then fmi2GetReal of every output and calculated parameter. Its
//!    twin in the Rust API is the `steady` simulation advanced the same way and the
//!    `flutter` result: the FMU must fail exactly where the twin fails (then the stage
//!    takes the twin's class) and otherwise give the twin's numbers bitwise.
//!
//! Stages 3 and 4 take the lifting-surface correction that `steady` built (bitwise the one
//! they would build), so a sample builds it once in the API and once in the FMU.
//!
//! Every stage runs under `catch_unwind`; a panic is a defect.

use super::generator::Sample;
use super::outcome::{self, Class, Defect};
use crate::common::{self, Instance};
use aerofin::aerodynamics::gas::free_stream::{
    highest_dynamic_pressure, FlowCondition, FreeStream,
};
use aerofin::aerodynamics::strip::piston_theory::PistonDownwash;
use aerofin::aerodynamics::Aerodynamics;
use aerofin::coupling::loads::correction::ModalCorrection;
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::simulation::{
    Inputs, Outputs, Simulation, SimulationSettings, FLUTTER_Q_MAX,
};
use aerofin::coupling::stability::eigen::RESIDUAL_THRESHOLD;
use aerofin::coupling::stability::flutter::{FlutterAnalysis, FlutterParams, FlutterResult};
use aerofin::geometry::fin::MountKind;
use aerofin::geometry::Fin;
use aerofin::model::variables::vr;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

/// The stages, in the order of [`Report::classes`].
pub const STAGES: [&str; 5] = ["modes", "steady", "flutter", "simulate", "fmu"];

/// FMU communication step \[s\] and count.
const FMU_STEP: f64 = 1e-4;
const FMU_STEPS: usize = 10;
/// Internal steps and initial modal velocity [1/s] of the `simulate` stage.
const SIMULATE_STEPS: usize = 20;
const SIMULATE_VELOCITY: f64 = 0.01;

/// The outcome of one sample.
#[derive(Clone, Debug)]
pub struct Report {
    pub seed: u64,
    pub classes: [Class; 5],
    /// Why each defect is one (stage name and message).
    pub details: Vec<String>,
    pub seconds: f64,
}

impl Report {
    pub fn defects(&self) -> impl Iterator<Item = (usize, Class)> + '_ {
        self.classes
            .iter()
            .copied()
            .enumerate()
            .filter(|(_, c)| c.is_defect())
    }
}

/// A stage's class and the message of a failure.
type Staged<T> = (Class, Option<T>, String);

/// Runs `f` under `catch_unwind`: a panic is [`Defect::Panic`] with its message.
fn guarded<T>(f: impl FnOnce() -> Staged<T>) -> Staged<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            (Class::Defect(Defect::Panic), None, format!("panic: {msg}"))
        }
    }
}

fn inputs(s: &Sample) -> Inputs {
    Inputs {
        mach: s.flight.mach,
        q: s.flight.q,
        alpha: s.flight.alpha_deg.to_radians(),
        delta: s.flight.delta_deg.to_radians(),
    }
}

/// The settings of `aerofin steady` and of the FMU's default start values.
fn settings(s: &Sample) -> SimulationSettings {
    SimulationSettings {
        aero: s.aero,
        start_at_equilibrium: true,
        static_temperature: s.flight.static_temperature,
        ..SimulationSettings::default()
    }
}

/// The search range of `aerofin flutter` without range options (the FMU's).
pub fn flutter_params(s: &Sample) -> FlutterParams {
    FlutterParams {
        q_min: 0.0,
        q_max: if s.flight.static_temperature.is_some() {
            FLUTTER_Q_MAX
        } else {
            FLUTTER_Q_MAX.min(highest_dynamic_pressure(s.flight.mach))
        },
        steps: 26,
        static_temperature: s.flight.static_temperature,
        ..FlutterParams::default()
    }
}

fn modes_stage(s: &Sample) -> Staged<Arc<AeroelasticModel>> {
    let fin = match Fin::new(s.fin) {
        Ok(f) => f,
        Err(e) => return (outcome::fin(&e), None, e.to_string()),
    };
    match AeroelasticModel::new(&fin, s.aero) {
        Ok(m) => {
            let f = m.modes.frequencies_hz();
            let mass = m.structure.total_mass;
            if f.iter().all(|x| x.is_finite() && *x > 0.0) && mass.is_finite() && mass > 0.0 {
                (Class::Ok, Some(Arc::new(m)), String::new())
            } else {
                (
                    Class::Defect(Defect::NonFinite),
                    None,
                    format!("frequencies {f:?}, mass {mass}"),
                )
            }
        }
        Err(e) => (outcome::modes(&e), None, e.to_string()),
    }
}

fn steady_stage(s: &Sample, model: &Arc<AeroelasticModel>) -> Staged<Simulation> {
    let sim = match Simulation::with_model(model.clone(), settings(s), inputs(s)) {
        Ok(sim) => sim,
        Err(e) => return (outcome::simulation(&e), None, e.to_string()),
    };
    let o = sim.outputs();
    let fs = FreeStream::new(FlowCondition {
        mach: s.flight.mach,
        dynamic_pressure: s.flight.q,
        alpha: s.flight.alpha_deg.to_radians(),
        static_temperature: s.flight.static_temperature,
    });
    let mut ws = model.workspace::<f64>();
    let zero = vec![0.0; model.mode_count()];
    let gafs = fs
        .map_err(|e| e.to_string())
        .and_then(|fs| {
            model
                .modal_loads(&fs, &o.x, &zero, &mut ws)
                .map_err(|e| e.to_string())
        })
        .map(|_| ws.q.iter().all(|v| v.is_finite()));
    match gafs {
        Ok(true) if o.is_finite() => (Class::Ok, Some(sim), String::new()),
        Ok(_) => (
            Class::Defect(Defect::NonFinite),
            None,
            format!("outputs {o:?}, Q {:?}", ws.q),
        ),
        // The equilibrium's own loads were evaluated there: they cannot fail now.
        Err(e) => (Class::Defect(Defect::NonFinite), None, e),
    }
}

/// The flutter search with the correction at the sample's Mach number: the steady
/// simulation's (`steady`, bitwise the one `ModalCorrection::for_model` builds), or built
/// here when that simulation failed.
fn flutter_stage(
    s: &Sample,
    model: &AeroelasticModel,
    steady: Option<&Simulation>,
) -> Staged<FlutterResult> {
    let built = match steady {
        Some(sim) => Ok(sim.correction().cloned()),
        None => ModalCorrection::for_model(model, s.flight.mach, s.flight.static_temperature)
            .map(|c| c.map(Arc::new)),
    };
    let correction = match built {
        Ok(c) => c,
        Err(e) => return (outcome::correction(&e), None, e.to_string()),
    };
    let r = FlutterAnalysis::new(
        model,
        s.flight.mach,
        s.flight.alpha_deg.to_radians(),
        flutter_params(s),
    )
    .with_correction(correction.as_deref())
    .run();
    match r {
        Err(e) => (outcome::stability(&e), None, e.to_string()),
        Ok(r) => {
            let class = outcome::flutter_result(&r);
            // the bound of the largest state matrix solved: 2n, plus n per lag root
            let lags = correction.as_ref().map_or(0, |c| c.lag_count());
            let size = (2 + lags) * model.mode_count();
            let tolerance = RESIDUAL_THRESHOLD * size as f64 * f64::EPSILON;
            if r.sweep.iter().any(|p| p.q != 0.0 && p.q < r.q_lowest) {
                return (
                    Class::Defect(Defect::FlutterSearchRange),
                    None,
                    format!("a sweep point below q_lowest = {}", r.q_lowest),
                );
            }
            if r.max_eigen_residual.is_nan() || r.max_eigen_residual > tolerance {
                return (
                    Class::Defect(Defect::Eigenvalues),
                    None,
                    format!("eigen residual {:e}", r.max_eigen_residual),
                );
            }
            (class, Some(r), String::new())
        }
    }
}

/// `aerofin simulate` from the steady simulation's set-up (`Simulation::restart`: the
/// simulation `Simulation::with_model` starts, with the correction already built).
fn simulate_stage(s: &Sample, steady: &Simulation) -> Staged<()> {
    let settings = SimulationSettings {
        initial_modal_velocity: SIMULATE_VELOCITY,
        perturb_mode: 1,
        ..settings(s)
    };
    let mut sim = match steady.restart(settings, inputs(s)) {
        Ok(sim) => sim,
        Err(e) => return (outcome::simulation(&e), None, e.to_string()),
    };
    let dt = sim.dt();
    for _ in 0..SIMULATE_STEPS {
        if let Err(e) = sim.advance(dt) {
            return (outcome::simulation(&e), None, e.to_string());
        }
        let o = sim.outputs();
        if !o.is_finite() {
            return (Class::Defect(Defect::NonFinite), None, format!("{o:?}"));
        }
    }
    (Class::Ok, Some(()), String::new())
}

/// The outputs the FMU's table exposes for these outputs, in the order of [`fmu_outputs`].
fn api_outputs(o: &Outputs) -> Vec<f64> {
    let c = &o.coefficients;
    let mut v = vec![
        o.tip_deflection,
        o.tip_le_deflection,
        o.tip_te_deflection,
        o.tip_twist,
        o.hinge_moment,
        c.cn,
        c.ca,
        c.cm,
        c.cl,
        c.cd,
        c.ch,
    ];
    v.extend(&o.x);
    v
}

/// The value references of [`api_outputs`] for `n` modes.
fn fmu_outputs(n: usize) -> Vec<u32> {
    let mut v = vec![
        vr::TIP_DEFLECTION,
        vr::TIP_LE_DEFLECTION,
        vr::TIP_TE_DEFLECTION,
        vr::TIP_TWIST,
        vr::HINGE_MOMENT,
        vr::CN,
        vr::CA,
        vr::CM,
        vr::CL,
        vr::CD,
        vr::CH,
    ];
    v.extend((0..n as u32).map(|k| vr::X_FIRST + k));
    v
}

/// Sets the sample's fin, settings and flight condition as FMU start values.
fn set_start_values(inst: &Instance, s: &Sample) -> Result<(), String> {
    let f = &s.fin;
    let reals = [
        (vr::ROOT_CHORD, f.planform.root_chord),
        (vr::TIP_CHORD, f.planform.tip_chord),
        (vr::SPAN, f.planform.span),
        (vr::SWEEP_LE, f.planform.sweep_le.to_radians()),
        (vr::THICKNESS, f.section.thickness),
        (vr::LE_BEVEL, f.section.le_bevel),
        (vr::TE_BEVEL, f.section.te_bevel),
        (vr::YOUNGS_MODULUS, f.material.youngs_modulus),
        (vr::POISSON_RATIO, f.material.poisson_ratio),
        (vr::DENSITY, f.material.density),
        (vr::HINGE_X_ROOT, f.hinge.x_root),
        (
            vr::STATIC_TEMPERATURE,
            s.flight.static_temperature.unwrap_or(0.0),
        ),
        (vr::MACH, s.flight.mach),
        (vr::Q, s.flight.q),
        (vr::ALPHA, s.flight.alpha_deg.to_radians()),
        (vr::DELTA, s.flight.delta_deg.to_radians()),
    ];
    let spindle = f.mount.kind == MountKind::Spindle;
    let mount_reals = [
        (vr::HINGE_STIFFNESS, f.mount.hinge_stiffness),
        (vr::HINGE_DAMPING, f.mount.hinge_damping),
        (vr::FREEPLAY, f.mount.freeplay),
        (vr::SPINDLE_INERTIA, f.mount.spindle_inertia),
    ];
    let reals = reals
        .into_iter()
        .chain(mount_reals.into_iter().filter_map(|(r, v)| Some((r, v?))));
    use aerofin::aerodynamics::strip::piston_coefficients::CoefficientSet;
    let coefficients = match s.aero.coefficients {
        CoefficientSet::VanDyke => 1,
        CoefficientSet::Lighthill => 2,
        CoefficientSet::Nastran => 3,
        CoefficientSet::ShockCorrected => 4,
    };
    let (aerodynamics, boxes, lags) = match s.aero.aerodynamics {
        Aerodynamics::LiftingSurface { boxes, lags } => (1, boxes, lags),
        Aerodynamics::Strip => {
            let Aerodynamics::LiftingSurface { boxes, lags } = Aerodynamics::default() else {
                unreachable!("the default aerodynamics is the corrected one")
            };
            (2, boxes, lags)
        }
    };
    let integers = [
        (vr::MESH_CHORDWISE, f.mesh.chordwise as i32),
        (vr::MESH_SPANWISE, f.mesh.spanwise as i32),
        (vr::MODES, f.modes as i32),
        (vr::PISTON_ORDER, s.aero.piston_order.number() as i32),
        (vr::PISTON_COEFFICIENTS, coefficients),
        (vr::MOUNT_KIND, if spindle { 2 } else { 1 }),
        (
            vr::PISTON_DOWNWASH,
            match s.aero.piston_downwash {
                PistonDownwash::Motion => 1,
                PistonDownwash::SurfaceInclination => 2,
            },
        ),
        (vr::AERODYNAMICS, aerodynamics),
        (vr::LIFTING_SURFACE_BOXES, boxes as i32),
        (vr::LAG_TERMS, lags as i32),
    ];
    for (r, v) in reals {
        if inst.set_real(&[r], &[v]) != common::OK {
            return Err(format!("fmi2SetReal({r}, {v}): {:?}", inst.log.messages()));
        }
    }
    for (r, v) in integers {
        if inst.set_integer(&[r], &[v]) != common::OK {
            return Err(format!(
                "fmi2SetInteger({r}, {v}): {:?}",
                inst.log.messages()
            ));
        }
    }
    Ok(())
}

/// The `fmu` stage against its twins: `twin_init` the class of the API's initial state
/// (`modes`, then `steady`), `twin_sim` the steady simulation, `flutter` the flutter stage.
fn fmu_stage(
    s: &Sample,
    twin_init: Class,
    twin_sim: Option<Simulation>,
    flutter: &Staged<FlutterResult>,
) -> Staged<()> {
    let mismatch = |m: String| (Class::Defect(Defect::FmuMismatch), None, m);
    let inst = match common::try_instantiate("campaign", 1, Some(&common::guid()), None, false) {
        Ok(i) => i,
        Err(log) => return mismatch(format!("fmi2Instantiate: {:?}", log.messages())),
    };
    if let Err(e) = set_start_values(&inst, s) {
        return mismatch(e);
    }
    if inst.setup(0.0, None) != common::OK || inst.enter_init() != common::OK {
        return mismatch(format!("setup/enter: {:?}", inst.log.messages()));
    }
    let status = inst.exit_init();
    let Some(mut twin) = twin_sim else {
        // The API has no initial state: the FMU must not have one either.
        return if status == common::OK {
            mismatch(format!(
                "initialised although the API failed with {twin_init:?}"
            ))
        } else {
            (twin_init, None, String::new())
        };
    };
    if status != common::OK {
        return mismatch(format!(
            "fmi2ExitInitializationMode failed where the API succeeded: {:?}",
            inst.log.messages()
        ));
    }
    let n = s.fin.modes;
    let refs = fmu_outputs(n);
    let compare = |inst: &Instance, twin: &Simulation, when: &str| -> Result<(), String> {
        let (st, v) = inst.get_real(&refs);
        let want = api_outputs(&twin.outputs());
        if st != common::OK || common::bits(&v) != common::bits(&want) {
            return Err(format!("{when}: status {st}, FMU {v:?} vs API {want:?}"));
        }
        Ok(())
    };
    if let Err(e) = compare(&inst, &twin, "after initialisation") {
        return mismatch(e);
    }
    let mut t = 0.0;
    for k in 0..FMU_STEPS {
        let status = inst.do_step(t, FMU_STEP);
        match twin.advance(FMU_STEP) {
            Ok(()) if status == common::OK => {}
            Ok(()) => {
                return mismatch(format!(
                    "fmi2DoStep {k} failed where the API succeeded: {:?}",
                    inst.log.messages()
                ))
            }
            Err(e) if status == common::OK => {
                return mismatch(format!(
                    "fmi2DoStep {k} succeeded where the API failed: {e}"
                ))
            }
            Err(e) => return (outcome::simulation(&e), None, e.to_string()),
        }
        t += FMU_STEP;
        if let Err(e) = compare(&inst, &twin, &format!("after step {k}")) {
            return mismatch(e);
        }
    }
    let (status, values) = inst.get_real(&common::real_unknowns());
    match (status, flutter) {
        (common::OK, (_, Some(r), _)) => {
            if !values.iter().all(|v| v.is_finite()) {
                return (
                    Class::Defect(Defect::NonFinite),
                    None,
                    format!("{values:?}"),
                );
            }
            let (q, f) = (inst.real(vr::Q_FLUTTER), inst.real(vr::FLUTTER_FREQUENCY));
            let want = (r.q_flutter.unwrap_or(0.0), r.frequency_hz.unwrap_or(0.0));
            if (q.to_bits(), f.to_bits()) != (want.0.to_bits(), want.1.to_bits()) {
                return mismatch(format!("flutter outputs {q} Pa, {f} Hz vs API {want:?}"));
            }
            (Class::Ok, Some(()), String::new())
        }
        (common::OK, (class, None, m)) => mismatch(format!(
            "fmi2GetReal succeeded where the API's flutter search failed ({class:?}: {m})"
        )),
        (_, (_, Some(_), _)) => mismatch(format!(
            "fmi2GetReal failed where the API's flutter search succeeded: {:?}",
            inst.log.messages()
        )),
        (_, (class, None, _)) => (*class, None, String::new()),
    }
}

/// Runs `sample` through every stage.
pub fn run(sample: &Sample) -> Report {
    let started = std::time::Instant::now();
    let mut details = Vec::new();
    let mut note = |stage: &str, c: Class, m: &str| {
        if c.is_defect() {
            details.push(format!("{stage}: {} {m}", c.name()));
        }
    };
    let (c_modes, model, m) = guarded(|| modes_stage(sample));
    note("modes", c_modes, &m);
    fn skipped<T>() -> Staged<T> {
        (Class::Skipped, None, String::new())
    }
    let (c_steady, sim, m) = match &model {
        Some(model) => guarded(|| steady_stage(sample, model)),
        None => skipped(),
    };
    note("steady", c_steady, &m);
    let flutter = match &model {
        Some(model) => guarded(|| flutter_stage(sample, model, sim.as_ref())),
        None => skipped(),
    };
    note("flutter", flutter.0, &flutter.2);
    let (c_sim, _, m) = match (&model, &sim) {
        (Some(_), Some(steady)) => guarded(|| simulate_stage(sample, steady)),
        _ => skipped(),
    };
    note("simulate", c_sim, &m);
    let twin_init = if model.is_none() { c_modes } else { c_steady };
    let (c_fmu, _, m) = guarded(|| fmu_stage(sample, twin_init, sim, &flutter));
    note("fmu", c_fmu, &m);
    Report {
        seed: sample.seed,
        classes: [c_modes, c_steady, flutter.0, c_sim, c_fmu],
        details,
        seconds: started.elapsed().as_secs_f64(),
    }
}
