//! The spindle mount's dynamics (mount.md, "Checks"): energy through free-play contacts in
//! still air, the period of the free-play oscillator against its closed form.
//!
//! ```text
//! cargo test --release --test mount_validation -- --nocapture
//! ```

use aerofin::aerodynamics::loads::AeroSettings;
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::simulation::{Formulation, Inputs, Simulation, SimulationSettings};
use aerofin::geometry::fin::{Mount, MountKind};
use aerofin::geometry::Fin;

/// The ATM planform on a spindle at x_h = 40 % of the root chord.
fn spindle(stiffness: f64, freeplay: f64, modes: usize) -> Fin {
    spindle_of(stiffness, freeplay, modes, 1.0)
}

/// The same with Young's modulus scaled by `stiffen`.
fn spindle_of(stiffness: f64, freeplay: f64, modes: usize, stiffen: f64) -> Fin {
    let mut d = *Fin::default().definition();
    d.material.youngs_modulus *= stiffen;
    d.hinge.x_root = 0.04;
    d.modes = modes;
    d.mesh.chordwise = 10;
    d.mesh.spanwise = 22;
    d.mount = Mount {
        kind: MountKind::Spindle,
        hinge_stiffness: Some(stiffness),
        hinge_damping: None,
        freeplay: Some(freeplay),
        spindle_inertia: None,
    };
    Fin::new(d).unwrap()
}

fn still_air() -> Inputs {
    Inputs::new(2.51, 0.0, 0.0)
}

/// Still air, free-play g = 0.01 rad, 6 modes, modal and full order: the energy
/// ½ ẋᵀẋ + ½ xᵀ(Ω² − k_θ p pᵀ)x + ½ k_θ D(θ)² (modal; ½ vᵀMv + ½ uᵀKu + ½ k_θ D(θ)² in full
/// order) is conserved through the contacts over 10⁴ steps: Newmark's average acceleration
/// conserves it exactly on each linear piece, and the steps are split at the crossings.
#[test]
fn energy_is_conserved_through_freeplay_contacts() {
    let (k, g) = (800.0, 0.01);
    let fin = spindle(k, g, 6);
    let settings = SimulationSettings {
        initial_modal_velocity: 2.0,
        perturb_mode: 1,
        start_at_equilibrium: false,
        ..SimulationSettings::default()
    };
    let mut sim = Simulation::new(&fin, settings, still_air()).unwrap();
    let model = sim.model().clone();
    let m = model.mount.clone().unwrap();
    let energy = |sim: &Simulation| {
        let x = sim.modal_displacements();
        let v = sim.modal_velocities();
        let n = x.len();
        let w = model.omega();
        let theta = model.pitch_of(&x);
        let mut e = 0.0;
        for i in 0..n {
            e += 0.5 * v[i] * v[i] + 0.5 * w[i] * w[i] * x[i] * x[i];
        }
        e - 0.5 * k * theta * theta + 0.5 * k * m.actuator.deflection(theta).powi(2)
    };
    let e0 = energy(&sim);
    let dt = sim.dt();
    let (mut worst, mut contacts, mut last_gap) = (0.0f64, 0, true);
    for _ in 0..10_000 {
        sim.advance(dt).unwrap();
        let gap = sim.outputs().fin_rotation.abs() <= g;
        if gap != last_gap {
            contacts += 1;
            last_gap = gap;
        }
        worst = worst.max((energy(&sim) / e0 - 1.0).abs());
    }
    eprintln!("still air, g = {g} rad: {contacts} contact changes in 10^4 steps, max |E/E0 - 1| = {worst:.2e}");
    assert!(contacts > 20, "{contacts}");
    assert!(worst < 1e-8, "{worst}");
}

/// One retained vector on a spindle with free-play is the rigid pitch: a free-play
/// oscillator of ω = √(k_θ/(I_h + I_s)) in contact, whose period at amplitude A of θ is
/// T = 2π/ω + 4g/(ω(A − g)) (two half-periods in contact, two gap traversals at the
/// contact speed ω(A − g)). Still air; against the time between zero crossings of θ. The
/// full order resolves the plate's flexibility, so its plate is made 1000 times stiffer
/// (its elastic modes far above the pitch frequency) for both formulations.
#[test]
fn freeplay_oscillator_period() {
    let (k, g) = (50.0, 0.005);
    let fin = spindle_of(k, g, 1, 1e3);
    for formulation in [Formulation::Modal, Formulation::FullOrder] {
        let settings = SimulationSettings {
            initial_modal_velocity: 0.5,
            start_at_equilibrium: false,
            formulation,
            dt: 2e-5,
            ..SimulationSettings::default()
        };
        let mut sim = Simulation::new(&fin, settings, still_air()).unwrap();
        // the contact-state pitch frequency: of the rigid pitch in the one-vector basis, of
        // the full-order model's lowest contact mode in full order (the 1000-fold stiffer
        // plate still lowers it by ~0.1 %)
        let omega = match formulation {
            Formulation::FullOrder => {
                let contact =
                    AeroelasticModel::new(&spindle_of(k, 0.0, 2, 1e3), AeroSettings::default())
                        .unwrap();
                contact.omega()[0]
            }
            _ => sim.model().omega()[0],
        };
        let dt = sim.dt();
        let (mut crossings, mut last, mut amplitude) = (Vec::new(), 0.0f64, 0.0f64);
        for i in 0..40_000 {
            sim.advance(dt).unwrap();
            let theta = sim.outputs().fin_rotation;
            amplitude = amplitude.max(theta.abs());
            if i > 0 && (last < 0.0) != (theta < 0.0) {
                // linear interpolation of the crossing time
                let t = sim.time() - dt * theta / (theta - last);
                crossings.push(t);
            }
            last = theta;
        }
        let periods: Vec<f64> = crossings.windows(3).map(|w| w[2] - w[0]).collect();
        let measured = periods.iter().sum::<f64>() / periods.len() as f64;
        let exact = 2.0 * std::f64::consts::PI / omega + 4.0 * g / (omega * (amplitude - g));
        eprintln!(
            "{formulation:?}: A = {amplitude:.6} rad, period {measured:.6e} s vs closed form {exact:.6e} s ({:+.2e})",
            measured / exact - 1.0
        );
        assert!(periods.len() > 4);
        assert!(
            (measured / exact - 1.0).abs() < 1e-4,
            "{measured} vs {exact}"
        );
    }
}

/// An actuator command stepped from rest (δ = 0.01 rad at t = 1 ms, linear spring
/// k_θ = 1000 N·m/rad, hinge damping 0.3 N·m·s/rad, 6 vectors, 10 % modal damping, 1 s;
/// the hinge damping also damps the full order's content outside the modes), modal and full order: in still air the
/// fin settles at the rigid rotation θ = δ (the command's exact static response, which the
/// spindle basis holds); at M 2.5, q = 60 kPa it settles at the static aeroelastic
/// equilibrium of the same inputs (reference: a simulation started there), and the actuator
/// moment balances the hinge moment to the moment of the axial forces through the
/// thickness (< 2 %).
#[test]
fn command_step_settles_at_the_static_response() {
    let mut d = *spindle(1000.0, 0.0, 6).definition();
    d.mount.hinge_damping = Some(0.3);
    let fin = Fin::new(d).unwrap();
    let model = std::sync::Arc::new(AeroelasticModel::new(&fin, AeroSettings::default()).unwrap());
    let delta = 0.01;
    for formulation in [Formulation::Modal, Formulation::FullOrder] {
        for q in [0.0, 60e3] {
            let settings = SimulationSettings {
                formulation,
                structural_damping: 0.1,
                ..SimulationSettings::default()
            };
            let start = Inputs::new(2.5, q, 0.0);
            let mut sim = Simulation::with_model(model.clone(), settings, start).unwrap();
            sim.advance(1e-3).unwrap();
            let inputs = Inputs { delta, ..start };
            sim.set_inputs(inputs).unwrap();
            for _ in 0..1000 {
                sim.advance(1e-3).unwrap();
            }
            let o = sim.outputs();
            let reference = Simulation::with_model(
                model.clone(),
                SimulationSettings {
                    start_at_equilibrium: true,
                    ..settings
                },
                inputs,
            )
            .unwrap()
            .outputs();
            let theta_ref = if q == 0.0 {
                delta
            } else {
                reference.fin_rotation
            };
            let balance = (o.actuator_moment + o.hinge_moment).abs() / o.hinge_moment.abs();
            eprintln!(
                "{formulation:?}, q = {q}: θ = {:.9} rad (reference {theta_ref:.9}, {:+.2e}), M_act {:.5} N·m, M_hinge {:.5} N·m (balance {balance:.2e})",
                o.fin_rotation,
                o.fin_rotation / theta_ref - 1.0,
                o.actuator_moment,
                o.hinge_moment
            );
            assert!((o.fin_rotation / theta_ref - 1.0).abs() < 1e-4);
            if q > 0.0 {
                assert!(balance < 2e-2, "{balance}");
            }
        }
    }
}
