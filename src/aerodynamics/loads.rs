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
//! The LPT steady downwash of a node is w0 = 0 by default ([`PistonDownwash::Motion`]: the SE
//! flow is tangent to the deformed surface); with [`PistonDownwash::SurfaceInclination`]
//! it is w0 = V_SE tan δ_s with δ_s = φ − α (upper) or α − φ (lower),
//! tan(φ − α) = (tan φ − tan α)/(1 + tan φ tan α). In piston Mach numbers u0 = w0/a_SE
//! (= M_SE tan δ_s) and u1 = w1/a_SE, a_SE = a∞ √(T_SE/T∞).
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
//! With the motion downwash the LPT increment is, with u = w/a_SE, m² = M_SE² − 1 and the
//! coefficients of [`super::strip::piston_coefficients`],
//! Φ = c1 u + c2 u² + c3 u³ = M² m² x [1 + C2 x + C3 x²], x = w ι/a∞, ι = 1/(M m³ √(T/T∞)),
//! C2 = ((γ+1)M⁴ − 4m²)/4, C3 = [(γ+1)M⁸ + (2γ²−7γ−5)M⁶ + 10(γ+1)M⁴ − 12M² + 8]/12 (plus the
//! shock correction (γ+1)M⁴[(3γ−5)M⁴ − (4γ−12)M² − 8]/96 in compression), P_PT = γ P_SE Φ:
//! one √ and one division per node (from c1 u = M w/(a∞ m √T), 1/(T m⁴) = M² m² ι²,
//! 1/(M m⁷ T^(3/2)) = M² m² ι³).
//!
//! Cost (ATM 20 × 44): per segment one turn; the small turns of the flat and the bevels
//! (all but the leading edge and the bevel breaks) by the series of
//! [`super::gas::small_turn`] (one division, no iteration), the four surfaces of two strips
//! together in [`Lanes`] (`f64`); per node one √ and one division, the four surfaces in
//! lanes as well (`f64`, Van Dyke coefficients). For `Dual`, the nodal increment and the
//! small turns are evaluated with 4, respectively 2, local directions and their Jacobians
//! applied to the `Dual` parts ([`lift`]), so that their cost does not grow with the number
//! of directions. The nodal forces are gathered node by node from a precomputed 3 × 3
//! stencil. No allocation. See `benches/aero.rs`.

use super::dual::{lift, LocalFunction, Scalar};
use super::gas::free_stream::{FreeStream, GAMMA};
use super::lanes::{Arithmetic, Lanes};
use super::strip::piston_coefficients::{piston_coefficients_prepared, CoefficientSet};
use super::strip::piston_theory::{piston_increment_prepared, PistonDownwash, PistonOrder};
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
    /// The steady downwash w0 of the piston expansion (default 0).
    pub piston_downwash: PistonDownwash,
    /// SE/LPT with the lifting-surface correction (default) or alone. The correction is
    /// applied on the modal coordinates (`coupling::loads::correction`); this model evaluates
    /// SE/LPT either way.
    pub aerodynamics: super::Aerodynamics,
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
    /// Per off-root node a (mesh order from node n_c + 1), the consistent-load weights
    /// Σ_e ∫ N_a N_b dA of the nodes b of its 3 × 3 neighbourhood (spanwise row j − 1..j + 1,
    /// then chordwise column i − 1..i + 1; 0 where there is no such node or no shared
    /// element) \[m²\].
    node_load: Vec<[f64; 9]>,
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
    /// The gauge pressures of each chain's nodes \[Pa\].
    gauge: Vec<T>,
    /// Net transverse pressure Δp at each node \[Pa\].
    pub dp: Vec<T>,
    /// Transverse force on the w DOF of each off-root node \[N\] (node − n_c − 1).
    pub forces: Vec<T>,
    /// Transverse force on the root nodes \[N\] (chordwise order): held by the clamp, or
    /// carried into the pitch of a spindle-mounted fin.
    pub root_forces: Vec<T>,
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

/// The free-stream and method constants of the nodal LPT increment.
struct NodalPiston {
    p_inf: f64,
    a_inf: f64,
    order: PistonOrder,
    set: CoefficientSet,
}

impl NodalPiston {
    /// Whether [`NodalPiston::van_dyke`] serves the coefficient set.
    fn lanes(&self) -> bool {
        matches!(
            self.set,
            CoefficientSet::VanDyke | CoefficientSet::ShockCorrected
        )
    }

    /// The gauge pressure for the Van Dyke coefficients (and the shock-corrected c3 where
    /// `compression` is 1): Φ = c1 u + c2 u² + c3 u³ with u = w/(a∞ √T) as
    /// M² m² x [1 + C2 x + C3 x²], x = w ι/a∞, ι = 1/(M m³ √T), m² = M² − 1: one √ and one
    /// division (module docs).
    #[inline(always)]
    fn van_dyke<L: Arithmetic>(&self, p: L, mach: L, t: L, w: L, compression: Option<L>) -> L {
        let b2 = (mach - 1.0) * (mach + 1.0);
        let m2 = mach * mach;
        let inv = L::splat(1.0) / ((t * b2).root() * mach * b2);
        let x = w * inv * (1.0 / self.a_inf);
        let mut bracket = L::splat(1.0);
        if self.order != PistonOrder::First {
            let gp1 = GAMMA + 1.0;
            let mut poly = (m2 * m2 * gp1 - b2 * 4.0) * 0.25 * x;
            if self.order == PistonOrder::Third {
                // (γ+1)M⁸ + (2γ²−7γ−5)M⁶ + 10(γ+1)M⁴ − 12M² + 8, Horner in M²
                let num = (((m2 * gp1 + (2.0 * GAMMA * GAMMA - 7.0 * GAMMA - 5.0)) * m2
                    + 10.0 * gp1)
                    * m2
                    - 12.0)
                    * m2
                    + 8.0;
                let mut c3 = num * (1.0 / 12.0);
                if let Some(mask) = compression {
                    // (γ+1)M⁴[(3γ−5)M⁴ − (4γ−12)M² − 8]/96 more
                    let shock = (m2 * (3.0 * GAMMA - 5.0) - (4.0 * GAMMA - 12.0)) * m2 - 8.0;
                    c3 = c3 + m2 * m2 * shock * (gp1 / 96.0) * mask;
                }
                poly = poly + c3 * x * x;
            }
            bracket = bracket + poly;
        }
        let phi = m2 * b2 * x * bracket;
        (p - 1.0) * self.p_inf + p * phi * (GAMMA * self.p_inf)
    }
}

/// The gauge pressure p − p∞ \[Pa\] of a node with the motion downwash (w0 = 0,
/// [`PistonDownwash::Motion`]) from its SE state p/p∞, M, T/T∞ and its normal velocity into
/// the flow w [m/s] (module docs), as a function of these four arguments for [`lift`].
impl LocalFunction<4, 1> for NodalPiston {
    #[inline(always)]
    fn eval<L: Scalar>(&self, [p, mach, t, w]: [L; 4]) -> [L; 1] {
        if self.lanes() {
            let shock = self.set == CoefficientSet::ShockCorrected && w.re() > 0.0;
            return [self.van_dyke(p, mach, t, w, shock.then_some(L::cst(1.0)))];
        }
        let b2 = (mach - 1.0) * (mach + 1.0);
        let u = w / (t.sqrt() * self.a_inf);
        let q = L::cst(1.0) / (mach * b2);
        let [c1, c2, c3] = piston_coefficients_prepared(mach, b2, q, GAMMA, self.set, w.re() > 0.0);
        let s = match self.order {
            PistonOrder::First => c1,
            PistonOrder::Second => c1 + c2 * u,
            PistonOrder::Third => c1 + (c2 + c3 * u) * u,
        };
        [(p - 1.0) * self.p_inf + p * s * u * (GAMMA * self.p_inf)]
    }
}

/// The gauge pressure p − p∞ \[Pa\] of node `i` of a chain with the steady downwash of the
/// surface inclination ([`PistonDownwash::SurfaceInclination`], module docs), from the
/// chain's segment flows, slopes and turn tangents; `sign` +1 upper, −1 lower.
#[inline]
#[allow(clippy::too_many_arguments)]
fn inclination_gauge<T: Scalar>(
    i: usize,
    sign: f64,
    flow: &[SegmentFlow<T>],
    slope: &[T],
    turn: &[T],
    wdot: T,
    tan_alpha: T,
    c: &NodalPiston,
) -> T {
    let (a, b) = (i.saturating_sub(1), i.min(flow.len() - 1));
    let (fa, fb) = (flow[a], flow[b]);
    // nodal averages; tan φ = num/den (module docs)
    let (p_ratio, mach, t_ratio, num, den) = if a == b {
        (
            fa.pressure_ratio,
            fa.mach,
            fa.temperature_ratio,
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
    // tan δ_s = ±tan(φ − α) = ±(num − tan α den)/(num tan α + den), u1 = ±ẇ/a_SE and the
    // piston coefficients' 1/(M m²), m² = M² − 1, over one common division
    let incl_den = num * tan_alpha + den;
    let a_se = t_ratio.sqrt() * c.a_inf;
    let b2 = (mach - 1.0) * (mach + 1.0);
    let (d1, d2) = (incl_den * a_se, mach * b2);
    let inv = T::cst(1.0) / (d1 * d2);
    let u0 = mach * (num - den * tan_alpha) * a_se * d2 * inv * sign;
    let u1 = wdot * incl_den * d2 * inv * sign;
    let p_pt = piston_increment_prepared(
        p_ratio * c.p_inf,
        mach,
        b2,
        d1 * inv,
        u0,
        u1,
        c.order,
        c.set,
        GAMMA,
    );
    (p_ratio - 1.0) * c.p_inf + p_pt
}

/// The 3 × 3 gather weights of [`AeroModel::node_load`] from the element matrices
/// ∫ N_a N_b dA (row-major 4 × 4; element (i, j) has the nodes (i, j), (i+1, j), (i+1, j+1),
/// (i, j+1)).
fn node_load(n_c: usize, n_s: usize, element_load: &[[f64; 16]]) -> Vec<[f64; 9]> {
    let nc1 = n_c + 1;
    let mut out = vec![[0.0; 9]; (n_s + 1) * nc1];
    for j in 0..n_s {
        for i in 0..n_c {
            let l = &element_load[j * n_c + i];
            let nodes = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            for (a, &(ia, ja)) in nodes.iter().enumerate() {
                for (b, &(ib, jb)) in nodes.iter().enumerate() {
                    let slot = 3 * (jb + 1 - ja) + (ib + 1 - ia);
                    out[ja * nc1 + ia][slot] += l[4 * a + b];
                }
            }
        }
    }
    out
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
            node_load: node_load(n_c, n_s, &structure.element_load),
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
            gauge: vec![T::cst(0.0); MAX_CHAINS * (self.n_c + 1)],
            dp: vec![T::cst(0.0); nodes],
            forces: vec![T::cst(0.0); nodes - (self.n_c + 1)],
            root_forces: vec![T::cst(0.0); self.n_c + 1],
        }
    }

    /// Loads for nodal transverse displacements `w` \[m\] and velocities `wdot` [m/s] (one
    /// per mesh node; root nodes zero when clamped). Fills `ws.dp`, `ws.forces` and
    /// `ws.root_forces` and returns the resultants. In still air (q∞ = 0) there is no flow:
    /// every load is zero, whatever the shape (no envelope applies). Allocation-free.
    pub fn evaluate<T: Scalar>(
        &self,
        fs: &FreeStream,
        w: &[T],
        wdot: &[T],
        ws: &mut AeroWorkspace<T>,
    ) -> Result<Resultants<T>, OutOfEnvelope> {
        self.evaluate_at_incidence(fs, T::cst(fs.alpha.tan()), w, wdot, ws)
    }

    /// [`AeroModel::evaluate_at_incidence`] with the free-stream Mach number given as a `T`
    /// as well (`mach` = fs.mach for the value; dual numbers carry ∂/∂M∞ at fixed P∞, a∞:
    /// M∞ enters the loads only as the march's upstream state). The loads are P∞ times a
    /// function of (M∞, α, w, ẇ/a∞): the derivatives in P∞ and a∞ follow from that
    /// (`coupling::simulation::output_derivatives`). Allocation-free.
    pub fn evaluate_at_flow<T: Scalar>(
        &self,
        fs: &FreeStream,
        mach: T,
        tan_alpha: T,
        w: &[T],
        wdot: &[T],
        ws: &mut AeroWorkspace<T>,
    ) -> Result<Resultants<T>, OutOfEnvelope> {
        self.evaluate_impl(fs, mach, tan_alpha, w, wdot, ws)
    }

    /// [`AeroModel::evaluate`] with the incidence given as `tan_alpha` = tan α (a `T`, so that
    /// dual numbers carry ∂/∂α: the loads depend on α only through σ_{−1} = tan α, the slope
    /// before the first turn of each march, and the inclination downwash; `fs.alpha` itself
    /// is not read). With `tan_alpha` = tan(fs.alpha) it is [`AeroModel::evaluate`].
    /// Allocation-free.
    pub fn evaluate_at_incidence<T: Scalar>(
        &self,
        fs: &FreeStream,
        tan_alpha: T,
        w: &[T],
        wdot: &[T],
        ws: &mut AeroWorkspace<T>,
    ) -> Result<Resultants<T>, OutOfEnvelope> {
        self.evaluate_impl(fs, T::cst(fs.mach), tan_alpha, w, wdot, ws)
    }

    fn evaluate_impl<T: Scalar>(
        &self,
        fs: &FreeStream,
        mach_inf: T,
        tan_alpha: T,
        w: &[T],
        wdot: &[T],
        ws: &mut AeroWorkspace<T>,
    ) -> Result<Resultants<T>, OutOfEnvelope> {
        let (nc, nc1) = (self.n_c, self.n_c + 1);
        let zero = T::cst(0.0);
        if fs.dynamic_pressure == 0.0 {
            for v in ws
                .dp
                .iter_mut()
                .chain(&mut ws.forces)
                .chain(&mut ws.root_forces)
            {
                *v = zero;
            }
            return Ok(Resultants {
                normal_force: zero,
                axial_force: zero,
                pitching_moment: zero,
                hinge_moment: zero,
            });
        }
        let (mut fz, mut fx, mut my) = (zero, zero, zero);
        let (p_inf, a_inf) = (fs.pressure, fs.speed_of_sound);
        let nodal = NodalPiston {
            p_inf,
            a_inf,
            order: self.settings.piston_order,
            set: self.settings.coefficients,
        };
        let inclination = self.settings.piston_downwash == PistonDownwash::SurfaceInclination;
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
                mach_inf,
                tan_alpha,
                nc,
                &ws.slope,
                &mut ws.flow,
                &mut ws.turn,
            )?;
            let lanes = T::DIRECTIONS == 0 && !inclination && nodal.lanes();
            if lanes {
                // f64: the nodal increments of the group's chains in four lanes (unused lanes
                // repeat chain 0), bit for bit the scalar NodalPiston
                let lane = |c: usize| if c < chains.len() { c } else { 0 };
                for i in 0..nc1 {
                    let (a, b) = (i.saturating_sub(1), i.min(nc - 1));
                    let mut v = [[0.0; 4]; 5];
                    for c in 0..4 {
                        let (j, surface) = chains[lane(c)];
                        let flow = &ws.flow[lane(c) * nc..];
                        let (fa, fb) = (flow[a], flow[b]);
                        let sign = match surface {
                            Surface::Upper => 1.0,
                            Surface::Lower => -1.0,
                        };
                        v[0][c] = ((fa.pressure_ratio + fb.pressure_ratio) * 0.5).re();
                        v[1][c] = ((fa.mach + fb.mach) * 0.5).re();
                        v[2][c] = ((fa.temperature_ratio + fb.temperature_ratio) * 0.5).re();
                        v[3][c] = (wdot[j * nc1 + i] * sign).re();
                        let shock = nodal.set == CoefficientSet::ShockCorrected && v[3][c] > 0.0;
                        v[4][c] = if shock { 1.0 } else { 0.0 };
                    }
                    let compression = (v[4] != [0.0; 4]).then_some(Lanes(v[4]));
                    let g = nodal.van_dyke(
                        Lanes(v[0]),
                        Lanes(v[1]),
                        Lanes(v[2]),
                        Lanes(v[3]),
                        compression,
                    );
                    for c in 0..chains.len() {
                        ws.gauge[c * nc1 + i] = T::cst(g.0[c]);
                    }
                }
            }
            for (c, &(j, surface)) in chains.iter().enumerate() {
                // sign: +1 upper, −1 lower (dF_z = ∓p dx; Δp = p_l − p_u)
                let sign = match surface {
                    Surface::Upper => 1.0,
                    Surface::Lower => -1.0,
                };
                let base = j * nc1;
                let seg = &self.segments[j * nc..(j + 1) * nc];
                let wdot = &wdot[base..base + nc1];
                let z = &ws.z[c * nc1..(c + 1) * nc1];
                let slope = &ws.slope[c * nc..(c + 1) * nc];
                let flow = &ws.flow[c * nc..(c + 1) * nc];
                let gauge = &mut ws.gauge[c * nc1..(c + 1) * nc1];
                if inclination {
                    let turn = &ws.turn[c * nc..(c + 1) * nc];
                    for (i, g) in gauge.iter_mut().enumerate() {
                        *g = inclination_gauge(
                            i, sign, flow, slope, turn, wdot[i], tan_alpha, &nodal,
                        );
                    }
                } else if !lanes {
                    for (i, g) in gauge.iter_mut().enumerate() {
                        let (a, b) = (i.saturating_sub(1), i.min(nc - 1));
                        let (fa, fb) = (flow[a], flow[b]);
                        // nodal averages (exact for the end nodes, a = b)
                        let [p, mach, t] = [
                            (fa.pressure_ratio + fb.pressure_ratio) * 0.5,
                            (fa.mach + fb.mach) * 0.5,
                            (fa.temperature_ratio + fb.temperature_ratio) * 0.5,
                        ];
                        [*g] = lift(&nodal, [p, mach, t, wdot[i] * sign]);
                    }
                }
                let dp = &mut ws.dp[base..base + nc1];
                for (i, &g) in gauge.iter().enumerate() {
                    // Δp = P_lower − P_upper (the upper surface comes first)
                    dp[i] = match surface {
                        Surface::Upper => -g,
                        Surface::Lower => dp[i] + g,
                    };
                }
                for (k, sw) in seg.iter().enumerate() {
                    // exact integrals of the linear gauge pressure over segment k
                    let (p0, p1) = (gauge[k], gauge[k + 1]);
                    let (z0, z1) = (z[k], z[k + 1]);
                    let force = (p0 + p1) * sw.half_area;
                    let x_moment = p0 * sw.x0w + p1 * sw.x1w;
                    let z_moment =
                        (p0 * (z0 * 2.0 + z1) + p1 * (z0 + z1 * 2.0)) * (z1 - z0) * sw.sixth_width;
                    // upper: dF_z = −p dx, dF_x = +p dz; lower: the opposite signs
                    fz = fz - force * sign;
                    fx = fx + force * slope[k] * sign;
                    // M_y = ∫ (z dF_x − x dF_z)
                    my = my + (z_moment + x_moment) * sign;
                }
            }
        }
        self.nodal_forces(&ws.dp, &mut ws.forces, &mut ws.root_forces);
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

    /// Consistent forces on the w of every node, f_a = Σ_e Σ_b L^e_ab Δp_b, gathered node by
    /// node over the 3 × 3 neighbourhood of the node ([`AeroModel::node_load`]): the
    /// off-root nodes into `forces`, the root line into `root` (held by a clamp, carried into
    /// the pitch of a spindle). The weights are symmetric, L_ab = L_ba (a consistent-load
    /// matrix ∫ N_a N_b dA), so the same gather applied to a nodal field v gives Σ_a L_ba v_a.
    /// Allocation-free.
    pub fn nodal_forces<T: Scalar>(&self, dp: &[T], forces: &mut [T], root: &mut [T]) {
        let nc1 = self.n_c + 1;
        self.gather_row(dp, 0, root);
        for j in 1..=self.n_s {
            self.gather_row(dp, j, &mut forces[(j - 1) * nc1..j * nc1]);
        }
    }

    /// The forces of node line j into `out` (n_c + 1 values).
    fn gather_row<T: Scalar>(&self, dp: &[T], j: usize, out: &mut [T]) {
        let (nc, nc1) = (self.n_c, self.n_c + 1);
        // rows j − 1, j, j + 1 (the root row has no j − 1, the tip row no j + 1: their
        // weights are 0)
        let rows = [
            j.saturating_sub(1) * nc1,
            j * nc1,
            (j + 1).min(self.n_s) * nc1,
        ];
        let [below, on, above] = rows.map(|r| &dp[r..r + nc1]);
        let loads = &self.node_load[j * nc1..(j + 1) * nc1];
        // the edge nodes: columns clamped (their missing neighbours have weight 0)
        for i in [0, nc] {
            let l = &loads[i];
            let cols = [i.saturating_sub(1), i, (i + 1).min(nc)];
            let mut f = T::cst(0.0);
            for (r, row) in [below, on, above].iter().enumerate() {
                for (c, &col) in cols.iter().enumerate() {
                    f = f + row[col] * l[3 * r + c];
                }
            }
            out[i] = f;
        }
        // interior nodes: the three rows summed separately
        let row = |x: &[T], l: &[f64]| x[0] * l[0] + x[1] * l[1] + x[2] * l[2];
        for i in 1..nc {
            let l = &loads[i];
            out[i] = row(&below[i - 1..i + 2], &l[0..3])
                + row(&on[i - 1..i + 2], &l[3..6])
                + row(&above[i - 1..i + 2], &l[6..9]);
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
    /// w0 = 0 or (with [`PistonDownwash::SurfaceInclination`]) w0 = M_SE a_SE tan δ_s,
    /// absolute pressures, then the same integrals.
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
                    let w0 = match aero.settings.piston_downwash {
                        PistonDownwash::Motion => 0.0,
                        PistonDownwash::SurfaceInclination => mach * a_se * incl.tan(),
                    };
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

    /// The optimised evaluation (tangent-form marching, the small-turn series in four lanes,
    /// series and Newton paths of the larger turns, interleaved marches, nodal increments in
    /// lanes, half-angle nodal inclinations, shared divisions, gathered nodal forces)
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
                AeroSettings {
                    piston_downwash: PistonDownwash::SurfaceInclination,
                    ..d
                },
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
                    piston_downwash: PistonDownwash::SurfaceInclination,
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
                    ..d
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
                    ..d
                },
            ),
            // large deformation and velocity: turns of every path (series of low and full
            // order, general relations) side by side within one step of the lanes
            (
                2.51,
                108e3,
                1.0,
                [3e-3, -2e-3, 1e-3, 5e-4],
                [1.5, -2.0, 1.0, 0.5],
                d,
            ),
            // high Mach number, the shock-corrected c3 in the nodal lanes (motion downwash)
            (
                6.0,
                100e3,
                2.0,
                [5e-4, 3e-4, -2e-4, 1e-4],
                [0.4, -0.3, 0.2, 0.1],
                AeroSettings {
                    coefficients: CoefficientSet::ShockCorrected,
                    ..d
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

    /// The consistent forces of a uniform pressure, off-root and root line together, add up
    /// to the pressure times the planform area (the root line's share is half a row of
    /// elements), on an untapered and a tapered grid.
    #[test]
    fn nodal_forces_of_the_root_line_complete_the_total() {
        for tip in [0.1, 0.05] {
            let mut d = *Fin::default().definition();
            d.planform.tip_chord = tip;
            d.mesh.chordwise = 8;
            d.mesh.spanwise = 6;
            let fin = Fin::new(d).unwrap();
            let s = StructuralModel::new(&fin);
            let aero = AeroModel::new(&fin, &s, AeroSettings::default());
            let dp = vec![1000.0; aero.node_count()];
            let mut ws = aero.workspace::<f64>();
            aero.nodal_forces(&dp, &mut ws.forces, &mut ws.root_forces);
            let off: f64 = ws.forces.iter().sum();
            let root: f64 = ws.root_forces.iter().sum();
            let total = 1000.0 * fin.planform_area();
            assert!(
                (off + root - total).abs() < 1e-10 * total,
                "{off} + {root} vs {total}"
            );
            // the root line carries the half row next to it
            let row = 1000.0
                * 0.5
                * (fin.chord_at(0.0) + fin.chord_at(d.planform.span / 6.0))
                * d.planform.span
                / 6.0;
            assert!(
                (root - 0.5 * row).abs() < 0.02 * row,
                "{root} vs {}",
                0.5 * row
            );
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
