//! The lifting-surface correction on the ATM wing and an untapered fin across Mach (issue 12,
//! "Must show"; lifting-surface.md; physics.md §8).
//!
//! ```text
//! cargo test --release --test lifting_surface_studies -- --nocapture
//! cargo test --release --test lifting_surface_studies -- --ignored --nocapture   # the long ones
//! ```
//!
//! Each test prints its table and asserts what it must show. Flight condition: M 2.51,
//! α 0.5°, the standard atmosphere, no structural damping, third-order LPT about w0 = 0.

use aerofin::aerodynamics::gas::free_stream::{FlowCondition, FreeStream};
use aerofin::aerodynamics::lifting_surface::DEFAULT_BOXES;
use aerofin::aerodynamics::loads::AeroSettings;
use aerofin::aerodynamics::strip::piston_theory::PistonDownwash;
use aerofin::aerodynamics::Aerodynamics;
use aerofin::coupling::equilibrium::{modal_equilibrium, EquilibriumParams};
use aerofin::coupling::loads::correction::ModalCorrection;
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::model::modal_terms::ModalTerms;
use aerofin::coupling::simulation::{Inputs, Simulation, SimulationError, SimulationSettings};
use aerofin::coupling::stability::flutter::{
    FlutterAnalysis, FlutterMethod, FlutterParams, FlutterResult,
};
use aerofin::coupling::stability::time_history::growth_rate;
use aerofin::geometry::Fin;
use std::sync::Arc;

const MACH: f64 = 2.51;
const ALPHA_DEG: f64 = 0.5;

fn lifting_surface(boxes: usize, lags: usize) -> AeroSettings {
    AeroSettings {
        aerodynamics: Aerodynamics::LiftingSurface { boxes, lags },
        ..AeroSettings::default()
    }
}

fn strip() -> AeroSettings {
    AeroSettings {
        aerodynamics: Aerodynamics::Strip,
        ..AeroSettings::default()
    }
}

fn atm(settings: AeroSettings) -> AeroelasticModel {
    AeroelasticModel::new(&Fin::default(), settings).expect("model")
}

fn flutter_of(
    model: &AeroelasticModel,
    mach: f64,
    alpha_deg: f64,
    method: FlutterMethod,
) -> FlutterResult {
    let correction = ModalCorrection::for_model(model, mach, None).expect("correction");
    let params = FlutterParams {
        // within the standard atmosphere: P∞ ≤ sea level
        q_max: 300e3f64.min(0.7 * mach * mach * 101_325.0),
        steps: 31,
        method,
        ..FlutterParams::default()
    };
    FlutterAnalysis::new(model, mach, alpha_deg.to_radians(), params)
        .with_correction(correction.as_ref())
        .run()
        .expect("flutter")
}

fn free_stream(q: f64, alpha_deg: f64) -> FreeStream {
    FreeStream::new(FlowCondition {
        mach: MACH,
        dynamic_pressure: q,
        alpha: alpha_deg.to_radians(),
        static_temperature: None,
    })
    .unwrap()
}

/// Rigid coefficients at M 2.51, α 0.5°, 108 kPa with and without the correction, against
/// the dissertation's SE and the 3-D Euler CFD of physics.md §8, and the static-equilibrium
/// C_N. The correction must move C_N and C_M towards the Euler values.
#[test]
fn atm_rigid_and_static_coefficients() {
    let fs = free_stream(108e3, ALPHA_DEG);
    let euler = [1.476e-2, 2.286e-3, -1.609e-2];
    let dissertation = [1.529e-2, 2.137e-3, -1.697e-2];
    eprintln!("\nATM rigid, M 2.51, α 0.5°, 108 kPa: C_N, C_A, C_M");
    eprintln!("  dissertation SE {dissertation:?}; Euler CFD {euler:?}");
    let mut rigid = Vec::new();
    for (name, settings) in [
        ("strip", strip()),
        ("lifting surface", AeroSettings::default()),
    ] {
        let model = atm(settings);
        let n = model.mode_count();
        let zero = vec![0.0; n];
        let mut ws = model.workspace::<f64>();
        let mut r = model.modal_loads(&fs, &zero, &zero, &mut ws).unwrap();
        let correction = ModalCorrection::for_model(&model, MACH, None).unwrap();
        let ops = correction.as_ref().map(|c| c.operators(&fs));
        if let Some(ops) = &ops {
            ops.correct_resultants(&ops.steady_force(&zero), model.aero.hinge_x, &mut r);
        }
        let c = model.aero.coefficients(&fs, &r);
        let eq = modal_equilibrium(
            &model,
            &fs,
            ModalTerms::corrected(ops.as_ref()),
            &zero,
            EquilibriumParams::default(),
        )
        .unwrap();
        let ce = model.aero.coefficients(&fs, &eq.resultants);
        eprintln!(
            "  {name:>15}: rigid {:.4e} {:.4e} {:.4e} (C_N vs Euler {:+.2} %, C_M {:+.2} %); static equilibrium C_N {:.4e}, C_M {:.4e}",
            c.cn,
            c.ca,
            c.cm,
            100.0 * (c.cn / euler[0] - 1.0),
            100.0 * (c.cm / euler[2] - 1.0),
            ce.cn,
            ce.cm
        );
        rigid.push([c.cn, c.ca, c.cm]);
    }
    let (s, l) = (rigid[0], rigid[1]);
    assert!((l[0] - euler[0]).abs() < (s[0] - euler[0]).abs());
    assert!((l[2] - euler[2]).abs() < (s[2] - euler[2]).abs());
    // the correction is linear: C_A (second order in the incidence) is unchanged
    assert_eq!(l[1], s[1]);
}

/// ATM flutter at M 2.51, α 0.5° with the correction: q_F, f_F, the coupling pair; the
/// eigenvalue method against the p-k iteration on the exact harmonic forces (≤ 1 %); the
/// strip result beside it.
#[test]
#[ignore = "p-k iteration, ~20 s"]
fn atm_flutter_eigen_against_pk() {
    let model = atm(AeroSettings::default());
    let eigen = flutter_of(&model, MACH, ALPHA_DEG, FlutterMethod::Eigen);
    let pk = flutter_of(&model, MACH, ALPHA_DEG, FlutterMethod::Pk);
    let strip = flutter_of(&atm(strip()), MACH, ALPHA_DEG, FlutterMethod::Eigen);
    for (name, r) in [("strip", &strip), ("eigen", &eigen), ("p-k", &pk)] {
        eprintln!(
            "{name:>6}: q_F = {:.2} kPa, f_F = {:.2} Hz, modes {:?}",
            r.q_flutter.unwrap() / 1e3,
            r.frequency_hz.unwrap(),
            r.coupling_modes.map(|(a, b)| (a + 1, b + 1))
        );
    }
    let (qe, qp) = (eigen.q_flutter.unwrap(), pk.q_flutter.unwrap());
    eprintln!("eigen vs p-k: {:+.3} %", 100.0 * (qe / qp - 1.0));
    assert!((qe / qp - 1.0).abs() <= 0.01);
    assert_eq!(eigen.coupling_modes, pk.coupling_modes);
    assert!(qe < strip.q_flutter.unwrap());
}

/// Sensitivity of the ATM flutter point to the lag count (0–4, with the fit error) and the
/// box count (12–48), and the α sweep 0.01–5°.
#[test]
fn atm_flutter_sensitivity() {
    eprintln!("\nATM flutter with the correction, M 2.51, α 0.5°: lag terms");
    let mut by_lags = Vec::new();
    for lags in 0..=4 {
        let model = atm(lifting_surface(DEFAULT_BOXES, lags));
        let c = ModalCorrection::for_model(&model, MACH, None)
            .unwrap()
            .unwrap();
        let r = flutter_of(&model, MACH, ALPHA_DEG, FlutterMethod::Eigen);
        eprintln!(
            "  {lags} lags: fit error {:.2e}, q_F = {:.3} kPa, f_F = {:.2} Hz",
            c.fit_error,
            r.q_flutter.unwrap() / 1e3,
            r.frequency_hz.unwrap()
        );
        by_lags.push(r.q_flutter.unwrap());
    }
    let spread = by_lags[2..]
        .iter()
        .map(|q| (q / by_lags[4] - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(spread < 0.01, "2-4 lags within 1 %: {spread}");
    eprintln!("box count (2 lags)");
    let mut by_boxes = Vec::new();
    for boxes in [12, 16, 24, 32, 48] {
        let r = flutter_of(
            &atm(lifting_surface(boxes, 2)),
            MACH,
            ALPHA_DEG,
            FlutterMethod::Eigen,
        );
        eprintln!(
            "  {boxes:>3} boxes: q_F = {:.3} kPa, f_F = {:.2} Hz",
            r.q_flutter.unwrap() / 1e3,
            r.frequency_hz.unwrap()
        );
        by_boxes.push(r.q_flutter.unwrap());
    }
    assert!(
        (by_boxes[2] / by_boxes[4] - 1.0).abs() < 0.01,
        "24 vs 48 boxes"
    );
    eprintln!("incidence");
    let model = atm(AeroSettings::default());
    for alpha in [0.01, 0.5, 1.0, 2.0, 3.0, 5.0] {
        let r = flutter_of(&model, MACH, alpha, FlutterMethod::Eigen);
        eprintln!(
            "  α {alpha:>4}°: q_F = {:.3} kPa, f_F = {:.2} Hz, modes {:?}",
            r.q_flutter.unwrap() / 1e3,
            r.frequency_hz.unwrap(),
            r.coupling_modes.map(|(a, b)| (a + 1, b + 1))
        );
        assert_eq!(r.coupling_modes, Some((1, 0)), "α {alpha}");
    }
}

/// What the corrected LPT downwash w0 = 0 changes against the dissertation's
/// w0 = V_SE tan δ_s, strip aerodynamics: ATM q_F and the static C_N at 108 kPa.
#[test]
fn piston_downwash_changes() {
    eprintln!("\nLPT steady downwash, strip aerodynamics, ATM M 2.51 α 0.5°");
    let mut q = Vec::new();
    for (name, w0) in [
        ("w0 = 0", PistonDownwash::Motion),
        ("w0 = V tan δ_s", PistonDownwash::SurfaceInclination),
    ] {
        let model = atm(AeroSettings {
            piston_downwash: w0,
            ..strip()
        });
        let r = flutter_of(&model, MACH, ALPHA_DEG, FlutterMethod::Eigen);
        let fs = free_stream(108e3, ALPHA_DEG);
        let eq = modal_equilibrium(
            &model,
            &fs,
            ModalTerms::default(),
            &vec![0.0; model.mode_count()],
            EquilibriumParams::default(),
        )
        .unwrap();
        let c = model.aero.coefficients(&fs, &eq.resultants);
        eprintln!(
            "  {name:>15}: q_F = {:.3} kPa, f_F = {:.2} Hz; static C_N (108 kPa) {:.6e}",
            r.q_flutter.unwrap() / 1e3,
            r.frequency_hz.unwrap(),
            c.cn
        );
        q.push((r.q_flutter.unwrap(), c.cn));
    }
    // the static loads do not see w0 (LPT is zero at rest); the flutter point does
    assert_eq!(q[0].1, q[1].1);
    assert!(q[0].0 != q[1].0);
}

/// An untapered fin (c = 0.15 m, b = 0.2 m, 15° sweep, 3 mm steel-like section,
/// aspect ratio 1.33) at M 1.3, 2 and 3: q_F and f_F with strip aerodynamics and with the
/// correction.
#[test]
fn untapered_fin_across_mach() {
    let mut d = *Fin::default().definition();
    d.planform.root_chord = 0.15;
    d.planform.tip_chord = 0.15;
    d.planform.span = 0.2;
    d.planform.sweep_le = 15.0;
    d.section.thickness = 0.003;
    d.section.le_bevel = 0.02;
    d.section.te_bevel = 0.02;
    d.hinge.x_root = 0.06;
    let fin = Fin::new(d).unwrap();
    eprintln!("\nUntapered fin 0.15 x 0.2 m, 15° sweep, α 0.5°: strip vs corrected");
    for mach in [1.3, 2.0, 3.0] {
        let s = flutter_of(
            &AeroelasticModel::new(&fin, strip()).unwrap(),
            mach,
            ALPHA_DEG,
            FlutterMethod::Eigen,
        );
        let l = flutter_of(
            &AeroelasticModel::new(&fin, AeroSettings::default()).unwrap(),
            mach,
            ALPHA_DEG,
            FlutterMethod::Eigen,
        );
        let show = |r: &FlutterResult| {
            r.q_flutter.map_or("none".into(), |q| {
                format!("{:.2} kPa at {:.2} Hz", q / 1e3, r.frequency_hz.unwrap())
            })
        };
        eprintln!(
            "  M {mach}: strip {}, corrected {}{}",
            show(&s),
            show(&l),
            match (s.q_flutter, l.q_flutter) {
                (Some(a), Some(b)) => format!(" ({:+.1} %)", 100.0 * (b / a - 1.0)),
                _ => String::new(),
            }
        );
        // what strips cannot see lowers q_F at low supersonic Mach: where strips find
        // flutter, the correction does too, and at M ≤ 2 the correction finds it
        if s.q_flutter.is_some() || mach <= 2.0 {
            assert!(l.q_flutter.is_some(), "M {mach}");
        }
    }
}

/// Nonlinear modal time marching with the correction (lag states in the Newmark step): the
/// flutter q bracketed by growth vs decay of x₂ − x₂,eq (ẋ₂(0) = 1e−2 1/s, envelope growth
/// rate over 0.05–0.3 s), by bisection to ±0.5 kPa from 90–115 kPa; within 5 % of the
/// linearised q_F.
#[test]
#[ignore = "nonlinear bisection, several minutes"]
fn nonlinear_bracket_with_the_correction() {
    let model = Arc::new(atm(AeroSettings::default()));
    let q_lin = flutter_of(&model, MACH, ALPHA_DEG, FlutterMethod::Eigen)
        .q_flutter
        .unwrap();
    let grows = |q: f64| -> bool {
        let settings = SimulationSettings {
            initial_modal_velocity: 1e-2,
            perturb_mode: 2,
            ..SimulationSettings::default()
        };
        let mut sim = Simulation::with_model(
            model.clone(),
            settings,
            Inputs::new(MACH, q, ALPHA_DEG.to_radians()),
        )
        .unwrap();
        let dt = sim.dt();
        let x0 = sim.outputs().x[1];
        let mut x2 = vec![0.0];
        for _ in 0..(0.31 / dt) as usize {
            match sim.advance(dt) {
                Ok(()) => x2.push(sim.outputs().x[1] - x0),
                Err(SimulationError::Step { time, .. }) => {
                    // the growing response left the shock-expansion envelope
                    eprintln!(
                        "  q = {:.3} kPa: left the envelope at t = {time:.4} s",
                        q / 1e3
                    );
                    assert!(time > 0.05, "before the window");
                    return true;
                }
                Err(e) => panic!("{e}"),
            }
        }
        let g = growth_rate(&x2, dt, (0.05, 0.3)).unwrap();
        eprintln!("  q = {:.3} kPa: σ = {:+.4} 1/s", q / 1e3, g.sigma);
        g.sigma > 0.0
    };
    let (mut lo, mut hi) = (90e3, 115e3);
    assert!(!grows(lo) && grows(hi));
    while hi - lo > 1e3 {
        let mid = 0.5 * (lo + hi);
        if grows(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let q_nl = 0.5 * (lo + hi);
    eprintln!(
        "nonlinear q_F = {:.2} ± 0.5 kPa; linearised {:.3} kPa ({:+.2} %)",
        q_nl / 1e3,
        q_lin / 1e3,
        100.0 * (q_nl / q_lin - 1.0)
    );
    assert!((q_nl / q_lin - 1.0).abs() < 0.05);
}
