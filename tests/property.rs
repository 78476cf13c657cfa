//! Property test over random fin definitions and flight conditions (issue 6, item 2):
//! whatever the definition, the settings and the flow, the safe API answers with either a
//! valid result — finite natural frequencies, mass, loads, coefficients, tip response and
//! modal coordinates, before and after time steps, and finite flutter outputs — or the
//! typed error ([`FinError`], [`FinFileError`], [`SimulationError`]); never a panic, never a
//! NaN or infinity in a result.
//!
//! The generator is a seeded SplitMix64, so a failure is reproducible: the message names
//! the case number and the seed. Each case draws a fin definition, solver settings and a
//! flight condition with every value inside its valid range, then makes 1 or 2 of them
//! invalid (the fin definition in half of the cases, the settings and the flight condition
//! in a quarter each) (NaN, ±Inf, zero, negative, too large, just past a
//! limit). A third of the fin definitions are also written as JSON, mutated (a dropped
//! key, an unknown key, a value of the wrong type, truncated text) and parsed back with
//! [`Fin::from_json`]. Meshes are small (≤ 10 × 10 elements, ≤ 6 modes) so that the
//! default run stays well under a minute in release; the flutter search runs in 1 valid
//! case of 6.
//!
//! At the end the test prints how many cases hit each rule (each validation rule of the
//! fin definition, the settings and the flow, each failure of the model build, the
//! equilibrium, the time step and the flutter search, and each kind of valid result), and
//! asserts that every validation rule of the fin definition and of the flow was hit.
//!
//! Run: `cargo test --release --test property -- --nocapture` (the rule counts are printed).
//! `AEROFIN_PROPERTY_CASES` and `AEROFIN_PROPERTY_SEED` override the case count (default
//! 4000) and the seed.

use aerofin::aerodynamics::gas::free_stream::FlowError;
use aerofin::aerodynamics::loads::AeroSettings;
use aerofin::aerodynamics::strip::piston_coefficients::CoefficientSet;
use aerofin::aerodynamics::strip::piston_theory::{PistonDownwash, PistonOrder};
use aerofin::aerodynamics::Aerodynamics;
use aerofin::coupling::marching::newmark::StepError;
use aerofin::coupling::simulation::{
    Formulation, Inputs, Outputs, Simulation, SimulationError, SimulationSettings,
};
use aerofin::geometry::fin::{FinDefinition, FinError};
use aerofin::geometry::Fin;
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The seed of the default run.
const DEFAULT_SEED: u64 = 0x6AE6_0F1A_2026_0006;

/// SplitMix64.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// A value that breaks a rule for a real field with valid range (lo, hi).
fn invalid_real(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    match rng.below(8) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => lo - (hi - lo).abs().max(1.0) * rng.range(0.0, 2.0) - f64::EPSILON,
        4 => hi + (hi - lo).abs().max(1.0) * rng.range(0.0, 2.0) + f64::EPSILON,
        5 => -lo.abs() - 1.0,
        6 => 0.0,
        _ => 1e300,
    }
}

/// Indices of the fields to break in this case: none with probability `p_valid`, else
/// one or two of the `n`.
fn broken(rng: &mut Rng, n: usize, p_valid: f64) -> Vec<usize> {
    if rng.chance(p_valid) {
        vec![]
    } else if rng.chance(0.5) {
        vec![rng.below(n)]
    } else {
        vec![rng.below(n), rng.below(n)]
    }
}

/// Number of fields of the fin definition the generator may break.
const FIN_FIELDS: usize = 14;

fn fin_definition(rng: &mut Rng) -> FinDefinition {
    let mut d = FinDefinition::default();
    let p = &mut d.planform;
    p.root_chord = rng.range(0.05, 0.3);
    p.tip_chord = p.root_chord * rng.range(0.3, 1.0);
    p.span = rng.range(0.05, 0.4);
    p.sweep_le = rng.range(-45.0, 70.0);
    let min_chord = p.root_chord.min(p.tip_chord);
    let s = &mut d.section;
    s.thickness = min_chord * rng.range(0.005, 0.08);
    s.le_bevel = if rng.chance(0.2) {
        0.0
    } else {
        min_chord * rng.range(0.02, 0.45)
    };
    s.te_bevel = if rng.chance(0.2) {
        0.0
    } else {
        min_chord * rng.range(0.02, 0.45)
    };
    let m = &mut d.material;
    m.youngs_modulus = rng.range(10e9, 200e9);
    m.poisson_ratio = rng.range(0.0, 0.45);
    m.density = rng.range(1000.0, 8000.0);
    d.mesh.chordwise = 3 + rng.below(8);
    d.mesh.spanwise = 2 + rng.below(9);
    d.modes = 1 + rng.below(6);
    d.hinge.x_root = d.planform.root_chord * rng.unit();
    for field in broken(rng, FIN_FIELDS, 0.5) {
        let d = &mut d;
        match field {
            0 => d.planform.root_chord = invalid_real(rng, 0.0, 1.0),
            1 => d.planform.tip_chord = invalid_real(rng, 0.0, 1.0),
            2 => d.planform.span = invalid_real(rng, 0.0, 1.0),
            3 => d.planform.sweep_le = invalid_real(rng, -80.0, 80.0),
            4 => {
                // Too thick (t/c > 0.1) or invalid.
                d.section.thickness = if rng.chance(0.5) {
                    0.11 * d.planform.root_chord.max(d.planform.tip_chord)
                } else {
                    invalid_real(rng, 0.0, 0.01)
                }
            }
            5 => {
                // Longer than half the smaller chord, or invalid.
                d.section.le_bevel = if rng.chance(0.5) {
                    0.5 * d.planform.root_chord
                } else {
                    invalid_real(rng, 0.0, 0.01)
                }
            }
            6 => d.section.te_bevel = 0.5 * d.planform.root_chord.max(d.planform.tip_chord),
            7 => d.material.youngs_modulus = invalid_real(rng, 0.0, 1e12),
            8 => d.material.poisson_ratio = invalid_real(rng, -1.0, 0.5),
            9 => d.material.density = invalid_real(rng, 0.0, 1e5),
            10 => d.mesh.chordwise = [0, 1, 2, 201, usize::MAX][rng.below(5)],
            11 => d.mesh.spanwise = [0, 1, 401, usize::MAX][rng.below(4)],
            12 => d.modes = [0, 17, usize::MAX][rng.below(3)],
            _ => d.hinge.x_root = invalid_real(rng, 0.0, d.planform.root_chord),
        }
    }
    d
}

/// Solver settings (valid, then 0–2 broken) for a model of `modes` modes.
fn settings(rng: &mut Rng, modes: usize) -> SimulationSettings {
    let mut s = SimulationSettings {
        formulation: [
            Formulation::Modal,
            Formulation::Modal,
            Formulation::FullOrder,
            Formulation::Linearised,
        ][rng.below(4)],
        aero: AeroSettings {
            piston_order: PistonOrder::from_number(1 + rng.below(3) as i64).unwrap(),
            coefficients: [
                CoefficientSet::VanDyke,
                CoefficientSet::Lighthill,
                CoefficientSet::Nastran,
                CoefficientSet::ShockCorrected,
            ][rng.below(4)],
            piston_downwash: if rng.chance(0.2) {
                PistonDownwash::SurfaceInclination
            } else {
                PistonDownwash::Motion
            },
            // the lifting-surface correction in a fifth of the cases (its build, ~0.1 s,
            // would dominate the run otherwise), on coarse boxes
            aerodynamics: if rng.chance(0.2) {
                Aerodynamics::LiftingSurface {
                    boxes: 8 + rng.below(9),
                    lags: rng.below(5),
                }
            } else {
                Aerodynamics::Strip
            },
        },
        structural_damping: rng.range(0.0, 0.05),
        dt: if rng.chance(0.8) {
            0.0
        } else {
            rng.range(1e-5, 1e-3)
        },
        start_at_equilibrium: rng.chance(0.7),
        static_temperature: rng.chance(0.3).then(|| rng.range(200.0, 300.0)),
        initial_modal_velocity: rng.range(-0.5, 0.5),
        perturb_mode: 1 + rng.below(modes.max(1)),
        ..SimulationSettings::default()
    };
    for field in broken(rng, 9, 0.75) {
        match field {
            0 => s.structural_damping = invalid_real(rng, 0.0, 1.0),
            1 => s.dt = invalid_real(rng, 0.0, 1.0).min(-1e-9),
            2 => s.coupling_tolerance = invalid_real(rng, 0.0, 1.0),
            3 => s.max_coupling_iterations = [0, 10_001][rng.below(2)],
            4 => s.initial_modal_velocity = [f64::NAN, f64::INFINITY][rng.below(2)],
            5 => s.perturb_mode = [0, modes + 1][rng.below(2)],
            6 => s.static_temperature = Some(invalid_real(rng, 0.0, 1000.0).min(0.0)),
            7 => {
                s.aero.aerodynamics = if rng.chance(0.5) {
                    Aerodynamics::LiftingSurface {
                        boxes: [0, 7, 401][rng.below(3)],
                        lags: 2,
                    }
                } else {
                    Aerodynamics::LiftingSurface {
                        boxes: 8,
                        lags: 5 + rng.below(3),
                    }
                }
            }
            _ => s.max_coupling_iterations = 1,
        }
    }
    s
}

fn inputs(rng: &mut Rng) -> Inputs {
    let mut i = Inputs {
        mach: rng.range(1.2, 5.0),
        q: rng.range(0.0, 150e3),
        alpha: rng.range(-5.0, 5.0).to_radians(),
        delta: 0.0,
    };
    if rng.chance(0.1) {
        i.q = 0.0;
    }
    for field in broken(rng, 3, 0.75) {
        match field {
            0 => i.mach = invalid_real(rng, 1.0, 10.0).min(1.0),
            1 => i.q = invalid_real(rng, 0.0, 1e6).min(-1e-9),
            _ => i.alpha = invalid_real(rng, -1.6, 1.6),
        }
    }
    i
}

/// A JSON text of `def`, possibly mutated.
fn json(rng: &mut Rng, def: &FinDefinition) -> String {
    let mut v = serde_json::to_value(def).unwrap();
    match rng.below(10) {
        0..=4 => {}
        5 => {
            // A dropped key: takes the default.
            let groups = ["planform", "section", "material", "mesh", "hinge"];
            let g = groups[rng.below(groups.len())];
            if let Some(obj) = v[g].as_object_mut() {
                if let Some(k) = obj.keys().next().cloned() {
                    obj.remove(&k);
                }
            }
        }
        6 => v["planform"]["wingspan"] = serde_json::json!(0.2),
        7 => v["material"]["density"] = serde_json::json!("heavy"),
        8 => v["modes"] = serde_json::json!(-3),
        _ => {
            let text = v.to_string();
            let cut = rng.below(text.len());
            return text[..cut].to_string();
        }
    }
    v.to_string()
}

/// Counts of the rules hit.
#[derive(Default)]
struct Tally(BTreeMap<String, usize>);

impl Tally {
    fn hit(&mut self, rule: impl Into<String>) {
        *self.0.entry(rule.into()).or_default() += 1;
    }
}

fn fin_rule(e: &FinError) -> String {
    match e {
        FinError::OutOfRange { key, .. } => format!("fin: {key} in range"),
        FinError::BevelTooLong { key, .. } => format!("fin: {key} < half the smaller chord"),
        FinError::TooThick { .. } => "fin: t/c <= 0.1".into(),
        FinError::ChordwiseTooCoarse { .. } => "fin: chordwise >= chord regions".into(),
        FinError::SpindleKeyMissing { key } => format!("fin: {key} required by a spindle"),
        FinError::SpindleKeyWithClamp { key, .. } => format!("fin: {key} only with a spindle"),
        FinError::Parse { .. } => "fin file: JSON syntax, type or unknown key".into(),
    }
}

fn simulation_rule(e: &SimulationError) -> String {
    match e {
        SimulationError::Flow(f) => match f {
            FlowError::Mach { .. } => "flow: Mach > 1".into(),
            FlowError::DynamicPressure { .. } => "flow: q >= 0".into(),
            FlowError::Incidence { .. } => "flow: |alpha| <= max".into(),
            FlowError::Temperature { .. } => "flow: temperature > 0".into(),
            FlowError::Atmosphere(_) => "flow: pressure within the atmosphere".into(),
        },
        SimulationError::Setting { name, .. } => format!("settings: {name}"),
        SimulationError::Modes(_) => "model: normal modes".into(),
        SimulationError::Equilibrium(_) => "model: static equilibrium / initial loads".into(),
        SimulationError::Step { error, .. } => match error {
            StepError::NotConverged { .. } => "step: coupling not converged".into(),
            StepError::Aerodynamics(_) => "step: out of the aerodynamic envelope".into(),
            StepError::NonFinite => "step: non-finite response".into(),
        },
        SimulationError::Stability(_) => "flutter: analysis failed".into(),
        SimulationError::Correction(_) => "model: lifting-surface correction".into(),
        SimulationError::Lco(_) => "flutter: limit-cycle analysis failed".into(),
        SimulationError::NonFiniteOutputs { .. } => "flow change: non-finite outputs".into(),
    }
}

fn assert_finite_outputs(o: &Outputs, what: &str) {
    assert!(o.is_finite(), "{what}: non-finite outputs {o:?}");
}

/// One case: every result finite or a typed error.
fn case(rng: &mut Rng, tally: &mut Tally) {
    let def = fin_definition(rng);
    let fin = if rng.chance(1.0 / 3.0) {
        let text = json(rng, &def);
        match Fin::from_json(&text) {
            Ok(fin) => {
                tally.hit("valid: fin file parsed");
                fin
            }
            Err(e) => {
                assert!(!e.to_string().is_empty());
                tally.hit(fin_rule(&e.error));
                return;
            }
        }
    } else {
        match Fin::new(def) {
            Ok(fin) => fin,
            Err(e) => {
                assert!(!e.to_string().is_empty());
                tally.hit(fin_rule(&e));
                return;
            }
        }
    };
    let s = settings(rng, fin.definition().modes);
    let inp = inputs(rng);
    let mut sim = match Simulation::new(&fin, s, inp) {
        Ok(sim) => sim,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            tally.hit(simulation_rule(&e));
            return;
        }
    };
    tally.hit("valid: model built");
    let model = sim.model().clone();
    let f = model.modes.frequencies_hz();
    assert!(
        f.iter().all(|x| x.is_finite() && *x > 0.0),
        "frequencies {f:?}"
    );
    assert!(model.structure.total_mass.is_finite() && model.structure.total_mass > 0.0);
    assert!(sim.dt().is_finite() && sim.dt() > 0.0);
    assert_finite_outputs(&sim.outputs(), "initial");
    let h = [1e-4, 1e-3, 5e-3][rng.below(3)];
    for _ in 0..10 {
        match sim.advance(h) {
            Ok(()) => assert_finite_outputs(&sim.outputs(), "after a step"),
            Err(e) => {
                tally.hit(simulation_rule(&e));
                // Transactional: the outputs are still those of a good point.
                assert_finite_outputs(&sim.outputs(), "after a failed step");
                return;
            }
        }
    }
    tally.hit("valid: 10 communication steps");
    // A change of flight condition: applied, or refused with a typed error.
    match sim.set_inputs(inputs(rng)) {
        Ok(()) => {
            tally.hit("valid: new flight condition");
            assert_finite_outputs(&sim.outputs(), "after set_inputs");
        }
        Err(e) => {
            tally.hit(simulation_rule(&e));
            assert_finite_outputs(&sim.outputs(), "after a refused set_inputs");
        }
    }
    if rng.chance(1.0 / 6.0) {
        match sim.flutter_outputs() {
            Ok(fo) => {
                tally.hit("valid: flutter outputs");
                let all = [
                    fo.margin,
                    fo.q_flutter,
                    fo.frequency_hz,
                    fo.zw_margin,
                    fo.min_damping_ratio,
                ];
                assert!(all.iter().all(|v| v.is_finite()), "flutter {fo:?}");
            }
            Err(e) => tally.hit(simulation_rule(&e)),
        }
    }
}

#[test]
fn random_fins_and_flight_conditions_give_results_or_typed_errors() {
    let cases: usize = std::env::var("AEROFIN_PROPERTY_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4000);
    let seed: u64 = std::env::var("AEROFIN_PROPERTY_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(DEFAULT_SEED);
    let started = std::time::Instant::now();
    let mut tally = Tally::default();
    for k in 0..cases {
        // Each case has its own stream, so a failing case replays on its own.
        let mut rng = Rng(seed ^ (k as u64).wrapping_mul(0xd1b5_4a32_d192_ed03));
        let r = catch_unwind(AssertUnwindSafe(|| case(&mut rng, &mut tally)));
        if let Err(p) = r {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("case {k} (seed {seed}) panicked: {msg}");
        }
    }
    println!(
        "{cases} cases in {:.1} s (seed {seed}); rules hit:",
        started.elapsed().as_secs_f64()
    );
    for (rule, n) in &tally.0 {
        println!("  {n:5}  {rule}");
    }
    if cases >= 4000 {
        let expected = [
            "fin: planform.root_chord in range",
            "fin: planform.tip_chord in range",
            "fin: planform.span in range",
            "fin: planform.sweep_le in range",
            "fin: section.thickness in range",
            "fin: section.le_bevel in range",
            "fin: section.le_bevel < half the smaller chord",
            "fin: section.te_bevel < half the smaller chord",
            "fin: t/c <= 0.1",
            "fin: material.youngs_modulus in range",
            "fin: material.poisson_ratio in range",
            "fin: material.density in range",
            "fin: mesh.chordwise in range",
            "fin: mesh.spanwise in range",
            "fin: modes in range",
            "fin: hinge.x_root in range",
            "fin file: JSON syntax, type or unknown key",
            "flow: Mach > 1",
            "flow: q >= 0",
            "flow: |alpha| <= max",
            "flow: temperature > 0",
            "settings: solver.structural_damping",
            "settings: solver.dt",
            "settings: solver.coupling_tolerance",
            "settings: solver.max_coupling_iterations",
            "settings: solver.initial_modal_velocity",
            "settings: solver.perturb_mode",
            "settings: solver.lifting_surface_boxes",
            "settings: solver.lag_terms",
            "valid: fin file parsed",
            "valid: model built",
            "valid: 10 communication steps",
            "valid: flutter outputs",
        ];
        for rule in expected {
            assert!(tally.0.contains_key(rule), "rule never exercised: {rule}");
        }
    }
}
