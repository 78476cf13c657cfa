//! Aerodynamic static-correction vectors: the part of the fin's response to the
//! aerodynamic loads that a truncated set of normal modes leaves out (fin key
//! `aero_vectors`, docs/fin-format.md; the study in docs/validation.md, "Modal truncation").
//!
//! The loads of a mode φ_k in motion are, to first order, f = (∂F/∂w) φ_k x_k +
//! (∂F/∂ẇ) φ_k ẋ_k (SE/LPT, physics.md §4: a pressure nearly proportional to the local
//! slope and to the plunge velocity). The modes far above the flutter frequency respond to
//! them quasi-statically, with the static deformation K⁻¹ f less its part in the retained
//! modes (the mode-acceleration argument; Bathe, *Finite Element Procedures*, 2nd ed.,
//! §9.3.3; Karpel, "Reduced-order aeroelastic models via dynamic residualization",
//! J. Aircraft 27(5), 1990; MSC NASTRAN's residual vectors). On the thin ATM plate that
//! part is chordwise camber at 1–3 kHz: without it six modes are aerodynamically too stiff
//! and put q_F 2.3–3.5 % high. The vectors here are the static responses to
//!
//! b_{2k} = (∂F/∂w) φ_k,  b_{2k+1} = (∂F/∂ẇ) φ_k,  k = 0, 1, …
//!
//! (nodal transverse forces per unit modal displacement and velocity, exact derivatives by
//! dual numbers) at one reference condition, [`REFERENCE_MACH`] at α = 0: a Ritz space, not
//! a load, so one condition serves every flight condition (on the ATM fin the flutter q
//! moves by < 0.02 % with strips and < 0.5 % with the correction for references from M 1.3
//! to 4). [`crate::structure::modes::NormalModes::with_load_corrections`] appends them.

use crate::aerodynamics::dual::Dual;
use crate::aerodynamics::gas::free_stream::{FlowCondition, FreeStream};
use crate::aerodynamics::loads::AeroModel;
use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use crate::structure::assembly::StructuralModel;
use crate::structure::modes::NormalModes;

/// Free-stream Mach number of the reference condition.
pub const REFERENCE_MACH: f64 = 2.5;
/// Dynamic pressure of the reference condition \[Pa\] (the vectors are normalised: any
/// positive value gives the same ones).
pub const REFERENCE_DYNAMIC_PRESSURE: f64 = 50e3;

/// The reference condition: [`REFERENCE_MACH`], [`REFERENCE_DYNAMIC_PRESSURE`], α = 0, the
/// standard atmosphere.
pub fn reference_free_stream() -> FreeStream {
    FreeStream::new(FlowCondition {
        mach: REFERENCE_MACH,
        dynamic_pressure: REFERENCE_DYNAMIC_PRESSURE,
        alpha: 0.0,
        static_temperature: None,
    })
    .expect("the reference condition is a valid flight condition")
}

/// Directions of one dual-number pass.
const WIDTH: usize = 8;

/// The loads b_0 … b_{count−1} of the module documentation on the structural DOF
/// (column-major, `structure.dof_count()` rows), for the lowest `count.div_ceil(2)` modes
/// of `modes`. An error where the reference condition is outside the shock-expansion
/// envelope of the undeformed fin (a detached leading-edge shock).
pub fn load_vectors(
    structure: &StructuralModel,
    modes: &NormalModes,
    aero: &AeroModel,
    count: usize,
) -> Result<Vec<f64>, OutOfEnvelope> {
    let fs = reference_free_stream();
    let mesh = &structure.mesh;
    let nodes = mesh.node_count();
    let nc1 = mesh.n_c + 1;
    let dof = structure.dof_count();
    // the transverse displacement of every node per unit coordinate of mode k
    let shape = |k: usize, node: usize| {
        structure
            .node_dof(node, 0)
            .map_or(0.0, |(r, c)| c * modes.shape(k)[r])
    };
    let mut ws = aero.workspace::<Dual<WIDTH>>();
    let mut w = vec![Dual::<WIDTH>::constant(0.0); nodes];
    let mut wdot = w.clone();
    let mut loads = vec![0.0; dof * count];
    for start in (0..count).step_by(WIDTH) {
        for node in 0..nodes {
            let (mut d, mut v) = ([0.0; WIDTH], [0.0; WIDTH]);
            for slot in 0..WIDTH.min(count - start) {
                let j = start + slot;
                let target = if j % 2 == 0 { &mut d } else { &mut v };
                target[slot] = shape(j / 2, node);
            }
            w[node] = Dual::new(0.0, d);
            wdot[node] = Dual::new(0.0, v);
        }
        aero.evaluate(&fs, &w, &wdot, &mut ws)?;
        for node in 0..nodes {
            let Some((r, c)) = structure.node_dof(node, 0) else {
                continue;
            };
            let force = if node >= nc1 {
                ws.forces[node - nc1]
            } else {
                ws.root_forces[node]
            };
            for slot in 0..WIDTH.min(count - start) {
                loads[(start + slot) * dof + r] += c * force.eps[slot];
            }
        }
    }
    Ok(loads)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aerodynamics::loads::AeroSettings;
    use crate::geometry::fin::{FinDefinition, MeshDensity};
    use crate::geometry::Fin;

    /// The displacement load of a mode is the exact derivative of the nodal forces:
    /// against central differences of the f64 loads, and odd in the mode (the symmetric
    /// section at α = 0 carries no load undeformed).
    #[test]
    fn loads_are_the_derivatives_of_the_nodal_forces() {
        let fin = Fin::new(FinDefinition {
            mesh: MeshDensity {
                chordwise: 10,
                spanwise: 12,
            },
            ..FinDefinition::default()
        })
        .unwrap();
        let structure = StructuralModel::new(&fin);
        let modes = NormalModes::new(&structure, 3).unwrap();
        let aero = AeroModel::new(&fin, &structure, AeroSettings::default());
        let loads = load_vectors(&structure, &modes, &aero, 4).unwrap();
        let dof = structure.dof_count();
        let fs = reference_free_stream();
        let nodes = structure.mesh.node_count();
        let nc1 = structure.mesh.n_c + 1;
        let mut ws = aero.workspace::<f64>();
        for j in 0..4 {
            let k = j / 2;
            let h = 1e-6;
            let mut f = [vec![0.0; dof], vec![0.0; dof]];
            for (side, sign) in [1.0, -1.0].into_iter().enumerate() {
                let shape: Vec<f64> = (0..nodes)
                    .map(|node| {
                        structure
                            .node_dof(node, 0)
                            .map_or(0.0, |(r, c)| sign * h * c * modes.shape(k)[r])
                    })
                    .collect();
                let zero = vec![0.0; nodes];
                let (w, wdot) = if j % 2 == 0 {
                    (&shape, &zero)
                } else {
                    (&zero, &shape)
                };
                aero.evaluate(&fs, w, wdot, &mut ws).unwrap();
                for node in nc1..nodes {
                    if let Some((r, c)) = structure.node_dof(node, 0) {
                        f[side][r] += c * ws.forces[node - nc1];
                    }
                }
            }
            let exact = &loads[j * dof..(j + 1) * dof];
            let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(scale > 0.0, "vector {j}");
            for r in 0..dof {
                let cd = (f[0][r] - f[1][r]) / (2.0 * h);
                assert!((cd - exact[r]).abs() <= 1e-6 * scale, "vector {j}, DOF {r}");
            }
        }
    }
}
