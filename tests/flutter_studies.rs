//! Flutter studies on the ATM wing (issue 4, "Must show"; physics.md §5–§8).
//!
//! Run with the tables printed:
//!
//! ```text
//! cargo test --release --test flutter_studies -- --nocapture
//! ```
//!
//! The expensive studies are `#[ignore]`d; each names its command. Every test prints its
//! table with `eprintln!` and asserts what the table must show.
//!
//! Flight condition throughout: M = 2.51, standard atmosphere at each P∞ (physics.md §4.1),
//! no structural damping, third-order LPT with the Donovan / Van Dyke coefficients about
//! w0 = 0, strip aerodynamics (SE/LPT alone: the method the dissertation's numbers belong
//! to). The same studies with the lifting-surface correction are in
//! `tests/lifting_surface_studies.rs`.

use aerofin::aerodynamics::gas::free_stream::{FlowCondition, FreeStream};
use aerofin::aerodynamics::loads::AeroSettings;
use aerofin::aerodynamics::strip::piston_theory::PistonDownwash;
use aerofin::aerodynamics::Aerodynamics;
use aerofin::coupling::equilibrium::{modal_equilibrium, EquilibriumParams};
use aerofin::coupling::model::aeroelastic::{AeroelasticModel, D8};
use aerofin::coupling::model::modal_terms::ModalTerms;
use aerofin::coupling::simulation::{
    Inputs, LoadModel, Simulation, SimulationError, SimulationSettings,
};
use aerofin::coupling::stability::flutter::{track, FlutterAnalysis, FlutterParams, FlutterResult};
use aerofin::coupling::stability::time_history::{
    fmds, growth_rate, shape_parameter, EnvelopeMethod, GrowthRate,
};
use aerofin::coupling::stability::zimmerman_weissenburger::zimmerman_weissenburger;
use aerofin::geometry::Fin;
use std::sync::Arc;
use std::time::Instant;

const MACH: f64 = 2.51;
/// The issue's incidence [deg].
const ALPHA_DEG: f64 = 0.5;

fn fin(chordwise: usize, spanwise: usize, modes: usize) -> Fin {
    let mut def = *Fin::default().definition();
    def.mesh.chordwise = chordwise;
    def.mesh.spanwise = spanwise;
    def.modes = modes;
    Fin::new(def).expect("valid fin")
}

fn model(chordwise: usize, spanwise: usize, modes: usize) -> AeroelasticModel {
    let strip = AeroSettings {
        aerodynamics: Aerodynamics::Strip,
        ..AeroSettings::default()
    };
    AeroelasticModel::new(&fin(chordwise, spanwise, modes), strip).expect("modes")
}

/// The default ATM model: 20 × 44, 6 modes.
fn atm() -> AeroelasticModel {
    model(20, 44, 6)
}

fn flutter(model: &AeroelasticModel, alpha_deg: f64, params: FlutterParams) -> FlutterResult {
    FlutterAnalysis::new(model, MACH, alpha_deg.to_radians(), params)
        .run()
        .expect("flutter analysis")
}

fn free_stream(q: f64, alpha_deg: f64) -> FreeStream {
    FreeStream::new(FlowCondition {
        mach: MACH,
        dynamic_pressure: q,
        alpha: alpha_deg.to_radians(),
        static_temperature: None,
    })
    .expect("free stream")
}

// ---------------------------------------------------------------------------------------
// Modal parameters against q
// ---------------------------------------------------------------------------------------

/// Frequency and damping ratio of the first four aeroelastic modes (tracked from the
/// structural modes at q = 0) from 60 to 130 kPa in steps of 10 kPa, M 2.51, α 0.5°.
#[test]
fn aeroelastic_modes_60_to_130_kpa() {
    let model = atm();
    let params = FlutterParams {
        q_min: 0.0,
        q_max: 130e3,
        steps: 14,
        ..FlutterParams::default()
    };
    let r = flutter(&model, ALPHA_DEG, params);
    let q_f = r.q_flutter.expect("flutter below 130 kPa");
    eprintln!("\nAeroelastic modes, M {MACH}, α {ALPHA_DEG}° (tracked from the structural modes at q = 0)");
    eprintln!(
        "{:>7} | {:>18} | {:>18} | {:>18} | {:>18} | {:>8}",
        "q [kPa]",
        "mode 1 f [Hz] ζ",
        "mode 2 f [Hz] ζ",
        "mode 3 f [Hz] ζ",
        "mode 4 f [Hz] ζ",
        "ZW(1,2)"
    );
    for p in r.sweep.iter().filter(|p| p.q >= 60e3 - 1.0) {
        eprintln!(
            "{:7.1} | {} | {:+8.4}",
            p.q / 1e3,
            p.modes
                .iter()
                .take(4)
                .map(|m| format!("{:8.2} {:+9.5}", m.frequency_hz, m.damping_ratio))
                .collect::<Vec<_>>()
                .join(" | "),
            p.zw_margin
        );
    }
    eprintln!(
        "q_F = {:.2} kPa, f_F = {:.2} Hz, unstable mode {} coalescing with mode {}; largest residual of every eigenpair of the search ({} sweep points and the refinement) {:.2e} (each <= 30 n eps = {:.2e})",
        q_f / 1e3,
        r.frequency_hz.unwrap(),
        r.coupling_modes.unwrap().0 + 1,
        r.coupling_modes.unwrap().1 + 1,
        r.sweep.len(),
        r.max_eigen_residual,
        30.0 * 12.0 * f64::EPSILON
    );
    // In still air the tracked modes are the structural ones, undamped.
    let w = model.omega();
    for (k, m) in r.sweep[0].modes.iter().enumerate() {
        assert!((m.frequency_hz - w[k] / (2.0 * std::f64::consts::PI)).abs() < 1e-6 * w[k]);
        assert!(m.damping_ratio.abs() < 1e-9);
    }
    // Mode 2 is damped up to 120 kPa and unstable at 130 kPa; modes 1, 3, 4 stay damped;
    // modes 1 and 2 approach each other monotonically.
    let rows: Vec<_> = r.sweep.iter().filter(|p| p.q >= 60e3 - 1.0).collect();
    assert_eq!(rows.len(), 8);
    let mut gap = f64::INFINITY;
    for p in &rows {
        let m = &p.modes;
        assert_eq!(m[1].damping_ratio < 0.0, p.q > 125e3, "q {}", p.q);
        for k in [0, 2, 3] {
            assert!(m[k].damping_ratio > 0.0, "mode {} at {}", k + 1, p.q);
        }
        let g = m[1].frequency_hz - m[0].frequency_hz;
        assert!(g < gap, "q {}: gap {g} after {gap}", p.q);
        gap = g;
    }
    assert_eq!(r.coupling_modes, Some((1, 0)));
}

// ---------------------------------------------------------------------------------------
// Nonlinear time marching
// ---------------------------------------------------------------------------------------

/// Initial modal velocity of mode 2 [1/s] (the issue's disturbance).
const DISTURBANCE: f64 = 1e-2;
/// Growth-rate window [s] of x₂ − x₂,eq. It starts after the partner of the coupling pair
/// (mode 1, σ ≈ −60 1/s near q_F in the linearised analysis) has decayed by e⁻³ and ends
/// before a growing response a few kPa above q_F saturates into its limit cycle.
const WINDOW: (f64, f64) = (0.05, 0.3);

/// A response history about the static equilibrium, sampled at every step Δt [s].
struct Response {
    /// x₂(t) − x₂(0) (modal coordinate of mode 2).
    x2: Vec<f64>,
    /// Tip mid-chord deflection minus its equilibrium value [m].
    tip: Vec<f64>,
    dt: f64,
    /// The time [s] at which the response left the shock-expansion envelope (a growing
    /// oscillation whose leading-edge turn detaches the shock), if it did.
    left_envelope: Option<f64>,
}

/// A nonlinear modal simulation from the static equilibrium with ẋ₂(0) = `v0` [1/s] over
/// `duration` [s] at the default Δt.
fn march(
    model: &Arc<AeroelasticModel>,
    q: f64,
    v0: f64,
    duration: f64,
) -> Result<Response, SimulationError> {
    march_with(model, q, v0, duration, LoadModel::Exact)
}

/// [`march`] with the loads of `load_model`.
fn march_with(
    model: &Arc<AeroelasticModel>,
    q: f64,
    v0: f64,
    duration: f64,
    load_model: LoadModel,
) -> Result<Response, SimulationError> {
    let settings = SimulationSettings {
        initial_modal_velocity: v0,
        perturb_mode: 2,
        load_model,
        ..Default::default()
    };
    let inputs = Inputs {
        mach: MACH,
        q,
        alpha: ALPHA_DEG.to_radians(),
        delta: 0.0,
    };
    let mut sim = Simulation::with_model(model.clone(), settings, inputs)?;
    let dt = sim.dt();
    let start = sim.outputs();
    let (x0, tip0) = (start.x[1], start.tip_deflection);
    let steps = (duration / dt).ceil() as usize;
    let mut r = Response {
        x2: Vec::with_capacity(steps + 1),
        tip: Vec::with_capacity(steps + 1),
        dt,
        left_envelope: None,
    };
    r.x2.push(0.0);
    r.tip.push(0.0);
    for _ in 0..steps {
        match sim.advance(dt) {
            Err(SimulationError::Step {
                time,
                error: aerofin::coupling::marching::newmark::StepError::Aerodynamics(_),
            }) => {
                r.left_envelope = Some(time);
                break;
            }
            other => other?,
        }
        let o = sim.outputs();
        r.x2.push(o.x[1] - x0);
        r.tip.push(o.tip_deflection - tip0);
    }
    Ok(r)
}

/// Growth (true) or decay of the response at q from the envelope fit over [`WINDOW`];
/// the fit must be decisive (|σ| above three standard errors).
///
/// A response that leaves the shock-expansion envelope inside the window (its leading-edge
/// turn detaching the shock) has grown: the fit is then over the window up to that time.
fn grows(model: &Arc<AeroelasticModel>, q: f64) -> (bool, GrowthRate) {
    grows_with(model, q, LoadModel::Exact)
}

/// [`grows`] with the loads of `load_model`.
fn grows_with(model: &Arc<AeroelasticModel>, q: f64, load_model: LoadModel) -> (bool, GrowthRate) {
    let r = march_with(model, q, DISTURBANCE, WINDOW.1 + 0.01, load_model).expect("simulation");
    let window = match r.left_envelope {
        Some(t) => {
            assert!(
                t > WINDOW.0,
                "left the envelope at t = {t} s, before the window"
            );
            (WINDOW.0, t - 2.0 * r.dt)
        }
        None => WINDOW,
    };
    let g = growth_rate(&r.x2, r.dt, window).expect("growth fit");
    if r.left_envelope.is_some() {
        assert!(g.sigma > 0.0, "left the envelope while decaying at q = {q}");
    }
    assert!(
        g.sigma.abs() > 3.0 * g.sigma_std_error,
        "indecisive growth fit at q = {q}: σ = {} ± {}",
        g.sigma,
        g.sigma_std_error
    );
    (g.sigma > 0.0, g)
}

/// Nonlinear modal time marching from the static equilibrium with ẋ₂(0) = 1e−2 1/s: the
/// flutter q bracketed to ±0.5 kPa by growth vs decay of x₂ − x₂,eq (sign of the envelope
/// growth rate over 0.05–0.3 s), by bisection from the round bracket 115–125 kPa (chosen
/// independently of the linearised result, and so that no bisection point falls on it);
/// within 5 % of the linearised q_F.
#[test]
fn nonlinear_time_marching_brackets_the_flutter_point() {
    let model = Arc::new(atm());
    let lin = flutter(&model, ALPHA_DEG, FlutterParams::default());
    let q_lin = lin.q_flutter.unwrap();
    let t = Instant::now();
    eprintln!("\nNonlinear modal time marching, ẋ₂(0) = {DISTURBANCE} 1/s, growth of x₂ − x₂,eq over {WINDOW:?} s");
    eprintln!(
        "{:>10} | {:>9} {:>8} {:>8} {:>6} | {:>6}",
        "q [kPa]", "σ [1/s]", "± [1/s]", "f [Hz]", "peaks", "grows"
    );
    let show = |q: f64, g: &GrowthRate, up: bool| {
        eprintln!(
            "{:10.3} | {:+9.4} {:8.4} {:8.2} {:6} | {:>6}",
            q / 1e3,
            g.sigma,
            g.sigma_std_error,
            g.frequency_hz,
            g.peaks,
            up
        );
    };
    let (mut lo, mut hi) = (115e3, 125e3);
    let (up_lo, g) = grows(&model, lo);
    show(lo, &g, up_lo);
    let (up_hi, g) = grows(&model, hi);
    show(hi, &g, up_hi);
    assert!(!up_lo && up_hi, "no growth/decay bracket at 115–125 kPa");
    while hi - lo > 1e3 {
        let mid = 0.5 * (lo + hi);
        let (up, g) = grows(&model, mid);
        show(mid, &g, up);
        if up {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let q_nl = 0.5 * (lo + hi);
    eprintln!(
        "nonlinear q_F = {:.2} ± {:.2} kPa (bracket {:.2}–{:.2}); linearised {:.3} kPa; difference {:+.2} %; {:?}",
        q_nl / 1e3,
        (hi - lo) / 2e3,
        lo / 1e3,
        hi / 1e3,
        q_lin / 1e3,
        100.0 * (q_nl - q_lin) / q_lin,
        t.elapsed()
    );
    assert!(hi - lo <= 1e3);
    assert!((q_nl - q_lin).abs() <= 0.05 * q_lin);
}

/// The bracket of [`nonlinear_time_marching_brackets_the_flutter_point`] with the
/// reduced-order loads (`LoadModel::Cubic`, tolerance 1e−8) and with the exact loads at
/// every point of the bisection: the same verdicts, the same bracket, the growth rates equal
/// to 1e−6 of the largest.
#[test]
fn reduced_loads_give_the_same_nonlinear_flutter_bracket() {
    let model = Arc::new(atm());
    let cubic = LoadModel::Cubic { tolerance: 1e-8 };
    let (mut lo, mut hi) = (115e3, 125e3);
    let mut worst = 0.0f64;
    let mut largest = 0.0f64;
    let mut compare = |q: f64| {
        let (up, g) = grows(&model, q);
        let (up_r, g_r) = grows_with(&model, q, cubic);
        eprintln!(
            "q {:.3} kPa: sigma exact {:+.9} 1/s, reduced {:+.9} 1/s",
            q / 1e3,
            g.sigma,
            g_r.sigma
        );
        assert_eq!(up, up_r, "q = {q}");
        worst = worst.max((g.sigma - g_r.sigma).abs());
        largest = largest.max(g.sigma.abs());
        up
    };
    assert!(!compare(lo) && compare(hi));
    while hi - lo > 1e3 {
        let mid = 0.5 * (lo + hi);
        if compare(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    eprintln!(
        "bracket {:.2}-{:.2} kPa; largest |sigma difference| {worst:.3e} of {largest:.3e} 1/s",
        lo / 1e3,
        hi / 1e3
    );
    assert!(worst <= 1e-6 * largest, "{worst} of {largest}");
}

// ---------------------------------------------------------------------------------------
// Flutter boundary against incidence, retained modes and mesh
// ---------------------------------------------------------------------------------------

/// q_F [Pa] of [`flutter_boundary_against_incidence`] with the MITC4 plate element (the
/// regression reference). At commit 59fda14 these searches matched the solver before
/// issue 11 (nalgebra's real Schur form without balancing, exceptional shifts or residual
/// check) to 1e−9, so the root tracking does not depend on the eigen-solver; the MITC4
/// transverse shear, which replaced one-point shear integration, moved every value by
/// +2.5e−4 (121 423.997 → 121 454.383 Pa at α 0.01°).
const Q_F_REFERENCE: [f64; 6] = [
    121_454.383_058_051_11,
    121_461.190_900_754_43,
    121_481.627_445_209_45,
    121_563.446_331_900_06,
    121_700.069_992_055_65,
    122_139.449_666_184_75,
];

/// Flutter boundary at M 2.51 for α = 0.01°, 0.5°, 1°, 2°, 3°, 5° (20 × 44, 6 modes), with
/// the largest residual of every eigenpair each search computed (balanced, relative; each
/// passed 30 n ε = 8.0e−14) and q_F against [`Q_F_REFERENCE`] (to 1e−9 relative).
#[test]
fn flutter_boundary_against_incidence() {
    // The loads the reference values were computed with: strips, and the steady downwash
    // of the surface inclination in the piston increment (the default then).
    let model = AeroelasticModel::new(
        &fin(20, 44, 6),
        AeroSettings {
            aerodynamics: Aerodynamics::Strip,
            piston_downwash: PistonDownwash::SurfaceInclination,
            ..AeroSettings::default()
        },
    )
    .expect("modes");
    eprintln!("\nFlutter boundary, M {MACH}, 20 × 44, 6 modes");
    eprintln!(
        "{:>7} | {:>9} {:>8} {:>8} {:>9} {:>9} | {:>10} {:>10}",
        "α [°]", "q_F [kPa]", "f [Hz]", "modes", "ZW [kPa]", "P∞ [Pa]", "max resid", "vs ref"
    );
    let mut results = Vec::new();
    for (i, alpha) in [0.01, 0.5, 1.0, 2.0, 3.0, 5.0].into_iter().enumerate() {
        let r = flutter(&model, alpha, FlutterParams::default());
        let q = r.q_flutter.expect("flutter below 200 kPa");
        let (k, j) = r.coupling_modes.unwrap();
        let change = (q - Q_F_REFERENCE[i]) / Q_F_REFERENCE[i];
        eprintln!(
            "{alpha:7.2} | {:9.3} {:8.2} {:>8} {:9.3} {:9.1} | {:10.2e} {:+10.1e}",
            q / 1e3,
            r.frequency_hz.unwrap(),
            format!("{}+{}", k + 1, j + 1),
            r.q_zw_zero.map_or(f64::NAN, |q| q / 1e3),
            2.0 * q / (1.4 * MACH * MACH),
            r.max_eigen_residual,
            change
        );
        assert!(change.abs() <= 1e-9, "α {alpha}: q_F moved by {change:e}");
        assert!(r.max_eigen_residual <= 30.0 * 12.0 * f64::EPSILON);
        assert_eq!(
            r.location,
            Some(aerofin::coupling::stability::flutter::FlutterLocation::Crossing)
        );
        // The mechanism is the same at every incidence: mode 2 goes unstable with mode 1,
        // and the ZW margin of that pair vanishes there (within 0.5 %, the issue's test).
        assert_eq!(r.coupling_modes, Some((1, 0)), "α {alpha}");
        let zw = r.q_zw_zero.expect("ZW zero");
        assert!((zw - q).abs() <= 0.005 * q, "α {alpha}: ZW {zw} vs {q}");
        results.push(q);
    }
    assert_eq!(results.len(), 6);
}

/// Flutter q against the number of retained modes (2 to 16, 20 × 44) and the mesh
/// (10 × 22, 20 × 44, 40 × 88, 6 modes), M 2.51, α 0.5°.
///
/// The modes above the flutter frequency respond quasi-statically to the aerodynamic
/// loads of the coupling modes; leaving them out stiffens the fin aerodynamically, so q_F
/// falls as modes are added until the quasi-static response is represented (12 modes on
/// this fin, 2.0–2.1 kHz). The 6-mode default is reported against the 16-mode value.
#[test]
fn flutter_against_modes_and_mesh() {
    eprintln!("\nFlutter q against retained modes, 20 × 44, M {MACH}, α {ALPHA_DEG}°");
    eprintln!(
        "{:>6} | {:>9} {:>8} {:>6} | {:>8}",
        "modes", "q_F [kPa]", "f [Hz]", "pair", "time"
    );
    let mut by_modes = Vec::new();
    for n in 2..=16 {
        let m = model(20, 44, n);
        let t = Instant::now();
        let r = flutter(&m, ALPHA_DEG, FlutterParams::default());
        let q = r.q_flutter.expect("flutter");
        let (k, j) = r.coupling_modes.unwrap();
        eprintln!(
            "{n:6} | {:9.3} {:8.2} {:>6} | {:8.0?}",
            q / 1e3,
            r.frequency_hz.unwrap(),
            format!("{}+{}", k + 1, j + 1),
            t.elapsed()
        );
        assert_eq!(r.coupling_modes, Some((1, 0)), "{n} modes");
        by_modes.push(q);
    }
    eprintln!("\nFlutter q against the mesh, 6 modes");
    eprintln!(
        "{:>8} | {:>9} {:>8} | {:>28} | {:>8}",
        "mesh", "q_F [kPa]", "f [Hz]", "f1, f2, f3 structural [Hz]", "time"
    );
    let mut by_mesh = Vec::new();
    for (nc, ns) in [(10, 22), (20, 44), (40, 88)] {
        let t = Instant::now();
        let m = model(nc, ns, 6);
        let r = flutter(&m, ALPHA_DEG, FlutterParams::default());
        let q = r.q_flutter.expect("flutter");
        let w = m.omega();
        let hz = |k: usize| w[k] / (2.0 * std::f64::consts::PI);
        eprintln!(
            "{:>8} | {:9.3} {:8.2} | {:8.2} {:8.2} {:8.2}   | {:8.0?}",
            format!("{nc}x{ns}"),
            q / 1e3,
            r.frequency_hz.unwrap(),
            hz(0),
            hz(1),
            hz(2),
            t.elapsed()
        );
        assert_eq!(r.coupling_modes, Some((1, 0)), "{nc}x{ns}");
        by_mesh.push(q);
    }
    // Modal convergence: from 12 modes on, one more mode moves q_F by less than 0.1 %;
    // the 6-mode default's truncation error against 16 modes is printed (docs/validation.md).
    for w in by_modes[10..].windows(2) {
        assert!((w[1] - w[0]).abs() < 1e-3 * w[0], "{by_modes:?}");
    }
    let truncation = by_modes[4] / by_modes[14] - 1.0;
    eprintln!("6 modes against 16: {:+.2} %", 100.0 * truncation);
    assert!(truncation > 0.0, "{by_modes:?}");
    // The aerodynamic static-correction vectors (fin key `aero_vectors`) carry what the
    // modes above the sixth add: 6 modes + 1 vector come within 0.5 % of 16 modes, and more
    // vectors move q_F by less than 0.05 %.
    eprintln!("\n6 modes + aerodynamic static-correction vectors");
    let mut with_vectors = Vec::new();
    for k in 1..=4 {
        let mut def = *fin(20, 44, 6).definition();
        def.aero_vectors = k;
        let strip = AeroSettings {
            aerodynamics: Aerodynamics::Strip,
            ..AeroSettings::default()
        };
        let m = AeroelasticModel::new(&Fin::new(def).unwrap(), strip).expect("basis");
        assert_eq!(m.mode_count(), 6 + k);
        let r = flutter(&m, ALPHA_DEG, FlutterParams::default());
        let q = r.q_flutter.expect("flutter");
        let f = m.omega()[6 + k - 1] / (2.0 * std::f64::consts::PI);
        eprintln!(
            "6 + {k} | {:9.3} kPa {:8.2} Hz | against 16 modes {:+.2} % | highest vector {f:.0} Hz",
            q / 1e3,
            r.frequency_hz.unwrap(),
            100.0 * (q / by_modes[14] - 1.0)
        );
        assert_eq!(r.coupling_modes, Some((1, 0)), "6 + {k}");
        with_vectors.push(q);
    }
    assert!(
        (with_vectors[0] / by_modes[14] - 1.0).abs() < 5e-3,
        "{with_vectors:?}"
    );
    for q in &with_vectors[1..] {
        assert!((q / with_vectors[0] - 1.0).abs() < 5e-4, "{with_vectors:?}");
    }
    // Mesh convergence: the change halves or better under refinement.
    let d1 = (by_mesh[1] - by_mesh[0]).abs();
    let d2 = (by_mesh[2] - by_mesh[1]).abs();
    assert!(d2 < 0.5 * d1, "{by_mesh:?}");
}

// ---------------------------------------------------------------------------------------
// Exact Jacobians, step-free flutter point
// ---------------------------------------------------------------------------------------

/// The exact Jacobians K_aero = ∂Q/∂x and C_aero = ∂Q/∂ẋ (dual numbers) against central
/// differences of `modal_loads` at the static equilibrium at 108 kPa, α = 0.01°, 0.5°, 5°.
///
/// Steps h·x_ref, x_ref = 1 mm of tip deflection per mode (1e−3 m / max |φ_w,k|), and
/// h·ω_k x_ref for ẋ_k, h = 10⁻¹ … 10⁻⁸. The error ‖J_cd − J‖_max / ‖J‖_max falls as h²
/// (truncation) until round-off (∝ ε/h) takes over; at the converged steps it must be
/// ≤ 1e−6.
#[test]
fn exact_jacobians_equal_converged_central_differences() {
    let model = atm();
    let n = model.mode_count();
    let nodes = model.structure.mesh.node_count();
    let x_ref: Vec<f64> = (0..n)
        .map(|k| {
            let m = (0..nodes)
                .map(|i| model.mode_w(i, k).abs())
                .fold(0.0, f64::max);
            1e-3 / m
        })
        .collect();
    let w = model.omega().to_vec();
    let steps: Vec<f64> = (1..=8).map(|e| 10f64.powi(-e)).collect();
    eprintln!("\nExact vs central-difference Jacobians at the static equilibrium, q = 108 kPa");
    eprintln!(
        "{:>6} | {:>8} | {}",
        "α [°]",
        "matrix",
        steps
            .iter()
            .map(|h| format!("h={h:.0e}"))
            .collect::<Vec<_>>()
            .join("  ")
    );
    for alpha in [0.01, 0.5, 5.0] {
        let fs = free_stream(108e3, alpha);
        let eq = modal_equilibrium(
            &model,
            &fs,
            ModalTerms::default(),
            &vec![0.0; n],
            EquilibriumParams::default(),
        )
        .expect("equilibrium");
        let zero = vec![0.0; n];
        let mut ws = model.workspace::<D8>();
        let mut k_exact = vec![0.0; n * n];
        let mut c_exact = vec![0.0; n * n];
        model
            .jacobians(&fs, &eq.x, &zero, &mut ws, true, &mut k_exact, &mut c_exact)
            .unwrap();
        let mut wf = model.workspace::<f64>();
        let mut loads = |x: &[f64], v: &[f64]| -> Vec<f64> {
            model.modal_loads(&fs, x, v, &mut wf).unwrap();
            wf.q.clone()
        };
        for (name, exact, velocity) in [("K_aero", &k_exact, false), ("C_aero", &c_exact, true)] {
            let norm = exact.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let mut errors = Vec::new();
            for &h in &steps {
                let mut err = 0.0f64;
                for c in 0..n {
                    let d = if velocity {
                        h * w[c] * x_ref[c]
                    } else {
                        h * x_ref[c]
                    };
                    let (mut xp, mut xm) = (eq.x.clone(), eq.x.clone());
                    let (mut vp, mut vm) = (zero.clone(), zero.clone());
                    if velocity {
                        vp[c] += d;
                        vm[c] -= d;
                    } else {
                        xp[c] += d;
                        xm[c] -= d;
                    }
                    let qp = loads(&xp, &vp);
                    let qm = loads(&xm, &vm);
                    for r in 0..n {
                        let cd = (qp[r] - qm[r]) / (2.0 * d);
                        err = err.max((cd - exact[r * n + c]).abs());
                    }
                }
                errors.push(err / norm);
            }
            eprintln!(
                "{alpha:6.2} | {name:>8} | {}",
                errors
                    .iter()
                    .map(|e| format!("{e:7.1e}"))
                    .collect::<Vec<_>>()
                    .join("  ")
            );
            let best = errors.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(
                best <= 1e-6,
                "α {alpha} {name}: best relative error {best:.2e}"
            );
            // The truncation branch: the error falls by ~100 per decade of h at large h.
            assert!(errors[1] < 0.05 * errors[0], "α {alpha} {name}: {errors:?}");
        }
    }
}

/// There is no step size in the flutter point: the root-tracking q_F and the zero of the
/// ZW margin agree (the search's q_ZW and one found by an independent bisection on the
/// margin), and q_F is reproduced by sweeps on different grids to within the refinement
/// tolerance (and bitwise by a repeated run).
#[test]
fn flutter_point_is_step_free() {
    let model = atm();
    let a = flutter(&model, ALPHA_DEG, FlutterParams::default());
    let grids = [
        FlutterParams::default(),
        FlutterParams {
            q_max: 180e3,
            steps: 37,
            ..FlutterParams::default()
        },
        FlutterParams {
            q_min: 20e3,
            q_max: 250e3,
            steps: 11,
            ..FlutterParams::default()
        },
    ];
    eprintln!("\nFlutter point on different sweep grids, M {MACH}, α {ALPHA_DEG}°");
    eprintln!(
        "{:>22} | {:>16} {:>16} {:>12}",
        "grid [kPa] × points", "q_F [Pa]", "q_ZW [Pa]", "f [Hz]"
    );
    let q_a = a.q_flutter.unwrap();
    for p in grids {
        let r = flutter(&model, ALPHA_DEG, p);
        let q = r.q_flutter.unwrap();
        let zw = r.q_zw_zero.unwrap();
        eprintln!(
            "{:>22} | {q:16.6} {zw:16.6} {:12.6}",
            format!("{:.0}–{:.0} × {}", p.q_min / 1e3, p.q_max / 1e3, p.steps),
            r.frequency_hz.unwrap()
        );
        // Both refined to the relative tolerance: they differ by at most twice it.
        assert!((q - q_a).abs() <= 2.0 * p.q_tolerance * q_a, "{q} vs {q_a}");
        assert!((zw - q).abs() <= 0.005 * q, "ZW {zw} vs {q}");
    }
    // The ZW zero found independently of the search: bisection on the normalised margin of
    // the coupling pair (tracked from the sweep point below its first sign change), each
    // equilibrium from the undeformed fin, to 1e−6 relative.
    let (k, j) = a.coupling_modes.unwrap();
    let i = a
        .sweep
        .windows(2)
        .position(|w| w[0].zw_margin > 0.0 && w[1].zw_margin <= 0.0)
        .expect("ZW sign change in the sweep");
    let analysis = FlutterAnalysis::new(
        &model,
        MACH,
        ALPHA_DEG.to_radians(),
        FlutterParams::default(),
    );
    let reference = a.sweep[i].modes.clone();
    let (mut lo, mut hi) = (a.sweep[i].q, a.sweep[i + 1].q);
    while hi - lo > 1e-6 * hi {
        let mid = 0.5 * (lo + hi);
        let lin = analysis.at(mid, &vec![0.0; model.mode_count()]).unwrap();
        let m = track(Some(&reference), lin.modes().expect("eigenvalues"));
        if zimmerman_weissenburger(m[k].eigenvalue, m[j].eigenvalue) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let q_zw = 0.5 * (lo + hi);
    eprintln!(
        "ZW zero by bisection: {q_zw:.3} ± {:.3} Pa; root tracking {q_a:.3} Pa; relative difference {:.2e}",
        0.5 * (hi - lo),
        (q_zw - q_a) / q_a
    );
    assert!((q_zw - q_a).abs() <= 0.005 * q_a);
    let again = flutter(&model, ALPHA_DEG, FlutterParams::default());
    assert_eq!(again.q_flutter.unwrap().to_bits(), q_a.to_bits());
    assert_eq!(again, a);
}

// ---------------------------------------------------------------------------------------
// Expensive studies
// ---------------------------------------------------------------------------------------

/// The nonlinear flutter point to ±20 Pa, and the time-history metrics (envelope growth
/// rate, FMDS, S*) against the linearised modal damping across the flutter point, for the
/// issue's disturbance and larger ones.
///
/// `cargo test --release --test flutter_studies nonlinear_flutter_study -- --ignored --nocapture`
#[test]
#[ignore]
fn nonlinear_flutter_study() {
    let model = Arc::new(atm());
    let lin = flutter(&model, ALPHA_DEG, FlutterParams::default());
    let q_lin = lin.q_flutter.unwrap();
    let analysis = FlutterAnalysis::new(
        &model,
        MACH,
        ALPHA_DEG.to_radians(),
        FlutterParams::default(),
    );
    eprintln!("\nLinearised q_F = {:.3} kPa", q_lin / 1e3);
    eprintln!(
        "{:>9} | {:>9} | {:>9} {:>7} | {:>10} {:>9} | {:>8} {:>8} | {:>9} {:>9}",
        "q [kPa]",
        "σ2,lin",
        "σ fit",
        "±",
        "FMDS",
        "FMDS/Δt⁶ω̄⁶",
        "S* peaks",
        "S* anal.",
        "max|Δx₂|",
        "tip [mm]"
    );
    let decimate = 8;
    for dq in [-10e3, -5e3, -2e3, -1e3, -0.5e3, 0.5e3, 1e3, 2e3, 5e3, 10e3] {
        let q = q_lin + dq;
        let l = analysis.at(q, &vec![0.0; model.mode_count()]).unwrap();
        let modes = track(Some(&lin.sweep[0].modes), l.modes().expect("eigenvalues"));
        let r = march(&model, q, DISTURBANCE, 0.6).expect("simulation");
        let (y, dt) = (&r.x2, r.dt);
        let g = growth_rate(y, dt, WINDOW).unwrap();
        let start = (WINDOW.0 / dt) as usize;
        let end = (WINDOW.1 / dt) as usize;
        let seg: Vec<f64> = y[start..end].iter().step_by(decimate).copied().collect();
        let f = fmds(&seg, dt * decimate as f64).unwrap();
        let sp = shape_parameter(&y[start..end], dt, EnvelopeMethod::Peaks).unwrap();
        let sa = shape_parameter(&y[start..end], dt, EnvelopeMethod::Analytic).unwrap();
        let amp = y.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let tip = r.tip.iter().map(|v| v.abs()).fold(0.0, f64::max);
        eprintln!(
            "{:9.3} | {:+9.4} | {:+9.4} {:7.4} | {:+10.3e} {:+9.3e} | {:+8.4} {:+8.4} | {:9.2e} {:9.4}",
            q / 1e3,
            modes[1].eigenvalue.re,
            g.sigma,
            g.sigma_std_error,
            f.fmds,
            f.normalised,
            sp.s_star,
            sa.s_star,
            amp,
            tip * 1e3
        );
    }
    // Bisection to ±20 Pa.
    let (mut lo, mut hi) = (q_lin - 5e3, q_lin + 5e3);
    assert!(!grows(&model, lo).0 && grows(&model, hi).0);
    while hi - lo > 40.0 {
        let mid = 0.5 * (lo + hi);
        if grows(&model, mid).0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    eprintln!(
        "nonlinear q_F = {:.3} ± {:.3} kPa; linearised {:.3} kPa ({:+.3} %)",
        0.5 * (lo + hi) / 1e3,
        (hi - lo) / 2e3,
        q_lin / 1e3,
        100.0 * (0.5 * (lo + hi) - q_lin) / q_lin
    );
    // Amplitude dependence: below and above the linearised flutter point, from small and
    // large disturbances; the amplitude of the tip deflection over the last 0.1 s of 0.6 s
    // shows a limit cycle above q_F (the same amplitude from either side) and none below.
    eprintln!("\nDisturbance amplitude at q_F,lin ∓ 2 kPa: σ over {WINDOW:?} s, tip amplitude over 0.5–0.6 s");
    for v0 in [1e-2, 0.3, 1.0, 2.0] {
        for dq in [-2e3, 2e3] {
            let q = q_lin + dq;
            match march(&model, q, v0, 0.6) {
                Ok(r) => {
                    let g = growth_rate(&r.x2, r.dt, WINDOW).unwrap();
                    let late = (0.5 / r.dt) as usize;
                    let tip_late = r.tip[late..].iter().map(|v| v.abs()).fold(0.0, f64::max);
                    let tip_max = r.tip.iter().map(|v| v.abs()).fold(0.0, f64::max);
                    eprintln!(
                        "ẋ₂(0) = {v0:5.2} 1/s, q {:8.3} kPa: σ {:+9.4} ± {:.4}; tip amplitude max {:.4} mm, late {:.4} mm",
                        q / 1e3,
                        g.sigma,
                        g.sigma_std_error,
                        tip_max * 1e3,
                        tip_late * 1e3
                    );
                }
                Err(e) => eprintln!("ẋ₂(0) = {v0:5.2} 1/s, q {:8.3} kPa: {e}", q / 1e3),
            }
        }
    }
}
