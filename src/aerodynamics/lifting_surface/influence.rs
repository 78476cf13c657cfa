//! Box influence coefficients of the Mach box method (Pines, Dugundji & Neuringer 1955;
//! Zartarian & Hsu 1955; Donato & Huhn 1968; the NASTRAN CAERO3 Mach box).
//!
//! The upper-surface potential of a harmonic (e^{iωt}) downwash w on the plane z = 0 is
//!
//! φ(x, y) = −(1/π) ∬ w(ξ, η) e^{−iλ(x−ξ)} cos(κ r)/r dξ dη,  r = √((x−ξ)² − β²(y−η)²),
//!
//! over the forward Mach cone, λ = ωM²/(Uβ²), κ = ωM/(Uβ²) (the convected wave equation
//! becomes, with φ = ψ e^{−iλx}, the Klein–Gordon equation ψ_xx − (ψ_yy + ψ_zz)/β² + κ²ψ = 0,
//! whose retarded source solution is cos(κr)/r). In box units x̄ = x/Δx, ȳ = βy/Δx = y/Δy,
//! with k̄ = λΔx and k̄_M = κΔx = k̄/M, a box of unit downwash at offset (ℓ, m) upstream
//! gives at the receiving box centre
//!
//! C(ℓ, m) = −(Δy/π) ∫_{max(ℓ−½,0)}^{ℓ+½} e^{−ik̄x̄} G_m(x̄) dx̄,
//! G_m(x̄) = ∫_{θ_l}^{θ_r} cos(k̄_M x̄ cos θ) dθ
//!        = J_0(z)(θ_r − θ_l) + Σ_{n≥1} (−1)ⁿ J_{2n}(z)(sin 2nθ_r − sin 2nθ_l)/n,  z = k̄_M x̄,
//!
//! (ȳ = x̄ sin θ; A&S 9.1.44), θ_{r,l} = asin((m ± ½)/x̄) clipped to ±π/2 (the Mach lines).
//! C(ℓ, −m) = C(ℓ, m) and C(ℓ, m) = 0 for |m| > ℓ; the self box is
//! C(0, 0) = −(Δy/2) ∫_0^1 e^{−ik̄s/2} J_0(k̄_M s/2) ds.
//!
//! * Steady (k̄ = 0), in closed form with ∫ asin(c/x) dx = x asin(c/x) + c ln(x + √(x² − c²)).
//! * Harmonic: G_m has square-root kinks where a Mach line crosses a box corner,
//!   x̄ = |m ± ½|, which are always ends of the interval [ℓ − ½, ℓ + ½]; the substitution
//!   x̄ = a + (b − a)(3u² − 2u³) (dx̄ ∝ u(1 − u) du) makes the integrand smooth at both ends,
//!   and Gauss–Legendre in u then converges spectrally. The Bessel orders are evaluated once
//!   per quadrature abscissa and shared by all m of the row ℓ.
//!
//! The strip (Ackeret + first-order piston) counterpart on the same boxes is the 1-D kernel
//! φ_PT1(x) = −(1/β) ∫_0^x w(ξ) e^{−iω(x−ξ)/U} dξ (so that iωφ + Uφ_x = −Uw/β, i.e.
//! Δp = −(2ρU/β) w): P(ℓ) = −Δy ∫_{max(ℓ−½,0)}^{ℓ+½} e^{−iq x̄} dx̄ with q = ωΔx/U.

use super::bessel::{bessel_j_orders, order_for_full_precision};
use nalgebra::Complex;
use std::f64::consts::{FRAC_PI_2, PI};

type C64 = Complex<f64>;

/// Gauss–Legendre rule on [0, 1].
#[derive(Clone, Debug)]
pub struct GaussLegendre {
    /// Abscissae in (0, 1).
    pub nodes: Vec<f64>,
    /// Weights, summing to 1.
    pub weights: Vec<f64>,
}

impl GaussLegendre {
    /// The n-point rule (Newton iteration on P_n from the Chebyshev-like first guesses).
    pub fn new(n: usize) -> Self {
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        for i in 0..n {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                // p1 = P_n(x), p0 = P_{n−1}(x)
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            nodes[i] = 0.5 * (1.0 - x);
            weights[i] = 1.0 / ((1.0 - x * x) * dp * dp);
        }
        Self { nodes, weights }
    }
}

/// Index of C(ℓ, m), 0 ≤ m ≤ ℓ, in the packed triangle.
#[inline]
pub fn packed_index(l: usize, m: usize) -> usize {
    l * (l + 1) / 2 + m
}

/// Antiderivative F_c(x) of asin(min(c/x, 1)) for x > 0, continuous at x = |c|, odd in c.
fn asin_antiderivative(c: f64, x: f64) -> f64 {
    let a = c.abs();
    let v = if x <= a {
        FRAC_PI_2 * x
    } else if a == 0.0 {
        0.0
    } else {
        x * (a / x).asin() + a * ((x + (x * x - a * a).sqrt()) / a).ln()
    };
    v.copysign(c)
}

/// Steady C(ℓ, m) / Δy in closed form.
pub fn steady_coefficient(l: usize, m: usize) -> f64 {
    if m > l {
        return 0.0;
    }
    let a = (l as f64 - 0.5).max(0.0);
    let b = l as f64 + 0.5;
    let (yr, yl) = (m as f64 + 0.5, m as f64 - 0.5);
    let f = |x: f64| asin_antiderivative(yr, x) - asin_antiderivative(yl, x);
    -(f(b) - f(a)) / PI
}

/// The influence table for one frequency: C(ℓ, m) for 0 ≤ m ≤ ℓ ≤ L and the strip
/// kernel P(ℓ), with the scratch memory for their evaluation (allocated once).
#[derive(Clone, Debug)]
pub struct InfluenceTable {
    max_lag: usize,
    coefficients: Vec<C64>,
    strip: Vec<C64>,
    rule: GaussLegendre,
    bessel: Vec<f64>,
    edge: Vec<C64>,
}

impl InfluenceTable {
    /// A table for lags ℓ = 0..=`max_lag`, harmonic integrals by an n-point rule, with the
    /// Bessel scratch sized for k̄_M up to `max_kbar_m` (so that solves up to that frequency
    /// allocate nothing).
    pub fn new(max_lag: usize, quadrature_points: usize, max_kbar_m: f64) -> Self {
        let orders = order_for_full_precision(max_kbar_m * (max_lag as f64 + 0.5));
        Self {
            max_lag,
            coefficients: vec![C64::new(0.0, 0.0); packed_index(max_lag + 1, 0)],
            strip: vec![C64::new(0.0, 0.0); max_lag + 1],
            rule: GaussLegendre::new(quadrature_points),
            bessel: Vec::with_capacity(orders + 1),
            edge: vec![C64::new(0.0, 0.0); max_lag + 2],
        }
    }

    /// Row ℓ of the triangle: C(ℓ, 0..=ℓ) \[m\] (potential φ/U at the receiving centre per
    /// unit normalised downwash w/U of the sending box).
    #[inline]
    pub fn row(&self, l: usize) -> &[C64] {
        &self.coefficients[packed_index(l, 0)..packed_index(l + 1, 0)]
    }

    /// C(ℓ, m) for any sign of m (zero outside the Mach cone) \[m\].
    pub fn coefficient(&self, l: usize, m: i64) -> C64 {
        let m = m.unsigned_abs() as usize;
        if m > l {
            C64::new(0.0, 0.0)
        } else {
            self.coefficients[packed_index(l, m)]
        }
    }

    /// Strip kernel P(ℓ) \[m\].
    #[inline]
    pub fn strip(&self, l: usize) -> C64 {
        self.strip[l]
    }

    /// Fills the table for box widths `dy` \[m\], kernel frequencies `kbar` = λΔx and
    /// `kbar_m` = κΔx, and strip phase per box `q` = ωΔx/U. `kbar = kbar_m = q = 0` is the
    /// steady case, in closed form.
    pub fn compute(&mut self, dy: f64, kbar: f64, kbar_m: f64, q: f64) {
        for l in 0..=self.max_lag {
            let a = (l as f64 - 0.5).max(0.0);
            let b = l as f64 + 0.5;
            self.strip[l] = -dy * exp_integral(q, a, b);
        }
        if kbar == 0.0 && kbar_m == 0.0 {
            for l in 0..=self.max_lag {
                for m in 0..=l {
                    self.coefficients[packed_index(l, m)] =
                        C64::new(dy * steady_coefficient(l, m), 0.0);
                }
            }
        } else {
            for l in 0..=self.max_lag {
                self.harmonic_row(l, dy, kbar, kbar_m);
            }
        }
    }

    /// C(ℓ, 0..=ℓ) by quadrature (also used in the tests for the steady case, against the
    /// closed form).
    fn harmonic_row(&mut self, l: usize, dy: f64, kbar: f64, kbar_m: f64) {
        let a = (l as f64 - 0.5).max(0.0);
        let b = l as f64 + 0.5;
        let n_order = order_for_full_precision(kbar_m * b);
        let n_terms = n_order / 2;
        self.bessel.resize(2 * n_terms + 1, 0.0);
        let start = packed_index(l, 0);
        let row = &mut self.coefficients[start..start + l + 1];
        row.fill(C64::new(0.0, 0.0));
        for (&u, &wu) in self.rule.nodes.iter().zip(&self.rule.weights) {
            let x = a + (b - a) * u * u * (3.0 - 2.0 * u);
            let jac = 6.0 * (b - a) * u * (1.0 - u);
            bessel_j_orders(kbar_m * x, &mut self.bessel);
            // S(y) = J_0 θ(y) + Σ (−1)ⁿ J_2n sin(2nθ(y))/n at the box edges y = e − ½,
            // e = 0..=ℓ+1; the edge y = −½ of m = 0 is −S(½).
            for e in 0..=l + 1 {
                let y = e as f64 - 0.5;
                let s = (y / x).clamp(-1.0, 1.0);
                let c = (1.0 - s * s).max(0.0).sqrt();
                let theta = s.asin();
                // sin 2nθ by the recurrence sin(2(n+1)θ) = 2 cos 2θ sin 2nθ − sin(2(n−1)θ)
                let (s2, c2) = (2.0 * s * c, 1.0 - 2.0 * s * s);
                let (mut sin_prev, mut sin_n) = (0.0, s2);
                let mut sum = self.bessel[0] * theta;
                let mut sign = -1.0;
                for n in 1..=n_terms {
                    sum += sign * self.bessel[2 * n] * sin_n / n as f64;
                    let next = 2.0 * c2 * sin_n - sin_prev;
                    sin_prev = sin_n;
                    sin_n = next;
                    sign = -sign;
                }
                self.edge[e] = C64::new(sum, 0.0);
            }
            let phase = C64::from_polar(wu * jac, -kbar * x);
            for (m, v) in row.iter_mut().enumerate() {
                let lower = if m == 0 { -self.edge[1] } else { self.edge[m] };
                *v += phase * (self.edge[m + 1] - lower);
            }
        }
        for v in row.iter_mut() {
            *v *= -dy / PI;
        }
    }
}

/// ∫_a^b e^{−iqx} dx, stable as q → 0.
fn exp_integral(q: f64, a: f64, b: f64) -> C64 {
    let h = 0.5 * (b - a);
    let t = q * h;
    let sinc = if t.abs() < 1e-4 {
        1.0 - t * t / 6.0
    } else {
        t.sin() / t
    };
    C64::from_polar(2.0 * h * sinc, -q * 0.5 * (a + b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials() {
        let g = GaussLegendre::new(8);
        for p in 0..16 {
            let s: f64 = g
                .nodes
                .iter()
                .zip(&g.weights)
                .map(|(x, w)| w * x.powi(p))
                .sum();
            assert!((s - 1.0 / (p as f64 + 1.0)).abs() < 1e-14, "x^{p}: {s}");
        }
    }

    // The 2-D sum rule: Σ_m C(ℓ, m) over all m is the box integral of the 2-D kernel,
    // −(Δy/π) ∫ π dx̄ = −Δy per full row (½ for the self row): φ = −(1/β)∫w dξ (Ackeret).
    #[test]
    fn steady_closed_form_rows_sum_to_the_two_dimensional_kernel() {
        assert_eq!(steady_coefficient(0, 0), -0.5);
        for l in 1..60 {
            let s: f64 = steady_coefficient(l, 0)
                + 2.0 * (1..=l).map(|m| steady_coefficient(l, m)).sum::<f64>();
            assert!((s + 1.0).abs() < 1e-13, "row {l}: {s}");
        }
        // C(1,0) by hand: −(1/π)∫_{1/2}^{3/2} 2 asin(1/(2x)) dx
        let f = |x: f64| 2.0 * (x * (0.5 / x).asin() + 0.5 * (x + (x * x - 0.25).sqrt()).ln());
        let c10 = -(f(1.5) - f(0.5)) / PI;
        println!(
            "C(1,0)/Δy = {:.15} (hand {c10:.15})",
            steady_coefficient(1, 0)
        );
        assert!((steady_coefficient(1, 0) - c10).abs() < 1e-15);
    }

    // The harmonic quadrature path at zero frequency against the closed form: measures the
    // quadrature error of the kinked integrands after the end-point substitution.
    #[test]
    fn quadrature_reproduces_the_steady_closed_form() {
        let mut t = InfluenceTable::new(60, 10, 0.0);
        for l in 0..=60 {
            t.harmonic_row(l, 1.0, 0.0, 0.0);
        }
        let mut worst: f64 = 0.0;
        for l in 0..=60 {
            for m in 0..=l {
                let e = (t.coefficient(l, m as i64).re - steady_coefficient(l, m)).abs();
                worst = worst.max(e);
            }
        }
        println!("10-point rule vs closed form, ℓ ≤ 60: max |ΔC/Δy| = {worst:.2e}");
        assert!(worst < 1e-9);
    }

    // Harmonic rows: the sum over m is −Δy ∫ e^{−ik̄x} J_0(k̄_M x) dx (2-D kernel of
    // Garrick & Rubinow), the self box −(Δy/2)∫_0^1 e^{−ik̄s/2}J_0(k̄_M s/2) ds; reference by a
    // 200-panel Simpson rule on the smooth integrand with an independent power series for J_0.
    #[test]
    fn harmonic_rows_sum_to_the_two_dimensional_unsteady_kernel() {
        let j0 = |z: f64| {
            let (mut term, mut sum, mut k) = (1.0f64, 1.0, 1.0);
            while term.abs() > 1e-18 {
                term *= -(z * z / 4.0) / (k * k);
                sum += term;
                k += 1.0;
            }
            sum
        };
        let (kbar, mach) = (0.4, 1.3);
        let kbar_m = kbar / mach;
        let mut t = InfluenceTable::new(30, 10, 0.4);
        t.compute(1.0, kbar, kbar_m, 0.0);
        let mut worst: f64 = 0.0;
        for l in 0..=30 {
            let a = (l as f64 - 0.5).max(0.0);
            let b = l as f64 + 0.5;
            let n = 200;
            let h = (b - a) / n as f64;
            let f = |x: f64| C64::from_polar(j0(kbar_m * x), -kbar * x);
            let mut s = f(a) + f(b);
            for i in 1..n {
                s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
            }
            let reference = -s * h / 3.0;
            let mut sum = t.coefficient(l, 0);
            for m in 1..=l as i64 {
                sum += 2.0 * t.coefficient(l, m);
            }
            worst = worst.max((sum - reference).norm());
        }
        println!("Σ_m C(ℓ,m) vs 2-D kernel (k̄ = 0.4, M = 1.3, ℓ ≤ 30): max error {worst:.2e}");
        assert!(worst < 1e-10);
        assert_eq!(t.coefficient(3, 4), C64::new(0.0, 0.0));
        assert_eq!(t.coefficient(5, -2), t.coefficient(5, 2));
    }

    #[test]
    fn strip_kernel_closed_form() {
        let mut t = InfluenceTable::new(5, 4, 0.0);
        t.compute(2.0, 0.0, 0.0, 0.0);
        assert_eq!(t.strip(0), C64::new(-1.0, 0.0));
        assert_eq!(t.strip(3), C64::new(-2.0, 0.0));
        t.compute(2.0, 0.0, 0.0, 0.3);
        let q = 0.3;
        let direct = -2.0 * (C64::from_polar(1.0, -q * 2.5) - C64::from_polar(1.0, -q * 3.5))
            / C64::new(0.0, q);
        assert!((t.strip(3) - direct).norm() < 1e-14);
    }
}
