//! `fmi2GetDirectionalDerivative` through the C ABI against central differences of the
//! outputs (the inputs set, no step: the state held), for every input–output pair the
//! model structure declares (every Real output on Mach, q, alpha, delta), on the clamped
//! and on the spindle-mounted ATM wing, after a few steps (so that the state has
//! velocities, accelerations and lag states).
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

mod common;

use aerofin::fmi::variables::{BaseType, Causality};
use aerofin::model::variables::vr;
use aerofin::model::INFO;
use common::{Instance, Vr, OK};

const INPUTS: [Vr; 4] = [vr::MACH, vr::Q, vr::ALPHA, vr::DELTA];

/// The exact derivatives and central differences of every output on every input; returns
/// the worst relative error of the non-zero derivatives.
fn check(inst: &Instance, label: &str) -> f64 {
    let outputs: Vec<Vr> = INFO
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.kind.base_type() == BaseType::Real)
        .map(|v| v.value_reference)
        .collect();
    let api = &common::fmu().api;
    let mut worst: f64 = 0.0;
    let mut nonzero = 0;
    for &k in &INPUTS {
        let u = inst.real(k);
        let h = match k {
            vr::MACH | vr::Q => 1e-6 * u.abs(),
            _ => 1e-7,
        };
        let mut exact = vec![0.0; outputs.len()];
        let seed = [1.0];
        // SAFETY: arrays of the stated lengths.
        let s = unsafe {
            (api.get_directional_derivative)(
                inst.c,
                outputs.as_ptr(),
                outputs.len(),
                &k,
                1,
                seed.as_ptr(),
                exact.as_mut_ptr(),
            )
        };
        assert_eq!(s, OK, "{:?}", inst.log.messages());
        let at = |x: f64| {
            assert_eq!(inst.set_real(&[k], &[x]), OK, "{:?}", inst.log.messages());
            let (s, y) = inst.get_real(&outputs);
            assert_eq!(s, OK);
            y
        };
        let (plus, minus) = (at(u + h), at(u - h));
        let y0 = at(u);
        for (i, &o) in outputs.iter().enumerate() {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            let name = INFO.variable(o).unwrap().name;
            // an exact derivative at the round-off of the output's own scale is a zero one
            // (a sum of products that cancels analytically, e.g. C_N in q at rest)
            if exact[i].abs() <= 1e-14 * y0[i].abs() / h {
                assert!(
                    fd.abs() <= 1e-12 * y0[i].abs().max(1.0) / h,
                    "{label}: d {name}/d {k}: exact 0, central difference {fd}"
                );
                continue;
            }
            // 1e-6 of the derivative, plus the round-off of the central difference,
            // ~ε|y|/h = 2e-10 |y|/|u| (u in rad for the angles): allowed 1e-9 |y|/|u|
            // (C_A in q: constant but for 1e-21 of C_A/q, its difference quotient 1e-10);
            // the hinge moment M_y + x_h F_z and C_H cancel: their round-off is that of the
            // largest coefficient (C_M, C_N) scaled to them
            let coefficients = [vr::CN, vr::CA, vr::CM, vr::CL, vr::CD, vr::CH];
            let largest = outputs
                .iter()
                .zip(&y0)
                .filter(|(o, _)| coefficients.contains(o))
                .fold(0.0f64, |a, (_, y)| a.max(y.abs()));
            let ch = y0[outputs.iter().position(|&o| o == vr::CH).unwrap()];
            let magnitude = if coefficients.contains(&o) {
                largest
            } else if o == vr::HINGE_MOMENT {
                y0[i].abs() * largest / ch.abs()
            } else {
                y0[i].abs()
            };
            let natural = magnitude
                / if matches!(k, vr::MACH | vr::Q) {
                    u.abs()
                } else {
                    1.0
                };
            let diff = (exact[i] - fd).abs();
            let err = diff / exact[i].abs();
            if exact[i].abs() >= 1e-6 * natural {
                nonzero += 1;
                worst = worst.max(err);
            }
            assert!(
                diff <= 1e-6 * exact[i].abs() + 1e-9 * natural,
                "{label}: d {name}/d {}: exact {} vs central difference {fd} ({err:.2e})",
                INFO.variable(k).unwrap().name,
                exact[i]
            );
        }
    }
    eprintln!(
        "{label}: {} outputs x 4 inputs, {nonzero} derivatives above 1e-6 |y|/|u|, worst \
         relative error against central differences {worst:.2e}",
        outputs.len()
    );
    worst
}

fn started(spindle: bool) -> Instance {
    let inst = Instance::new("derivatives");
    assert_eq!(inst.setup(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    if spindle {
        assert_eq!(inst.set_integer(&[vr::MOUNT_KIND], &[2]), OK);
    }
    assert_eq!(
        inst.set_real(&[vr::Q, vr::ALPHA], &[60e3, 2f64.to_radians()]),
        OK
    );
    assert_eq!(inst.exit_init(), OK, "{:?}", inst.log.messages());
    // a disturbance, so that velocities, accelerations and lag states are not zero
    assert_eq!(inst.set_real(&[vr::ALPHA], &[2.5f64.to_radians()]), OK);
    let (mut t, h) = (0.0, 1e-3);
    for _ in 0..5 {
        assert_eq!(inst.do_step(t, h), OK);
        t += h;
    }
    inst
}

#[test]
fn clamped_fin_against_central_differences() {
    check(&started(false), "clamped");
}

#[test]
fn spindle_fin_against_central_differences() {
    check(&started(true), "spindle");
}

/// Known and unknown must be a Real input and a Real output.
#[test]
fn knowns_and_unknowns_are_checked() {
    let inst = started(false);
    let api = &common::fmu().api;
    let mut out = [0.0];
    // SAFETY: arrays of one element.
    let s = unsafe {
        (api.get_directional_derivative)(
            inst.c,
            &vr::MACH,
            1,
            &vr::CN,
            1,
            [1.0].as_ptr(),
            out.as_mut_ptr(),
        )
    };
    assert_eq!(s, common::ERROR);
    assert!(
        inst.log
            .has(&["known value reference", "CN", "not a Real input"]),
        "{:?}",
        inst.log.messages()
    );
}
