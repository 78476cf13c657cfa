//! Aerodynamic loads of the deformed, moving fin: SE/LPT surface pressures, consistent
//! nodal forces and resultant coefficients (physics.md §4.2–4.4; the dissertation §4.3.3).
//!
//! For each streamwise node line (strip) and each surface, z = w ± t/2 is marched by
//! [`super::strip::shock_expansion`] from its segment slopes σ_k = dz/dx. Segment values go to
//! nodes by averaging the two adjacent segments (end nodes take their one segment), giving
//! a continuous nodal field of the SE pressure, Mach number, temperature and surface angle
//! φ; the LPT increment ([`super::strip::piston_theory`]) is added at each node from the node's
//! normal velocity. The net transverse pressure Δp = P_lower − P_upper, bilinear on the
//! elements, gives the consistent forces f_a = ∫ N_a Δp dA on the w DOF (transverse only,
//! §4.2).
//!
//! The nodal angle is the average of the two segment angles, (φ_a + φ_b)/2 = φ_a + δ/2 with
//! the turn δ = φ_b − φ_a, used through its tangent without evaluating the angles:
//! tan(φ_a + δ/2) = (σ_a + t)/(1 − σ_a t), t = tan(δ/2) = τ/(1 + √(1 + τ²)) from the turn's
//! tangent τ = (σ_b − σ_a)/(1 + σ_a σ_b) that the march forms anyway (a series in τ for small
//! turns); for larger turns tan((φ_a + φ_b)/2) = (sin φ_a + sin φ_b)/(cos φ_a + cos φ_b)
//! = (σ_a ρ_b + σ_b ρ_a)/(ρ_a + ρ_b), ρ = √(1 + σ²).
//! The LPT downwash of a node is w0 = V_SE tan δ_s with δ_s = φ − α (upper) or α − φ (lower),
//! tan(φ − α) = (tan φ − tan α)/(1 + tan φ tan α); in piston Mach numbers u0 = w0/a_SE =
//! M_SE tan δ_s and u1 = w1/a_SE, a_SE = a∞ √(T_SE/T∞).
//!
//! Resultants integrate the gauge pressure (p − p∞) of both surfaces with their inclination,
//! chordwise exactly for the piecewise-linear nodal field on each strip, spanwise by the
//! trapezoidal rule over the node lines: F_z = ∫ (p_l − p_u) dA, F_x = ∫ (p_u z_u' − p_l z_l') dA,
//! M_y = ∫ (z dF_x − x dF_z) (moment about the root leading edge, positive nose up) and the
//! hinge moment about x = x_h, M_h = ∫ (z dF_x − (x − x_h) dF_z) = M_y + x_h F_z. On the
//! untapered grid (parallelogram elements) ∫ p dx along a node line is linear in y between
//! lines, so F_z is exact (it equals ∫ Δp dA of the bilinear field); x p, p z' are quadratic
//! in y between swept lines, so M_y and F_x carry an O(Δy²) error where the loads vary
//! along the span (none on the rigid untapered wing, whose strips are identical).
//!
//! Everything is generic over [`Scalar`], so the exact derivatives of every output with
//! respect to the structural state come from forward-mode dual numbers.
//!
//! Cost (ATM 20 × 44): per segment a turn relation (rational, no transcendental function
//! for the small turns of the flat; see [`super::strip::shock_expansion::turn_from_tangents`]),
//! per node two √ and one division; the marches of two strips (four surfaces) are
//! interleaved; no allocation. See `benches/aero.rs`.

use super::dual::Scalar;
use super::gas::free_stream::{FreeStream, GAMMA};
use super::strip::piston_coefficients::CoefficientSet;
use super::strip::piston_theory::{piston_increment_prepared, PistonOrder};
use super::strip::shock_expansion::{
    march_chains, EnvelopeLimit, OutOfEnvelope, SegmentFlow, Surface, MAX_CHAINS,
};
use crate::geometry::Fin;
use crate::structure::assembly::StructuralModel;

/// Aerodynamic method settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct AeroSettings {
    /// Order of the piston-theory increment (default third).
    pub piston_order: PistonOrder,
    /// Piston-theory coefficient set (default Donovan / Van Dyke).
    pub coefficients: CoefficientSet,
}

/// Integration weights of one segment (between chordwise nodes k and k + 1) of one strip,
/// including the strip's spanwise trapezoidal width b_j \[m\].
#[derive(Clone, Copy, Debug, PartialEq)]
struct SegmentWeights {
    /// 1/Δx [1/m].
    inv_dx: f64,
    /// b_j Δx/2 [m²]: ∫ p dA = (p0 + p1) · this.
    half_area: f64,
    /// b_j Δx (2x0 + x1)/6 and b_j Δx (x0 + 2x1)/6 [m³]: ∫ x p dA = p0 · x0w + p1 · x1w.
    x0w: f64,
    x1w: f64,
    /// b_j/6 [m]: ∫ z p dz over the segment, times b_j, = (p0(2z0+z1) + p1(z0+2z1)) Δz · this.
    sixth_width: f64,
}

/// The aerodynamic model of a fin: its grid and reference quantities.
#[derive(Clone, Debug)]
pub struct AeroModel {
    n_c: usize,
    n_s: usize,
    /// Node thickness \[m\] (mesh order).
    thickness: Vec<f64>,
    /// Per strip and segment (strip-major), the integration weights.
    segments: Vec<SegmentWeights>,
    /// Per element, ∫ N_a N_b dA (row-major 4 × 4) \[m²\].
    element_load: Vec<[f64; 16]>,
    /// Reference area S_ref \[m²\] and length c̄ \[m\].
    pub reference_area: f64,
    pub reference_length: f64,
    /// Hinge-line position x_h \[m\].
    pub hinge_x: f64,
    pub settings: AeroSettings,
}

/// Force and moment resultants [N, N·m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resultants<T> {
    /// Normal force along +z \[N\].
    pub normal_force: T,
    /// Axial force along +x \[N\].
    pub axial_force: T,
    /// Pitching moment about the root leading edge, nose up [N·m].
    pub pitching_moment: T,
    /// Hinge moment about x = x_h, nose up [N·m].
    pub hinge_moment: T,
}

/// Force and moment coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    pub cn: f64,
    pub ca: f64,
    pub cm: f64,
    pub cl: f64,
    pub cd: f64,
    pub ch: f64,
}

/// Scratch space of one load evaluation, allocated once per scalar type.
#[derive(Clone, Debug)]
pub struct AeroWorkspace<T> {
    /// Per march chain (a surface of a strip; [`MAX_CHAINS`] at once): the node heights
    /// z \[m\], the segment slopes σ = dz/dx \[1\], the tangents of the turns at the nodes
    /// \[1\] and the segment flows.
    z: Vec<T>,
    slope: Vec<T>,
    turn: Vec<T>,
    flow: Vec<SegmentFlow<T>>,
    /// Net transverse pressure Δp at each node \[Pa\].
    pub dp: Vec<T>,
    /// Transverse force on the w DOF of each off-root node \[N\] (node − n_c − 1).
    pub forces: Vec<T>,
}

/// tan((φ_a + φ_b)/2) as num/den from the slopes σ = tan φ of two adjacent segments and the
/// tangent τ = tan(φ_b − φ_a) of the turn between them (module docs):
/// tan(φ_a + δ/2) = (σ_a + t)/(1 − σ_a t), t = tan(δ/2) = τ/(1 + √(1 + τ²)), by its series
/// t = τ/2 − τ³/8 + τ⁵/16 − 5τ⁷/128 (remainder 7τ⁹/256) for |τ| ≤ 1e−3; otherwise (and
/// for turns of 90° or more, τ = NaN) (σ_a ρ_b + σ_b ρ_a)/(ρ_a + ρ_b), ρ = √(1 + σ²).
#[inline]
fn mean_angle_tangent<T: Scalar>(sa: T, sb: T, tau: T) -> (T, T) {
    let x = tau.re();
    if x.abs() <= 1e-3 {
        let x2 = x * x;
        let t = tau.chain(
            x * (0.5 - x2 * (0.125 - x2 * (0.0625 - x2 * (5.0 / 128.0)))),
            0.5 - x2 * (0.375 - x2 * (0.3125 - x2 * (35.0 / 128.0))),
        );
        (sa + t, T::cst(1.0) - sa * t)
    } else {
        let (ra, rb) = ((sa * sa + 1.0).sqrt(), (sb * sb + 1.0).sqrt());
        (sa * rb + sb * ra, ra + rb)
    }
}

impl AeroModel {
    /// The aerodynamic model on the structural grid.
    pub fn new(fin: &Fin, structure: &StructuralModel, settings: AeroSettings) -> Self {
        let mesh = &structure.mesh;
        let (n_c, n_s) = (mesh.n_c, mesh.n_s);
        let dy = fin.definition().planform.span / n_s as f64;
        let mut segments = Vec::with_capacity((n_s + 1) * n_c);
        for j in 0..=n_s {
            let width = if j == 0 || j == n_s { 0.5 * dy } else { dy };
            for k in 0..n_c {
                let (x0, x1) = (mesh.x[mesh.node(k, j)], mesh.x[mesh.node(k + 1, j)]);
                let dx = x1 - x0;
                segments.push(SegmentWeights {
                    inv_dx: 1.0 / dx,
                    half_area: 0.5 * width * dx,
                    x0w: width * dx * (2.0 * x0 + x1) / 6.0,
                    x1w: width * dx * (x0 + 2.0 * x1) / 6.0,
                    sixth_width: width / 6.0,
                });
            }
        }
        Self {
            n_c,
            n_s,
            thickness: mesh.thickness.clone(),
            segments,
            element_load: structure.element_load.clone(),
            reference_area: fin.planform_area(),
            reference_length: fin.mean_aerodynamic_chord(),
            hinge_x: fin.definition().hinge.x_root,
            settings,
        }
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.thickness.len()
    }

    /// A workspace for scalar type `T`.
    pub fn workspace<T: Scalar>(&self) -> AeroWorkspace<T> {
        let nodes = self.node_count();
        AeroWorkspace {
            z: vec![T::cst(0.0); MAX_CHAINS * (self.n_c + 1)],
            slope: vec![T::cst(0.0); MAX_CHAINS * self.n_c],
            turn: vec![T::cst(0.0); MAX_CHAINS * self.n_c],
            flow: vec![
                SegmentFlow {
                    mach: T::cst(1.0),
                    pressure_ratio: T::cst(1.0),
                    temperature_ratio: T::cst(1.0)
                };
                MAX_CHAINS * self.n_c
            ],
            dp: vec![T::cst(0.0); nodes],
            forces: vec![T::cst(0.0); nodes - (self.n_c + 1)],
        }
    }

    /// Loads for nodal transverse displacements `w` \[m\] and velocities `wdot` [m/s] (one
    /// per mesh node; root nodes zero). Fills `ws.dp` and `ws.forces` and returns the
    /// resultants. Allocation-free.
    pub fn evaluate<T: Scalar>(
        &self,
        fs: &FreeStream,
        w: &[T],
        wdot: &[T],
        ws: &mut AeroWorkspace<T>,
    ) -> Result<Resultants<T>, OutOfEnvelope> {
        let (nc, nc1) = (self.n_c, self.n_c + 1);
        let zero = T::cst(0.0);
        let (mut fz, mut fx, mut my) = (zero, zero, zero);
        let tan_alpha = fs.alpha.tan();
        let (p_inf, a_inf) = (fs.pressure, fs.speed_of_sound);
        let (order, set) = (self.settings.piston_order, self.settings.coefficients);
        // Strips in groups of MAX_CHAINS/2: the marches of a group's surfaces interleaved.
        let group = MAX_CHAINS / 2;
        let mut first = 0;
        while first <= self.n_s {
            let strips = first..(first + group).min(self.n_s + 1);
            first = strips.end;
            let mut chains = [(0, Surface::Upper); MAX_CHAINS];
            for (g, j) in strips.clone().enumerate() {
                chains[2 * g] = (j, Surface::Upper);
                chains[2 * g + 1] = (j, Surface::Lower);
            }
            let chains = &chains[..2 * strips.len()];
            // surface heights and slopes of each chain (z = w ± t/2)
            for (c, &(j, surface)) in chains.iter().enumerate() {
                let base = j * nc1;
                let half = match surface {
                    Surface::Upper => 0.5,
                    Surface::Lower => -0.5,
                };
                let z = &mut ws.z[c * nc1..(c + 1) * nc1];
                for ((z, &wi), &t) in z
                    .iter_mut()
                    .zip(&w[base..base + nc1])
                    .zip(&self.thickness[base..base + nc1])
                {
                    *z = wi + t * half;
                }
                let seg = &self.segments[j * nc..(j + 1) * nc];
                for k in 0..nc {
                    ws.slope[c * nc + k] = (z[k + 1] - z[k]) * seg[k].inv_dx;
                }
            }
            march_chains(
                chains,
                fs.mach,
                tan_alpha,
                nc,
                &ws.slope,
                &mut ws.flow,
                &mut ws.turn,
            )?;
            for (c, &(j, surface)) in chains.iter().enumerate() {
                // sign: +1 upper, −1 lower (dF_z = ∓p dx; Δp = p_l − p_u)
                let sign = match surface {
                    Surface::Upper => 1.0,
                    Surface::Lower => -1.0,
                };
                let base = j * nc1;
                let seg = &self.segments[j * nc..(j + 1) * nc];
                let wdot = &wdot[base..base + nc1];
                let dp = &mut ws.dp[base..base + nc1];
                let z = &ws.z[c * nc1..(c + 1) * nc1];
                let slope = &ws.slope[c * nc..(c + 1) * nc];
                let turn = &ws.turn[c * nc..(c + 1) * nc];
                let flow = &ws.flow[c * nc..(c + 1) * nc];
                let mut p_prev = zero;
                for i in 0..nc1 {
                    let (a, b) = (i.saturating_sub(1), i.min(nc - 1));
                    let (fa, fb) = (flow[a], flow[b]);
                    // nodal averages; tan φ = num/den (module docs)
                    let (p_ratio, mach, t_ratio, num, den) = if a == b {
                        let f = fa;
                        (
                            f.pressure_ratio,
                            f.mach,
                            f.temperature_ratio,
                            slope[a],
                            T::cst(1.0),
                        )
                    } else {
                        let (num, den) = mean_angle_tangent(slope[a], slope[b], turn[b]);
                        (
                            (fa.pressure_ratio + fb.pressure_ratio) * 0.5,
                            (fa.mach + fb.mach) * 0.5,
                            (fa.temperature_ratio + fb.temperature_ratio) * 0.5,
                            num,
                            den,
                        )
                    };
                    // tan δ_s = ±tan(φ − α) = ±(num − tan α den)/(num tan α + den),
                    // u1 = ±ẇ/a_SE and the piston coefficients' 1/(M m²), m² = M² − 1,
                    // over one common division
                    let incl_den = num * tan_alpha + den;
                    let a_se = t_ratio.sqrt() * a_inf;
                    let b2 = (mach - 1.0) * (mach + 1.0);
                    let (d1, d2) = (incl_den * a_se, mach * b2);
                    let inv = T::cst(1.0) / (d1 * d2);
                    let tan_incl = (num - den * tan_alpha) * a_se * d2 * inv * sign;
                    let u0 = mach * tan_incl;
                    let u1 = wdot[i] * incl_den * d2 * inv * sign;
                    let p_se = p_ratio * p_inf;
                    let p_pt = piston_increment_prepared(
                        p_se,
                        mach,
                        b2,
                        d1 * inv,
                        u0,
                        u1,
                        order,
                        set,
                        GAMMA,
                    );
                    let gauge = (p_ratio - 1.0) * p_inf + p_pt;
                    // Δp = P_lower − P_upper (the upper surface comes first)
                    dp[i] = match surface {
                        Surface::Upper => -gauge,
                        Surface::Lower => dp[i] + gauge,
                    };
                    if i > 0 {
                        // exact integrals of the linear gauge pressure over segment i − 1
                        let sw = &seg[i - 1];
                        let (p0, p1) = (p_prev, gauge);
                        let (z0, z1) = (z[i - 1], z[i]);
                        let force = (p0 + p1) * sw.half_area;
                        let x_moment = p0 * sw.x0w + p1 * sw.x1w;
                        let z_moment = (p0 * (z0 * 2.0 + z1) + p1 * (z0 + z1 * 2.0))
                            * (z1 - z0)
                            * sw.sixth_width;
                        // upper: dF_z = −p dx, dF_x = +p dz; lower: the opposite signs
                        fz = fz - force * sign;
                        fx = fx + force * slope[i - 1] * sign;
                        // M_y = ∫ (z dF_x − x dF_z)
                        my = my + (z_moment + x_moment) * sign;
                    }
                    p_prev = gauge;
                }
            }
        }
        self.nodal_forces(&ws.dp, &mut ws.forces);
        let r = Resultants {
            normal_force: fz,
            axial_force: fx,
            pitching_moment: my,
            hinge_moment: my + fz * self.hinge_x,
        };
        if [fz, fx, my].iter().any(|v| !v.re().is_finite()) {
            // a non-finite velocity (the geometry is checked by the march): name its node
            // (node 0 if only the integration overflowed; the error is returned either way)
            let n = ws.dp.iter().position(|v| !v.re().is_finite()).unwrap_or(0);
            return Err(OutOfEnvelope {
                strip: n / nc1,
                surface: Surface::Upper,
                node: n % nc1,
                mach: fs.mach,
                delta_rad: f64::NAN,
                limit: EnvelopeLimit::NonFinite,
            });
        }
        Ok(r)
    }

    /// Consistent forces on the off-root w DOF: f_a = Σ_e Σ_b L^e_ab Δp_b.
    fn nodal_forces<T: Scalar>(&self, dp: &[T], forces: &mut [T]) {
        let (nc, nc1) = (self.n_c, self.n_c + 1);
        forces.iter_mut().for_each(|f| *f = T::cst(0.0));
        for j in 0..self.n_s {
            // element (i, j): nodes (i, j), (i+1, j), (i+1, j+1), (i, j+1); force index of
            // node n is n − (n_c + 1) (the root line j = 0 carries none)
            let (lo, hi) = (j * nc1, (j + 1) * nc1);
            for i in 0..nc {
                let l = &self.element_load[j * nc + i];
                let p = [dp[lo + i], dp[lo + i + 1], dp[hi + i + 1], dp[hi + i]];
                let row = |a: usize| {
                    p[0] * l[4 * a]
                        + p[1] * l[4 * a + 1]
                        + p[2] * l[4 * a + 2]
                        + p[3] * l[4 * a + 3]
                };
                if j > 0 {
                    forces[lo + i - nc1] = forces[lo + i - nc1] + row(0);
                    forces[lo + i + 1 - nc1] = forces[lo + i + 1 - nc1] + row(1);
                }
                forces[hi + i + 1 - nc1] = forces[hi + i + 1 - nc1] + row(2);
                forces[hi + i - nc1] = forces[hi + i - nc1] + row(3);
            }
        }
    }

    /// Coefficients of f64 resultants: C_N = F_z/(q S), C_A = F_x/(q S), C_M = M_y/(q S c̄),
    /// C_H = M_h/(q S c̄), C_L = C_N cos α − C_A sin α, C_D = C_N sin α + C_A cos α.
    /// All zero in still air.
    pub fn coefficients(&self, fs: &FreeStream, r: &Resultants<f64>) -> Coefficients {
        let qs = fs.dynamic_pressure * self.reference_area;
        if qs == 0.0 {
            return Coefficients {
                cn: 0.0,
                ca: 0.0,
                cm: 0.0,
                cl: 0.0,
                cd: 0.0,
                ch: 0.0,
            };
        }
        let (cn, ca) = (r.normal_force / qs, r.axial_force / qs);
        let (s, c) = fs.alpha.sin_cos();
        Coefficients {
            cn,
            ca,
            cm: r.pitching_moment / (qs * self.reference_length),
            cl: cn * c - ca * s,
            cd: cn * s + ca * c,
            ch: r.hinge_moment / (qs * self.reference_length),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aerodynamics::gas::free_stream::FlowCondition;

    fn atm() -> (Fin, StructuralModel, AeroModel) {
        let fin = Fin::default();
        let s = StructuralModel::new(&fin);
        let a = AeroModel::new(&fin, &s, AeroSettings::default());
        (fin, s, a)
    }

    fn rigid(
        aero: &AeroModel,
        mach: f64,
        q: f64,
        alpha_deg: f64,
    ) -> Result<(Coefficients, AeroWorkspace<f64>), OutOfEnvelope> {
        let fs = FreeStream::new(FlowCondition {
            mach,
            dynamic_pressure: q,
            alpha: alpha_deg.to_radians(),
            static_temperature: None,
        })
        .unwrap();
        let zero = vec![0.0; aero.node_count()];
        let mut ws = aero.workspace::<f64>();
        let r = aero.evaluate(&fs, &zero, &zero, &mut ws)?;
        Ok((aero.coefficients(&fs, &r), ws))
    }

    #[test]
    fn atm_rigid_against_dissertation() {
        let (_, _, aero) = atm();
        let (c, _) = rigid(&aero, 2.51, 108e3, 0.5).unwrap();
        eprintln!(
            "ATM rigid M2.51 a0.5 q108k: CN {:.4e} CA {:.4e} CM {:.4e} CH {:.4e}",
            c.cn, c.ca, c.cm, c.ch
        );
        assert!((c.cn - 1.529e-2).abs() < 0.01 * 1.529e-2, "CN {}", c.cn);
        assert!((c.cm + 1.697e-2).abs() < 0.015 * 1.697e-2, "CM {}", c.cm);
    }

    /// The method of physics.md §4.2–4.4 written out literally, as the reference for the
    /// optimised [`AeroModel::evaluate`]: segment angles φ = atan(dz/dx), turns as angle
    /// differences through the general relations ([`turn_flow`]), nodal averages of
    /// p, M, T and φ, LPT by [`piston_increment`] with a_SE = a∞ √(T/T∞) and
    /// w0 = M_SE a_SE tan δ_s, absolute pressures, then the same integrals.
    fn reference_loads(
        aero: &AeroModel,
        mesh: &crate::geometry::Mesh,
        fs: &FreeStream,
        w: &[f64],
        wdot: &[f64],
    ) -> (Vec<f64>, [f64; 4]) {
        use crate::aerodynamics::strip::piston_theory::piston_increment;
        use crate::aerodynamics::strip::shock_expansion::turn_flow;
        let (nc, nc1) = (mesh.n_c, mesh.n_c + 1);
        let mut dp = vec![0.0; mesh.node_count()];
        let (mut fz, mut fx, mut my) = (0.0, 0.0, 0.0);
        let dy = mesh.y[mesh.node(0, 1)] - mesh.y[mesh.node(0, 0)];
        for j in 0..=mesh.n_s {
            let width = if j == 0 || j == mesh.n_s {
                0.5 * dy
            } else {
                dy
            };
            let base = j * nc1;
            let x = &mesh.x[base..base + nc1];
            for (half, s) in [(0.5, 1.0), (-0.5, -1.0)] {
                let z: Vec<f64> = (0..nc1)
                    .map(|i| w[base + i] + half * mesh.thickness[base + i])
                    .collect();
                let phi: Vec<f64> = (0..nc)
                    .map(|k| ((z[k + 1] - z[k]) / (x[k + 1] - x[k])).atan())
                    .collect();
                let mut state = SegmentFlow {
                    mach: fs.mach,
                    pressure_ratio: 1.0,
                    temperature_ratio: 1.0,
                };
                let mut flow = vec![];
                let mut previous = fs.alpha;
                for &p in &phi {
                    state = turn_flow(state, s * (p - previous)).unwrap();
                    flow.push(state);
                    previous = p;
                }
                let mut gauge = vec![0.0; nc1];
                for i in 0..nc1 {
                    let (a, b) = (i.saturating_sub(1), i.min(nc - 1));
                    let avg = |f: fn(&SegmentFlow<f64>) -> f64| 0.5 * (f(&flow[a]) + f(&flow[b]));
                    let p_se = avg(|f| f.pressure_ratio) * fs.pressure;
                    let mach = avg(|f| f.mach);
                    let a_se = avg(|f| f.temperature_ratio).sqrt() * fs.speed_of_sound;
                    let incl = s * (0.5 * (phi[a] + phi[b]) - fs.alpha);
                    let w0 = mach * a_se * incl.tan();
                    let p_pt = piston_increment(
                        p_se,
                        a_se,
                        mach,
                        w0,
                        s * wdot[base + i],
                        aero.settings.piston_order,
                        aero.settings.coefficients,
                        GAMMA,
                    );
                    let p = p_se + p_pt;
                    dp[base + i] -= s * p;
                    gauge[i] = p - fs.pressure;
                }
                for k in 0..nc {
                    let (x0, x1, z0, z1) = (x[k], x[k + 1], z[k], z[k + 1]);
                    let (p0, p1) = (gauge[k], gauge[k + 1]);
                    let dx = x1 - x0;
                    let mean = 0.5 * (p0 + p1) * dx;
                    fz -= s * mean * width;
                    fx += s * mean * (z1 - z0) / dx * width;
                    let x_moment = (p0 * (2.0 * x0 + x1) + p1 * (x0 + 2.0 * x1)) * dx / 6.0;
                    let z_moment = (p0 * (2.0 * z0 + z1) + p1 * (z0 + 2.0 * z1)) * (z1 - z0) / 6.0;
                    my += s * (x_moment + z_moment) * width;
                }
            }
        }
        (dp, [fz, fx, my, my + aero.hinge_x * fz])
    }

    /// The optimised evaluation (tangent-form marching, series and Newton paths of the
    /// turns, interleaved marches, half-angle nodal inclinations, shared divisions)
    /// reproduces the literal method: Δp to 1e−13 p∞, the resultants to 1e−12 of their
    /// scale q∞ S_ref (c̄), for deformed and moving fins at several conditions, every
    /// piston order and coefficient set. (Against the previous, angle-based implementation
    /// of this crate the largest differences were 6e−14 of max |Δp|.)
    #[test]
    fn evaluate_reproduces_the_literal_method() {
        use crate::structure::modes::NormalModes;
        let fin = Fin::default();
        let s = StructuralModel::new(&fin);
        let modes = NormalModes::new(&s, 4).unwrap();
        let mesh = &s.mesh;
        let shape = |x: [f64; 4]| -> Vec<f64> {
            (0..mesh.node_count())
                .map(|n| {
                    mesh.free_dof(n, 0)
                        .map_or(0.0, |d| (0..4).map(|k| x[k] * modes.shape(k)[d]).sum())
                })
                .collect()
        };
        let d = AeroSettings::default();
        let cases = [
            (2.51, 108e3, 0.5, [0.0; 4], [0.0; 4], d),
            (
                2.51,
                108e3,
                0.5,
                [1e-4, 1e-4, 0.0, 0.0],
                [0.017, -0.093, 0.0, 0.0],
                d,
            ),
            (
                2.51,
                108e3,
                5.0,
                [1e-3, 0.0, -5e-4, 1e-3],
                [0.3, 0.1, -0.2, 0.05],
                d,
            ),
            (
                2.51,
                108e3,
                0.01,
                [1e-5, -1e-5, 1e-5, 0.0],
                [0.01, 0.01, 0.0, 0.0],
                d,
            ),
            (
                1.8,
                50e3,
                -2.0,
                [-2e-3, 1e-3, 0.0, 3e-4],
                [0.1, -0.4, 0.2, 0.0],
                AeroSettings {
                    coefficients: CoefficientSet::ShockCorrected,
                    ..d
                },
            ),
            (
                3.5,
                80e3,
                1.0,
                [5e-4, 5e-4, 1e-4, 1e-4],
                [-0.2, 0.1, 0.3, 0.1],
                AeroSettings {
                    piston_order: PistonOrder::Second,
                    coefficients: CoefficientSet::Nastran,
                },
            ),
            (
                2.0,
                60e3,
                3.0,
                [3e-4, -2e-4, 0.0, 1e-4],
                [0.5, 0.2, 0.0, 0.0],
                AeroSettings {
                    piston_order: PistonOrder::First,
                    coefficients: CoefficientSet::Lighthill,
                },
            ),
        ];
        for (mach, q, alpha, x, xd, settings) in cases {
            let (mach, q, alpha): (f64, f64, f64) = (mach, q, alpha);
            let aero = AeroModel::new(&fin, &s, settings);
            let fs = FreeStream::new(FlowCondition {
                mach,
                dynamic_pressure: q,
                alpha: alpha.to_radians(),
                static_temperature: None,
            })
            .unwrap();
            let (w, wdot) = (shape(x), shape(xd));
            let mut ws = aero.workspace::<f64>();
            let r = aero.evaluate(&fs, &w, &wdot, &mut ws).unwrap();
            let (dp, res) = reference_loads(&aero, mesh, &fs, &w, &wdot);
            let dp_err = dp
                .iter()
                .zip(&ws.dp)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                dp_err <= 1e-13 * fs.pressure,
                "M {mach} alpha {alpha}: dp {dp_err}"
            );
            let qs = q * aero.reference_area;
            let got = [
                r.normal_force,
                r.axial_force,
                r.pitching_moment,
                r.hinge_moment,
            ];
            let worst = (0..4).fold(0.0f64, |m, i| {
                let scale = if i < 2 {
                    qs
                } else {
                    qs * aero.reference_length
                };
                m.max((res[i] - got[i]).abs() / scale)
            });
            eprintln!(
                "M {mach} alpha {alpha}: |dp - reference| <= {:.1e} p_inf, resultants {worst:.1e} qS",
                dp_err / fs.pressure
            );
            for (i, (a, b)) in res.iter().zip(got).enumerate() {
                let scale = if i < 2 {
                    qs
                } else {
                    qs * aero.reference_length
                };
                assert!(
                    (a - b).abs() <= 1e-12 * scale,
                    "M {mach} alpha {alpha} resultant {i}: {a} vs {b}"
                );
            }
            // the nodal forces are the consistent load of Δp
            let mut forces = vec![0.0; s.dof_count()];
            s.add_pressure_forces(&ws.dp, &mut forces);
            for (n, f) in ws.forces.iter().enumerate() {
                assert!(
                    (f - forces[3 * n]).abs() <= 1e-12 * q * 1e-4,
                    "{f} {}",
                    forces[3 * n]
                );
            }
        }
    }

    /// tan of the mean of two angles from their tangents and the tangent of their difference
    /// (both branches of `mean_angle_tangent`), against atan/tan.
    #[test]
    fn mean_angle_tangent_identity() {
        for &sa in &[-0.3, -0.0667, 0.0, 1e-5, 0.0667, 0.5] {
            for &d in &[0.0, 1e-9, -3e-6, 2e-4, -9e-4, 2e-3, -0.07, 0.3] {
                let (pa, pb) = (f64::atan(sa), f64::atan(sa) + d);
                let sb = pb.tan();
                let tau = (sb - sa) / (1.0 + sa * sb);
                let (num, den) = mean_angle_tangent(sa, sb, tau);
                let exact = (0.5 * (pa + pb)).tan();
                assert!(
                    (num / den - exact).abs() <= 4e-16 * (1.0 + exact.abs()),
                    "{sa} {d}"
                );
            }
        }
    }
}
