//! `aerofin lco`: free-play limit cycles of a spindle-mounted fin, by the describing function
//! or by shooting for the periodic orbit of the modal model (`--method`, docs/freeplay.md).

use crate::args::{check_mach, check_temperature, Common, ModelSettings, SweepRange};
use crate::output::{print, print_json};
use crate::plot::{self, color, Figure, Layer, Panel};
use aerofin::coupling::loads::correction::ModalCorrection;
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::stability::flutter::FlutterParams;
use aerofin::coupling::stability::lco::{lco_analysis, LcoParams, LcoSolver};
use aerofin::coupling::stability::shooting::{
    PeriodicOrbit, Seed, Segments, Shooting, ShootingError, ShootingParams,
};
use clap::{Args, ValueEnum};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Above this fraction of the contact state's linear flutter q the text output cautions
/// that the cycle depends on the modal basis: on the ATM spindle fin the default 6-vector
/// basis is within 2 % of the full order at 0.36 and 0.54 q_F and 15–25 % low at 0.89 and
/// 0.95 q_F (docs/freeplay.md, "The full-order reference depends on `modes`").
const NEAR_FLUTTER: f64 = 0.8;

/// How the limit cycles are found.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LcoMethod {
    /// One harmonic of the dead zone on the linearised loads (fast; within 2 % at a third
    /// of the flutter q, low by 10-25 % near it).
    DescribingFunction,
    /// The periodic orbit of the nonlinear modal equations by shooting, stability from the
    /// Floquet multipliers (the stable branch, seeded by a march and continued over q).
    #[default]
    Shooting,
}

/// `aerofin lco`.
#[derive(Args, Debug)]
pub struct LcoArgs {
    #[command(flatten)]
    pub common: Common,
    /// Free-stream Mach number (> 1).
    #[arg(long, value_name = "M")]
    pub mach: f64,
    /// Incidence α [deg].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub alpha: f64,
    /// The limit cycles at this one dynamic pressure [Pa] (instead of the branches over the
    /// q range).
    #[arg(long, value_name = "Q", conflicts_with_all = ["q_min", "q_max"])]
    pub q: Option<f64>,
    /// Static temperature T∞ [K] (default: the standard atmosphere at each P∞).
    #[arg(long, value_name = "K")]
    pub temperature: Option<f64>,
    /// Actuator command δ [deg].
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub delta: f64,
    #[command(flatten)]
    pub range: SweepRange,
    #[command(flatten)]
    pub model: ModelSettings,
    /// Amplitude samples of the describing function (geometric in A/g − 1 up to A/g = 100).
    #[arg(long, value_name = "N", default_value_t = 40, value_parser = clap::value_parser!(u32).range(2..=10_000))]
    pub samples: u32,
    /// The limit-cycle method. Shooting's branch is computed at the q points of the
    /// describing function's stable branch (below the linear flutter q).
    #[arg(long, value_enum, value_name = "METHOD", default_value_t = LcoMethod::Shooting)]
    pub method: LcoMethod,
    /// Shooting: fewest steps per period (the step is also at most the march's Δt).
    #[arg(long, value_name = "N", default_value_t = 512, value_parser = clap::value_parser!(u32).range(8..=100_000))]
    pub steps_per_period: u32,
    /// Shooting: segments of a period of the multiple shooting tried where single shooting
    /// fails (1: single shooting only).
    #[arg(long, value_name = "M", default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub segments: u32,
    /// Shooting: marching time from the disturbed equilibrium before the seed is taken [s].
    #[arg(long, value_name = "S", default_value_t = 2.5)]
    pub settle: f64,
    /// Shooting: initial velocity of mode 1 of the seed march [1/s] (as `aerofin simulate
    /// --perturb-velocity`).
    #[arg(
        long,
        value_name = "V",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    pub perturb_velocity: f64,
    /// Limit-cycle amplitude against q (a colour per branch and stability) as PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

#[derive(Serialize)]
struct Branch {
    q: Vec<f64>,
    amplitude_rad: Vec<f64>,
    stable: Vec<bool>,
    /// Shooting: the period [s], the largest non-trivial Floquet multiplier modulus, and
    /// the wall time of each point [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    period_s: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    floquet_max_abs: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    seconds: Option<Vec<f64>>,
    /// Shooting: where Newton started at each point: "continuation" (from the last orbit)
    /// or "march".
    #[serde(skip_serializing_if = "Option::is_none")]
    seed: Option<Vec<&'static str>>,
}

/// One periodic orbit of `--method shooting`.
#[derive(Serialize)]
struct Orbit {
    q: f64,
    amplitude_rad: f64,
    max_rotation_rad: f64,
    min_rotation_rad: f64,
    period_s: f64,
    stable: bool,
    /// Non-trivial Floquet multipliers (re, im), by decreasing modulus.
    floquet_multipliers: Vec<[f64; 2]>,
    /// The multiplier taken as the trivial one (1 in exact arithmetic).
    trivial_multiplier: [f64; 2],
    newton_iterations: usize,
    residual: f64,
    period_integrations: usize,
    steps_per_period: usize,
    /// Shooting segments of the solve that converged (1: single shooting).
    segments: usize,
    seconds: f64,
    /// With --q: the works over one period (docs/freeplay.md, "Energy").
    #[serde(skip_serializing_if = "Option::is_none")]
    energy: Option<Energy>,
}

/// The energy balance of an orbit over one period [modal units: J per unit modal mass].
#[derive(Serialize)]
struct Energy {
    aerodynamic_work: f64,
    aerodynamic_exchanged: f64,
    actuator_work: f64,
    actuator_spring_work: f64,
    structural_damping_work: f64,
    energy_change: f64,
    relative_residual: f64,
}

impl Orbit {
    fn of(o: &PeriodicOrbit, seconds: f64) -> Self {
        Self {
            q: o.q,
            amplitude_rad: o.amplitude,
            max_rotation_rad: o.max_rotation,
            min_rotation_rad: o.min_rotation,
            period_s: o.period,
            stable: o.stable,
            floquet_multipliers: o.multipliers.iter().map(|m| [m.re, m.im]).collect(),
            trivial_multiplier: [o.trivial_multiplier.re, o.trivial_multiplier.im],
            newton_iterations: o.iterations,
            residual: o.residual,
            period_integrations: o.integrations,
            steps_per_period: o.steps_per_period,
            segments: o.segments,
            seconds,
            energy: None,
        }
    }
}

#[derive(Serialize)]
struct LcoReport {
    method: String,
    mach: f64,
    alpha_deg: f64,
    freeplay_rad: f64,
    /// The linear flutter q of the contact state [Pa] (null: none in the range).
    q_flutter: Option<f64>,
    branches: Vec<Branch>,
    /// With --q: the amplitudes there, stable first.
    #[serde(skip_serializing_if = "Option::is_none")]
    q: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    lco_amplitude_rad: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stable: Option<Vec<bool>>,
    /// Shooting with --q: the orbit.
    #[serde(skip_serializing_if = "Option::is_none")]
    orbit: Option<Orbit>,
    /// Shooting: the q points without an orbit, and why.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    failures: Vec<(f64, String)>,
    /// Above [`NEAR_FLUTTER`] q_F: why the amplitude needs a check.
    #[serde(skip_serializing_if = "Option::is_none")]
    caution: Option<String>,
    /// Wall time of the whole analysis [s].
    seconds: f64,
}

/// The caution above [`NEAR_FLUTTER`] of the linear flutter q, at the highest q analysed.
fn near_flutter_caution(report: &LcoReport) -> Option<String> {
    let q = report.q.or_else(|| {
        report
            .branches
            .iter()
            .flat_map(|b| b.q.iter().copied())
            .reduce(f64::max)
    })?;
    let q_f = report.q_flutter?;
    (q > NEAR_FLUTTER * q_f).then(|| {
        format!(
            "q = {:.2} q_F; near the flutter q the cycle depends on the modal basis and on dt (a 6-vector basis can be 15-25 % low): check with \"modes\": 16 and --formulation full-order (docs/freeplay.md)",
            q / q_f
        )
    })
}

/// One point of the stable branch: continued from the branch's last orbit when that was
/// stable (an unstable one lies on another branch), else from the march.
fn branch_point(
    solver: &Shooting,
    last: Option<&PeriodicOrbit>,
    q: f64,
) -> Result<(PeriodicOrbit, &'static str), ShootingError> {
    if let Some(o) = last.filter(|o| o.stable) {
        let seed = Seed::Orbit {
            state: &o.state,
            period: o.period,
        };
        match solver.orbit_at(q, seed) {
            Ok(o) => return Ok((o, "continuation")),
            Err(e) if e.is_newton_failure() => {}
            Err(e) => return Err(e),
        }
    }
    solver.orbit_at(q, Seed::March).map(|o| (o, "march"))
}

pub fn lco(args: &LcoArgs) -> Result<(), String> {
    check_mach("--mach", args.mach)?;
    if !(args.alpha.is_finite() && args.delta.is_finite()) {
        return Err(format!(
            "--alpha {} and --delta {} deg must be finite",
            args.alpha, args.delta
        ));
    }
    check_temperature(args.temperature)?;
    if let Some(q) = args.q {
        if !(q.is_finite() && q > 0.0) {
            return Err(format!("--q {q} Pa must be finite and > 0"));
        }
    }
    args.range.validate(args.mach, args.temperature)?;
    args.model.validate()?;
    if !(args.settle.is_finite() && (0.0..=100.0).contains(&args.settle)) {
        return Err(format!(
            "--settle {} s must be within [0, 100]",
            args.settle
        ));
    }
    if !args.perturb_velocity.is_finite() {
        return Err(format!(
            "--perturb-velocity {} 1/s must be finite",
            args.perturb_velocity
        ));
    }
    let start = Instant::now();
    let fin = args.common.load_fin()?;
    let freeplay = fin.spindle().map_or(0.0, |s| s.freeplay);
    let model = AeroelasticModel::new(&fin, args.model.aero()).map_err(|e| e.to_string())?;
    let correction = ModalCorrection::for_model(&model, args.mach, args.temperature)
        .map_err(|e| e.to_string())?;
    let params = LcoParams {
        flutter: FlutterParams {
            q_min: args.range.q_min,
            q_max: args.range.q_max(args.mach, args.temperature),
            steps: args.range.steps as usize,
            structural_damping: args.model.structural_damping,
            static_temperature: args.temperature,
            delta: args.delta.to_radians(),
            ..FlutterParams::default()
        },
        samples: args.samples as usize,
        ..LcoParams::default()
    };
    let alpha = args.alpha.to_radians();
    let shooting_params = ShootingParams {
        steps_per_period: args.steps_per_period as usize,
        structural_damping: args.model.structural_damping,
        static_temperature: args.temperature,
        delta: args.delta.to_radians(),
        settle: args.settle,
        disturbance: args.perturb_velocity,
        segments: match args.segments {
            1 => Segments::Single,
            m => Segments::SingleThenMultiple(m as usize),
        },
        ..ShootingParams::default()
    };
    let mut report = LcoReport {
        method: clap::ValueEnum::to_possible_value(&args.method)
            .map(|v| v.get_name().to_string())
            .unwrap_or_default(),
        mach: args.mach,
        alpha_deg: args.alpha,
        freeplay_rad: freeplay,
        q_flutter: None,
        branches: Vec::new(),
        q: None,
        lco_amplitude_rad: None,
        stable: None,
        orbit: None,
        failures: Vec::new(),
        caution: None,
        seconds: 0.0,
    };
    // the shooting solver of both shooting arms
    let shooting = || {
        Shooting::new(
            &model,
            args.mach,
            alpha,
            correction.as_ref(),
            shooting_params,
        )
        .map_err(|e| e.to_string())
    };
    match (args.q, args.method) {
        (Some(q), LcoMethod::Shooting) => {
            let solver = shooting()?;
            let t = Instant::now();
            let o = solver.orbit_at(q, Seed::March).map_err(|e| e.to_string())?;
            let mut orbit = Orbit::of(&o, t.elapsed().as_secs_f64());
            let e = solver.energy_balance(&o).map_err(|e| e.to_string())?;
            orbit.energy = Some(Energy {
                aerodynamic_work: e.aerodynamic,
                aerodynamic_exchanged: e.aerodynamic_exchanged,
                actuator_work: e.actuator,
                actuator_spring_work: e.actuator_spring,
                structural_damping_work: e.structural_damping,
                energy_change: e.energy_change,
                relative_residual: e.relative_residual,
            });
            report.q = Some(q);
            report.lco_amplitude_rad = Some(vec![o.amplitude]);
            report.stable = Some(vec![o.stable]);
            report.orbit = Some(orbit);
            let df = LcoSolver::new(&model, args.mach, alpha, correction.as_ref(), params)
                .map_err(|e| e.to_string())?;
            report.q_flutter = df.contact_flutter().map_err(|e| e.to_string())?;
        }
        (None, LcoMethod::Shooting) => {
            let a = lco_analysis(&model, args.mach, alpha, correction.as_ref(), params)
                .map_err(|e| e.to_string())?;
            report.q_flutter = a.q_flutter_contact;
            let solver = shooting()?;
            for b in a.branches.iter() {
                let qs: Vec<f64> =
                    b.q.iter()
                        .zip(&b.stable)
                        .filter(|(q, s)| **s && a.q_flutter_contact.is_none_or(|f| **q < f))
                        .map(|(q, _)| *q)
                        .collect();
                if qs.is_empty() {
                    continue;
                }
                let mut branch = Branch {
                    q: Vec::new(),
                    amplitude_rad: Vec::new(),
                    stable: Vec::new(),
                    period_s: Some(Vec::new()),
                    floquet_max_abs: Some(Vec::new()),
                    seconds: Some(Vec::new()),
                    seed: Some(Vec::new()),
                };
                let mut last: Option<PeriodicOrbit> = None;
                for q in qs {
                    let t = Instant::now();
                    match branch_point(&solver, last.as_ref(), q) {
                        Ok((o, seed)) => {
                            branch.q.push(q);
                            branch.amplitude_rad.push(o.amplitude);
                            branch.stable.push(o.stable);
                            for (v, x) in [
                                (&mut branch.period_s, o.period),
                                (
                                    &mut branch.floquet_max_abs,
                                    o.multipliers.first().map_or(0.0, |m| m.norm()),
                                ),
                                (&mut branch.seconds, t.elapsed().as_secs_f64()),
                            ] {
                                if let Some(v) = v.as_mut() {
                                    v.push(x);
                                }
                            }
                            if let Some(v) = branch.seed.as_mut() {
                                v.push(seed);
                            }
                            last = Some(o);
                        }
                        Err(e) => report.failures.push((q, e.to_string())),
                    }
                }
                if !branch.q.is_empty() {
                    report.branches.push(branch);
                }
            }
        }
        (Some(q), LcoMethod::DescribingFunction) => {
            let solver = LcoSolver::new(&model, args.mach, alpha, correction.as_ref(), params)
                .map_err(|e| e.to_string())?;
            let mut cycles = solver.cycles_at(q).map_err(|e| e.to_string())?;
            cycles.sort_by(|a, b| {
                b.stable
                    .cmp(&a.stable)
                    .then(a.amplitude.total_cmp(&b.amplitude))
            });
            report.q = Some(q);
            report.lco_amplitude_rad = Some(cycles.iter().map(|c| c.amplitude).collect());
            report.stable = Some(cycles.iter().map(|c| c.stable).collect());
            report.q_flutter = solver.contact_flutter().map_err(|e| e.to_string())?;
        }
        (None, LcoMethod::DescribingFunction) => {
            let a = lco_analysis(&model, args.mach, alpha, correction.as_ref(), params)
                .map_err(|e| e.to_string())?;
            report.q_flutter = a.q_flutter_contact;
            report.branches = a
                .branches
                .iter()
                .map(|b| Branch {
                    q: b.q.clone(),
                    amplitude_rad: b.amplitude_rad.clone(),
                    stable: b.stable.clone(),
                    period_s: None,
                    floquet_max_abs: None,
                    seconds: None,
                    seed: None,
                })
                .collect();
        }
    }
    report.caution = near_flutter_caution(&report);
    report.seconds = start.elapsed().as_secs_f64();
    if let Some(path) = &args.plot {
        plot_lco(path, &report)?;
    }
    if args.common.json {
        return print_json(&report);
    }
    let mut s = format!(
        "free-play limit cycles ({}) at M = {}, alpha = {} deg, g = {:.6} rad\n  linear flutter q of the contact state: {}\n",
        report.method,
        args.mach,
        args.alpha,
        freeplay,
        report
            .q_flutter
            .map_or("none in the range".into(), |q| format!("{q:.1} Pa"))
    );
    match (&report.lco_amplitude_rad, &report.stable) {
        (Some(a), Some(st)) => {
            s += &format!("  at q = {} Pa:", report.q.unwrap_or(0.0));
            if a.is_empty() {
                s += " no limit cycle\n";
            } else {
                s += "\n";
                for (a, st) in a.iter().zip(st) {
                    s += &format!(
                        "    amplitude {a:.6e} rad (A/g = {:.4}), {}\n",
                        a / freeplay,
                        if *st { "stable" } else { "unstable" }
                    );
                }
                if let Some(o) = &report.orbit {
                    s += &format!(
                        "    period {:.6e} s, largest non-trivial Floquet multiplier |mu| = {:.4}, trivial {:.6}; {} Newton iterations, {} period integrations of {} steps, {:.1} s\n",
                        o.period_s,
                        o.floquet_multipliers
                            .first()
                            .map_or(0.0, |m| m[0].hypot(m[1])),
                        o.trivial_multiplier[0].hypot(o.trivial_multiplier[1]),
                        o.newton_iterations,
                        o.period_integrations,
                        o.steps_per_period,
                        o.seconds
                    );
                    if let Some(e) = &o.energy {
                        s += &format!(
                            "    work over one period (per unit modal mass): aerodynamic {:.4e} (exchanged {:.4e}), actuator {:.4e} (its spring {:.4e}), structural damping {:.4e}; energy change {:.4e}; balance residual {:.2e} of the exchanged work\n",
                            e.aerodynamic_work,
                            e.aerodynamic_exchanged,
                            e.actuator_work,
                            e.actuator_spring_work,
                            e.structural_damping_work,
                            e.energy_change,
                            e.relative_residual
                        );
                    }
                }
            }
        }
        _ => {
            s += "  q [Pa]       amplitudes [rad] (s: stable, u: unstable)\n";
            for b in &report.branches {
                s += "  branch:\n";
                for ((q, a), st) in b.q.iter().zip(&b.amplitude_rad).zip(&b.stable) {
                    s += &format!("    {q:>10.1}  {a:.6e} {}\n", if *st { "s" } else { "u" });
                }
            }
        }
    }
    for (q, e) in &report.failures {
        s += &format!("  no orbit at q = {q:.1} Pa: {e}\n");
    }
    if let Some(c) = &report.caution {
        s += &format!("  caution: {c}\n");
    }
    s += &format!("  time {:.1} s\n", report.seconds);
    print(&s)
}

fn plot_lco(path: &std::path::Path, r: &LcoReport) -> Result<(), String> {
    let mut layers = Vec::new();
    for (k, b) in r.branches.iter().enumerate() {
        for stable in [true, false] {
            let points: Vec<(f64, f64)> =
                b.q.iter()
                    .zip(&b.amplitude_rad)
                    .zip(&b.stable)
                    .filter(|(_, s)| **s == stable)
                    .map(|((q, a), _)| (q / 1e3, a.to_degrees()))
                    .collect();
            if !points.is_empty() {
                layers.push(Layer::Markers {
                    label: Some(format!(
                        "branch {} {}",
                        k + 1,
                        if stable { "stable" } else { "unstable" }
                    )),
                    points,
                    color: color(2 * k + usize::from(!stable)),
                });
            }
        }
    }
    if let (Some(q), Some(a)) = (r.q, &r.lco_amplitude_rad) {
        layers.push(Layer::Markers {
            label: Some(format!("at q = {:.1} kPa", q / 1e3)),
            points: a.iter().map(|a| (q / 1e3, a.to_degrees())).collect(),
            color: color(0),
        });
    }
    if layers.is_empty() {
        layers.push(Layer::Markers {
            label: Some("no limit cycle".into()),
            points: Vec::new(),
            color: color(0),
        });
    }
    let panel = Panel {
        title: format!(
            "limit-cycle amplitude of the fin rotation (free-play g = {:.4} deg)",
            r.freeplay_rad.to_degrees()
        ),
        x_desc: "q [kPa]".into(),
        y_desc: "amplitude [deg]".into(),
        layers,
    };
    plot::draw(
        path,
        (900, 650),
        &format!(
            "aerofin lco: M = {}, alpha = {} deg, linear flutter q = {}",
            r.mach,
            r.alpha_deg,
            r.q_flutter
                .map_or("none".into(), |q| format!("{:.1} kPa", q / 1e3))
        ),
        (1, 1),
        &[Figure::Xy(panel)],
    )
}
