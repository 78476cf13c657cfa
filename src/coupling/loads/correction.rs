//! The lifting-surface correction of SE/LPT in modal coordinates (lifting-surface.md):
//! Δp = Δp_SE/LPT(h, ḣ) + [Δp_3D(w) − Δp_PT1(w)], projected on the retained modes, the
//! normal force and the pitching moment.
//!
//! Per Mach number, [`ModalCorrection`] holds ΔQ(ik) = Q_3D(ik) − Q_PT1(ik) per unit q∞ at
//! reduced frequencies k = ω b/U (b the reference semi-chord c̄/2), with
//!
//! * rows: the n modes (generalised forces), then the normal force F_z (weight Φ = 1) and
//!   the pitching moment about the root leading edge M_y (weight Φ = −x);
//! * columns: the n modes, then the rigid incidence (h = −x per unit α, steady only),
//!
//! and Roger's rational function approximation of it ([`RationalFit`]). At a flight
//! condition (q∞, U∞) it becomes the time-domain operators of [`CorrectionOperators`]:
//!
//! ΔQ(t) = q∞ [A₀ x + A₁ (b/U) ẋ + A₂ (b/U)² ẍ + Σ_l A_{2+l} x_l] + q∞ A₀,α α,
//! ẋ_l = −(γ_l U/b) x_l + ẋ,
//!
//! the lag states x_l being part of the dynamic state (Newmark, LTI, linearisation, FMU
//! state). The correction depends on the Mach number only (and the mode shapes), not on q∞.

use crate::aerodynamics::gas::free_stream::FreeStream;
use crate::aerodynamics::lifting_surface::rational_fit::{lag_roots, FitError, RationalFit};
use crate::aerodynamics::lifting_surface::{
    LiftingSurface, LiftingSurfaceError, LiftingSurfaceParams, ModalSolver, Planform,
};
use crate::aerodynamics::loads::Resultants;
use crate::aerodynamics::Aerodynamics;
use crate::coupling::model::aeroelastic::AeroelasticModel;
use nalgebra::{Complex, DMatrix};
use std::fmt;

/// Why the correction could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum CorrectionError {
    /// The lifting-surface problem was rejected (planform, Mach number, box count).
    LiftingSurface(LiftingSurfaceError),
    /// The rational function approximation failed.
    Fit(FitError),
}

impl fmt::Display for CorrectionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CorrectionError::LiftingSurface(e) => write!(f, "lifting-surface correction: {e}"),
            CorrectionError::Fit(e) => write!(f, "lifting-surface correction: {e}"),
        }
    }
}

/// Samples of ΔQ(ik) the rational function is fitted to, over 0 < k ≤ k_max, denser at low
/// k (k_j = k_max (j/J)^1.5).
pub const FIT_SAMPLES: usize = 8;

/// Lowest static temperature of the 1976 U.S. Standard Atmosphere below 86 km \[K\]: with
/// the standard atmosphere the free-stream speed, and so the reduced frequency of a mode, is
/// bounded by it.
const COLDEST_STANDARD_TEMPERATURE: f64 = 186.87;

/// The reduced frequency range covered: 1.5 × the highest natural frequency (on a spindle
/// the highest but the rigid-pitch vector's) at the lowest free-stream speed M a(T_min),
/// T_min the static temperature if given, else the coldest of the standard atmosphere.
fn highest_reduced_frequency(model: &AeroelasticModel, mach: f64, t_min: Option<f64>) -> f64 {
    use crate::aerodynamics::gas::free_stream::{GAMMA, GAS_CONSTANT};
    let t = t_min.unwrap_or(COLDEST_STANDARD_TEMPERATURE);
    let u_min = mach * (GAMMA * GAS_CONSTANT * t).sqrt();
    let mut omega = model.omega().to_vec();
    omega.sort_by(f64::total_cmp);
    // On a spindle the highest vector of the basis carries the rigid pitch and its own
    // frequency is not a mode of the fin (docs/mount.md: retain one mode more): for a stiff
    // actuator it is far above the others (6 kHz against 0.8 kHz on the ATM wing at
    // 10⁶ N·m/rad), and a fit stretched to it loses its accuracy at the flutter frequency
    // (q_F −1.8 % against the clamped limit with 2 lags). The fit covers the others.
    let covered = if model.mount.is_some() && omega.len() > 1 {
        omega.len() - 1
    } else {
        omega.len()
    };
    let w_max = omega[covered - 1];
    1.5 * w_max * reference_semichord(model) / u_min
}

/// The exact (not fitted) correction at any reduced frequency, for the p-k method: a
/// lifting-surface solver with the model's shapes sampled.
#[derive(Clone, Debug)]
pub struct HarmonicCorrection {
    solver: ModalSolver,
    modes: usize,
    reference_length: f64,
    q_3d: DMatrix<Complex<f64>>,
    q_pt1: DMatrix<Complex<f64>>,
}

impl HarmonicCorrection {
    /// ΔQ(ik) per unit q∞, (n + 2) × (n + 1) (module docs).
    pub fn at(&mut self, k: f64) -> Result<DMatrix<Complex<f64>>, CorrectionError> {
        // k = max_reduced_frequency() itself must stay within the solver's ω/U range after
        // the division by b (one rounding each way).
        let mut omega_over_u = k / self.reference_length;
        if k <= self.max_reduced_frequency() {
            omega_over_u = omega_over_u.min(self.solver.max_omega_over_u());
        }
        self.solver
            .generalised_forces_into(omega_over_u, &mut self.q_3d, &mut self.q_pt1)
            .map_err(CorrectionError::LiftingSurface)?;
        let n = self.modes;
        Ok(DMatrix::from_fn(n + RESULTANT_ROWS, n + 1, |r, c| {
            // columns: the modes, then the incidence (shape n + 1; shape n is the plunge
            // weight Φ = 1)
            let col = if c < n { c } else { n + 1 };
            self.q_3d[(r, col)] - self.q_pt1[(r, col)]
        }))
    }

    /// The reference semi-chord b of the reduced frequency k = ω b/U \[m\].
    pub fn reference_length(&self) -> f64 {
        self.reference_length
    }

    /// Highest reduced frequency the boxes resolve.
    pub fn max_reduced_frequency(&self) -> f64 {
        self.solver.max_omega_over_u() * self.reference_length
    }
}

impl std::error::Error for CorrectionError {}

/// Number of extra rows of the correction beyond the modes: F_z and M_y.
pub const RESULTANT_ROWS: usize = 2;

/// The modal correction at one Mach number.
#[derive(Clone, Debug)]
pub struct ModalCorrection {
    /// Mach number it was computed at.
    pub mach: f64,
    /// Reference semi-chord b = c̄/2 of the reduced frequency \[m\].
    pub reference_length: f64,
    /// Retained modes n.
    pub modes: usize,
    /// Reduced frequencies of the samples (k > 0).
    pub frequencies: Vec<f64>,
    /// ΔQ(ik) at the sampled k, (n + 2) × (n + 1), per unit q∞ [N per unit coordinate / Pa].
    pub samples: Vec<DMatrix<Complex<f64>>>,
    /// The rational function approximation of the samples (A₀ = ΔQ(0)).
    pub fit: RationalFit,
    /// Largest relative error of the fit over the samples ([`RationalFit::relative_error`]).
    pub fit_error: f64,
    /// The exact correction at any k (None when built from samples alone).
    harmonic: Option<HarmonicCorrection>,
}

impl ModalCorrection {
    /// The correction of `model` at Mach `mach` if its aerodynamics is
    /// [`Aerodynamics::LiftingSurface`] (None for strip theory).
    pub fn for_model(
        model: &AeroelasticModel,
        mach: f64,
        static_temperature: Option<f64>,
    ) -> Result<Option<Self>, CorrectionError> {
        Self::with_lag_roots(model, mach, static_temperature, None)
    }

    /// [`Self::for_model`] with the lag roots `roots` (None: its own, spread over the reduced
    /// frequencies the modes need at `mach`):
    /// corrections at several Mach numbers that share their lag roots share the meaning of
    /// their lag states, so that they can be interpolated ([`crate::coupling::loads::mach_stations`]).
    pub fn with_lag_roots(
        model: &AeroelasticModel,
        mach: f64,
        static_temperature: Option<f64>,
        roots: Option<&[f64]>,
    ) -> Result<Option<Self>, CorrectionError> {
        let Aerodynamics::LiftingSurface { boxes, lags } = model.aero.settings.aerodynamics else {
            return Ok(None);
        };
        let params = LiftingSurfaceParams {
            chordwise_boxes: boxes,
            ..LiftingSurfaceParams::default()
        };
        let planform = Planform::from_fin(&model.fin.definition().planform);
        let surface = LiftingSurface::new(planform, mach, &params)
            .map_err(CorrectionError::LiftingSurface)?;
        let n = model.mode_count();
        let mesh = &model.structure.mesh;
        // shapes: the modes (their w interpolated on the grid), the plunge weight Φ = 1
        // (normal force) and h = −x (the incidence, and the pitching-moment weight)
        let shape = |j: usize, x: f64, y: f64| -> (f64, f64) {
            if j < n {
                let s = mesh.stencil(x, y);
                (0..4).fold((0.0, 0.0), |(h, hx), a| {
                    let w = model.mode_w(s.nodes[a], j);
                    (h + s.value[a] * w, hx + s.d_dx[a] * w)
                })
            } else if j == n {
                (1.0, 0.0)
            } else {
                (-x, -1.0)
            }
        };
        let solver = surface
            .prepare(n + RESULTANT_ROWS, &shape)
            .map_err(CorrectionError::LiftingSurface)?;
        let reference_length = reference_semichord(model);
        let zero = DMatrix::zeros(n + RESULTANT_ROWS, n + RESULTANT_ROWS);
        let mut harmonic = HarmonicCorrection {
            solver,
            modes: n,
            reference_length,
            q_3d: zero.clone(),
            q_pt1: zero,
        };
        let k_max = highest_reduced_frequency(model, mach, static_temperature)
            .min(harmonic.max_reduced_frequency());
        let steady = harmonic.at(0.0)?.map(|c| c.re);
        let frequencies: Vec<f64> = (1..=FIT_SAMPLES)
            .map(|j| k_max * (j as f64 / FIT_SAMPLES as f64).powf(1.5))
            .collect();
        let samples = frequencies
            .iter()
            .map(|&k| harmonic.at(k))
            .collect::<Result<Vec<_>, _>>()?;
        let mut c = Self::from_samples(
            mach,
            reference_length,
            steady,
            frequencies,
            samples,
            roots
                .map_or_else(|| lag_roots(lags, k_max), <[f64]>::to_vec)
                .as_slice(),
        )
        .map_err(CorrectionError::Fit)?;
        c.harmonic = Some(harmonic);
        Ok(Some(c))
    }

    /// The exact correction at any reduced frequency (a copy of the solver, for the p-k
    /// method); None for a correction built from samples alone.
    pub fn harmonic(&self) -> Option<HarmonicCorrection> {
        self.harmonic.clone()
    }

    /// The correction from its steady value ΔQ(0) and samples ΔQ(ik_j), fitted with the lag
    /// roots `lags`.
    pub fn from_samples(
        mach: f64,
        reference_length: f64,
        steady: DMatrix<f64>,
        frequencies: Vec<f64>,
        samples: Vec<DMatrix<Complex<f64>>>,
        lags: &[f64],
    ) -> Result<Self, FitError> {
        let modes = steady.ncols() - 1;
        let fit = RationalFit::fit(&steady, &frequencies, &samples, lags)?;
        let fit_error = fit.relative_error(&frequencies, &samples);
        Ok(Self {
            mach,
            reference_length,
            modes,
            frequencies,
            samples,
            fit,
            fit_error,
            harmonic: None,
        })
    }

    /// The weighted sum Σ w_j C_j of the fits of corrections `stations` = (C_j, w_j) that
    /// share their lag roots, as the correction at Mach `mach` (the interpolation of
    /// [`crate::coupling::loads::mach_stations`]; the weights sum to 1). It has no samples (its fit error is
    /// the largest of the stations') and no harmonic solver.
    pub fn blend(mach: f64, stations: &[(&ModalCorrection, f64)]) -> Self {
        let (first, _) = stations[0];
        let mut coefficients: Vec<DMatrix<f64>> = first
            .fit
            .coefficients
            .iter()
            .map(|a| DMatrix::zeros(a.nrows(), a.ncols()))
            .collect();
        for (c, w) in stations {
            debug_assert_eq!(c.fit.lags, first.fit.lags);
            for (sum, a) in coefficients.iter_mut().zip(&c.fit.coefficients) {
                *sum += a * *w;
            }
        }
        Self {
            mach,
            reference_length: first.reference_length,
            modes: first.modes,
            frequencies: Vec::new(),
            samples: Vec::new(),
            fit: RationalFit {
                lags: first.fit.lags.clone(),
                coefficients,
            },
            fit_error: stations
                .iter()
                .map(|(c, _)| c.fit_error)
                .fold(0.0, f64::max),
            harmonic: None,
        }
    }

    /// Number of lag terms.
    pub fn lag_count(&self) -> usize {
        self.fit.lag_count()
    }

    /// The time-domain operators at the flight condition `fs` (q∞, U∞, α).
    pub fn operators(&self, fs: &FreeStream) -> CorrectionOperators {
        let n = self.modes;
        let rows = n + RESULTANT_ROWS;
        let q = fs.dynamic_pressure;
        let tau = self.reference_length / fs.velocity;
        let a = &self.fit.coefficients;
        let block = |m: &DMatrix<f64>, scale: f64| -> Vec<f64> {
            let mut out = vec![0.0; rows * n];
            for r in 0..rows {
                for c in 0..n {
                    out[r * n + c] = scale * m[(r, c)];
                }
            }
            out
        };
        CorrectionOperators {
            modes: n,
            stiffness: block(&a[0], q),
            damping: block(&a[1], q * tau),
            mass: block(&a[2], q * tau * tau),
            lags: self
                .fit
                .lags
                .iter()
                .zip(&a[3..])
                .map(|(g, m)| (g / tau, block(m, q)))
                .collect(),
            incidence: (0..rows).map(|r| q * a[0][(r, n)] * fs.alpha).collect(),
        }
    }
}

/// The correction as time-domain operators at one flight condition (module docs): row-major
/// (n + 2) × n matrices (rows: modes, F_z, M_y), the lag rates λ_l = γ_l U/b \[1/s\] with
/// their matrices, and the force of the rigid incidence.
#[derive(Clone, Debug, PartialEq)]
pub struct CorrectionOperators {
    pub modes: usize,
    /// q∞ A₀ [N/unit coordinate].
    pub stiffness: Vec<f64>,
    /// q∞ (b/U) A₁.
    pub damping: Vec<f64>,
    /// q∞ (b/U)² A₂.
    pub mass: Vec<f64>,
    /// (λ_l \[1/s\], q∞ A_{2+l}).
    pub lags: Vec<(f64, Vec<f64>)>,
    /// q∞ A₀,α α: the force of the rigid incidence (length n + 2).
    pub incidence: Vec<f64>,
}

impl CorrectionOperators {
    /// Makes `self` equal to `other`, reusing its buffers (no allocation when they hold
    /// `other`'s lengths already).
    pub fn copy_from(&mut self, other: &CorrectionOperators) {
        self.modes = other.modes;
        self.stiffness.clone_from(&other.stiffness);
        self.damping.clone_from(&other.damping);
        self.mass.clone_from(&other.mass);
        self.incidence.clone_from(&other.incidence);
        if self.lags.len() == other.lags.len() {
            for ((l, a), (lo, ao)) in self.lags.iter_mut().zip(&other.lags) {
                *l = *lo;
                a.clone_from(ao);
            }
        } else {
            self.lags.clone_from(&other.lags);
        }
    }

    /// Number of lag terms L.
    pub fn lag_count(&self) -> usize {
        self.lags.len()
    }

    /// Length of the lag state: L n.
    pub fn lag_state_len(&self) -> usize {
        self.lags.len() * self.modes
    }

    /// ΔQ at (x, ẋ, ẍ, lag states) into `out` (length n + 2): K x + C ẋ + M ẍ + Σ L_l x_l
    /// + the incidence force. Allocation-free.
    pub fn force(&self, x: &[f64], v: &[f64], a: &[f64], lag: &[f64], out: &mut [f64]) {
        let n = self.modes;
        for (r, o) in out.iter_mut().enumerate() {
            let row = r * n..(r + 1) * n;
            let mut f = self.incidence[r];
            for ((((k, c), m), x), (v, a)) in self.stiffness[row.clone()]
                .iter()
                .zip(&self.damping[row.clone()])
                .zip(&self.mass[row.clone()])
                .zip(x)
                .zip(v.iter().zip(a))
            {
                f += k * x + c * v + m * a;
            }
            for (l, (_, lm)) in self.lags.iter().enumerate() {
                f += lm[row.clone()]
                    .iter()
                    .zip(&lag[l * n..(l + 1) * n])
                    .map(|(m, s)| m * s)
                    .sum::<f64>();
            }
            *o = f;
        }
    }

    /// Adds the normal force and pitching moment of a correction force `force` (length
    /// n + 2, from [`CorrectionOperators::force`]) to the resultants `r`; the hinge moment
    /// about x = `hinge_x` \[m\] follows, M_h = M_y + x_h F_z.
    pub fn correct_resultants(&self, force: &[f64], hinge_x: f64, r: &mut Resultants<f64>) {
        let n = self.modes;
        r.normal_force += force[n];
        r.pitching_moment += force[n + 1];
        r.hinge_moment = r.pitching_moment + hinge_x * r.normal_force;
    }

    /// The steady correction at modal displacements `x` (at rest, the lag states zero):
    /// q∞ A₀ x + the incidence force (length n + 2).
    pub fn steady_force(&self, x: &[f64]) -> Vec<f64> {
        let zero = vec![0.0; self.modes];
        let mut f = vec![0.0; self.modes + RESULTANT_ROWS];
        self.force(x, &zero, &zero, &vec![0.0; self.lag_state_len()], &mut f);
        f
    }

    /// Lag states after a step of Δt by the trapezoidal rule (consistent with average
    /// acceleration Newmark): x_l⁺ = [(1 − λΔt/2) x_l + (Δt/2)(v + v⁺)]/(1 + λΔt/2).
    pub fn advance_lags(&self, dt: f64, lag: &[f64], v: &[f64], v_next: &[f64], out: &mut [f64]) {
        let n = self.modes;
        for (l, (rate, _)) in self.lags.iter().enumerate() {
            let h = 0.5 * rate * dt;
            let s = l * n..(l + 1) * n;
            for ((o, x), (v0, v1)) in out[s.clone()]
                .iter_mut()
                .zip(&lag[s])
                .zip(v.iter().zip(v_next))
            {
                *o = ((1.0 - h) * x + 0.5 * dt * (v0 + v1)) / (1.0 + h);
            }
        }
    }

    /// ∂ΔQ/∂a⁺ of the modal rows over one Newmark step (row-major n × n): the correction
    /// force is linear in the new acceleration through u⁺ = ũ + βΔt² a⁺, v⁺ = ṽ + γΔt a⁺
    /// and the lag states, D = βΔt² K + γΔt C + M + Σ_l (γΔt²/2)/(1 + λ_lΔt/2) L_l.
    pub fn step_derivative(&self, dt: f64, beta: f64, gamma: f64) -> Vec<f64> {
        let mut d = vec![0.0; self.modes * self.modes];
        self.step_derivative_into(dt, beta, gamma, &mut d);
        d
    }

    /// [`CorrectionOperators::step_derivative`] into `out` (n × n). Allocation-free.
    pub fn step_derivative_into(&self, dt: f64, beta: f64, gamma: f64, out: &mut [f64]) {
        let n = self.modes;
        for (i, out) in out.iter_mut().enumerate().take(n * n) {
            *out = beta * dt * dt * self.stiffness[i] + gamma * dt * self.damping[i] + self.mass[i];
            for (rate, lm) in &self.lags {
                *out += 0.5 * gamma * dt * dt / (1.0 + 0.5 * rate * dt) * lm[i];
            }
        }
    }
}

/// The reference semi-chord b = c̄/2 of the model's reduced frequencies \[m\].
pub fn reference_semichord(model: &AeroelasticModel) -> f64 {
    0.5 * model.aero.reference_length
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aerodynamics::gas::free_stream::FlowCondition;
    use crate::aerodynamics::lifting_surface::rational_fit::lag_roots;

    fn synthetic(n: usize, lags: usize) -> ModalCorrection {
        let shape = (n + RESULTANT_ROWS, n + 1);
        let coeffs: Vec<DMatrix<f64>> = (0..3 + lags)
            .map(|t| {
                DMatrix::from_fn(shape.0, shape.1, |r, c| {
                    0.01 * ((r * 7 + c * 3 + t) as f64).cos() / (1.0 + t as f64)
                })
            })
            .collect();
        let truth = RationalFit {
            lags: lag_roots(lags, 0.5),
            coefficients: coeffs,
        };
        let k: Vec<f64> = (1..=8).map(|j| 0.5 * j as f64 / 8.0).collect();
        let samples = k
            .iter()
            .map(|&kj| truth.at(Complex::new(0.0, kj)))
            .collect();
        ModalCorrection::from_samples(
            2.0,
            0.05,
            truth.coefficients[0].clone(),
            k,
            samples,
            &truth.lags,
        )
        .unwrap()
    }

    /// In harmonic motion x = x̂ e^{iωt} the lag states are x̂_l = iω x̂/(iω + λ_l) and the
    /// operators reproduce q∞ times the fitted ΔQ(ik) at k = ωb/U.
    #[test]
    fn operators_reproduce_the_fit_in_harmonic_motion() {
        let c = synthetic(3, 2);
        let fs = FreeStream::new(FlowCondition {
            mach: 2.0,
            dynamic_pressure: 50e3,
            alpha: 0.0,
            static_temperature: None,
        })
        .unwrap();
        let op = c.operators(&fs);
        let omega = 900.0;
        let k = omega * c.reference_length / fs.velocity;
        let fit = c.fit.at(Complex::new(0.0, k));
        let n = 3;
        for col in 0..n {
            // complex response of unit x̂ = e_col: evaluate the real operators on Re and Im
            let s = Complex::new(0.0, omega);
            let got: Vec<Complex<f64>> = (0..n + RESULTANT_ROWS)
                .map(|r| {
                    let idx = r * n + col;
                    let mut f = Complex::new(op.stiffness[idx], 0.0)
                        + s * op.damping[idx]
                        + s * s * op.mass[idx];
                    for (rate, lm) in &op.lags {
                        f += lm[idx] * s / (s + rate);
                    }
                    f
                })
                .collect();
            for (r, g) in got.iter().enumerate() {
                let want = fit[(r, col)] * 50e3;
                assert!((g - want).norm() < 1e-9 * want.norm().max(1.0), "{r},{col}");
            }
        }
    }

    /// The trapezoidal lag update is exact for a constant rate input (the filter's
    /// response to ẋ = const is x_l → ẋ/λ): a steady state is kept.
    #[test]
    fn lag_update_keeps_the_steady_state() {
        let c = synthetic(2, 3);
        let fs = FreeStream::new(FlowCondition {
            mach: 2.0,
            dynamic_pressure: 10e3,
            alpha: 0.0,
            static_temperature: None,
        })
        .unwrap();
        let op = c.operators(&fs);
        let v = [0.3, -0.2];
        let lag: Vec<f64> = op
            .lags
            .iter()
            .flat_map(|(rate, _)| v.iter().map(move |v| v / rate))
            .collect();
        let mut next = vec![0.0; lag.len()];
        op.advance_lags(1e-4, &lag, &v, &v, &mut next);
        for (a, b) in lag.iter().zip(&next) {
            assert!((a - b).abs() < 1e-15 * a.abs().max(1e-300), "{a} {b}");
        }
    }
}

#[cfg(test)]
mod atm_tests {
    use super::*;
    use crate::aerodynamics::loads::AeroSettings;
    use crate::geometry::Fin;

    fn atm(lags: usize) -> AeroelasticModel {
        let settings = AeroSettings {
            aerodynamics: Aerodynamics::LiftingSurface {
                boxes: crate::aerodynamics::lifting_surface::DEFAULT_BOXES,
                lags,
            },
            ..AeroSettings::default()
        };
        AeroelasticModel::new(&Fin::default(), settings).unwrap()
    }

    /// The ATM wing at M 2.51: the steady correction of the lift-curve slope (the 3-D loss:
    /// tip cone, sweep), the fit error against the lag count, and the build time.
    #[test]
    fn atm_correction_and_fit_error() {
        for lags in 0..=4 {
            let model = atm(lags);
            let t = std::time::Instant::now();
            let c = ModalCorrection::for_model(&model, 2.51, None)
                .unwrap()
                .unwrap();
            let elapsed = t.elapsed();
            let n = model.mode_count();
            let s = model.aero.reference_area;
            let a0 = &c.fit.coefficients[0];
            let beta = (2.51f64 * 2.51 - 1.0).sqrt();
            eprintln!(
                "lags {lags}: fit error {:.3e}, dCLa = {:+.5} (strip 4/beta = {:.5}), \
                 k_max {:.4}, built in {elapsed:?}",
                c.fit_error,
                a0[(n, n)] / s,
                4.0 / beta,
                c.frequencies.last().unwrap()
            );
            assert!(c.fit_error.is_finite());
        }
    }
}
