//! Small turns of a supersonic flow, compression (weak oblique shock) and expansion
//! (Prandtl–Meyer fan) alike, by series in the turn: no iteration, no transcendental
//! function and one division (for γ = 1.4, the gas of physics.md §4.1).
//!
//! With the Mach cotangent s = √(M² − 1) and the turn δ (positive into the flow, physics.md
//! §1), given by its tangent τ = tan δ:
//!
//! * h = atan τ = τ − τ³/3 + τ⁵/5 − τ⁷/7 (remainder below τ⁹/9, ≤ 6e−26 relative here).
//! * The isentropic part: the Prandtl–Meyer relation as the autonomous ODE ds/dν = R(s),
//!   R = (γ+1)/(2s²) + γ + (γ−1)s²/2 (see [`super::prandtl_meyer::expanded_mach_cotangent`]),
//!   over Δν = −h: s_is = s + Σ_{n=1..5} s⁽ⁿ⁾ (−h)ⁿ/n! with s⁽¹⁾ = R, s⁽²⁾ = R R′,
//!   s⁽³⁾ = R(R′² + R R″), s⁽⁴⁾ = R(R′³ + 4R R′R″ + R²R‴),
//!   s⁽⁵⁾ = R(R′⁴ + 11R R′²R″ + 4R²R″² + 7R²R′R‴ + R³R⁗). For an expansion (δ < 0) this is
//!   the flow.
//! * A compression is the weak oblique shock, which agrees with the isentropic compression
//!   to second order in δ. Its downstream cotangent is s2 = s_is + Σ_{n=3..6} κn hⁿ,
//!   derived here by expanding the weak root z = cot β of the θ–β–M cubic
//!   z³ + τ((γ+1)M²+2)/2 z² − s² z + τ((γ−1)M²+2)/2 = 0 (module docs of
//!   [`super::oblique_shock`]) in powers of τ about z = s, then the downstream Mach number
//!   M2² = M2n² (1 + z²)(1 + τ²)/(1 − zτ)² of the Rankine–Hugoniot relations, and
//!   subtracting s_is (exact rational arithmetic, SymPy; γ = 7/5, w = s²):
//!
//!   κ3 = −3(1+w)⁴(w+6)(3w−1)/(250 s⁸),
//!   κ4 = 3(1+w)⁴(w+6)(9w³+10w²−69w+30)/(1250 s¹¹),
//!   κ5 = −3(1+w)⁴(w+6)(225w⁵+1545w⁴−1762w³+5586w²+21213w−13455)/(125000 s¹⁴),
//!   κ6 = (1+w)⁴(w+6)(450w⁷+4035w⁶+2162w⁵−19911w⁴−38400w³−220104w²−172152w+203040)
//!   /(156250 s¹⁷).
//!
//!   Its entropy rise lowers the stagnation pressure by the normal-shock factor
//!   p02/p01 = π(ε), ε = M1n² − 1 = M1² sin²β − 1 (NACA 1135, normal-shock relations), whose
//!   series for γ = 7/5 is π = 1 − (35/216)ε³ + (245/864)ε⁴ − (329/864)ε⁵ + (14945/31104)ε⁶
//!   − (37115/62208)ε⁷ + (122255/165888)ε⁸ + O(ε⁹), with ε from the same expansion,
//!   ε = (1+w)h/s [6/5 + (6/25)(3w²+w+3) h/s³ + (27w⁴−4w³+96w²+162w+135) h²/(125s⁶)
//!   − 2(66w⁵−104w⁴−531w³−1134w²−1296w−648) h³/(625s⁹)].
//! * Both: the stagnation temperature is conserved, so T2/T1 = E1/E2 with
//!   E = 1 + (γ−1)/2 M² = (γ+1)/2 + (γ−1)/2 s²; p2/p1 = π (T2/T1)^(γ/(γ−1)) (π = 1 for the
//!   isentropic expansion); M2 = √(1 + s2²).
//!
//! The series parameter is u = |h| R(s1)/s1, the relative change of s to first order; the
//! terms kept leave a truncation error of order u⁶ relative in s2 (evaluated against the
//! exact relations in 40 digits: at most 2.5e−16, at M1 → 1; κ6 matters at high M1, where
//! p2/p1 ∝ T2/T1^3.5 amplifies an error of s2 some 7 times). Used for u ≤
//! [`SMALL_TURN_LIMIT`] and 0.3 ≤ s1 ≤ 20 (1.044 ≤ M1 ≤ 20.02), where the tests show
//! agreement with the general relations ([`super::oblique_shock::weak_shock`],
//! [`super::prandtl_meyer::expansion`]) to rounding, values and derivatives. There
//! u ≤ 2e−3 keeps the turn far inside the envelope (δ ≤ 0.05 δ_max at M1 = 1.044, the
//! downstream flow supersonic).
//!
//! 1/s is carried from turn to turn: it shares the division of T2/T1, 1/(s2 E2). The `Dual`
//! values are those of the series; their derivatives are those of the exact relations at
//! the series values (the Prandtl–Meyer ODE for an expansion; the implicit derivative of the
//! weak root of the θ–β–M cubic and the Rankine–Hugoniot relations for a compression),
//! applied in the two local directions (s1, τ) to the `Dual` parts.

use crate::aerodynamics::dual::{Dual, Scalar};
use crate::aerodynamics::lanes::{Arithmetic, Lanes};

/// Largest series parameter u = |h| R(s1)/s1 of [`small_turn`].
pub const SMALL_TURN_LIMIT: f64 = 2e-3;

/// Range of s1 = √(M1² − 1) of [`small_turn`].
pub const SMALL_TURN_COTANGENT: (f64, f64) = (0.3, 20.0);

/// Up to this u the terms of fifth and higher order (c5; κ5, κ6; e4; π beyond ε⁵) are
/// dropped: their sum stays below 3e−16 relative in p2/p1 (40-digit evaluation over
/// 1.044 ≤ M1 ≤ 20; at u = 5e−4 it would reach 4e−15).
const FULL_ORDER_FROM: f64 = 3e-4;

/// The flow after a small turn, as ratios to the flow before it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmallTurn<T> {
    /// s2 = √(M2² − 1).
    pub mach_cotangent: T,
    /// 1/s2.
    pub inv_cotangent: f64,
    /// M2.
    pub mach: T,
    /// p2/p1.
    pub pressure_ratio: T,
    /// T2/T1.
    pub temperature_ratio: T,
}

/// The series of the module docs: [s2, M2, T2/T1, p2/p1, 1/s2] from s1, r = 1/s1 and τ.
/// `compression` and `full` are masks (1 where the shock terms, respectively the terms of
/// fifth and higher order, apply, 0 elsewhere; `None`: 0 everywhere): a term times 0 adds
/// nothing, so each lane is what it would be alone.
#[inline(always)]
fn series<L: Arithmetic>(s1: L, r: L, tau: L, compression: Option<L>, full: Option<L>) -> [L; 5] {
    let w = s1 * s1;
    let (r2, t2) = (r * r, tau * tau);
    let r3 = r2 * r;
    let h = tau * (t2 * (t2 * (t2 * (-1.0 / 7.0) + 0.2) - 1.0 / 3.0) + 1.0);
    // ds/dν = R and its s-derivatives, γ = 1.4
    let rate = r2 * 1.2 + w * 0.2 + 1.4;
    let d1 = r3 * -2.4 + s1 * 0.4;
    let d2 = r2 * r2 * 7.2 + 0.4;
    let d3 = r2 * r3 * -28.8;
    let c2 = rate * d1 * 0.5;
    let c3 = rate * (d1 * d1 + rate * d2) * (1.0 / 6.0);
    let c4 = rate * (d1 * d1 * d1 + rate * d1 * d2 * 4.0 + rate * rate * d3) * (1.0 / 24.0);
    let turn = L::splat(0.0) - h; // Δν
    let mut quartic = c4;
    if let Some(full) = full {
        let d4 = r3 * r3 * 144.0;
        let d1s = d1 * d1;
        let c5 = rate
            * (d1s * d1s
                + rate * d1s * d2 * 11.0
                + rate * rate * (d2 * d2 * 4.0 + d1 * d3 * 7.0)
                + rate * rate * rate * d4)
            * (1.0 / 120.0);
        quartic = quartic + turn * c5 * full;
    }
    let mut s2 = s1 + turn * (rate + turn * (c2 + turn * (c3 + turn * quartic)));
    let mut stagnation = L::splat(1.0);
    if let Some(mask) = compression {
        // the weak shock: κ3 h³ + … + κ6 h⁶ and the stagnation pressure ratio
        let m_sq = w + 1.0;
        let m4 = m_sq * m_sq;
        let k = m4 * m4 * (w + 6.0) * r2 * r2 * r2 * r2 * 3.0;
        let x = h * r3;
        let p3 = (w * 3.0 - 1.0) * (-1.0 / 250.0);
        let mut p4 = (((w * 9.0 + 10.0) * w - 69.0) * w + 30.0) * (1.0 / 1250.0);
        let e2 = ((w * 3.0 + 1.0) * w + 3.0) * (6.0 / 25.0);
        let mut e3 = ((((w * 27.0 - 4.0) * w + 96.0) * w + 162.0) * w + 135.0) * (1.0 / 125.0);
        // π − 1 = ε³ (−35/216 + ε (245/864 + ε (−329/864 + ε tail)))
        let mut tail = L::splat(0.0);
        if let Some(full) = full {
            let p5 = (((((w * 225.0 + 1545.0) * w - 1762.0) * w + 5586.0) * w + 21213.0) * w
                - 13455.0)
                * (-1.0 / 125000.0);
            let p6 = (((((((w * 450.0 + 4035.0) * w + 2162.0) * w - 19911.0) * w - 38400.0) * w
                - 220104.0)
                * w
                - 172152.0)
                * w
                + 203040.0)
                * (1.0 / 468750.0);
            p4 = p4 + x * (p5 + x * p6) * full;
            let e4 = (((((w * 66.0 - 104.0) * w - 531.0) * w - 1134.0) * w - 1296.0) * w - 648.0)
                * (-2.0 / 625.0);
            e3 = e3 + x * e4 * full;
        }
        let kappa = p3 + x * p4;
        s2 = s2 + k * h * h * h * kappa * mask;
        let eps = m_sq * r * h * (x * (x * e3 + e2) + 1.2);
        if let Some(full) = full {
            tail = ((eps * (122255.0 / 165888.0) - 37115.0 / 62208.0) * eps + 14945.0 / 31104.0)
                * eps
                * full;
        }
        let loss =
            (((tail - 329.0 / 864.0) * eps + 245.0 / 864.0) * eps - 35.0 / 216.0) * eps * eps * eps;
        stagnation = loss * mask + 1.0;
    }
    // T2/T1 = E1/E2 and 1/s2 over one division
    let e1 = w * 0.2 + 1.2;
    let e2 = s2 * s2 * 0.2 + 1.2;
    let inv = L::splat(1.0) / (s2 * e2);
    let t21 = e1 * s2 * inv;
    let p21 = t21 * t21 * t21 * t21.root() * stagnation;
    [s2, (s2 * s2 + 1.0).root(), t21, p21, e2 * inv]
}

/// The series parameter u ≈ |τ| R(s1)/s1 (|h| ≤ |τ|; R/s = 1.2/s³ + 1.4/s + 0.2 s) where the
/// series apply (module docs), `None` elsewhere (also for NaN).
#[inline(always)]
fn parameter(s1: f64, inv_s1: f64, tan_delta: f64) -> Option<f64> {
    let r = inv_s1;
    let u = tan_delta.abs() * (r * (r * r * 1.2 + 1.4) + s1 * 0.2);
    (u <= SMALL_TURN_LIMIT && s1 >= SMALL_TURN_COTANGENT.0 && s1 <= SMALL_TURN_COTANGENT.1)
        .then_some(u)
}

/// The flow after the turn of tangent `tan_delta` (positive: compression) of a flow with
/// Mach cotangent `s1` = √(M1² − 1) and `inv_s1` = 1/s1, by the series of the module docs;
/// `None` where they are not used (u > [`SMALL_TURN_LIMIT`], s1 outside
/// [`SMALL_TURN_COTANGENT`], non-finite input): the general relations apply there.
#[inline(always)]
pub fn small_turn<T: Scalar>(s1: T, inv_s1: f64, tan_delta: T) -> Option<SmallTurn<T>> {
    let (s, t) = (s1.re(), tan_delta.re());
    let u = parameter(s, inv_s1, t)?;
    let full = u > FULL_ORDER_FROM;
    if T::DIRECTIONS == 0 {
        let compression = (t > 0.0).then_some(1.0);
        let [s2, mach, t21, p21, inv_s2] = series(s, inv_s1, t, compression, full.then_some(1.0));
        return Some(SmallTurn {
            mach_cotangent: T::cst(s2),
            inv_cotangent: inv_s2,
            mach: T::cst(mach),
            pressure_ratio: T::cst(p21),
            temperature_ratio: T::cst(t21),
        });
    }
    // with derivatives: those of the exact relation at the series values
    Some(if t > 0.0 {
        shock_with_derivatives(s1, inv_s1, tan_delta, full)
    } else {
        expansion_with_derivatives(s1, inv_s1, tan_delta, full)
    })
}

/// A small compression (τ > 0) with the derivatives of the exact weak shock at the series
/// values: the weak root z = cot β of the cubic c(z) = z³ + τA z² − s1² z + τB,
/// A = ((γ+1)(1 + s1²) + 2)/2, B = ((γ−1)(1 + s1²) + 2)/2 (module docs of
/// [`super::oblique_shock`]), from its series z = s1 + z1 τ + z2 τ² + z3 τ³ (derived as the
/// κn), z1 = −3(1+w)²/(5w), z2 = 3(1+w)²(3w²+4w−9)/(50 s1⁵), z3 = −3(1+w)²(w+6)²/(125 s1⁸),
/// polished by one Newton step on c; its derivatives dz = −(c_τ dτ + c_s ds1)/c_z; then,
/// in two local directions, the Rankine–Hugoniot chain M1n² = (1 + s1²)/(1 + z²),
/// p2/p1 = (7M1n² − 1)/6, T2/T1 = (p2/p1)(0.4 M1n² + 2)/(2.4 M1n²),
/// M2² = (1 + 0.2 M1n²)/(1.4 M1n² − 0.2) (1 + z²)(1 + τ²)/(1 − zτ)² (γ = 1.4).
#[inline]
fn shock_with_derivatives<T: Scalar>(s1: T, inv_s1: f64, tan_delta: T, full: bool) -> SmallTurn<T> {
    let (s, t) = (s1.re(), tan_delta.re());
    let [s2, mach, t21, p21, inv_s2] = series(s, inv_s1, t, Some(1.0), full.then_some(1.0));
    let (w, r) = (s * s, inv_s1);
    let (r2, m_sq) = (r * r, 1.0 + w);
    let q = m_sq * m_sq;
    let z1 = -0.6 * q * r2;
    let z2 = 0.06 * q * ((3.0 * w + 4.0) * w - 9.0) * r2 * r2 * r;
    let z3 = -0.024 * q * (w + 6.0) * (w + 6.0) * r2 * r2 * r2 * r2;
    let (a, b) = (1.2 * m_sq + 1.0, 0.2 * m_sq + 1.0);
    let mut z = s + t * (z1 + t * (z2 + t * z3));
    let c_z = |z: f64| (3.0 * z + 2.0 * t * a) * z - w;
    z -= (((z + t * a) * z - w) * z + t * b) / c_z(z);
    // implicit derivatives of the root
    let inv_cz = 1.0 / c_z(z);
    let c_tau = a * z * z + b;
    let c_s = (2.4 * t * z * z - 2.0 * z + 0.4 * t) * s;
    let zd = Dual::<2>::new(z, [-c_s * inv_cz, -c_tau * inv_cz]);
    let (sd, td) = (Dual::<2>::variable(s, 0), Dual::<2>::variable(t, 1));
    let one_p_z2 = zd * zd + 1.0;
    let mn1 = (sd * sd + 1.0) / one_p_z2;
    let p = (mn1 * 7.0 - 1.0) * (1.0 / 6.0);
    let temperature = p * (mn1 * 0.4 + 2.0) / (mn1 * 2.4);
    let one_m_zt = Dual::<2>::cst(1.0) - zd * td;
    let m2_sq =
        (mn1 * 0.2 + 1.0) / (mn1 * 1.4 - 0.2) * one_p_z2 * (td * td + 1.0) / (one_m_zt * one_m_zt);
    let mach_d = m2_sq.sqrt();
    let s2_d = (m2_sq - 1.0).sqrt();
    let x = [s1, tan_delta];
    SmallTurn {
        mach_cotangent: T::chain_n(&x, s2, &s2_d.eps),
        inv_cotangent: inv_s2,
        mach: T::chain_n(&x, mach, &mach_d.eps),
        pressure_ratio: T::chain_n(&x, p21, &p.eps),
        temperature_ratio: T::chain_n(&x, t21, &temperature.eps),
    }
}

/// A small expansion (τ ≤ 0) with the derivatives of the exact relation (module docs of
/// [`super::prandtl_meyer::expanded_mach_cotangent`]) at the series values:
/// ∂s2/∂s1 = R(s2)/R(s1), ∂s2/∂τ = −R(s2)/(1 + τ²) (the turn is −atan τ),
/// dM2 = (s2/M2) ds2, dT21/T21 = (γ−1)(s1 ds1/E1 − s2 ds2/E2), dp21/p21 = 3.5 dT21/T21. The
/// values are those of the series, as for `f64`.
#[inline]
fn expansion_with_derivatives<T: Scalar>(
    s1: T,
    inv_s1: f64,
    tan_delta: T,
    full: bool,
) -> SmallTurn<T> {
    let (s, t) = (s1.re(), tan_delta.re());
    let [s2, mach, t21, p21, inv_s2] = series(s, inv_s1, t, None, full.then_some(1.0));
    let rate = |x: f64, inv: f64| 1.2 * inv * inv + 1.4 + 0.2 * x * x;
    let r2 = rate(s2, inv_s2);
    let ds2 = [r2 / rate(s, inv_s1), -r2 / (1.0 + t * t)];
    let (e1, e2) = (1.2 + 0.2 * s * s, 1.2 + 0.2 * s2 * s2);
    // d ln T21 = 0.4 s1/E1 ds1 − 0.4 s2/E2 ds2
    let (a, b) = (0.4 * s / e1, 0.4 * s2 / e2);
    let dlt = [a - b * ds2[0], -b * ds2[1]];
    let x = [s1, tan_delta];
    SmallTurn {
        mach_cotangent: T::chain_n(&x, s2, &ds2),
        inv_cotangent: inv_s2,
        mach: T::chain_n(&x, mach, &ds2.map(|d| s2 / mach * d)),
        pressure_ratio: T::chain_n(&x, p21, &dlt.map(|d| 3.5 * p21 * d)),
        temperature_ratio: T::chain_n(&x, t21, &dlt.map(|d| t21 * d)),
    }
}

/// [`small_turn`] of four flows at once, lane by lane the same numbers: `None` unless every
/// lane is a small turn (an exact zero turn is one; the caller keeps its flow unchanged).
#[inline]
pub fn small_turns(
    s1: [f64; 4],
    inv_s1: [f64; 4],
    tan_delta: [f64; 4],
) -> Option<[SmallTurn<f64>; 4]> {
    let (mut compression, mut full) = ([0.0; 4], [0.0; 4]);
    for c in 0..4 {
        let u = parameter(s1[c], inv_s1[c], tan_delta[c])?;
        full[c] = if u > FULL_ORDER_FROM { 1.0 } else { 0.0 };
        compression[c] = if tan_delta[c] > 0.0 { 1.0 } else { 0.0 };
    }
    let mask = |m: [f64; 4]| (m != [0.0; 4]).then_some(Lanes(m));
    let [s2, mach, t21, p21, inv_s2] = series(
        Lanes(s1),
        Lanes(inv_s1),
        Lanes(tan_delta),
        mask(compression),
        mask(full),
    );
    Some(std::array::from_fn(|c| SmallTurn {
        mach_cotangent: s2.0[c],
        inv_cotangent: inv_s2.0[c],
        mach: mach.0[c],
        pressure_ratio: p21.0[c],
        temperature_ratio: t21.0[c],
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aerodynamics::dual::Dual;
    use crate::aerodynamics::gas::oblique_shock::weak_shock;
    use crate::aerodynamics::gas::prandtl_meyer::expansion;

    const G: f64 = 1.4;

    fn cotangent(m: f64) -> f64 {
        ((m - 1.0) * (m + 1.0)).sqrt()
    }

    /// (s2, M2, p2/p1, T2/T1) of the general relations: the closed-form weak shock for
    /// τ > 0, the Prandtl–Meyer fan (general inverse) for τ < 0, δ = atan τ.
    fn general<T: Scalar>(m1: T, tau: T) -> [T; 4] {
        let (mach, p, t) = if tau.re() > 0.0 {
            let s = weak_shock(m1, tau.atan(), G).unwrap();
            (s.mach, s.pressure_ratio, s.temperature_ratio)
        } else {
            let e = expansion(m1, -tau.atan(), G).unwrap();
            (e.mach, e.pressure_ratio, e.temperature_ratio)
        };
        [((mach - 1.0) * (mach + 1.0)).sqrt(), mach, p, t]
    }

    /// Turn tangents τ with series parameter u from 1e−9 to the limit, both signs.
    fn tangents(s1: f64) -> Vec<f64> {
        let r = 1.0 / s1;
        let rate = r * (r * r * 1.2 + 1.4) + s1 * 0.2;
        let mut out = vec![];
        for k in 0..=36 {
            let u = (1e-9 * 10f64.powf(f64::from(k) / 6.0)).min(SMALL_TURN_LIMIT);
            out.extend([u / rate, -u / rate]);
        }
        let limit = FULL_ORDER_FROM / rate;
        out.extend([limit, -limit, 1.0001 * limit, -1.0001 * limit]);
        out
    }

    /// The series agree with the general relations to rounding over 1.05 ≤ M1 ≤ 20 and every
    /// turn they are used for (u ≤ 2e−3, compression and expansion), s2, M2, p2/p1 and T2/T1.
    #[test]
    fn series_match_general_relations() {
        let (mut worst, mut at) = (0.0f64, (0.0, 0.0));
        for i in 0..=60 {
            let m1 = 1.05 * (20.0f64 / 1.05).powf(f64::from(i) / 60.0);
            let s1 = cotangent(m1);
            for tau in tangents(s1) {
                let fast = small_turn(s1, 1.0 / s1, tau).expect("a small turn");
                let reference = general(m1, tau);
                let got = [
                    fast.mach_cotangent,
                    fast.mach,
                    fast.pressure_ratio,
                    fast.temperature_ratio,
                ];
                for (a, b) in reference.iter().zip(got) {
                    let e = (b / a - 1.0).abs();
                    assert!(e <= 1e-13, "M1 {m1} tau {tau}: {b} vs {a}");
                    if e > worst {
                        (worst, at) = (e, (m1, tau));
                    }
                }
                let e = (fast.inv_cotangent * fast.mach_cotangent - 1.0).abs();
                assert!(e <= 1e-15, "1/s2: {e}");
            }
        }
        eprintln!(
            "small-turn series vs general relations: worst relative {worst:.1e} at (M1, tau) {at:?}"
        );
    }

    // Reference: the weak root of the θ–β–M cubic (findroot) and the Rankine–Hugoniot
    // relations, and ν(s2) = ν(s1) + atan(−τ) (findroot) with T2/T1 = E1/E2 and
    // p2/p1 = (T2/T1)^3.5, in 40-digit arithmetic (Python mpmath 1.3), M1 and τ the binary64
    // values of the literals; (M1, τ, s2, p2/p1, T2/T1). The cases sit near the series limit.
    #[test]
    #[allow(clippy::excessive_precision)] // reference digits as printed by mpmath
    fn series_against_extended_precision() {
        let cases = [
            (
                1.05,
                4e-5,
                0.31963033048189866915,
                1.0001929909898682206,
                1.0000551364828845933,
            ),
            (
                1.05,
                -4e-5,
                0.32068055981721723637,
                0.99980730366811534454,
                0.9999449401157915751,
            ),
            (
                2.51,
                2e-4,
                2.3016573578657220488,
                1.0007664701254395236,
                1.0002189315571919453,
            ),
            (
                2.51,
                -2e-4,
                2.302731930229018219,
                0.99923399493894685152,
                0.99978108151105382389,
            ),
            (
                2.51,
                1.5e-3,
                2.2981671335602716879,
                1.0057598715038175714,
                1.0016423088854964867,
            ),
            (
                2.51,
                -1.5e-3,
                2.3062264404818677632,
                0.99426628837566929416,
                0.99835843100700680232,
            ),
            (
                10.0,
                9e-4,
                9.9308172934968607076,
                1.01273193161294443,
                1.0036213322826659498,
            ),
            (
                10.0,
                -9e-4,
                9.9689995082361827198,
                0.98740460123919844859,
                0.99638500895187823142,
            ),
        ];
        let mut worst: f64 = 0.0;
        for (m1, tau, s2, p, t) in cases {
            let s1 = cotangent(m1);
            let f = small_turn(s1, 1.0 / s1, tau).expect("a small turn");
            for (a, b) in [
                (s2, f.mach_cotangent),
                (p, f.pressure_ratio),
                (t, f.temperature_ratio),
            ] {
                let e = (b / a - 1.0).abs();
                assert!(e <= 4e-15, "M1 {m1} tau {tau}: {b} vs {a}");
                worst = worst.max(e);
            }
        }
        eprintln!("small-turn series vs 40 digits: worst relative {worst:.1e}");
    }

    /// The `Dual` derivatives (in s1 and τ) agree with those of the general relations.
    #[test]
    fn derivatives_match_general_relations() {
        let (mut worst, mut at) = (0.0f64, (0.0, 0.0));
        for i in 0..=20 {
            let m1 = 1.05 * (20.0f64 / 1.05).powf(f64::from(i) / 20.0);
            let s1 = cotangent(m1);
            for tau in tangents(s1).into_iter().step_by(3) {
                let sd = Dual::<2>::variable(s1, 0);
                let td = Dual::<2>::variable(tau, 1);
                let f = small_turn(sd, 1.0 / s1, td).expect("a small turn");
                let reference = general((sd * sd + 1.0).sqrt(), td);
                let got = [
                    f.mach_cotangent,
                    f.mach,
                    f.pressure_ratio,
                    f.temperature_ratio,
                ];
                for (a, b) in reference.iter().zip(got) {
                    for d in 0..2 {
                        // relative, and absolute at the rounding level of the ratios
                        // (∂(p2/p1)/∂s1 → 0 with τ)
                        let e = (a.eps[d] - b.eps[d]).abs() / (a.eps[d].abs() + 1e-4);
                        assert!(
                            e <= 1e-10,
                            "M1 {m1} tau {tau} d{d}: {} vs {}",
                            b.eps[d],
                            a.eps[d]
                        );
                        if e > worst {
                            (worst, at) = (e, (m1, tau));
                        }
                    }
                }
            }
        }
        eprintln!(
            "small-turn derivatives vs general relations: worst relative {worst:.1e} at (M1, tau) {at:?}"
        );
    }

    /// Beyond the limit, outside the Mach range or for non-finite input: not a small turn.
    /// Four lanes give each lane's scalar result bit for bit.
    #[test]
    fn limits_and_lanes() {
        let s1 = cotangent(2.51);
        let rate = 1.0 / (s1 * s1 * s1) * 1.2 + 1.4 / s1 + 0.2 * s1;
        assert!(small_turn(s1, 1.0 / s1, 1.01 * SMALL_TURN_LIMIT / rate).is_none());
        assert!(small_turn(s1, 1.0 / s1, -1.01 * SMALL_TURN_LIMIT / rate).is_none());
        assert!(small_turn(s1, 1.0 / s1, 0.99 * SMALL_TURN_LIMIT / rate).is_some());
        assert!(small_turn(0.29, 1.0 / 0.29, 1e-9).is_none());
        assert!(small_turn(20.1, 1.0 / 20.1, 1e-9).is_none());
        assert!(small_turn(s1, 1.0 / s1, f64::NAN).is_none());
        let s = [0.4, 2.3, 2.3, 9.0];
        let inv = s.map(|v| 1.0 / v);
        for tau in [
            [1e-5, -2e-4, 7e-4, 0.0],
            [-1e-5, -2e-4, -7e-4, -1e-9],
            [1e-5, 1e-4, 2e-5, 1e-5],
        ] {
            let lanes = small_turns(s, inv, tau).unwrap();
            for c in 0..4 {
                assert_eq!(lanes[c], small_turn(s[c], inv[c], tau[c]).unwrap());
            }
        }
        assert!(small_turns(s, inv, [1e-5, 0.1, 0.0, 0.0]).is_none());
    }
}
