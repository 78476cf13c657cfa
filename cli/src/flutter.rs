//! `aerofin flutter` (one flight condition, the root locus over q) and `aerofin envelope`
//! (the flutter boundary over a Mach × incidence grid).

use crate::args::{check_mach, check_temperature, Common, ModelSettings, SweepRange};
use crate::output::{number, print, print_json, progress, Csv};
use crate::plot::{self, color, Cell, Field, Figure, Layer, Panel};
use aerofin::coupling::loads::correction::ModalCorrection;
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::stability::flutter::{
    FlutterAnalysis, FlutterLocation, FlutterMethod, FlutterParams, FlutterResult,
};
use clap::Args;
use clap::ValueEnum;
use serde::Serialize;
use std::path::PathBuf;
use std::str::FromStr;

/// `aerofin flutter`.
#[derive(Args, Debug)]
pub struct FlutterArgs {
    #[command(flatten)]
    pub common: Common,
    /// Free-stream Mach number (> 1).
    #[arg(long, value_name = "M")]
    pub mach: f64,
    /// Incidence α [deg].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub alpha: f64,
    /// Static temperature T∞ [K] (default: the standard atmosphere at each P∞).
    #[arg(long, value_name = "K")]
    pub temperature: Option<f64>,
    #[command(flatten)]
    pub range: SweepRange,
    #[command(flatten)]
    pub model: ModelSettings,
    /// Eigenvalues of the state matrix (the lifting-surface correction as a rational
    /// function with lag states) or the p-k iteration on the harmonic correction (no fit
    /// error; a cross-check, slower).
    #[arg(long, value_enum, value_name = "METHOD", default_value_t = MethodArg::Eigen)]
    pub method: MethodArg,
    /// The sweep (q, frequency, damping ratio, eigenvalue of each tracked mode, ZW margin)
    /// as CSV.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Root locus, frequency and damping (V–g style) and ZW margin vs q as PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

/// `--method`.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MethodArg {
    /// Eigenvalues of the augmented state matrix.
    #[default]
    Eigen,
    /// The p-k iteration on the harmonic lifting-surface forces.
    Pk,
}

/// One sweep point in the JSON report (per-mode arrays in tracked order).
#[derive(Serialize)]
struct SweepReport {
    q: f64,
    frequency_hz: Vec<f64>,
    damping_ratio: Vec<f64>,
    eigenvalue_re: Vec<f64>,
    eigenvalue_im: Vec<f64>,
    /// Normalised Zimmerman–Weissenburger margin of the coupling pair (null before known).
    zw_margin: Option<f64>,
}

#[derive(Serialize)]
struct FlutterReport {
    mach: f64,
    alpha_deg: f64,
    q_min: f64,
    q_max: f64,
    /// Flutter dynamic pressure [Pa], null when stable over the range.
    q_flutter: Option<f64>,
    /// "crossing" (Re lambda crosses zero at q_flutter inside the range) or
    /// "at_or_below_lowest_q" (unstable already at q_lowest = q_flutter: flutter at or below
    /// it); null when stable over the range.
    flutter_location: Option<&'static str>,
    /// The lowest q the search evaluates above still air [Pa].
    q_lowest: f64,
    flutter_frequency_hz: Option<f64>,
    /// The mode that goes unstable and its coalescence partner (1-based).
    coupling_modes: Option<[usize; 2]>,
    /// Where the ZW margin of the coupling pair crosses zero [Pa].
    zw_zero_q: Option<f64>,
    /// The limit of the method (detached shock, subsonic flow behind a shock, expansion past
    /// nu_max, static divergence) that ended the sweep above the flutter point, as its
    /// message; null when the sweep reached q_max.
    sweep_limit: Option<String>,
    sweep: Vec<SweepReport>,
}

fn params(
    model: &ModelSettings,
    range: &SweepRange,
    mach: f64,
    temperature: Option<f64>,
) -> FlutterParams {
    FlutterParams {
        q_min: range.q_min,
        q_max: range.q_max(mach, temperature),
        steps: range.steps as usize,
        structural_damping: model.structural_damping,
        static_temperature: temperature,
        ..FlutterParams::default()
    }
}

/// The JSON/CSV name of a flutter location.
fn location_key(l: FlutterLocation) -> &'static str {
    match l {
        FlutterLocation::Crossing => "crossing",
        FlutterLocation::AtOrBelowLowest => "at_or_below_lowest_q",
    }
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

pub fn flutter(args: &FlutterArgs) -> Result<(), String> {
    check_mach("--mach", args.mach)?;
    if !args.alpha.is_finite() {
        return Err(format!("--alpha {} deg must be finite", args.alpha));
    }
    check_temperature(args.temperature)?;
    args.range.validate(args.mach, args.temperature)?;
    args.model.validate()?;
    let fin = args.common.load_fin()?;
    let model = AeroelasticModel::new(&fin, args.model.aero()).map_err(|e| e.to_string())?;
    let p = FlutterParams {
        method: match args.method {
            MethodArg::Eigen => FlutterMethod::Eigen,
            MethodArg::Pk => FlutterMethod::Pk,
        },
        ..params(&args.model, &args.range, args.mach, args.temperature)
    };
    let correction = ModalCorrection::for_model(&model, args.mach, args.temperature)
        .map_err(|e| e.to_string())?;
    if p.method == FlutterMethod::Pk && correction.is_none() {
        return Err(
            "--method pk needs --aerodynamics lifting-surface (with strip \
                    aerodynamics the loads are quasi-steady and the eigenvalue method is exact)"
                .into(),
        );
    }
    let r = FlutterAnalysis::new(&model, args.mach, args.alpha.to_radians(), p)
        .with_correction(correction.as_ref())
        .run()
        .map_err(|e| e.to_string())?;
    let report = FlutterReport {
        mach: args.mach,
        alpha_deg: args.alpha,
        q_min: p.q_min,
        q_max: p.q_max,
        q_flutter: r.q_flutter,
        flutter_location: r.location.map(location_key),
        q_lowest: r.q_lowest,
        flutter_frequency_hz: r.frequency_hz,
        coupling_modes: r.coupling_modes.map(|(a, b)| [a + 1, b + 1]),
        zw_zero_q: r.q_zw_zero,
        sweep_limit: r.sweep_limit.clone(),
        sweep: r
            .sweep
            .iter()
            .map(|s| SweepReport {
                q: s.q,
                frequency_hz: s.modes.iter().map(|m| m.frequency_hz).collect(),
                damping_ratio: s.modes.iter().map(|m| m.damping_ratio).collect(),
                eigenvalue_re: s.modes.iter().map(|m| m.eigenvalue.re).collect(),
                eigenvalue_im: s.modes.iter().map(|m| m.eigenvalue.im).collect(),
                zw_margin: finite(s.zw_margin),
            })
            .collect(),
    };
    if let Some(path) = &args.csv {
        write_sweep_csv(path, &r)?;
    }
    if let Some(path) = &args.plot {
        plot_flutter(path, args, &r)?;
    }
    if args.common.json {
        return print_json(&report);
    }
    let mut s = format!(
        "flutter analysis at M = {}, alpha = {} deg, q in [{:.1}, {:.1}] Pa ({} sweep points)\n",
        args.mach, args.alpha, p.q_min, p.q_max, p.steps
    );
    match (r.q_flutter, r.frequency_hz, r.coupling_modes, r.location) {
        (Some(q), Some(f), Some((a, b)), Some(FlutterLocation::Crossing)) => {
            s += &format!(
                "  flutter q = {q:.1} Pa at {f:.2} Hz: mode {} goes unstable, coalescing with mode {}\n",
                a + 1,
                b + 1
            );
        }
        (Some(q), Some(f), Some((a, b)), Some(FlutterLocation::AtOrBelowLowest)) => {
            s += &format!(
                "  flutter at or below q = {q:.4} Pa, the lowest q the search resolves ({}): mode {} \
                 (at {f:.2} Hz, nearest mode {}) is unstable there already\n",
                if q > p.q_min {
                    "P = 2q/(gamma M^2) at the standard atmosphere's lowest pressure, 0.3734 Pa"
                } else {
                    "--q-min"
                },
                a + 1,
                b + 1
            );
        }
        _ => s += "  no flutter in the range\n",
    }
    if let Some(q) = r.q_zw_zero {
        s += &format!("  Zimmerman-Weissenburger margin of the pair is zero at q = {q:.1} Pa\n");
    }
    if let Some(limit) = &r.sweep_limit {
        s += &format!("  the sweep ends above the flutter point: {limit}\n");
    }
    s += "  q [Pa]       frequency [Hz] / damping ratio of each tracked mode\n";
    for p in &r.sweep {
        s += &format!("  {:>10.1}", p.q);
        for m in &p.modes {
            s += &format!("  {:>8.2}/{:>+9.2e}", m.frequency_hz, m.damping_ratio);
        }
        s += "\n";
    }
    print(&s)
}

fn write_sweep_csv(path: &std::path::Path, r: &FlutterResult) -> Result<(), String> {
    let n = r.sweep.first().map_or(0, |s| s.modes.len());
    let mut header = vec!["q".to_string()];
    for name in [
        "frequency_hz",
        "damping_ratio",
        "eigenvalue_re",
        "eigenvalue_im",
    ] {
        header.extend((1..=n).map(|k| format!("{name}_{k}")));
    }
    header.push("zw_margin".into());
    let mut csv = Csv::create("--csv", path, &header)?;
    for s in &r.sweep {
        let mut row = vec![s.q];
        row.extend(s.modes.iter().map(|m| m.frequency_hz));
        row.extend(s.modes.iter().map(|m| m.damping_ratio));
        row.extend(s.modes.iter().map(|m| m.eigenvalue.re));
        row.extend(s.modes.iter().map(|m| m.eigenvalue.im));
        row.push(s.zw_margin);
        csv.row(&row)?;
    }
    csv.finish()
}

fn plot_flutter(
    path: &std::path::Path,
    args: &FlutterArgs,
    r: &FlutterResult,
) -> Result<(), String> {
    let n = r.sweep.first().map_or(0, |s| s.modes.len());
    let per_mode =
        |f: &dyn Fn(usize, &aerofin::coupling::stability::flutter::SweepPoint) -> (f64, f64)| {
            (0..n)
                .map(|k| Layer::Line {
                    label: Some(format!("mode {}", k + 1)),
                    points: r.sweep.iter().map(|s| f(k, s)).collect(),
                    color: color(k),
                })
                .collect::<Vec<_>>()
        };
    let flutter_line = |layers: &mut Vec<Layer>| {
        if let Some(q) = r.q_flutter {
            layers.push(Layer::VLine {
                label: Some(format!("q_F = {:.1} kPa", q / 1e3)),
                x: q / 1e3,
                color: RGBColorExt::BLACKISH,
            });
        }
    };
    // Root locus: markers along each branch, q increasing along the line.
    let mut locus = per_mode(&|k, s| (s.modes[k].eigenvalue.re, s.modes[k].frequency_hz));
    locus.extend((0..n).map(|k| {
        Layer::Markers {
            label: None,
            points: r
                .sweep
                .first()
                .map(|s| (s.modes[k].eigenvalue.re, s.modes[k].frequency_hz))
                .into_iter()
                .collect(),
            color: color(k),
        }
    }));
    let mut freq = per_mode(&|k, s| (s.q / 1e3, s.modes[k].frequency_hz));
    flutter_line(&mut freq);
    let mut damp = per_mode(&|k, s| (s.q / 1e3, s.modes[k].damping_ratio));
    flutter_line(&mut damp);
    let mut zw = vec![Layer::Line {
        label: r
            .coupling_modes
            .map(|(a, b)| format!("modes {} and {}", a + 1, b + 1)),
        points: r.sweep.iter().map(|s| (s.q / 1e3, s.zw_margin)).collect(),
        color: color(0),
    }];
    if let Some(q) = r.q_zw_zero {
        zw.push(Layer::VLine {
            label: Some(format!("ZW zero {:.1} kPa", q / 1e3)),
            x: q / 1e3,
            color: RGBColorExt::BLACKISH,
        });
    }
    let panels = vec![
        Figure::Xy(Panel {
            title: "root locus (dots: q = q_min)".into(),
            x_desc: "Re(lambda) [1/s]".into(),
            y_desc: "Im(lambda)/2pi [Hz]".into(),
            layers: locus,
        }),
        Figure::Xy(Panel {
            title: "frequency vs dynamic pressure".into(),
            x_desc: "q [kPa]".into(),
            y_desc: "f [Hz]".into(),
            layers: freq,
        }),
        Figure::Xy(Panel {
            title: "damping ratio vs dynamic pressure (V-g)".into(),
            x_desc: "q [kPa]".into(),
            y_desc: "damping ratio".into(),
            layers: damp,
        }),
        Figure::Xy(Panel {
            title: "Zimmerman-Weissenburger margin of the coupling pair".into(),
            x_desc: "q [kPa]".into(),
            y_desc: "normalised F".into(),
            layers: zw,
        }),
    ];
    plot::draw(
        path,
        (1300, 1000),
        &format!(
            "aerofin flutter: M = {}, alpha = {} deg{}",
            args.mach,
            args.alpha,
            match (r.q_flutter, r.location) {
                (Some(q), Some(FlutterLocation::AtOrBelowLowest)) =>
                    format!(", q_F <= {:.4} kPa (lowest q resolved)", q / 1e3),
                (Some(q), _) => format!(", q_F = {:.1} kPa", q / 1e3),
                (None, _) => ", no flutter in range".into(),
            }
        ),
        (2, 2),
        &panels,
    )
}

/// A near-black for reference lines.
struct RGBColorExt;
impl RGBColorExt {
    const BLACKISH: plotters::style::RGBColor = plotters::style::RGBColor(40, 40, 40);
}

/// A list of numbers: comma-separated values and `start:stop:step` ranges
/// (e.g. `1.5:3.5:0.5,4`).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid(pub Vec<f64>);

impl FromStr for Grid {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let mut values = Vec::new();
        for item in s.split(',').map(str::trim).filter(|i| !i.is_empty()) {
            let parts: Vec<&str> = item.split(':').collect();
            let num = |t: &str| -> Result<f64, String> {
                t.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        if t.trim() == item {
                            format!("'{item}' is not a finite number")
                        } else {
                            format!("'{}' in '{item}' is not a finite number", t.trim())
                        }
                    })
            };
            match parts.as_slice() {
                [v] => values.push(num(v)?),
                [a, b, step] => {
                    let (a, b, step) = (num(a)?, num(b)?, num(step)?);
                    if step <= 0.0 || b < a {
                        return Err(format!(
                            "range '{item}' must be start:stop:step with stop >= start and step > 0"
                        ));
                    }
                    let count = ((b - a) / step * (1.0 + 1e-12)).floor() as usize + 1;
                    if count > 10_000 {
                        return Err(format!("range '{item}' has more than 10000 values"));
                    }
                    values.extend((0..count).map(|k| a + k as f64 * step));
                }
                _ => {
                    return Err(format!(
                        "'{item}' is neither a number nor a start:stop:step range"
                    ))
                }
            }
        }
        if values.is_empty() {
            return Err("the list is empty".into());
        }
        Ok(Grid(values))
    }
}

/// `f` of every item on up to `jobs` threads, in the items' order.
fn parallel_map<T: Sync, R: Send>(items: &[T], jobs: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let out: std::sync::Mutex<Vec<Option<R>>> =
        std::sync::Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, items.len().max(1)) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(item) = items.get(i) else { break };
                let r = f(item);
                if let Ok(mut o) = out.lock() {
                    o[i] = Some(r);
                }
            });
        }
    });
    out.into_inner()
        .unwrap_or_default()
        .into_iter()
        .map(|r| r.expect("every item is mapped"))
        .collect()
}

/// `aerofin envelope`.
#[derive(Args, Debug)]
pub struct EnvelopeArgs {
    #[command(flatten)]
    pub common: Common,
    /// Mach numbers: comma-separated values and/or start:stop:step ranges.
    #[arg(long, value_name = "LIST")]
    pub mach: Grid,
    /// Incidences [deg]: comma-separated values and/or start:stop:step ranges.
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub alpha: Grid,
    /// Static temperature T∞ [K] (default: the standard atmosphere at each P∞).
    #[arg(long, value_name = "K")]
    pub temperature: Option<f64>,
    #[command(flatten)]
    pub range: SweepRange,
    #[command(flatten)]
    pub model: ModelSettings,
    /// Worker threads (default: the available cores).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=256))]
    pub jobs: Option<u32>,
    /// The grid (mach, alpha_deg, q_flutter, frequency, coupling modes, ZW zero) as CSV.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Flutter q vs Mach per incidence and over the (Mach, incidence) grid as PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

/// One grid point of the envelope.
#[derive(Serialize, Clone, Debug)]
struct EnvelopePoint {
    mach: f64,
    alpha_deg: f64,
    q_flutter: Option<f64>,
    /// As in `aerofin flutter --json`: "crossing", "at_or_below_lowest_q" or null.
    flutter_location: Option<&'static str>,
    flutter_frequency_hz: Option<f64>,
    coupling_modes: Option<[usize; 2]>,
    zw_zero_q: Option<f64>,
    /// Why the analysis failed at this point (null when it ran).
    error: Option<String>,
}

#[derive(Serialize)]
struct EnvelopeReport {
    mach: Vec<f64>,
    alpha_deg: Vec<f64>,
    points: Vec<EnvelopePoint>,
}

pub fn envelope(args: &EnvelopeArgs) -> Result<(), String> {
    for &m in &args.mach.0 {
        check_mach("--mach", m)?;
        args.range.validate(m, args.temperature)?;
    }
    check_temperature(args.temperature)?;
    args.model.validate()?;
    let fin = args.common.load_fin()?;
    let model = AeroelasticModel::new(&fin, args.model.aero()).map_err(|e| e.to_string())?;
    let grid: Vec<(f64, f64)> = args
        .mach
        .0
        .iter()
        .flat_map(|&m| args.alpha.0.iter().map(move |&a| (m, a)))
        .collect();
    let jobs = args
        .jobs
        .map(|j| j as usize)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .min(grid.len())
        .max(1);
    let bar = progress((args.mach.0.len() + grid.len()) as u64, "envelope");
    // The lifting-surface correction depends on Mach only: one per Mach number, shared by
    // its incidences (built in parallel first).
    let corrections = parallel_map(&args.mach.0, jobs, |&mach| {
        let c = ModalCorrection::for_model(&model, mach, args.temperature);
        bar.inc(1);
        c
    });
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results = std::sync::Mutex::new(vec![None; grid.len()]);
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(&(mach, alpha)) = grid.get(i) else {
                    break;
                };
                let p = params(&args.model, &args.range, mach, args.temperature);
                let m = i / args.alpha.0.len();
                let analysis = match &corrections[m] {
                    Ok(c) => FlutterAnalysis::new(&model, mach, alpha.to_radians(), p)
                        .with_correction(c.as_ref())
                        .run()
                        .map_err(|e| e.to_string()),
                    Err(e) => Err(e.to_string()),
                };
                let point = match analysis {
                    Ok(r) => EnvelopePoint {
                        mach,
                        alpha_deg: alpha,
                        q_flutter: r.q_flutter,
                        flutter_location: r.location.map(location_key),
                        flutter_frequency_hz: r.frequency_hz,
                        coupling_modes: r.coupling_modes.map(|(a, b)| [a + 1, b + 1]),
                        zw_zero_q: r.q_zw_zero,
                        error: None,
                    },
                    Err(e) => {
                        bar.suspend(|| eprintln!("warning: M = {mach}, alpha = {alpha} deg: {e}"));
                        let e: String = e;
                        EnvelopePoint {
                            mach,
                            alpha_deg: alpha,
                            q_flutter: None,
                            flutter_location: None,
                            flutter_frequency_hz: None,
                            coupling_modes: None,
                            zw_zero_q: None,
                            error: Some(e.to_string()),
                        }
                    }
                };
                if let Ok(mut r) = results.lock() {
                    r[i] = Some(point);
                }
                bar.inc(1);
            });
        }
    });
    bar.finish_and_clear();
    let points: Vec<EnvelopePoint> = results
        .into_inner()
        .map_err(|_| "a worker thread panicked".to_string())?
        .into_iter()
        .collect::<Option<Vec<_>>>()
        .ok_or("a grid point was not computed")?;
    if let Some(path) = &args.csv {
        let header = [
            "mach",
            "alpha_deg",
            "q_flutter",
            "flutter_frequency_hz",
            "mode_unstable",
            "mode_partner",
            "zw_zero_q",
            "flutter_location",
            "error",
        ]
        .map(String::from);
        let mut csv = Csv::create("--csv", path, &header)?;
        for p in &points {
            let opt = |v: Option<f64>| number(v.unwrap_or(f64::NAN));
            let modes = p
                .coupling_modes
                .map_or([String::new(), String::new()], |[a, b]| {
                    [a.to_string(), b.to_string()]
                });
            csv.fields(&[
                number(p.mach),
                number(p.alpha_deg),
                opt(p.q_flutter),
                opt(p.flutter_frequency_hz),
                modes[0].clone(),
                modes[1].clone(),
                opt(p.zw_zero_q),
                p.flutter_location.unwrap_or_default().to_string(),
                p.error
                    .as_deref()
                    .map(|e| format!("\"{}\"", e.replace('"', "'")))
                    .unwrap_or_default(),
            ])?;
        }
        csv.finish()?;
    }
    if let Some(path) = &args.plot {
        plot_envelope(path, args, &points)?;
    }
    let report = EnvelopeReport {
        mach: args.mach.0.clone(),
        alpha_deg: args.alpha.0.clone(),
        points,
    };
    if args.common.json {
        return print_json(&report);
    }
    let mut s = format!(
        "flutter envelope: {} Mach x {} incidence points ({} threads)\n     Mach  alpha [deg]  q_flutter [Pa]  frequency [Hz]  modes\n",
        args.mach.0.len(),
        args.alpha.0.len(),
        jobs
    );
    for p in &report.points {
        s += &format!(
            "  {:>7.3}  {:>11.3}  {:>14}  {:>14}  {}\n",
            p.mach,
            p.alpha_deg,
            match (p.q_flutter, p.flutter_location) {
                (Some(q), Some("at_or_below_lowest_q")) => format!("<= {q:.1}"),
                (Some(q), _) => format!("{q:.1}"),
                (None, _) => "none".into(),
            },
            p.flutter_frequency_hz
                .map_or("-".into(), |f| format!("{f:.2}")),
            match (&p.error, p.coupling_modes) {
                (Some(e), _) => format!("error: {e}"),
                (None, Some([a, b])) => format!("{a}-{b}"),
                _ => "-".into(),
            }
        );
    }
    print(&s)
}

fn plot_envelope(
    path: &std::path::Path,
    args: &EnvelopeArgs,
    points: &[EnvelopePoint],
) -> Result<(), String> {
    let (machs, alphas) = (&args.mach.0, &args.alpha.0);
    let q_at = |m: f64, a: f64| {
        points
            .iter()
            .find(|p| p.mach == m && p.alpha_deg == a)
            .and_then(|p| p.q_flutter)
            .map_or(f64::NAN, |q| q / 1e3)
    };
    let mut panels = Vec::new();
    // Flutter q vs Mach, one line per incidence (markers where a single Mach is given).
    let mut layers = Vec::new();
    for (k, &a) in alphas.iter().enumerate() {
        let pts: Vec<(f64, f64)> = machs.iter().map(|&m| (m, q_at(m, a))).collect();
        layers.push(Layer::Markers {
            label: None,
            points: pts.clone(),
            color: color(k),
        });
        layers.push(Layer::Line {
            label: Some(format!("alpha = {a} deg")),
            points: pts,
            color: color(k),
        });
    }
    panels.push(Figure::Xy(Panel {
        title: "flutter dynamic pressure vs Mach".into(),
        x_desc: "Mach".into(),
        y_desc: "q_F [kPa]".into(),
        layers,
    }));
    // The grid as cells centred on the points (grey: no flutter in the range / failed).
    let edges = |v: &[f64]| -> Vec<(f64, f64)> {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        s.dedup();
        (0..s.len())
            .map(|i| {
                let lo = if i > 0 {
                    0.5 * (s[i - 1] + s[i])
                } else if s.len() > 1 {
                    s[0] - 0.5 * (s[1] - s[0])
                } else {
                    s[0] - 0.5
                };
                let hi = if i + 1 < s.len() {
                    0.5 * (s[i] + s[i + 1])
                } else if s.len() > 1 {
                    s[i] + 0.5 * (s[i] - s[i - 1])
                } else {
                    s[0] + 0.5
                };
                (lo, hi)
            })
            .collect()
    };
    let (mut ms, mut als) = (machs.clone(), alphas.clone());
    ms.sort_by(f64::total_cmp);
    ms.dedup();
    als.sort_by(f64::total_cmp);
    als.dedup();
    let (me, ae) = (edges(&ms), edges(&als));
    let mut cells = Vec::new();
    let labelled = ms.len() * als.len() <= 80;
    for (i, &m) in ms.iter().enumerate() {
        for (j, &a) in als.iter().enumerate() {
            let (x0, x1) = me[i];
            let (y0, y1) = ae[j];
            let q = q_at(m, a);
            cells.push(Cell {
                polygon: vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1)],
                value: q,
                label: labelled.then(|| {
                    let failed = points
                        .iter()
                        .any(|p| p.mach == m && p.alpha_deg == a && p.error.is_some());
                    if q.is_finite() {
                        format!("{q:.1}")
                    } else if failed {
                        "failed".into()
                    } else {
                        "none".into()
                    }
                }),
            });
        }
    }
    panels.push(Figure::Field(Field {
        title: "q_F [kPa] over (Mach, incidence)".into(),
        x_desc: "Mach".into(),
        y_desc: "alpha [deg]".into(),
        cells,
        diverging: false,
        equal_aspect: false,
    }));
    plot::draw(
        path,
        (1400, 600),
        "aerofin envelope: flutter boundary",
        (1, 2),
        &panels,
    )
}
