//! `aerofin lco`: free-play limit cycles of a spindle-mounted fin by the describing function.

use crate::args::{check_mach, check_temperature, Common, ModelSettings, SweepRange};
use crate::output::{print, print_json};
use crate::plot::{self, color, Figure, Layer, Panel};
use aerofin::coupling::loads::correction::ModalCorrection;
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::stability::flutter::FlutterParams;
use aerofin::coupling::stability::lco::{lco_analysis, LcoParams, LcoSolver};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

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
    /// Limit-cycle amplitude against q (a colour per branch and stability) as PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

#[derive(Serialize)]
struct Branch {
    q: Vec<f64>,
    amplitude_rad: Vec<f64>,
    stable: Vec<bool>,
}

#[derive(Serialize)]
struct LcoReport {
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
    let mut report = LcoReport {
        mach: args.mach,
        alpha_deg: args.alpha,
        freeplay_rad: freeplay,
        q_flutter: None,
        branches: Vec::new(),
        q: None,
        lco_amplitude_rad: None,
        stable: None,
    };
    match args.q {
        Some(q) => {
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
        None => {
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
                })
                .collect();
        }
    }
    if let Some(path) = &args.plot {
        plot_lco(path, &report)?;
    }
    if args.common.json {
        return print_json(&report);
    }
    let mut s = format!(
        "free-play limit cycles (describing function) at M = {}, alpha = {} deg, g = {:.6} rad\n  linear flutter q of the contact state: {}\n",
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
