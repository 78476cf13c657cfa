//! Free-play limit cycles (docs/freeplay.md): the FMU's `lco_amplitude` (the code path of
//! [`Simulation::flutter_outputs`]) against the CLI's describing-function analysis at the
//! same condition; the shooting orbit against the marched cycle, its homogeneity in the
//! gap and its energy balance over one period. (Integration tests: each orbit takes
//! ~15 s, too long for the unit-test tier.)
//!
//! ```text
//! cargo test --release --test freeplay -- --nocapture
//! ```

use aerofin::aerodynamics::loads::AeroSettings;
use aerofin::coupling::loads::correction::ModalCorrection;
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::simulation::{Inputs, Simulation, SimulationSettings};
use aerofin::coupling::stability::lco::{LcoParams, LcoSolver};
use aerofin::coupling::stability::shooting::{
    PeriodicOrbit, Seed, Segments, Shooting, ShootingParams,
};
use aerofin::geometry::Fin;
use nalgebra::Complex;
use std::sync::Arc;

const Q: f64 = 53_622.0;
const MACH: f64 = 2.51;

/// `examples/fins/atm_spindle.json` with free-play `freeplay` \[rad\].
fn spindle_fin(freeplay: f64) -> Fin {
    let text = include_str!("../examples/fins/atm_spindle.json")
        .replace("\"freeplay\": 0.005", &format!("\"freeplay\": {freeplay}"));
    Fin::from_json(&text).unwrap()
}

/// The orbit at M 2.51, α 0, 53.6 kPa, and its solver's energy balance.
fn orbit(
    model: &AeroelasticModel,
    structural_damping: f64,
) -> (
    PeriodicOrbit,
    aerofin::coupling::stability::shooting::CycleEnergy,
) {
    let correction = ModalCorrection::for_model(model, MACH, None).unwrap();
    let params = ShootingParams {
        structural_damping,
        ..ShootingParams::default()
    };
    let solver = Shooting::new(model, MACH, 0.0, correction.as_ref(), params).unwrap();
    let o = solver.orbit_at(Q, Seed::March).unwrap();
    let e = solver.energy_balance(&o).unwrap();
    (o, e)
}

/// The ATM spindle fin of `examples/fins/atm_spindle.json` at M 2.51, α 0, q 53.6 kPa:
/// the FMU's `lco_amplitude` equals the CLI's largest stable describing-function cycle to
/// 1e−9 (the FMU interpolates its lifting-surface correction between Mach stations, whose
/// station 0 is the CLI's plain correction at the start Mach).
#[test]
fn fmu_lco_amplitude_is_the_cli_describing_function() {
    let fin = Fin::from_json(include_str!("../examples/fins/atm_spindle.json")).unwrap();
    let model = Arc::new(AeroelasticModel::new(&fin, AeroSettings::default()).unwrap());
    let (mach, q) = (2.51, 53_622.0);
    let mut sim = Simulation::with_model(
        model.clone(),
        SimulationSettings::default(),
        Inputs::new(mach, q, 0.0),
    )
    .unwrap();
    let fmu = sim.flutter_outputs().unwrap().lco_amplitude;
    let correction = ModalCorrection::for_model(&model, mach, None).unwrap();
    let cycles = LcoSolver::new(&model, mach, 0.0, correction.as_ref(), LcoParams::default())
        .unwrap()
        .cycles_at(q)
        .unwrap();
    let cli = cycles
        .iter()
        .filter(|c| c.stable)
        .map(|c| c.amplitude)
        .fold(0.0, f64::max);
    eprintln!("lco_amplitude: FMU {fmu:.9e} rad, CLI {cli:.9e} rad");
    assert!(cli > 0.0);
    assert!((fmu - cli).abs() <= 1e-9 * cli, "{fmu} vs {cli}");
}

/// The orbit is the cycle `aerofin simulate` marches to (ATM spindle fin, g = 5 mrad,
/// 53.6 kPa): the amplitude within 1 % of the largest |θ| of the march over 3.5–4 s (the
/// shooting step is T/512 against the march's T/245), the period within 0.5 % of the
/// spacing of its upward zero crossings. From this start the modal march reaches either the
/// orbit itself (5.3149e−3 rad over 3.5–8 s, 0.07 % above it) or a slowly modulated motion
/// 0.3–0.6 % above it (5.329–5.341e−3 rad over 1.5–8 s), and round-off decides which: the
/// two came from Newton matrices whose damping part differed in the last bits (the march's
/// answer is the same to the coupling tolerance step by step). Hence 1 %, not the 0.1 % the
/// shooting's discretisation alone would allow. The
/// orbit closes (residual below the tolerance), the trivial Floquet multiplier is 1
/// within 2 %, the cycle is stable, and symmetric (max and −min of θ within 1 %).
#[test]
fn orbit_is_the_marched_cycle() {
    let fin = spindle_fin(0.005);
    let model = Arc::new(AeroelasticModel::new(&fin, AeroSettings::default()).unwrap());
    let (o, energy) = orbit(&model, 0.0);
    let settings = SimulationSettings {
        initial_modal_velocity: 5.0,
        ..SimulationSettings::default()
    };
    let mut sim =
        Simulation::with_model(model.clone(), settings, Inputs::new(MACH, Q, 0.0)).unwrap();
    let dt = sim.dt();
    let (mut largest, mut crossings, mut last) = (0.0f64, Vec::new(), 0.0);
    while sim.time() < 4.0 {
        sim.advance(dt).unwrap();
        let theta = sim.outputs().fin_rotation;
        if sim.time() >= 3.5 {
            largest = largest.max(theta.abs());
            if last < 0.0 && theta >= 0.0 {
                crossings.push(sim.time() - dt * theta / (theta - last));
            }
        }
        last = theta;
    }
    let marched_period =
        (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    eprintln!(
        "shooting: A = {:.6e} rad, T = {:.6e} s, |mu| {:.4?}, trivial {:.5}, {} iterations, {} integrations; march: A = {largest:.6e}, T = {marched_period:.6e}",
        o.amplitude,
        o.period,
        o.multipliers.iter().take(4).map(|m| m.norm()).collect::<Vec<_>>(),
        o.trivial_multiplier.norm(),
        o.iterations,
        o.integrations
    );
    assert!((o.amplitude / largest - 1.0).abs() < 1e-2);
    assert!((o.period / marched_period - 1.0).abs() < 5e-3);
    assert!(o.residual <= ShootingParams::default().tolerance);
    assert!((o.trivial_multiplier - Complex::new(1.0, 0.0)).norm() < 2e-2);
    assert!(o.stable);
    assert!((o.max_rotation / -o.min_rotation - 1.0).abs() < 1e-2);
    // no damping: the flow does no net work over the cycle, and the actuator's dead-zone
    // spring is conservative (docs/freeplay.md, "Energy")
    eprintln!("energy over one period, no damping: {energy:?}");
    assert!(energy.aerodynamic.abs() <= 1e-6 * energy.aerodynamic_exchanged);
    assert!(energy.actuator_spring.abs() <= 1e-4 * energy.aerodynamic_exchanged);
    assert!(energy.relative_residual.abs() <= 1e-4);
}

/// Multiple shooting solves the same discrete equations as single shooting: with 512
/// steps per period, 8 segments of 64 steps and 1 segment of 512 reach the same orbit of
/// the ATM spindle fin at 53.6 kPa (amplitude and period within 1e−6, both converged to
/// ‖r‖∞ ≤ 1e−8 ‖z‖∞), and the monodromy products agree (the largest non-trivial |μ|
/// within 1e−3: central differences of 8 segment maps against one period map).
#[test]
fn multiple_shooting_is_single_shootings_orbit() {
    let fin = spindle_fin(0.005);
    let model = AeroelasticModel::new(&fin, AeroSettings::default()).unwrap();
    let correction = ModalCorrection::for_model(&model, MACH, None).unwrap();
    let orbit_with = |segments: Segments| {
        let params = ShootingParams {
            segments,
            ..ShootingParams::default()
        };
        Shooting::new(&model, MACH, 0.0, correction.as_ref(), params)
            .unwrap()
            .orbit_at(Q, Seed::March)
            .unwrap()
    };
    let (single, multiple) = (
        orbit_with(Segments::Single),
        orbit_with(Segments::Multiple(8)),
    );
    let largest = |o: &PeriodicOrbit| o.multipliers.first().map_or(0.0, |m| m.norm());
    eprintln!(
        "single: A {:.8e} rad, T {:.8e} s, |mu| {:.5}, {} iterations; 8 segments: A {:.8e}, T {:.8e}, |mu| {:.5}, {} iterations",
        single.amplitude,
        single.period,
        largest(&single),
        single.iterations,
        multiple.amplitude,
        multiple.period,
        largest(&multiple),
        multiple.iterations
    );
    assert_eq!(single.steps_per_period, multiple.steps_per_period);
    assert_eq!((single.segments, multiple.segments), (1, 8));
    assert!((multiple.amplitude / single.amplitude - 1.0).abs() < 1e-6);
    assert!((multiple.period / single.period - 1.0).abs() < 1e-6);
    assert!((largest(&multiple) - largest(&single)).abs() < 1e-3);
    assert!(single.stable && multiple.stable);
}

/// Homogeneity: with δ = 0 and α = 0 the actuator's dead zone is positively homogeneous
/// (D(λe; λg) = λ D(e; g)), and the loads are linear to within their small
/// nonlinearity at these amplitudes, so the amplitude scales with g: A/g at g = 2.5 and
/// 10 mrad within 1 %.
#[test]
fn amplitude_is_proportional_to_the_freeplay() {
    let ratio = |g: f64| {
        let model = AeroelasticModel::new(&spindle_fin(g), AeroSettings::default()).unwrap();
        orbit(&model, 0.0).0.amplitude / g
    };
    let (small, large) = (ratio(0.0025), ratio(0.01));
    eprintln!("A/g: {small:.6} at 2.5 mrad, {large:.6} at 10 mrad");
    assert!((small / large - 1.0).abs() < 1e-2);
}

/// The energy balance of a damped cycle (ζ_s = 1 %, 53.6 kPa): over one period the flow's
/// net work equals what the structural damping dissipates (the actuator has no damping and
/// its spring does no net work), and the works balance the fin's energy change (0 on the
/// orbit) to 1e−4 of the energy the flow exchanges within the cycle. Independent of the
/// march: the loads are evaluated afresh at each step's end, the works summed by the
/// trapezoidal rule.
#[test]
fn damped_cycle_dissipates_the_aerodynamic_work() {
    let model = AeroelasticModel::new(&spindle_fin(0.005), AeroSettings::default()).unwrap();
    let (o, e) = orbit(&model, 0.01);
    eprintln!(
        "zeta 1 %: A = {:.6e} rad, T = {:.6e} s, stable {}; {e:?}",
        o.amplitude, o.period, o.stable
    );
    assert!(o.stable);
    assert!(e.aerodynamic > 0.0 && e.structural_damping < 0.0);
    assert!((e.aerodynamic + e.structural_damping).abs() <= 1e-3 * e.aerodynamic);
    assert!(e.energy_change.abs() <= 1e-6 * e.aerodynamic_exchanged);
    assert!(e.relative_residual.abs() <= 1e-4);
}
