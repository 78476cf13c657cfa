//! End-to-end checks of the coupled model against physics.md §8.

use aerofin::aerodynamics::gas::free_stream::{FlowCondition, FreeStream};
use aerofin::aerodynamics::loads::AeroSettings;
use aerofin::coupling::equilibrium::{
    fixed_point_spectral_radius, full_equilibrium, modal_equilibrium, EquilibriumParams,
};
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::model::modal_terms::ModalTerms;
use aerofin::coupling::stability::flutter::{FlutterAnalysis, FlutterParams};
use aerofin::geometry::Fin;

fn atm() -> AeroelasticModel {
    AeroelasticModel::new(&Fin::default(), AeroSettings::default()).unwrap()
}

fn fs(q: f64, alpha_deg: f64) -> FreeStream {
    FreeStream::new(FlowCondition {
        mach: 2.51,
        dynamic_pressure: q,
        alpha: alpha_deg.to_radians(),
        static_temperature: None,
    })
    .unwrap()
}

#[test]
fn static_equilibrium_108kpa_modal_and_full_order() {
    let model = atm();
    let f = fs(108e3, 0.5);
    let n = model.mode_count();
    let rho = fixed_point_spectral_radius(&model, &f, &vec![0.0; n]).unwrap();
    let eq = modal_equilibrium(
        &model,
        &f,
        ModalTerms::default(),
        &vec![0.0; n],
        EquilibriumParams::default(),
    )
    .unwrap();
    let c = model.aero.coefficients(&f, &eq.resultants);
    let tip = model.tip_response(&eq.x);
    let full = full_equilibrium(
        &model,
        &f,
        ModalTerms::default(),
        EquilibriumParams::default(),
    )
    .unwrap();
    let cf = model.aero.coefficients(&f, &full.resultants);
    eprintln!("fixed-point spectral radius {rho:.3}; modal: CN {:.4e} CM {:.4e} tip {:.4e} x {:.4?} iters {}", c.cn, c.cm, tip.mid_chord, &eq.x[..4], eq.residual_history.len());
    eprintln!(
        "full: CN {:.4e} CM {:.4e} x {:.4?} iters {}",
        cf.cn,
        cf.cm,
        &full.x[..4],
        full.residual_history.len()
    );
    assert!(rho > 1.0, "the plain fixed point would converge: ρ = {rho}");
    assert!((cf.cn - c.cn).abs() < 0.02 * c.cn.abs());
    assert!((cf.cm - c.cm).abs() < 0.02 * c.cm.abs());
}

#[test]
fn flutter_atm_m251() {
    let model = atm();
    let t = std::time::Instant::now();
    let r = FlutterAnalysis::new(&model, 2.51, 0.5f64.to_radians(), FlutterParams::default())
        .run()
        .unwrap();
    eprintln!(
        "flutter: q {:?} f {:?} modes {:?} zw {:?} in {:?}",
        r.q_flutter,
        r.frequency_hz,
        r.coupling_modes,
        r.q_zw_zero,
        t.elapsed()
    );
    for p in &r.sweep {
        eprintln!(
            "{:8.0} {}",
            p.q,
            p.modes
                .iter()
                .take(4)
                .map(|m| format!("{:7.2} Hz {:+.4}", m.frequency_hz, m.damping_ratio))
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
    let q = r.q_flutter.unwrap();
    assert!((q - 113.5e3).abs() < 0.12 * 113.5e3, "{q}");
}

use aerofin::coupling::simulation::{Formulation, Inputs, Simulation, SimulationSettings};

/// Still air: the average-acceleration scheme conserves amplitude exactly and its period
/// error is ΔT/T = (2/(ωΔt)) atan(ωΔt/2)… i.e. the discrete frequency ω_d = (2/Δt) atan(ωΔt/2).
#[test]
fn still_air_no_decay_and_newmark_period_error() {
    let fin = Fin::default();
    let settings = SimulationSettings {
        initial_modal_velocity: 1.0,
        perturb_mode: 1,
        start_at_equilibrium: false,
        ..Default::default()
    };
    let inputs = Inputs {
        mach: 2.51,
        q: 0.0,
        alpha: 0.0,
        delta: 0.0,
    };
    let mut sim = Simulation::new(&fin, settings, inputs).unwrap();
    let dt = sim.dt();
    let w = sim.model().omega()[0];
    let mut energy0: Option<f64> = None;
    let mut crossings = Vec::new();
    let mut prev_x = 0.0;
    for step in 0..10_000 {
        sim.advance(dt).unwrap();
        let x = sim.outputs().x[0];
        let v = sim.modal_velocities()[0];
        let e = 0.5 * (v * v + w * w * x * x);
        let e0 = *energy0.get_or_insert(e);
        assert!(
            (e - e0).abs() <= 1e-9 * e0,
            "energy drift at step {step}: {e} vs {e0}"
        );
        if prev_x < 0.0 && x >= 0.0 {
            // Linear interpolation of the upward zero crossing.
            crossings.push((step as f64 + (-prev_x) / (x - prev_x)) * dt);
        }
        prev_x = x;
    }
    let out = sim.outputs();
    // Amplitude: exact energy conservation of the trapezoidal rule for undamped LTI.
    let wd = 2.0 / dt * (w * dt / 2.0).atan();
    let period = (crossings.last().unwrap() - crossings[0]) / (crossings.len() - 1) as f64;
    let expected = 2.0 * std::f64::consts::PI / wd;
    eprintln!(
        "dt {dt:.3e} s; period {period:.6e} expected {expected:.6e}; exact {:.6e}",
        2.0 * std::f64::consts::PI / w
    );
    assert!((period - expected).abs() < 1e-6 * expected);
    let _ = out;
}

#[test]
fn modal_and_full_order_time_histories_agree() {
    let mut def = *Fin::default().definition();
    def.mesh.chordwise = 10;
    def.mesh.spanwise = 22;
    let fin = Fin::new(def).unwrap();
    let inputs = Inputs {
        mach: 2.51,
        q: 60e3,
        alpha: 0.5f64.to_radians(),
        delta: 0.0,
    };
    let base = SimulationSettings {
        initial_modal_velocity: 1e-2,
        perturb_mode: 2,
        dt: 1e-4,
        ..Default::default()
    };
    let mut modal = Simulation::new(&fin, base, inputs).unwrap();
    let mut full = Simulation::new(
        &fin,
        SimulationSettings {
            formulation: Formulation::FullOrder,
            ..base
        },
        inputs,
    )
    .unwrap();
    for _ in 0..200 {
        modal.advance(1e-4).unwrap();
        full.advance(1e-4).unwrap();
    }
    let (a, b) = (modal.outputs(), full.outputs());
    eprintln!(
        "t=0.02: modal tip {:.6e} CN {:.6e}; full tip {:.6e} CN {:.6e}",
        a.tip_deflection, a.coefficients.cn, b.tip_deflection, b.coefficients.cn
    );
    assert!((a.tip_deflection - b.tip_deflection).abs() < 0.03 * a.tip_deflection.abs());
    assert!((a.coefficients.cn - b.coefficients.cn).abs() < 0.03 * a.coefficients.cn.abs());
}

/// The quasi-Newton coupling (exact aero Jacobian in the iteration matrix) converges to the
/// same solution as the dissertation's fixed point (structural iteration matrix), in fewer
/// sub-iterations.
#[test]
fn quasi_newton_coupling_matches_fixed_point() {
    use aerofin::coupling::equilibrium::{modal_equilibrium, EquilibriumParams};
    use aerofin::coupling::marching::modal::ModalNewmark;
    use aerofin::coupling::marching::newmark::{default_time_step, NewmarkParams, State};
    use aerofin::coupling::stability::linearisation::linearise;
    let model = atm();
    let f = fs(100e3, 0.5);
    let n = model.mode_count();
    let eq = modal_equilibrium(
        &model,
        &f,
        ModalTerms::default(),
        &vec![0.0; n],
        EquilibriumParams::default(),
    )
    .unwrap();
    let lin = linearise(
        &model,
        &f,
        ModalTerms::default(),
        &eq.x,
        0.0,
        EquilibriumParams::default(),
    )
    .unwrap();
    let w = model.omega();
    let k_a: Vec<f64> = (0..n * n).map(|i| if i / n == i % n { w[i / n].powi(2) } else { 0.0 } - lin.stiffness[i]).collect();
    let params = NewmarkParams {
        dt: default_time_step(&model),
        tolerance: 1e-12,
        max_iterations: 200,
        structural_damping: 0.0,
    };
    let mut newton = ModalNewmark::new(&model, params, Some((&k_a, &lin.c_aero)));
    let mut fixed = ModalNewmark::new(&model, params, None);
    let mut a = State {
        u: eq.x.clone(),
        ..State::zeros(n)
    };
    a.v[1] = 1e-2;
    newton.initial_acceleration(&model, &f, &mut a).unwrap();
    let mut b = a.clone();
    let (mut it_newton, mut it_fixed) = (0, 0);
    for _ in 0..200 {
        it_newton += newton.step(&model, &f, &mut a).unwrap().0;
        it_fixed += fixed.step(&model, &f, &mut b).unwrap().0;
    }
    let scale = a.u.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let diff =
        a.u.iter()
            .zip(&b.u)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
    eprintln!("200 steps at 100 kPa: sub-iterations quasi-Newton {it_newton}, fixed point {it_fixed}; max |Δx| / max |x| = {:.2e}", diff / scale);
    assert!(diff <= 1e-9 * scale);
    assert!(it_newton < it_fixed);
}

/// The FMU's flutter outputs (through `Simulation`) equal a direct flutter analysis with the
/// same range, bitwise.
#[test]
fn simulation_flutter_outputs_equal_direct_analysis() {
    use aerofin::coupling::simulation::FLUTTER_Q_MAX;
    let alpha = 1f64.to_radians();
    let mut sim = Simulation::new(
        &Fin::default(),
        SimulationSettings::default(),
        Inputs::new(2.51, 80e3, alpha),
    )
    .unwrap();
    let via_sim = sim.flutter_outputs().unwrap();
    let model = sim.model().clone();
    let params = FlutterParams {
        q_max: FLUTTER_Q_MAX.min(0.7 * 2.51 * 2.51 * 101_325.0),
        steps: 26,
        ..FlutterParams::default()
    };
    let correction = sim.correction().cloned();
    assert!(
        correction.is_some(),
        "the default aerodynamics is the lifting surface"
    );
    let direct = FlutterAnalysis::new(&model, 2.51, alpha, params)
        .with_correction(correction.as_deref())
        .run()
        .unwrap();
    eprintln!(
        "via simulation {:?}; direct {:?} (q_max {})",
        via_sim.q_flutter, direct.q_flutter, params.q_max
    );
    assert_eq!(
        via_sim.q_flutter.to_bits(),
        direct.q_flutter.unwrap().to_bits()
    );
}
