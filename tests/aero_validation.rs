//! Validation of the SE/LPT aerodynamics through the public API (physics.md §4, §8; issue 3).
//!
//! Every check is against an independent reference (the dissertation's or published numbers,
//! linear theory, an exact quadrature written here) or an exact property of the method
//! (symmetry, linearity, conservation identities), with tolerances set by the reference's
//! printed precision or by round-off, never fitted to the result.

use aerofin::aerodynamics::dual::{Dual, Scalar};
use aerofin::aerodynamics::gas::free_stream::{FlowCondition, FreeStream, GAMMA};
use aerofin::aerodynamics::gas::oblique_shock::detachment;
use aerofin::aerodynamics::loads::{AeroModel, AeroSettings, AeroWorkspace, Resultants};
use aerofin::aerodynamics::strip::piston_coefficients::{piston_coefficients, CoefficientSet};
use aerofin::aerodynamics::strip::piston_theory::{piston_increment, PistonOrder};
use aerofin::aerodynamics::strip::shock_expansion::{
    march, EnvelopeLimit, OutOfEnvelope, SegmentFlow, Surface,
};
use aerofin::geometry::fin::FinDefinition;
use aerofin::geometry::Fin;
use aerofin::structure::assembly::StructuralModel;
use aerofin::structure::modes::NormalModes;

// ---------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------

/// Counts the allocations of the current thread (for `evaluate_does_not_allocate`; the
/// other tests of this binary run on their own threads).
struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

unsafe impl std::alloc::GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

struct Atm {
    model: StructuralModel,
    aero: AeroModel,
}

fn atm_with(settings: AeroSettings) -> Atm {
    let fin = Fin::default();
    let model = StructuralModel::new(&fin);
    let aero = AeroModel::new(&fin, &model, settings);
    Atm { model, aero }
}

fn atm() -> Atm {
    atm_with(AeroSettings::default())
}

fn free_stream(mach: f64, q: f64, alpha_deg: f64) -> FreeStream {
    FreeStream::new(FlowCondition {
        mach,
        dynamic_pressure: q,
        alpha: alpha_deg.to_radians(),
        static_temperature: None,
    })
    .unwrap()
}

/// The ATM condition of physics.md §8: M = 2.51, q = 108 kPa.
fn atm_condition(alpha_deg: f64) -> FreeStream {
    free_stream(2.51, 108e3, alpha_deg)
}

/// Transverse (w) component of mode `k` at every mesh node (0 at the clamped root).
fn modal_w(model: &StructuralModel, modes: &NormalModes, k: usize) -> Vec<f64> {
    let mesh = &model.mesh;
    (0..mesh.node_count())
        .map(|n| mesh.free_dof(n, 0).map_or(0.0, |d| modes.shape(k)[d]))
        .collect()
}

/// Σ_k a_k φ_k (nodal w).
fn combine(shapes: &[Vec<f64>], a: &[f64]) -> Vec<f64> {
    let mut w = vec![0.0; shapes[0].len()];
    for (phi, &ak) in shapes.iter().zip(a) {
        w.iter_mut().zip(phi).for_each(|(w, p)| *w += ak * p);
    }
    w
}

/// Q_k = Σ_nodes φ_w,k(node) F(node) over the off-root nodes.
fn generalised_forces<T: Scalar>(shapes: &[Vec<f64>], root: usize, forces: &[T]) -> Vec<T> {
    shapes
        .iter()
        .map(|phi| {
            forces
                .iter()
                .zip(&phi[root..])
                .fold(T::cst(0.0), |s, (f, p)| s + *f * *p)
        })
        .collect()
}

fn evaluate(
    aero: &AeroModel,
    fs: &FreeStream,
    w: &[f64],
    wdot: &[f64],
) -> Result<(Resultants<f64>, AeroWorkspace<f64>), OutOfEnvelope> {
    let mut ws = aero.workspace::<f64>();
    let r = aero.evaluate(fs, w, wdot, &mut ws)?;
    Ok((r, ws))
}

fn rigid(aero: &AeroModel, fs: &FreeStream) -> (Resultants<f64>, AeroWorkspace<f64>) {
    let zero = vec![0.0; aero.node_count()];
    evaluate(aero, fs, &zero, &zero).unwrap()
}

/// Largest |a_i − b_i| over max |a_i|.
fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// Three-point Gauss–Legendre rule on [−1, 1] (exact to degree 5).
const GAUSS3: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

/// ∫ f g dA over the grid for two nodal fields interpolated bilinearly on the elements,
/// by 3 × 3 Gauss on each element in its own isoparametric map (exact: the integrand
/// f g det J is at most cubic in each parametric coordinate). Written here independently
/// of the structural element code.
fn integrate_product(model: &StructuralModel, f: &[f64], g: &[f64]) -> f64 {
    let mesh = &model.mesh;
    let mut total = 0.0;
    for j in 0..mesh.n_s {
        for i in 0..mesh.n_c {
            let nodes = mesh.element_nodes(i, j);
            let (x, y) = (nodes.map(|n| mesh.x[n]), nodes.map(|n| mesh.y[n]));
            for (xi, wx) in GAUSS3 {
                for (eta, wy) in GAUSS3 {
                    let n = [
                        0.25 * (1.0 - xi) * (1.0 - eta),
                        0.25 * (1.0 + xi) * (1.0 - eta),
                        0.25 * (1.0 + xi) * (1.0 + eta),
                        0.25 * (1.0 - xi) * (1.0 + eta),
                    ];
                    let dxi = [-(1.0 - eta), 1.0 - eta, 1.0 + eta, -(1.0 + eta)].map(|v| 0.25 * v);
                    let deta = [-(1.0 - xi), -(1.0 + xi), 1.0 + xi, 1.0 - xi].map(|v| 0.25 * v);
                    let dot = |a: [f64; 4], b: [f64; 4]| (0..4).map(|k| a[k] * b[k]).sum::<f64>();
                    let det = dot(dxi, x) * dot(deta, y) - dot(deta, x) * dot(dxi, y);
                    let fv = dot(n, nodes.map(|k| f[k]));
                    let gv = dot(n, nodes.map(|k| g[k]));
                    total += wx * wy * fv * gv * det;
                }
            }
        }
    }
    total
}

// ---------------------------------------------------------------------------------------
// ATM wing, rigid: coefficients against the dissertation and CFD (physics.md §8)
// ---------------------------------------------------------------------------------------

/// Dissertation SE (§8): C_N = 1.529e−2, C_A = 2.137e−3, C_M = −1.697e−2; Euler CFD:
/// 1.476e−2, 2.286e−3, −1.609e−2.
#[test]
fn atm_rigid_coefficients_against_dissertation() {
    let atm = atm();
    let fs = atm_condition(0.5);
    let (r, _) = rigid(&atm.aero, &fs);
    let c = atm.aero.coefficients(&fs, &r);
    eprintln!(
        "ATM rigid M 2.51, alpha 0.5 deg, q 108 kPa: CN {:.5e} CA {:.5e} CM {:.5e} CH {:.5e} \
         CL {:.5e} CD {:.5e}",
        c.cn, c.ca, c.cm, c.ch, c.cl, c.cd
    );
    eprintln!(
        "  CA: {:.4e} vs dissertation SE 2.137e-3 ({:+.2} %), Euler 2.286e-3 ({:+.2} %)",
        c.ca,
        100.0 * (c.ca / 2.137e-3 - 1.0),
        100.0 * (c.ca / 2.286e-3 - 1.0)
    );
    assert!((c.cn - 1.529e-2).abs() < 0.01 * 1.529e-2, "CN {}", c.cn);
    assert!((c.cm + 1.697e-2).abs() < 0.015 * 1.697e-2, "CM {}", c.cm);
    // Lift and drag are the body-axis coefficients rotated by α (exact identity).
    let (s, co) = fs.alpha.sin_cos();
    assert!((c.cl - (c.cn * co - c.ca * s)).abs() <= 1e-16);
    assert!((c.cd - (c.cn * s + c.ca * co)).abs() <= 1e-16);
}

/// Axial-force coefficient of one undeformed ATM section [−]: the segment SE pressures
/// (piecewise constant, no nodal averaging) integrated exactly with the segment slopes,
/// C_A = (1/(q c)) Σ_k (p_u,k z'_u,k − p_l,k z'_l,k) Δx_k. Also returns the segment
/// pressures [Pa] of both surfaces and the slopes.
fn segment_axial_coefficient(
    model: &StructuralModel,
    fs: &FreeStream,
) -> (f64, [Vec<f64>; 2], [Vec<f64>; 2]) {
    let mesh = &model.mesh;
    let nc = mesh.n_c;
    let x = &mesh.x[..=nc];
    let mut ca = 0.0;
    let mut pressures = [vec![0.0; nc], vec![0.0; nc]];
    let mut slopes = [vec![0.0; nc], vec![0.0; nc]];
    for (s, (surface, half)) in [(Surface::Upper, 0.5), (Surface::Lower, -0.5)]
        .into_iter()
        .enumerate()
    {
        let z: Vec<f64> = mesh.thickness[..=nc].iter().map(|t| half * t).collect();
        let mut slope = vec![0.0; nc];
        let mut flow = vec![
            SegmentFlow {
                mach: 1.0,
                pressure_ratio: 1.0,
                temperature_ratio: 1.0
            };
            nc
        ];
        march(surface, 0, fs.mach, fs.alpha, x, &z, &mut slope, &mut flow).unwrap();
        for k in 0..nc {
            let dzdx = (z[k + 1] - z[k]) / (x[k + 1] - x[k]);
            let p = flow[k].pressure_ratio * fs.pressure;
            pressures[s][k] = p;
            slopes[s][k] = dzdx;
            let sign = if surface == Surface::Upper { 1.0 } else { -1.0 };
            ca += sign * (p - fs.pressure) * dzdx * (x[k + 1] - x[k]);
        }
    }
    let chord = x[nc] - x[0];
    (ca / (fs.dynamic_pressure * chord), pressures, slopes)
}

/// Where the C_A difference to the references comes from.
///
/// (a) Linear (Ackeret) thickness wave drag of the section: C_A = (4/β)(1/c)∫(t'/2)² dx
///     (the α and camber terms vanish for the closed symmetric section, and the
///     second-order Busemann terms cancel between the leading- and trailing-edge bevels).
/// (b) The exact shock-expansion segment pressures (piecewise constant, no averaging).
/// (c) The method's nodal field (segment averages at the nodes, linear in between). For
///     linear interpolation of node averages the difference to (b) is an exact identity:
///     on segment k, ∫p dx − s_k Δx = Δx [(s_{k−1} − s_k) + (s_{k+1} − s_k)]/4 (one side
///     at the end segments), so only the pressure jumps at the bevel breaks leak into the
///     neighbouring segment, and with them their axial-force weight z'.
/// (d) The leak is O(Δx): on a twice finer chordwise grid the averaging loss halves.
#[test]
fn axial_force_diagnosis() {
    let atm = atm();
    let fs = atm_condition(0.5);
    let mesh = &atm.model.mesh;
    let nc = mesh.n_c;
    let (r, _) = rigid(&atm.aero, &fs);
    let ca_nodal = atm.aero.coefficients(&fs, &r).ca;
    let (ca_segment, p, zs) = segment_axial_coefficient(&atm.model, &fs);

    // (a) Ackeret.
    let beta = (fs.mach * fs.mach - 1.0).sqrt();
    let x = &mesh.x[..=nc];
    let chord = x[nc] - x[0];
    let mean_sq_slope: f64 = (0..nc)
        .map(|k| {
            let half_t_slope =
                0.5 * (mesh.thickness[k + 1] - mesh.thickness[k]) / (x[k + 1] - x[k]);
            half_t_slope * half_t_slope * (x[k + 1] - x[k])
        })
        .sum::<f64>()
        / chord;
    let ca_ackeret = 4.0 / beta * mean_sq_slope;
    // closed form for the ATM section: two 15 mm bevels of slope 1/15 on a 100 mm chord
    assert!((mean_sq_slope - 2.0 * 0.015 * (1.0f64 / 15.0).powi(2) / 0.1).abs() < 1e-15);

    // (c) − (b) from the jumps, surface by surface.
    let mut predicted = 0.0;
    for s in 0..2 {
        let sign = if s == 0 { 1.0 } else { -1.0 };
        for k in 0..nc {
            let dx = x[k + 1] - x[k];
            let mut leak = 0.0;
            if k > 0 {
                leak += (p[s][k - 1] - p[s][k]) / 4.0;
            }
            if k + 1 < nc {
                leak += (p[s][k + 1] - p[s][k]) / 4.0;
            }
            predicted += sign * leak * zs[s][k] * dx;
        }
    }
    predicted /= fs.dynamic_pressure * chord;
    let smear = ca_nodal - ca_segment;
    // bevel-break jumps [Pa] (upper: LE bevel → flat at node 3, flat → TE bevel at node 17)
    let (le_break, te_break) = (3, nc - 3);
    assert!(zs[0][le_break - 1] > 0.0 && zs[0][le_break] == 0.0 && zs[0][te_break] < 0.0);
    let jumps = [
        p[0][le_break] - p[0][le_break - 1],
        p[0][te_break] - p[0][te_break - 1],
        p[1][le_break] - p[1][le_break - 1],
        p[1][te_break] - p[1][te_break - 1],
    ];

    // (d) finer chordwise grid.
    let mut def = FinDefinition::default();
    def.mesh.chordwise = 40;
    let fine_fin = Fin::new(def).unwrap();
    let fine_model = StructuralModel::new(&fine_fin);
    let fine = AeroModel::new(&fine_fin, &fine_model, AeroSettings::default());
    let (rf, _) = rigid(&fine, &fs);
    let ca_fine = fine.coefficients(&fs, &rf).ca;
    let (ca_segment_fine, _, _) = segment_axial_coefficient(&fine_model, &fs);

    eprintln!("C_A diagnosis (ATM, M 2.51, alpha 0.5 deg):");
    eprintln!("  linear (Ackeret) 4/beta <z'^2>   {ca_ackeret:.5e}");
    eprintln!("  SE, exact segment pressures      {ca_segment:.5e}");
    eprintln!(
        "  SE, nodal averaging (the method)  {ca_nodal:.5e}  ({:+.2} % vs segments)",
        100.0 * smear / ca_segment
    );
    eprintln!("  averaging loss {smear:.4e}, predicted from the break jumps {predicted:.4e}");
    eprintln!(
        "  break jumps [Pa] (upper LE, upper TE, lower LE, lower TE): {:.0} {:.0} {:.0} {:.0} \
         (p_inf {:.0}, q {:.0})",
        jumps[0], jumps[1], jumps[2], jumps[3], fs.pressure, fs.dynamic_pressure
    );
    eprintln!(
        "  40 chordwise: nodal {ca_fine:.5e}, segments {ca_segment_fine:.5e}, loss {:.4e} \
         (ratio {:.3})",
        ca_fine - ca_segment_fine,
        smear / (ca_fine - ca_segment_fine)
    );
    eprintln!("  references: dissertation SE 2.137e-3, Euler CFD 2.286e-3");

    // Exact identity of the averaging (round-off only).
    assert!(
        (smear - predicted).abs() <= 1e-12 * ca_segment,
        "{smear} vs {predicted}"
    );
    // The segment pressures do not depend on the grid inside each region (uniform
    // pressure on each straight face): the same C_A on the finer grid.
    assert!((ca_segment_fine - ca_segment).abs() <= 1e-12 * ca_segment);
    // The averaging loss is first order in Δx: halving Δx halves it. The ratio is 2 up to
    // the rounding of the region element counts (3/14/3 → 6/28/6 is exact).
    let ratio = smear / (ca_fine - ca_segment_fine);
    assert!((ratio - 2.0).abs() < 1e-9, "ratio {ratio}");
    // Second-order theory agrees with the exact SE to O(θ³) (θ = 1/15): within a few %.
    assert!((ca_segment / ca_ackeret - 1.0).abs() < 0.05);
}

/// Generalised forces Q_k = Σ_nodes φ_w,k F of the first four modes (ATM rigid, M 2.51,
/// α 0.5°, q 108 kPa), against the dissertation's (−85.56, 46.12, −20.82, 30.78). The mode
/// signs here: tip leading-edge w > 0 (structure::modes); the dissertation's are not
/// stated, so only |Q_k| is comparable.
#[test]
fn generalised_forces_of_first_four_modes() {
    let atm = atm();
    let modes = NormalModes::new(&atm.model, 4).unwrap();
    let shapes: Vec<Vec<f64>> = (0..4).map(|k| modal_w(&atm.model, &modes, k)).collect();
    let fs = atm_condition(0.5);
    let (_, ws) = rigid(&atm.aero, &fs);
    let root = atm.model.mesh.n_c + 1;
    let q = generalised_forces(&shapes, root, &ws.forces);
    let reference = [-85.56, 46.12, -20.82, 30.78];
    eprintln!("Q_k (tip-LE w > 0) vs dissertation:");
    for k in 0..4 {
        eprintln!(
            "  Q_{} = {:+.3}   dissertation {:+.2}   |Q|/|Q_diss| = {:.4}",
            k + 1,
            q[k],
            reference[k],
            q[k].abs() / reference[k].abs()
        );
    }
    // Exact property: Q_k = ∫ φ_w,k Δp dA, integrated independently (3 × 3 Gauss).
    for k in 0..4 {
        let exact = integrate_product(&atm.model, &shapes[k], &ws.dp);
        assert!(
            (q[k] - exact).abs() <= 1e-12 * exact.abs(),
            "mode {}: {} vs {exact}",
            k + 1,
            q[k]
        );
    }
    // Also the resultant normal force is ∫ Δp dA (exact on the untapered grid).
    let (r, _) = rigid(&atm.aero, &fs);
    let ones = vec![1.0; atm.aero.node_count()];
    let fz = integrate_product(&atm.model, &ones, &ws.dp);
    assert!((r.normal_force - fz).abs() <= 1e-12 * fz.abs());
    // Magnitudes: independent of the mode-sign convention.
    for k in 0..4 {
        let ratio = q[k].abs() / reference[k].abs();
        assert!((ratio - 1.0).abs() < 0.05, "|Q_{}| ratio {ratio}", k + 1);
    }
}

// ---------------------------------------------------------------------------------------
// Exact symmetries and linearity
// ---------------------------------------------------------------------------------------

/// α = 0 on the undeformed symmetric fin: the two surfaces see the same flow, C_N = C_M =
/// C_H = 0 and Δp = 0 to round-off.
#[test]
fn zero_incidence_symmetric_fin_carries_no_normal_force() {
    let atm = atm();
    let fs = atm_condition(0.0);
    let (r, ws) = rigid(&atm.aero, &fs);
    let c = atm.aero.coefficients(&fs, &r);
    eprintln!(
        "alpha 0: CN {:e} CM {:e} CH {:e} CA {:.5e}",
        c.cn, c.cm, c.ch, c.ca
    );
    let dp_max = ws.dp.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(dp_max <= 1e-16 * fs.pressure, "max |dp| {dp_max}");
    // round-off relative to the α = 0.5° values (~1.5e−2)
    assert!(c.cn.abs() <= 1e-15 && c.cm.abs() <= 1e-15 && c.ch.abs() <= 1e-15);
    assert!(c.ca > 0.0);
}

/// Mirror symmetry z → −z: (α, w, ẇ) → (−α, −w, −ẇ) swaps the surfaces, so every
/// transverse load changes sign and the axial force is unchanged. Undeformed:
/// C_N(−α) = −C_N(α), C_M, C_H odd, C_A even; and the same for a deformed, moving fin with
/// the third-order LPT.
#[test]
fn incidence_mirror_symmetry() {
    let atm = atm();
    let modes = NormalModes::new(&atm.model, 3).unwrap();
    let shapes: Vec<Vec<f64>> = (0..3).map(|k| modal_w(&atm.model, &modes, k)).collect();
    let w = combine(&shapes, &[2e-4, -1e-4, 5e-5]);
    let wdot = combine(&shapes, &[0.05, 0.2, -0.1]);
    let neg = |v: &[f64]| v.iter().map(|x| -x).collect::<Vec<_>>();
    for alpha in [0.5, 2.0, 5.0] {
        for deformed in [false, true] {
            let (wp, wdp) = if deformed {
                (w.clone(), wdot.clone())
            } else {
                (vec![0.0; w.len()], vec![0.0; w.len()])
            };
            let (fp, fm) = (atm_condition(alpha), atm_condition(-alpha));
            let (rp, wsp) = evaluate(&atm.aero, &fp, &wp, &wdp).unwrap();
            let (rm, wsm) = evaluate(&atm.aero, &fm, &neg(&wp), &neg(&wdp)).unwrap();
            let (cp, cm) = (
                atm.aero.coefficients(&fp, &rp),
                atm.aero.coefficients(&fm, &rm),
            );
            let tol = 1e-13;
            assert!((cp.cn + cm.cn).abs() <= tol * cp.cn.abs(), "{cp:?} {cm:?}");
            assert!((cp.cm + cm.cm).abs() <= tol * cp.cm.abs(), "{cp:?} {cm:?}");
            assert!((cp.ch + cm.ch).abs() <= tol * cp.ch.abs(), "{cp:?} {cm:?}");
            assert!((cp.ca - cm.ca).abs() <= tol * cp.ca.abs(), "{cp:?} {cm:?}");
            let minus: Vec<f64> = neg(&wsm.forces);
            assert!(rel_diff(&wsp.forces, &minus) <= tol);
        }
    }
}

/// LPT at zero inclination (w0 = 0) with the free-stream state as cylinder conditions is
/// classical piston theory with the free-stream coefficients:
/// * first order: Δp = ρ∞ V∞ w1 / √(M∞² − 1) (Ackeret's quasi-steady piston,
///   γ p c1 w/a = ρ a² (M/β) w/a);
/// * Lighthill's set, third order: the expansion of the simple-wave piston
///   p/p∞ = (1 + (γ−1)/2 · w/a)^(2γ/(γ−1)) to (w/a)³, i.e. an error O((w/a)⁴);
/// * any set, order n: γ p∞ Σ_{i≤n} c_i (w1/a∞)^i, with c_i at M∞.
#[test]
fn lpt_at_zero_inclination_is_classical_piston_theory() {
    let fs = atm_condition(0.0);
    let (p, a, m) = (fs.pressure, fs.speed_of_sound, fs.mach);
    let beta = (m * m - 1.0).sqrt();
    for w1 in [-3.0, -0.1, 0.02, 1.0, 7.5] {
        let first = piston_increment(
            p,
            a,
            m,
            0.0,
            w1,
            PistonOrder::First,
            CoefficientSet::VanDyke,
            GAMMA,
        );
        let ackeret = fs.density * fs.velocity * w1 / beta;
        assert!(
            (first - ackeret).abs() <= 1e-13 * ackeret.abs(),
            "{first} {ackeret}"
        );
        for set in [
            CoefficientSet::VanDyke,
            CoefficientSet::Lighthill,
            CoefficientSet::Nastran,
            CoefficientSet::ShockCorrected,
        ] {
            let c = piston_coefficients(m, GAMMA, set, w1 > 0.0);
            let u = w1 / a;
            let classical = [
                GAMMA * p * c[0] * u,
                GAMMA * p * (c[0] * u + c[1] * u * u),
                GAMMA * p * (c[0] * u + c[1] * u * u + c[2] * u * u * u),
            ];
            for (order, reference) in [PistonOrder::First, PistonOrder::Second, PistonOrder::Third]
                .into_iter()
                .zip(classical)
            {
                let lpt = piston_increment(p, a, m, 0.0, w1, order, set, GAMMA);
                assert!(
                    (lpt - reference).abs() <= 1e-14 * reference.abs(),
                    "{set:?} {order:?}: {lpt} vs {reference}"
                );
            }
        }
    }
    // Lighthill third order against the exact simple-wave piston: error/(w/a)⁴ settles.
    let exact =
        |w: f64| p * ((1.0 + 0.5 * (GAMMA - 1.0) * w / a).powf(2.0 * GAMMA / (GAMMA - 1.0)) - 1.0);
    let mut scaled = vec![];
    for k in 0..4 {
        let w = 20.0 / 2f64.powi(k);
        let lpt = piston_increment(
            p,
            a,
            m,
            0.0,
            w,
            PistonOrder::Third,
            CoefficientSet::Lighthill,
            GAMMA,
        );
        scaled.push((exact(w) - lpt) / (w / a).powi(4));
    }
    for pair in scaled.windows(2) {
        assert!((0.8..1.25).contains(&(pair[1] / pair[0])), "{scaled:?}");
    }
}

/// The first-order LPT increment is linear in the surface velocity: on the deformed fin at
/// incidence, F(w, 2ẇ) − F(w, 0) = 2 (F(w, ẇ) − F(w, 0)) and F(w, −ẇ) − F(w, 0) =
/// −(F(w, ẇ) − F(w, 0)) to round-off; the third order is not (negative control).
#[test]
fn first_order_lpt_force_is_linear_in_velocity() {
    let first = atm_with(AeroSettings {
        piston_order: PistonOrder::First,
        ..AeroSettings::default()
    });
    let third = atm();
    let modes = NormalModes::new(&first.model, 2).unwrap();
    let shapes: Vec<Vec<f64>> = (0..2).map(|k| modal_w(&first.model, &modes, k)).collect();
    let w = combine(&shapes, &[3e-4, 1e-4]);
    let wdot = combine(&shapes, &[2.0, -1.5]);
    let scale = |s: f64| wdot.iter().map(|v| s * v).collect::<Vec<_>>();
    let fs = atm_condition(2.0);
    for (atm, linear) in [(&first, true), (&third, false)] {
        let f = |s: f64| evaluate(&atm.aero, &fs, &w, &scale(s)).unwrap();
        let (r0, w0) = f(0.0);
        let (r1, w1) = f(1.0);
        let (r2, w2) = f(2.0);
        let (rm, wm) = f(-1.0);
        let d1: Vec<f64> = w1
            .forces
            .iter()
            .zip(&w0.forces)
            .map(|(a, b)| a - b)
            .collect();
        let d2: Vec<f64> = w2
            .forces
            .iter()
            .zip(&w0.forces)
            .map(|(a, b)| 0.5 * (a - b))
            .collect();
        let dm: Vec<f64> = wm
            .forces
            .iter()
            .zip(&w0.forces)
            .map(|(a, b)| b - a)
            .collect();
        let (e2, em) = (rel_diff(&d1, &d2), rel_diff(&d1, &dm));
        let en = ((r2.normal_force - r0.normal_force) - 2.0 * (r1.normal_force - r0.normal_force))
            .abs()
            / (r1.normal_force - r0.normal_force).abs();
        let _ = rm;
        eprintln!("LPT linear={linear}: doubling error {e2:.2e}, sign error {em:.2e}, CN {en:.2e}");
        if linear {
            // differences of O(1e4 Pa) forces carrying O(1e2 Pa) increments: ~1e−13
            assert!(e2 <= 1e-10 && em <= 1e-10 && en <= 1e-10, "{e2} {em} {en}");
        } else {
            assert!(e2 > 1e-6, "third order should be nonlinear: {e2}");
        }
    }
}

/// A load evaluation allocates nothing (f64 and `Dual<8>`, deformed and moving, and on
/// the out-of-envelope error path).
#[test]
fn evaluate_does_not_allocate() {
    let atm = atm();
    let modes = NormalModes::new(&atm.model, 2).unwrap();
    let shapes: Vec<Vec<f64>> = (0..2).map(|k| modal_w(&atm.model, &modes, k)).collect();
    let w = combine(&shapes, &[1e-4, 1e-4]);
    let wdot = combine(&shapes, &[0.02, -0.09]);
    let wd: Vec<Dual<8>> = w.iter().map(|&v| Dual::new(v, [v; 8])).collect();
    let wdotd: Vec<Dual<8>> = wdot.iter().map(|&v| Dual::new(v, [v; 8])).collect();
    let fs = atm_condition(0.5);
    let detached = free_stream(1.2, 20e3, 10.0);
    let mut ws = atm.aero.workspace::<f64>();
    let mut wsd = atm.aero.workspace::<Dual<8>>();
    // the counter sees this thread's allocations (negative control)
    let before = ALLOCATIONS.with(|n| n.get());
    drop(std::hint::black_box(Vec::<u8>::with_capacity(16)));
    assert_eq!(ALLOCATIONS.with(|n| n.get()) - before, 1);
    let before = ALLOCATIONS.with(|n| n.get());
    atm.aero.evaluate(&fs, &w, &wdot, &mut ws).unwrap();
    atm.aero.evaluate(&fs, &wd, &wdotd, &mut wsd).unwrap();
    assert!(atm.aero.evaluate(&detached, &w, &wdot, &mut ws).is_err());
    assert_eq!(ALLOCATIONS.with(|n| n.get()) - before, 0);
}

// ---------------------------------------------------------------------------------------
// Envelope
// ---------------------------------------------------------------------------------------

/// M = 1.2 at α = 10° on the ATM wing: the windward leading-edge turn α + θ = 13.8° is far
/// beyond δ_max(1.2) = 3.94°, a detached shock; evaluate returns the typed error at the
/// first strip marched (the root), lower surface, leading-edge node.
#[test]
fn detached_shock_is_a_typed_error() {
    let atm = atm();
    let fs = free_stream(1.2, 20e3, 10.0);
    let zero = vec![0.0; atm.aero.node_count()];
    let mut ws = atm.aero.workspace::<f64>();
    let err = atm.aero.evaluate(&fs, &zero, &zero, &mut ws).unwrap_err();
    let d = detachment(1.2, GAMMA).unwrap();
    let theta = (0.001f64 / 0.015).atan();
    assert_eq!(err.strip, 0);
    assert_eq!(err.surface, Surface::Lower);
    assert_eq!(err.node, 0);
    assert_eq!(err.mach, 1.2);
    assert!((err.delta_rad - (10f64.to_radians() + theta)).abs() < 1e-12);
    assert_eq!(
        err.limit,
        EnvelopeLimit::Detached {
            delta_max_rad: d.delta_max_rad
        }
    );
    let msg = err.to_string();
    eprintln!("{msg}");
    for part in [
        "strip 0",
        "lower surface",
        "node 0",
        "Mach 1.2000",
        &format!("{:.4} deg", err.delta_rad.to_degrees()),
        &format!("{:.4} deg", d.delta_max_rad.to_degrees()),
        "detach",
    ] {
        assert!(msg.contains(part), "'{part}' missing in: {msg}");
    }
    // The same through Dual numbers.
    let zd = vec![Dual::<2>::constant(0.0); atm.aero.node_count()];
    let mut wsd = atm.aero.workspace::<Dual<2>>();
    assert_eq!(atm.aero.evaluate(&fs, &zd, &zd, &mut wsd).unwrap_err(), err);
}

/// Non-finite states are typed errors that name where they are: a NaN displacement at
/// node (i, j) = (5, 10) makes the slope of segment 4 NaN, reported at the turn into it;
/// a NaN velocity at (7, 12) is reported at that node.
#[test]
fn non_finite_state_is_a_typed_error() {
    let atm = atm();
    let fs = atm_condition(0.5);
    let mesh = &atm.model.mesh;
    let n = atm.aero.node_count();
    let mut w = vec![0.0; n];
    w[mesh.node(5, 10)] = f64::NAN;
    let err = evaluate(&atm.aero, &fs, &w, &vec![0.0; n]).unwrap_err();
    assert_eq!((err.strip, err.surface, err.node), (10, Surface::Upper, 4));
    assert_eq!(err.limit, EnvelopeLimit::NonFinite);
    let mut wdot = vec![0.0; n];
    wdot[mesh.node(7, 12)] = f64::INFINITY;
    let err = evaluate(&atm.aero, &fs, &vec![0.0; n], &wdot).unwrap_err();
    assert_eq!(
        (err.strip, err.node, err.limit),
        (12, 7, EnvelopeLimit::NonFinite)
    );
    assert!(err.to_string().contains("strip 12") && err.to_string().contains("node 7"));
}

// ---------------------------------------------------------------------------------------
// Exact derivatives
// ---------------------------------------------------------------------------------------

/// Dual-number derivatives of the generalised forces and resultants with respect to the
/// modal coordinates x_k and velocities ẋ_k (k = 1..4) against central differences, at
/// α = 0.01°, 0.5°, 5°, about the undeformed fin (where the flat's turns are exactly zero
/// and the difference straddles the shock/expansion switch) and about a deformed, moving
/// state: to 1e−6 of the output's scale, against the central difference at the first of the
/// steps h = 4e−6, 1e−6, 2.5e−7, 6.25e−8 that agrees with the previous one to 1e−7
/// (where it has converged).
#[test]
fn dual_derivatives_equal_central_differences() {
    let atm = atm();
    let modes = NormalModes::new(&atm.model, 4).unwrap();
    let shapes: Vec<Vec<f64>> = (0..4).map(|k| modal_w(&atm.model, &modes, k)).collect();
    let root = atm.model.mesh.n_c + 1;
    let n = atm.aero.node_count();
    type D = Dual<8>;
    // outputs: Q_1..Q_4, F_z, F_x, M_y, M_h
    let outputs = |fs: &FreeStream, x: &[f64; 4], xd: &[f64; 4]| -> Vec<f64> {
        let (r, ws) = evaluate(&atm.aero, fs, &combine(&shapes, x), &combine(&shapes, xd)).unwrap();
        let mut o = generalised_forces(&shapes, root, &ws.forces);
        o.extend([
            r.normal_force,
            r.axial_force,
            r.pitching_moment,
            r.hinge_moment,
        ]);
        o
    };
    for alpha in [0.01, 0.5, 5.0] {
        let fs = atm_condition(alpha);
        for (x0, xd0) in [
            ([0.0; 4], [0.0; 4]),
            ([2e-4, -1e-4, 5e-5, 3e-5], [0.05, -0.3, 0.2, 0.1]),
        ] {
            let wd: Vec<D> = (0..n)
                .map(|i| {
                    let mut eps = [0.0; 8];
                    (0..4).for_each(|k| eps[k] = shapes[k][i]);
                    D::new((0..4).map(|k| x0[k] * shapes[k][i]).sum(), eps)
                })
                .collect();
            let wdotd: Vec<D> = (0..n)
                .map(|i| {
                    let mut eps = [0.0; 8];
                    (0..4).for_each(|k| eps[4 + k] = shapes[k][i]);
                    D::new((0..4).map(|k| xd0[k] * shapes[k][i]).sum(), eps)
                })
                .collect();
            let mut ws = atm.aero.workspace::<D>();
            let r = atm.aero.evaluate(&fs, &wd, &wdotd, &mut ws).unwrap();
            let mut dual = generalised_forces(&shapes, root, &ws.forces);
            dual.extend([
                r.normal_force,
                r.axial_force,
                r.pitching_moment,
                r.hinge_moment,
            ]);
            // values agree with the f64 evaluation exactly
            let plain = outputs(&fs, &x0, &xd0);
            // (Dual division rounds as a·(1/b), so the values agree to round-off, amplified
            // by the cancellation in sums such as the axial force)
            let q_value_scale = plain[..4].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (i, (d, p)) in dual.iter().zip(&plain).enumerate() {
                let scale = if i < 4 { q_value_scale } else { p.abs() };
                assert!(
                    (d.re - p).abs() <= 1e-12 * scale,
                    "output {i}: {} {p}",
                    d.re
                );
            }
            let mut worst: f64 = 0.0;
            for dir in 0..8 {
                let central = |h: f64| {
                    let (mut xp, mut xm, mut xdp, mut xdm) = (x0, x0, xd0, xd0);
                    if dir < 4 {
                        xp[dir] += h;
                        xm[dir] -= h;
                    } else {
                        // velocities: the LPT response is smooth on a larger scale
                        xdp[dir - 4] += h * 1e4;
                        xdm[dir - 4] -= h * 1e4;
                    }
                    let (fp, fm) = (outputs(&fs, &xp, &xdp), outputs(&fs, &xm, &xdm));
                    let step = if dir < 4 { h } else { h * 1e4 };
                    fp.iter()
                        .zip(&fm)
                        .map(|(a, b)| (a - b) / (2.0 * step))
                        .collect::<Vec<_>>()
                };
                // The truncation error falls as h² down to ~1e−11 (h ≈ 1e−7), below which
                // round-off grows as 1/h: an entry counts as converged at the first pair of
                // successive steps (h, h/4) that agree to 1e−7 of its scale.
                let steps = [4e-6, 1e-6, 2.5e-7, 6.25e-8];
                let cds: Vec<Vec<f64>> = steps.iter().map(|&h| central(h)).collect();
                // scale: the largest generalised-force derivative; each resultant's own
                let q_scale = (0..4).fold(0.0f64, |m, i| m.max(dual[i].eps[dir].abs()));
                for i in 0..8 {
                    // The hinge moment M_h = M_y + x_h F_z is no more accurate than the two
                    // it is made of: its scale includes theirs.
                    let scale = match i {
                        0..=3 => q_scale,
                        7 => dual[7].eps[dir]
                            .abs()
                            .max(dual[6].eps[dir].abs())
                            .max(atm.aero.hinge_x * dual[4].eps[dir].abs()),
                        _ => dual[i].eps[dir].abs(),
                    };
                    if scale == 0.0 {
                        assert!(
                            cds[1][i].abs() <= 1e-9,
                            "output {i} dir {dir}: {}",
                            cds[1][i]
                        );
                        continue;
                    }
                    let Some(pair) = (0..steps.len() - 1)
                        .find(|&p| (cds[p][i] - cds[p + 1][i]).abs() <= 1e-7 * scale)
                    else {
                        panic!(
                            "alpha {alpha} x0 {x0:?} output {i} dir {dir}: central differences \
                             do not converge: {:?} (dual {})",
                            cds.iter().map(|c| c[i]).collect::<Vec<_>>(),
                            dual[i].eps[dir]
                        );
                    };
                    let reference = cds[pair + 1][i];
                    let err = (dual[i].eps[dir] - reference).abs() / scale;
                    worst = worst.max(err);
                    assert!(
                        err <= 1e-6,
                        "alpha {alpha} x0 {x0:?} output {i} dir {dir}: dual {} vs central {} \
                         ({err:e})",
                        dual[i].eps[dir],
                        reference
                    );
                }
            }
            eprintln!("alpha {alpha}, x0 {x0:?}: worst relative dual-vs-central {worst:.2e}");
        }
    }
}
