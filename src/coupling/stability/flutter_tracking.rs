//! Flutter outputs that follow the flight: the flutter point of the last full search
//! ([`FlutterAnalysis::run`]) continued to the current Mach number and incidence by
//! tracking its critical eigenvalue (natural-parameter continuation; Seydel, *Practical
//! Bifurcation and Stability Analysis*, 3rd ed., ch. 4), with a full search only where the
//! tracking cannot vouch for the answer.
//!
//! At a tracked point (M, α) the flutter dynamic pressure q_F is the root of
//! σ(q; M, α) = Re λ_c(q; M, α) = 0, λ_c the critical eigenvalue of the linearised system
//! ([`crate::coupling::stability`]). Its sensitivities follow from the implicit function theorem,
//!
//! ∂q_F/∂M = −σ_M/σ_q,  ∂q_F/∂α = −σ_α/σ_q,
//!
//! and likewise for the flutter frequency f_F = Im λ_c/2π. Between tracked points the
//! outputs are the first-order expansion about the last one,
//! q_F ≈ q_F,t + ∂q_F/∂M ΔM + ∂q_F/∂α Δα (continuous in the inputs); once the inputs have
//! moved beyond [`TRACK_MACH`] or [`TRACK_ALPHA_RAD`] from it, the root is found again at
//! the new inputs by secant steps from that expansion (each step one linearisation and
//! eigen-solution; the critical eigenvalue is the one nearest to the last one), and its
//! sensitivities by one-sided differences ([`MACH_STEP`], [`ALPHA_STEP_RAD`]); the Mach
//! sensitivity only once Mach moves (a held Mach number needs no correction but its own).
//!
//! A full search is made instead (a new anchor) when
//! * there is no anchor yet, or the inputs are beyond [`ANCHOR_MACH`] or
//!   [`ANCHOR_ALPHA_RAD`] from it (another mode may cross first there);
//! * the anchor found no crossing inside its range, or flutter at or below its lowest q
//!   (nothing to track; the anchor's answer holds within the tracking tolerances);
//! * the secant steps do not converge in [`MAX_SECANT_STEPS`], leave the searched range, or
//!   another mode is unstable at the new root (it crosses at a lower q).
//!
//! Everything depends only on the sequence of inputs at which the outputs were read, so the
//! same sequence gives the same outputs; the tracker is part of the simulation state.

use crate::coupling::equilibrium::scaled_tangent;
use crate::coupling::loads::correction::ModalCorrection;
use crate::coupling::model::aeroelastic::AeroelasticModel;
use crate::coupling::stability::flutter::{
    FlutterAnalysis, FlutterLocation, FlutterParams, FlutterResult,
};
use crate::coupling::stability::linearisation::{AeroelasticMode, StabilityError};
use nalgebra::Complex;
use std::sync::Arc;

/// Mach-number change from the last tracked point beyond which the root is found again.
pub const TRACK_MACH: f64 = 0.02;
/// Incidence change from the last tracked point beyond which the root is found again \[rad\]
/// (1°).
pub const TRACK_ALPHA_RAD: f64 = 1.745_329_251_994_329_5e-2;
/// Mach-number change from the last full search beyond which a new full search is made.
pub const ANCHOR_MACH: f64 = 0.1;
/// Incidence change from the last full search beyond which a new full search is made \[rad\]
/// (2°).
pub const ANCHOR_ALPHA_RAD: f64 = 3.490_658_503_988_659e-2;
/// Most secant steps of one tracking.
pub const MAX_SECANT_STEPS: usize = 8;
/// Relative change of q_F at which the secant steps stop.
pub const ROOT_TOLERANCE: f64 = 1e-8;
/// One-sided difference steps of the sensitivities.
pub const MACH_STEP: f64 = 1e-3;
pub const ALPHA_STEP_RAD: f64 = 1e-4;
/// Relative step of q for σ_q at a root found by a full search.
const Q_STEP: f64 = 1e-5;

/// The flutter outputs at one (M, α).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlutterEstimate {
    /// q_F \[Pa\] (None: no flutter in the searched range).
    pub q_flutter: Option<f64>,
    pub location: Option<FlutterLocation>,
    /// f_F \[Hz\] (0 when none).
    pub frequency_hz: f64,
}

/// A tracked flutter point with its sensitivities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackedPoint {
    pub mach: f64,
    pub alpha: f64,
    pub q_flutter: f64,
    /// f_F \[Hz\] (Im λ/2π; the full search's own value at an anchor).
    pub frequency_hz: f64,
    /// Critical eigenvalue at the root \[1/s\].
    pub eigenvalue: Complex<f64>,
    /// ∂λ/∂q at the root \[1/(s·Pa)\] (the secant's slope; σ_q = Re > 0).
    pub slope: Complex<f64>,
    /// ∂q_F/∂M \[Pa\], ∂q_F/∂α \[Pa/rad\], ∂f_F/∂M \[Hz\], ∂f_F/∂α \[Hz/rad\]; the Mach
    /// parts are 0 until `mach_known`.
    pub gradient: [f64; 4],
    /// Whether the Mach parts of `gradient` were computed: only once Mach moves from the
    /// point (a held Mach number needs no interpolated correction beside its own).
    pub mach_known: bool,
}

impl TrackedPoint {
    /// The first-order expansion at (M, α) (module docs).
    fn estimate(&self, mach: f64, alpha: f64) -> FlutterEstimate {
        let (dm, da) = (mach - self.mach, alpha - self.alpha);
        let g = &self.gradient;
        FlutterEstimate {
            q_flutter: Some(self.q_flutter + g[0] * dm + g[1] * da),
            location: Some(FlutterLocation::Crossing),
            frequency_hz: self.frequency_hz + g[2] * dm + g[3] * da,
        }
    }
}

/// The anchor: the full search's inputs and answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anchor {
    pub mach: f64,
    pub alpha: f64,
    pub estimate: FlutterEstimate,
}

/// The tracker's state (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlutterTracker {
    pub anchor: Option<Anchor>,
    pub point: Option<TrackedPoint>,
    /// Full searches and trackings made so far.
    pub searches: u64,
    pub trackings: u64,
}

/// What the tracker needs of the simulation: the model, the flutter search's settings, and
/// the correction at any Mach number (None with strip theory).
pub struct TrackingContext<'a> {
    pub model: &'a AeroelasticModel,
    pub params: FlutterParams,
    pub correction: &'a mut dyn FnMut(f64) -> Result<Option<Arc<ModalCorrection>>, StabilityError>,
    /// The last linearisation through this context: the next one's equilibrium starts from
    /// it, scaled to its q (fewer Newton iterations and one dual-number pass fewer; the start
    /// sets the convergence rate, not the answer). None at first.
    pub start: Option<EquilibriumStart>,
}

/// Where a linearisation's equilibrium iteration starts: the dynamic pressure q \[Pa\], the
/// static equilibrium x_e and the SE/LPT tangent ∂Q/∂x (row-major n × n) of an earlier one.
/// At q' both are scaled by q'/q: the loads are P∞ times a function of the shape, so the
/// tangent is that of the same shape at q', and the deflection grows with the load.
pub struct EquilibriumStart {
    pub q: f64,
    pub x: Vec<f64>,
    pub k_aero: Vec<f64>,
}

impl EquilibriumStart {
    /// (x₀, tangent) at dynamic pressure `q` (the tangent by [`scaled_tangent`]).
    fn at(self, q: f64) -> (Vec<f64>, Option<Vec<f64>>) {
        let ratio = if self.q > 0.0 { q / self.q } else { 0.0 };
        let x = self.x.iter().map(|v| v * ratio).collect();
        (x, scaled_tangent(Some((self.q, self.k_aero)), q))
    }
}

impl TrackingContext<'_> {
    /// The modes at (M, α, q), from the last linearisation's equilibrium and tangent scaled
    /// to q (the undeformed fin at first).
    fn modes(
        &mut self,
        mach: f64,
        alpha: f64,
        q: f64,
    ) -> Result<Vec<AeroelasticMode>, StabilityError> {
        let correction = (self.correction)(mach)?;
        let analysis = FlutterAnalysis::new(self.model, mach, alpha, self.params)
            .with_correction(correction.as_deref());
        let (x0, tangent) = match self.start.take() {
            Some(start) => start.at(q),
            None => (vec![0.0; self.model.mode_count()], None),
        };
        let lin = analysis.at_from(q, &x0, tangent.as_deref())?;
        let modes = lin.modes();
        self.start = Some(EquilibriumStart {
            q,
            x: lin.equilibrium.x,
            k_aero: lin.equilibrium.k_aero,
        });
        modes
    }

    /// The mode nearest to `reference` at (M, α, q), and whether any other is unstable.
    fn critical(
        &mut self,
        mach: f64,
        alpha: f64,
        q: f64,
        reference: Complex<f64>,
    ) -> Result<(Complex<f64>, bool), StabilityError> {
        let modes = self.modes(mach, alpha, q)?;
        let (i, m) = modes
            .iter()
            .enumerate()
            .min_by(|(_, a), (_, b)| {
                (a.eigenvalue - reference)
                    .norm()
                    .total_cmp(&(b.eigenvalue - reference).norm())
            })
            .ok_or_else(|| StabilityError::Setting {
                name: "modes",
                value: 0.0,
                range: "at least one retained mode".into(),
            })?;
        let other_unstable = modes
            .iter()
            .enumerate()
            .any(|(j, o)| j != i && o.eigenvalue.re > 0.0);
        Ok((m.eigenvalue, other_unstable))
    }

    /// The sensitivities in incidence (and with `mach`, in Mach number) at a root (q, λ)
    /// with the slope ∂λ/∂q there (module docs): [∂q_F/∂M, ∂q_F/∂α, ∂f_F/∂M, ∂f_F/∂α],
    /// the Mach parts 0 without `mach`.
    #[allow(clippy::too_many_arguments)]
    fn gradient(
        &mut self,
        mach: f64,
        alpha: f64,
        q: f64,
        eigenvalue: Complex<f64>,
        slope: Complex<f64>,
        with_mach: bool,
    ) -> Result<[f64; 4], StabilityError> {
        let two_pi = 2.0 * std::f64::consts::PI;
        // q_F(p) from σ(q_F(p), p) = 0, f_F(p) = Im λ(q_F(p), p)/2π (implicit function theorem)
        let sensitivity = |l: Complex<f64>, step: f64| {
            let d = (l - eigenvalue) / step;
            let dq = -d.re / slope.re;
            (dq, (d.im + slope.im * dq) / two_pi)
        };
        let (la, _) = self.critical(mach, alpha + ALPHA_STEP_RAD, q, eigenvalue)?;
        let (dq_da, df_da) = sensitivity(la, ALPHA_STEP_RAD);
        let (dq_dm, df_dm) = if with_mach {
            let (lm, _) = self.critical(mach + MACH_STEP, alpha, q, eigenvalue)?;
            sensitivity(lm, MACH_STEP)
        } else {
            (0.0, 0.0)
        };
        Ok([dq_dm, dq_da, df_dm, df_da])
    }

    /// `p` with the Mach parts of its sensitivities.
    pub fn with_mach_gradient(&mut self, p: &TrackedPoint) -> Result<TrackedPoint, StabilityError> {
        let g = self.gradient(p.mach, p.alpha, p.q_flutter, p.eigenvalue, p.slope, true)?;
        Ok(TrackedPoint {
            gradient: [g[0], p.gradient[1], g[2], p.gradient[3]],
            mach_known: true,
            ..*p
        })
    }
}

impl FlutterTracker {
    /// The flutter outputs at (M, α) (module docs); `search` runs the full search there.
    pub fn outputs(
        &mut self,
        ctx: &mut TrackingContext<'_>,
        mach: f64,
        alpha: f64,
        search: impl FnOnce(&mut TrackingContext<'_>) -> Result<FlutterResult, StabilityError>,
    ) -> Result<FlutterEstimate, StabilityError> {
        if let Some(a) = self.anchor {
            let near_anchor =
                (mach - a.mach).abs() <= ANCHOR_MACH && (alpha - a.alpha).abs() <= ANCHOR_ALPHA_RAD;
            match self.point {
                Some(mut p) if near_anchor => {
                    if (mach - p.mach).abs() <= TRACK_MACH
                        && (alpha - p.alpha).abs() <= TRACK_ALPHA_RAD
                    {
                        if mach != p.mach && !p.mach_known {
                            p = ctx.with_mach_gradient(&p)?;
                            self.point = Some(p);
                        }
                        return Ok(p.estimate(mach, alpha));
                    }
                    if let Some(next) = self.track(ctx, &p, mach, alpha)? {
                        self.point = Some(next);
                        self.trackings += 1;
                        return Ok(next.estimate(mach, alpha));
                    }
                }
                None if near_anchor
                    && (mach - a.mach).abs() <= TRACK_MACH
                    && (alpha - a.alpha).abs() <= TRACK_ALPHA_RAD =>
                {
                    return Ok(a.estimate);
                }
                _ => {}
            }
        }
        let r = search(ctx)?;
        self.searches += 1;
        let estimate = FlutterEstimate {
            q_flutter: r.q_flutter,
            location: r.location,
            frequency_hz: r.frequency_hz.unwrap_or(0.0),
        };
        self.anchor = Some(Anchor {
            mach,
            alpha,
            estimate,
        });
        self.point = None;
        if let (Some(q), Some(FlutterLocation::Crossing)) = (r.q_flutter, r.location) {
            // the critical eigenvalue at the root and its slope in q
            let omega = 2.0 * std::f64::consts::PI * estimate.frequency_hz;
            let reference = Complex::new(0.0, omega);
            let (l0, _) = ctx.critical(mach, alpha, q, reference)?;
            let dq = Q_STEP * q;
            let (l1, _) = ctx.critical(mach, alpha, q - dq, l0)?;
            let slope = (l0 - l1) / dq;
            if slope.re > 0.0 {
                let gradient = ctx.gradient(mach, alpha, q, l0, slope, false)?;
                self.point = Some(TrackedPoint {
                    mach,
                    alpha,
                    q_flutter: q,
                    frequency_hz: estimate.frequency_hz,
                    eigenvalue: l0,
                    slope,
                    gradient,
                    mach_known: false,
                });
            }
        }
        Ok(estimate)
    }

    /// The root at (M, α) by secant steps from the expansion of `p`; None if the tracking
    /// cannot vouch for it (module docs).
    fn track(
        &self,
        ctx: &mut TrackingContext<'_>,
        p: &TrackedPoint,
        mach: f64,
        alpha: f64,
    ) -> Result<Option<TrackedPoint>, StabilityError> {
        let q_low = FlutterAnalysis::new(ctx.model, mach, alpha, ctx.params).q_lowest();
        let q_max = ctx.params.q_max;
        let in_range = |q: f64| q.is_finite() && q > q_low && q <= q_max;
        let mut q0 = p.estimate(mach, alpha).q_flutter.unwrap_or(p.q_flutter);
        if !in_range(q0) {
            return Ok(None);
        }
        let Ok((mut l0, _)) = ctx.critical(mach, alpha, q0, p.eigenvalue) else {
            return Ok(None);
        };
        let mut slope = p.slope;
        for _ in 0..MAX_SECANT_STEPS {
            let q1 = q0 - l0.re / slope.re;
            if !in_range(q1) {
                return Ok(None);
            }
            let Ok((l1, other_unstable)) = ctx.critical(mach, alpha, q1, l0) else {
                return Ok(None);
            };
            let converged = (q1 - q0).abs() <= ROOT_TOLERANCE * q1;
            if q1 != q0 {
                slope = (l1 - l0) / (q1 - q0);
            }
            (q0, l0) = (q1, l1);
            if slope.re.is_nan() || slope.re <= 0.0 {
                return Ok(None);
            }
            if converged {
                if other_unstable {
                    return Ok(None);
                }
                // (the Mach parts now if Mach moves, else once it does)
                let with_mach = mach != p.mach;
                let Ok(gradient) = ctx.gradient(mach, alpha, q0, l0, slope, with_mach) else {
                    return Ok(None);
                };
                return Ok(Some(TrackedPoint {
                    mach,
                    alpha,
                    q_flutter: q0,
                    frequency_hz: l0.im / (2.0 * std::f64::consts::PI),
                    eigenvalue: l0,
                    slope,
                    gradient,
                    mach_known: with_mach,
                }));
            }
        }
        Ok(None)
    }
}
