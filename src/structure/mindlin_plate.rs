//! The 4-node Mindlin–Reissner plate element (physics.md §3; the dissertation §4.2 and
//! Appendix B; Hughes, *The Finite Element Method*, §5.6; Zienkiewicz & Taylor, *The Finite
//! Element Method for Solid and Structural Mechanics*, ch. 5).
//!
//! Degrees of freedom per node: (w, θ_x, θ_y) with the in-plane displacements
//! u = z θ_y, v = −z θ_x, so that
//!
//! * curvatures κ = [∂θ_y/∂x, −∂θ_x/∂y, ∂θ_y/∂y − ∂θ_x/∂x],
//! * transverse shear strains γ = [∂w/∂x + θ_y, ∂w/∂y − θ_x]
//!
//! (the Kirchhoff limit is θ_x = ∂w/∂y, θ_y = −∂w/∂x). Bilinear isoparametric shape
//! functions N_a = ¼(1 + ξ ξ_a)(1 + η η_a) for geometry, displacements, rotations and
//! thickness. Stiffness
//!
//! K = ∫ (t³/12) B_bᵀ D_b B_b dA  +  ∫ κ G t B̃_sᵀ B̃_s dA  (both 2 × 2 Gauss),
//!
//! D_b = E/(1 − ν²) [[1, ν, 0], [ν, 1, 0], [0, 0, (1 − ν)/2]], G = E/(2(1 + ν)), κ = 5/6, with
//! B̃_s the MITC4 assumed transverse shear strains (Bathe & Dvorkin 1985,
//! [`PlateElement::shear_stiffness`]): no shear locking and no spurious zero-energy modes
//! (one-point shear integration, used before, avoids locking too but admits a checkerboard
//! w "hourglass" that showed up among the retained modes of bevelled fins). Lumped mass: translational
//! ∫ N_a ρ t dA and rotary ∫ N_a ρ t³/12 dA for each rotation, 2 × 2 Gauss.

use nalgebra::{SMatrix, SVector};

/// Shear correction factor κ of the Mindlin plate.
pub const SHEAR_CORRECTION: f64 = 5.0 / 6.0;

/// Element DOF count (4 nodes × (w, θ_x, θ_y)).
pub const ELEMENT_DOF: usize = 12;

/// 12 × 12 element matrix.
pub type ElementMatrix = SMatrix<f64, ELEMENT_DOF, ELEMENT_DOF>;

/// Isotropic linear-elastic plate material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateMaterial {
    /// Young's modulus E \[Pa\].
    pub youngs_modulus: f64,
    /// Poisson's ratio ν \[1\].
    pub poisson_ratio: f64,
    /// Density ρ [kg/m³].
    pub density: f64,
}

/// One quadrilateral: corner coordinates \[m\] counter-clockwise seen from +z, and corner
/// thicknesses \[m\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateElement {
    pub x: [f64; 4],
    pub y: [f64; 4],
    pub t: [f64; 4],
}

const XI: [f64; 4] = [-1.0, 1.0, 1.0, -1.0];
const ETA: [f64; 4] = [-1.0, -1.0, 1.0, 1.0];
const GAUSS: f64 = 0.577_350_269_189_625_8; // 1/√3

/// Shape functions and their Cartesian derivatives at one point of an element.
struct PointData {
    n: [f64; 4],
    dndx: [f64; 4],
    dndy: [f64; 4],
    det_j: f64,
}

/// Shape functions, their natural derivatives and the Jacobian at one point (ξ, η).
struct NaturalData {
    n: [f64; 4],
    dxi: [f64; 4],
    deta: [f64; 4],
    x_xi: f64,
    y_xi: f64,
    x_eta: f64,
    y_eta: f64,
}

impl NaturalData {
    /// det J = x_ξ y_η − y_ξ x_η (the area ratio dA / dξ dη).
    fn det_j(&self) -> f64 {
        self.x_xi * self.y_eta - self.y_xi * self.x_eta
    }
}

impl PlateElement {
    fn natural(&self, xi: f64, eta: f64) -> NaturalData {
        let mut n = [0.0; 4];
        let mut dxi = [0.0; 4];
        let mut deta = [0.0; 4];
        for a in 0..4 {
            n[a] = 0.25 * (1.0 + xi * XI[a]) * (1.0 + eta * ETA[a]);
            dxi[a] = 0.25 * XI[a] * (1.0 + eta * ETA[a]);
            deta[a] = 0.25 * ETA[a] * (1.0 + xi * XI[a]);
        }
        let (mut x_xi, mut y_xi, mut x_eta, mut y_eta) = (0.0, 0.0, 0.0, 0.0);
        for a in 0..4 {
            x_xi += dxi[a] * self.x[a];
            y_xi += dxi[a] * self.y[a];
            x_eta += deta[a] * self.x[a];
            y_eta += deta[a] * self.y[a];
        }
        NaturalData {
            n,
            dxi,
            deta,
            x_xi,
            y_xi,
            x_eta,
            y_eta,
        }
    }

    fn point(&self, xi: f64, eta: f64) -> PointData {
        let p = self.natural(xi, eta);
        let det_j = p.det_j();
        let mut dndx = [0.0; 4];
        let mut dndy = [0.0; 4];
        for a in 0..4 {
            dndx[a] = (p.y_eta * p.dxi[a] - p.y_xi * p.deta[a]) / det_j;
            dndy[a] = (-p.x_eta * p.dxi[a] + p.x_xi * p.deta[a]) / det_j;
        }
        PointData {
            n: p.n,
            dndx,
            dndy,
            det_j,
        }
    }

    fn thickness_at(&self, n: &[f64; 4]) -> f64 {
        (0..4).map(|a| n[a] * self.t[a]).sum()
    }

    /// Element area \[m²\].
    pub fn area(&self) -> f64 {
        gauss_2x2().map(|(xi, eta)| self.point(xi, eta).det_j).sum()
    }

    /// Stiffness matrix (bending 2 × 2 Gauss + MITC4 shear), DOF order
    /// (w, θ_x, θ_y) per node.
    pub fn stiffness(&self, mat: &PlateMaterial) -> ElementMatrix {
        self.bending_stiffness(mat) + self.shear_stiffness(mat)
    }

    /// Bending part ∫ (t³/12) B_bᵀ D_b B_b dA, 2 × 2 Gauss.
    pub fn bending_stiffness(&self, mat: &PlateMaterial) -> ElementMatrix {
        let (e, nu) = (mat.youngs_modulus, mat.poisson_ratio);
        let d0 = e / (1.0 - nu * nu);
        let db = SMatrix::<f64, 3, 3>::new(
            d0,
            d0 * nu,
            0.0,
            d0 * nu,
            d0,
            0.0,
            0.0,
            0.0,
            d0 * (1.0 - nu) / 2.0,
        );
        let mut k = ElementMatrix::zeros();
        for (xi, eta) in gauss_2x2() {
            let p = self.point(xi, eta);
            let t = self.thickness_at(&p.n);
            let mut bb = SMatrix::<f64, 3, ELEMENT_DOF>::zeros();
            for a in 0..4 {
                bb[(0, 3 * a + 2)] = p.dndx[a];
                bb[(1, 3 * a + 1)] = -p.dndy[a];
                bb[(2, 3 * a + 1)] = -p.dndx[a];
                bb[(2, 3 * a + 2)] = p.dndy[a];
            }
            k += bb.transpose() * db * bb * (t * t * t / 12.0 * p.det_j);
        }
        k
    }

    /// Transverse-shear part ∫ κ G t B_sᵀ B_s dA with the MITC4 assumed shear strains
    /// (Bathe & Dvorkin, "A four-node plate bending element based on Mindlin/Reissner plate
    /// theory and a mixed interpolation", IJNME 21, 1985; Bathe, *Finite Element
    /// Procedures*, 2nd ed., §5.4.2), 2 × 2 Gauss.
    ///
    /// With β = (θ_y, −θ_x), so that γ = ∇w + β, the covariant shear strains
    /// e_ξ = ∂w/∂ξ + β·∂**x**/∂ξ and e_η = ∂w/∂η + β·∂**x**/∂η are taken at the edge
    /// midpoints (tying points A = (0, −1), C = (0, 1) for e_ξ; D = (−1, 0), B = (1, 0) for
    /// e_η) and interpolated, ẽ_ξ = ½(1 − η) e_ξ^A + ½(1 + η) e_ξ^C,
    /// ẽ_η = ½(1 − ξ) e_η^D + ½(1 + ξ) e_η^B; the Cartesian strains are γ = J⁻¹ ẽ. This is
    /// free of shear locking like one-point integration, but without its two spurious
    /// zero-energy mechanisms (the w "hourglass" and a rotation hourglass): a checkerboard w
    /// has nonzero tied strains, so it is not a mode of the fin.
    pub fn shear_stiffness(&self, mat: &PlateMaterial) -> ElementMatrix {
        let g = mat.youngs_modulus / (2.0 * (1.0 + mat.poisson_ratio));
        // Covariant strain rows at a tying point along the natural direction `d` (0: ξ, 1: η).
        let tied = |xi: f64, eta: f64, d: usize| {
            let p = self.natural(xi, eta);
            let (dn, tx, ty) = if d == 0 {
                (p.dxi, p.x_xi, p.y_xi)
            } else {
                (p.deta, p.x_eta, p.y_eta)
            };
            let mut row = SMatrix::<f64, 1, ELEMENT_DOF>::zeros();
            for a in 0..4 {
                row[3 * a] = dn[a];
                row[3 * a + 1] = -p.n[a] * ty;
                row[3 * a + 2] = p.n[a] * tx;
            }
            row
        };
        let (ea, ec) = (tied(0.0, -1.0, 0), tied(0.0, 1.0, 0));
        let (ed, eb) = (tied(-1.0, 0.0, 1), tied(1.0, 0.0, 1));
        let mut k = ElementMatrix::zeros();
        for (xi, eta) in gauss_2x2() {
            let p = self.natural(xi, eta);
            let det_j = p.det_j();
            let e_xi = ea * (0.5 * (1.0 - eta)) + ec * (0.5 * (1.0 + eta));
            let e_eta = ed * (0.5 * (1.0 - xi)) + eb * (0.5 * (1.0 + xi));
            // [e_ξ, e_η] = J [γ_x, γ_y], J = [[x_ξ, y_ξ], [x_η, y_η]]
            let mut bs = SMatrix::<f64, 2, ELEMENT_DOF>::zeros();
            bs.set_row(0, &((e_xi * p.y_eta - e_eta * p.y_xi) / det_j));
            bs.set_row(1, &((e_eta * p.x_xi - e_xi * p.x_eta) / det_j));
            let t = self.thickness_at(&p.n);
            k += bs.transpose() * bs * (SHEAR_CORRECTION * g * t * det_j);
        }
        k
    }

    /// Lumped (diagonal) mass, DOF order (w, θ_x, θ_y) per node: translational
    /// ∫ N_a ρ t dA, rotary ∫ N_a ρ t³/12 dA [kg, kg·m²].
    pub fn lumped_mass(&self, mat: &PlateMaterial) -> SVector<f64, ELEMENT_DOF> {
        let mut m = SVector::<f64, ELEMENT_DOF>::zeros();
        for (xi, eta) in gauss_2x2() {
            let p = self.point(xi, eta);
            let t = self.thickness_at(&p.n);
            for a in 0..4 {
                let w = p.n[a] * mat.density * p.det_j;
                m[3 * a] += w * t;
                m[3 * a + 1] += w * t * t * t / 12.0;
                m[3 * a + 2] += w * t * t * t / 12.0;
            }
        }
        m
    }

    /// Consistent load matrix L_ab = ∫ N_a N_b dA \[m²\]: the nodal transverse forces of a
    /// bilinear pressure field with nodal values p_b are f_a = Σ_b L_ab p_b. 2 × 2 Gauss is
    /// exact for it on any bilinear quadrilateral.
    pub fn load_matrix(&self) -> SMatrix<f64, 4, 4> {
        let mut l = SMatrix::<f64, 4, 4>::zeros();
        for (xi, eta) in gauss_2x2() {
            let p = self.point(xi, eta);
            for a in 0..4 {
                for b in 0..4 {
                    l[(a, b)] += p.n[a] * p.n[b] * p.det_j;
                }
            }
        }
        l
    }
}

fn gauss_2x2() -> impl Iterator<Item = (f64, f64)> {
    [
        (-GAUSS, -GAUSS),
        (GAUSS, -GAUSS),
        (GAUSS, GAUSS),
        (-GAUSS, GAUSS),
    ]
    .into_iter()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    const AL: PlateMaterial = PlateMaterial {
        youngs_modulus: 70e9,
        poisson_ratio: 0.3,
        density: 2700.0,
    };

    fn skewed() -> PlateElement {
        PlateElement {
            x: [0.0, 0.1, 0.13, 0.02],
            y: [0.0, 0.01, 0.08, 0.07],
            t: [0.002, 0.0015, 0.001, 0.0018],
        }
    }

    #[test]
    fn stiffness_is_symmetric_and_positive_semidefinite() {
        let k = skewed().stiffness(&AL);
        let scale = k.amax();
        assert!((k - k.transpose()).amax() <= 1e-12 * scale);
        let eig = DMatrix::from_column_slice(12, 12, k.as_slice()).symmetric_eigenvalues();
        assert!(eig.iter().all(|&l| l > -1e-10 * scale));
    }

    /// A free MITC4 element has exactly 3 zero-energy modes, the rigid-body modes
    /// (translation w, two rotations with θ = ∇w rotated), Bathe & Dvorkin 1985 §4: none of
    /// the 2 spurious mechanisms of one-point shear (the w "hourglass" and a rotation
    /// hourglass, Hughes §5.6 / Zienkiewicz & Taylor §5.7). The rigid-body modes are
    /// exactly in the null space.
    #[test]
    fn free_element_zero_energy_modes() {
        let el = skewed();
        let k = el.stiffness(&AL);
        let eig = DMatrix::from_column_slice(12, 12, k.as_slice()).symmetric_eigenvalues();
        let scale = eig.amax();
        let zeros = eig.iter().filter(|&&l| l.abs() < 1e-9 * scale).count();
        assert_eq!(zeros, 3, "eigenvalues {eig}");
        // Rigid body: w = a + b x + c y, θ_x = ∂w/∂y = c, θ_y = −∂w/∂x = −b.
        for (a, b, c) in [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)] {
            let mut u = SVector::<f64, 12>::zeros();
            for n in 0..4 {
                u[3 * n] = a + b * el.x[n] + c * el.y[n];
                u[3 * n + 1] = c;
                u[3 * n + 2] = -b;
            }
            assert!(
                (k * u).amax() < 1e-6 * scale * u.amax() * 1e-6,
                "{:?}",
                (a, b, c)
            );
        }
    }

    /// Patch test (constant curvature; Zienkiewicz & Taylor, *The Finite Element Method*,
    /// vol. 1, ch. 10): rotation fields linear in x and y give exactly constant curvatures,
    /// so on a patch of distorted elements the bending forces at the interior node vanish.
    /// The MITC4 shear part is consistent for linear w: for
    /// w = a x + b y with θ = 0 the interior-node w force of ∫ B_sᵀ γ vanishes.
    #[test]
    fn patch_tests() {
        let xs = [0.0, 0.5, 1.0, 0.0, 0.62, 1.0, 0.0, 0.44, 1.0];
        let ys = [0.0, 0.0, 0.0, 0.5, 0.41, 0.5, 1.0, 1.0, 1.0];
        let elements = [[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]];
        let patch_force = |shear: bool, field: &dyn Fn(f64, f64) -> [f64; 3]| {
            let mut f = [0.0; 27];
            for conn in elements {
                let el = PlateElement {
                    x: conn.map(|n| xs[n]),
                    y: conn.map(|n| ys[n]),
                    t: [0.01; 4],
                };
                let k = if shear {
                    el.shear_stiffness(&AL)
                } else {
                    el.bending_stiffness(&AL)
                };
                let mut u = SVector::<f64, 12>::zeros();
                for (a, &n) in conn.iter().enumerate() {
                    u.fixed_rows_mut::<3>(3 * a)
                        .copy_from_slice(&field(xs[n], ys[n]));
                }
                let fe = k * u;
                for (a, &n) in conn.iter().enumerate() {
                    for d in 0..3 {
                        f[3 * n + d] += fe[3 * a + d];
                    }
                }
            }
            let scale = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            (f, scale)
        };
        let (f, scale) = patch_force(false, &|x, y| [0.0, 0.3 * x + 4.0 * y, -(x + 0.7 * y)]);
        assert!(scale > 0.0);
        for d in 0..3 {
            assert!(
                f[12 + d].abs() < 1e-10 * scale,
                "bending interior force {d}: {}",
                f[12 + d]
            );
        }
        let (f, scale) = patch_force(true, &|x, y| [0.2 * x - 0.5 * y, 0.0, 0.0]);
        assert!(scale > 0.0);
        assert!(
            f[12].abs() < 1e-10 * scale,
            "shear interior w force: {}",
            f[12]
        );
    }

    #[test]
    fn mass_integrates_volume_and_load_matrix_area() {
        let el = skewed();
        let m = el.lumped_mass(&AL);
        let total: f64 = (0..4).map(|a| m[3 * a]).sum();
        // Exact volume of a bilinear thickness field: ∫ t dA with 2 × 2 Gauss is exact.
        let vol: f64 = gauss_2x2()
            .map(|(xi, eta)| {
                let p = el.point(xi, eta);
                el.thickness_at(&p.n) * p.det_j
            })
            .sum();
        assert!((total - AL.density * vol).abs() < 1e-15);
        let l = el.load_matrix();
        assert!((l.sum() - el.area()).abs() < 1e-15);
        // Unit square area.
        let sq = PlateElement {
            x: [0.0, 1.0, 1.0, 0.0],
            y: [0.0, 0.0, 1.0, 1.0],
            t: [1.0; 4],
        };
        assert!((sq.area() - 1.0).abs() < 1e-15);
        assert!((sq.load_matrix()[(0, 0)] - 1.0 / 9.0).abs() < 1e-15);
    }
}
