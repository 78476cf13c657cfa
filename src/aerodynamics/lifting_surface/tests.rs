//! Validation of the Mach box lifting surface against linear supersonic theory. Every test
//! names its reference and prints what it measured.

use super::*;
use std::f64::consts::PI;

type C = Complex<f64>;

fn beta(mach: f64) -> f64 {
    (mach * mach - 1.0).sqrt()
}

fn rect(c: f64, b: f64) -> Planform {
    Planform {
        root_chord: c,
        tip_chord: c,
        span: b,
        sweep_le_rad: 0.0,
    }
}

fn atm() -> Planform {
    Planform::from_fin(&crate::geometry::fin::Planform::default())
}

/// N boxes, one grid (no extrapolation).
fn params(n: usize) -> LiftingSurfaceParams {
    LiftingSurfaceParams {
        chordwise_boxes: n,
        extrapolate: false,
        ..Default::default()
    }
}

/// N boxes, extrapolated with N/2.
fn extrapolated(n: usize) -> LiftingSurfaceParams {
    LiftingSurfaceParams {
        chordwise_boxes: n,
        ..Default::default()
    }
}

/// Shape 0: unit incidence h = −x (nose up); shape 1: normal-force weight Φ = 1.
fn incidence_and_weight(j: usize, x: f64, _y: f64) -> (f64, f64) {
    if j == 0 {
        (-x, -1.0)
    } else {
        (1.0, 0.0)
    }
}

/// Steady C_Lα = Q(Φ = 1, h = −x)/S \[1/rad\].
fn cl_alpha(p: Planform, mach: f64, prm: &LiftingSurfaceParams) -> f64 {
    let s = LiftingSurface::new(p, mach, prm).unwrap();
    let mut solver = s.prepare(2, &incidence_and_weight).unwrap();
    solver.generalised_forces(0.0).unwrap().q_3d[(1, 0)].re / p.area()
}

fn rel(a: f64, b: f64) -> f64 {
    a / b - 1.0
}

// ---------------------------------------------------------------------------------------
// 1. Rectangular fin on a wall, supersonic edges, b ≥ c/β: the tip Mach cone carries half
//    the 2-D loading on average, C_Lα = (4/β)(1 − c/(4βb)) exactly (Bonney, J. Aeronaut.
//    Sci. 14, 1947; Ashley & Landahl, Aerodynamics of Wings and Bodies, §8.3).
// ---------------------------------------------------------------------------------------
#[test]
fn rectangular_fin_lift_curve_slope() {
    let (c, b) = (0.1, 0.22);
    println!("rectangular fin c = {c} m, b = {b} m: C_Lα vs (4/β)(1 − c/(4βb))");
    println!("  M    N   one grid    error %   extrapolated (N, N/2)  error %");
    for mach in [1.5, 2.0, 3.0] {
        let be = beta(mach);
        let exact = 4.0 / be * (1.0 - c / (4.0 * be * b));
        let mut errors = Vec::new();
        for n in [8, 12, 16, 24, 32, 48] {
            let cl = cl_alpha(rect(c, b), mach, &params(n));
            let cx = cl_alpha(rect(c, b), mach, &extrapolated(n));
            errors.push(rel(cl, exact));
            println!(
                "  {mach:.1}  {n:2}  {cl:.6}  {:+.3}    {cx:.6}              {:+.4}",
                100.0 * rel(cl, exact),
                100.0 * rel(cx, exact)
            );
        }
        let cl = cl_alpha(rect(c, b), mach, &LiftingSurfaceParams::default());
        println!(
            "  exact {exact:.6}; default (N = 24, extrapolated): {:+.4} %",
            100.0 * rel(cl, exact)
        );
        assert!(rel(cl, exact).abs() < 0.001);
        // one grid: first-order convergence from above, monotone, N = 48 within 0.2 %
        assert!(errors
            .windows(2)
            .all(|w| w[1].abs() < w[0].abs() && w[1] > 0.0));
        assert!(errors[5] < 0.002);
    }
}

// ---------------------------------------------------------------------------------------
// 2. Swept fin with a supersonic leading edge: between the root (apex) and tip Mach cones
//    the loading is that of the infinite swept wing, Δp/(qα) = 4/√(M² − sec²Λ) (the
//    normal-Mach-number Ackeret result; Jones & Cohen, High Speed Wing Theory, 1960, §B.5).
// ---------------------------------------------------------------------------------------
#[test]
fn swept_supersonic_leading_edge_pressure() {
    for (mach, sweep_deg, span) in [(2.0, 45.0, 0.4), (3.0, 60.0, 0.4), (2.51, 30.0, 0.3)] {
        let sweep = f64::to_radians(sweep_deg);
        let p = Planform {
            root_chord: 0.1,
            tip_chord: 0.1,
            span,
            sweep_le_rad: sweep,
        };
        let be = beta(mach);
        let exact = 4.0 / (mach * mach - 1.0 / sweep.cos().powi(2)).sqrt();
        let s = LiftingSurface::new(p, mach, &LiftingSurfaceParams::default()).unwrap();
        let g = s.grid();
        let mut solver = s.prepare(1, &|_, x, _| (-x, -1.0)).unwrap();
        solver.solve(0.0).unwrap();
        let margin = 2.0 * g.dy();
        let x_tip = p.x_le(span);
        let (mut n, mut worst, mut mean, mut rms) = (0, 0.0f64, 0.0, 0.0);
        for bp in solver.pressure(0) {
            let outside_root = bp.y > bp.x / be + margin;
            let outside_tip = span - bp.y > (bp.x - x_tip) / be + margin;
            // the first two boxes behind the edge carry the staircase error of the partial
            // leading-edge boxes (reported below)
            let behind_le = bp.x - p.x_le(bp.y) > 2.0 * g.dx();
            if outside_root && outside_tip && behind_le {
                let e = rel(bp.dp_over_q.re, exact);
                worst = worst.max(e.abs());
                mean += e;
                rms += e * e;
                n += 1;
            }
        }
        mean /= n as f64;
        rms = (rms / n as f64).sqrt();
        println!(
            "M {mach}, Λ {sweep_deg}°: Δp/(qα) exact {exact:.5} (strip 4/β = {:.5}); {n} boxes \
             outside both cones, ≥ 2 boxes behind the LE: error mean {:+.3} %, rms {:.3} %, \
             worst {:.2} %",
            4.0 / be,
            100.0 * mean,
            100.0 * rms,
            100.0 * worst
        );
        // The mean is the swept-wing value; the box-to-box scatter (the staircase of the
        // partial leading-edge boxes, decaying downstream) stays within 2 %.
        assert!(n > 50);
        assert!(mean.abs() < 0.001);
        assert!(rms < 0.01);
        assert!(worst < 0.02);
    }
}

// ---------------------------------------------------------------------------------------
// 3. The 2-D limit: inboard strips of a large-span rectangular fin (outside the tip cone;
//    the wall's images keep the flow 2-D at the root).
// ---------------------------------------------------------------------------------------

/// J_0 and J_1 by their power series (independent of the module's Miller recurrence).
fn j0_j1(z: f64) -> (f64, f64) {
    let q = -0.25 * z * z;
    let (mut t0, mut s0, mut t1, mut s1) = (1.0, 1.0, 0.5 * z, 0.5 * z);
    for k in 1..60 {
        let k = k as f64;
        t0 *= q / (k * k);
        t1 *= q / (k * (k + 1.0));
        s0 += t0;
        s1 += t1;
    }
    (s0, s1)
}

/// Adaptive Simpson quadrature of a complex function on [a, b] to absolute tolerance `tol`.
fn adaptive_simpson(f: &dyn Fn(f64) -> C, a: f64, b: f64, tol: f64) -> C {
    #[allow(clippy::too_many_arguments)] // the recursion carries the end-point values
    fn step(
        f: &dyn Fn(f64) -> C,
        a: f64,
        b: f64,
        fa: C,
        fm: C,
        fb: C,
        whole: C,
        tol: f64,
        depth: u32,
    ) -> C {
        let m = 0.5 * (a + b);
        let (lm, rm) = (0.5 * (a + m), 0.5 * (m + b));
        let (flm, frm) = (f(lm), f(rm));
        let left = (fa + 4.0 * flm + fm) * ((m - a) / 6.0);
        let right = (fm + 4.0 * frm + fb) * ((b - m) / 6.0);
        let delta = left + right - whole;
        if depth == 0 || delta.norm() <= 15.0 * tol {
            left + right + delta / 15.0
        } else {
            step(f, a, m, fa, flm, fm, left, 0.5 * tol, depth - 1)
                + step(f, m, b, fm, frm, fb, right, 0.5 * tol, depth - 1)
        }
    }
    let (fa, fb, fm) = (f(a), f(b), f(0.5 * (a + b)));
    let whole = (fa + 4.0 * fm + fb) * ((b - a) / 6.0);
    step(f, a, b, fa, fm, fb, whole, tol, 40)
}

/// Absolute tolerances of the nested quadrature of [`exact_2d`] (inner: the potential and
/// its slope at x; outer: the weighted pressure integral). Against tolerances 1000× tighter
/// the printed reference values are the same to all six decimals (and the errors to all
/// three digits), far inside the 0.5 % the tests assert, at a twentieth of the cost.
const INNER_TOLERANCE: f64 = 1e-10;
const OUTER_TOLERANCE: f64 = 1e-9;

/// Exact 2-D linear theory (Garrick & Rubinow, NACA TR 846, 1946; Miles 1959, ch. 4):
/// φ̂(x) = −(1/β) ∫_0^x ŵ(ξ) K(x − ξ) dξ, K(u) = e^{−iλu} J_0(κu), λ = ω̄M²/β², κ = ω̄M/β²
/// (the J_0 kernel is the spanwise integral of the 3-D kernel cos(κr)/r), so
/// Δp/q = 4(iω̄φ̂ + φ̂_x), φ̂_x = −(1/β)[ŵ(x) + ∫_0^x ŵ(ξ) K′(x − ξ) dξ]. Returns
/// ∫_0^c Φ Δp/q dx per unit span, by nested adaptive quadrature.
fn exact_2d(
    mach: f64,
    omega_bar: f64,
    c: f64,
    w: &dyn Fn(f64) -> C,
    weight: &dyn Fn(f64) -> f64,
) -> C {
    let be = beta(mach);
    let lam = omega_bar * mach * mach / (be * be);
    let kap = omega_bar * mach / (be * be);
    let i = C::new(0.0, 1.0);
    let k = |u: f64| C::from_polar(1.0, -lam * u) * j0_j1(kap * u).0;
    let dk = |u: f64| {
        let (j0, j1) = j0_j1(kap * u);
        C::from_polar(1.0, -lam * u) * (-i * lam * j0 - kap * j1)
    };
    let dp = |x: f64| {
        if x == 0.0 {
            return -4.0 / be * w(0.0);
        }
        let phi = adaptive_simpson(&|s| w(s) * k(x - s), 0.0, x, INNER_TOLERANCE) * (-1.0 / be);
        let phix =
            (w(x) + adaptive_simpson(&|s| w(s) * dk(x - s), 0.0, x, INNER_TOLERANCE)) * (-1.0 / be);
        (i * omega_bar * phi + phix) * 4.0
    };
    adaptive_simpson(&|x| dp(x) * weight(x), 0.0, c, OUTER_TOLERANCE)
}

/// An inboard-strip 2-D experiment: plunge h = 1 and pitch about mid-chord
/// h = −(x − c/2) (shapes 0, 1), with the lift and mid-chord moment weights restricted to
/// y < y_cut, a column edge outside the tip cone (shapes 2, 3).
struct Strip {
    solver: ModalSolver,
    y_cut: f64,
}

fn strip_2d(mach: f64, c: f64, prm: &LiftingSurfaceParams) -> Strip {
    // Span such that the fine grid has exactly twice the columns of the coarse one, so that
    // the cut y_cut lies on a column edge of both.
    let half = (prm.chordwise_boxes / 2) as f64;
    let k = (3.0 * c / beta(mach).min(1.0) * beta(mach) * half / c).ceil();
    let b = k * c / (beta(mach) * half) * (1.0 - 1e-12);
    let s = LiftingSurface::new(rect(c, b), mach, prm).unwrap();
    let dy = s.coarse_grid().unwrap_or(s.grid()).dy();
    let y_cut = ((b - 1.3 * c / beta(mach)) / dy).floor() * dy;
    assert!(y_cut > 0.2 * b);
    assert!(s
        .coarse_grid()
        .is_none_or(|g| 2 * g.wing_cols() == s.grid().wing_cols()));
    let shapes = move |j: usize, x: f64, y: f64| {
        let inboard = if y < y_cut { 1.0 } else { 0.0 };
        match j {
            0 => (1.0, 0.0),
            1 => (-(x - 0.5 * c), -1.0),
            2 => (inboard, 0.0),
            _ => (-(x - 0.5 * c) * inboard, -inboard),
        }
    };
    Strip {
        solver: s.prepare(4, &shapes).unwrap(),
        y_cut,
    }
}

#[test]
fn two_dimensional_steady_limit_is_ackeret() {
    let c = 0.1;
    for mach in [1.2, 1.5, 2.0, 3.0] {
        let mut st = strip_2d(mach, c, &LiftingSurfaceParams::default());
        let q = st.solver.generalised_forces(0.0).unwrap();
        let be = beta(mach);
        // Ackeret: Δp/q = 4α/β; lift per span 4c/β, mid-chord moment 0 (centre of pressure
        // at mid-chord), pitch moment due to pitch 0.
        let lift = q.q_3d[(2, 1)].re / st.y_cut;
        let moment = q.q_3d[(3, 1)].re / st.y_cut;
        let mut worst = 0.0f64;
        let y_cut = st.y_cut;
        for bp in st.solver.pressure(1).iter().filter(|bp| bp.y < y_cut) {
            worst = worst.max((bp.dp_over_q.re * be / 4.0 - 1.0).abs());
        }
        // inboard, the 3-D march reproduces the strip potential box by box
        let g = st.solver.grid();
        let mut phi_diff = 0.0f64;
        for i in 0..g.rows() {
            for j in 0..g.wing_cols() {
                if g.class(i, j) == BoxClass::Wing && g.box_centre(i, j).1 < y_cut {
                    let (a, b) = (
                        st.solver.potential(1, i, j),
                        st.solver.strip_potential(1, i, j),
                    );
                    phi_diff = phi_diff.max((a - b).norm() / b.norm());
                    assert!(g.wing_area(i, j) > 0.0);
                }
            }
        }
        assert!(phi_diff < 1e-12);
        println!(
            "M {mach}: max |φ_3D/φ_PT1 − 1| inboard {phi_diff:.1e}; inboard lift/(qαc) {:.15} vs 4/β = {:.15}; moment {moment:.1e}; \
             max |Δp β/(4qα) − 1| at box centres {worst:.1e}",
            lift / c,
            4.0 / be
        );
        assert!((lift / c * be / 4.0 - 1.0).abs() < 1e-12);
        assert!(moment.abs() < 1e-13 * c * c);
        assert!(worst < 1e-11);
    }
}

/// (name, weight row, motion column, ŵ(x), Φ(x), power of c in the normalisation)
type Case<'a> = (
    &'a str,
    usize,
    usize,
    &'a dyn Fn(f64) -> C,
    &'a dyn Fn(f64) -> f64,
    i32,
);

#[test]
fn two_dimensional_unsteady_against_exact_theory() {
    let c = 0.1;
    println!("inboard strip vs exact 2-D theory (Garrick & Rubinow kernel), per unit span, /c^n");
    println!("  M    ω̄c   term  Mach box                 exact                    |error|/max|Q|");
    let mut worst_all = 0.0f64;
    for mach in [1.2, 1.5, 2.0, 3.0] {
        let mut st = strip_2d(mach, c, &LiftingSurfaceParams::default());
        for omega_c in [0.1, 0.5, 1.0, 2.0] {
            let wb = omega_c / c;
            let q = st.solver.generalised_forces(wb).unwrap();
            let i = C::new(0.0, 1.0);
            let plunge = |_: f64| i * wb;
            let pitch = |x: f64| -1.0 - i * wb * (x - 0.5 * c);
            let lift = |_: f64| 1.0;
            let moment = |x: f64| -(x - 0.5 * c);
            let cases: [Case; 4] = [
                ("L_h", 2, 0, &plunge, &lift, 1),
                ("L_α", 2, 1, &pitch, &lift, 1),
                ("M_h", 3, 0, &plunge, &moment, 2),
                ("M_α", 3, 1, &pitch, &moment, 2),
            ];
            let exact: Vec<C> = cases
                .iter()
                .map(|&(_, _, _, w, phi, pow)| exact_2d(mach, wb, c, w, phi) / c.powi(pow))
                .collect();
            // errors relative to the largest term of the block at this frequency
            let scale = exact.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for ((name, wi, mj, _, _, pow), exact) in cases.into_iter().zip(exact) {
                let box_value = q.q_3d[(wi, mj)] / st.y_cut / c.powi(pow);
                let err = (box_value - exact).norm() / scale;
                worst_all = worst_all.max(err);
                println!(
                    "  {mach:.1}  {omega_c:.1}  {name}   {:+.6} {:+.6}i   {:+.6} {:+.6}i   {err:.2e}",
                    box_value.re, box_value.im, exact.re, exact.im
                );
                let tol = if omega_c <= 1.0 { 0.005 } else { 0.01 };
                assert!(err < tol, "{name} at M {mach}, ω̄c {omega_c}");
            }
        }
    }
    println!("worst error relative to the largest term: {worst_all:.2e}");
}

// ---------------------------------------------------------------------------------------
// 4. Low frequency: p − p∞ = (ρU/β)[w − (1/(β²U))∫_0^x ∂w/∂t dξ] + O(ω²) (lifting-surface.md)
//    gives the 2-D pitch damping about mid-chord Im(Q_αα)/ω̄ = (c³/3)(2 − M²)/β³ per span,
//    negative (damping) above M = √2 and positive below; strip theory −c³/(3β) always.
// ---------------------------------------------------------------------------------------
#[test]
fn low_frequency_pitch_damping_changes_sign_at_root_two() {
    let c = 0.1;
    let wb = 0.01 / c;
    println!("Im(M_α)/ω̄ per span /c³ at ω̄c = 0.01: Mach box vs (2 − M²)/(3β³); strip vs −1/(3β)");
    for mach in [1.2, 1.3, 2f64.sqrt(), 1.6, 2.0, 3.0] {
        let mut st = strip_2d(mach, c, &LiftingSurfaceParams::default());
        let q = st.solver.generalised_forces(wb).unwrap();
        let be = beta(mach);
        let damping = q.q_3d[(3, 1)].im / wb / st.y_cut / c.powi(3);
        let strip = q.q_pt1[(3, 1)].im / wb / st.y_cut / c.powi(3);
        let exact = (2.0 - mach * mach) / (3.0 * be.powi(3));
        println!(
            "  M {mach:.4}: {damping:+.6} vs {exact:+.6} (error {:.1e}); strip {strip:+.6} vs {:+.6}",
            (damping - exact).abs(),
            -1.0 / (3.0 * be)
        );
        // The damping is the strip part −1/(3β) plus the 3-D/2-D bracket 1/(3β³) (checked
        // to 0.3 % in the bracket test); the strip part carries the O(Δx²) box error
        // (0.4 % at N = 24), so the tolerance is 1 % of the strip part.
        let scale = 1.0 / (3.0 * be);
        assert!((damping - exact).abs() < 0.01 * scale);
        assert!((strip + scale).abs() < 0.01 * scale);
        if mach > 1.45 {
            assert!(damping < 0.0);
        } else if mach < 1.39 {
            assert!(damping > 0.0);
        }
    }
}

// ---------------------------------------------------------------------------------------
// 5. The bracket Q_3D − Q_PT1 vanishes in the 2-D steady limit (same boxes, same sources,
//    same quadrature), and at low frequency it is the first-order term of item 4:
//    ΔQ_ij = (4iω̄/β³) ∫ Φ_i ∫_0^x ŵ_j dξ dx + O(ω̄²).
// ---------------------------------------------------------------------------------------
#[test]
fn bracket_vanishes_in_the_two_dimensional_quasi_steady_limit() {
    let c = 0.1;
    for mach in [1.3, 2.0, 3.0] {
        let mut st = strip_2d(mach, c, &LiftingSurfaceParams::default());
        let be = beta(mach);
        let q = st.solver.generalised_forces(0.0).unwrap();
        let mut worst = 0.0f64;
        for wi in 2..4 {
            for mj in 0..2 {
                let d = (q.q_3d[(wi, mj)] - q.q_pt1[(wi, mj)]).norm();
                worst = worst.max(d / q.q_3d[(2, 1)].norm());
            }
        }
        let wb = 0.001 / c;
        let q = st.solver.generalised_forces(wb).unwrap();
        let bracket = |wi: usize, mj: usize| (q.q_3d[(wi, mj)] - q.q_pt1[(wi, mj)]) / st.y_cut;
        // pitch ŵ = −1 at first order: lift ∫_0^c (−x) dx = −c²/2, moment c³/12
        let lift_exact = C::new(0.0, 4.0 * wb / be.powi(3) * (-0.5 * c * c));
        let moment_exact = C::new(0.0, 4.0 * wb / be.powi(3) * (c.powi(3) / 12.0));
        let (lb, mb) = (bracket(2, 1), bracket(3, 1));
        println!(
            "M {mach}: steady |ΔQ|/|L_α| = {worst:.1e}; ω̄c = 0.001: ΔL_α {:+.3e}{:+.5e}i vs \
             {:+.5e}i, ΔM_α {:+.3e}{:+.5e}i vs {:+.5e}i",
            lb.re, lb.im, lift_exact.im, mb.re, mb.im, moment_exact.im
        );
        assert!(worst < 1e-12);
        assert!((lb - lift_exact).norm() < 0.005 * lift_exact.norm());
        assert!((mb - moment_exact).norm() < 0.005 * moment_exact.norm());
    }
}

// ---------------------------------------------------------------------------------------
// 6. Delta wings (tip chord 0, unswept trailing edge), apex half-angle ε, tan ε = b/c_r:
//    subsonic leading edge (β tan ε < 1): C_Lα = 2π tan ε / E(√(1 − β² tan² ε)) (Stewart,
//    Q. Appl. Math. 4, 1946; Brown, NACA TN 1183); supersonic leading edge: 4/β (Puckett,
//    J. Aeronaut. Sci. 13, 1946). The same planform in reverse flow (unswept supersonic
//    leading edge, forward-swept subsonic trailing edge, the wake) has the same C_Lα by the
//    reverse-flow theorem (Brown 1949; Flax, J. Aeronaut. Sci. 19, 1952).
// ---------------------------------------------------------------------------------------
#[test]
fn delta_wings_subsonic_and_supersonic_leading_edges() {
    // (M, tan ε, reference): E from mpmath 1.3 ellipe at 30 digits.
    #[allow(clippy::excessive_precision)]
    let cases = [
        (
            2f64.sqrt(),
            0.5,
            2.5940935696405694524,
            "subsonic LE, βtanε = 0.50",
        ),
        (
            1.2,
            30f64.to_radians().tan(),
            3.1794666742101774922,
            "subsonic LE, βtanε = 0.38",
        ),
        (1.2, 0.3, 1.7950380756636302243, "subsonic LE, βtanε = 0.20"),
        (3.0, 0.5, 4.0 / 8f64.sqrt(), "supersonic LE, βtanε = 1.41"),
    ];
    for (mach, tan_eps, exact, label) in cases {
        let c = 0.1;
        let forward = Planform {
            root_chord: c,
            tip_chord: 0.0,
            span: c * tan_eps,
            sweep_le_rad: (1.0 / tan_eps).atan(),
        };
        let reverse = Planform {
            sweep_le_rad: 0.0,
            ..forward
        };
        println!("delta {label}, M {mach:.4}: exact C_Lα {exact:.5}; errors in %");
        println!("   N   forward  extrapolated   reverse  extrapolated");
        for n in [16, 24, 32, 48, 64] {
            let e = |p: Planform, prm: LiftingSurfaceParams| {
                100.0 * rel(cl_alpha(p, mach, &prm), exact)
            };
            println!(
                "  {n:2}   {:+.2}    {:+.2}          {:+.2}    {:+.2}",
                e(forward, params(n)),
                e(forward, extrapolated(n)),
                e(reverse, params(n)),
                e(reverse, extrapolated(n))
            );
        }
        let d = LiftingSurfaceParams::default();
        let (f, r) = (cl_alpha(forward, mach, &d), cl_alpha(reverse, mach, &d));
        println!(
            "  default: forward {:+.2} %, reverse {:+.2} %",
            100.0 * rel(f, exact),
            100.0 * rel(r, exact)
        );
        // subsonic leading edge: the error depends on how the edge cuts the boxes (not
        // regular in N, no extrapolation); supersonic: 0.1 %
        let tol = if tan_eps * beta(mach) < 0.3 {
            0.05
        } else if tan_eps * beta(mach) < 1.0 {
            0.03
        } else {
            0.001
        };
        assert!(rel(f, exact).abs() < tol, "forward {label}");
        assert!(rel(r, exact).abs() < tol, "reverse {label}");
    }
}

// ---------------------------------------------------------------------------------------
// 7. Convergence with box count, and reciprocity.
// ---------------------------------------------------------------------------------------

/// Smooth test shapes on the ATM planform: first bending, first torsion about mid-chord.
fn atm_shapes(j: usize, x: f64, y: f64) -> (f64, f64) {
    let b = 0.22;
    let t = 30f64.to_radians().tan();
    let eta = y / b;
    let xm = x - y * t - 0.05;
    match j {
        0 => (eta * eta * (3.0 - eta) / 2.0, 0.0),
        1 => (-xm * eta * (2.0 - eta), -eta * (2.0 - eta)),
        2 => (-x, -1.0),
        _ => (1.0, 0.0),
    }
}

/// Δx of the grid of N boxes.
fn box_size(p: Planform, mach: f64, n: usize) -> f64 {
    LiftingSurface::new(p, mach, &params(n))
        .unwrap()
        .grid()
        .dx()
}

/// First-order Richardson limit in Δx from the values on grids of N_c and N_f boxes.
fn richardson(p: Planform, mach: f64, n_c: usize, n_f: usize, v_c: f64, v_f: f64) -> f64 {
    let (hc, hf) = (box_size(p, mach, n_c), box_size(p, mach, n_f));
    v_f + (v_f - v_c) * hf / (hc - hf)
}

#[test]
fn convergence_of_lift_and_gafs_with_box_count() {
    let p = atm();
    println!("ATM wing (c = 0.1, b = 0.22, Λ 30°): steady C_Lα, area-fraction vs centre-in/out");
    println!("   M     N   area fraction   centre in/out");
    for mach in [1.3, 2.51, 4.0] {
        let mut af = Vec::new();
        for n in [8, 12, 16, 24, 32, 48, 64] {
            let a = cl_alpha(p, mach, &params(n));
            let ci = cl_alpha(
                p,
                mach,
                &LiftingSurfaceParams {
                    partial_boxes: PartialBoxRule::CentreInOut,
                    ..params(n)
                },
            );
            println!("  {mach:.2}  {n:2}   {a:.5}         {ci:.5}");
            af.push((n, a, ci));
        }
        // Richardson limit of the first-order error from N = 32, 64 (in the box size Δx)
        let limit = richardson(p, mach, 32, 64, af[4].1, af[6].1);
        let d = cl_alpha(p, mach, &LiftingSurfaceParams::default());
        let spread_centre = af.iter().map(|r| rel(r.2, limit).abs()).fold(0.0, f64::max);
        println!(
            "  M {mach}: Richardson limit {limit:.5}; default (N 24 + 12): {:+.3} %; one grid \
             N 24: {:+.3} %; centre-in/out worst {:.2} % (N 8–64), area fraction N 8: {:+.2} %",
            100.0 * rel(d, limit),
            100.0 * rel(af[3].1, limit),
            100.0 * spread_centre,
            100.0 * rel(af[0].1, limit)
        );
        assert!(rel(d, limit).abs() < 0.001);
        assert!(rel(af[0].1, limit).abs() < 0.03);
        // The 3-D correction ΔC_Lα = C_Lα,3D − C_Lα,PT1, what the product applies.
        let bracket = |prm: &LiftingSurfaceParams| {
            let s = LiftingSurface::new(p, mach, prm).unwrap();
            let q = s
                .prepare(4, &atm_shapes)
                .unwrap()
                .generalised_forces(0.0)
                .unwrap();
            (q.q_3d[(3, 2)] - q.q_pt1[(3, 2)]).re / p.area()
        };
        let (b32, b64) = (bracket(&params(32)), bracket(&params(64)));
        let b_limit = richardson(p, mach, 32, 64, b32, b64);
        print!("  ΔC_Lα (limit {b_limit:+.5}), error % one grid / extrapolated:");
        for n in [12, 16, 24, 32, 48] {
            print!(
                "  N {n}: {:+.1} / {:+.2}",
                100.0 * rel(bracket(&params(n)), b_limit),
                100.0 * rel(bracket(&extrapolated(n)), b_limit)
            );
        }
        println!();
        assert!(rel(bracket(&LiftingSurfaceParams::default()), b_limit).abs() < 0.01);
    }

    // A 2 × 2 GAF block of the smooth shapes (bending, torsion) at M 2.51, ω̄ = 10/m.
    println!("ATM M 2.51, ω̄ = 10 1/m: GAF Q_ij/q∞ [m²] of bending (0) and torsion (1)");
    let mut results = Vec::new();
    for n in [12, 16, 24, 32, 48, 64] {
        let s = LiftingSurface::new(p, 2.51, &params(n)).unwrap();
        let mut solver = s.prepare(4, &atm_shapes).unwrap();
        let q = solver.generalised_forces(10.0).unwrap().q_3d;
        println!(
            "  N {n:2}: Q00 {:+.4e}{:+.4e}i  Q01 {:+.4e}{:+.4e}i  Q10 {:+.4e}{:+.4e}i  Q11 {:+.4e}{:+.4e}i",
            q[(0, 0)].re, q[(0, 0)].im, q[(0, 1)].re, q[(0, 1)].im,
            q[(1, 0)].re, q[(1, 0)].im, q[(1, 1)].re, q[(1, 1)].im
        );
        results.push(q);
    }
    let limit = |i: usize, j: usize| {
        let (h32, h64) = (box_size(p, 2.51, 32), box_size(p, 2.51, 64));
        results[5][(i, j)] + (results[5][(i, j)] - results[3][(i, j)]) * (h64 / (h32 - h64))
    };
    let s = LiftingSurface::new(p, 2.51, &LiftingSurfaceParams::default()).unwrap();
    let q = s
        .prepare(4, &atm_shapes)
        .unwrap()
        .generalised_forces(10.0)
        .unwrap()
        .q_3d;
    let norm = (0..2)
        .flat_map(|i| (0..2).map(move |j| (i, j)))
        .map(|(i, j)| limit(i, j).norm())
        .fold(0.0, f64::max);
    for i in 0..2 {
        for j in 0..2 {
            let e = (q[(i, j)] - limit(i, j)).norm() / norm;
            println!(
                "  default N: Q{i}{j} error vs Richardson limit {:.2} % of max|Q|",
                100.0 * e
            );
            assert!(e < 0.01);
        }
    }
}

// Reverse-flow theorem (Flax, J. Aeronaut. Sci. 19 and 20, 1952–53; steady and harmonic):
// ∬ Δp[w_1] w_2 dS = ∬ Δp^R[w_2] w_1 dS. For a rectangular fin the reversed flow over the
// mirrored fin x → c − x is a forward flow over the same fin, so
// Q(Φ = b)[ŵ = a] = Q(Φ = ã)[ŵ = b̃] with ˜ the mirror image. The tip cone and the
// diaphragm make it a 3-D check.
#[test]
fn reverse_flow_reciprocity_on_a_rectangular_fin() {
    let (c, b) = (0.1, 0.15);
    for mach in [1.5, 2.5] {
        for omega_c in [0.0, 0.5] {
            // shapes: 0 ŵ = a = 1; 1 ŵ = b̃ = (c − x)/c (given directly as ∂h/∂x with h = 0,
            // a downwash distribution); weights 2: Φ = b = x/c, 3: Φ = ã = 1.
            let shapes = move |j: usize, x: f64, _y: f64| match j {
                0 => (0.0, 1.0),
                1 => (0.0, (c - x) / c),
                2 => (x / c, 1.0 / c),
                _ => (1.0, 0.0),
            };
            println!("rectangle c {c}, b {b}, M {mach}, ω̄c {omega_c}:");
            let mut prev = f64::INFINITY;
            for n in [12, 24, 48] {
                let s = LiftingSurface::new(rect(c, b), mach, &params(n)).unwrap();
                let q = s
                    .prepare(4, &shapes)
                    .unwrap()
                    .generalised_forces(omega_c / c)
                    .unwrap()
                    .q_3d;
                let (lhs, rhs) = (q[(2, 0)], q[(3, 1)]);
                let e = (lhs - rhs).norm() / lhs.norm();
                println!(
                    "  N {n}: ∬Δp[a]b = {:+.6e}{:+.6e}i, ∬Δp[b̃]ã = {:+.6e}{:+.6e}i, rel. diff {e:.2e}",
                    lhs.re, lhs.im, rhs.re, rhs.im
                );
                assert!(e < prev);
                prev = e;
            }
            assert!(prev < 0.005);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Input validation and behaviour at the limits.
// ---------------------------------------------------------------------------------------
#[test]
fn invalid_input_is_a_typed_error_naming_the_limit() {
    let p = atm();
    let e = LiftingSurface::new(p, 1.0, &params(16)).unwrap_err();
    println!("{e}");
    assert!(matches!(e, LiftingSurfaceError::Mach { .. }));
    let e = LiftingSurface::new(p, 2.0, &params(2)).unwrap_err();
    println!("{e}");
    assert!(e.to_string().contains("chordwise_boxes") && e.to_string().contains("[4, 400]"));
    let s = LiftingSurface::new(p, 2.0, &params(16)).unwrap();
    let e = s.prepare(0, &incidence_and_weight).unwrap_err();
    println!("{e}");
    let e = s.prepare(1, &|_, _, _| (f64::NAN, 0.0)).unwrap_err();
    println!("{e}");
    assert!(matches!(e, LiftingSurfaceError::NonFiniteShape { .. }));
    let mut solver = s.prepare(2, &incidence_and_weight).unwrap();
    let max = s.max_omega_over_u();
    assert!(solver.generalised_forces(max).is_ok());
    let e = solver.generalised_forces(1.01 * max).unwrap_err();
    println!("{e}");
    assert!(matches!(e, LiftingSurfaceError::Frequency { .. }));
    assert!(solver.generalised_forces(-1.0).is_err());
}

// The shape closure is only called on the closed planform.
#[test]
fn shapes_are_sampled_on_the_planform_only() {
    for (p, mach) in [
        (atm(), 1.3),
        (
            Planform {
                root_chord: 0.1,
                tip_chord: 0.03,
                span: 0.15,
                sweep_le_rad: 55f64.to_radians(),
            },
            1.2,
        ),
    ] {
        let s = LiftingSurface::new(p, mach, &params(16)).unwrap();
        let tol = 1e-12;
        let shape = |_: usize, x: f64, y: f64| {
            assert!(
                (-tol..=p.span + tol).contains(&y) && x >= p.x_le(y) - tol && x <= p.x_te(y) + tol,
                "sampled off the planform at ({x}, {y})"
            );
            (1.0, 0.0)
        };
        let solver = s.prepare(1, &shape).unwrap();
        println!(
            "M {mach}: {} samples, {} computed boxes",
            solver.grid().sample_count(),
            solver.grid().computed_boxes()
        );
    }
}

// ---------------------------------------------------------------------------------------
// Performance: the ATM wing, m = 9 shapes (6 smooth modes, incidence, 2 weights),
// 10 frequencies, at the default box count.
// ---------------------------------------------------------------------------------------
fn nine_shapes(j: usize, x: f64, y: f64) -> (f64, f64) {
    let (b, c) = (0.22, 0.1);
    let t = 30f64.to_radians().tan();
    let eta = y / b;
    let xi = (x - y * t) / c - 0.5;
    let bend = |k: f64| ((k * PI * eta / 2.0).sin(), 0.0);
    match j {
        0 => bend(1.0),
        1 => bend(3.0),
        2 => (bend(1.0).0 * xi, bend(1.0).0 / c),
        3 => (bend(3.0).0 * xi, bend(3.0).0 / c),
        4 => (eta * xi * xi, eta * 2.0 * xi / c),
        5 => (
            eta * eta * (PI * xi).cos(),
            -eta * eta * PI / c * (PI * xi).sin(),
        ),
        6 => (-x, -1.0),
        7 => (1.0, 0.0),
        _ => (-x, -1.0),
    }
}

#[test]
fn performance_atm_nine_shapes_ten_frequencies() {
    let p = atm();
    for mach in [2.51, 1.3, 4.0] {
        let mut times = Vec::new();
        let mut boxes = 0;
        for _ in 0..5 {
            let t0 = std::time::Instant::now();
            let s = LiftingSurface::new(p, mach, &LiftingSurfaceParams::default()).unwrap();
            let mut solver = s.prepare(9, &nine_shapes).unwrap();
            assert_eq!(solver.shape_count(), 9);
            let (mut q3, mut q1) = (DMatrix::zeros(9, 9), DMatrix::zeros(9, 9));
            let max = s.max_omega_over_u().min(60.0);
            for k in 0..10 {
                solver
                    .generalised_forces_into(max * k as f64 / 9.0, &mut q3, &mut q1)
                    .unwrap();
            }
            times.push(t0.elapsed().as_secs_f64());
            boxes = s.grid().computed_boxes();
        }
        times.sort_by(f64::total_cmp);
        println!(
            "ATM M {mach}: {boxes} boxes, 9 shapes x 10 frequencies: median {:.3} s (min {:.3}, max {:.3})",
            times[2], times[0], times[4]
        );
        assert!(times[2] < 3.0);
    }
}

// A campaign of pseudo-random fins (sweep 0–60°, M 1.2–5 weighted to the low end, taper 0–1,
// span 0.5–3 chords), at the default settings: every case solves, subsonic leading and
// trailing edges occur, the steady lift is positive and within a factor of two of the strip
// value (tip and apex relief, swept-edge gain), and the forces at the highest accepted
// frequency are finite.
#[test]
fn campaign_of_random_fins() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut subsonic_le, mut subsonic_te) = (0, 0);
    for case in 0..32 {
        let c = 0.1;
        let p = Planform {
            root_chord: c,
            tip_chord: c * next(),
            span: c * (0.5 + 2.5 * next()),
            sweep_le_rad: (60.0 * next()).to_radians(),
        };
        let mach = 1.2 + 3.8 * next().powi(3);
        let s = LiftingSurface::new(p, mach, &LiftingSurfaceParams::default()).unwrap();
        subsonic_le += s.grid().leading_edge_subsonic() as usize;
        subsonic_te += s.grid().trailing_edge_subsonic() as usize;
        let mut solver = s.prepare(2, &incidence_and_weight).unwrap();
        let q0 = solver.generalised_forces(0.0).unwrap();
        let ratio = q0.q_3d[(1, 0)].re / q0.q_pt1[(1, 0)].re;
        let qmax = solver.generalised_forces(s.max_omega_over_u()).unwrap();
        let finite = qmax
            .q_3d
            .iter()
            .chain(qmax.q_pt1.iter())
            .all(|v| v.re.is_finite() && v.im.is_finite());
        println!(
            "case {case:2}: M {mach:.2} Λ {:4.1}° taper {:.2} b/c {:.2} LE {} TE {}: C_L,3D/C_L,PT1 {ratio:.3}",
            p.sweep_le_rad.to_degrees(),
            p.tip_chord / c,
            p.span / c,
            if s.grid().leading_edge_subsonic() { "sub" } else { "sup" },
            if s.grid().trailing_edge_subsonic() { "sub" } else { "sup" },
        );
        assert!(finite);
        assert!(ratio > 0.3 && ratio < 2.0, "case {case}");
    }
    println!("{subsonic_le} subsonic leading edges, {subsonic_te} subsonic trailing edges");
    assert!(subsonic_le > 0 && subsonic_te > 0);
}
