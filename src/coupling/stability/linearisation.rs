//! The LTI aeroelastic system about a static equilibrium and its eigenvalues
//! (physics.md §7; the dissertation §2.9).
//!
//! About an equilibrium x_e, with K_a = ∂Q/∂x and C_a = ∂Q/∂ẋ exact (dual numbers):
//! ẍ + (C_s − C_a) ẋ + (Ω² − K_a) x = 0, C_s = diag(2 ζ_s ω). The state matrix
//! A = [[0, I], [−(Ω² − K_a), −(C_s − C_a)]] has eigenvalues λ = −ζ ω_n ± i ω_d, computed by
//! [`crate::coupling::stability::eigen`] (balancing, Francis QR with exceptional shifts,
//! residual check).
//!
//! With the lifting-surface correction ([`crate::coupling::loads::correction`]) in its
//! time-domain form, M ẍ + D ẋ + S x = Σ_l L_l x_l, ẋ_l = ẋ − λ_l x_l, with
//! M = I − q(b/U)² A₂, D = C_s − C_a − q(b/U) A₁, S = Ω² − K_a − q A₀, L_l = q A_{2+l}: the
//! state z = [x; ẋ; x_1 … x_L] has the (2 + L) n × (2 + L) n matrix
//! A = [[0, I, 0…], [−M⁻¹S, −M⁻¹D, M⁻¹L_1 …], [0, I, −λ_1 I, …], …].
//!
//! physics.md is the project's physics specification, kept outside this repository (see
//! the README, "Method").

use crate::aerodynamics::gas::free_stream::{FlowError, FreeStream};
use crate::aerodynamics::strip::shock_expansion::EnvelopeLimit;
use crate::coupling::equilibrium::{
    modal_equilibrium_from, EquilibriumError, EquilibriumParams, ModalEquilibrium,
};
use crate::coupling::loads::correction::CorrectionError;
use crate::coupling::model::aeroelastic::AeroelasticModel;
use crate::coupling::model::modal_terms::ModalTerms;
use crate::coupling::stability::eigen::{eigen, Eigen, EigenError};
use nalgebra::{Complex, DMatrix};
use std::fmt;

/// The LTI system about an equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearisation {
    /// Modal count n.
    pub n: usize,
    /// Equilibrium.
    pub equilibrium: ModalEquilibrium,
    /// ∂Q/∂ẋ of the SE/LPT loads (row-major n × n).
    pub c_aero: Vec<f64>,
    /// Stiffness S and damping D of the LTI system (row-major n × n; module docs).
    pub stiffness: Vec<f64>,
    pub damping: Vec<f64>,
    /// Mass M = I − q(b/U)² A₂ (row-major n × n; the identity without the correction).
    pub mass: Vec<f64>,
    /// The correction's lag terms (λ_l \[1/s\], L_l row-major n × n).
    pub lags: Vec<(f64, Vec<f64>)>,
    /// Dynamic pressure of the linearisation \[Pa\].
    pub dynamic_pressure: f64,
}

/// One aeroelastic mode of the LTI system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroelasticMode {
    /// Eigenvalue λ = σ + i ω_d [1/s] (the member of the pair with ω_d ≥ 0).
    pub eigenvalue: Complex<f64>,
    /// Damped frequency ω_d / 2π \[Hz\].
    pub frequency_hz: f64,
    /// Damping ratio ζ = −σ / |λ|.
    pub damping_ratio: f64,
}

impl AeroelasticMode {
    pub(super) fn from_eigenvalue(l: Complex<f64>) -> Self {
        let mag = l.norm();
        Self {
            eigenvalue: l,
            frequency_hz: l.im / (2.0 * std::f64::consts::PI),
            damping_ratio: if mag > 0.0 { -l.re / mag } else { 0.0 },
        }
    }
}

/// Errors of the stability analysis.
#[derive(Clone, Debug, PartialEq)]
pub enum StabilityError {
    Flow(FlowError),
    Equilibrium {
        q: f64,
        error: EquilibriumError,
    },
    /// The eigenvalues of the state matrix could not be computed (non-finite entries) or
    /// failed their residual check.
    Eigen(EigenError),
    /// A setting of the search outside its range: its name, value and the allowed range.
    Setting {
        name: &'static str,
        value: f64,
        range: String,
    },
    /// The p-k method's harmonic lifting-surface forces could not be evaluated.
    Correction(CorrectionError),
    /// The p-k iteration of a mode did not converge.
    PkNotConverged {
        q: f64,
        mode: usize,
        /// The iteration cap that was reached.
        iterations: usize,
        reduced_frequency: f64,
    },
}

impl StabilityError {
    /// Whether this is a limit of the method at that q (the static equilibrium leaves the
    /// shock-expansion envelope: a detached shock, subsonic flow behind a shock, an expansion
    /// past ν_max; or the equilibrium path folds: static divergence), not a numerical
    /// failure.
    pub fn is_method_limit(&self) -> bool {
        match self {
            StabilityError::Equilibrium { error, .. } => match error {
                EquilibriumError::Aerodynamics(o) => !matches!(o.limit, EnvelopeLimit::NonFinite),
                EquilibriumError::SingularJacobian { .. } | EquilibriumError::Divergence { .. } => {
                    true
                }
                EquilibriumError::NotConverged { .. } => false,
            },
            _ => false,
        }
    }
}

impl fmt::Display for StabilityError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StabilityError::Flow(e) => write!(f, "stability analysis: {e}"),
            StabilityError::Equilibrium { q, error } => {
                write!(f, "stability analysis at q = {q:.1} Pa: {error}")
            }
            StabilityError::Eigen(e) => write!(f, "stability analysis: state matrix: {e}"),
            StabilityError::Setting { name, value, range } => {
                write!(f, "flutter search: {name} = {value} is outside {range}")
            }
            StabilityError::Correction(e) => write!(f, "p-k flutter analysis: {e}"),
            StabilityError::PkNotConverged {
                q,
                mode,
                iterations,
                reduced_frequency,
            } => write!(
                f,
                "p-k flutter analysis at q = {q:.1} Pa: the iteration of mode {} did not \
                 converge in {iterations} iterations (last reduced frequency {reduced_frequency:.6})",
                mode + 1
            ),
        }
    }
}

impl std::error::Error for StabilityError {}

/// Linearises about the static equilibrium at `fs` (found from `x0` by Newton), with the
/// lifting-surface correction's operators at `fs` if given, and a spindle's actuator on the
/// piece of the dead zone the equilibrium lies on (the contact state, or the gap when
/// |θ − δ| < g), or the linear spring `terms.actuator_stiffness`.
pub fn linearise(
    model: &AeroelasticModel,
    fs: &FreeStream,
    terms: ModalTerms,
    x0: &[f64],
    structural_damping: f64,
    params: EquilibriumParams,
) -> Result<Linearisation, EquilibriumError> {
    linearise_from(model, fs, terms, x0, None, structural_damping, params)
}

/// [`linearise`] with the equilibrium's first tangent given
/// ([`modal_equilibrium_from`]: one dual-number pass fewer, the same linearisation within
/// the equilibrium's tolerance).
pub fn linearise_from(
    model: &AeroelasticModel,
    fs: &FreeStream,
    terms: ModalTerms,
    x0: &[f64],
    tangent: Option<&[f64]>,
    structural_damping: f64,
    params: EquilibriumParams,
) -> Result<Linearisation, EquilibriumError> {
    let n = model.mode_count();
    let correction = terms.correction;
    let eq = modal_equilibrium_from(model, fs, terms, x0, tangent, params)?;
    // K_aero at x_e is the equilibrium's own (its final dual pass is at x_e, the pass that
    // `jacobians` would repeat: the same numbers): only C_aero needs evaluating, in one
    // single-direction pass (piston theory is local, AeroelasticModel::damping_jacobian;
    // equal to the dual passes' to round-off)
    let k_aero = &eq.k_aero;
    let mut c_aero = vec![0.0; n * n];
    model
        .damping_jacobian(
            fs,
            &eq.x,
            &vec![0.0; n],
            &mut model.workspace(),
            &mut c_aero,
        )
        .map_err(EquilibriumError::Aerodynamics)?;
    let w = model.omega();
    let actuator = model.mount.as_ref().map(|m| {
        m.stiffness(
            model.pitch_of(&eq.x) - terms.delta,
            terms.actuator_stiffness,
        )
    });
    let structural = model.modal_damping(structural_damping);
    let mut stiffness = vec![0.0; n * n];
    let mut damping = vec![0.0; n * n];
    let mut mass = vec![0.0; n * n];
    for (r, w_r) in w.iter().enumerate() {
        for c in 0..n {
            let diag = r == c;
            let i = r * n + c;
            let (kc, cc, mc) = correction.map_or((0.0, 0.0, 0.0), |k| {
                (k.stiffness[i], k.damping[i], k.mass[i])
            });
            let ka = actuator.as_ref().map_or(0.0, |k| k[i]);
            stiffness[i] = if diag { w_r * w_r } else { 0.0 } + ka - k_aero[i] - kc;
            damping[i] = structural[i] - c_aero[i] - cc;
            mass[i] = f64::from(u8::from(diag)) - mc;
        }
    }
    let lags = correction.map_or_else(Vec::new, |k| {
        k.lags
            .iter()
            .map(|(rate, m)| (*rate, m[..n * n].to_vec()))
            .collect()
    });
    Ok(Linearisation {
        n,
        equilibrium: eq,
        c_aero,
        stiffness,
        damping,
        mass,
        lags,
        dynamic_pressure: fs.dynamic_pressure,
    })
}

impl Linearisation {
    /// Size of the state z = [x; ẋ; x_1 … x_L]: (2 + L) n.
    pub fn state_size(&self) -> usize {
        (2 + self.lags.len()) * self.n
    }

    /// The state matrix A of ż = A z, z = [x; ẋ; x_1 … x_L] (module docs); 2n × 2n without
    /// the correction.
    pub fn state_matrix(&self) -> DMatrix<f64> {
        let n = self.n;
        let size = self.state_size();
        // The ẍ rows, M⁻¹ [−S, −D, L_1, …], in the columns of z.
        let mut rows = DMatrix::<f64>::zeros(n, size);
        for r in 0..n {
            for c in 0..n {
                rows[(r, c)] = -self.stiffness[r * n + c];
                rows[(r, n + c)] = -self.damping[r * n + c];
                for (l, (_, lm)) in self.lags.iter().enumerate() {
                    rows[(r, (2 + l) * n + c)] = lm[r * n + c];
                }
            }
        }
        if !self.mass_is_identity() {
            let m = DMatrix::from_row_slice(n, n, &self.mass);
            rows = m
                .lu()
                .solve(&rows)
                .unwrap_or_else(|| DMatrix::from_element(n, size, f64::NAN));
        }
        let mut a = DMatrix::<f64>::zeros(size, size);
        for r in 0..n {
            a[(r, n + r)] = 1.0;
            for c in 0..size {
                a[(n + r, c)] = rows[(r, c)];
            }
        }
        for (l, (rate, _)) in self.lags.iter().enumerate() {
            let base = (2 + l) * n;
            for r in 0..n {
                a[(base + r, n + r)] = 1.0;
                a[(base + r, base + r)] = -rate;
            }
        }
        a
    }

    fn mass_is_identity(&self) -> bool {
        let n = self.n;
        self.mass
            .iter()
            .enumerate()
            .all(|(i, &m)| m == f64::from(u8::from(i / n == i % n)))
    }

    /// Eigenvalues and eigenvectors of the state matrix, every pair checked by its residual
    /// ([`crate::coupling::stability::eigen::eigen`]).
    pub fn eigen(&self) -> Result<Eigen, StabilityError> {
        eigen(&self.state_matrix()).map_err(StabilityError::Eigen)
    }

    /// The n aeroelastic modes (eigenvalues with ω_d ≥ 0; real pairs count as two
    /// zero-frequency modes), sorted by frequency, from [`Linearisation::eigen`].
    ///
    /// With the lag states of the lifting-surface correction the state matrix has L n more
    /// eigenvalues, the aerodynamic lag roots (real, near −λ_l). The n structural modes are
    /// then the eigenvalues whose eigenvector lies most in the displacement block rather
    /// than in the lag states, s = ‖x‖²/(‖x‖² + Σ_l ‖x_l‖²): for a structural mode
    /// x_l = λ x/(λ + λ_l), so s is of order one, while a lag root λ ≈ −λ_l has s ≈ 0.
    pub fn modes(&self) -> Result<Vec<AeroelasticMode>, StabilityError> {
        Ok(self.modes_from(&self.eigen()?))
    }

    /// The modes of [`Linearisation::modes`] from an eigen-decomposition of the state
    /// matrix.
    pub fn modes_from(&self, e: &Eigen) -> Vec<AeroelasticMode> {
        if self.lags.is_empty() {
            return modes_of(&e.values, self.n);
        }
        let n = self.n;
        let mut ranked: Vec<(f64, Complex<f64>)> = e
            .values
            .iter()
            .enumerate()
            .filter(|(_, l)| l.im >= 0.0)
            .map(|(k, &l)| {
                let v = e.vectors.column(k);
                let x: f64 = v.rows(0, n).iter().map(|c| c.norm_sqr()).sum();
                let lag: f64 = v
                    .rows(2 * n, v.len() - 2 * n)
                    .iter()
                    .map(|c| c.norm_sqr())
                    .sum();
                (x / (x + lag).max(f64::MIN_POSITIVE), l)
            })
            .collect();
        ranked.sort_by(|a, b| b.0.total_cmp(&a.0));
        // n modes: a complex pair counts once, a real eigenvalue as half of a pair
        let (mut count, mut chosen) = (0usize, Vec::new());
        for (_, l) in ranked {
            if count >= 2 * n {
                break;
            }
            count += if l.im > 0.0 { 2 } else { 1 };
            chosen.push(l);
        }
        modes_of(&chosen, n)
    }
}

/// The `n` aeroelastic modes of the eigenvalues of a state matrix: the members of the
/// complex pairs with ω_d > 0, then each pair of real eigenvalues (sorted by decreasing
/// real part) as one overdamped mode represented by its less stable member; sorted by
/// frequency.
fn modes_of(eigenvalues: &[Complex<f64>], n: usize) -> Vec<AeroelasticMode> {
    let mut upper: Vec<Complex<f64>> = eigenvalues.iter().copied().filter(|l| l.im > 0.0).collect();
    let mut real: Vec<Complex<f64>> = eigenvalues
        .iter()
        .copied()
        .filter(|l| l.im == 0.0)
        .collect();
    real.sort_by(|a, b| b.re.total_cmp(&a.re));
    upper.extend(real.iter().step_by(2).copied());
    upper.truncate(n);
    let mut modes: Vec<AeroelasticMode> = upper
        .into_iter()
        .map(AeroelasticMode::from_eigenvalue)
        .collect();
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    modes
}

#[cfg(test)]
pub(in crate::coupling) mod tests {
    use super::*;
    use crate::aerodynamics::gas::free_stream::FlowCondition;
    use crate::aerodynamics::loads::AeroSettings;
    use crate::coupling::model::aeroelastic::D8;
    use crate::geometry::Fin;

    /// The ATM fin on a 10 × 22 mesh with `modes` modes (also the flutter search's and the
    /// simulation's tests').
    pub(in crate::coupling) fn small_model(modes: usize) -> AeroelasticModel {
        let mut def = *Fin::default().definition();
        def.mesh.chordwise = 10;
        def.mesh.spanwise = 22;
        def.modes = modes;
        AeroelasticModel::new(&Fin::new(def).unwrap(), AeroSettings::default()).unwrap()
    }

    /// `linearise` takes K_aero from the equilibrium and C_aero from its own
    /// single-direction pass: the matrices of `jacobians` with damping at the equilibrium,
    /// K bitwise and C to round-off.
    #[test]
    fn linearisation_equals_the_full_jacobians() {
        for modes in [4, 6] {
            let model = small_model(modes);
            let fs = FreeStream::new(FlowCondition {
                mach: 2.51,
                dynamic_pressure: 100e3,
                alpha: 2f64.to_radians(),
                static_temperature: None,
            })
            .unwrap();
            let n = model.mode_count();
            let lin = linearise(
                &model,
                &fs,
                ModalTerms::default(),
                &vec![0.0; n],
                0.01,
                EquilibriumParams::default(),
            )
            .unwrap();
            let mut ws = model.workspace::<D8>();
            let (mut k, mut c) = (vec![0.0; n * n], vec![0.0; n * n]);
            model
                .jacobians(
                    &fs,
                    &lin.equilibrium.x,
                    &vec![0.0; n],
                    &mut ws,
                    true,
                    &mut k,
                    &mut c,
                )
                .unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&lin.equilibrium.k_aero), bits(&k), "{modes} modes");
            let norm = c.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let diff = c
                .iter()
                .zip(&lin.c_aero)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(diff <= 1e-13 * norm, "{modes} modes: {diff:e} of {norm:e}");
            assert!(c.iter().any(|v| *v != 0.0));
        }
    }

    /// A state matrix with a NaN entry gives the typed error naming the entry, instead of
    /// iterating on it; the same linearisation with finite entries gives n modes.
    #[test]
    fn eigenvalues_of_a_non_finite_state_matrix_are_an_error() {
        let model = small_model(4);
        let fs = FreeStream::new(FlowCondition {
            mach: 2.51,
            dynamic_pressure: 50e3,
            alpha: 0.5f64.to_radians(),
            static_temperature: None,
        })
        .unwrap();
        let mut lin = linearise(
            &model,
            &fs,
            ModalTerms::default(),
            &[0.0; 4],
            0.0,
            EquilibriumParams::default(),
        )
        .unwrap();
        assert_eq!(lin.modes().unwrap().len(), 4);
        lin.stiffness[1] = f64::NAN;
        let err = lin.modes().unwrap_err();
        // Row 4 + 1 (the second-order rows), column 2 of the 8 x 8 state matrix.
        assert!(
            matches!(
                err,
                StabilityError::Eigen(EigenError::NonFinite { row: 4, col: 1, .. })
            ),
            "{err:?}"
        );
        assert!(err.to_string().contains("(5, 2) = NaN"), "{err}");
    }
}
