//! Argument groups shared by the subcommands, and their conversion into the model's types.

use aerofin::aerodynamics::loads::AeroSettings;
use aerofin::aerodynamics::strip::piston_coefficients::CoefficientSet;
use aerofin::aerodynamics::strip::piston_theory::{PistonDownwash, PistonOrder};
use aerofin::aerodynamics::Aerodynamics;
use aerofin::coupling::simulation::Formulation;
use aerofin::geometry::Fin;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// Where the fin definition format is documented (in the repository).
pub const FIN_FORMAT_DOC: &str = "docs/fin-format.md";

/// `--fin` and `--json`, taken by every subcommand.
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// Fin definition file (JSON; every key, unit, default and limit in docs/fin-format.md
    /// of the repository; missing keys take the defaults, unknown keys are an error).
    /// Default: the embedded ATM wing.
    #[arg(long, value_name = "FILE")]
    pub fin: Option<PathBuf>,
    /// Machine-readable JSON on stdout instead of the text summary.
    #[arg(long)]
    pub json: bool,
}

impl Common {
    /// The fin of `--fin`, or the default ATM wing. Errors name the file and the problem.
    pub fn load_fin(&self) -> Result<Fin, String> {
        match &self.fin {
            None => Ok(Fin::default()),
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .map_err(|e| format!("--fin {}: cannot read the file: {e}", path.display()))?;
                Fin::from_json(&text).map_err(|e| {
                    format!(
                        "--fin {}: {e} (the fin definition format: {FIN_FORMAT_DOC})",
                        path.display()
                    )
                })
            }
        }
    }
}

/// A flight condition: `--mach`, `--q`, `--alpha`, `--temperature`.
#[derive(Args, Debug, Clone, Copy)]
pub struct Condition {
    /// Free-stream Mach number (> 1).
    #[arg(long, value_name = "M")]
    pub mach: f64,
    /// Dynamic pressure q∞ [Pa] (>= 0).
    #[arg(long, value_name = "Q")]
    pub q: f64,
    /// Incidence α [deg].
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub alpha: f64,
    /// Static temperature T∞ [K] (default: the standard atmosphere at P∞).
    #[arg(long, value_name = "K")]
    pub temperature: Option<f64>,
    /// Actuator command δ [deg] of a spindle-mounted fin (ignored by a clamped one).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_hyphen_values = true
    )]
    pub delta: f64,
}

/// Piston-theory coefficient set (physics.md §4.3, the project's physics specification,
/// kept outside the repository).
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Coefficients {
    /// Van Dyke / Donovan: exact isentropic turn through third order.
    #[default]
    VanDyke,
    /// Lighthill's hypersonic limit.
    Lighthill,
    /// MSC NASTRAN: Van Dyke c1, c2 with Lighthill c3.
    Nastran,
    /// Van Dyke with the oblique-shock third-order correction.
    ShockCorrected,
}

/// Which aerodynamics (the FMU's `solver.aerodynamics`).
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AerodynamicsArg {
    /// SE/LPT plus the linear supersonic lifting-surface correction (tip and root Mach
    /// cones, sweep, frequency dependence).
    #[default]
    LiftingSurface,
    /// SE/LPT on 2-D strips alone.
    Strip,
}

/// The steady downwash w0 of local piston theory (the FMU's `solver.piston_downwash`).
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PistonDownwashArg {
    /// w0 = 0: the SE flow is tangent to the deformed surface; LPT sees the motion only.
    #[default]
    Motion,
    /// w0 = V_SE tan(surface inclination), the dissertation's form (counts the steady turn
    /// twice; for comparison).
    Inclination,
}

/// Aerodynamic and structural model settings (the FMU's `solver.*` parameters).
#[derive(Args, Debug, Clone, Copy)]
pub struct ModelSettings {
    /// Aerodynamics: SE/LPT with the lifting-surface correction, or strips alone.
    #[arg(long, value_enum, value_name = "METHOD", default_value_t = AerodynamicsArg::LiftingSurface)]
    pub aerodynamics: AerodynamicsArg,
    /// Mach boxes along the root chord of the lifting-surface correction.
    #[arg(long, value_name = "N", default_value_t = aerofin::aerodynamics::lifting_surface::DEFAULT_BOXES as u32,
          value_parser = clap::value_parser!(u32).range(8..=400))]
    pub boxes: u32,
    /// Lag terms of the correction's rational function approximation (0-4).
    #[arg(long, value_name = "N", default_value_t = aerofin::aerodynamics::lifting_surface::rational_fit::DEFAULT_LAGS as u8,
          value_parser = clap::value_parser!(u8).range(0..=4))]
    pub lags: u8,
    /// Steady downwash w0 of the piston-theory expansion.
    #[arg(long, value_enum, value_name = "W0", default_value_t = PistonDownwashArg::Motion)]
    pub piston_downwash: PistonDownwashArg,
    /// Order of the piston-theory increment (1, 2 or 3).
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = clap::value_parser!(u8).range(1..=3))]
    pub piston_order: u8,
    /// Piston-theory coefficient set.
    #[arg(long, value_enum, value_name = "SET", default_value_t = Coefficients::VanDyke)]
    pub coefficients: Coefficients,
    /// Modal structural damping ratio ζ_s, in [0, 1).
    #[arg(long, value_name = "ZETA", default_value_t = 0.0)]
    pub structural_damping: f64,
}

impl ModelSettings {
    /// The aerodynamic settings.
    pub fn aero(&self) -> AeroSettings {
        AeroSettings {
            // Cannot fail: clap admits only 1..=3 (value_parser range).
            piston_order: PistonOrder::from_number(i64::from(self.piston_order))
                .unwrap_or_default(),
            coefficients: match self.coefficients {
                Coefficients::VanDyke => CoefficientSet::VanDyke,
                Coefficients::Lighthill => CoefficientSet::Lighthill,
                Coefficients::Nastran => CoefficientSet::Nastran,
                Coefficients::ShockCorrected => CoefficientSet::ShockCorrected,
            },
            piston_downwash: match self.piston_downwash {
                PistonDownwashArg::Motion => PistonDownwash::Motion,
                PistonDownwashArg::Inclination => PistonDownwash::SurfaceInclination,
            },
            aerodynamics: match self.aerodynamics {
                AerodynamicsArg::LiftingSurface => Aerodynamics::LiftingSurface {
                    boxes: self.boxes as usize,
                    lags: usize::from(self.lags),
                },
                AerodynamicsArg::Strip => Aerodynamics::Strip,
            },
        }
    }

    /// Checks `--structural-damping`.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.structural_damping.is_finite() && (0.0..1.0).contains(&self.structural_damping)) {
            return Err(format!(
                "--structural-damping {} is outside [0, 1)",
                self.structural_damping
            ));
        }
        Ok(())
    }
}

/// Time-domain formulation.
#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FormulationArg {
    /// Nonlinear, modal coordinates.
    #[default]
    Modal,
    /// Nonlinear, all free degrees of freedom.
    FullOrder,
    /// Linearised about the static equilibrium (exact discretisation).
    Linearised,
}

impl From<FormulationArg> for Formulation {
    fn from(f: FormulationArg) -> Self {
        match f {
            FormulationArg::Modal => Formulation::Modal,
            FormulationArg::FullOrder => Formulation::FullOrder,
            FormulationArg::Linearised => Formulation::Linearised,
        }
    }
}

/// The flutter search range: `--q-min`, `--q-max`, `--steps`.
#[derive(Args, Debug, Clone, Copy)]
pub struct SweepRange {
    /// Lowest dynamic pressure of the sweep [Pa].
    #[arg(long, value_name = "Q", default_value_t = 0.0)]
    pub q_min: f64,
    /// Highest dynamic pressure of the sweep [Pa]. Default: the FMU's range, 500 kPa, or
    /// less without --temperature so that P∞ stays within the standard atmosphere
    /// (q ≤ γ/2 M² p_SL).
    #[arg(long, value_name = "Q")]
    pub q_max: Option<f64>,
    /// Number of sweep points (>= 2) before the flutter point is refined.
    #[arg(long, value_name = "N", default_value_t = 26, value_parser = clap::value_parser!(u32).range(2..=10_000))]
    pub steps: u32,
}

impl SweepRange {
    /// The upper end of the sweep at Mach `mach` (the FMU's default when not given).
    pub fn q_max(&self, mach: f64, temperature: Option<f64>) -> f64 {
        use aerofin::coupling::simulation::FLUTTER_Q_MAX;
        self.q_max.unwrap_or_else(|| {
            if temperature.is_some() {
                FLUTTER_Q_MAX
            } else {
                FLUTTER_Q_MAX
                    .min(aerofin::aerodynamics::gas::free_stream::highest_dynamic_pressure(mach))
            }
        })
    }

    /// Checks the range at Mach `mach`.
    pub fn validate(&self, mach: f64, temperature: Option<f64>) -> Result<(), String> {
        let q_max = self.q_max(mach, temperature);
        if !(self.q_min.is_finite() && self.q_min >= 0.0) {
            return Err(format!("--q-min {} must be finite and >= 0 Pa", self.q_min));
        }
        if !(q_max.is_finite() && q_max > self.q_min) {
            return Err(format!(
                "--q-max {q_max} must be finite and greater than --q-min {}",
                self.q_min
            ));
        }
        Ok(())
    }
}

/// Checks a Mach number given on the command line.
pub fn check_mach(flag: &str, mach: f64) -> Result<(), String> {
    if !(mach.is_finite() && mach > 1.0) {
        return Err(format!("{flag} {mach} is not supersonic: Mach must be > 1"));
    }
    Ok(())
}

/// Checks a static temperature given on the command line.
pub fn check_temperature(t: Option<f64>) -> Result<(), String> {
    match t {
        Some(t) if !(t.is_finite() && t > 0.0) => {
            Err(format!("--temperature {t} K must be finite and > 0"))
        }
        _ => Ok(()),
    }
}

impl Condition {
    /// Checks the flags that do not need the model.
    pub fn validate(&self) -> Result<(), String> {
        check_mach("--mach", self.mach)?;
        if !(self.q.is_finite() && self.q >= 0.0) {
            return Err(format!("--q {} Pa must be finite and >= 0", self.q));
        }
        if !self.alpha.is_finite() {
            return Err(format!("--alpha {} deg must be finite", self.alpha));
        }
        if !self.delta.is_finite() {
            return Err(format!("--delta {} deg must be finite", self.delta));
        }
        check_temperature(self.temperature)
    }

    /// The free stream of the condition.
    pub fn free_stream(
        &self,
    ) -> Result<aerofin::aerodynamics::gas::free_stream::FreeStream, String> {
        use aerofin::aerodynamics::gas::free_stream::{FlowCondition, FreeStream};
        FreeStream::new(FlowCondition {
            mach: self.mach,
            dynamic_pressure: self.q,
            alpha: self.alpha.to_radians(),
            static_temperature: self.temperature,
        })
        .map_err(|e| e.to_string())
    }

    /// The model's inputs (incidence in rad).
    pub fn inputs(&self) -> aerofin::coupling::simulation::Inputs {
        aerofin::coupling::simulation::Inputs {
            mach: self.mach,
            q: self.q,
            alpha: self.alpha.to_radians(),
            delta: self.delta.to_radians(),
        }
    }
}
