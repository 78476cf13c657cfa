//! The fin's linear state-space model ([`aerofin::coupling::simulation::state_space`]) against the
//! flutter analysis (its eigenvalues), central differences (B, D) and the nonlinear
//! simulation the FMU runs (step responses).

use aerofin::aerodynamics::gas::free_stream::{FlowCondition, FreeStream};
use aerofin::aerodynamics::loads::AeroSettings;
use aerofin::coupling::loads::correction::ModalCorrection;
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::simulation::state_space::{
    state_space, Plant, StateSpace, StateSpaceParams, Trim,
};
use aerofin::coupling::simulation::{Inputs, Simulation, SimulationSettings};
use aerofin::coupling::stability::eigen::eigen;
use aerofin::coupling::stability::flutter::{FlutterAnalysis, FlutterParams};
use aerofin::geometry::Fin;
use nalgebra::{Complex, DMatrix, DVector};

fn spindle_fin() -> Fin {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/fins/atm_spindle.json"
    ))
    .unwrap();
    Fin::from_json(&text).unwrap()
}

fn model_of(fin: &Fin) -> AeroelasticModel {
    AeroelasticModel::new(fin, AeroSettings::default()).unwrap()
}

fn linear(model: &AeroelasticModel, trim: Trim) -> (StateSpace, Option<ModalCorrection>) {
    let correction = ModalCorrection::for_model(model, trim.mach, None).unwrap();
    let ss = state_space(
        model,
        correction.as_ref(),
        trim,
        StateSpaceParams::default(),
    )
    .unwrap();
    (ss, correction)
}

fn free_stream(trim: Trim) -> FreeStream {
    FreeStream::new(FlowCondition {
        mach: trim.mach,
        dynamic_pressure: trim.q,
        alpha: trim.alpha,
        static_temperature: None,
    })
    .unwrap()
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

/// A from the dual-number Jacobian of the nonlinear plant equals the flutter analysis's
/// state matrix; B and D equal central differences of the plant (step 1e-6 rad).
fn check_derivatives(model: &AeroelasticModel, trim: Trim, label: &str) {
    let (ss, correction) = linear(model, trim);
    let n = model.mode_count();
    let plant = Plant::new(model, correction.as_ref(), free_stream(trim), 0.0).unwrap();
    let zeros = vec![0.0; n];
    let lag = vec![0.0; plant.lag_count() * n];
    let (jac, values) = plant
        .jacobian(&ss.x_equilibrium, &zeros, &lag, trim.alpha, trim.delta)
        .unwrap();
    let a_err = max_abs(&(&jac.a - &ss.a)) / max_abs(&ss.a);
    let residual = values
        .acceleration
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    eprintln!("{label}: A (duals) vs the flutter analysis's A: {a_err:.2e} relative; equilibrium ẍ residual {residual:.2e}");
    assert!(a_err <= 1e-9, "{label}: A {a_err}");
    // central differences of [ẍ; y] in α and δ
    let mut ws = model.aero.workspace::<f64>();
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for col in 0..2 {
        let at = |s: f64, ws: &mut _| {
            let (da, dd) = if col == 0 { (s, 0.0) } else { (0.0, s) };
            let p = plant
                .evaluate(
                    &ss.x_equilibrium,
                    &zeros,
                    &lag,
                    trim.alpha + da,
                    trim.delta + dd,
                    ws,
                )
                .unwrap();
            [p.acceleration, p.outputs].concat()
        };
        let (plus, minus) = (at(h, &mut ws), at(-h, &mut ws));
        let fd: Vec<f64> = plus
            .iter()
            .zip(&minus)
            .map(|(p, m)| (p - m) / (2.0 * h))
            .collect();
        let exact: Vec<f64> = (0..n)
            .map(|r| ss.b[(n + r, col)])
            .chain((0..ss.outputs.len()).map(|r| ss.d[(r, col)]))
            .collect();
        // each row against its own scale (the ẍ block together)
        let scale_acc = exact[..n].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for (r, (e, f)) in exact.iter().zip(&fd).enumerate() {
            let scale = if r < n { scale_acc } else { e.abs() };
            if scale == 0.0 {
                assert!(
                    f.abs() <= 1e-9,
                    "{label}: row {r} col {col}: exact 0, fd {f}"
                );
                continue;
            }
            let err = (e - f).abs() / scale;
            worst = worst.max(err);
            assert!(
                err <= 1e-6,
                "{label}: row {r} col {col}: {e} vs fd {f} ({err:.2e})"
            );
        }
    }
    eprintln!("{label}: B, D against central differences: worst {worst:.2e} relative");
}

#[test]
fn state_matrix_and_input_derivatives() {
    let clamped = model_of(&Fin::default());
    check_derivatives(
        &clamped,
        Trim {
            mach: 2.51,
            q: 60e3,
            alpha: 1f64.to_radians(),
            delta: 0.0,
        },
        "clamped M2.51 q60k a1",
    );
    let spindle = model_of(&spindle_fin());
    check_derivatives(
        &spindle,
        Trim {
            mach: 2.51,
            q: 50e3,
            alpha: 3f64.to_radians(),
            delta: 0.0,
        },
        "spindle M2.51 q50k a3",
    );
}

/// The upper eigenvalues (Im ≥ 0) of a matrix, sorted by imaginary part then real part.
fn upper_eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let mut v: Vec<Complex<f64>> = eigen(a)
        .unwrap()
        .values
        .into_iter()
        .filter(|l| l.im >= 0.0)
        .collect();
    v.sort_by(|x, y| x.im.total_cmp(&y.im).then(x.re.total_cmp(&y.re)));
    v
}

#[test]
fn eigenvalues_are_the_flutter_analysis() {
    let model = model_of(&Fin::default());
    let (mach, alpha) = (2.51, 0.0);
    let correction = ModalCorrection::for_model(&model, mach, None).unwrap();
    let r = FlutterAnalysis::new(&model, mach, alpha, FlutterParams::default())
        .with_correction(correction.as_ref())
        .run()
        .unwrap();
    let q_f = r.q_flutter.unwrap();
    let f_f = r.frequency_hz.unwrap();
    // at a sweep point: every structural mode of the sweep among A's eigenvalues
    let point = &r.sweep[5];
    let ss = state_space(
        &model,
        correction.as_ref(),
        Trim {
            mach,
            q: point.q,
            alpha,
            delta: 0.0,
        },
        StateSpaceParams::default(),
    )
    .unwrap();
    let values = upper_eigenvalues(&ss.a);
    let mut worst: f64 = 0.0;
    for m in &point.modes {
        let l = m.eigenvalue;
        let nearest = values
            .iter()
            .map(|v| (v - l).norm() / l.norm())
            .fold(f64::INFINITY, f64::min);
        worst = worst.max(nearest);
    }
    eprintln!(
        "q = {} Pa: the sweep's {} modes among A's eigenvalues, worst relative distance {worst:.2e}",
        point.q,
        point.modes.len()
    );
    assert!(worst <= 1e-9, "{worst}");
    // at q_F: a pair on the imaginary axis at the flutter frequency
    let ss = state_space(
        &model,
        correction.as_ref(),
        Trim {
            mach,
            q: q_f,
            alpha,
            delta: 0.0,
        },
        StateSpaceParams::default(),
    )
    .unwrap();
    let values = upper_eigenvalues(&ss.a);
    let critical = values
        .iter()
        .filter(|l| l.im > 0.0)
        .min_by(|a, b| (a.re.abs() / a.norm()).total_cmp(&(b.re.abs() / b.norm())))
        .unwrap();
    let ratio = critical.re.abs() / critical.norm();
    let f = critical.im / (2.0 * std::f64::consts::PI);
    eprintln!(
        "q_F = {q_f} Pa, f_F = {f_f} Hz: critical eigenvalue {critical:.6e}, |Re|/|λ| = {ratio:.2e}, {f} Hz ({:.2e} relative)",
        (f - f_f).abs() / f_f
    );
    assert!(ratio <= 1e-4, "{ratio}");
    assert!((f - f_f).abs() <= 1e-6 * f_f, "{f} vs {f_f}");
}

/// Index of each linear-model output in the simulation's [`Simulation::outputs`].
fn simulated_outputs(sim: &Simulation) -> Vec<f64> {
    let o = sim.outputs();
    let c = &o.coefficients;
    vec![
        o.tip_deflection,
        o.tip_le_deflection,
        o.tip_te_deflection,
        o.tip_twist,
        o.hinge_moment,
        c.cn,
        c.cm,
        c.ch,
        o.fin_rotation,
        o.actuator_moment,
    ]
}

/// The response over `duration` to a step `du` of the inputs at t = 0: the nonlinear
/// simulation (the FMU's modal Newmark scheme, one internal step per communication step)
/// and the linear model, by the trapezoidal rule at the same Δt (the scheme average
/// acceleration Newmark is for a linear system; the input is held over every step, also
/// at its start: after an input change the step starts from the acceleration consistent
/// with the new input, `Simulation::set_inputs`) and by the exact
/// zero-order-hold discretisation. Returns, per output, (peak |y − y_e|, max |trapezoidal
/// − nonlinear|, max |exact − nonlinear|).
fn step_response(fin: &Fin, trim: Trim, du: [f64; 2], duration: f64) -> Vec<(f64, f64, f64)> {
    let model = model_of(fin);
    let (ss, _) = linear(&model, trim);
    let settings = SimulationSettings::default();
    let mut sim = Simulation::new(
        fin,
        settings,
        Inputs {
            mach: trim.mach,
            q: trim.q,
            alpha: trim.alpha,
            delta: trim.delta,
        },
    )
    .unwrap();
    let y0 = simulated_outputs(&sim);
    for (k, (a, b)) in y0.iter().zip(&ss.y_equilibrium).enumerate() {
        assert!(
            (a - b).abs() <= 1e-8 * a.abs().max(1e-12),
            "output {k} at the equilibrium: simulation {a} vs linear model {b}"
        );
    }
    let dt = sim.dt();
    sim.set_inputs(Inputs {
        mach: trim.mach,
        q: trim.q,
        alpha: trim.alpha + du[0],
        delta: trim.delta + du[1],
    })
    .unwrap();
    let size = ss.a.nrows();
    let eye = DMatrix::<f64>::identity(size, size);
    let lhs = (&eye - &ss.a * (0.5 * dt)).lu();
    let rhs = &eye + &ss.a * (0.5 * dt);
    let u = DVector::from_row_slice(&du);
    let bu = &ss.b * &u;
    // exact ZOH: exp([[A, B u], [0, 0]] Δt)
    let mut aug = DMatrix::<f64>::zeros(size + 1, size + 1);
    aug.view_mut((0, 0), (size, size)).copy_from(&ss.a);
    aug.view_mut((0, size), (size, 1)).copy_from(&bu);
    let phi = (aug * dt).exp();
    let (transition, gamma) = (
        phi.view((0, 0), (size, size)).into_owned(),
        phi.view((0, size), (size, 1)).into_owned(),
    );
    let mut z_trap = DVector::<f64>::zeros(size);
    let mut z_exact = DVector::<f64>::zeros(size);
    let outputs = ss.outputs.len();
    let mut stats = vec![(0.0f64, 0.0f64, 0.0f64); outputs];
    let steps = (duration / dt).round() as usize;
    for _ in 0..steps {
        z_trap = lhs.solve(&(&rhs * &z_trap + &bu * dt)).unwrap();
        z_exact = &transition * &z_exact + &gamma;
        sim.advance(dt).unwrap();
        let y = simulated_outputs(&sim);
        let y_trap = &ss.c * &z_trap + &ss.d * &u;
        let y_exact = &ss.c * &z_exact + &ss.d * &u;
        for r in 0..outputs {
            let s = &mut stats[r];
            let dy = y[r] - ss.y_equilibrium[r];
            s.0 = s.0.max(dy.abs());
            s.1 = s.1.max((y_trap[r] - dy).abs());
            s.2 = s.2.max((y_exact[r] - dy).abs());
        }
    }
    eprintln!("step {du:?} at {trim:?}, Δt = {dt:.3e} s, {steps} steps:");
    for (r, (name, s)) in ss.outputs.iter().zip(&stats).enumerate() {
        eprintln!(
            "  {:18} peak {:.4e} {}: trapezoidal {:.2e} of the peak, exact discretisation {:.2e}",
            name.name,
            s.0,
            name.unit,
            s.1 / s.0.max(f64::MIN_POSITIVE),
            s.2 / s.0.max(f64::MIN_POSITIVE)
        );
        let _ = r;
    }
    stats
}

#[test]
fn step_of_delta_on_the_spindle_fin() {
    let trim = Trim {
        mach: 2.51,
        q: 50e3,
        alpha: 3f64.to_radians(),
        delta: 0.0,
    };
    let stats = step_response(&spindle_fin(), trim, [0.0, 0.01f64.to_radians()], 0.2);
    // fin_rotation, actuator_moment, hinge_moment, tip deflection
    for r in [0, 4, 8, 9] {
        let (peak, trap, _) = stats[r];
        assert!(trap <= 1e-3 * peak, "output {r}: {trap} vs peak {peak}");
    }
}

#[test]
fn step_of_alpha_on_the_clamped_fin() {
    let trim = Trim {
        mach: 2.51,
        q: 60e3,
        alpha: 1f64.to_radians(),
        delta: 0.0,
    };
    let stats = step_response(&Fin::default(), trim, [0.01f64.to_radians(), 0.0], 0.2);
    // tip deflection, twist, hinge moment, CN, CM
    for r in [0, 3, 4, 5, 6] {
        let (peak, trap, _) = stats[r];
        assert!(trap <= 1e-3 * peak, "output {r}: {trap} vs peak {peak}");
    }
}
