//! The state matrices of the random-fin campaign (issue 11's generator,
//! `tests/campaign/generator.rs`) as inputs of the eigen-solver comparison of
//! docs/numerics.md: for each of [`SAMPLES`] seeds from [`FIRST_SEED`], the fin, its
//! aerodynamic settings and its flight condition (M 1.2–5, α 0–5°, q 0–150 kPa, clamped or
//! on a spindle) drawn by the campaign, linearised at that flight condition from x = 0 as
//! the flutter search does ([`FlutterAnalysis::at`]): the strip-theory state matrix, and
//! where the settings ask for the lifting-surface correction, also the corrected one with
//! its lag states. Samples whose fin, modes, correction or equilibrium is an answer (an
//! error) give no matrix.

use aerofin::coupling::loads::correction::ModalCorrection;
use aerofin::coupling::model::aeroelastic::AeroelasticModel;
use aerofin::coupling::stability::flutter::{FlutterAnalysis, FlutterParams};
use aerofin::geometry::Fin;
use nalgebra::DMatrix;

// The campaign's own generator; its `Sample::material` name is not read here.
#[allow(dead_code)]
#[path = "../campaign/generator.rs"]
mod generator;

/// First seed (issue 23, item 4).
pub const FIRST_SEED: u64 = 0x0023_0004_0000_0000;
/// Campaign samples drawn.
pub const SAMPLES: u64 = 60;

/// One state matrix and where it came from.
pub struct StateMatrix {
    pub seed: u64,
    /// Whether the lifting-surface correction (and its lag states) is in it.
    pub corrected: bool,
    /// Whether the fin is on a spindle (else clamped).
    pub spindle: bool,
    pub a: DMatrix<f64>,
}

/// The state matrices of the samples (module documentation), in seed order.
pub fn state_matrices() -> Vec<StateMatrix> {
    let mut out = Vec::new();
    for seed in FIRST_SEED..FIRST_SEED + SAMPLES {
        let s = generator::sample(seed);
        let Ok(fin) = Fin::new(s.fin) else { continue };
        let Ok(model) = AeroelasticModel::new(&fin, s.aero) else {
            continue;
        };
        let Ok(correction) =
            ModalCorrection::for_model(&model, s.flight.mach, s.flight.static_temperature)
        else {
            continue;
        };
        let params = FlutterParams {
            static_temperature: s.flight.static_temperature,
            delta: s.flight.delta_deg.to_radians(),
            ..FlutterParams::default()
        };
        let x0 = vec![0.0; model.mode_count()];
        let spindle = model.mount.is_some();
        let corrected = correction.as_ref().map(|c| (true, Some(c)));
        for (is_corrected, c) in std::iter::once((false, None)).chain(corrected) {
            let analysis = FlutterAnalysis::new(
                &model,
                s.flight.mach,
                s.flight.alpha_deg.to_radians(),
                params,
            )
            .with_correction(c);
            if let Ok(lin) = analysis.at(s.flight.q, &x0) {
                out.push(StateMatrix {
                    seed,
                    corrected: is_corrected,
                    spindle,
                    a: lin.state_matrix(),
                });
            }
        }
    }
    out
}
