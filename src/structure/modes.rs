//! Normal modes of the clamped fin: K φ = ω² M φ for the lowest n modes, mass-normalised
//! (φᵀ M φ = 1), physics.md §3.
//!
//! With the diagonal lumped mass, the problem is the standard symmetric one
//! A v = ω² v, A = M^−½ K M^−½, v = M^½ φ. Its lowest eigenvalues are the largest of
//! A⁻¹ = M^½ K⁻¹ M^½, found by shift-invert Lanczos ([`super::lanczos`]) with one sparse
//! Cholesky factorisation of K ([`super::sparse`]): O(nnz(L)) per iteration, no dense
//! decomposition of the full matrices. Every returned mode is checked by the relative
//! residual of the shift-invert problem it was computed from,
//! ρ = ‖φ − ω² K⁻¹ M φ‖_M / ‖φ‖_M (‖x‖_M² = xᵀ M x), which bounds the relative error of
//! ω²: for symmetric K, M and ‖φ‖_M = 1, the pencil has an eigenvalue 1/ω̂² within
//! ‖K⁻¹Mφ − φ/ω²‖_M = ρ/ω² of 1/ω² (Parlett, *The Symmetric Eigenvalue Problem*, Thm. 4-5-1),
//! so |ω̂²/ω² − 1| ≲ ρ. The force residual ‖K φ − ω² M φ‖ / ‖K φ‖ is not used: computing K φ
//! cancels the stiff, light rotational DOF of thin plates, which leaves a round-off floor of
//! order ε ω_max²/ω² (ω_max of the whole mesh); on a 0.3 mm plate with 2 mm bevels it is
//! 6e−6 for modes accurate to 1e−14 (issue 11's campaign, seed 0x1100000000013b).
//!
//! **Sign convention**: each shape is scaled so that the transverse displacement w at the
//! tip leading-edge node is positive; where it is negligible there (|w| < 10⁻³ of the
//! largest tip |w|), the tip node with the largest |w| is made positive.

use super::assembly::StructuralModel;
use super::lanczos::{largest_eigenpairs, LanczosError, LanczosParams};
use super::sparse::{FactorError, SpdFactor};
use std::fmt;

/// Largest accepted residual ρ = ‖φ − ω² K⁻¹ M φ‖_M / ‖φ‖_M of a returned mode (a bound
/// of the relative error of ω²; Lanczos stops at 1e−12 of it).
pub const MODE_RESIDUAL_TOLERANCE: f64 = 1e-8;

/// Mass-normalised normal modes.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalModes {
    /// Circular natural frequencies ω_k [rad/s], ascending.
    pub omega: Vec<f64>,
    /// Mode shapes on the free DOF, column-major `dof × modes` (φ_k = `shapes[k·dof..]`).
    pub shapes: Vec<f64>,
    /// Free DOF count.
    pub dof: usize,
    /// Residual ρ = ‖φ − ω² K⁻¹ M φ‖_M / ‖φ‖_M of each mode (module documentation).
    pub residuals: Vec<f64>,
}

/// Why the modes could not be computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ModesError {
    Factor(FactorError),
    Lanczos(LanczosError),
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

impl NormalModes {
    /// Computes the lowest `count` modes of a structural model.
    pub fn new(model: &StructuralModel, count: usize) -> Result<Self, ModesError> {
        let n = model.dof_count();
        let mut factor = SpdFactor::new(&model.stiffness).map_err(ModesError::Factor)?;
        let sqrt_m: Vec<f64> = model.mass.iter().map(|m| m.sqrt()).collect();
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
        let mut omega: Vec<f64> = mu.iter().map(|m| (1.0 / m).sqrt()).collect();
        let mut residuals = residuals_of(model, &mut factor, &omega, &shapes);
        // Lanczos' own test is this residual in its basis; should the explicit one fail
        // (loss of orthogonality), subspace-iteration sweeps (Bathe, *Finite Element
        // Procedures*, §11.6) reduce it by about ω_k²/ω_(k+1)² each.
        for _ in 0..MAX_POLISH_SWEEPS {
            if residuals.iter().all(|&r| r <= MODE_RESIDUAL_TOLERANCE) {
                break;
            }
            polish(model, &mut factor, &mut shapes, &mut omega);
            residuals = residuals_of(model, &mut factor, &omega, &shapes);
        }
        for (k, &residual) in residuals.iter().enumerate() {
            if residual.is_nan() || residual > MODE_RESIDUAL_TOLERANCE {
                return Err(ModesError::Residual {
                    mode: k,
                    residual,
                    tolerance: MODE_RESIDUAL_TOLERANCE,
                });
            }
        }
        for phi in shapes.chunks_exact_mut(n) {
            let sign = mode_sign(model, phi);
            phi.iter_mut().for_each(|p| *p *= sign);
        }
        Ok(Self {
            omega,
            shapes,
            dof: n,
            residuals,
        })
    }

    /// Number of modes.
    pub fn count(&self) -> usize {
        self.omega.len()
    }

    /// Natural frequencies f_k = ω_k / 2π \[Hz\].
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }

    /// Shape of mode `k` on the free DOF.
    pub fn shape(&self, k: usize) -> &[f64] {
        &self.shapes[k * self.dof..(k + 1) * self.dof]
    }
}

/// Largest number of subspace-iteration sweeps after Lanczos.
const MAX_POLISH_SWEEPS: usize = 4;

/// Residuals ρ = ‖φ − ω² K⁻¹ M φ‖_M / ‖φ‖_M of each mode (module documentation).
fn residuals_of(
    model: &StructuralModel,
    factor: &mut SpdFactor,
    omega: &[f64],
    shapes: &[f64],
) -> Vec<f64> {
    let n = model.dof_count();
    let mut y = vec![0.0; n];
    omega
        .iter()
        .zip(shapes.chunks_exact(n))
        .map(|(w, phi)| {
            y.iter_mut()
                .zip(phi)
                .zip(&model.mass)
                .for_each(|((y, p), m)| *y = p * m);
            factor.solve_in_place(&mut y);
            let w2 = w * w;
            let (mut r2, mut p2) = (0.0, 0.0);
            for ((p, y), m) in phi.iter().zip(&y).zip(&model.mass) {
                r2 += (p - w2 * y).powi(2) * m;
                p2 += p * p * m;
            }
            (r2 / p2).sqrt()
        })
        .collect()
}

/// One subspace-iteration sweep: Y = K⁻¹ M Φ, then the Rayleigh–Ritz solution of
/// (Yᵀ K Y) s = ω² (Yᵀ M Y) s in span(Y); Φ ← Y S, mass-normalised, ω ascending. Yᵀ K Y is
/// formed as Yᵀ (M Φ) (K Y = M Φ; Bathe's form), never by a product with K, whose
/// cancellation on thin plates would cost the frequencies their accuracy (1e−7 instead of
/// 1e−14 on the plate of the module documentation).
fn polish(model: &StructuralModel, factor: &mut SpdFactor, shapes: &mut [f64], omega: &mut [f64]) {
    use nalgebra::{DMatrix, SymmetricEigen};
    let n = model.dof_count();
    let k = omega.len();
    let mut y = shapes.to_vec();
    for col in y.chunks_exact_mut(n) {
        col.iter_mut().zip(&model.mass).for_each(|(v, m)| *v *= m);
        factor.solve_in_place(col);
    }
    // K Y = M Φ.
    let mut ky = shapes.to_vec();
    for col in ky.chunks_exact_mut(n) {
        col.iter_mut().zip(&model.mass).for_each(|(v, m)| *v *= m);
    }
    let mut kr = DMatrix::<f64>::zeros(k, k);
    let mut mr = DMatrix::<f64>::zeros(k, k);
    for a in 0..k {
        for b in 0..=a {
            let ya = &y[a * n..(a + 1) * n];
            let yb = &y[b * n..(b + 1) * n];
            let kab: f64 = ya
                .iter()
                .zip(&ky[b * n..(b + 1) * n])
                .map(|(p, q)| p * q)
                .sum();
            let mab: f64 = ya
                .iter()
                .zip(yb)
                .zip(&model.mass)
                .map(|((p, q), m)| p * q * m)
                .sum();
            kr[(a, b)] = kab;
            kr[(b, a)] = kab;
            mr[(a, b)] = mab;
            mr[(b, a)] = mab;
        }
    }
    // Mr = L Lᵀ; standard form L⁻¹ Kr L⁻ᵀ z = ω² z, s = L⁻ᵀ z.
    let Some(chol) = mr.cholesky() else { return };
    let l = chol.l();
    let Some(linv) = l.clone().try_inverse() else {
        return;
    };
    let a = &linv * kr * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = SymmetricEigen::new(a);
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&p, &q| eig.eigenvalues[p].total_cmp(&eig.eigenvalues[q]));
    let s = linv.transpose() * &eig.eigenvectors;
    shapes.iter_mut().for_each(|v| *v = 0.0);
    for (out, &i) in order.iter().enumerate() {
        omega[out] = eig.eigenvalues[i].max(0.0).sqrt();
        let dst = &mut shapes[out * n..(out + 1) * n];
        for c in 0..k {
            let coef = s[(c, i)];
            dst.iter_mut()
                .zip(&y[c * n..(c + 1) * n])
                .for_each(|(d, v)| *d += coef * v);
        }
    }
}

/// +1 or −1 per the module's sign convention.
fn mode_sign(model: &StructuralModel, phi: &[f64]) -> f64 {
    let mesh = &model.mesh;
    // Cannot fail: only the root node line is clamped and the mesh has >= 2 spanwise
    // elements, so every tip node's w is a free DOF.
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
    use crate::geometry::fin::FinDefinition;
    use crate::geometry::Fin;

    fn modes_of(def: FinDefinition) -> (StructuralModel, NormalModes) {
        let model = StructuralModel::new(&Fin::new(def).unwrap());
        let modes = NormalModes::new(&model, def.modes).unwrap();
        (model, modes)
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
