//! Assembly of the plate on its root mount: sparse stiffness, lumped mass and the consistent
//! pressure-to-force operator (physics.md §3, §4.4; `docs/mount.md`).
//!
//! **DOF numbering.** The nodes off the root (`j ≥ 1`) carry three DOF each in the order
//! (w, θ_x, θ_y); node `n` of the mesh owns DOF `3 (n − n_c − 1) + d` ([`Mesh::free_dof`]).
//! With the clamped mount the root nodes carry none. With the spindle mount one more DOF,
//! the pitch angle θ \[rad\] of a rigid root rib about the hinge axis (parallel to y through
//! x = x_h on the root, positive nose up), comes last, at index `3 (N − n_c − 1)`
//! ([`StructuralModel::pitch_dof`]), so the numbering of the off-root DOF is the clamped
//! one. The root nodes follow the rib (Laurenson & Trn, AIAA J. 18(10), 1980):
//!
//! w = −θ (x − x_h),  θ_y = θ,  θ_x = 0
//!
//! (with this element's u = z θ_y, v = −z θ_x the Kirchhoff rotations are θ_y = −∂w/∂x = θ,
//! θ_x = ∂w/∂y = 0: the rib pitches rigidly; its bending, heave and roll are held).
//!
//! **Constraint map.** Every nodal component (n, d) is either a global DOF r with a
//! coefficient c (u_(n,d) = c u_r, [`StructuralModel::node_dof`]) or held at 0, so the
//! element DOF are u_e = T_e u with one non-zero per row of T_e, and
//! K = Σ_e T_eᵀ K_e T_e, M = Σ_e T_eᵀ M_e T_e, f = Σ_e T_eᵀ f_e. One non-zero per row keeps
//! the lumped mass diagonal: M_θθ = Σ_root (m_w (x − x_h)² + m_θy) + I_s, with I_s the
//! spindle and actuator inertia.
//!
//! **Stiffness.** [`StructuralModel::stiffness`] is the plate with the rib free to pitch —
//! the in-gap state of the free-play actuator. It is singular for the spindle: the rigid
//! pitch r (w = −(x − x_h), θ_y = 1, θ_x = 0 at every node, θ = 1;
//! [`StructuralModel::rigid_pitch`]) strains nothing, K r = 0. The actuator spring acts in
//! the contact state, K_contact = K + k_θ e_θ e_θᵀ ([`StructuralModel::contact_stiffness`]),
//! and K_contact r = k_θ e_θ: the rigid pitch is also the static shape of a unit hinge
//! rotation.

use super::mindlin_plate::{PlateElement, PlateMaterial, ELEMENT_DOF};
use super::sparse::SymmetricMatrix;
use crate::geometry::{Fin, Mesh, Spindle};
use std::borrow::Cow;

/// DOF per node (w, θ_x, θ_y).
pub const NODE_DOF: usize = 3;

/// The assembled structural model of a fin.
#[derive(Clone, Debug)]
pub struct StructuralModel {
    /// The grid it was built on.
    pub mesh: Mesh,
    /// Stiffness K of the DOF [N/m, N, N·m, N·m/rad]; with the spindle, the in-gap state
    /// (no actuator spring, singular).
    pub stiffness: SymmetricMatrix,
    /// Lumped (diagonal) mass of the DOF [kg, kg·m²]; with the spindle, the pitch entry
    /// includes I_s.
    pub mass: Vec<f64>,
    /// Total mass of the fin including the root nodes' share \[kg\] (the spindle's I_s is
    /// an inertia, not a mass of the fin).
    pub total_mass: f64,
    /// Per element, the consistent load matrix ∫ N_a N_b dA \[m²\] (row-major 4 × 4).
    pub element_load: Vec<[f64; 16]>,
    /// Hinge-axis position x_h \[m\] (`hinge.x_root`).
    pub hinge_x: f64,
    /// The spindle mount (actuator stiffness k_θ, damping c_θ, free-play g, inertia I_s);
    /// `None` for the clamped fin.
    pub spindle: Option<Spindle>,
    /// Index of the pitch DOF θ \[rad\] (the last DOF); `None` for the clamped fin.
    pub pitch_dof: Option<usize>,
    /// I_h: the fin's moment of inertia about the hinge axis from the lumped mass of every
    /// node, root included, Σ (m_w (x − x_h)² + m_θy) \[kg·m²\] (without I_s; rᵀ M r =
    /// I_h + I_s for the spindle).
    pub hinge_inertia: f64,
}

/// The constraint map of module docs: (global DOF, coefficient) of component `d` of node
/// `n`, or `None` where the component is held.
#[inline]
fn dof_map(
    mesh: &Mesh,
    pitch_dof: Option<usize>,
    hinge_x: f64,
    n: usize,
    d: usize,
) -> Option<(usize, f64)> {
    if let Some(r) = mesh.free_dof(n, d) {
        return Some((r, 1.0));
    }
    let p = pitch_dof?;
    match d {
        0 => Some((p, hinge_x - mesh.x[n])),
        2 => Some((p, 1.0)),
        _ => None,
    }
}

impl StructuralModel {
    /// Assembles the plate model of a validated fin on its mount.
    pub fn new(fin: &Fin) -> Self {
        let mesh = Mesh::new(fin);
        let def = fin.definition();
        let mat = PlateMaterial {
            youngs_modulus: def.material.youngs_modulus,
            poisson_ratio: def.material.poisson_ratio,
            density: def.material.density,
        };
        let hinge_x = def.hinge.x_root;
        let spindle = fin.spindle();
        let n_plate = mesh.free_dof_count();
        let pitch_dof = spindle.map(|_| n_plate);
        let n_dof = n_plate + usize::from(spindle.is_some());
        let mut triplets =
            Vec::with_capacity(mesh.element_count() * ELEMENT_DOF * (ELEMENT_DOF + 1) / 2);
        let mut mass = vec![0.0; n_dof];
        let mut total_mass = 0.0;
        let mut hinge_inertia = 0.0;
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
                let dofs: [Option<(usize, f64)>; ELEMENT_DOF] = std::array::from_fn(|e| {
                    dof_map(&mesh, pitch_dof, hinge_x, nodes[e / NODE_DOF], e % NODE_DOF)
                });
                for a in 0..ELEMENT_DOF {
                    match a % NODE_DOF {
                        0 => {
                            total_mass += m[a];
                            hinge_inertia += m[a] * (mesh.x[nodes[a / NODE_DOF]] - hinge_x).powi(2);
                        }
                        2 => hinge_inertia += m[a],
                        _ => {}
                    }
                    let Some((ra, ca)) = dofs[a] else { continue };
                    mass[ra] += ca * ca * m[a];
                    for b in 0..ELEMENT_DOF {
                        if let Some((rb, cb)) = dofs[b] {
                            if ra >= rb {
                                triplets.push((ra, rb, ca * cb * k[(a, b)]));
                            }
                        }
                    }
                }
                let l = el.load_matrix();
                element_load.push(std::array::from_fn(|k| l[(k / 4, k % 4)]));
            }
        }
        if let (Some(p), Some(s)) = (pitch_dof, spindle) {
            mass[p] += s.spindle_inertia;
        }
        let stiffness = SymmetricMatrix::from_triplets(n_dof, &triplets);
        Self {
            mesh,
            stiffness,
            mass,
            total_mass,
            element_load,
            hinge_x,
            spindle,
            pitch_dof,
            hinge_inertia,
        }
    }

    /// Number of DOF (the pitch DOF included).
    pub fn dof_count(&self) -> usize {
        self.mass.len()
    }

    /// How component `d` (0: w, 1: θ_x, 2: θ_y) of mesh node `n` follows from the DOF
    /// vector u: `Some((r, c))` for u_(n,d) = c u\[r\], `None` where it is held at 0. Off the
    /// root `(free DOF, 1)`; on the spindle's root w → (θ, −(x − x_h)) \[m/rad\], θ_y → (θ, 1),
    /// θ_x held; on the clamped root all held.
    #[inline]
    pub fn node_dof(&self, n: usize, d: usize) -> Option<(usize, f64)> {
        dof_map(&self.mesh, self.pitch_dof, self.hinge_x, n, d)
    }

    /// Transverse displacement w \[m\] of mesh node `n` for the DOF vector `u`.
    #[inline]
    pub fn node_w(&self, n: usize, u: &[f64]) -> f64 {
        self.node_dof(n, 0).map_or(0.0, |(r, c)| c * u[r])
    }

    /// Consistent nodal forces of a nodal transverse pressure field `dp` \[Pa\] (one value
    /// per mesh node, bilinear on elements), added into `forces` (length
    /// [`Self::dof_count`]): f_w = ∫ Nᵀ Δp dA \[N\] on the free w DOF and, for the spindle,
    /// the root nodes' share into the pitch DOF through w = −(x − x_h) θ: f_θ =
    /// −Σ_root (x − x_h) f_w,root \[N·m\], the hinge moment (nose up) of that share.
    /// Allocation-free.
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
                    if let Some((r, c)) = self.node_dof(nodes[a], 0) {
                        forces[r] += c
                            * (l[4 * a] * p[0]
                                + l[4 * a + 1] * p[1]
                                + l[4 * a + 2] * p[2]
                                + l[4 * a + 3] * p[3]);
                    }
                }
            }
        }
    }

    /// The rigid pitch of the whole fin about the hinge axis by θ = 1 rad (w = −(x − x_h),
    /// θ_y = 1, θ_x = 0 at every node, θ = 1): the in-gap zero-energy shape and the static
    /// shape of a unit hinge rotation. `None` for the clamped fin.
    pub fn rigid_pitch(&self) -> Option<Vec<f64>> {
        let p = self.pitch_dof?;
        let mesh = &self.mesh;
        let mut r = vec![0.0; self.dof_count()];
        for n in (mesh.n_c + 1)..mesh.node_count() {
            let base = NODE_DOF * (n - mesh.n_c - 1);
            r[base] = self.hinge_x - mesh.x[n];
            r[base + 2] = 1.0;
        }
        r[p] = 1.0;
        Some(r)
    }

    /// Stiffness in the contact state, K_contact = K + k_θ e_θ e_θᵀ (positive definite); the
    /// clamped fin's K itself.
    pub fn contact_stiffness(&self) -> Cow<'_, SymmetricMatrix> {
        match (self.pitch_dof, self.spindle) {
            (Some(p), Some(s)) => {
                let mut d = vec![0.0; self.dof_count()];
                d[p] = s.hinge_stiffness;
                Cow::Owned(self.stiffness.plus_diagonal(&d))
            }
            _ => Cow::Borrowed(&self.stiffness),
        }
    }
}

impl Mesh {
    /// Number of DOF of the nodes off the root: three per node (the spindle's pitch DOF
    /// comes after them).
    pub fn free_dof_count(&self) -> usize {
        NODE_DOF * (self.node_count() - (self.n_c + 1))
    }

    /// DOF index of component `d` (0: w, 1: θ_x, 2: θ_y) of node `n` off the root; `None`
    /// on the root (held, or following the spindle's pitch: [`StructuralModel::node_dof`]).
    #[inline]
    pub fn free_dof(&self, n: usize, d: usize) -> Option<usize> {
        let root = self.n_c + 1;
        (n >= root).then(|| NODE_DOF * (n - root) + d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::fin::{FinDefinition, MountKind};
    use crate::structure::sparse::SpdFactor;

    /// A fin definition on the spindle: k_θ \[N·m/rad\], I_s \[kg·m²\].
    fn on_spindle(
        mut def: FinDefinition,
        hinge_stiffness: f64,
        spindle_inertia: f64,
    ) -> FinDefinition {
        def.mount.kind = MountKind::Spindle;
        def.mount.hinge_stiffness = Some(hinge_stiffness);
        def.mount.spindle_inertia = Some(spindle_inertia);
        def
    }

    fn coarse() -> FinDefinition {
        let mut def = FinDefinition::default();
        def.mesh.chordwise = 6;
        def.mesh.spanwise = 4;
        def.hinge.x_root = 0.04;
        def
    }

    /// Reference: the clamped assembly as it was before the constraint map (free DOF only,
    /// no coefficients). The clamped model must equal it bitwise.
    #[test]
    fn clamped_assembly_is_bitwise_the_plain_clamp() {
        let fin = Fin::default();
        let model = StructuralModel::new(&fin);
        let mesh = Mesh::new(&fin);
        let d = fin.definition();
        let mat = PlateMaterial {
            youngs_modulus: d.material.youngs_modulus,
            poisson_ratio: d.material.poisson_ratio,
            density: d.material.density,
        };
        let n = mesh.free_dof_count();
        let mut triplets = Vec::new();
        let mut mass = vec![0.0; n];
        for j in 0..mesh.n_s {
            for i in 0..mesh.n_c {
                let nodes = mesh.element_nodes(i, j);
                let el = PlateElement {
                    x: nodes.map(|n| mesh.x[n]),
                    y: nodes.map(|n| mesh.y[n]),
                    t: nodes.map(|n| mesh.thickness[n]),
                };
                let (k, m) = (el.stiffness(&mat), el.lumped_mass(&mat));
                let dofs: [Option<usize>; ELEMENT_DOF] =
                    std::array::from_fn(|e| mesh.free_dof(nodes[e / NODE_DOF], e % NODE_DOF));
                for a in 0..ELEMENT_DOF {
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
            }
        }
        let k = SymmetricMatrix::from_triplets(n, &triplets);
        assert_eq!(model.pitch_dof, None);
        assert_eq!(model.dof_count(), n);
        assert!(mass
            .iter()
            .zip(&model.mass)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
        let mut entries = 0;
        model.stiffness.for_each_lower(|r, c, v| {
            entries += 1;
            assert_eq!(v.to_bits(), k.get(r, c).to_bits(), "K[{r}, {c}]");
        });
        assert_eq!(entries, k.nnz());
    }

    /// The spindle adds θ last and leaves the off-root DOF and their mass exactly those of
    /// the clamped fin, and their stiffness up to the summation order of the duplicate
    /// entries (a few ulp of the diagonal scale √(K_rr K_cc)): the rib only adds the θ row
    /// and column.
    #[test]
    fn spindle_adds_pitch_last_and_keeps_the_plate_dof() {
        let clamped = StructuralModel::new(&Fin::new(coarse()).unwrap());
        let spindle = StructuralModel::new(&Fin::new(on_spindle(coarse(), 500.0, 0.0)).unwrap());
        let n = clamped.dof_count();
        assert_eq!(spindle.dof_count(), n + 1);
        assert_eq!(spindle.pitch_dof, Some(n));
        for r in 0..n {
            assert_eq!(spindle.mass[r].to_bits(), clamped.mass[r].to_bits());
            for c in 0..=r {
                let (a, b) = (spindle.stiffness.get(r, c), clamped.stiffness.get(r, c));
                let scale = (clamped.stiffness.get(r, r) * clamped.stiffness.get(c, c)).sqrt();
                assert!(
                    (a - b).abs() <= 8.0 * f64::EPSILON * scale,
                    "K[{r}, {c}]: {a} vs {b}"
                );
            }
        }
        let mesh = &spindle.mesh;
        let root_node = mesh.node(2, 0);
        let x = mesh.x[root_node];
        assert_eq!(spindle.node_dof(root_node, 0), Some((n, 0.04 - x)));
        assert_eq!(spindle.node_dof(root_node, 1), None);
        assert_eq!(spindle.node_dof(root_node, 2), Some((n, 1.0)));
        assert_eq!(clamped.node_dof(root_node, 0), None);
        let off = mesh.node(3, 2);
        assert_eq!(
            spindle.node_dof(off, 1),
            mesh.free_dof(off, 1).map(|r| (r, 1.0))
        );
        let mut u = vec![0.0; n + 1];
        u[n] = 0.01;
        assert_eq!(spindle.node_w(root_node, &u), -0.01 * (x - 0.04));
    }

    /// The rigid pitch strains nothing (K r = 0 to rounding, against the largest K r
    /// term), and the actuator spring carries it: K_contact r = k_θ e_θ. K_contact is
    /// positive definite.
    #[test]
    fn rigid_pitch_is_the_in_gap_zero_energy_mode() {
        let k_theta = 500.0;
        let model = StructuralModel::new(&Fin::new(on_spindle(coarse(), k_theta, 0.0)).unwrap());
        let r = model.rigid_pitch().unwrap();
        let p = model.pitch_dof.unwrap();
        let mut f = vec![0.0; r.len()];
        model.stiffness.mul_vec(&r, &mut f);
        let scale = (0..r.len())
            .map(|i| model.stiffness.get(i, i) * r[i].abs())
            .fold(0.0, f64::max);
        let worst = f.iter().fold(0.0f64, |m, v| m.max(v.abs())) / scale;
        eprintln!("rigid pitch: max |K r| / max |K_ii r_i| = {worst:.1e}");
        assert!(worst < 1e-12, "{worst}");
        let kc = model.contact_stiffness();
        kc.mul_vec(&r, &mut f);
        assert!((f[p] - k_theta).abs() < 1e-9 * k_theta, "{}", f[p]);
        assert!(SpdFactor::new(&kc).is_ok());
        assert_eq!(
            StructuralModel::new(&Fin::new(coarse()).unwrap()).rigid_pitch(),
            None
        );
    }

    /// Mass bookkeeping on the spindle: the total mass is the clamped fin's; M_θθ equals
    /// Σ_root (m_w (x − x_h)² + m_θy) + I_s summed from the element lumped masses of the
    /// root row; rᵀ M r = I_h + I_s.
    #[test]
    fn spindle_mass_bookkeeping() {
        let i_s = 2e-4;
        let def = on_spindle(FinDefinition::default(), 800.0, i_s);
        let fin = Fin::new(def).unwrap();
        let model = StructuralModel::new(&fin);
        let clamped = StructuralModel::new(&Fin::default());
        assert_eq!(model.total_mass.to_bits(), clamped.total_mass.to_bits());
        let mesh = &model.mesh;
        let mat = PlateMaterial {
            youngs_modulus: def.material.youngs_modulus,
            poisson_ratio: def.material.poisson_ratio,
            density: def.material.density,
        };
        let mut m_root = i_s;
        for i in 0..mesh.n_c {
            let nodes = mesh.element_nodes(i, 0);
            let el = PlateElement {
                x: nodes.map(|n| mesh.x[n]),
                y: nodes.map(|n| mesh.y[n]),
                t: nodes.map(|n| mesh.thickness[n]),
            };
            let m = el.lumped_mass(&mat);
            for a in 0..2 {
                let x = mesh.x[nodes[a]] - def.hinge.x_root;
                m_root += m[3 * a] * x * x + m[3 * a + 2];
            }
        }
        let p = model.pitch_dof.unwrap();
        eprintln!(
            "M_thth = {:.6e} kg m^2 (root rib {:.6e} + I_s {i_s:.1e}); I_h = {:.6e}",
            model.mass[p],
            model.mass[p] - i_s,
            model.hinge_inertia
        );
        assert!((model.mass[p] - m_root).abs() < 1e-14 * m_root);
        let r = model.rigid_pitch().unwrap();
        let rmr: f64 = r.iter().zip(&model.mass).map(|(r, m)| r * r * m).sum();
        let expect = model.hinge_inertia + i_s;
        assert!((rmr - expect).abs() < 1e-13 * expect, "{rmr} vs {expect}");
    }

    /// I_h of the lumped mass against the closed form of [`Fin::hinge_inertia`] (ATM
    /// planform, hinge at 40 % root chord): lumping errs by O(h²) (the node masses sit at
    /// the nodes, Σ m_a (x_a − x_h)² ≥ ∫ ρ t (x − x_h)² dA), so the error falls by ~4 per
    /// mesh doubling.
    #[test]
    fn hinge_inertia_converges_to_the_closed_form() {
        let mut errors = Vec::new();
        for (nc, ns) in [(10, 22), (20, 44), (40, 88)] {
            let mut def = FinDefinition::default();
            def.hinge.x_root = 0.04;
            def.mesh.chordwise = nc;
            def.mesh.spanwise = ns;
            let fin = Fin::new(def).unwrap();
            let exact = fin.hinge_inertia();
            let fe = StructuralModel::new(&fin).hinge_inertia;
            let err = (fe - exact) / exact;
            eprintln!("I_h {nc}x{ns}: FE {fe:.7e}, closed form {exact:.7e} kg m^2 ({err:+.2e})");
            errors.push(err);
        }
        assert!(errors.iter().all(|&e| e > 0.0 && e < 5e-3), "{errors:?}");
        for w in errors.windows(2) {
            let ratio = w[0] / w[1];
            assert!((3.5..4.5).contains(&ratio), "convergence ratio {ratio}");
        }
    }

    /// The consistent load on the spindle: a uniform Δp puts the root nodes' share into θ,
    /// so the rigid pitch does the virtual work of the exact hinge moment,
    /// rᵀ f = −Δp ∫ (x − x_h) dA = −Δp S (x̄ − x_h), x̄ = b tan Λ/2 + c/2 for the untapered
    /// planform (isoparametric elements interpolate x exactly); the w forces sum to the
    /// off-root share, as on the clamp.
    #[test]
    fn spindle_pressure_load_maps_the_root_share_into_pitch() {
        let def = on_spindle(FinDefinition::default(), 800.0, 0.0);
        let model = StructuralModel::new(&Fin::new(def).unwrap());
        let dp = vec![1000.0; model.mesh.node_count()];
        let mut f = vec![0.0; model.dof_count()];
        model.add_pressure_forces(&dp, &mut f);
        let r = model.rigid_pitch().unwrap();
        let work: f64 = r.iter().zip(&f).map(|(a, b)| a * b).sum();
        let x_bar = 0.22 * 30f64.to_radians().tan() / 2.0 + 0.05;
        let exact = -1000.0 * 0.022 * (x_bar - 0.05);
        eprintln!("uniform 1 kPa: r^T f = {work:.12e} N m, exact {exact:.12e}");
        assert!((work - exact).abs() < 1e-12 * exact.abs());
        let w_sum: f64 = (0..model.mesh.free_dof_count())
            .step_by(NODE_DOF)
            .map(|r| f[r])
            .sum();
        let root_share = 1000.0 * 0.022 / 44.0 / 2.0;
        assert!((w_sum - (1000.0 * 0.022 - root_share)).abs() < 1e-9);
        // The root share alone: f_θ = −Σ_root (x − x_h) f_root.
        let p = model.pitch_dof.unwrap();
        let mesh = &model.mesh;
        let root_moment: f64 = (0..mesh.n_c)
            .map(|i| {
                let l = &model.element_load[i];
                (0..2)
                    .map(|a| {
                        let fa: f64 = (0..4).map(|b| l[4 * a + b] * 1000.0).sum();
                        -(mesh.x[mesh.node(i + a, 0)] - 0.05) * fa
                    })
                    .sum::<f64>()
            })
            .sum();
        assert!(
            (f[p] - root_moment).abs() < 1e-12,
            "{} vs {root_moment}",
            f[p]
        );
    }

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
