//! `aerofin`: the command-line tool of AeroelasticFin (its interface follows the project's
//! interface specification, kept outside the repository; the fin file format is documented
//! in `docs/fin-format.md`).
//!
//! Subcommands: `modes`, `steady`, `simulate`, `flutter`, `envelope`, `lco`, `linearize`. Each takes `--fin
//! FILE.json` (default: the embedded ATM wing) and `--json`. `steady` and `simulate` go
//! through [`aerofin::coupling::simulation::Simulation`], the code the FMU runs, so that
//! their numbers equal the FMU's bitwise.

mod args;
mod flutter;
mod lco;
mod linearize;
mod output;
mod plot;
mod simulate;
mod steady;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

const EXAMPLES: &str = "\
Examples:
  aerofin modes
  aerofin modes --fin my_fin.json --json --plot modes.png
  aerofin steady --mach 2.51 --q 50000 --alpha 0.5
  aerofin simulate --mach 2.51 --q 80000 --alpha 0.5 --duration 0.2 --perturb-velocity 0.5 --out run.csv --plot run.png
  aerofin flutter --mach 2.51 --alpha 0 --plot flutter.png --csv sweep.csv
  aerofin envelope --mach 1.5:3.5:0.5 --alpha 0,2,4 --csv envelope.csv --plot envelope.png

Angles are in degrees on the command line (the FMU uses rad). A fin definition file is JSON:
  {\"planform\": {\"root_chord\": 0.1, \"tip_chord\": 0.1, \"span\": 0.22, \"sweep_le\": 30.0},
   \"section\": {\"thickness\": 0.002, \"le_bevel\": 0.015, \"te_bevel\": 0.015},
   \"material\": {\"youngs_modulus\": 73.1e9, \"poisson_ratio\": 0.33, \"density\": 2780.0},
   \"mesh\": {\"chordwise\": 20, \"spanwise\": 44}, \"modes\": 6, \"hinge\": {\"x_root\": 0.05},
   \"mount\": {\"kind\": \"clamped\"}}
Missing keys take these defaults; unknown keys are an error. An all-movable fin:
   \"mount\": {\"kind\": \"spindle\", \"hinge_stiffness\": 800.0, \"hinge_damping\": 0.0,
             \"freeplay\": 0.0, \"spindle_inertia\": 0.0}   (docs/mount.md)
Every key with its unit, default and limit: docs/fin-format.md in the repository (examples:
examples/fins/*.json).";

#[derive(Parser)]
#[command(
    name = "aerofin",
    version,
    about = "Supersonic aeroelastic fin model (shock-expansion + local piston theory): modes, loads, time histories, flutter",
    after_help = EXAMPLES
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Natural frequencies [Hz] and mass [kg] of the fin on its mount; for a spindle also the
    /// pitch DOF, I_h, I_s, the rigid pitch frequency and the in-gap frequencies; optional
    /// mode-shape plot.
    #[command(
        allow_negative_numbers = true,
        after_help = "Examples:\n  aerofin modes --json\n  aerofin modes --fin fin.json --plot modes.png\n  aerofin modes --fin spindle_fin.json --basis-error"
    )]
    Modes(steady::ModesArgs),
    /// Steady loads and coefficients, rigid or at the static aeroelastic equilibrium.
    #[command(
        allow_negative_numbers = true,
        after_help = "Examples:\n  aerofin steady --mach 2.51 --q 50000 --alpha 0.5 --json\n  aerofin steady --mach 2.51 --q 108000 --alpha 0.5 --rigid"
    )]
    Steady(steady::SteadyArgs),
    /// Time history of the coupled nonlinear model (the FMU's solver) to CSV, optional PNG.
    #[command(
        allow_negative_numbers = true,
        after_help = "Examples:\n  aerofin simulate --mach 2.51 --q 50000 --alpha 0.5 --duration 0.5 --out run.csv\n  aerofin simulate --mach 2.51 --q 80000 --alpha 0 --duration 0.2 --perturb-mode 1 --perturb-velocity 0.5 --formulation linearised --output-interval 1e-3 --out run.csv --plot run.png --json\n\nCSV columns: time, x1..xN, tip_deflection, tip_le_deflection, tip_te_deflection, tip_twist,\nCN, CA, CM, CL, CD, CH, hinge_moment (SI units, twist in rad)."
    )]
    Simulate(simulate::SimulateArgs),
    /// Flutter dynamic pressure, frequency and coupling modes; root locus over q.
    #[command(
        allow_negative_numbers = true,
        after_help = "Examples:\n  aerofin flutter --mach 2.51 --alpha 0\n  aerofin flutter --mach 2.0 --alpha 1 --q-min 0 --q-max 200000 --steps 41 --json --csv sweep.csv --plot flutter.png"
    )]
    Flutter(flutter::FlutterArgs),
    /// Flutter boundary over a Mach x incidence grid (progress bar on a terminal).
    #[command(
        allow_negative_numbers = true,
        after_help = "Examples:\n  aerofin envelope --mach 2,2.5,3 --alpha 0\n  aerofin envelope --mach 1.5:3.5:0.25 --alpha -2:4:2 --jobs 2 --csv envelope.csv --plot envelope.png"
    )]
    Envelope(flutter::EnvelopeArgs),
    /// Free-play limit cycles of a spindle-mounted fin (shooting for the periodic orbit with
    /// Floquet stability, or the describing function): amplitude against q, or the cycles at
    /// one q.
    #[command(
        allow_negative_numbers = true,
        after_help = "Examples:\n  aerofin lco --fin spindle.json --mach 2.51 --alpha 0 --q-max 120000 --plot lco.png\n  aerofin lco --fin spindle.json --mach 2.51 --alpha 0 --q 65000 --json"
    )]
    Lco(lco::LcoArgs),
    /// The continuous-time linear state-space model (A, B, C, D) about the static
    /// equilibrium: states (modal displacements, velocities, the lifting-surface
    /// correction's lag states), inputs (alpha, delta [rad]), outputs (tip deflections and
    /// twist, hinge moment, CN, CM, CH, fin rotation, actuator moment), exact derivatives.
    #[command(
        allow_negative_numbers = true,
        after_help = "Examples:\n  aerofin linearize --mach 2.51 --q 50000 --alpha 1 --json > lin.json\n  aerofin linearize --fin examples/fins/atm_spindle.json --mach 2.51 --q 50000 --alpha 3 --delta 0 --out lin.npz\n\nPython: m = numpy.load('lin.npz'); m['A'], m['B'], m['C'], m['D'], m['outputs'], m['output_units']."
    )]
    Linearize(linearize::LinearizeArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Modes(a) => steady::modes(a),
        Command::Steady(a) => steady::steady(a),
        Command::Simulate(a) => simulate::simulate(a),
        Command::Flutter(a) => flutter::flutter(a),
        Command::Envelope(a) => flutter::envelope(a),
        Command::Lco(a) => lco::lco(a),
        Command::Linearize(a) => linearize::linearize(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
