//! `aerofin modes` and `aerofin steady`.

use crate::args::{Common, Condition, ModelSettings};
use crate::output::{print, print_json};
use crate::plot::{self, Cell, Field, Figure};
use aerofin::aerodynamics::loads::AeroSettings;
use aerofin::coupling::aeroelastic::AeroelasticModel;
use aerofin::coupling::correction::ModalCorrection;
use aerofin::coupling::simulation::{Simulation, SimulationSettings};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::Arc;

/// `aerofin modes`.
#[derive(Args, Debug)]
pub struct ModesArgs {
    #[command(flatten)]
    pub common: Common,
    /// Also draw the mode shapes (transverse deflection over the planform) as PNG.
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

#[derive(Serialize)]
struct ModesReport {
    frequencies_hz: Vec<f64>,
    mass_kg: f64,
    dof: usize,
}

/// Natural frequencies, mass, and optionally the mode-shape plot.
pub fn modes(args: &ModesArgs) -> Result<(), String> {
    let fin = args.common.load_fin()?;
    let model = AeroelasticModel::new(&fin, AeroSettings::default()).map_err(|e| e.to_string())?;
    let report = ModesReport {
        frequencies_hz: model.modes.frequencies_hz(),
        mass_kg: model.structure.total_mass,
        dof: model.structure.dof_count(),
    };
    if let Some(path) = &args.plot {
        plot_modes(path, &model, &report.frequencies_hz)?;
    }
    if args.common.json {
        print_json(&report)
    } else {
        let m = &fin.definition().mesh;
        let mut s = format!(
            "fin mass: {:.5} kg   mesh {} x {} ({} DOF)\nmode   frequency [Hz]\n",
            report.mass_kg, m.chordwise, m.spanwise, report.dof
        );
        for (k, f) in report.frequencies_hz.iter().enumerate() {
            s += &format!("{:>4}   {:>12.3}\n", k + 1, f);
        }
        print(&s)
    }
}

/// One panel per mode: w over the planform (x streamwise, y spanwise), normalised to the
/// largest |w| of the mode.
fn plot_modes(path: &std::path::Path, model: &AeroelasticModel, f: &[f64]) -> Result<(), String> {
    let mesh = &model.structure.mesh;
    let n = model.mode_count();
    let panels: Vec<Figure> = (0..n)
        .map(|k| {
            let w_max = (0..mesh.node_count())
                .map(|i| model.mode_w(i, k).abs())
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE);
            let mut cells = Vec::with_capacity(mesh.element_count());
            for j in 0..mesh.n_s {
                for i in 0..mesh.n_c {
                    let nodes = mesh.element_nodes(i, j);
                    let w = nodes.iter().map(|&a| model.mode_w(a, k)).sum::<f64>() / 4.0;
                    cells.push(Cell {
                        polygon: nodes.iter().map(|&a| (mesh.x[a], mesh.y[a])).collect(),
                        value: w / w_max,
                        label: None,
                    });
                }
            }
            Figure::Field(Field {
                title: format!("mode {}: {:.1} Hz", k + 1, f[k]),
                x_desc: "x [m]".into(),
                y_desc: "y [m]".into(),
                cells,
                diverging: true,
                equal_aspect: true,
            })
        })
        .collect();
    let cols = n.clamp(1, 3);
    let rows = n.div_ceil(cols);
    plot::draw(
        path,
        (400 * cols as u32, 380 * rows as u32),
        "Normal modes of the clamped fin (w normalised; blue -1, red +1)",
        (rows, cols),
        &panels,
    )
}

/// `aerofin steady`.
#[derive(Args, Debug)]
pub struct SteadyArgs {
    #[command(flatten)]
    pub common: Common,
    #[command(flatten)]
    pub condition: Condition,
    #[command(flatten)]
    pub model: ModelSettings,
    /// Undeformed fin (default: static aeroelastic equilibrium).
    #[arg(long)]
    pub rigid: bool,
}

#[derive(Serialize)]
#[allow(non_snake_case)]
struct SteadyReport {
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
    Q: Vec<f64>,
}

/// Loads at the static equilibrium (or rigid), through [`Simulation`] exactly as the FMU
/// builds its initial state, so that `aerofin steady` equals the FMU's outputs at t = 0
/// bitwise.
pub fn steady(args: &SteadyArgs) -> Result<(), String> {
    args.condition.validate()?;
    args.model.validate()?;
    let fin = args.common.load_fin()?;
    let model =
        Arc::new(AeroelasticModel::new(&fin, args.model.aero()).map_err(|e| e.to_string())?);
    let report = steady_report(&model, args)?;
    if args.common.json {
        print_json(&report)
    } else {
        let c = &args.condition;
        print(&format!(
            "{} loads at M = {}, q = {} Pa, alpha = {} deg\n  CN {:.6e}  CA {:.6e}  CM {:.6e}  CL {:.6e}  CD {:.6e}  CH {:.6e}\n  hinge moment {:.6e} N m   tip deflection {:.6e} m   tip twist {:.6e} deg\n  x = [{}]\n  Q = [{}]\n",
            if args.rigid { "rigid" } else { "static-equilibrium" },
            c.mach,
            c.q,
            c.alpha,
            report.CN,
            report.CA,
            report.CM,
            report.CL,
            report.CD,
            report.CH,
            report.hinge_moment,
            report.tip_deflection,
            report.tip_twist.to_degrees(),
            list(&report.x),
            list(&report.Q)
        ))
    }
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.6e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn steady_report(model: &Arc<AeroelasticModel>, args: &SteadyArgs) -> Result<SteadyReport, String> {
    let n = model.mode_count();
    let zero = vec![0.0; n];
    let fs = args.condition.free_stream()?;
    let mut ws = model.workspace::<f64>();
    if args.rigid {
        // The loads of the undeformed fin: the FMU's start with
        // solver.start_at_equilibrium = false (the same load evaluation at x = ẋ = 0), here
        // without requiring a static equilibrium to exist.
        let mut r = model
            .modal_loads(&fs, &zero, &zero, &mut ws)
            .map_err(|e| e.to_string())?;
        // the lifting-surface correction's steady part at x = 0: the incidence's
        let correction = ModalCorrection::for_model(&model, fs.mach, args.condition.temperature)
            .map_err(|e| e.to_string())?;
        if let Some(ops) = correction.map(|c| c.operators(&fs)) {
            let f = ops.steady_force(&zero);
            ws.q.iter_mut().zip(&f).for_each(|(q, f)| *q += f);
            ops.correct_resultants(&f, model.aero.hinge_x, &mut r);
        }
        let c = model.aero.coefficients(&fs, &r);
        let tip = model.tip_response(&zero);
        return Ok(SteadyReport {
            CN: c.cn,
            CA: c.ca,
            CM: c.cm,
            CL: c.cl,
            CD: c.cd,
            CH: c.ch,
            hinge_moment: r.hinge_moment,
            tip_deflection: tip.mid_chord,
            tip_le_deflection: tip.leading_edge,
            tip_te_deflection: tip.trailing_edge,
            tip_twist: tip.twist,
            x: zero,
            Q: ws.q.clone(),
        });
    }
    let settings = SimulationSettings {
        aero: args.model.aero(),
        structural_damping: args.model.structural_damping,
        start_at_equilibrium: true,
        static_temperature: args.condition.temperature,
        ..SimulationSettings::default()
    };
    let sim = Simulation::with_model(model.clone(), settings, args.condition.inputs())
        .map_err(|e| e.to_string())?;
    let o = sim.outputs();
    // Generalised forces at the equilibrium (ẋ = 0), with the correction's steady part.
    model
        .modal_loads(&fs, &o.x, &zero, &mut ws)
        .map_err(|e| e.to_string())?;
    if let Some(c) = sim.correction() {
        let f = c.operators(&fs).steady_force(&o.x);
        ws.q.iter_mut().zip(&f).for_each(|(q, f)| *q += f);
    }
    let c = &o.coefficients;
    Ok(SteadyReport {
        CN: c.cn,
        CA: c.ca,
        CM: c.cm,
        CL: c.cl,
        CD: c.cd,
        CH: c.ch,
        hinge_moment: o.hinge_moment,
        tip_deflection: o.tip_deflection,
        tip_le_deflection: o.tip_le_deflection,
        tip_te_deflection: o.tip_te_deflection,
        tip_twist: o.tip_twist,
        x: o.x.clone(),
        Q: ws.q.clone(),
    })
}
