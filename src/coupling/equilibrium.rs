//! Static aeroelastic equilibrium K u = F(u, 0) at a flight condition (physics.md §6).
//!
//! The plain fixed point u ← K⁻¹ F(u) diverges on the ATM wing near 108 kPa: bending
//! produces streamwise washout on the swept fin, so the iteration operator
//! Ω⁻² ∂Q/∂x has a spectral radius above one ([`fixed_point_spectral_radius`]). Both
//! formulations therefore use Newton's method with the exact aerodynamic Jacobian:
//!
//! * modal: (Ω² − ∂Q/∂x) Δx = Q(x) − Ω² x;
//! * full order: Newton on the retained-mode subspace coordinates p = Ω⁻² Φᵀ K u and the
//!   fixed point on its K-orthogonal complement q = u − Φ p (the recursive projection
//!   method of Shroff & Keller, SIAM J. Numer. Anal. 30, 1993): the complement's iteration
//!   operator only involves the stiff unretained modes and contracts. For eigenvectors
//!   p = Φᵀ M u; the K-orthogonal form also holds for the spindle's Ritz vectors (which
//!   diagonalise K but are no eigenvectors), where the M-projection would converge to a
//!   point that is no equilibrium (0.56 % of the load left over on the ATM spindle).
//!
//! Non-convergence (divergence, a singular Jacobian, an out-of-envelope load) is a typed
//! error carrying the residual history, never a silently wrong shape. Newton's iteration
//! that does not converge after its tangent stiffness Ω² − ∂Q/∂x turned singular or
//! indefinite (determinant ≤ 0; the structure alone has det Ω² > 0) has crossed the
//! divergence boundary: near a fold of the equilibrium path (static divergence, where the
//! nonlinear aerodynamic stiffness makes the path turn back) Newton cycles about the fold
//! without a solution, which is reported as [`EquilibriumError::Divergence`] (issue 11's
//! campaign, seed 0x1100000000017f at 80.35 kPa, before its fixes).

use crate::aerodynamics::gas::free_stream::FreeStream;
use crate::aerodynamics::loads::Resultants;
use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use crate::coupling::loads::correction::CorrectionOperators;
use crate::coupling::model::actuator::DeadZone;
use crate::coupling::model::aeroelastic::{AeroelasticModel, D8};
use crate::coupling::model::modal_terms::ModalTerms;
use crate::coupling::stability::eigen::{eigen, EigenError};
use crate::structure::lanczos::dot;
use crate::structure::sparse::SpdFactor;
use nalgebra::{DMatrix, DVector};
use std::fmt;

/// Settings of the equilibrium solvers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquilibriumParams {
    /// Converged when the update is below `tolerance` × (‖x‖ + the aerodynamic scale).
    pub tolerance: f64,
    /// Iteration cap.
    pub max_iterations: usize,
}

impl Default for EquilibriumParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-11,
            max_iterations: 40,
        }
    }
}

/// Why no equilibrium was found.
#[derive(Clone, Debug, PartialEq)]
pub enum EquilibriumError {
    /// Loads could not be evaluated at an iterate.
    Aerodynamics(OutOfEnvelope),
    /// The tangent stiffness K − K_aero is singular (static divergence).
    SingularJacobian { iteration: usize },
    /// No convergence, and the tangent stiffness Ω² − ∂Q/∂x became singular or indefinite
    /// (determinant ≤ 0) at an iterate: the iteration crossed the divergence boundary, the
    /// equilibrium path folds near this flight condition (static divergence). The residual
    /// norm of each iteration.
    Divergence {
        iteration: usize,
        residual_history: Vec<f64>,
    },
    /// The cap was reached; the residual norm of each iteration.
    NotConverged { residual_history: Vec<f64> },
}

impl fmt::Display for EquilibriumError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EquilibriumError::Aerodynamics(e) => write!(f, "static equilibrium: {e}"),
            EquilibriumError::SingularJacobian { iteration } => write!(
                f,
                "static equilibrium: the aeroelastic tangent stiffness is singular at iteration {iteration} (static divergence)"
            ),
            EquilibriumError::Divergence {
                iteration,
                residual_history,
            } => write!(
                f,
                "static equilibrium: none found in {} iterations, and the aeroelastic tangent stiffness became singular or indefinite (determinant <= 0) at iteration {iteration}: static divergence (the equilibrium path folds near this dynamic pressure); residual history {:?}",
                residual_history.len(),
                residual_history.iter().map(|r| format!("{r:.3e}")).collect::<Vec<_>>()
            ),
            EquilibriumError::NotConverged { residual_history } => write!(
                f,
                "static equilibrium did not converge in {} iterations; residual history {:?}",
                residual_history.len(),
                residual_history.iter().map(|r| format!("{r:.3e}")).collect::<Vec<_>>()
            ),
        }
    }
}

impl std::error::Error for EquilibriumError {}

/// Updates below this size count as converged whatever the relative test says [kg^½·m in
/// modal coordinates, m in free DOF]: at zero incidence on a symmetric fin the equilibrium
/// is x = 0, the relative scale vanishes and round-off in the loads (~1e−13 N) would
/// otherwise stall the test. 1e−15 is ~1e−14 m of tip deflection.
const ABSOLUTE_FLOOR: f64 = 1e-15;

/// Full order: an update within this factor of the tolerance that no longer contracts
/// counts as converged. The attainable accuracy of u is that of the residual K u − F, whose
/// round-off ε‖|K| |u|‖ grows with the stiffness's condition number; on coarse meshes of thin
/// fins (10 × 22, 2 mm: the MITC4 shear terms are ~10⁶ × the bending ones) it stalls the
/// relative update near 10⁻¹⁰, above the tolerance. Once Newton's quadratic phase has
/// passed, a correction that stops shrinking has reached that floor (Deuflhard, *Newton
/// Methods for Nonlinear Problems*, 2004, §2.1.2: the iteration is stopped when the
/// corrections cease to contract).
const STAGNATION_FACTOR: f64 = 1e3;

/// Modal equilibrium: the Newton iteration keeps the K_aero of its first iterate (a
/// dual-number pass, about four load evaluations) in its tangent while each step with it
/// reduces the residual by at least this factor (the simplified Newton method,
/// Deuflhard, *Newton Methods for Nonlinear Problems*, 2004, §2.1.4; the weak nonlinearity
/// of SE/LPT gives ~1e−3 per step); a step that does not is taken back and the iteration
/// continues as Newton's method from its start (where the loads change character within a
/// step: free-play contact, a shock near detachment).
const REFRESH_CONTRACTION: f64 = 0.5;

/// A static equilibrium in modal coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct ModalEquilibrium {
    /// Modal displacements x.
    pub x: Vec<f64>,
    /// Generalised aerodynamic forces at x.
    pub q: Vec<f64>,
    pub resultants: Resultants<f64>,
    /// Tangent aerodynamic stiffness ∂Q/∂x of the SE/LPT loads at x (row-major n × n;
    /// without the correction's q∞ A₀).
    pub k_aero: Vec<f64>,
    /// Residual norm ‖Ω² x − Q‖ of each iteration.
    pub residual_history: Vec<f64>,
}

/// Modal static equilibrium by Newton's method from `x0`: Ω² x = Q(x) + ΔQ(x) + F_act(x),
/// ΔQ the steady part of the lifting-surface correction (q∞ A₀ x + the incidence force)
/// when `terms.correction` is given, F_act the spindle actuator's force beyond −Ω² x
/// ([`ModalMount::add_force`](crate::coupling::model::aeroelastic::ModalMount::add_force); piecewise linear with free-play: Newton on the piece of the
/// iterate, which converges in one step once the piece is right). The tangent's K_aero is
/// that of the first iterate while the steps contract the residual by
/// a factor of two, Newton's otherwise (simplified Newton); the result's `k_aero`
/// is exact at the returned x (a last dual-number pass there). Q and the resultants
/// of the result include ΔQ; its `k_aero` is the SE/LPT Jacobian alone (the correction's
/// is `correction.stiffness`).
pub fn modal_equilibrium(
    model: &AeroelasticModel,
    fs: &FreeStream,
    terms: ModalTerms,
    x0: &[f64],
    params: EquilibriumParams,
) -> Result<ModalEquilibrium, EquilibriumError> {
    modal_equilibrium_from(model, fs, terms, x0, None, params)
}

/// The SE/LPT tangent `last` = (q_last, ∂Q/∂x at q_last) scaled to dynamic pressure `q`, as
/// a first tangent for [`modal_equilibrium_from`] at one Mach number: the loads are P∞ times
/// a function of the shape and P∞ ∝ q there, so the scaled tangent is that of the same shape
/// at q. None when either q is zero (in still air the tangent is zero and says nothing).
pub fn scaled_tangent(last: Option<(f64, Vec<f64>)>, q: f64) -> Option<Vec<f64>> {
    last.filter(|&(q_last, _)| q_last > 0.0 && q > 0.0)
        .map(|(q_last, mut k)| {
            k.iter_mut().for_each(|v| *v *= q / q_last);
            k
        })
}

/// [`modal_equilibrium`] with the SE/LPT part of its first tangent given (`tangent`, ∂Q/∂x
/// row-major n × n, e.g. a nearby equilibrium's `k_aero`) instead of formed at `x0`: one
/// dual-number pass fewer. The tangent only sets the convergence rate (a step that does not
/// halve the residual is taken back and the iteration goes on as Newton's), so the result
/// is the same equilibrium within the tolerance.
pub fn modal_equilibrium_from(
    model: &AeroelasticModel,
    fs: &FreeStream,
    terms: ModalTerms,
    x0: &[f64],
    tangent: Option<&[f64]>,
    params: EquilibriumParams,
) -> Result<ModalEquilibrium, EquilibriumError> {
    let correction = terms.correction;
    let n = model.mode_count();
    let omega2: Vec<f64> = model.omega().iter().map(|w| w * w).collect();
    let mut ws = model.workspace::<D8>();
    let mut ws_f64 = model.workspace::<f64>();
    let mut x = x0.to_vec();
    let zero = vec![0.0; n];
    let mut k_aero = vec![0.0; n * n];
    let mut c_dummy = vec![0.0; n * n];
    let mut history = Vec::new();
    // Q(x) + ΔQ(x), with the resultants; and K_aero at x when `jacobian` (dual numbers).
    let mut loads = |x: &[f64],
                     jacobian: bool,
                     k_aero: &mut [f64]|
     -> Result<(Vec<f64>, Resultants<f64>), EquilibriumError> {
        let (mut q, mut r) = if jacobian {
            model
                .jacobians(fs, x, &zero, &mut ws, false, k_aero, &mut c_dummy)
                .map_err(EquilibriumError::Aerodynamics)?
        } else {
            let r = model
                .modal_loads(fs, x, &zero, &mut ws_f64)
                .map_err(EquilibriumError::Aerodynamics)?;
            (ws_f64.q.clone(), r)
        };
        if let Some(c) = correction {
            let steady = c.steady_force(x);
            for (q, f) in q.iter_mut().zip(&steady) {
                *q += f;
            }
            c.correct_resultants(&steady, model.aero.hinge_x, &mut r);
        }
        Ok((q, r))
    };
    let mut indefinite = None;
    // K_aero is formed (dual numbers) at the first iterate and kept while each step with
    // it at least halves the residual; a step that does not is taken back and the iteration
    // is Newton's from there on (module docs of REFRESH_CONTRACTION).
    let mut frozen = false;
    if let Some(t) = tangent.filter(|t| t.len() == n * n) {
        k_aero.copy_from_slice(t);
        frozen = true;
    }
    let mut newton_only = false;
    let mut previous: Option<(Vec<f64>, f64)> = None;
    for iteration in 0..params.max_iterations {
        let (q, _) = loads(&x, !frozen, &mut k_aero)?;
        let mut residual: Vec<f64> = (0..n).map(|k| q[k] - omega2[k] * x[k]).collect();
        // the actuator: its force, and its stiffness on the piece of the iterate
        let actuator = model.mount.as_ref().map(|m| {
            m.add_force(&x, terms.delta, terms.actuator_stiffness, &mut residual);
            m.stiffness(model.pitch_of(&x) - terms.delta, terms.actuator_stiffness)
        });
        let rnorm = residual.iter().map(|r| r * r).sum::<f64>().sqrt();
        history.push(rnorm);
        if frozen {
            if let Some((xp, rp)) = previous.take() {
                if rnorm.is_nan() || rnorm > REFRESH_CONTRACTION * rp {
                    // the step with the kept K_aero did not contract: back to its start,
                    // Newton from there
                    x = xp;
                    frozen = false;
                    newton_only = true;
                    continue;
                }
            }
        }
        let tangent = DMatrix::from_fn(n, n, |r, c| {
            let diag = if r == c { omega2[r] } else { 0.0 };
            let strip = diag - k_aero[r * n + c];
            let structural = actuator.as_ref().map_or(strip, |k| strip + k[r * n + c]);
            correction.map_or(structural, |k| structural - k.stiffness[r * n + c])
        });
        let lu = tangent.lu();
        let det = lu.determinant();
        if !frozen && indefinite.is_none() && (det.is_nan() || det <= 0.0) {
            indefinite = Some(iteration);
        }
        let dx = lu
            .solve(&DVector::from_vec(residual))
            .ok_or(EquilibriumError::SingularJacobian { iteration })?;
        previous = Some((x.clone(), rnorm));
        x.iter_mut().zip(dx.iter()).for_each(|(x, d)| *x += d);
        let scale = x.iter().map(|v| v * v).sum::<f64>().sqrt() + q_scale(&q, &omega2);
        let update = dx.norm();
        if update <= params.tolerance * scale.max(f64::MIN_POSITIVE) || update <= ABSOLUTE_FLOOR {
            // One more evaluation at the final x keeps Q, resultants and K_aero consistent
            // (and K_aero exact there).
            let (q, resultants_final) = loads(&x, true, &mut k_aero)?;
            return Ok(ModalEquilibrium {
                x,
                q,
                resultants: resultants_final,
                k_aero,
                residual_history: history,
            });
        }
        if !x.iter().all(|v| v.is_finite()) {
            break;
        }
        frozen = !newton_only;
    }
    Err(not_converged(indefinite, history))
}

/// The error of a Newton iteration that did not converge: [`EquilibriumError::Divergence`]
/// if its tangent stiffness was singular or indefinite at iteration `indefinite`.
fn not_converged(indefinite: Option<usize>, residual_history: Vec<f64>) -> EquilibriumError {
    match indefinite {
        Some(iteration) => EquilibriumError::Divergence {
            iteration,
            residual_history,
        },
        None => EquilibriumError::NotConverged { residual_history },
    }
}

/// ‖Ω⁻² Q‖: the size of the displacement the loads produce (convergence scale).
fn q_scale(q: &[f64], omega2: &[f64]) -> f64 {
    q.iter()
        .zip(omega2)
        .map(|(q, w)| (q / w).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Spectral radius of the fixed-point operator Ω⁻² ∂Q/∂x of the iteration x ← Ω⁻² Q(x)
/// at `x` (above one: the plain fixed point diverges there). A diagnostic: an
/// out-of-envelope load or an operator whose eigenvalues fail (non-finite) is the error.
pub fn fixed_point_spectral_radius(
    model: &AeroelasticModel,
    fs: &FreeStream,
    x: &[f64],
) -> Result<f64, SpectralRadiusError> {
    let n = model.mode_count();
    let mut ws = model.workspace::<D8>();
    let mut k_aero = vec![0.0; n * n];
    let mut c = vec![0.0; n * n];
    model
        .jacobians(fs, x, &vec![0.0; n], &mut ws, false, &mut k_aero, &mut c)
        .map_err(SpectralRadiusError::Aerodynamics)?;
    let w = model.omega();
    let g = DMatrix::from_fn(n, n, |r, c| k_aero[r * n + c] / (w[r] * w[r]));
    Ok(eigen(&g)
        .map_err(SpectralRadiusError::Eigen)?
        .values
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max))
}

/// Why [`fixed_point_spectral_radius`] has no answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpectralRadiusError {
    Aerodynamics(OutOfEnvelope),
    Eigen(EigenError),
}

impl fmt::Display for SpectralRadiusError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SpectralRadiusError::Aerodynamics(e) => write!(f, "fixed-point operator: {e}"),
            SpectralRadiusError::Eigen(e) => write!(f, "fixed-point operator: {e}"),
        }
    }
}

impl std::error::Error for SpectralRadiusError {}

/// A static equilibrium of the full-order model (all free DOF).
#[derive(Clone, Debug, PartialEq)]
pub struct FullEquilibrium {
    /// Free-DOF displacements u.
    pub u: Vec<f64>,
    pub resultants: Resultants<f64>,
    /// Modal coordinates of u, Φᵀ M u.
    pub x: Vec<f64>,
    pub residual_history: Vec<f64>,
}

/// Full-order static equilibrium by Newton on the retained-mode subspace and fixed-point
/// iteration on its complement, starting from the undeformed fin.
///
/// With the lifting-surface correction its steady part acts on the retained modes,
/// F_c = M Φ (q∞ A₀ p + the incidence force), p = Φᵀ M u.
pub fn full_equilibrium(
    model: &AeroelasticModel,
    fs: &FreeStream,
    terms: ModalTerms,
    params: EquilibriumParams,
) -> Result<FullEquilibrium, EquilibriumError> {
    let correction = terms.correction;
    let s = &model.structure;
    let mesh = &s.mesh;
    // Newton subspace: the retained modes, up to one dual pass wide.
    let n = model
        .mode_count()
        .min(crate::coupling::model::aeroelastic::DUAL_WIDTH);
    let ndof = s.dof_count();
    let nc1 = mesh.n_c + 1;
    let omega2: Vec<f64> = model.omega()[..n].iter().map(|w| w * w).collect();
    // the contact-state stiffness (the modes diagonalise it); the actuator's force beyond it
    // is on the right-hand side
    let stiffness = s.contact_stiffness();
    let mut factor = SpdFactor::new(&stiffness)
        .map_err(|_| EquilibriumError::SingularJacobian { iteration: 0 })?;
    let mut aero_ws = model.aero.workspace::<D8>();
    let mut u = vec![0.0; ndof];
    let mut w = vec![D8::constant(0.0); mesh.node_count()];
    let wdot = vec![D8::constant(0.0); mesh.node_count()];
    let mut history = Vec::new();
    let mut f_full = vec![0.0; ndof];
    let mut indefinite = None;
    let mut previous_du = f64::INFINITY;
    for _ in 0..params.max_iterations {
        // w = u_w + Σ ε_k φ_k,w: derivatives along the retained modes.
        for (node, w) in w.iter_mut().enumerate() {
            let mut v = D8::constant(s.node_w(node, &u));
            for k in 0..n {
                v.eps[k] = model.mode_w(node, k);
            }
            *w = v;
        }
        model
            .aero
            .evaluate(fs, &w, &wdot, &mut aero_ws)
            .map_err(EquilibriumError::Aerodynamics)?;
        f_full.iter_mut().for_each(|f| *f = 0.0);
        let mut q = vec![0.0; n];
        let mut jq = DMatrix::<f64>::zeros(n, n);
        for (i, f) in aero_ws.forces.iter().enumerate() {
            let node = i + nc1;
            f_full[mesh.free_dof(node, 0).expect("off-root node")] = f.re;
            for row in 0..n {
                let phi = model.mode_w(node, row);
                q[row] += phi * f.re;
                for col in 0..n {
                    jq[(row, col)] += phi * f.eps[col];
                }
            }
        }
        if s.pitch_dof.is_some() {
            // the root line's share, into the pitch
            for (i, f) in aero_ws.root_forces.iter().enumerate() {
                if let Some((r, c)) = s.node_dof(i, 0) {
                    f_full[r] += c * f.re;
                }
                for row in 0..n {
                    let phi = model.mode_w(i, row);
                    q[row] += phi * f.re;
                    for col in 0..n {
                        jq[(row, col)] += phi * f.eps[col];
                    }
                }
            }
        }
        if let (Some(pd), Some(sp)) = (s.pitch_dof, s.spindle) {
            // the actuator beyond the contact stiffness: −k_θ D(θ − δ) + k_θ θ (or
            // −k_e (θ − δ) + k_θ θ), and its derivative along the subspace
            let (k, zone) = (
                sp.hinge_stiffness,
                DeadZone {
                    stiffness: sp.hinge_stiffness,
                    freeplay: sp.freeplay,
                },
            );
            let (theta, e) = (u[pd], u[pd] - terms.delta);
            let (f, slope) = match terms.actuator_stiffness {
                Some(k_e) => (-k_e * e + k * theta, k - k_e),
                None => (
                    -k * zone.deflection(e) + k * theta,
                    k * (1.0 - zone.slope(e)),
                ),
            };
            f_full[pd] += f;
            for row in 0..n {
                let pr = model.modes.shape(row)[pd];
                q[row] += pr * f;
                for col in 0..n {
                    jq[(row, col)] += pr * model.modes.shape(col)[pd] * slope;
                }
            }
        }
        if let Some(c) = correction {
            steady_correction(model, c, &u, &mut f_full, &mut q, &mut jq);
        }
        // Residual norm of K u − F.
        let mut ku = vec![0.0; ndof];
        stiffness.mul_vec(&u, &mut ku);
        let rnorm = ku
            .iter()
            .zip(&f_full)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        history.push(rnorm);
        // Subspace coordinates of u and the Newton step for them. The coordinates are the
        // K-orthogonal ones, p = Ω⁻² Φᵀ K u (Φᵀ K Φ = Ω²): with them K u = F splits
        // exactly into Ω² p = Φᵀ F on the subspace and the K-orthogonal complement, for
        // eigenvectors (where p = Φᵀ M u) and for the spindle's Ritz vectors alike.
        let k_coordinates = |v: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|k| dot(model.modes.shape(k), v) / omega2[k])
                .collect()
        };
        let p = k_coordinates(&ku);
        let residual: Vec<f64> = (0..n).map(|k| q[k] - omega2[k] * p[k]).collect();
        let tangent = DMatrix::from_fn(n, n, |r, c| if r == c { omega2[r] } else { 0.0 }) - &jq;
        let lu = tangent.lu();
        let det = lu.determinant();
        if indefinite.is_none() && (det.is_nan() || det <= 0.0) {
            indefinite = Some(history.len());
        }
        let dp =
            lu.solve(&DVector::from_vec(residual))
                .ok_or(EquilibriumError::SingularJacobian {
                    iteration: history.len(),
                })?;
        // Complement by the fixed point: u⊥ = P⊥ K⁻¹ F, with K u_fp = F the coordinates of
        // u_fp are Ω⁻² Φᵀ F.
        let p_fp = k_coordinates(&f_full);
        let mut u_fp = f_full.clone();
        factor.solve_in_place(&mut u_fp);
        let mut u_new = u_fp;
        for k in 0..n {
            let shape = model.modes.shape(k);
            let coef = p[k] + dp[k] - p_fp[k];
            u_new
                .iter_mut()
                .zip(shape)
                .for_each(|(v, s)| *v += coef * s);
        }
        let du = u_new
            .iter()
            .zip(&u)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        let unorm = u_new.iter().map(|v| v * v).sum::<f64>().sqrt();
        u = u_new;
        if !u.iter().all(|v| v.is_finite()) {
            break;
        }
        let scale = unorm.max(f64::MIN_POSITIVE);
        let stagnated = du <= STAGNATION_FACTOR * params.tolerance * scale && du >= previous_du;
        previous_du = du;
        if du <= params.tolerance * scale || du <= ABSOLUTE_FLOOR || stagnated {
            let zero = vec![0.0; mesh.node_count()];
            let w_f: Vec<f64> = (0..mesh.node_count())
                .map(|node| s.node_w(node, &u))
                .collect();
            let mut ws = model.aero.workspace::<f64>();
            let mut resultants = model
                .aero
                .evaluate(fs, &w_f, &zero, &mut ws)
                .map_err(EquilibriumError::Aerodynamics)?;
            let x = modal_coordinates(model, &u);
            if let Some(c) = correction {
                c.correct_resultants(&c.steady_force(&x), model.aero.hinge_x, &mut resultants);
            }
            return Ok(FullEquilibrium {
                u,
                resultants,
                x,
                residual_history: history,
            });
        }
    }
    Err(not_converged(indefinite, history))
}

/// Adds the correction's steady force at u, M Φ (q∞ A₀ p + f_α) with p = Φᵀ M u, to the
/// full-order force `f_full`, its modal rows to the Newton subspace's `q`, and
/// −∂/∂p of them to the subspace Jacobian `jq` (its first rows and columns).
fn steady_correction(
    model: &AeroelasticModel,
    c: &CorrectionOperators,
    u: &[f64],
    f_full: &mut [f64],
    q: &mut [f64],
    jq: &mut DMatrix<f64>,
) {
    let nm = model.mode_count();
    let f = c.steady_force(&modal_coordinates(model, u));
    let m = &model.structure.mass;
    for (k, fk) in f.iter().take(nm).enumerate() {
        f_full
            .iter_mut()
            .zip(model.modes.shape(k))
            .zip(m)
            .for_each(|((o, s), m)| *o += fk * m * s);
    }
    let sub = q.len();
    for r in 0..sub {
        q[r] += f[r];
        for col in 0..sub {
            jq[(r, col)] += c.stiffness[r * nm + col];
        }
    }
}

/// Modal coordinates p = Φᵀ M u of a free-DOF vector.
pub fn modal_coordinates(model: &AeroelasticModel, u: &[f64]) -> Vec<f64> {
    let m = &model.structure.mass;
    (0..model.mode_count())
        .map(|k| {
            model
                .modes
                .shape(k)
                .iter()
                .zip(u)
                .zip(m)
                .map(|((p, u), m)| p * u * m)
                .sum()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aerodynamics::gas::free_stream::FlowCondition;
    use crate::aerodynamics::loads::AeroSettings;
    use crate::aerodynamics::strip::piston_theory::PistonDownwash;
    use crate::aerodynamics::Aerodynamics;
    use crate::geometry::fin::FinDefinition;
    use crate::geometry::Fin;

    /// Issue 11's campaign sample 0x1100000000017f: a tapered steel-like fin (c_r 0.169 m,
    /// c_t 0.059 m, b 0.348 m, Λ 3.54°, t 1.55 mm, 2 modes, 20 × 52) at M 4.80, α 0.702°,
    /// T 306.5 K. Its equilibrium path folds between 80.360 and 80.361 kPa (the nonlinear
    /// aerodynamic stiffness softens the first mode faster than the undeformed tangent,
    /// which stays definite up to ~95 kPa): at 80 kPa Newton converges; at 80.361 kPa it
    /// cycles about the fold with the residual stalled near 5e−3 and the tangent's
    /// determinant changing sign, which is the typed static divergence, not a bare
    /// non-convergence; at 100 kPa, past the linear divergence, it finds the unstable
    /// equilibrium on the other side.
    #[test]
    fn a_fold_of_the_equilibrium_path_is_static_divergence() {
        let mut def = FinDefinition::default();
        def.planform.root_chord = 0.16907749541306216;
        def.planform.tip_chord = 0.05920615494302003;
        def.planform.span = 0.3477350619516801;
        def.planform.sweep_le = 3.54;
        def.section.thickness = 0.0015494343787877743;
        def.section.le_bevel = 0.019635763842473758;
        def.section.te_bevel = 0.011584947848047191;
        def.material.youngs_modulus = 96708013503.28381;
        def.material.poisson_ratio = 0.3362648866956882;
        def.material.density = 7545.325493057499;
        def.mesh.chordwise = 20;
        def.mesh.spanwise = 52;
        def.modes = 2;
        def.hinge.x_root = 0.08092034772519598;
        // The strip aerodynamics with the surface-inclination downwash of the campaign
        // sample this fold was found on.
        let settings = AeroSettings {
            aerodynamics: Aerodynamics::Strip,
            piston_downwash: PistonDownwash::SurfaceInclination,
            ..AeroSettings::default()
        };
        let model = AeroelasticModel::new(&Fin::new(def).unwrap(), settings).unwrap();
        let at = |q: f64| {
            let fs = FreeStream::new(FlowCondition {
                mach: 4.802219949867745,
                dynamic_pressure: q,
                alpha: 0.702f64.to_radians(),
                static_temperature: Some(306.4731040288565),
            })
            .unwrap();
            modal_equilibrium(
                &model,
                &fs,
                ModalTerms::corrected(None),
                &[0.0; 2],
                EquilibriumParams::default(),
            )
        };
        assert!(at(80e3).is_ok());
        match at(80361.0) {
            Err(EquilibriumError::Divergence {
                iteration,
                residual_history,
            }) => {
                assert!(iteration > 0 && residual_history.len() == 40, "{iteration}");
                assert!(
                    residual_history.iter().all(|r| *r > 1e-3),
                    "{residual_history:?}"
                );
            }
            other => panic!("{other:?}"),
        }
        let beyond = at(100e3).unwrap();
        assert!(beyond.x[0] < 0.0, "{:?}", beyond.x);
    }
}
