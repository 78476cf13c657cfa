//! The dual-number kernel of docs/numerics.md: one strip station's shock–expansion and
//! piston-theory formulas (the closed-form weak oblique shock of
//! `aerodynamics::gas::oblique_shock::weak_shock` with its Newton polish, the Prandtl–Meyer
//! angle, the Mach angle, the isentropic pressure ratio and the third-order piston
//! increment), written once over [`KernelScalar`] and evaluated with 8 derivative
//! directions (the model's `DUAL_WIDTH`) by ours, [`Dual<8>`], and by num-dual's
//! stack-allocated `DualSVec64<8>`. The formulas are written out here rather than called
//! so that both number types run the same operations: the library's own functions apply
//! the chain rule to f64 values where they can ([`Scalar::chain`]), which num-dual's type
//! cannot enter.

use aerofin::aerodynamics::dual::{Dual, Scalar};
use nalgebra::{Const, SVector, U1};
use num_dual::{Derivative, DualNum, DualSVec64};
use std::f64::consts::PI;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Derivative directions per pass (the model's `DUAL_WIDTH`).
pub const WIDTH: usize = 8;
/// Ratio of specific heats.
const GAMMA: f64 = 1.4;

/// The operations the kernel takes, implemented for both dual types.
pub trait KernelScalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// Value `re`, derivative 1 in direction `k`.
    fn variable(re: f64, k: usize) -> Self;
    fn constant(re: f64) -> Self;
    fn value(self) -> f64;
    fn derivatives(self) -> [f64; WIDTH];
    fn sqrt(self) -> Self;
    fn tan(self) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn acos(self) -> Self;
    fn asin(self) -> Self;
    fn atan(self) -> Self;
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    fn powi(self, n: i32) -> Self;
}

impl KernelScalar for Dual<WIDTH> {
    #[inline]
    fn variable(re: f64, k: usize) -> Self {
        Dual::variable(re, k)
    }
    #[inline]
    fn constant(re: f64) -> Self {
        Dual::constant(re)
    }
    #[inline]
    fn value(self) -> f64 {
        self.re
    }
    #[inline]
    fn derivatives(self) -> [f64; WIDTH] {
        self.eps
    }
    #[inline]
    fn sqrt(self) -> Self {
        Scalar::sqrt(self)
    }
    #[inline]
    fn tan(self) -> Self {
        Scalar::tan(self)
    }
    #[inline]
    fn sin(self) -> Self {
        Scalar::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        Scalar::cos(self)
    }
    #[inline]
    fn acos(self) -> Self {
        Scalar::acos(self)
    }
    #[inline]
    fn asin(self) -> Self {
        Scalar::asin(self)
    }
    #[inline]
    fn atan(self) -> Self {
        Scalar::atan(self)
    }
    #[inline]
    fn exp(self) -> Self {
        Scalar::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        Scalar::ln(self)
    }
    #[inline]
    fn powi(self, n: i32) -> Self {
        Scalar::powi(self, n)
    }
}

impl KernelScalar for DualSVec64<WIDTH> {
    #[inline]
    fn variable(re: f64, k: usize) -> Self {
        let mut eps = SVector::<f64, WIDTH>::zeros();
        eps[k] = 1.0;
        DualSVec64::new(re, Derivative::some(eps))
    }
    #[inline]
    fn constant(re: f64) -> Self {
        DualSVec64::from_re(re)
    }
    #[inline]
    fn value(self) -> f64 {
        self.re
    }
    #[inline]
    fn derivatives(self) -> [f64; WIDTH] {
        self.eps.unwrap_generic(Const::<WIDTH>, U1).into()
    }
    #[inline]
    fn sqrt(self) -> Self {
        DualNum::sqrt(&self)
    }
    #[inline]
    fn tan(self) -> Self {
        DualNum::tan(&self)
    }
    #[inline]
    fn sin(self) -> Self {
        DualNum::sin(&self)
    }
    #[inline]
    fn cos(self) -> Self {
        DualNum::cos(&self)
    }
    #[inline]
    fn acos(self) -> Self {
        DualNum::acos(&self)
    }
    #[inline]
    fn asin(self) -> Self {
        DualNum::asin(&self)
    }
    #[inline]
    fn atan(self) -> Self {
        DualNum::atan(&self)
    }
    #[inline]
    fn exp(self) -> Self {
        DualNum::exp(&self)
    }
    #[inline]
    fn ln(self) -> Self {
        DualNum::ln(&self)
    }
    #[inline]
    fn powi(self, n: i32) -> Self {
        DualNum::powi(&self, n)
    }
}

/// The kernel's inputs: M, δ [rad], u0, u1 (piston Mach numbers), p∞ [Pa] and three
/// station weights, each its own derivative direction.
pub type Inputs = [f64; WIDTH];

/// `count` reproducible inputs over M 1.2–5, δ 0–0.15 rad (attached at M 1.2 to 0.05),
/// u0, u1 ±0.1 (SplitMix64 from `seed`).
pub fn inputs(count: usize, seed: u64) -> Vec<Inputs> {
    let mut state = seed;
    let mut unit = move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| {
            let m = 1.2 + 3.8 * unit();
            let delta = (0.05 + 0.1 * (m - 1.2) / 3.8) * unit();
            [
                m,
                delta,
                0.2 * unit() - 0.1,
                0.2 * unit() - 0.1,
                1e3 + 1e5 * unit(),
                unit(),
                unit(),
                unit(),
            ]
        })
        .collect()
}

/// The station's pressure load (value and its 8 derivatives) at `x`.
#[inline]
pub fn kernel<T: KernelScalar>(x: &Inputs) -> T {
    let v: [T; WIDTH] = std::array::from_fn(|k| T::variable(x[k], k));
    let [m, delta, u0, u1, p, w1, w2, w3] = v;
    let (gp1, gm1) = (GAMMA + 1.0, GAMMA - 1.0);
    let m_sq = m * m;
    let m_sq_m1 = (m - 1.0) * (m + 1.0);
    // weak oblique shock (closed form, one Newton polish)
    let tau = delta.tan();
    let a2 = tau * (m_sq * gp1 + 2.0) * 0.5;
    let a0 = tau * (m_sq * gm1 + 2.0) * 0.5;
    let a2_3 = a2 / 3.0;
    let big_p = m_sq_m1 / 3.0 + a2_3 * a2_3;
    let q = a2_3 * (a2_3 * a2_3 * 2.0 + m_sq_m1) + a0;
    let sqrt_p = big_p.sqrt();
    let arg = -q / (big_p * sqrt_p * 2.0);
    let phi = arg.acos();
    let mut z = sqrt_p * (phi / 3.0).cos() * 2.0 - a2_3;
    let c = ((z + a2) * z - m_sq_m1) * z + a0;
    let dc = (z * 3.0 + a2 * 2.0) * z - m_sq_m1;
    z = z - c / dc;
    let z_sq = z * z;
    let one_p_z2 = z_sq + 1.0;
    let excess = (a2 * z_sq + a0) / (z * one_p_z2);
    let mn1_sq = excess + 1.0;
    let pressure_ratio = excess * (2.0 * GAMMA / gp1) + 1.0;
    let mn2_sq = (mn1_sq * (0.5 * gm1) + 1.0) / (mn1_sq * GAMMA - 0.5 * gm1);
    let m2 = (mn2_sq * one_p_z2).sqrt() / (delta.cos() - z * delta.sin());
    // Prandtl–Meyer angle and Mach angle behind the shock
    let k = (gp1 / gm1).sqrt();
    let s = ((m2 - 1.0) * (m2 + 1.0)).sqrt();
    let nu = (s / k).atan() * k - s.atan();
    let mu = (T::constant(1.0) / m2).asin();
    // isentropic expansion by ν (as a pressure ratio through exp/ln)
    let stagnation = ((m2 * m2 * (0.5 * gm1) + 1.0).ln() * (GAMMA / gm1)).exp();
    let expanded = stagnation / ((nu + mu) * 0.1 + 1.0).powi(2);
    // third-order piston increment about the local state
    let ps = p * pressure_ratio;
    let (c1, c2, c3) = (
        T::constant(1.0),
        m2 * (0.25 * gp1) / s,
        T::constant(gp1 / 12.0),
    );
    let piston = (c1 * u1
        + c2 * (u0 * u1 * 2.0 + u1 * u1)
        + c3 * (u0 * u0 * u1 * 3.0 + u0 * u1 * u1 * 3.0 + u1.powi(3)))
        * GAMMA;
    ps * (piston + 1.0) * w1 + expanded * w2 + (phi - PI) * w3
}
