//! Assembly of the clamped plate: sparse stiffness, lumped mass and the consistent
//! pressure-to-force operator (physics.md §3, §4.4).
//!
//! Free degrees of freedom are those of the nodes off the root (`j ≥ 1`), three per node in
//! the order (w, θ_x, θ_y); node `n` of the mesh owns free DOF `3 (n − n_c − 1) + d`. The
//! root nodes are fully clamped and carry no DOF.

use super::mindlin_plate::{PlateElement, PlateMaterial, ELEMENT_DOF};
use super::sparse::SymmetricMatrix;
use crate::geometry::{Fin, Mesh};

/// DOF per node (w, θ_x, θ_y).
pub const NODE_DOF: usize = 3;

/// The assembled structural model of a fin.
#[derive(Clone, Debug)]
pub struct StructuralModel {
    /// The grid it was built on.
    pub mesh: Mesh,
    /// Stiffness of the free DOF [N/m, N, N·m].
    pub stiffness: SymmetricMatrix,
    /// Lumped (diagonal) mass of the free DOF [kg, kg·m²].
    pub mass: Vec<f64>,
    /// Total mass of the fin including the clamped root nodes' share \[kg\].
    pub total_mass: f64,
    /// Per element, the consistent load matrix ∫ N_a N_b dA \[m²\] (row-major 4 × 4).
    pub element_load: Vec<[f64; 16]>,
}

impl StructuralModel {
    /// Assembles the clamped plate model of a validated fin.
    pub fn new(fin: &Fin) -> Self {
        let mesh = Mesh::new(fin);
        let def = fin.definition();
        let mat = PlateMaterial {
            youngs_modulus: def.material.youngs_modulus,
            poisson_ratio: def.material.poisson_ratio,
            density: def.material.density,
        };
        let n_free = mesh.free_dof_count();
        let mut triplets =
            Vec::with_capacity(mesh.element_count() * ELEMENT_DOF * (ELEMENT_DOF + 1) / 2);
        let mut mass = vec![0.0; n_free];
        let mut total_mass = 0.0;
        let mut element_load = Vec::with_capacity(mesh.element_count());
        for j in 0..mesh.n_s {
            for i in 0..mesh.n_c {
                let nodes = mesh.element_nodes(i, j);
                let el = PlateElement {
                    x: nodes.map(|n| mesh.x[n]),
                    y: nodes.map(|n| mesh.y[n]),
                    t: nodes.map(|n| mesh.thickness[n]),
                };
                let k = el.stiffness(&mat);
                let m = el.lumped_mass(&mat);
                let dofs: [Option<usize>; ELEMENT_DOF] =
                    std::array::from_fn(|e| mesh.free_dof(nodes[e / NODE_DOF], e % NODE_DOF));
                for a in 0..ELEMENT_DOF {
                    if a % NODE_DOF == 0 {
                        total_mass += m[a];
                    }
                    let Some(ra) = dofs[a] else { continue };
                    mass[ra] += m[a];
                    for b in 0..ELEMENT_DOF {
                        if let Some(rb) = dofs[b] {
                            if ra >= rb {
                                triplets.push((ra, rb, k[(a, b)]));
                            }
                        }
                    }
                }
                let l = el.load_matrix();
                element_load.push(std::array::from_fn(|k| l[(k / 4, k % 4)]));
            }
        }
        let stiffness = SymmetricMatrix::from_triplets(n_free, &triplets);
        Self {
            mesh,
            stiffness,
            mass,
            total_mass,
            element_load,
        }
    }

    /// Number of free DOF.
    pub fn dof_count(&self) -> usize {
        self.mass.len()
    }

    /// Consistent nodal forces on the free w DOF of a nodal transverse pressure field
    /// `dp` \[Pa\] (one value per mesh node, bilinear on elements): `f_w = ∫ Nᵀ Δp dA` \[N\],
    /// added into `forces` (length [`Self::dof_count`]). Allocation-free.
    pub fn add_pressure_forces(&self, dp: &[f64], forces: &mut [f64]) {
        let mesh = &self.mesh;
        let mut e = 0;
        for j in 0..mesh.n_s {
            for i in 0..mesh.n_c {
                let nodes = mesh.element_nodes(i, j);
                let l = &self.element_load[e];
                e += 1;
                let p = nodes.map(|n| dp[n]);
                for a in 0..4 {
                    if let Some(r) = mesh.free_dof(nodes[a], 0) {
                        forces[r] += l[4 * a] * p[0]
                            + l[4 * a + 1] * p[1]
                            + l[4 * a + 2] * p[2]
                            + l[4 * a + 3] * p[3];
                    }
                }
            }
        }
    }
}

impl Mesh {
    /// Free DOF count: three per node off the clamped root.
    pub fn free_dof_count(&self) -> usize {
        NODE_DOF * (self.node_count() - (self.n_c + 1))
    }

    /// Free DOF index of component `d` (0: w, 1: θ_x, 2: θ_y) of node `n`; `None` at the
    /// clamped root.
    #[inline]
    pub fn free_dof(&self, n: usize, d: usize) -> Option<usize> {
        let root = self.n_c + 1;
        (n >= root).then(|| NODE_DOF * (n - root) + d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::sparse::SpdFactor;

    #[test]
    fn atm_mass_and_symmetry() {
        let model = StructuralModel::new(&Fin::default());
        // ρ × volume: b × (t (c − l_LE − l_TE) + t l_LE/2 + t l_TE/2) = 0.22 × 1.7e−4 m³.
        let exact = 2780.0 * 0.22 * (0.002 * 0.07 + 0.002 * 0.015);
        assert!(
            (model.total_mass - exact).abs() < 1e-12 * exact,
            "{}",
            model.total_mass
        );
        assert!((model.total_mass - 0.104).abs() < 0.01 * 0.104);
        let k = &model.stiffness;
        assert_eq!(k.dim(), 3 * 21 * 44);
        assert!(model.mass.iter().all(|&m| m > 0.0));
        // Stored as one triangle: symmetry by construction; check a mirrored lookup.
        assert_eq!(k.get(3, 70), k.get(70, 3));
    }

    #[test]
    fn clamped_stiffness_is_positive_definite_free_is_not() {
        let mut def = *Fin::default().definition();
        def.mesh.chordwise = 6;
        def.mesh.spanwise = 4;
        let model = StructuralModel::new(&Fin::new(def).unwrap());
        assert!(SpdFactor::new(&model.stiffness).is_ok());
        // Without a clamp, the 3 rigid-body modes make K singular: K·(rigid) = 0.
        let mesh = &model.mesh;
        let mut u = vec![0.0; model.dof_count()];
        for n in (mesh.n_c + 1)..mesh.node_count() {
            let r = mesh.free_dof(n, 0).unwrap();
            u[r] = 1.0 + 2.0 * mesh.x[n] + 3.0 * mesh.y[n];
            u[r + 1] = 3.0;
            u[r + 2] = -2.0;
        }
        let mut f = vec![0.0; u.len()];
        model.stiffness.mul_vec(&u, &mut f);
        // Only the DOF next to the clamp feel the (missing) root: interior rows vanish.
        let second_row = (mesh.n_c + 1) * 2;
        let kmax = (0..model.dof_count())
            .map(|i| model.stiffness.get(i, i))
            .fold(0.0, f64::max);
        for n in second_row..mesh.node_count() {
            for d in 0..3 {
                let r = mesh.free_dof(n, d).unwrap();
                assert!(f[r].abs() < 1e-9 * kmax, "row {r}: {}", f[r]);
            }
        }
    }

    #[test]
    fn uniform_pressure_gives_total_force() {
        let model = StructuralModel::new(&Fin::default());
        let dp = vec![1000.0; model.mesh.node_count()];
        let mut f = vec![0.0; model.dof_count()];
        model.add_pressure_forces(&dp, &mut f);
        let total: f64 = f.iter().sum();
        // The root nodes' share is carried by the clamp: half an element row.
        let area = 0.022;
        let root_share = 1000.0 * area / 44.0 / 2.0;
        assert!(
            (total - (1000.0 * area - root_share)).abs() < 1e-9,
            "{total}"
        );
    }
}
