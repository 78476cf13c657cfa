//! `aerofin simulate`: a time history through [`Simulation`], the same code the FMU runs
//! (each output interval is one [`Simulation::advance`], as each `fmi2DoStep` is).

use crate::args::{Common, Condition, FormulationArg, ModelSettings};
use crate::output::{print, print_json, progress, Csv};
use crate::plot::{self, color, Figure, Layer, Panel};
use aerofin::coupling::simulation::{LoadModel, Outputs, Simulation, SimulationSettings};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

/// `aerofin simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub common: Common,
    #[command(flatten)]
    pub condition: Condition,
    #[command(flatten)]
    pub model: ModelSettings,
    /// Simulated time [s].
    #[arg(long, value_name = "S")]
    pub duration: f64,
    /// Internal time step Δt [s] (0: T_min/π², T_min the shortest retained period).
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub dt: f64,
    /// Output interval [s] (default: every internal step). Each interval is one
    /// Simulation::advance, sub-stepped at Δt, like one fmi2DoStep of the FMU.
    #[arg(long, value_name = "S")]
    pub output_interval: Option<f64>,
    /// Time-domain formulation.
    #[arg(long, value_enum, value_name = "F", default_value_t = FormulationArg::Modal)]
    pub formulation: FormulationArg,
    /// Mode (1-based) given the initial modal velocity --perturb-velocity.
    #[arg(long, value_name = "I", default_value_t = 1)]
    pub perturb_mode: usize,
    /// Initial modal velocity of --perturb-mode [1/s] (a disturbance).
    #[arg(
        long,
        value_name = "V",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub perturb_velocity: f64,
    /// Start from the undeformed fin (default: the static aeroelastic equilibrium).
    #[arg(long)]
    pub rigid_start: bool,
    /// Relative tolerance of the strong-coupling sub-iteration.
    #[arg(long, value_name = "TOL", default_value_t = 1e-10)]
    pub coupling_tolerance: f64,
    /// Iteration cap of the strong-coupling sub-iteration.
    #[arg(long, value_name = "N", default_value_t = 50)]
    pub max_coupling_iterations: usize,
    /// The modal sub-iteration's loads from the reduced-order cubic model, fitted about the
    /// equilibrium with its measured error within TOL (relative to the largest loads in its
    /// trust region), exact outside it (default: exact loads throughout).
    #[arg(long, value_name = "TOL")]
    pub reduced_loads: Option<f64>,
    /// Time-history CSV file (time, x1..xN, tip deflections, twist, coefficients, hinge
    /// moment; for a spindle fin also fin_rotation [rad] and actuator_moment [N m]),
    /// numbers in shortest round-trip form.
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// Time histories and phase planes as PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

#[derive(Serialize)]
#[allow(non_snake_case)]
struct SimulateReport {
    out: String,
    rows: usize,
    dt: f64,
    output_interval: f64,
    formulation: String,
    /// The outputs at the end time.
    time: f64,
    CN: f64,
    CA: f64,
    CM: f64,
    CL: f64,
    CD: f64,
    CH: f64,
    hinge_moment: f64,
    tip_deflection: f64,
    tip_le_deflection: f64,
    tip_te_deflection: f64,
    tip_twist: f64,
    x: Vec<f64>,
    max_abs_tip_deflection: f64,
    /// Load evaluations of the modal sub-iteration: exact (fallbacks included) and by the
    /// reduced-order model; its trust radius [rad of local incidence] and measured error.
    load_evaluations_exact: Option<u64>,
    load_evaluations_reduced: Option<u64>,
    reduced_loads_radius: Option<f64>,
    reduced_loads_error: Option<f64>,
}

/// `math.isclose(a, b)` of Python (relative tolerance 1e-9), as FMPy uses it to place
/// communication points.
fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Column names of the CSV; a spindle fin adds its pitch θ and actuator moment.
fn header(n: usize, spindle: bool) -> Vec<String> {
    let mut h = vec!["time".to_string()];
    h.extend((1..=n).map(|k| format!("x{k}")));
    h.extend(
        [
            "tip_deflection",
            "tip_le_deflection",
            "tip_te_deflection",
            "tip_twist",
            "CN",
            "CA",
            "CM",
            "CL",
            "CD",
            "CH",
            "hinge_moment",
        ]
        .map(String::from),
    );
    if spindle {
        h.extend(["fin_rotation", "actuator_moment"].map(String::from));
    }
    h
}

fn row(time: f64, o: &Outputs, spindle: bool) -> Vec<f64> {
    let c = &o.coefficients;
    let mut r = vec![time];
    r.extend(&o.x);
    r.extend([
        o.tip_deflection,
        o.tip_le_deflection,
        o.tip_te_deflection,
        o.tip_twist,
        c.cn,
        c.ca,
        c.cm,
        c.cl,
        c.cd,
        c.ch,
        o.hinge_moment,
    ]);
    if spindle {
        r.extend([o.fin_rotation, o.actuator_moment]);
    }
    r
}

/// What the plot needs of each sample.
struct Sample {
    t: f64,
    o: Outputs,
    v: Vec<f64>,
}

pub fn simulate(args: &SimulateArgs) -> Result<(), String> {
    args.condition.validate()?;
    args.model.validate()?;
    if !(args.duration.is_finite() && args.duration > 0.0) {
        return Err(format!(
            "--duration {} s must be finite and > 0",
            args.duration
        ));
    }
    if !(args.dt.is_finite() && args.dt >= 0.0) {
        return Err(format!(
            "--dt {} s must be finite and >= 0 (0: T_min/pi^2)",
            args.dt
        ));
    }
    if let Some(h) = args.output_interval {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("--output-interval {h} s must be finite and > 0"));
        }
    }
    let fin = args.common.load_fin()?;
    let n_modes = fin.definition().modes;
    if args.perturb_mode == 0 || args.perturb_mode > n_modes {
        return Err(format!(
            "--perturb-mode {} is outside [1, {n_modes}] (the fin's retained modes)",
            args.perturb_mode
        ));
    }
    let settings = SimulationSettings {
        formulation: args.formulation.into(),
        aero: args.model.aero(),
        structural_damping: args.model.structural_damping,
        dt: args.dt,
        coupling_tolerance: args.coupling_tolerance,
        max_coupling_iterations: args.max_coupling_iterations,
        start_at_equilibrium: !args.rigid_start,
        static_temperature: args.condition.temperature,
        initial_modal_velocity: args.perturb_velocity,
        perturb_mode: args.perturb_mode,
        load_model: match args.reduced_loads {
            Some(tolerance) => LoadModel::Cubic { tolerance },
            None => LoadModel::Exact,
        },
    };
    let mut sim = Simulation::new(&fin, settings, args.condition.inputs()).map_err(|e| {
        let s = e.to_string();
        // Settings are named after the FMU's parameters; name the flag too.
        let flag = [
            ("solver.coupling_tolerance", "--coupling-tolerance"),
            (
                "solver.max_coupling_iterations",
                "--max-coupling-iterations",
            ),
            ("solver.initial_modal_velocity", "--perturb-velocity"),
            ("solver.reduced_loads_tolerance", "--reduced-loads"),
        ]
        .iter()
        .find(|(name, _)| s.contains(name))
        .map(|(_, flag)| format!("{flag}: "))
        .unwrap_or_default();
        format!("{flag}{s}")
    })?;
    let h = args.output_interval.unwrap_or(sim.dt());
    let duration = args.duration;
    let expected = (duration / h).ceil() as u64;
    if expected > 50_000_000 {
        return Err(format!(
            "--duration {duration} s / output interval {h} s gives {expected} rows; use a longer --output-interval"
        ));
    }
    let n = sim.model().mode_count();
    let spindle = sim.model().mount.is_some();
    let mut csv = Csv::create("--out", &args.out, &header(n, spindle))?;
    let keep = args.plot.is_some();
    let mut samples = Vec::new();
    let record = |sim: &Simulation,
                  t: f64,
                  csv: &mut Csv,
                  samples: &mut Vec<Sample>|
     -> Result<Outputs, String> {
        let o = sim.outputs();
        csv.row(&row(t, &o, spindle))?;
        if keep {
            samples.push(Sample {
                t,
                o: o.clone(),
                v: sim.modal_velocities(),
            });
        }
        Ok(o)
    };
    let mut last = record(&sim, 0.0, &mut csv, &mut samples)?;
    let mut max_tip = last.tip_deflection.abs();
    let bar = progress(expected, "simulate");
    // Communication points as FMPy's simulate_fmu places them: t_k = k h, the last one
    // clipped to the end time; each step is t_{k+1} − t_k.
    let (mut t, mut k, mut rows) = (0.0f64, 0u64, 1usize);
    while !(t > duration || isclose(t, duration)) {
        let mut next = (k + 1) as f64 * h;
        if next > duration && !isclose(next, duration) {
            next = duration;
        }
        sim.advance(next - t).map_err(|e| e.to_string())?;
        t = next;
        k += 1;
        last = record(&sim, t, &mut csv, &mut samples)?;
        max_tip = max_tip.max(last.tip_deflection.abs());
        rows += 1;
        bar.inc(1);
    }
    bar.finish_and_clear();
    csv.finish()?;
    if let Some(path) = &args.plot {
        plot_history(path, args, &samples)?;
    }
    let c = &last.coefficients;
    let loads = sim.load_evaluations();
    let reduced = loads.and_then(|(m, _)| m);
    let report = SimulateReport {
        out: args.out.display().to_string(),
        rows,
        dt: sim.dt(),
        output_interval: h,
        formulation: clap::ValueEnum::to_possible_value(&args.formulation)
            .map(|v| v.get_name().to_string())
            .unwrap_or_default(),
        time: t,
        CN: c.cn,
        CA: c.ca,
        CM: c.cm,
        CL: c.cl,
        CD: c.cd,
        CH: c.ch,
        hinge_moment: last.hinge_moment,
        tip_deflection: last.tip_deflection,
        tip_le_deflection: last.tip_le_deflection,
        tip_te_deflection: last.tip_te_deflection,
        tip_twist: last.tip_twist,
        x: last.x.clone(),
        max_abs_tip_deflection: max_tip,
        load_evaluations_exact: loads.map(|(_, e)| e.exact),
        load_evaluations_reduced: loads.map(|(_, e)| e.reduced),
        reduced_loads_radius: reduced.map(|m| m.radius),
        reduced_loads_error: reduced.map(|m| m.error()),
    };
    if args.common.json {
        print_json(&report)
    } else {
        print(&format!(
            "simulated {} s at M = {}, q = {} Pa, alpha = {} deg ({:?}, dt = {:.4e} s, output every {:.4e} s): {} rows -> {}\n  at t = {}: tip deflection {:.6e} m (max |.| {:.6e} m), CN {:.6e}, hinge moment {:.6e} N m\n",
            duration,
            args.condition.mach,
            args.condition.q,
            args.condition.alpha,
            args.formulation,
            report.dt,
            h,
            rows,
            report.out,
            t,
            report.tip_deflection,
            max_tip,
            report.CN,
            report.hinge_moment
        ))?;
        if let Some((m, e)) = loads {
            let model = m.map_or("exact loads".to_string(), |m| {
                format!(
                    "reduced-order loads in a trust radius of {:.3} mrad of local incidence (measured error {:.2e})",
                    m.radius * 1e3,
                    m.error()
                )
            });
            print(&format!(
                "  sub-iteration: {model}; load evaluations {} exact, {} reduced-order\n",
                e.exact, e.reduced
            ))?;
        }
        Ok(())
    }
}

fn plot_history(path: &std::path::Path, args: &SimulateArgs, s: &[Sample]) -> Result<(), String> {
    let line = |label: &str, k: usize, f: &dyn Fn(&Sample) -> f64| Layer::Line {
        label: Some(label.to_string()),
        points: s.iter().map(|p| (p.t, f(p))).collect(),
        color: color(k),
    };
    let phase = |m: usize| -> Figure {
        Figure::Xy(Panel {
            title: format!("phase plane, mode {}", m + 1),
            x_desc: format!("x{}", m + 1),
            y_desc: format!("dx{}/dt [1/s]", m + 1),
            layers: vec![
                Layer::Line {
                    label: None,
                    points: s.iter().map(|p| (p.o.x[m], p.v[m])).collect(),
                    color: color(m),
                },
                Layer::Markers {
                    label: Some("start".into()),
                    points: s.first().map(|p| (p.o.x[m], p.v[m])).into_iter().collect(),
                    color: color(3),
                },
            ],
        })
    };
    let n = s.first().map_or(0, |p| p.o.x.len());
    let mut panels = vec![
        Figure::Xy(Panel {
            title: "tip deflection".into(),
            x_desc: "t [s]".into(),
            y_desc: "w [mm]".into(),
            layers: vec![
                line("mid-chord", 0, &|p| 1e3 * p.o.tip_deflection),
                line("leading edge", 1, &|p| 1e3 * p.o.tip_le_deflection),
                line("trailing edge", 2, &|p| 1e3 * p.o.tip_te_deflection),
            ],
        }),
        Figure::Xy(Panel {
            title: "tip twist".into(),
            x_desc: "t [s]".into(),
            y_desc: "twist [deg]".into(),
            layers: vec![line("twist", 4, &|p| p.o.tip_twist.to_degrees())],
        }),
        Figure::Xy(Panel {
            title: "force and moment coefficients".into(),
            x_desc: "t [s]".into(),
            y_desc: "coefficient".into(),
            layers: vec![
                line("CN", 0, &|p| p.o.coefficients.cn),
                line("CM", 1, &|p| p.o.coefficients.cm),
                line("CH", 2, &|p| p.o.coefficients.ch),
            ],
        }),
        Figure::Xy(Panel {
            title: "hinge moment".into(),
            x_desc: "t [s]".into(),
            y_desc: "H [N m]".into(),
            layers: vec![line("hinge moment", 3, &|p| p.o.hinge_moment)],
        }),
    ];
    panels.extend((0..n.min(2)).map(phase));
    let c = &args.condition;
    plot::draw(
        path,
        (1300, 1350),
        &format!(
            "aerofin simulate: M = {}, q = {} kPa, alpha = {} deg ({:?})",
            c.mach,
            c.q / 1e3,
            c.alpha,
            args.formulation
        ),
        (3, 2),
        &panels,
    )
}
