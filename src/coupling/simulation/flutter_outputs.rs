//! The flutter outputs of a [`Simulation`] at its current inputs: the flutter point
//! followed through the flight ([`crate::coupling::stability::flutter_tracking`]), its
//! sensitivities, the Zimmerman–Weissenburger margin and the smallest damping ratio of a
//! linearisation at the current inputs, and the free-play limit cycle.

use super::{close_inputs, FlutterOutputs, Simulation, SimulationError, FLUTTER_Q_MAX};
use crate::aerodynamics::gas::free_stream::highest_dynamic_pressure;
use crate::coupling::equilibrium::EquilibriumParams;
use crate::coupling::loads::correction::ModalCorrection;
use crate::coupling::stability::flutter::{FlutterAnalysis, FlutterParams};
use crate::coupling::stability::flutter_tracking::{
    FlutterEstimate, FlutterTracker, TrackingContext,
};
use crate::coupling::stability::lco::{largest_stable, LcoParams, LcoSolver};
use crate::coupling::stability::linearisation::{linearise, StabilityError};
use std::sync::Arc;

impl Simulation {
    /// The settings of the flutter search at Mach `mach`.
    pub(super) fn flutter_params(&self, mach: f64) -> FlutterParams {
        FlutterParams {
            q_min: 0.0,
            // Without a given temperature, P∞ must stay within the standard atmosphere
            // (sea level at most): q ≤ γ/2 M² p_SL.
            q_max: if self.settings.static_temperature.is_some() {
                FLUTTER_Q_MAX
            } else {
                FLUTTER_Q_MAX.min(highest_dynamic_pressure(mach))
            },
            steps: 26,
            structural_damping: self.settings.structural_damping,
            static_temperature: self.settings.static_temperature,
            ..FlutterParams::default()
        }
    }

    /// Runs `f` on the flutter tracker with its context at the current Mach number: the
    /// model, the search's settings and the correction at any Mach number (the current
    /// one, or interpolated from the stations).
    pub(super) fn with_tracker<R>(
        &mut self,
        f: impl FnOnce(&mut FlutterTracker, &mut TrackingContext<'_>) -> R,
    ) -> R {
        let params = self.flutter_params(self.inputs.mach);
        let mut tracker = std::mem::take(&mut self.flutter);
        let model = self.model.clone();
        let current = self.correction.clone();
        let stations = &mut self.stations;
        let mut correction = |m: f64| -> Result<Option<Arc<ModalCorrection>>, StabilityError> {
            match (stations.as_mut(), &current) {
                (_, Some(c)) if c.mach == m => Ok(Some(c.clone())),
                (Some(t), _) => t
                    .at(&model, m)
                    .map(Some)
                    .map_err(StabilityError::Correction),
                (None, _) => Ok(None),
            }
        };
        let mut ctx = TrackingContext {
            model: &model,
            params,
            correction: &mut correction,
        };
        let r = f(&mut tracker, &mut ctx);
        self.flutter = tracker;
        r
    }

    /// The flutter point at the current Mach number and incidence: a full search, or the
    /// last one's point tracked to here ([`crate::coupling::stability::flutter_tracking`]).
    pub(super) fn flutter_point(&mut self) -> Result<FlutterEstimate, SimulationError> {
        let (mach, alpha) = (self.inputs.mach, self.inputs.alpha);
        self.with_tracker(|tracker, ctx| {
            tracker.outputs(ctx, mach, alpha, |ctx| {
                let c = (ctx.correction)(mach)?;
                FlutterAnalysis::new(ctx.model, mach, alpha, ctx.params)
                    .with_correction(c.as_deref())
                    .run()
            })
        })
        .map_err(SimulationError::Stability)
    }

    /// The full flutter search at the current Mach number and incidence (with the
    /// correction in use), which the tracked flutter outputs stand in for.
    pub fn full_flutter_search(
        &self,
    ) -> Result<crate::coupling::stability::flutter::FlutterResult, SimulationError> {
        let (mach, alpha) = (self.inputs.mach, self.inputs.alpha);
        FlutterAnalysis::new(&self.model, mach, alpha, self.flutter_params(mach))
            .with_correction(self.correction.as_deref())
            .run()
            .map_err(SimulationError::Stability)
    }

    /// ∂A/∂M of the lifting-surface correction's coefficients at the current Mach number
    /// ([`MachStations::slope_at`]; None with strip theory): the correction is interpolated
    /// in Mach, so the loads depend on Mach through it too.
    pub fn correction_slope(&mut self) -> Result<Option<Arc<ModalCorrection>>, SimulationError> {
        let mach = self.inputs.mach;
        let model = self.model.clone();
        self.stations
            .as_mut()
            .map(|t| t.slope_at(&model, mach))
            .transpose()
            .map_err(SimulationError::Correction)
    }

    /// The sensitivities of the flutter outputs at the current inputs,
    /// [∂q_F/∂M, ∂q_F/∂α, ∂f_F/∂M, ∂f_F/∂α] \[Pa, Pa/rad, Hz, Hz/rad\]: those of the
    /// first-order expansion the tracker gives near its last point
    /// ([`crate::coupling::stability::flutter_tracking`]); zero where its output is held (no crossing, or a full
    /// search's at-or-below result).
    pub fn flutter_sensitivities(&mut self) -> Result<[f64; 4], SimulationError> {
        self.flutter_point()?;
        let Some(p) = self.flutter.point else {
            return Ok([0.0; 4]);
        };
        if p.mach_known {
            return Ok(p.gradient);
        }
        // the expansion's Mach part, as a read at another Mach number forms it
        let full = self
            .with_tracker(|_, ctx| ctx.with_mach_gradient(&p))
            .map_err(SimulationError::Stability)?;
        self.flutter.point = Some(full);
        Ok(full.gradient)
    }

    /// Full flutter searches and trackings made so far.
    pub fn flutter_work(&self) -> (u64, u64) {
        (self.flutter.searches, self.flutter.trackings)
    }

    /// Flutter outputs at the current inputs: the flutter point followed through the
    /// flight ([`crate::coupling::stability::flutter_tracking`]); the ZW margin, damping and limit cycle from a
    /// linearisation at the current inputs, redone when they move beyond the recompute
    /// tolerances.
    pub fn flutter_outputs(&mut self) -> Result<FlutterOutputs, SimulationError> {
        let point = self.flutter_point()?;
        // ZW margin and damping at the current q from a linearisation here, reused while the
        // inputs stay within the recompute tolerances.
        let (zw_margin, min_damping_ratio, lco_amplitude) = match self.stability {
            Some((at, zw, damping, lco)) if close_inputs(self.inputs, at) => (zw, damping, lco),
            _ => {
                // From the undeformed fin, so the result is a function of the inputs
                // alone, whatever the state or the history of reads.
                let ops = self.operators();
                let lin = linearise(
                    &self.model,
                    &self.fs,
                    self.terms(ops.as_ref()),
                    &vec![0.0; self.model.mode_count()],
                    self.settings.structural_damping,
                    EquilibriumParams::default(),
                )
                .map_err(SimulationError::Equilibrium)?;
                let modes = lin.modes().map_err(SimulationError::Stability)?;
                let damping = modes
                    .iter()
                    .map(|m| m.damping_ratio)
                    .fold(f64::INFINITY, f64::min);
                let zw = if modes.len() >= 2 {
                    crate::coupling::stability::zimmerman_weissenburger::zimmerman_weissenburger(
                        modes[0].eigenvalue,
                        modes[1].eigenvalue,
                    )
                } else {
                    1.0
                };
                let lco = self.lco_amplitude()?;
                self.stability = Some((self.inputs, zw, damping, lco));
                (zw, damping, lco)
            }
        };
        Ok(FlutterOutputs {
            margin: point.q_flutter.map_or(1.0, |qf| 1.0 - self.inputs.q / qf),
            q_flutter: point.q_flutter.unwrap_or(0.0),
            location: point.location,
            frequency_hz: point.frequency_hz,
            zw_margin,
            min_damping_ratio,
            lco_amplitude,
        })
    }

    /// The largest stable free-play limit-cycle amplitude at the current inputs \[rad\]
    /// (describing function, [`crate::coupling::stability::lco`]; 0 without free-play or without a stable cycle).
    pub(super) fn lco_amplitude(&self) -> Result<f64, SimulationError> {
        if !self
            .model
            .mount
            .as_ref()
            .is_some_and(|m| m.actuator.has_freeplay())
            || self.inputs.q == 0.0
        {
            return Ok(0.0);
        }
        let params = LcoParams {
            flutter: FlutterParams {
                structural_damping: self.settings.structural_damping,
                static_temperature: self.settings.static_temperature,
                delta: self.inputs.delta,
                ..FlutterParams::default()
            },
            ..LcoParams::default()
        };
        let solver = LcoSolver::new(
            &self.model,
            self.inputs.mach,
            self.inputs.alpha,
            self.correction.as_deref(),
            params,
        )
        .map_err(SimulationError::Lco)?;
        let cycles = solver
            .cycles_at(self.inputs.q)
            .map_err(SimulationError::Lco)?;
        Ok(largest_stable(&cycles))
    }
}
