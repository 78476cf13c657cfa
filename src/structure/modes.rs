//! Normal modes of the fin on its mount: K φ = ω² M φ for the lowest n modes,
//! mass-normalised (φᵀ M φ = 1), physics.md §3; for the spindle a basis that represents the
//! actuator's in-gap and contact states (`docs/mount.md`).
//!
//! **Eigenvectors.** With the diagonal lumped mass, (K + σ M) φ = (ω² + σ) M φ is the
//! standard symmetric problem A v = (ω² + σ) v, A = M^−½ (K + σ M) M^−½, v = M^½ φ. Its
//! lowest eigenvalues are the largest of A⁻¹, found by shift-invert Lanczos
//! ([`super::lanczos`]) with one sparse Cholesky factorisation of K + σ M
//! ([`super::sparse`]): O(nnz(L)) per iteration, no dense decomposition of the full
//! matrices. σ = 0 except for the singular in-gap stiffness of the spindle (the reference of
//! [`NormalModes::basis_error`]). Every returned eigenvector is checked by the relative
//! residual of the shift-invert problem it was computed from, A = K + σ M (with the
//! actuator spring in contact), ρ = ‖φ − (ω² + σ) A⁻¹ M φ‖_M / ‖φ‖_M (‖x‖_M² = xᵀ M x),
//! which bounds the relative error of ω² + σ: for symmetric A, M and ‖φ‖_M = 1, the pencil
//! has an eigenvalue within ρ/(ω² + σ) of 1/(ω² + σ) (Parlett, *The Symmetric Eigenvalue
//! Problem*, Thm. 4-5-1). The force residual ‖A φ − (ω² + σ) M φ‖ / ‖A φ‖ is not used:
//! computing A φ cancels the stiff, light rotational DOF of thin plates, which leaves a
//! round-off floor of order ε ω_max²/ω² (ω_max of the whole mesh; on a 0.3 mm plate with
//! 2 mm bevels 6e−6 for modes accurate to 1e−14, issue 11's campaign, seed
//! 0x1100000000013b), and for the near-rigid pitch mode of a soft actuator it would be lost
//! in the rounding of K φ.
//!
//! **Which modes.** Clamped: the lowest n of (K, M). Spindle: the basis must carry the
//! fin's response to the actuator command δ and, with free-play, both the contact state and
//! the in-gap state (k_θ inactive, where the fin pitches freely). The command loads only
//! the pitch DOF (k_θ δ e_θ), a point load that the lowest eigenvectors of
//! (K_contact, M), K_contact = K + k_θ e_θ e_θᵀ, represent poorly: with the ATM wing's six
//! eigenvectors (k_θ = 1000 N·m/rad) a still-air command rotates the fin by 0.56 δ instead of
//! δ. Its exact static response is the rigid pitch r of the whole fin about the hinge axis,
//! K_contact⁻¹ k_θ e_θ = r, which is also the in-gap zero-energy shape. So the spindle's
//! basis, with or without free-play, is the lowest n − 1 contact modes plus r, made
//! M-orthonormal to them (Gram–Schmidt, twice) and combined by
//! Rayleigh–Ritz in the contact state (Bathe, *Finite Element Procedures*, 2nd ed., §10.3.2
//! and §11.6): the n vectors Ψ are M-orthonormal with Ψᵀ K_contact Ψ = diag(ω²), and in the
//! in-gap state Ψᵀ K Ψ = diag(ω²) − k_θ p pᵀ, p_k = Ψ_k,θ the θ components
//! ([`NormalModes::pitch`], [`NormalModes::modal_stiffness`]). The in-gap rigid pitch lies in
//! the span, so its zero frequency is exact; the Ritz vectors are not eigenvectors of either
//! state, so their residuals are reported, not checked, and the basis is judged by its
//! frequencies against the full-order model in both states ([`NormalModes::basis_error`];
//! the numbers are in `docs/mount.md`). The alternative, Karpel's fictitious masses (Karpel
//! & Newman, J. Aircraft 12(10), 1975; Karpel & Wieseman, J. Aircraft 31(5), 1994), needs
//! a tuned fictitious inertia on θ and leaves the in-gap zero frequency approximate; the
//! rigid pitch added here represents it exactly at no tuning.
//!
//! **Sign convention**: each shape is scaled so that the transverse displacement w at the
//! tip leading-edge node is positive; where it is negligible there (|w| < 10⁻³ of the
//! largest tip |w|), the tip node with the largest |w| is made positive. For a mode
//! dominated by the rigid pitch, w_tipLE = −(x_tipLE − x_h) θ > 0 makes θ negative (nose down)
//! when the tip leading edge lies aft of the hinge axis (the swept ATM wing) and positive
//! when it lies ahead.

use super::assembly::StructuralModel;
use super::lanczos::{dot, largest_eigenpairs, LanczosError, LanczosParams};
use super::sparse::{FactorError, SpdFactor, SymmetricMatrix};
use super::static_correction::{append_krylov_vectors, append_load_corrections, ritz_split};
use std::borrow::Cow;
use std::f64::consts::PI;
use std::fmt;

/// Largest accepted residual ρ = ‖φ − (ω² + σ) A⁻¹ M φ‖_M / ‖φ‖_M of a returned
/// eigenvector (a bound of the relative error of ω² + σ; Lanczos stops at 1e−12 of it).
pub const MODE_RESIDUAL_TOLERANCE: f64 = 1e-8;

/// Smallest M-norm of the rigid pitch left after removing its projection on the contact
/// modes, relative to its own: below it the contact modes already hold the shape to within
/// rounding, it adds no independent vector, and the basis is the n contact eigenvectors.
pub const IN_GAP_SHAPE_INDEPENDENCE: f64 = 1e-10;

/// What the vectors of a modal basis are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModalBasis {
    /// Eigenvectors: of (K, M) for the clamped fin; of (K_contact, M) for a spindle whose
    /// contact modes already hold the rigid pitch (an actuator so soft that the rigid pitch
    /// is within [`IN_GAP_SHAPE_INDEPENDENCE`] of them). Each passed the residual check.
    Eigenvectors,
    /// Spindle: the lowest n − 1 contact eigenvectors (residual-checked) and the rigid pitch
    /// (the command's static shape and the in-gap zero-energy shape), combined by
    /// Rayleigh–Ritz in the contact state.
    ContactModesAndInGapShape,
    /// Spindle with free-play (n ≥ 3): the contact eigenvectors below the rigid-pitch
    /// frequency √(k_θ/(I_h + I_s)) (at least one, at most n − 2), the rigid pitch, and the
    /// actuator's load-dependent Ritz vectors A⁻¹ M r, … for the rest
    /// ([`super::static_correction`]), combined by Rayleigh–Ritz in the contact state.
    ContactModesAndActuatorRitzVectors,
}

/// State of the free-play actuator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HingeState {
    /// |θ − δ| ≥ g: the actuator spring k_θ acts.
    Contact,
    /// |θ − δ| < g: inside the free-play, no actuator stiffness.
    InGap,
}

/// Mass-normalised modal basis.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalModes {
    /// Circular frequencies ω_k [rad/s], ascending: natural frequencies of the clamped fin,
    /// contact-state natural (or, for [`ModalBasis::ContactModesAndInGapShape`], Ritz)
    /// frequencies of the spindle.
    pub omega: Vec<f64>,
    /// Shapes on the DOF, column-major `dof × modes` (φ_k = `shapes[k·dof..]`).
    pub shapes: Vec<f64>,
    /// DOF count (the pitch DOF included).
    pub dof: usize,
    /// Residual ρ = ‖φ − ω² K⁻¹ M φ‖_M / ‖φ‖_M of each vector (module documentation), K
    /// the contact stiffness for the spindle (≤ [`MODE_RESIDUAL_TOLERANCE`] for
    /// eigenvectors; reported, not checked, for the Ritz vectors of
    /// [`ModalBasis::ContactModesAndInGapShape`]).
    pub residuals: Vec<f64>,
    /// What the vectors are.
    pub basis: ModalBasis,
    /// θ component p_k of each vector \[rad per unit modal coordinate\]; empty for the
    /// clamped fin.
    pub pitch: Vec<f64>,
    /// Actuator stiffness k_θ \[N·m/rad\] the basis was built with (0 for the clamped fin).
    pub hinge_stiffness: f64,
    /// Static-correction vectors of given loads in the basis
    /// ([`NormalModes::with_load_corrections`]); 0 for the basis of [`NormalModes::new`].
    pub load_corrections: usize,
}

/// Why the modes could not be computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ModesError {
    Factor(FactorError),
    Lanczos(LanczosError),
    /// The aerodynamic loads that define the static-correction vectors of fin key
    /// `aero_vectors` could not be evaluated (the undeformed fin is outside the
    /// shock-expansion envelope at their reference condition).
    AerodynamicCorrection {
        /// Mach number of the reference condition (α = 0).
        mach: f64,
    },
    /// A mode failed the residual check.
    Residual {
        mode: usize,
        residual: f64,
        tolerance: f64,
    },
}

impl fmt::Display for ModesError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ModesError::Factor(e) => write!(f, "normal modes: stiffness factorisation failed: {e}"),
            ModesError::Lanczos(e) => write!(f, "normal modes: {e}"),
            ModesError::AerodynamicCorrection { mach } => write!(
                f,
                "normal modes: the aerodynamic loads of `aero_vectors` cannot be evaluated at their reference condition (M {mach}, alpha 0: a detached leading-edge shock on the undeformed fin); set `aero_vectors` to 0"
            ),
            ModesError::Residual {
                mode,
                residual,
                tolerance,
            } => write!(
                f,
                "normal modes: mode {} has relative residual {residual:.3e} > {tolerance:.1e}",
                mode + 1
            ),
        }
    }
}

impl std::error::Error for ModesError {}

/// Frequencies of a modal basis against the full-order model in both actuator states
/// \[Hz\], ascending, `count` of each.
#[derive(Clone, Debug, PartialEq)]
pub struct BasisError {
    /// Contact state: the basis frequencies ω_k/2π and the lowest of (K_contact, M).
    pub contact_basis_hz: Vec<f64>,
    pub contact_full_hz: Vec<f64>,
    /// In-gap state: the eigenvalues of diag(ω²) − k_θ p pᵀ and the lowest of (K, M)
    /// (shift-invert about −σ).
    pub in_gap_basis_hz: Vec<f64>,
    pub in_gap_full_hz: Vec<f64>,
    /// Shift σ = ω_1² of the contact basis [rad²/s²] of the in-gap full-order solution.
    pub shift: f64,
}

/// Eigenpairs of one (K + σ M, M) solution.
struct Eigen {
    omega: Vec<f64>,
    shapes: Vec<f64>,
    residuals: Vec<f64>,
}

impl NormalModes {
    /// Computes the modal basis of `count` vectors of a structural model (module docs).
    pub fn new(model: &StructuralModel, count: usize) -> Result<Self, ModesError> {
        let n = model.dof_count();
        let contact = StateStiffness::new(model, HingeState::Contact, 0.0);
        let (eigen, basis, hinge_stiffness) = match (model.spindle, &contact.pitch) {
            (Some(s), Some((_, r, _))) => {
                let freeplay = s.freeplay > 0.0 && count > 2;
                match contact_modes_and_rigid_pitch(&contact, r, count, freeplay)? {
                    Some(eigen) => (
                        eigen,
                        if freeplay {
                            ModalBasis::ContactModesAndActuatorRitzVectors
                        } else {
                            ModalBasis::ContactModesAndInGapShape
                        },
                        s.hinge_stiffness,
                    ),
                    None => (
                        lowest_modes(&contact, count)?,
                        ModalBasis::Eigenvectors,
                        s.hinge_stiffness,
                    ),
                }
            }
            (Some(s), None) => (
                lowest_modes(&contact, count)?,
                ModalBasis::Eigenvectors,
                s.hinge_stiffness,
            ),
            (None, _) => (
                lowest_modes(&contact, count)?,
                ModalBasis::Eigenvectors,
                0.0,
            ),
        };
        let Eigen {
            omega,
            mut shapes,
            residuals,
        } = eigen;
        let pitch = signed_shapes_and_pitch(model, &mut shapes);
        Ok(Self {
            omega,
            shapes,
            dof: n,
            residuals,
            basis,
            pitch,
            hinge_stiffness,
            load_corrections: 0,
        })
    }

    /// The basis augmented by the static-correction vectors K⁻¹ b of `loads` (column-major,
    /// one per DOF row; K the contact stiffness on a spindle), each M-orthonormalised
    /// against the vectors so far ([`append_load_corrections`]), and the whole combined by
    /// Rayleigh–Ritz in (K, M): the vectors that come out are mass-normalised with Ritz
    /// frequencies, ascending. A load whose response the basis already holds adds no
    /// vector. The residuals are reported, not checked (the vectors are not eigenvectors).
    pub fn with_load_corrections(
        &self,
        model: &StructuralModel,
        loads: &[f64],
    ) -> Result<Self, ModesError> {
        let n = self.dof;
        let kc = StateStiffness::new(model, HingeState::Contact, 0.0);
        let mut factor = SpdFactor::new(&kc.assembled).map_err(ModesError::Factor)?;
        let mut basis = self.shapes.clone();
        let added =
            append_load_corrections(&mut basis, kc.mass, |b| factor.solve_in_place(b), loads);
        // (M-orthonormal columns: Yᵀ M Y = I to rounding, never singular)
        let Some(Eigen {
            omega,
            mut shapes,
            residuals,
        }) = ritz_solution(&kc, &mut factor, &basis)
        else {
            return Ok(self.clone());
        };
        let pitch = signed_shapes_and_pitch(model, &mut shapes);
        Ok(Self {
            omega,
            shapes,
            dof: n,
            residuals,
            basis: self.basis,
            pitch,
            hinge_stiffness: self.hinge_stiffness,
            load_corrections: self.load_corrections + added,
        })
    }

    /// Number of modes.
    pub fn count(&self) -> usize {
        self.omega.len()
    }

    /// Frequencies f_k = ω_k / 2π \[Hz\] (contact state for the spindle).
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega.iter().map(|w| w / (2.0 * PI)).collect()
    }

    /// Shape of mode `k` on the DOF.
    pub fn shape(&self, k: usize) -> &[f64] {
        &self.shapes[k * self.dof..(k + 1) * self.dof]
    }

    /// Modal stiffness Ψᵀ K Ψ [N·m/rad² per unit modal coordinate², i.e. rad²/s²], row-major
    /// n × n: diag(ω²) in the contact state (and always for the clamped fin),
    /// diag(ω²) − k_θ p pᵀ in the in-gap state.
    pub fn modal_stiffness(&self, state: HingeState) -> Vec<f64> {
        let n = self.count();
        let mut k = vec![0.0; n * n];
        for (i, w) in self.omega.iter().enumerate() {
            k[i * n + i] = w * w;
        }
        if state == HingeState::InGap {
            for (i, pi) in self.pitch.iter().enumerate() {
                for (j, pj) in self.pitch.iter().enumerate() {
                    k[i * n + j] -= self.hinge_stiffness * pi * pj;
                }
            }
        }
        k
    }

    /// Frequencies of the basis in the in-gap state \[Hz\], ascending: √λ/2π of the
    /// eigenvalues λ of diag(ω²) − k_θ p pᵀ (negative rounding clipped to 0).
    pub fn in_gap_frequencies_hz(&self) -> Vec<f64> {
        use nalgebra::{DMatrix, SymmetricEigen};
        let n = self.count();
        let k = DMatrix::from_row_slice(n, n, &self.modal_stiffness(HingeState::InGap));
        let mut f: Vec<f64> = SymmetricEigen::new(k)
            .eigenvalues
            .iter()
            .map(|l| l.max(0.0).sqrt() / (2.0 * PI))
            .collect();
        f.sort_by(f64::total_cmp);
        f
    }

    /// The basis against the full-order model of `model` (the one it was built from) in
    /// both actuator states: the lowest `count` frequencies of (K_contact, M) and of the
    /// singular (K, M), the latter shift-inverted about −σ, σ = ω_1². Costs two more
    /// full-order eigensolutions; not part of building the basis.
    pub fn basis_error(&self, model: &StructuralModel) -> Result<BasisError, ModesError> {
        let count = self.count();
        let hz = |e: Eigen| e.omega.iter().map(|w| w / (2.0 * PI)).collect::<Vec<f64>>();
        let contact = lowest_modes(&StateStiffness::new(model, HingeState::Contact, 0.0), count)?;
        let shift = self.omega[0] * self.omega[0];
        let in_gap = lowest_modes(&StateStiffness::new(model, HingeState::InGap, shift), count)?;
        Ok(BasisError {
            contact_basis_hz: self.frequencies_hz(),
            contact_full_hz: hz(contact),
            in_gap_basis_hz: self.in_gap_frequencies_hz(),
            in_gap_full_hz: hz(in_gap),
            shift,
        })
    }
}

/// Largest number of subspace-iteration sweeps after Lanczos.
const MAX_POLISH_SWEEPS: usize = 4;

/// The stiffness of one actuator state, shifted: A = K + k e_θ e_θᵀ + σ M (k = k_θ in
/// contact, 0 in the gap, no term for the clamped fin), assembled for the factorisation
/// and applied to vectors through the rigid pitch r: A x = K (x − x_θ r) + k x_θ e_θ + σ M x.
/// K r = 0 in exact arithmetic, so this is A x; but the rounding of K x scales with
/// |K| |x|, and for a near-rigid x (the pitch mode of a soft actuator) K x would be lost
/// in it, while K (x − x_θ r) is as accurate as an elastic deformation.
struct StateStiffness<'a> {
    assembled: Cow<'a, SymmetricMatrix>,
    plate: &'a SymmetricMatrix,
    mass: &'a [f64],
    /// (pitch DOF, r, k) for the spindle.
    pitch: Option<(usize, Vec<f64>, f64)>,
    shift: f64,
}

impl<'a> StateStiffness<'a> {
    fn new(model: &'a StructuralModel, state: HingeState, shift: f64) -> Self {
        let pitch = match (model.pitch_dof, model.spindle, model.rigid_pitch()) {
            (Some(p), Some(s), Some(r)) => {
                let k = match state {
                    HingeState::Contact => s.hinge_stiffness,
                    HingeState::InGap => 0.0,
                };
                Some((p, r, k))
            }
            _ => None,
        };
        let mut assembled = match (&pitch, state) {
            (Some(_), HingeState::Contact) => model.contact_stiffness(),
            _ => Cow::Borrowed(&model.stiffness),
        };
        if shift != 0.0 {
            let sm: Vec<f64> = model.mass.iter().map(|m| shift * m).collect();
            assembled = Cow::Owned(assembled.plus_diagonal(&sm));
        }
        Self {
            assembled,
            plate: &model.stiffness,
            mass: &model.mass,
            pitch,
            shift,
        }
    }

    /// The same state with the shift raised by `extra` (A + extra M).
    fn shifted(&self, extra: f64) -> StateStiffness<'a> {
        let sm: Vec<f64> = self.mass.iter().map(|m| extra * m).collect();
        StateStiffness {
            assembled: Cow::Owned(self.assembled.plus_diagonal(&sm)),
            plate: self.plate,
            mass: self.mass,
            pitch: self.pitch.clone(),
            shift: self.shift + extra,
        }
    }

    /// y = A x (module docs of the type).
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        match &self.pitch {
            Some((p, r, k)) => {
                let theta = x[*p];
                let elastic: Vec<f64> = x.iter().zip(r).map(|(x, r)| x - theta * r).collect();
                self.plate.mul_vec(&elastic, y);
                y[*p] += k * theta;
            }
            None => self.plate.mul_vec(x, y),
        }
        if self.shift != 0.0 {
            y.iter_mut()
                .zip(x)
                .zip(self.mass)
                .for_each(|((y, x), m)| *y += self.shift * m * x);
        }
    }
}

/// The lowest `count` eigenpairs of (K + σ M) φ = (ω² + σ) M φ for one actuator state,
/// mass-normalised, residual-checked, not yet sign-normalised.
fn lowest_modes(a: &StateStiffness, count: usize) -> Result<Eigen, ModesError> {
    lowest_modes_and_factor(a, count).map(|(eigen, _, _)| eigen)
}

/// [`lowest_modes`] and the factorisation of A they were computed with, with the shifted
/// stiffness when the solution needed a shift (`Some`).
///
/// A near-singular A (an actuator so soft that its rigid pitch frequency is many orders of
/// magnitude below the elastic ones, or the in-gap state shifted by that tiny frequency)
/// amplifies the rounding of every solve along the near-null vector by the condition
/// number, and the residuals of the elastic modes then stall above the tolerance however
/// well Lanczos converged. The solution is then repeated once with A + σ' M, σ' the
/// second-lowest ω² + σ the first solution found (the lowest elastic one beside the
/// near-null vector, well determined even there; the only one when one mode is wanted):
/// the condition of A + σ' M is that of the elastic part, the ordering of the eigenvalues
/// is unchanged, and the residuals are those of that shifted
/// problem (Ericsson & Ruhe, Math. Comp. 35 (1980): the spectral transformation about a
/// shift).
fn lowest_modes_and_factor<'a>(
    a: &StateStiffness<'a>,
    count: usize,
) -> Result<(Eigen, SpdFactor, Option<StateStiffness<'a>>), ModesError> {
    match solve_and_check(a, count)? {
        Ok((eigen, factor)) => Ok((eigen, factor, None)),
        Err(first) => {
            let mut estimates: Vec<f64> = first.omega.iter().map(|w| w * w + a.shift).collect();
            estimates.sort_by(f64::total_cmp);
            let sigma = estimates[1.min(estimates.len() - 1)];
            let shifted = a.shifted(sigma);
            match solve_and_check(&shifted, count)? {
                Ok((mut eigen, factor)) => {
                    near_null_frequencies(a, sigma, &mut eigen);
                    Ok((eigen, factor, Some(shifted)))
                }
                Err(second) => Err(residual_error(&second.residuals)),
            }
        }
    }
}

/// Below the extra shift σ' of [`lowest_modes_and_factor`] (the near-null vector) the
/// shifted solution's ω² = 1/μ − σ' carries an absolute error of its convergence tolerance
/// times σ', which can be all of a tiny rigid-pitch ω². There the Rayleigh quotient of the
/// unshifted A, ω² = φᵀ A φ / φᵀ M φ − σ, is used instead: A φ = K (φ − φ_θ r) + k φ_θ e_θ
/// ([`StateStiffness::apply`]) applies K only to the small elastic part of a near-rigid φ,
/// so its rounding is that small part's, and the quotient is second-order in the error of
/// φ.
fn near_null_frequencies(a: &StateStiffness, sigma: f64, eigen: &mut Eigen) {
    let n = a.mass.len();
    let mut y = vec![0.0; n];
    for (w, phi) in eigen.omega.iter_mut().zip(eigen.shapes.chunks_exact(n)) {
        if *w * *w >= sigma {
            continue;
        }
        a.apply(phi, &mut y);
        let (mut pay, mut p2) = (0.0, 0.0);
        for ((p, y), m) in phi.iter().zip(&y).zip(a.mass) {
            pay += p * y;
            p2 += p * p * m;
        }
        *w = (pay / p2 - a.shift).max(0.0).sqrt();
    }
}

/// The first mode whose residual exceeds [`MODE_RESIDUAL_TOLERANCE`] (or is NaN).
fn residual_error(residuals: &[f64]) -> ModesError {
    let (mode, &residual) = residuals
        .iter()
        .enumerate()
        .find(|(_, r)| r.is_nan() || **r > MODE_RESIDUAL_TOLERANCE)
        .unwrap_or((0, &f64::NAN));
    ModesError::Residual {
        mode,
        residual,
        tolerance: MODE_RESIDUAL_TOLERANCE,
    }
}

/// One shift-invert solution of A, polished: `Ok` when every residual is within
/// [`MODE_RESIDUAL_TOLERANCE`], else the eigenpairs it reached (`Err`).
#[allow(clippy::type_complexity)]
fn solve_and_check(
    a: &StateStiffness,
    count: usize,
) -> Result<Result<(Eigen, SpdFactor), Eigen>, ModesError> {
    let (mass, shift) = (a.mass, a.shift);
    let n = mass.len();
    let mut factor = SpdFactor::new(&a.assembled).map_err(ModesError::Factor)?;
    let sqrt_m: Vec<f64> = mass.iter().map(|m| m.sqrt()).collect();
    let apply = |x: &[f64], y: &mut [f64]| {
        y.iter_mut()
            .zip(x)
            .zip(&sqrt_m)
            .for_each(|((y, x), s)| *y = x * s);
        factor.solve_in_place(y);
        y.iter_mut().zip(&sqrt_m).for_each(|(y, s)| *y *= s);
    };
    let (mu, v) = largest_eigenpairs(n, count, apply, LanczosParams::default())
        .map_err(ModesError::Lanczos)?;
    let mut shapes = v;
    shapes
        .chunks_exact_mut(n)
        .for_each(|phi| phi.iter_mut().zip(&sqrt_m).for_each(|(p, s)| *p /= s));
    let mut omega: Vec<f64> = mu
        .iter()
        .map(|m| (1.0 / m - shift).max(0.0).sqrt())
        .collect();
    let mut residuals = residuals_of(a, &mut factor, &omega, &shapes);
    // Lanczos' own test is this residual in its basis; should the explicit one fail (loss
    // of orthogonality), subspace-iteration sweeps (Bathe, *Finite Element Procedures*,
    // §11.6) reduce it by about (ω_k² + σ)/(ω_(k+1)² + σ) each.
    for _ in 0..MAX_POLISH_SWEEPS {
        if residuals.iter().all(|&r| r <= MODE_RESIDUAL_TOLERANCE) {
            break;
        }
        polish(a, &mut factor, &mut shapes, &mut omega);
        residuals = residuals_of(a, &mut factor, &omega, &shapes);
    }
    let eigen = Eigen {
        omega,
        shapes,
        residuals,
    };
    if eigen
        .residuals
        .iter()
        .all(|&r| r <= MODE_RESIDUAL_TOLERANCE)
    {
        Ok(Ok((eigen, factor)))
    } else {
        Ok(Err(eigen))
    }
}

/// The spindle basis of module docs: the lowest `count − 1` modes of (K_contact, M) (with
/// free-play: those below the rigid-pitch frequency, [`ritz_split`]), the rigid pitch
/// M-orthonormalised against them, with free-play the actuator's load-dependent Ritz
/// vectors ([`append_krylov_vectors`]) up to `count`, Rayleigh–Ritz in (K_contact, M);
/// `None` where the contact modes already hold the rigid pitch or a Ritz vector (it adds no
/// independent vector).
fn contact_modes_and_rigid_pitch(
    kc: &StateStiffness,
    rigid_pitch: &[f64],
    count: usize,
    freeplay: bool,
) -> Result<Option<Eigen>, ModesError> {
    let mass = kc.mass;
    let n = mass.len();
    let (mut basis, mut factor, shifted, omega_modes) = if count > 1 {
        let (eigen, factor, shifted) = lowest_modes_and_factor(kc, count - 1)?;
        (eigen.shapes, factor, shifted, eigen.omega)
    } else {
        let factor = SpdFactor::new(&kc.assembled).map_err(ModesError::Factor)?;
        (Vec::with_capacity(n), factor, None, Vec::new())
    };
    let m_norm = |v: &[f64]| {
        v.iter()
            .zip(mass)
            .map(|(v, m)| v * v * m)
            .sum::<f64>()
            .sqrt()
    };
    // r less its M-projection on the columns of `basis` (two Gram–Schmidt passes), and the
    // M-norm left relative to r's
    let orthogonal = |basis: &[f64]| {
        let mut r = rigid_pitch.to_vec();
        for _ in 0..2 {
            for phi in basis.chunks_exact(n) {
                let c: f64 = phi
                    .iter()
                    .zip(&r)
                    .zip(mass)
                    .map(|((p, r), m)| p * r * m)
                    .sum();
                r.iter_mut().zip(phi).for_each(|(r, p)| *r -= c * p);
            }
        }
        let remainder = m_norm(&r) / m_norm(rigid_pitch);
        (r, remainder)
    };
    // independence against every contact mode (the soft-actuator case of module docs)
    let (mut r, mut remainder) = orthogonal(&basis);
    if remainder.is_nan() || remainder < IN_GAP_SHAPE_INDEPENDENCE {
        return Ok(None);
    }
    if let (true, Some((_, _, k))) = (freeplay, &kc.pitch) {
        let inertia = m_norm(rigid_pitch).powi(2);
        basis = ritz_split(basis, &omega_modes, n, (k / inertia).sqrt(), count);
        (r, remainder) = orthogonal(&basis);
    }
    let kc = shifted.as_ref().unwrap_or(kc);
    let r_norm = m_norm(rigid_pitch);
    let scale = 1.0 / (remainder * r_norm);
    basis.extend(r.iter().map(|v| v * scale));
    let corrections = count - basis.len() / n;
    if corrections > 0 {
        let added =
            append_krylov_vectors(&mut basis, mass, |b| factor.solve_in_place(b), corrections);
        if added < corrections {
            return Ok(None);
        }
    }
    Ok(ritz_solution(kc, &mut factor, &basis))
}

/// The Rayleigh–Ritz solution in (A, M) of the columns of `basis` ([`rayleigh_ritz`]) with
/// its residuals (`factor` the factorisation of A); `None` where Yᵀ M Y is not positive
/// definite.
fn ritz_solution(a: &StateStiffness, factor: &mut SpdFactor, basis: &[f64]) -> Option<Eigen> {
    let n = a.mass.len();
    let count = basis.len() / n;
    let mut shapes = vec![0.0; n * count];
    let mut omega = vec![0.0; count];
    let mut ay = vec![0.0; basis.len()];
    for (col, out) in basis.chunks_exact(n).zip(ay.chunks_exact_mut(n)) {
        a.apply(col, out);
    }
    rayleigh_ritz(a, basis, &ay, &mut shapes, &mut omega)?;
    let residuals = residuals_of(a, factor, &omega, &shapes);
    Some(Eigen {
        omega,
        shapes,
        residuals,
    })
}

/// Applies the module's sign convention to each shape (column-major, `model.dof_count()`
/// rows) and returns their pitch components (empty for the clamped fin).
fn signed_shapes_and_pitch(model: &StructuralModel, shapes: &mut [f64]) -> Vec<f64> {
    let n = model.dof_count();
    for phi in shapes.chunks_exact_mut(n) {
        let sign = mode_sign(model, phi);
        phi.iter_mut().for_each(|p| *p *= sign);
    }
    model
        .pitch_dof
        .map(|p| shapes.chunks_exact(n).map(|phi| phi[p]).collect())
        .unwrap_or_default()
}

/// Residuals ρ = ‖φ − (ω² + σ) A⁻¹ M φ‖_M / ‖φ‖_M of each mode (module documentation),
/// with `factor` the factorisation of A.
fn residuals_of(
    a: &StateStiffness,
    factor: &mut SpdFactor,
    omega: &[f64],
    shapes: &[f64],
) -> Vec<f64> {
    let (mass, shift) = (a.mass, a.shift);
    let n = mass.len();
    let mut y = vec![0.0; n];
    omega
        .iter()
        .zip(shapes.chunks_exact(n))
        .map(|(w, phi)| {
            y.iter_mut()
                .zip(phi)
                .zip(mass)
                .for_each(|((y, p), m)| *y = p * m);
            factor.solve_in_place(&mut y);
            let w2 = w * w + shift;
            let (mut r2, mut p2) = (0.0, 0.0);
            for ((p, y), m) in phi.iter().zip(&y).zip(mass) {
                r2 += (p - w2 * y).powi(2) * m;
                p2 += p * p * m;
            }
            (r2 / p2).sqrt()
        })
        .collect()
}

/// One subspace-iteration sweep: Y = A⁻¹ M Φ, then the Rayleigh–Ritz solution in span(Y)
/// with Yᵀ A Y formed as Yᵀ (M Φ) (A Y = M Φ; Bathe's form), never by a product with A,
/// whose cancellation on thin plates would cost the frequencies their accuracy (1e−7
/// instead of 1e−14 on the plate of the module documentation).
fn polish(a: &StateStiffness, factor: &mut SpdFactor, shapes: &mut [f64], omega: &mut [f64]) {
    let n = a.mass.len();
    let mut ay = shapes.to_vec();
    for col in ay.chunks_exact_mut(n) {
        col.iter_mut().zip(a.mass).for_each(|(v, m)| *v *= m);
    }
    let mut y = ay.clone();
    for col in y.chunks_exact_mut(n) {
        factor.solve_in_place(col);
    }
    // A failed Cholesky of Yᵀ M Y (Y rank-deficient) leaves the shapes as they were: the
    // residual check that follows then reports them.
    let _ = rayleigh_ritz(a, &y, &ay, shapes, omega);
}

/// Rayleigh–Ritz in span(Y) (Bathe §10.3.2): (Yᵀ A Y) s = (ω² + σ) (Yᵀ M Y) s, A = K + σ M,
/// given `ay` = A Y; writes Φ = Y S, mass-normalised, ω ascending, into `shapes` and
/// `omega` (as many as Y has columns). `None` (and nothing written) when Yᵀ M Y is not
/// positive definite.
fn rayleigh_ritz(
    a: &StateStiffness,
    y: &[f64],
    ay: &[f64],
    shapes: &mut [f64],
    omega: &mut [f64],
) -> Option<()> {
    use nalgebra::{DMatrix, SymmetricEigen};
    let (mass, shift) = (a.mass, a.shift);
    let n = mass.len();
    let k = omega.len();
    let mut kr = DMatrix::<f64>::zeros(k, k);
    let mut mr = DMatrix::<f64>::zeros(k, k);
    for p in 0..k {
        for q in 0..=p {
            let yp = &y[p * n..(p + 1) * n];
            let yq = &y[q * n..(q + 1) * n];
            let kpq = dot(yp, &ay[q * n..(q + 1) * n]);
            let mpq: f64 = yp
                .iter()
                .zip(yq)
                .zip(mass)
                .map(|((u, v), m)| u * v * m)
                .sum();
            kr[(p, q)] = kpq;
            kr[(q, p)] = kpq;
            mr[(p, q)] = mpq;
            mr[(q, p)] = mpq;
        }
    }
    // Mr = L Lᵀ; standard form L⁻¹ Kr L⁻ᵀ z = λ z, s = L⁻ᵀ z.
    let chol = mr.cholesky()?;
    let linv = chol.l().try_inverse()?;
    let std_form = &linv * kr * linv.transpose();
    let std_form = (&std_form + std_form.transpose()) * 0.5;
    let eig = SymmetricEigen::new(std_form);
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&p, &q| eig.eigenvalues[p].total_cmp(&eig.eigenvalues[q]));
    let s = linv.transpose() * &eig.eigenvectors;
    shapes.iter_mut().for_each(|v| *v = 0.0);
    for (out, &i) in order.iter().enumerate() {
        omega[out] = (eig.eigenvalues[i] - shift).max(0.0).sqrt();
        let dst = &mut shapes[out * n..(out + 1) * n];
        for c in 0..k {
            let coef = s[(c, i)];
            dst.iter_mut()
                .zip(&y[c * n..(c + 1) * n])
                .for_each(|(d, v)| *d += coef * v);
        }
    }
    Some(())
}

/// +1 or −1 per the module's sign convention.
fn mode_sign(model: &StructuralModel, phi: &[f64]) -> f64 {
    let mesh = &model.mesh;
    let tip = |i| phi[mesh.free_dof(mesh.node(i, mesh.n_s), 0).unwrap_or(0)];
    let largest = (0..=mesh.n_c)
        .map(tip)
        .fold(0.0f64, |m, w| if w.abs() > m.abs() { w } else { m });
    let le = tip(0);
    let reference = if le.abs() >= 1e-3 * largest.abs() {
        le
    } else {
        largest
    };
    if reference < 0.0 {
        -1.0
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::fin::{FinDefinition, MountKind};
    use crate::geometry::Fin;

    fn modes_of(def: FinDefinition) -> (StructuralModel, NormalModes) {
        let model = StructuralModel::new(&Fin::new(def).unwrap());
        let modes = NormalModes::new(&model, def.modes).unwrap();
        (model, modes)
    }

    /// The ATM wing on a spindle at 40 % root chord (x_h = 0.04 m): k_θ \[N·m/rad\], g \[rad\].
    fn atm_spindle(hinge_stiffness: f64, freeplay: f64) -> FinDefinition {
        let mut d = FinDefinition::default();
        d.hinge.x_root = 0.04;
        d.mount.kind = MountKind::Spindle;
        d.mount.hinge_stiffness = Some(hinge_stiffness);
        d.mount.freeplay = Some(freeplay);
        d
    }

    fn relative(a: f64, b: f64) -> f64 {
        (a - b) / b
    }

    /// Static-correction vectors of loads: for the clamped fin the eigenvectors are
    /// K-orthogonal to anything M-orthogonal to them, so Rayleigh–Ritz returns the modes
    /// unchanged (to 1e−9 in frequency) and the new vectors above them; every vector is
    /// M-orthonormal; a load whose static response the basis holds (M φ_1, response φ_1/ω_1²)
    /// adds none; the new Ritz frequency lies above the retained modes'.
    #[test]
    fn load_corrections_keep_the_modes_and_add_independent_vectors() {
        let mut def = FinDefinition::default();
        def.mesh.chordwise = 10;
        def.mesh.spanwise = 12;
        def.modes = 4;
        let (model, modes) = modes_of(def);
        let n = modes.dof;
        let mut loads = Vec::new();
        // a load on every third DOF, and M φ_1
        let uniform: Vec<f64> = (0..n)
            .map(|r| {
                if model.mass[r] > 0.0 && r % 3 == 0 {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        loads.extend(&uniform);
        loads.extend(modes.shape(0).iter().zip(&model.mass).map(|(p, m)| p * m));
        let augmented = modes.with_load_corrections(&model, &loads).unwrap();
        assert_eq!(augmented.count(), 5);
        assert_eq!(augmented.load_corrections, 1);
        for k in 0..4 {
            assert!(
                relative(augmented.omega[k], modes.omega[k]).abs() < 1e-9,
                "mode {k}"
            );
        }
        assert!(augmented.omega[4] > modes.omega[3]);
        for i in 0..5 {
            for j in 0..5 {
                let mij: f64 = augmented
                    .shape(i)
                    .iter()
                    .zip(augmented.shape(j))
                    .zip(&model.mass)
                    .map(|((a, b), m)| a * b * m)
                    .sum();
                let expected = if i == j { 1.0 } else { 0.0 };
                assert!((mij - expected).abs() < 1e-9, "({i}, {j}): {mij}");
            }
        }
    }

    /// k_θ → ∞: the spindle's contact modes tend to the clamped fin's (reference: the
    /// clamped ATM wing, 26.36, 147.38, 191.87, 413.77, 582.78, 770.62 Hz) as 1/k_θ:
    /// within 0.5 % at k_θ = 10⁵ N·m/rad (a pitch frequency of 1.8 kHz), ~100 times closer
    /// at 10⁷, for the n − 1 contact eigenvectors of the basis (residual-checked; the n-th
    /// vector carries the rigid pitch and is no eigenvector).
    #[test]
    fn stiff_actuator_gives_the_clamped_frequencies() {
        let (_, clamped) = modes_of(FinDefinition::default());
        let f0 = clamped.frequencies_hz();
        let mut worst = Vec::new();
        for k_theta in [1e5, 1e7] {
            let (model, modes) = modes_of(atm_spindle(k_theta, 0.0));
            assert_eq!(modes.basis, ModalBasis::ContactModesAndInGapShape);
            assert!(modes.residuals[..5]
                .iter()
                .all(|&r| r <= MODE_RESIDUAL_TOLERANCE));
            let f = modes.frequencies_hz();
            let err = (0..5)
                .map(|k| relative(f[k], f0[k]).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "k_theta = {k_theta:.0e} N m/rad (f_pitch = {:.0} Hz): f = {f:.3?} Hz, clamped {f0:.3?}, worst {:.2e}",
                (k_theta / model.hinge_inertia).sqrt() / (2.0 * PI),
                err
            );
            worst.push(err);
        }
        assert!(worst[0] <= 5e-3, "{worst:?}");
        assert!(worst[1] <= 1.1e-2 * worst[0], "{worst:?}");
    }

    /// k_θ small, stiff plate: the first mode is the rigid pitch at √(k_θ/(I_h + I_s))/2π
    /// (here 5 Hz), I_h of the closed form [`Fin::hinge_inertia`] (reference; the lumped
    /// mass differs from it by +7.5e−4 on this mesh) and of the lumped mass. The elastic
    /// coupling lowers it in proportion to 1/E: checked with E × 100 and E × 1000. The pitch
    /// DOF carries the mode (|p| √(I_h + I_s) ≈ 1), and its residual check passes at the
    /// (the shift-invert residual has no rounding floor for a near-rigid shape).
    #[test]
    fn soft_actuator_gives_the_rigid_pitch_frequency() {
        for (stiffening, spindle_inertia, tolerance) in [
            (100.0, 0.0, 3e-4),
            (1000.0, 0.0, 3e-5),
            (1000.0, 7.7e-4, 3e-5),
        ] {
            let mut def = atm_spindle(1.0, 0.0);
            def.material.youngs_modulus *= stiffening;
            let i_h = Fin::new(def).unwrap().hinge_inertia();
            let k_theta = (2.0 * PI * 5.0).powi(2) * (i_h + spindle_inertia);
            def.mount.hinge_stiffness = Some(k_theta);
            def.mount.spindle_inertia = Some(spindle_inertia);
            let (model, modes) = modes_of(def);
            let f = modes.frequencies_hz()[0];
            let closed = (k_theta / (i_h + spindle_inertia)).sqrt() / (2.0 * PI);
            let lumped = (k_theta / (model.hinge_inertia + spindle_inertia)).sqrt() / (2.0 * PI);
            let p = modes.pitch[0] * (model.hinge_inertia + spindle_inertia).sqrt();
            eprintln!(
                "E x {stiffening}, I_s = {spindle_inertia:.1e}: f1 = {f:.6} Hz, closed-form I_h {closed:.6} Hz ({:+.2e}), lumped I_h {lumped:.6} Hz ({:+.2e}); f2 = {:.0} Hz; p1 sqrt(I) = {p:.6}; residual {:.1e}",
                relative(f, closed),
                relative(f, lumped),
                modes.frequencies_hz()[1],
                modes.residuals[0]
            );
            assert!(relative(f, closed).abs() < 1e-3);
            assert!(relative(f, lumped).abs() < tolerance);
            assert!((p.abs() - 1.0).abs() < 1e-3, "{p}");
        }
    }

    /// The free-play basis (ATM, x_h = 0.04 m, k_θ = 800 N·m/rad, f_pitch = 163 Hz): n
    /// M-orthonormal vectors; Ψᵀ K_contact Ψ = diag(ω²) and Ψᵀ K Ψ = diag(ω²) − k_θ p pᵀ
    /// from the sparse K; against the full-order model (reference) the contact eigenvectors
    /// it keeps (those below f_pitch) are exact, the in-gap frequencies of modes 1 to n − 2
    /// (the rigid pitch at 0 included) within 0.5 %. The Ritz vectors that replace the upper
    /// contact eigenvectors put those frequencies too high (docs/freeplay.md gives them):
    /// every basis frequency is at least its full-order one (the Rayleigh–Ritz bound).
    #[test]
    fn freeplay_basis_represents_both_states() {
        let k_theta = 800.0;
        let (model, modes) = modes_of(atm_spindle(k_theta, 0.01));
        let n = modes.count();
        assert_eq!(modes.basis, ModalBasis::ContactModesAndActuatorRitzVectors);
        let f_pitch = (k_theta / model.hinge_inertia).sqrt() / (2.0 * PI);
        let kc = model.contact_stiffness();
        let mut kphi = vec![0.0; modes.dof];
        let mut kkphi = vec![0.0; modes.dof];
        let in_gap = modes.modal_stiffness(HingeState::InGap);
        let scale = modes.omega[n - 1].powi(2);
        for a in 0..n {
            kc.mul_vec(modes.shape(a), &mut kphi);
            model.stiffness.mul_vec(modes.shape(a), &mut kkphi);
            for b in 0..n {
                let m: f64 = (0..modes.dof)
                    .map(|i| modes.shape(a)[i] * model.mass[i] * modes.shape(b)[i])
                    .sum();
                let expect = if a == b { 1.0 } else { 0.0 };
                assert!((m - expect).abs() < 1e-9, "M[{a}, {b}] = {m}");
                let k = dot(&kphi, modes.shape(b));
                let expect = if a == b { modes.omega[a].powi(2) } else { 0.0 };
                assert!((k - expect).abs() < 1e-9 * scale, "K_c[{a}, {b}] = {k}");
                let k = dot(&kkphi, modes.shape(b));
                assert!(
                    (k - in_gap[a * n + b]).abs() < 1e-9 * scale,
                    "K[{a}, {b}] = {k}"
                );
            }
            assert_eq!(modes.pitch[a], modes.shape(a)[model.pitch_dof.unwrap()]);
        }
        let e = modes.basis_error(&model).unwrap();
        eprintln!(
            "free-play basis, k_theta = {k_theta}: contact {:.3?} Hz vs full {:.3?}; in-gap {:.3?} vs full {:.3?}",
            e.contact_basis_hz, e.contact_full_hz, e.in_gap_basis_hz, e.in_gap_full_hz
        );
        let kept = e.contact_full_hz.iter().filter(|f| **f < f_pitch).count();
        assert!(kept >= 1);
        for k in 0..kept {
            assert!(relative(e.contact_basis_hz[k], e.contact_full_hz[k]).abs() < 1e-9);
        }
        for k in 1..n {
            assert!(e.contact_basis_hz[k] >= e.contact_full_hz[k] * (1.0 - 1e-9));
            assert!(e.in_gap_basis_hz[k] >= e.in_gap_full_hz[k] * (1.0 - 1e-9));
        }
        let f_ref = e.contact_full_hz[0];
        assert!(e.in_gap_basis_hz[0] < 1e-4 * f_ref && e.in_gap_full_hz[0] < 1e-4 * f_ref);
        for k in 1..n - 2 {
            let err = relative(e.in_gap_basis_hz[k], e.in_gap_full_hz[k]);
            eprintln!("  in-gap mode {}: {:+.3} %", k + 1, 100.0 * err);
            assert!((-1e-9..5e-3).contains(&err), "in-gap mode {}: {err}", k + 1);
        }
    }

    /// One vector with free-play: the basis is the rigid pitch alone, whose Ritz frequency
    /// is the rigid pitch frequency √(k_θ/(I_h + I_s)) of the lumped mass exactly; the
    /// sign convention makes the swept tip's leading edge (aft of the hinge) go up, θ < 0.
    #[test]
    fn single_freeplay_vector_is_the_rigid_pitch() {
        let mut def = atm_spindle(800.0, 0.005);
        def.mount.spindle_inertia = Some(1e-4);
        def.modes = 1;
        let (model, modes) = modes_of(def);
        let i = model.hinge_inertia + 1e-4;
        let expect = (800.0 / i).sqrt();
        eprintln!(
            "one vector: omega = {} rad/s, sqrt(k/(I_h + I_s)) = {expect}",
            modes.omega[0]
        );
        assert!(relative(modes.omega[0], expect).abs() < 1e-12);
        assert!(
            (modes.pitch[0] * i.sqrt() + 1.0).abs() < 1e-12,
            "{}",
            modes.pitch[0]
        );
        assert_eq!(modes.in_gap_frequencies_hz(), vec![0.0]);
    }

    /// An actuator so soft (k_θ = 10⁻⁷ N·m/rad, f_pitch = 1.8·10⁻³ Hz) that the contact
    /// modes hold the rigid pitch to within 2.7·10⁻¹¹ (the remainder scales with k_θ): the
    /// basis is then the contact eigenvectors themselves (no rank-deficient Ritz basis), and
    /// it still represents the in-gap zero frequency.
    #[test]
    fn rigid_pitch_within_the_contact_modes_keeps_the_eigenvectors() {
        let mut def = atm_spindle(1e-7, 0.001);
        def.mesh.chordwise = 10;
        def.mesh.spanwise = 22;
        let model = StructuralModel::new(&Fin::new(def).unwrap());
        let modes = NormalModes::new(&model, 6).unwrap();
        assert_eq!(modes.basis, ModalBasis::Eigenvectors);
        let gap = modes.in_gap_frequencies_hz();
        assert!(gap[0] < 1e-4, "{gap:?}");
    }

    /// The actuator command in still air loads only the pitch DOF, k_θ δ e_θ, and its exact
    /// static response is the rigid pitch θ = δ (K_contact r = k_θ e_θ). In the spindle basis
    /// the modal static solution x = Ω⁻² k_θ δ p reproduces it, θ = pᵀ x = δ, to rounding,
    /// with and without free-play. The six lowest eigenvectors alone give 0.56 δ on the
    /// 20 × 44 mesh at k_θ = 1000 N·m/rad (checked here on the 10 × 22 mesh: below 0.9 δ).
    #[test]
    fn still_air_command_rotates_the_fin_rigidly() {
        for freeplay in [0.0, 0.002] {
            for k in [50.0, 1000.0, 1e5] {
                let mut def = atm_spindle(k, freeplay);
                def.mesh.chordwise = 10;
                def.mesh.spanwise = 22;
                let model = StructuralModel::new(&Fin::new(def).unwrap());
                let modes = NormalModes::new(&model, 6).unwrap();
                let expected = if freeplay > 0.0 {
                    ModalBasis::ContactModesAndActuatorRitzVectors
                } else {
                    ModalBasis::ContactModesAndInGapShape
                };
                assert_eq!(modes.basis, expected);
                let theta: f64 = modes
                    .pitch
                    .iter()
                    .zip(&modes.omega)
                    .map(|(p, w)| p * k * p / (w * w))
                    .sum();
                let eigen = lowest_modes(&StateStiffness::new(&model, HingeState::Contact, 0.0), 6)
                    .unwrap();
                let p = model.pitch_dof.unwrap();
                let eigen_theta: f64 = eigen
                    .shapes
                    .chunks_exact(modes.dof)
                    .zip(&eigen.omega)
                    .map(|(phi, w)| phi[p] * k * phi[p] / (w * w))
                    .sum();
                eprintln!(
                    "g {freeplay}, k {k}: θ/δ = {theta:.15} (eigenvectors alone {eigen_theta:.4})"
                );
                assert!((theta - 1.0).abs() < 1e-9, "{theta}");
                if k == 1000.0 {
                    assert!(eigen_theta < 0.9, "{eigen_theta}");
                }
            }
        }
    }

    /// Uniform square cantilever plate (one edge clamped, three free), side a, thickness h.
    fn square_plate(a: f64, h: f64, n: usize) -> FinDefinition {
        let mut d = FinDefinition {
            planform: crate::geometry::fin::Planform {
                root_chord: a,
                tip_chord: a,
                span: a,
                sweep_le: 0.0,
            },
            section: crate::geometry::fin::Section {
                thickness: h,
                le_bevel: 0.0,
                te_bevel: 0.0,
            },
            ..FinDefinition::default()
        };
        d.material.poisson_ratio = 0.3;
        d.mesh.chordwise = n;
        d.mesh.spanwise = n;
        d.modes = 5;
        d.hinge.x_root = 0.0;
        d
    }

    /// Leissa, *Vibration of Plates* (NASA SP-160, 1969), §4.3.1 / Table 4.50 (Young 1950):
    /// square cantilever plate, ν = 0.3, λ = ω a² √(ρh/D) = 3.494, 8.547, 21.44, 27.46,
    /// 31.17. Checked at a/h = 100 (thin) and a/h = 1000 (thinner still: a locking element
    /// would stiffen here, a consistent one converges to the Kirchhoff values).
    #[test]
    fn square_cantilever_matches_leissa_and_does_not_lock() {
        let leissa = [3.494, 8.547, 21.44, 27.46, 31.17];
        for slenderness in [100.0, 1000.0] {
            let a = 0.2;
            let h = a / slenderness;
            let def = square_plate(a, h, 24);
            let (_, modes) = modes_of(def);
            let m = &def.material;
            let d = m.youngs_modulus * h.powi(3) / (12.0 * (1.0 - m.poisson_ratio.powi(2)));
            for (k, &l) in leissa.iter().enumerate() {
                let lambda = modes.omega[k] * a * a * (m.density * h / d).sqrt();
                let err = (lambda - l) / l;
                assert!(
                    err.abs() < 0.02,
                    "a/h = {slenderness}, mode {}: λ = {lambda:.4} vs {l} ({:.2} %)",
                    k + 1,
                    100.0 * err
                );
            }
        }
    }

    #[test]
    fn modes_are_mass_normalised_and_orthogonal() {
        let mut def = FinDefinition::default();
        def.mesh.chordwise = 10;
        def.mesh.spanwise = 22;
        let (model, modes) = modes_of(def);
        for a in 0..modes.count() {
            for b in 0..modes.count() {
                let m: f64 = (0..modes.dof)
                    .map(|i| modes.shape(a)[i] * model.mass[i] * modes.shape(b)[i])
                    .sum();
                let expect = if a == b { 1.0 } else { 0.0 };
                assert!((m - expect).abs() < 1e-9, "φ{a}ᵀMφ{b} = {m}");
            }
            assert!(modes.residuals[a] < MODE_RESIDUAL_TOLERANCE);
            let tip_le = model
                .mesh
                .free_dof(model.mesh.node(0, model.mesh.n_s), 0)
                .unwrap();
            assert!(modes.shape(a)[tip_le] > 0.0 || modes.shape(a)[tip_le].abs() < 1e-12);
        }
        assert!(modes.omega.windows(2).all(|w| w[0] <= w[1]));
    }

    /// Classification of a mode: at each spanwise station, w(x) is fitted by
    /// h + θ (x − x_mid) (least squares over the chord); a mode is torsion-dominated when
    /// max |θ| c/2 exceeds max |h|. Its order is 1 + the number of sign changes of the
    /// dominant component along the span (ignoring values below 5 % of the peak).
    fn classify(model: &StructuralModel, phi: &[f64]) -> (&'static str, usize) {
        let mesh = &model.mesh;
        let mut heave = Vec::new();
        let mut twist = Vec::new();
        let mut chord = 0.0f64;
        for j in 1..=mesh.n_s {
            let pts: Vec<(f64, f64)> = (0..=mesh.n_c)
                .map(|i| {
                    let n = mesh.node(i, j);
                    (mesh.x[n], phi[mesh.free_dof(n, 0).unwrap()])
                })
                .collect();
            let xm = pts.iter().map(|p| p.0).sum::<f64>() / pts.len() as f64;
            let wm = pts.iter().map(|p| p.1).sum::<f64>() / pts.len() as f64;
            let sxx: f64 = pts.iter().map(|p| (p.0 - xm).powi(2)).sum();
            let sxw: f64 = pts.iter().map(|p| (p.0 - xm) * (p.1 - wm)).sum();
            heave.push(wm);
            twist.push(sxw / sxx);
            chord = chord.max(pts.last().unwrap().0 - pts[0].0);
        }
        let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let torsion = peak(&twist) * chord / 2.0 > peak(&heave);
        let series = if torsion { &twist } else { &heave };
        let p = peak(series);
        let sig: Vec<f64> = series
            .iter()
            .copied()
            .filter(|v| v.abs() > 0.05 * p)
            .collect();
        let order = 1 + sig.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
        (if torsion { "T" } else { "B" }, order)
    }

    /// ATM wing, 20 × 44, 6 modes against MSC NASTRAN (physics.md §8): mass ±1 %, modes 1–4
    /// within 2.5 %, 5–6 within 3.5 %; the first four in the order 1B, 1T, 2B, 2T.
    #[test]
    fn atm_wing_against_nastran() {
        let (model, modes) = modes_of(FinDefinition::default());
        assert!((model.total_mass - 0.104).abs() <= 0.01 * 0.104);
        let nastran = [26.56, 148.50, 194.97, 417.77, 594.91, 781.21];
        let f = modes.frequencies_hz();
        for k in 0..6 {
            let err = (f[k] - nastran[k]) / nastran[k];
            let tol = if k < 4 { 0.025 } else { 0.035 };
            assert!(
                err.abs() <= tol,
                "mode {}: {:.2} Hz vs {} ({:+.2} %)",
                k + 1,
                f[k],
                nastran[k],
                100.0 * err
            );
        }
        // Mode identity by continuation in sweep: classify the unswept plate's modes by
        // heave/twist, then follow each through 5° sweep increments by the largest modal
        // assurance criterion |φ_aᵀ M φ_b| (the DOF numbering does not change with sweep).
        let mut def = FinDefinition::default();
        def.mesh.chordwise = 10;
        def.mesh.spanwise = 22;
        def.modes = 8;
        def.planform.sweep_le = 0.0;
        let (m0, modes0) = modes_of(def);
        let mut labels: Vec<(&str, usize)> =
            (0..8).map(|k| classify(&m0, modes0.shape(k))).collect();
        assert_eq!(
            labels[..4],
            [("B", 1), ("T", 1), ("B", 2), ("T", 2)],
            "unswept plate"
        );
        let mut prev = modes0;
        for step in 1..=6 {
            def.planform.sweep_le = 5.0 * step as f64;
            let (model_s, next) = modes_of(def);
            let mut new_labels = labels.clone();
            for (k, label) in new_labels.iter_mut().enumerate().take(6) {
                let best = (0..8)
                    .max_by(|&a, &b| {
                        let mac = |j: usize| -> f64 {
                            (0..next.dof)
                                .map(|i| next.shape(k)[i] * model_s.mass[i] * prev.shape(j)[i])
                                .sum::<f64>()
                                .abs()
                        };
                        mac(a).total_cmp(&mac(b))
                    })
                    .unwrap();
                *label = labels[best];
            }
            labels = new_labels;
            prev = next;
        }
        eprintln!(
            "ATM 20x44: f = {f:.2?} Hz; residuals {:?}; identity {:?}",
            modes.residuals,
            &labels[..6]
        );
        assert_eq!(
            labels[..4],
            [("B", 1), ("T", 1), ("B", 2), ("T", 2)],
            "1B, 1T, 2B, 2T"
        );
    }
}
