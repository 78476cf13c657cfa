//! The FMU's outputs in flight, when Mach, q, incidence and the fin command move at every
//! step (`cargo test --release --test flight -- --nocapture`):
//!
//! * the tracked flutter outputs against a full search at 200 points of random trajectories
//!   across the envelope (Mach 1.3–4, α 0–5°, q 10–150 kPa; the ATM wing clamped and the
//!   3 mm ATM fin on the spindle);
//! * the ZW margin and the smallest damping ratio (expanded about their stability point)
//!   against a fresh linearisation at the same points;
//! * the loads along a slow Mach ramp are continuous (the correction interpolated between
//!   Mach stations, not rebuilt): the largest step-to-step change of C_N against its median;
//!   q_F, the ZW margin and the damping read after every step.

use aerofin::aerodynamics::gas::free_stream::highest_dynamic_pressure;
use aerofin::coupling::simulation::{Inputs, Simulation, SimulationSettings};
use aerofin::geometry::fin::{Fin, FinDefinition, Mount, MountKind};

/// The ATM wing clamped, or with a 3 mm section on the spindle (k_θ 800 N·m/rad).
fn fin(spindle: bool) -> Fin {
    let mut d = FinDefinition::default();
    if spindle {
        d.section.thickness = 0.003;
        d.mount = Mount {
            kind: MountKind::Spindle,
            hinge_stiffness: Some(800.0),
            hinge_damping: None,
            freeplay: None,
            spindle_inertia: None,
        };
    }
    Fin::new(d).unwrap()
}

/// A small deterministic generator (SplitMix64) for the trajectories.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// Tracked q_F against a full search at the same inputs (the correction in use): 4
/// trajectories of 50 points, each point a random step from the last (Mach +0.01 drift
/// ±0.03, α ±0.4°, q ±8 kPa), so that the tracker both tracks and, past its anchor radius,
/// searches again.
#[test]
fn tracked_flutter_point_against_full_searches() {
    let mut rng = Rng(0x5EED_F1A7);
    let (mut worst, mut points, mut changed_mode) = (0.0f64, 0, 0);
    // ZW margin and smallest damping ratio: largest error of the expansion and of the
    // point's own (held) values against a fresh linearisation
    let (mut zw_expanded, mut zw_held, mut damping_expanded, mut damping_held) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (trajectory, spindle) in [false, true, false, true].into_iter().enumerate() {
        let mut mach = rng.uniform(1.3, 4.0);
        let mut alpha = rng.uniform(0.0, 5.0f64.to_radians());
        let mut q = rng.uniform(10e3, 150e3).min(highest_dynamic_pressure(mach));
        let mut sim = Simulation::new(
            &fin(spindle),
            SimulationSettings::default(),
            Inputs::new(mach, q, alpha),
        )
        .unwrap();
        // a drift of 0.01 per point towards the far end of the Mach range, and noise
        let drift = if mach < 2.65 { 0.01 } else { -0.01 };
        let mut done = 0;
        while done < 50 {
            let m = (mach + drift + rng.uniform(-0.03, 0.03)).clamp(1.3, 4.0);
            let a = (alpha + rng.uniform(-0.4, 0.4).to_radians()).clamp(0.0, 5f64.to_radians());
            let qq =
                (q + rng.uniform(-8e3, 8e3)).clamp(10e3, 150e3f64.min(highest_dynamic_pressure(m)));
            if sim.set_inputs(Inputs::new(m, qq, a)).is_err() {
                // out of the method's envelope there (detached shock): another step
                continue;
            }
            (mach, alpha, q) = (m, a, qq);
            let tracked = sim.flutter_outputs().unwrap();
            let full = sim.full_flutter_search().unwrap();
            let (zw, damping) = sim.linearised_stability().unwrap();
            let point = sim.stability_point().unwrap();
            zw_expanded = zw_expanded.max((tracked.zw_margin - zw).abs());
            zw_held = zw_held.max((point.zw - zw).abs());
            damping_expanded = damping_expanded.max((tracked.min_damping_ratio - damping).abs());
            damping_held = damping_held.max((point.damping - damping).abs());
            done += 1;
            points += 1;
            match (tracked.q_flutter, full.q_flutter) {
                (qt, Some(qf)) if qt > 0.0 => {
                    let e = (qt / qf - 1.0).abs();
                    worst = worst.max(e);
                    let df = tracked.frequency_hz - full.frequency_hz.unwrap();
                    if df.abs() > 0.05 * full.frequency_hz.unwrap() {
                        changed_mode += 1;
                    }
                    assert!(
                        e <= 1e-3,
                        "trajectory {trajectory}, M {m:.4}, alpha {:.3} deg: tracked q_F {qt} vs {qf} Pa",
                        a.to_degrees()
                    );
                }
                (qt, None) => assert_eq!(qt, 0.0, "no flutter in range, tracked {qt}"),
                (qt, Some(qf)) => panic!("tracked {qt} against a full search's {qf} Pa"),
            }
        }
        let (searches, trackings) = sim.flutter_work();
        println!(
            "trajectory {trajectory} ({}): {searches} full searches, {trackings} trackings for 50 points",
            if spindle { "spindle" } else { "clamped" }
        );
    }
    println!(
        "{points} points: largest |q_F tracked / q_F searched - 1| = {worst:.3e}; \
         {changed_mode} with another critical frequency"
    );
    println!(
        "against a fresh linearisation: ZW margin largest |error| expanded {zw_expanded:.3e}, \
         held {zw_held:.3e}; smallest damping ratio expanded {damping_expanded:.3e}, held \
         {damping_held:.3e}"
    );
    assert!(
        zw_expanded <= 0.25 * zw_held && damping_expanded <= 0.25 * damping_held,
        "the expansion is not a quarter of the held values' error"
    );
}

/// Along a slow Mach ramp (0.1 per second from M 2.2, α 1° held, the 3 mm spindle fin,
/// 2 % structural damping, 1 ms steps over 0.6 s) the correction is interpolated between its
/// stations at every step: the largest step-to-step change of C_N stays within 2× the
/// median one (a rebuild of the correction at every 0.01 of Mach made it 4.9×). The flutter
/// outputs are read after every step: q_F is continuous too, and the ZW margin and the
/// smallest damping ratio (expanded about their last linearisation) are within half the
/// error that holding a linearisation's values had.
#[test]
fn loads_are_continuous_along_a_mach_ramp() {
    let settings = SimulationSettings {
        structural_damping: 0.02,
        ..SimulationSettings::default()
    };
    let alpha = 1f64.to_radians();
    let mut sim = Simulation::new(&fin(true), settings, Inputs::new(2.2, 50e3, alpha)).unwrap();
    let mut series: [Vec<f64>; 4] = Default::default();
    // a fresh linearisation's ZW margin and smallest damping ratio at every step
    let mut fresh: [Vec<f64>; 2] = Default::default();
    for s in 1..=600 {
        let t = s as f64 * 1e-3;
        sim.set_inputs(Inputs::new(2.2 + 0.1 * t, 50e3, alpha))
            .unwrap();
        sim.advance(1e-3).unwrap();
        let f = sim.flutter_outputs().unwrap();
        let (zw, damping) = sim.linearised_stability().unwrap();
        fresh[0].push(zw);
        fresh[1].push(damping);
        for (v, x) in series.iter_mut().zip([
            sim.outputs().coefficients.cn,
            f.q_flutter,
            f.zw_margin,
            f.min_damping_ratio,
        ]) {
            v.push(x);
        }
    }
    // largest / median step-to-step change of each output
    let ratio = |v: &[f64]| {
        let mut steps: Vec<f64> = v.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
        steps.sort_by(f64::total_cmp);
        (steps[steps.len() / 2], steps[steps.len() - 1])
    };
    let (median, largest) = ratio(&series[1]);
    println!(
        "q_F {:.6e} -> {:.6e}: largest step change {largest:.3e} = {:.2} x the median {median:.3e}",
        series[1][0],
        series[1][599],
        largest / median
    );
    assert!(largest <= 2.0 * median, "q_F: {largest} vs median {median}");
    // The ZW margin and the smallest damping ratio against a fresh linearisation at every
    // step, and against what holding a linearisation's values did (recomputed at every 0.01
    // of Mach): the expansion's error and its hand-over steps are second order.
    for (k, name) in ["ZW margin", "smallest damping ratio"].iter().enumerate() {
        let (v, exact) = (&series[2 + k], &fresh[k]);
        let mut held = Vec::with_capacity(exact.len());
        let mut last = (f64::NEG_INFINITY, 0.0);
        for (s, &e) in exact.iter().enumerate() {
            let mach = 2.2 + 0.1 * (s + 1) as f64 * 1e-3;
            if (mach - last.0).abs() > 0.01 {
                last = (mach, e);
            }
            held.push(last.1);
        }
        let error = |w: &[f64]| {
            w.iter()
                .zip(exact)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        let (_, largest) = ratio(v);
        let (_, largest_held) = ratio(&held);
        let (_, largest_exact) = ratio(exact);
        println!(
            "{name} {:.6e} -> {:.6e}: largest step change {largest:.3e} (held {largest_held:.3e}, \
             a fresh linearisation's {largest_exact:.3e}); largest |error| {:.3e} (held {:.3e})",
            v[0],
            v[599],
            error(v),
            error(&held)
        );
        assert!(error(v) <= 0.5 * error(&held), "{name}");
    }
    let cn = &series[0];
    let (median, largest) = ratio(cn);
    println!(
        "C_N {:.6e} -> {:.6e}: largest step change {largest:.3e} = {:.2} x the median {median:.3e}",
        cn[0],
        cn[cn.len() - 1],
        largest / median
    );
    assert!(largest <= 2.0 * median, "{largest} vs median {median}");
}

/// The tracker is part of the state: written and read back (before any flutter read, after
/// a full search, after trackings) a simulation gives the same flutter outputs bit for bit
/// along the same inputs.
#[test]
fn restored_state_reproduces_the_tracked_flutter_outputs() {
    let inputs = |k: usize| {
        let t = k as f64 * 0.05;
        Inputs::new(2.3 + 0.2 * t, 50e3 + 2e4 * t, (0.5 + 1.5 * t).to_radians())
    };
    let mut sim = Simulation::new(&fin(false), SimulationSettings::default(), inputs(0)).unwrap();
    for read_from in [0, 1, 3] {
        let mut a = sim.clone();
        for k in 0..read_from {
            a.set_inputs(inputs(k)).unwrap();
            a.flutter_outputs().unwrap();
        }
        let mut state = Vec::new();
        a.write_state(&mut state);
        let mut b = sim.clone();
        b.read_state(&state).unwrap();
        for k in read_from..read_from + 4 {
            a.set_inputs(inputs(k)).unwrap();
            b.set_inputs(inputs(k)).unwrap();
            let (fa, fb) = (a.flutter_outputs().unwrap(), b.flutter_outputs().unwrap());
            assert_eq!(
                fa.q_flutter.to_bits(),
                fb.q_flutter.to_bits(),
                "read from {read_from}, {k}"
            );
            assert_eq!(fa.frequency_hz.to_bits(), fb.frequency_hz.to_bits());
            assert_eq!(fa.zw_margin.to_bits(), fb.zw_margin.to_bits());
        }
        assert_eq!(a.flutter_work(), b.flutter_work());
    }
    sim.flutter_outputs().unwrap();
}
