//! `aerofin modes` and `aerofin steady`.

use crate::args::{Common, Condition, ModelSettings};
use crate::output::{print, print_json};
use crate::plot::{self, Cell, Field, Figure};
use aerofin::aerodynamics::loads::AeroSettings;
use aerofin::coupling::loads::correction::ModalCorrection;
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::simulation::{Simulation, SimulationSettings};
use aerofin::geometry::{Fin, MountKind};
use aerofin::structure::modes::ModalBasis;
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
    /// Spindle fin: also solve the full-order model in both actuator states (contact and
    /// in-gap) and compare its frequencies with the modal basis (two more eigensolutions).
    #[arg(long)]
    pub basis_error: bool,
}

#[derive(Serialize)]
struct ModesReport {
    frequencies_hz: Vec<f64>,
    mass_kg: f64,
    dof: usize,
    /// "clamped" or "spindle".
    mount: MountKind,
    /// Aerodynamic static-correction vectors in the basis (fin key `aero_vectors`; their
    /// frequencies are Ritz values, not natural frequencies).
    aero_vectors: usize,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    spindle: Option<SpindleReport>,
}

/// The spindle's part of `aerofin modes`.
#[derive(Serialize)]
struct SpindleReport {
    /// Index of the pitch DOF θ (the last DOF, 0-based).
    pitch_dof: usize,
    /// θ component of each mode [rad per unit modal coordinate].
    pitch_rad: Vec<f64>,
    /// I_h: the fin's moment of inertia about the hinge axis (lumped mass) [kg·m²].
    hinge_inertia_kg_m2: f64,
    /// I_s: spindle and actuator inertia [kg·m²].
    spindle_inertia_kg_m2: f64,
    /// k_θ [N·m/rad], c_θ [N·m·s/rad], g [rad].
    hinge_stiffness_n_m_per_rad: f64,
    hinge_damping_n_m_s_per_rad: f64,
    freeplay_rad: f64,
    /// √(k_θ/(I_h + I_s))/2π [Hz].
    rigid_pitch_frequency_hz: f64,
    /// Whether the basis holds the in-gap rigid pitch.
    in_gap_shape: bool,
    /// The kind of basis (`docs/mount.md`, `docs/freeplay.md`).
    basis: &'static str,
    /// Frequencies of the basis in the in-gap state (k_θ inactive) [Hz].
    in_gap_frequencies_hz: Vec<f64>,
    /// With `--basis-error`: the full-order frequencies in both states.
    #[serde(skip_serializing_if = "Option::is_none")]
    basis_error: Option<BasisErrorReport>,
}

#[derive(Serialize)]
struct BasisErrorReport {
    contact_full_hz: Vec<f64>,
    in_gap_full_hz: Vec<f64>,
}

/// Natural frequencies, mass, the spindle's pitch data, and optionally the mode-shape
/// plot and the basis error.
pub fn modes(args: &ModesArgs) -> Result<(), String> {
    let fin = args.common.load_fin()?;
    let model = AeroelasticModel::new(&fin, AeroSettings::default()).map_err(|e| e.to_string())?;
    let s = &model.structure;
    let spindle = match (s.spindle, s.pitch_dof) {
        (Some(sp), Some(pitch_dof)) => {
            let basis_error = if args.basis_error {
                let e = model.modes.basis_error(s).map_err(|e| e.to_string())?;
                Some(BasisErrorReport {
                    contact_full_hz: e.contact_full_hz,
                    in_gap_full_hz: e.in_gap_full_hz,
                })
            } else {
                None
            };
            let inertia = s.hinge_inertia + sp.spindle_inertia;
            Some(SpindleReport {
                pitch_dof,
                pitch_rad: model.modes.pitch.clone(),
                hinge_inertia_kg_m2: s.hinge_inertia,
                spindle_inertia_kg_m2: sp.spindle_inertia,
                hinge_stiffness_n_m_per_rad: sp.hinge_stiffness,
                hinge_damping_n_m_s_per_rad: sp.hinge_damping,
                freeplay_rad: sp.freeplay,
                rigid_pitch_frequency_hz: (sp.hinge_stiffness / inertia).sqrt()
                    / (2.0 * std::f64::consts::PI),
                in_gap_shape: model.modes.basis != ModalBasis::Eigenvectors,
                basis: match model.modes.basis {
                    ModalBasis::Eigenvectors => "contact eigenvectors",
                    ModalBasis::ContactModesAndInGapShape => {
                        "contact modes + the rigid pitch (Rayleigh-Ritz)"
                    }
                    ModalBasis::ContactModesAndActuatorRitzVectors => {
                        "contact modes below the rigid-pitch frequency + the rigid pitch + the actuator's Ritz vectors (Rayleigh-Ritz)"
                    }
                },
                in_gap_frequencies_hz: model.modes.in_gap_frequencies_hz(),
                basis_error,
            })
        }
        _ if args.basis_error => {
            return Err(
                "--basis-error: the fin is clamped (mount.kind = \"clamped\"); its modes are eigenvectors, checked by their residuals".into(),
            )
        }
        _ => None,
    };
    let report = ModesReport {
        frequencies_hz: model.modes.frequencies_hz(),
        mass_kg: s.total_mass,
        dof: s.dof_count(),
        mount: fin.definition().mount.kind,
        aero_vectors: model.modes.load_corrections,
        spindle,
    };
    if let Some(path) = &args.plot {
        plot_modes(path, &model, &report.frequencies_hz)?;
    }
    if args.common.json {
        print_json(&report)
    } else {
        print(&modes_text(&fin, &report))
    }
}

/// The text summary of `aerofin modes`.
fn modes_text(fin: &Fin, report: &ModesReport) -> String {
    let m = &fin.definition().mesh;
    let mut s = format!(
        "fin mass: {:.5} kg   mesh {} x {} ({} DOF)\n",
        report.mass_kg, m.chordwise, m.spanwise, report.dof
    );
    if report.aero_vectors > 0 {
        s += &format!(
            "basis: {} vectors, {} of them aerodynamic static-correction vectors (aero_vectors; Rayleigh-Ritz: the frequencies are Ritz values)\n",
            report.frequencies_hz.len(),
            report.aero_vectors
        );
    }
    let Some(sp) = &report.spindle else {
        s += "mount: clamped\nmode   frequency [Hz]\n";
        for (k, f) in report.frequencies_hz.iter().enumerate() {
            s += &format!("{:>4}   {:>12.3}\n", k + 1, f);
        }
        return s;
    };
    s += &format!(
        "mount: spindle at x_h = {} m   k_theta = {} N m/rad   c_theta = {} N m s/rad   free-play = {} rad\n\
         I_h = {:.5e} kg m^2 (fin about the hinge axis)   I_s = {:.5e} kg m^2   rigid pitch frequency sqrt(k/(I_h + I_s))/2pi = {:.3} Hz\n\
         pitch DOF: {} (theta, last)   basis: {}\n",
        fin.definition().hinge.x_root,
        sp.hinge_stiffness_n_m_per_rad,
        sp.hinge_damping_n_m_s_per_rad,
        sp.freeplay_rad,
        sp.hinge_inertia_kg_m2,
        sp.spindle_inertia_kg_m2,
        sp.rigid_pitch_frequency_hz,
        sp.pitch_dof,
        sp.basis
    );
    s += "mode   contact [Hz]   in-gap [Hz]   theta [rad/unit]";
    if sp.basis_error.is_some() {
        s += "   full-order contact [Hz]   full-order in-gap [Hz]";
    }
    s += "\n";
    for (k, f) in report.frequencies_hz.iter().enumerate() {
        s += &format!(
            "{:>4}   {:>12.3}   {:>11.3}   {:>+16.5e}",
            k + 1,
            f,
            sp.in_gap_frequencies_hz[k],
            sp.pitch_rad[k]
        );
        if let Some(e) = &sp.basis_error {
            s += &format!(
                "   {:>23.3}   {:>22.3}",
                e.contact_full_hz[k], e.in_gap_full_hz[k]
            );
        }
        s += "\n";
    }
    s
}

/// One panel per mode: w over the planform (x streamwise, y spanwise), normalised to the
/// largest |w| of the mode.
fn plot_modes(path: &std::path::Path, model: &AeroelasticModel, f: &[f64]) -> Result<(), String> {
    let s = &model.structure;
    let mesh = &s.mesh;
    let n = model.mode_count();
    let panels: Vec<Figure> = (0..n)
        .map(|k| {
            let phi = model.modes.shape(k);
            let w_max = (0..mesh.node_count())
                .map(|i| s.node_w(i, phi).abs())
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE);
            let mut cells = Vec::with_capacity(mesh.element_count());
            for j in 0..mesh.n_s {
                for i in 0..mesh.n_c {
                    let nodes = mesh.element_nodes(i, j);
                    let w = nodes.iter().map(|&a| s.node_w(a, phi)).sum::<f64>() / 4.0;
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
        &format!(
            "Modes of the {} fin (w normalised; blue -1, red +1)",
            if s.pitch_dof.is_some() {
                "spindle-mounted"
            } else {
                "clamped"
            }
        ),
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
    /// fin rotation θ about the hinge axis [rad] (spindle mount; 0 when clamped)
    fin_rotation: f64,
    /// the actuator's moment on the fin about the hinge axis [N·m] (spindle; 0 clamped)
    actuator_moment: f64,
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
            "{} loads at M = {}, q = {} Pa, alpha = {} deg\n  CN {:.6e}  CA {:.6e}  CM {:.6e}  CL {:.6e}  CD {:.6e}  CH {:.6e}\n  hinge moment {:.6e} N m   tip deflection {:.6e} m   tip twist {:.6e} deg\n  fin rotation {:.6e} deg   actuator moment {:.6e} N m\n  x = [{}]\n  Q = [{}]\n",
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
            report.fin_rotation.to_degrees(),
            report.actuator_moment,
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
        let correction = ModalCorrection::for_model(model, fs.mach, args.condition.temperature)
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
            fin_rotation: 0.0,
            actuator_moment: model.mount.as_ref().map_or(0.0, |m| {
                m.moment(0.0, 0.0, args.condition.delta.to_radians())
            }),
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
        fin_rotation: o.fin_rotation,
        actuator_moment: o.actuator_moment,
        x: o.x.clone(),
        Q: ws.q.clone(),
    })
}
