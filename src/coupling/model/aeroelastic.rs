//! The assembled aeroelastic model of one fin: structure, normal modes and aerodynamics,
//! with the modal projection of the loads (physics.md §5).
//!
//! Modal coordinates x (u = Φ x, mass-normalised modes): the generalised aerodynamic
//! forces are Q = Φᵀ F(Φ x, Φ ẋ), only the w components of Φ carry load (forces are
//! transverse, §4.2). Built once per fin; everything per flight condition or time step
//! reuses it.

use crate::aerodynamics::dual::{Dual, Scalar};
use crate::aerodynamics::gas::free_stream::FreeStream;
use crate::aerodynamics::loads::{AeroModel, AeroSettings, AeroWorkspace, Resultants};
use crate::aerodynamics::strip::shock_expansion::OutOfEnvelope;
use crate::coupling::model::actuator::{Contact, DeadZone};
use crate::coupling::model::aerodynamic_corrections::{load_vectors, REFERENCE_MACH};
use crate::geometry::Fin;
use crate::structure::assembly::StructuralModel;
use crate::structure::modes::{ModesError, NormalModes};

/// Number of derivative directions carried per dual-number pass.
pub const DUAL_WIDTH: usize = 8;
/// The dual number used for Jacobians.
pub type D8 = Dual<DUAL_WIDTH>;

/// Fin, structure, modes and aerodynamics, built once.
#[derive(Clone, Debug)]
pub struct AeroelasticModel {
    pub fin: Fin,
    pub structure: StructuralModel,
    pub modes: NormalModes,
    pub aero: AeroModel,
    /// w-component of the mode shapes per mesh node, node-major `nodes × n` (the clamped
    /// root: 0; a spindle's root: −(x − x_h) times the mode's pitch).
    phi_w: Vec<f64>,
    /// The modal pressure weights Ψ, node-major `nodes × n` [m² per unit modal coordinate]:
    /// Q_r = Σ_b Ψ_br Δp_b, Ψ_br = Σ_a L_ab Φ_ar over the nodes a whose force reaches the
    /// modes (the off-root nodes; the root line too on a spindle), L the consistent-load
    /// weights ([`AeroModel::nodal_forces`]).
    pressure_weights: Vec<f64>,
    /// The spindle mount in modal coordinates (None: clamped root).
    pub mount: Option<ModalMount>,
}

/// The actuator of a spindle-mounted fin seen by the modal coordinates x: the pitch
/// θ = pᵀ x, and the moment M_act = −k_θ D(θ − δ) − c_θ θ̇ on it (mount.md). The modal basis
/// diagonalises the contact-state stiffness, so the actuator adds the modal force
/// −k_θ p [D(θ − δ) − θ] to −Ω² x ([`ModalMount::add_force`]), and c_θ p pᵀ to the damping.
#[derive(Clone, Debug, PartialEq)]
pub struct ModalMount {
    /// θ per unit modal coordinate, p \[rad\].
    pub pitch: Vec<f64>,
    /// The actuator's dead-zone spring.
    pub actuator: DeadZone,
    /// Hinge damping c_θ [N·m·s/rad].
    pub damping: f64,
}

impl ModalMount {
    /// The actuator's modal force beyond −Ω² x, −p [k_θ D(θ − δ) − k_θ θ], at x for the
    /// command δ \[rad\], added into `out`; with `effective` = Some(k_e) the dead zone is
    /// replaced by the linear spring k_e (the describing function): −p [k_e (θ − δ) − k_θ θ].
    /// Returns the contact state (that of the dead zone; Positive for a linear spring).
    pub fn add_force(
        &self,
        x: &[f64],
        delta: f64,
        effective: Option<f64>,
        out: &mut [f64],
    ) -> Contact {
        let theta: f64 = self.pitch.iter().zip(x).map(|(p, x)| p * x).sum();
        let e = theta - delta;
        let k = self.actuator.stiffness;
        let (moment, contact) = match effective {
            Some(k_e) => (k_e * e, Contact::Positive),
            None => (k * self.actuator.deflection(e), self.actuator.contact(e)),
        };
        let f = -(moment - k * theta);
        for (o, p) in out.iter_mut().zip(&self.pitch) {
            *o += f * p;
        }
        contact
    }

    /// The actuator moment on the fin M_act = −k_θ D(θ − δ) − c_θ θ̇ [N·m].
    pub fn moment(&self, theta: f64, rate: f64, delta: f64) -> f64 {
        -self.actuator.stiffness * self.actuator.deflection(theta - delta) - self.damping * rate
    }

    /// The modal stiffness the actuator adds to Ω² (row-major n × n) at the relative
    /// rotation e = θ − δ: 0 in contact, −k_θ p pᵀ in the gap; (k_e − k_θ) p pᵀ for the
    /// linear spring `effective` = Some(k_e).
    pub fn stiffness(&self, e: f64, effective: Option<f64>) -> Vec<f64> {
        let n = self.pitch.len();
        let k = self.actuator.stiffness;
        let scale = match effective {
            Some(k_e) => k_e - k,
            None => k * (self.actuator.slope(e) - 1.0),
        };
        let mut m = vec![0.0; n * n];
        if scale != 0.0 {
            for i in 0..n {
                for j in 0..n {
                    m[i * n + j] = scale * self.pitch[i] * self.pitch[j];
                }
            }
        }
        m
    }
}

/// Modal loads workspace for scalar type `T`.
#[derive(Clone, Debug)]
pub struct ModalWorkspace<T> {
    pub aero: AeroWorkspace<T>,
    w: Vec<T>,
    wdot: Vec<T>,
    /// Generalised aerodynamic forces Q [N·m/√kg… i.e. per unit modal coordinate].
    pub q: Vec<T>,
}

impl AeroelasticModel {
    /// Builds the structural model, its lowest `fin.modes` modes (with `fin.aero_vectors`
    /// aerodynamic static-correction vectors, [`super::aerodynamic_corrections`]) and the
    /// aerodynamic model.
    pub fn new(fin: &Fin, settings: AeroSettings) -> Result<Self, ModesError> {
        let structure = StructuralModel::new(fin);
        let mut modes = NormalModes::new(&structure, fin.definition().modes)?;
        let aero = AeroModel::new(fin, &structure, settings);
        let corrections = fin.definition().aero_vectors;
        if corrections > 0 {
            let loads = load_vectors(&structure, &modes, &aero, corrections).map_err(|_| {
                ModesError::AerodynamicCorrection {
                    mach: REFERENCE_MACH,
                }
            })?;
            modes = modes.with_load_corrections(&structure, &loads)?;
        }
        let n = modes.count();
        let mesh = &structure.mesh;
        let mut phi_w = vec![0.0; mesh.node_count() * n];
        for node in 0..mesh.node_count() {
            // off the root the free w DOF; on a spindle's root −(x − x_h) θ
            if let Some((r, c)) = structure.node_dof(node, 0) {
                for k in 0..n {
                    phi_w[node * n + k] = c * modes.shape(k)[r];
                }
            }
        }
        let root_loads = structure.spindle.is_some();
        let pressure_weights = modal_pressure_weights(&aero, &phi_w, n, mesh.n_c + 1, root_loads);
        let mount = structure.spindle.map(|s| ModalMount {
            pitch: modes.pitch.clone(),
            actuator: DeadZone {
                stiffness: s.hinge_stiffness,
                freeplay: s.freeplay,
            },
            damping: s.hinge_damping,
        });
        Ok(Self {
            fin: *fin,
            structure,
            modes,
            aero,
            phi_w,
            pressure_weights,
            mount,
        })
    }

    /// The modal structural damping C = diag(2 ζ_s ω) + c_θ p pᵀ (row-major n × n; the hinge
    /// damping of a spindle mount acts on the pitch θ = pᵀ x).
    pub fn modal_damping(&self, structural_damping: f64) -> Vec<f64> {
        let n = self.mode_count();
        let mut c = vec![0.0; n * n];
        for (i, w) in self.omega().iter().enumerate() {
            c[i * n + i] = 2.0 * structural_damping * w;
        }
        if let Some(m) = &self.mount {
            if m.damping != 0.0 {
                for i in 0..n {
                    for j in 0..n {
                        c[i * n + j] += m.damping * m.pitch[i] * m.pitch[j];
                    }
                }
            }
        }
        c
    }

    /// The fin's pitch θ = pᵀ x \[rad\] (0 for the clamped fin).
    pub fn pitch_of(&self, x: &[f64]) -> f64 {
        self.mount
            .as_ref()
            .map_or(0.0, |m| m.pitch.iter().zip(x).map(|(p, x)| p * x).sum())
    }

    /// Number of retained modes.
    pub fn mode_count(&self) -> usize {
        self.modes.count()
    }

    /// Natural circular frequencies ω_k [rad/s].
    pub fn omega(&self) -> &[f64] {
        &self.modes.omega
    }

    /// w of mode k at mesh node `node` [m per unit modal coordinate].
    pub fn mode_w(&self, node: usize, k: usize) -> f64 {
        self.phi_w[node * self.mode_count() + k]
    }

    /// A modal workspace for scalar type `T`.
    pub fn workspace<T: Scalar>(&self) -> ModalWorkspace<T> {
        let nodes = self.structure.mesh.node_count();
        ModalWorkspace {
            aero: self.aero.workspace(),
            w: vec![T::cst(0.0); nodes],
            wdot: vec![T::cst(0.0); nodes],
            q: vec![T::cst(0.0); self.mode_count()],
        }
    }

    /// Generalised aerodynamic forces Q(x, ẋ) into `ws.q`; returns the resultants.
    /// Allocation-free.
    pub fn modal_loads<T: Scalar>(
        &self,
        fs: &FreeStream,
        x: &[T],
        xdot: &[T],
        ws: &mut ModalWorkspace<T>,
    ) -> Result<Resultants<T>, OutOfEnvelope> {
        let n = self.mode_count();
        for (node, (w, wd)) in ws.w.iter_mut().zip(ws.wdot.iter_mut()).enumerate() {
            let phi = &self.phi_w[node * n..(node + 1) * n];
            let mut a = T::cst(0.0);
            let mut b = T::cst(0.0);
            for k in 0..n {
                a = a + x[k] * phi[k];
                b = b + xdot[k] * phi[k];
            }
            *w = a;
            *wd = b;
        }
        let r = self.aero.evaluate(fs, &ws.w, &ws.wdot, &mut ws.aero)?;
        let nc1 = self.structure.mesh.n_c + 1;
        ws.q.iter_mut().for_each(|q| *q = T::cst(0.0));
        for (i, f) in ws.aero.forces.iter().enumerate() {
            let phi = &self.phi_w[(i + nc1) * n..(i + nc1 + 1) * n];
            for (q, p) in ws.q.iter_mut().zip(phi) {
                *q = *q + *f * *p;
            }
        }
        if self.mount.is_some() {
            // the root line moves with the spindle's pitch
            for (i, f) in ws.aero.root_forces.iter().enumerate() {
                let phi = &self.phi_w[i * n..(i + 1) * n];
                for (q, p) in ws.q.iter_mut().zip(phi) {
                    *q = *q + *f * *p;
                }
            }
        }
        Ok(r)
    }

    /// Exact Jacobians of Q at (x, ẋ): `k_aero[r·n + c] = ∂Q_r/∂x_c` and
    /// `c_aero[r·n + c] = ∂Q_r/∂ẋ_c` (row-major n × n), from forward-mode dual numbers in
    /// passes of [`DUAL_WIDTH`] directions. Also returns Q and the resultants at the point.
    #[allow(clippy::too_many_arguments)]
    pub fn jacobians(
        &self,
        fs: &FreeStream,
        x: &[f64],
        xdot: &[f64],
        ws: &mut ModalWorkspace<D8>,
        with_damping: bool,
        k_aero: &mut [f64],
        c_aero: &mut [f64],
    ) -> Result<(Vec<f64>, Resultants<f64>), OutOfEnvelope> {
        let n = self.mode_count();
        let directions = if with_damping { 2 * n } else { n };
        let mut q0 = vec![0.0; n];
        let mut r0 = None;
        let mut xd = vec![D8::constant(0.0); n];
        let mut xdd = vec![D8::constant(0.0); n];
        for start in (0..directions).step_by(DUAL_WIDTH) {
            for k in 0..n {
                xd[k] = D8::constant(x[k]);
                xdd[k] = D8::constant(xdot[k]);
            }
            for slot in 0..DUAL_WIDTH {
                let dir = start + slot;
                if dir < n {
                    xd[dir].eps[slot] = 1.0;
                } else if dir < directions {
                    xdd[dir - n].eps[slot] = 1.0;
                }
            }
            let r = self.modal_loads(fs, &xd, &xdd, ws)?;
            for row in 0..n {
                q0[row] = ws.q[row].re;
                for slot in 0..DUAL_WIDTH {
                    let dir = start + slot;
                    if dir < n {
                        k_aero[row * n + dir] = ws.q[row].eps[slot];
                    } else if dir < directions {
                        c_aero[row * n + dir - n] = ws.q[row].eps[slot];
                    }
                }
            }
            r0 = Some(Resultants {
                normal_force: r.normal_force.re,
                axial_force: r.axial_force.re,
                pitching_moment: r.pitching_moment.re,
                hinge_moment: r.hinge_moment.re,
            });
        }
        if !with_damping {
            c_aero.iter_mut().for_each(|c| *c = 0.0);
        }
        Ok((q0, r0.expect("at least one direction")))
    }

    /// The exact damping Jacobian `c_aero[r·n + c] = ∂Q_r/∂ẋ_c` at (x, ẋ) (row-major n × n)
    /// from one pass with a single dual direction.
    ///
    /// Piston theory is local (physics.md §4.2; Ashley & Zartarian 1956): the gauge pressure
    /// of a surface point depends on the steady shock-expansion state there and on its own
    /// normal velocity, so the net pressure of node b depends on ẇ_b alone and
    /// ∂Δp_b/∂ẇ_a = d_b δ_ab. Seeding every ẇ_b with the same direction ε therefore yields all
    /// d_b at once, and with ẇ = Φ ẋ
    ///
    /// ∂Q_r/∂ẋ_c = Σ_b Ψ_br d_b Φ_bc,
    ///
    /// Ψ the modal pressure weights. Equal to the velocity columns of
    /// [`AeroelasticModel::jacobians`] to round-off, at 0.6 of one of its
    /// [`DUAL_WIDTH`]-direction passes (callgrind of `aerofin flutter --aerodynamics strip`:
    /// 2.3e6 against 4.0e6 instructions; the shock-expansion march still carries the unused
    /// dual part). Allocation-free.
    pub fn damping_jacobian(
        &self,
        fs: &FreeStream,
        x: &[f64],
        xdot: &[f64],
        ws: &mut ModalWorkspace<Dual<1>>,
        c_aero: &mut [f64],
    ) -> Result<(), OutOfEnvelope> {
        let n = self.mode_count();
        for (node, (w, wd)) in ws.w.iter_mut().zip(ws.wdot.iter_mut()).enumerate() {
            let phi = &self.phi_w[node * n..(node + 1) * n];
            let (mut a, mut b) = (0.0, 0.0);
            for k in 0..n {
                a += x[k] * phi[k];
                b += xdot[k] * phi[k];
            }
            *w = Dual::constant(a);
            *wd = Dual::new(b, [1.0]);
        }
        self.aero.evaluate(fs, &ws.w, &ws.wdot, &mut ws.aero)?;
        c_aero.iter_mut().for_each(|c| *c = 0.0);
        for (node, dp) in ws.aero.dp.iter().enumerate() {
            let d = dp.eps[0];
            if d == 0.0 {
                continue;
            }
            let psi = &self.pressure_weights[node * n..(node + 1) * n];
            let phi = &self.phi_w[node * n..(node + 1) * n];
            for (row, &p) in c_aero.chunks_exact_mut(n).zip(psi) {
                let s = p * d;
                for (c, &f) in row.iter_mut().zip(phi) {
                    *c += s * f;
                }
            }
        }
        Ok(())
    }

    /// Displacement w \[m\] at the tip (leading edge, mid-chord, trailing edge) and the tip
    /// twist [rad, nose up] for modal coordinates x. Mid-chord is interpolated linearly
    /// between the two tip nodes around it.
    pub fn tip_response(&self, x: &[f64]) -> TipResponse {
        let mesh = &self.structure.mesh;
        let n = self.mode_count();
        let w_at = |node: usize| -> f64 { (0..n).map(|k| self.phi_w[node * n + k] * x[k]).sum() };
        let le = mesh.node(0, mesh.n_s);
        let te = mesh.node(mesh.n_c, mesh.n_s);
        let (a, b, wb) = mesh.tip_mid_chord();
        let (w_le, w_te) = (w_at(le), w_at(te));
        let chord = mesh.x[te] - mesh.x[le];
        TipResponse {
            mid_chord: (1.0 - wb) * w_at(a) + wb * w_at(b),
            leading_edge: w_le,
            trailing_edge: w_te,
            // Nose up: leading edge up relative to trailing edge.
            twist: ((w_le - w_te) / chord).atan(),
        }
    }
}

/// The modal pressure weights Ψ (node-major `nodes × n`) of the mode shapes `phi_w`:
/// column r is the consistent-load gather of Φ_r over the nodes whose force reaches the modes
/// (the root line only with `root_loads`, a spindle), Ψ_br = Σ_a L_ba Φ_ar
/// ([`AeroModel::nodal_forces`], L symmetric).
fn modal_pressure_weights(
    aero: &AeroModel,
    phi_w: &[f64],
    n: usize,
    nc1: usize,
    root_loads: bool,
) -> Vec<f64> {
    let nodes = phi_w.len() / n.max(1);
    let mut column = vec![0.0; nodes];
    let mut forces = vec![0.0; nodes - nc1];
    let mut root = vec![0.0; nc1];
    let mut psi = vec![0.0; nodes * n];
    for r in 0..n {
        for (node, v) in column.iter_mut().enumerate() {
            let reaches = node >= nc1 || root_loads;
            *v = if reaches { phi_w[node * n + r] } else { 0.0 };
        }
        aero.nodal_forces(&column, &mut forces, &mut root);
        for (node, f) in root.iter().chain(&forces).enumerate() {
            psi[node * n + r] = *f;
        }
    }
    psi
}

/// Tip deflections \[m\] and twist \[rad\].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TipResponse {
    pub mid_chord: f64,
    pub leading_edge: f64,
    pub trailing_edge: f64,
    pub twist: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aerodynamics::gas::free_stream::FlowCondition;
    use crate::aerodynamics::strip::piston_coefficients::CoefficientSet;
    use crate::aerodynamics::strip::piston_theory::{PistonDownwash, PistonOrder};

    /// The single-direction damping Jacobian equals the velocity columns of the full
    /// dual-number Jacobians (each direction seeded on its own) at a deformed, moving state:
    /// clamped and spindle-mounted (root line loaded), every piston order, coefficient set
    /// and downwash, in compression and expansion (ẋ of both signs).
    #[test]
    fn damping_jacobian_equals_the_velocity_columns() {
        let spindle = include_str!("../../../examples/fins/atm_spindle.json");
        let mounts = [Fin::default(), Fin::from_json(spindle).unwrap()];
        let settings = [
            AeroSettings::default(),
            AeroSettings {
                piston_order: PistonOrder::First,
                coefficients: CoefficientSet::Lighthill,
                ..AeroSettings::default()
            },
            AeroSettings {
                piston_order: PistonOrder::Second,
                coefficients: CoefficientSet::ShockCorrected,
                piston_downwash: PistonDownwash::SurfaceInclination,
                ..AeroSettings::default()
            },
        ];
        for fin in mounts {
            let mut def = *fin.definition();
            def.mesh.chordwise = 10;
            def.mesh.spanwise = 22;
            for settings in settings {
                let model = AeroelasticModel::new(&Fin::new(def).unwrap(), settings).unwrap();
                let n = model.mode_count();
                let fs = FreeStream::new(FlowCondition {
                    mach: 2.51,
                    dynamic_pressure: 80e3,
                    alpha: 1.5f64.to_radians(),
                    static_temperature: None,
                })
                .unwrap();
                // a deformed, moving fin: ~1 mm at the tip, modal rates of both signs
                let x: Vec<f64> = (0..n).map(|k| 2e-3 / (1.0 + k as f64)).collect();
                let xdot: Vec<f64> = (0..n)
                    .map(|k| if k % 2 == 0 { 0.4 } else { -0.7 })
                    .collect();
                let (mut k8, mut c8) = (vec![0.0; n * n], vec![0.0; n * n]);
                model
                    .jacobians(
                        &fs,
                        &x,
                        &xdot,
                        &mut model.workspace::<D8>(),
                        true,
                        &mut k8,
                        &mut c8,
                    )
                    .unwrap();
                let mut c1 = vec![f64::NAN; n * n];
                model
                    .damping_jacobian(&fs, &x, &xdot, &mut model.workspace(), &mut c1)
                    .unwrap();
                let norm = c8.iter().map(|v| v.abs()).fold(0.0, f64::max);
                let diff = c8
                    .iter()
                    .zip(&c1)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                let mount = model.mount.is_some();
                assert!(norm > 0.0);
                assert!(
                    diff <= 1e-12 * norm,
                    "spindle {mount}, {settings:?}: {diff:e} of {norm:e}"
                );
            }
        }
    }
}
