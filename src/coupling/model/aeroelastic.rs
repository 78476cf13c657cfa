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

/// Tip deflections \[m\] and twist \[rad\].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct TipResponse {
    pub mid_chord: f64,
    pub leading_edge: f64,
    pub trailing_edge: f64,
    pub twist: f64,
}
