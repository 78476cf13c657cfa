//! The flutter outputs of a [`Simulation`] at its current inputs: the flutter point
//! followed through the flight ([`crate::coupling::stability::flutter_tracking`]), its
//! sensitivities, the Zimmerman–Weissenburger margin and the smallest damping ratio, and
//! the free-play limit cycle.
//!
//! The ZW margin F and the smallest damping ratio ζ_min come from a linearisation at the
//! inputs u_s = (M, q, α) of a [`StabilityPoint`] (physics.md §7). Between such points
//! they are its first-order expansion, F(u) ≈ F(u_s) + ∇F·(u − u_s) (likewise ζ_min), the
//! gradient by one-sided differences (q (1 + [`Q_STEP`]) and α + [`ALPHA_STEP_RAD`], two more
//! linearisations from the point's equilibrium and its tangent; M + [`MACH_STEP`] once Mach
//! moves from the point, so that a held Mach number needs no Mach stations beside its own):
//! the outputs are continuous in the inputs, and a new point is linearised once the inputs
//! have moved beyond [`TRACK_MACH`], [`TRACK_ALPHA_RAD`] or [`STABILITY_Q_RANGE`] of q from it
//! (the ranges of the flutter point's tracking). The expansion's error is second order in
//! that move; its size against a fresh linearisation is measured in `tests/flight.rs`.
//! Where one point hands over to the next the outputs step by that second-order error (the
//! held values of a linearisation stepped by the first-order change). The
//! actuator command δ is taken at the point (a spindle's equilibrium moves with it; without
//! free-play the margin barely does), and so is the limit cycle.

use super::{free_stream, FlutterOutputs, Inputs, Simulation, SimulationError, FLUTTER_Q_MAX};
use crate::aerodynamics::gas::free_stream::highest_dynamic_pressure;
use crate::coupling::equilibrium::{EquilibriumParams, ModalEquilibrium};
use crate::coupling::loads::correction::ModalCorrection;
use crate::coupling::model::modal_terms::ModalTerms;
use crate::coupling::stability::flutter::{FlutterAnalysis, FlutterParams};
use crate::coupling::stability::flutter_tracking::{
    FlutterEstimate, FlutterTracker, TrackingContext, ALPHA_STEP_RAD, MACH_STEP, TRACK_ALPHA_RAD,
    TRACK_MACH,
};
use crate::coupling::stability::lco::{largest_stable, LcoParams, LcoSolver};
use crate::coupling::stability::linearisation::{linearise_from, StabilityError};
use crate::coupling::stability::zimmerman_weissenburger::zimmerman_weissenburger;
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
            start: None,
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
                    .lowest_crossing()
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
    /// flight ([`crate::coupling::stability::flutter_tracking`]); the ZW margin and the
    /// smallest damping ratio as the first-order expansion about their last linearisation
    /// ([`StabilityPoint`]), and the limit cycle of that linearisation's inputs.
    pub fn flutter_outputs(&mut self) -> Result<FlutterOutputs, SimulationError> {
        let point = self.flutter_point()?;
        let mut stability = match self.stability {
            Some(p) if p.covers(self.inputs) => p,
            _ => self.new_stability_point()?,
        };
        self.stability = Some(stability);
        if !stability.mach_known && self.inputs.mach != stability.at.mach {
            stability = self.stability_mach_part()?.unwrap_or(stability);
        }
        let (zw_margin, min_damping_ratio) = stability.estimate(self.inputs);
        Ok(FlutterOutputs {
            margin: point.q_flutter.map_or(1.0, |qf| 1.0 - self.inputs.q / qf),
            q_flutter: point.q_flutter.unwrap_or(0.0),
            location: point.location,
            frequency_hz: point.frequency_hz,
            zw_margin,
            min_damping_ratio,
            lco_amplitude: stability.lco,
        })
    }

    /// The ZW margin and the smallest damping ratio of the linearisation at `inputs` from
    /// the start `x0`, with its equilibrium: the correction at their Mach number (from the
    /// stations when it is not the current one).
    fn stability_at(
        &mut self,
        inputs: Inputs,
        x0: &[f64],
        tangent: Option<&[f64]>,
    ) -> Result<(f64, f64, ModalEquilibrium), SimulationError> {
        let fs = free_stream(&self.settings, inputs)?;
        let correction = match (&mut self.stations, &self.correction) {
            (_, Some(c)) if c.mach == inputs.mach => Some(c.clone()),
            (Some(t), _) => Some(
                t.at(&self.model, inputs.mach)
                    .map_err(SimulationError::Correction)?,
            ),
            (None, _) => None,
        };
        let ops = correction.map(|c| c.operators(&fs));
        let lin = linearise_from(
            &self.model,
            &fs,
            ModalTerms {
                correction: ops.as_ref(),
                delta: inputs.delta,
                actuator_stiffness: None,
            },
            x0,
            tangent,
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
            zimmerman_weissenburger(modes[0].eigenvalue, modes[1].eigenvalue)
        } else {
            1.0
        };
        Ok((zw, damping, lin.equilibrium))
    }

    /// The ZW margin and the smallest damping ratio of a linearisation at the current inputs
    /// from the undeformed fin: what the expanded outputs of
    /// [`Simulation::flutter_outputs`] stand in for.
    pub fn linearised_stability(&mut self) -> Result<(f64, f64), SimulationError> {
        let zero = vec![0.0; self.model.mode_count()];
        let (zw, damping, _) = self.stability_at(self.inputs, &zero, None)?;
        Ok((zw, damping))
    }

    /// The linearisation the stability outputs are expanded about (None before the first
    /// read of [`Simulation::flutter_outputs`]).
    pub fn stability_point(&self) -> Option<StabilityPoint> {
        self.stability
    }

    /// A new [`StabilityPoint`] at the current inputs: the linearisation there from the
    /// undeformed fin (so that its values are a function of the inputs alone, whatever the
    /// state or the history of reads), its sensitivities by one-sided differences from its
    /// equilibrium, and the limit cycle.
    fn new_stability_point(&mut self) -> Result<StabilityPoint, SimulationError> {
        let at = self.inputs;
        let zero = vec![0.0; self.model.mode_count()];
        let (zw, damping, eq) = self.stability_at(at, &zero, None)?;
        // q and α now; Mach once it moves ([`Simulation::stability_mach_part`])
        let mut gradient = [0.0; 6];
        let start = (&eq.x[..], Some(&eq.k_aero[..]));
        let point = (at, zw, damping);
        (gradient[1], gradient[4]) =
            self.stability_difference(point, Q_STEP * at.q, start, |i, h| Inputs {
                q: i.q + h,
                ..i
            });
        (gradient[2], gradient[5]) =
            self.stability_difference(point, ALPHA_STEP_RAD, start, |i, h| Inputs {
                alpha: i.alpha + h,
                ..i
            });
        let lco = self.lco_amplitude()?;
        Ok(StabilityPoint {
            at,
            zw,
            damping,
            lco,
            gradient,
            mach_known: false,
        })
    }

    /// One-sided differences (∂F, ∂ζ_min) of a stability point's values `(at, F, ζ_min)`
    /// along one input, `moved(at, ±h)`: forward first, backward where forward leaves the
    /// method's envelope or the atmosphere; (0, 0) where neither is reached or h = 0 (still
    /// air: no q step). Each linearisation starts from `start` = (x₀, SE/LPT tangent).
    fn stability_difference(
        &mut self,
        (at, zw, damping): (Inputs, f64, f64),
        h: f64,
        start: (&[f64], Option<&[f64]>),
        moved: impl Fn(Inputs, f64) -> Inputs,
    ) -> (f64, f64) {
        for h in [h, -h].into_iter().filter(|&h| h != 0.0) {
            if let Ok((zw_h, damping_h, _)) = self.stability_at(moved(at, h), start.0, start.1) {
                return ((zw_h - zw) / h, (damping_h - damping) / h);
            }
        }
        (0.0, 0.0)
    }

    /// The Mach part of the current stability point's gradient, if not formed yet: one more
    /// linearisation at M ± [`MACH_STEP`] (from the undeformed fin, as the point's own). Only
    /// once Mach moves from the point, or a derivative is asked for: at a held Mach number the
    /// correction needs no Mach stations beside its own.
    /// Returns the point (None: no point yet).
    fn stability_mach_part(&mut self) -> Result<Option<StabilityPoint>, SimulationError> {
        let Some(mut p) = self.stability.filter(|p| !p.mach_known) else {
            return Ok(self.stability);
        };
        let zero = vec![0.0; self.model.mode_count()];
        let point = (p.at, p.zw, p.damping);
        (p.gradient[0], p.gradient[3]) =
            self.stability_difference(point, MACH_STEP, (&zero, None), |i, h| Inputs {
                mach: i.mach + h,
                ..i
            });
        p.mach_known = true;
        self.stability = Some(p);
        Ok(Some(p))
    }

    /// The sensitivities of the ZW margin and the smallest damping ratio at the current
    /// inputs, [∂F/∂M, ∂F/∂q, ∂F/∂α, ∂ζ/∂M, ∂ζ/∂q, ∂ζ/∂α] (those of the expansion:
    /// [`StabilityPoint::gradient`]).
    pub fn stability_sensitivities(&mut self) -> Result<[f64; 6], SimulationError> {
        self.flutter_outputs()?;
        Ok(self.stability_mach_part()?.map_or([0.0; 6], |p| p.gradient))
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

/// Relative step of q for the stability outputs' q sensitivity.
pub const Q_STEP: f64 = 1e-3;
/// Relative change of q from a [`StabilityPoint`] beyond which a new one is linearised.
pub const STABILITY_Q_RANGE: f64 = 0.02;

/// The ZW margin and the smallest damping ratio of a linearisation at the inputs `at`, with
/// their sensitivities (module docs), and the free-play limit cycle there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityPoint {
    pub at: Inputs,
    pub zw: f64,
    pub damping: f64,
    /// Free-play limit-cycle amplitude at `at` \[rad\].
    pub lco: f64,
    /// ∂F/∂M, ∂F/∂q \[1/Pa\], ∂F/∂α \[1/rad\], then the same of ζ_min (the Mach parts 0
    /// until `mach_known`).
    pub gradient: [f64; 6],
    /// Whether the Mach parts of `gradient` were formed: only once Mach moves from the point
    /// (or a derivative is asked for).
    pub mach_known: bool,
}

impl StabilityPoint {
    /// The distance of `inputs` from the point in units of its range (the largest of
    /// |ΔM|/[`TRACK_MACH`], |Δα|/[`TRACK_ALPHA_RAD`], |Δq|/([`STABILITY_Q_RANGE`] q)).
    fn distance(&self, inputs: Inputs) -> f64 {
        let q_range = STABILITY_Q_RANGE * self.at.q.abs().max(1e3);
        ((inputs.mach - self.at.mach).abs() / TRACK_MACH)
            .max((inputs.alpha - self.at.alpha).abs() / TRACK_ALPHA_RAD)
            .max((inputs.q - self.at.q).abs() / q_range)
    }

    /// Whether the expansion about this point serves `inputs` (module docs).
    pub fn covers(&self, inputs: Inputs) -> bool {
        self.distance(inputs) <= 1.0
    }

    /// (ZW margin, smallest damping ratio) at `inputs`: the first-order expansion.
    pub fn estimate(&self, inputs: Inputs) -> (f64, f64) {
        let d = [
            inputs.mach - self.at.mach,
            inputs.q - self.at.q,
            inputs.alpha - self.at.alpha,
        ];
        let g = &self.gradient;
        let dot = |o: usize| g[o] * d[0] + g[o + 1] * d[1] + g[o + 2] * d[2];
        (self.zw + dot(0), self.damping + dot(3))
    }
}
