//! Scalar abstraction for the aerodynamic formulas, and forward-mode dual numbers.
//!
//! Every formula in the sibling modules is written once, generically over
//! [`Scalar`], and evaluated either with `f64` (plain values) or with
//! [`Dual<N>`] (value plus `N` directional derivatives carried at once, i.e.
//! truncated Taylor arithmetic `x = re + Σ_k eps_k ε_k` with `ε_j ε_k = 0`).
//! This gives step-free exact first derivatives (physics.md §7) without finite
//! differences.
//!
//! Rules of dual arithmetic (chain rule, f' the ordinary derivative):
//! `f(a + b ε) = f(a) + f'(a) b ε`. All operations are `#[inline]` and allocation
//! free; `Dual<N>` is `Copy` and lives on the stack.
//!
//! Scalars are compared through [`Scalar::re`]: there is deliberately no
//! `PartialOrd` bound, so a branch never silently depends on a derivative part.
//!
//! # Why not num-dual (`docs/numerics.md`)
//!
//! num-dual 0.11's stack-allocated `DualSVec64<8>` runs the same strip-station kernel
//! (the weak oblique shock, the Prandtl–Meyer and Mach angles, an isentropic ratio and the
//! third-order piston increment with 8 derivative directions, `tests/numerics/dual_kernel.rs`)
//! to the same numbers (largest relative difference 2.4e−14 over 1000 inputs) and, like
//! `Dual<8>`, without allocating, but in 0.78 µs per evaluation against 0.35 µs
//! (`cargo bench --bench numerics`, `dual/*`): its derivative part is an `Option` of a
//! nalgebra vector, matched at every operation. `Dual<N>` is kept: 2.2× faster and no
//! dependency.

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A real scalar with the elementary functions used by the aerodynamics.
///
/// Implemented for `f64` and for [`Dual<N>`]. Binary operators work with `Self`
/// on both sides and with `f64` on the right (`x * 2.0`, `x + 1.0`, `x / 3.0`,
/// `x - 1.0`); for `f64` on the left use `T::cst(v) op x`.
pub trait Scalar:
    Copy
    + Debug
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
    /// The real (value) part.
    fn re(self) -> f64;
    /// A constant: value `v`, all derivative parts zero.
    fn cst(v: f64) -> Self;
    /// Apply a scalar function whose value `value = f(self.re())` and derivative
    /// `derivative = f'(self.re())` have been computed separately in `f64`
    /// (chain rule: the derivative parts are multiplied by `derivative`).
    /// For `f64` this returns `value`.
    fn chain(self, value: f64, derivative: f64) -> Self;
    /// Two-argument chain rule: f(self, other) given its value `value = f(a, b)` and partial
    /// derivatives `d_self = ∂f/∂a`, `d_other = ∂f/∂b`, all at the real parts. For `f64`
    /// this returns `value` (even where a partial derivative is infinite).
    #[inline]
    fn chain2(self, other: Self, value: f64, d_self: f64, d_other: f64) -> Self {
        self.chain(value, d_self) + (other - other.re()) * d_other
    }
    /// Whether every derivative part is zero (always true for `f64`): a value that can take
    /// a shortcut valid only for constants.
    #[inline]
    fn is_constant(self) -> bool {
        false
    }
    /// Number of derivative directions carried (0 for `f64`).
    const DIRECTIONS: usize;
    /// f(x_1, …, x_K) from its value and gradient at the real parts, by the chain rule:
    /// derivative parts Σ_k g_k dx_k (see [`lift`]). For `f64` this returns `value`.
    fn chain_n<const K: usize>(x: &[Self; K], value: f64, gradient: &[f64; K]) -> Self;

    /// √x; derivative 1/(2√x) (infinite at x = 0).
    fn sqrt(self) -> Self;
    /// xⁿ for integer n; derivative n xⁿ⁻¹.
    fn powi(self, n: i32) -> Self;
    /// xᵖ for real p (x > 0, or x = 0 with p ≥ 1); derivative p xᵖ⁻¹.
    fn powf(self, p: f64) -> Self;
    /// eˣ.
    fn exp(self) -> Self;
    /// ln x; derivative 1/x.
    fn ln(self) -> Self;
    /// sin x.
    fn sin(self) -> Self;
    /// cos x.
    fn cos(self) -> Self;
    /// tan x; derivative 1 + tan² x.
    fn tan(self) -> Self;
    /// atan x; derivative 1/(1 + x²).
    fn atan(self) -> Self;
    /// Four-quadrant atan2(self = y, x) in (−π, π]; derivative
    /// (x dy − y dx)/(x² + y²).
    fn atan2(self, x: Self) -> Self;
    /// asin x; derivative 1/√(1 − x²).
    fn asin(self) -> Self;
    /// acos x; derivative −1/√(1 − x²).
    fn acos(self) -> Self;
    /// |x|, by the sign of the real part (x for re ≥ 0, −x for re < 0).
    fn abs(self) -> Self;
}

impl Scalar for f64 {
    #[inline]
    fn re(self) -> f64 {
        self
    }
    #[inline]
    fn cst(v: f64) -> Self {
        v
    }
    #[inline]
    fn chain(self, value: f64, _derivative: f64) -> Self {
        value
    }
    #[inline]
    fn chain2(self, _other: Self, value: f64, _d_self: f64, _d_other: f64) -> Self {
        value
    }
    #[inline]
    fn is_constant(self) -> bool {
        true
    }
    const DIRECTIONS: usize = 0;
    #[inline]
    fn chain_n<const K: usize>(_x: &[Self; K], value: f64, _gradient: &[f64; K]) -> Self {
        value
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    #[inline]
    fn powf(self, p: f64) -> Self {
        f64::powf(self, p)
    }
    #[inline]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    #[inline]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline]
    fn tan(self) -> Self {
        f64::tan(self)
    }
    #[inline]
    fn atan(self) -> Self {
        f64::atan(self)
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    #[inline]
    fn asin(self) -> Self {
        f64::asin(self)
    }
    #[inline]
    fn acos(self) -> Self {
        f64::acos(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f64::abs(self)
    }
}

/// Two-argument chain rule, [`Scalar::chain2`]: f(a, b) from its value and partial
/// derivatives at the real parts.
#[inline]
pub fn chain2<T: Scalar>(a: T, b: T, value: f64, d_a: f64, d_b: f64) -> T {
    a.chain2(b, value, d_a, d_b)
}

/// A function of K scalars to J scalars, written once for any [`Scalar`] (see [`lift`]).
pub trait LocalFunction<const K: usize, const J: usize> {
    /// The function at `x`.
    fn eval<L: Scalar>(&self, x: [L; K]) -> [L; J];
}

/// `f(x)` with the derivatives preaccumulated: the function is evaluated on the real parts
/// with K local directions (`Dual<K>`, one per argument) and its J × K Jacobian is then
/// applied to the derivative parts of the arguments ([`Scalar::chain_n`]),
/// dy_j = Σ_k (∂f_j/∂x_k) dx_k. The result is that of evaluating `f` in `T` arithmetic
/// (the chain rule, exact up to rounding), at a cost that no longer grows with the number of
/// directions of `T` inside `f`: for `Dual<8>` a function of few arguments is cheaper so. For
/// `f64` this is `f` itself.
#[inline(always)]
pub fn lift<T: Scalar, F: LocalFunction<K, J>, const K: usize, const J: usize>(
    f: &F,
    x: [T; K],
) -> [T; J] {
    if T::DIRECTIONS == 0 {
        let mut plain = [0.0; K];
        for (p, v) in plain.iter_mut().zip(&x) {
            *p = v.re();
        }
        let y = f.eval(plain);
        let mut out = [T::cst(0.0); J];
        for (o, v) in out.iter_mut().zip(y) {
            *o = T::cst(v);
        }
        out
    } else {
        let mut local = [Dual::<K>::constant(0.0); K];
        for (k, (l, v)) in local.iter_mut().zip(&x).enumerate() {
            l.re = v.re();
            l.eps[k] = 1.0;
        }
        let y = f.eval(local);
        let mut out = [T::cst(0.0); J];
        for (o, v) in out.iter_mut().zip(&y) {
            *o = T::chain_n(&x, v.re, &v.eps);
        }
        out
    }
}

/// Forward-mode dual number with `N` derivative directions:
/// `re + Σ_k eps[k] ε_k`, `ε_j ε_k = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    /// Value.
    pub re: f64,
    /// Derivatives of the value along the `N` seeded directions.
    pub eps: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// A dual number with the given value and derivative parts.
    #[inline]
    pub const fn new(re: f64, eps: [f64; N]) -> Self {
        Self { re, eps }
    }

    /// An independent variable: value `re`, derivative 1 along direction `k`
    /// and 0 along the others. Panics if `k >= N`.
    #[inline]
    pub fn variable(re: f64, k: usize) -> Self {
        let mut eps = [0.0; N];
        eps[k] = 1.0;
        Self { re, eps }
    }

    /// A constant (all derivative parts zero).
    #[inline]
    pub const fn constant(re: f64) -> Self {
        Self { re, eps: [0.0; N] }
    }

    /// `f(self)` given `f(re)` and `f'(re)`.
    #[inline]
    fn map(self, value: f64, derivative: f64) -> Self {
        let mut eps = self.eps;
        for e in eps.iter_mut() {
            *e *= derivative;
        }
        Self { re: value, eps }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        let mut eps = self.eps;
        for (e, b) in eps.iter_mut().zip(o.eps.iter()) {
            *e += b;
        }
        Self {
            re: self.re + o.re,
            eps,
        }
    }
}

impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        let mut eps = self.eps;
        for (e, b) in eps.iter_mut().zip(o.eps.iter()) {
            *e -= b;
        }
        Self {
            re: self.re - o.re,
            eps,
        }
    }
}

impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let mut eps = [0.0; N];
        for ((e, a), b) in eps.iter_mut().zip(self.eps.iter()).zip(o.eps.iter()) {
            *e = a * o.re + self.re * b;
        }
        Self {
            re: self.re * o.re,
            eps,
        }
    }
}

impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.re;
        let q = self.re * inv;
        let mut eps = [0.0; N];
        for ((e, a), b) in eps.iter_mut().zip(self.eps.iter()).zip(o.eps.iter()) {
            *e = (a - q * b) * inv;
        }
        Self { re: q, eps }
    }
}

impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        let mut eps = self.eps;
        for e in eps.iter_mut() {
            *e = -*e;
        }
        Self { re: -self.re, eps }
    }
}

impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(self, o: f64) -> Self {
        Self {
            re: self.re + o,
            eps: self.eps,
        }
    }
}

impl<const N: usize> Sub<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(self, o: f64) -> Self {
        Self {
            re: self.re - o,
            eps: self.eps,
        }
    }
}

impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: f64) -> Self {
        self.map(self.re * o, o)
    }
}

impl<const N: usize> Div<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: f64) -> Self {
        let inv = 1.0 / o;
        self.map(self.re * inv, inv)
    }
}

impl<const N: usize> Add<Dual<N>> for f64 {
    type Output = Dual<N>;
    #[inline]
    fn add(self, o: Dual<N>) -> Dual<N> {
        o + self
    }
}

impl<const N: usize> Sub<Dual<N>> for f64 {
    type Output = Dual<N>;
    #[inline]
    fn sub(self, o: Dual<N>) -> Dual<N> {
        -o + self
    }
}

impl<const N: usize> Mul<Dual<N>> for f64 {
    type Output = Dual<N>;
    #[inline]
    fn mul(self, o: Dual<N>) -> Dual<N> {
        o * self
    }
}

impl<const N: usize> Div<Dual<N>> for f64 {
    type Output = Dual<N>;
    #[inline]
    fn div(self, o: Dual<N>) -> Dual<N> {
        let q = self / o.re;
        o.map(q, -q / o.re)
    }
}

impl<const N: usize> Scalar for Dual<N> {
    #[inline]
    fn re(self) -> f64 {
        self.re
    }
    #[inline]
    fn cst(v: f64) -> Self {
        Self::constant(v)
    }
    #[inline]
    fn chain(self, value: f64, derivative: f64) -> Self {
        self.map(value, derivative)
    }
    #[inline]
    fn chain2(self, other: Self, value: f64, d_self: f64, d_other: f64) -> Self {
        let mut eps = [0.0; N];
        for ((e, a), b) in eps.iter_mut().zip(self.eps.iter()).zip(other.eps.iter()) {
            *e = d_self * a + d_other * b;
        }
        Self { re: value, eps }
    }
    #[inline]
    fn is_constant(self) -> bool {
        self.eps.iter().all(|&e| e == 0.0)
    }
    const DIRECTIONS: usize = N;
    #[inline]
    fn chain_n<const K: usize>(x: &[Self; K], value: f64, gradient: &[f64; K]) -> Self {
        let mut eps = [0.0; N];
        for (xk, &gk) in x.iter().zip(gradient) {
            for (e, d) in eps.iter_mut().zip(&xk.eps) {
                *e += gk * d;
            }
        }
        Self { re: value, eps }
    }
    #[inline]
    fn sqrt(self) -> Self {
        let s = self.re.sqrt();
        self.map(s, 0.5 / s)
    }
    #[inline]
    fn powi(self, n: i32) -> Self {
        match n {
            0 => Self::constant(1.0),
            1 => self,
            _ => self.map(self.re.powi(n), f64::from(n) * self.re.powi(n - 1)),
        }
    }
    #[inline]
    fn powf(self, p: f64) -> Self {
        let v = self.re.powf(p);
        // p·xᵖ/x avoids a second powf except at x = 0.
        let dv = if self.re != 0.0 {
            p * v / self.re
        } else {
            p * self.re.powf(p - 1.0)
        };
        self.map(v, dv)
    }
    #[inline]
    fn exp(self) -> Self {
        let e = self.re.exp();
        self.map(e, e)
    }
    #[inline]
    fn ln(self) -> Self {
        self.map(self.re.ln(), 1.0 / self.re)
    }
    #[inline]
    fn sin(self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.map(s, c)
    }
    #[inline]
    fn cos(self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.map(c, -s)
    }
    #[inline]
    fn tan(self) -> Self {
        let t = self.re.tan();
        self.map(t, 1.0 + t * t)
    }
    #[inline]
    fn atan(self) -> Self {
        self.map(self.re.atan(), 1.0 / (1.0 + self.re * self.re))
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        let (y, xr) = (self.re, x.re);
        let inv_r2 = 1.0 / (xr * xr + y * y);
        let mut eps = [0.0; N];
        for ((e, dy), dx) in eps.iter_mut().zip(self.eps.iter()).zip(x.eps.iter()) {
            *e = (xr * dy - y * dx) * inv_r2;
        }
        Self {
            re: y.atan2(xr),
            eps,
        }
    }
    #[inline]
    fn asin(self) -> Self {
        self.map(
            self.re.asin(),
            1.0 / ((1.0 - self.re) * (1.0 + self.re)).sqrt(),
        )
    }
    #[inline]
    fn acos(self) -> Self {
        self.map(
            self.re.acos(),
            -1.0 / ((1.0 - self.re) * (1.0 + self.re)).sqrt(),
        )
    }
    #[inline]
    fn abs(self) -> Self {
        if self.re < 0.0 {
            -self
        } else {
            self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    type D1 = Dual<1>;

    /// Value and derivative of `f` at `x` through dual arithmetic.
    fn d(f: impl Fn(D1) -> D1, x: f64) -> (f64, f64) {
        let y = f(D1::variable(x, 0));
        (y.re, y.eps[0])
    }

    /// Central difference with step h (reference for composites).
    fn central(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    // Analytic derivatives from any table of derivatives (e.g. Abramowitz &
    // Stegun, Handbook of Mathematical Functions, ch. 4).
    #[test]
    fn elementary_derivatives_match_analytic_ones() {
        let x = 0.37_f64;
        type Case<'a> = (&'a dyn Fn(D1) -> D1, f64, f64);
        let cases: [Case; 13] = [
            (&|v| v.sqrt(), x.sqrt(), 0.5 / x.sqrt()),
            (&|v| v.powi(3), x.powi(3), 3.0 * x * x),
            (&|v| v.powi(-2), x.powi(-2), -2.0 / x.powi(3)),
            (&|v| v.powf(2.5), x.powf(2.5), 2.5 * x.powf(1.5)),
            (&|v| v.exp(), x.exp(), x.exp()),
            (&|v| v.ln(), x.ln(), 1.0 / x),
            (&|v| v.sin(), x.sin(), x.cos()),
            (&|v| v.cos(), x.cos(), -x.sin()),
            (&|v| v.tan(), x.tan(), 1.0 / (x.cos() * x.cos())),
            (&|v| v.atan(), x.atan(), 1.0 / (1.0 + x * x)),
            (&|v| v.asin(), x.asin(), 1.0 / (1.0 - x * x).sqrt()),
            (&|v| v.acos(), x.acos(), -1.0 / (1.0 - x * x).sqrt()),
            (&|v| (-v).abs(), x, 1.0),
        ];
        for (i, (f, val, der)) in cases.iter().enumerate() {
            let (v, dv) = d(f, x);
            assert_relative_eq!(v, *val, max_relative = 1e-15);
            assert!(
                (dv - der).abs() <= 1e-14 * der.abs(),
                "case {i}: {dv} vs {der}"
            );
        }
        // abs of a positive / negative number
        assert_eq!(d(|v| v.abs(), -2.0), (2.0, -1.0));
        assert_eq!(d(|v| v.abs(), 2.0), (2.0, 1.0));
        // powi(0) is the constant 1
        assert_eq!(d(|v| v.powi(0), 3.0), (1.0, 0.0));
        // powers at x = 0: values and derivatives without 0·∞
        assert_eq!(d(|v| v.powf(2.0), 0.0), (0.0, 0.0));
        assert_eq!(d(|v| v.powf(1.0), 0.0), (0.0, 1.0));
        assert_eq!(d(|v| v.powi(3), 0.0), (0.0, 0.0));
        assert_eq!(d(|v| v.powf(0.5), 0.0), (0.0, f64::INFINITY));
    }

    #[test]
    fn atan2_partial_derivatives_in_all_quadrants() {
        // d atan2(y,x)/dy = x/(x²+y²), d/dx = −y/(x²+y²)
        for &(y, x) in &[(0.3, 0.8), (0.3, -0.8), (-0.3, -0.8), (-0.3, 0.8)] {
            let r = Dual::<2>::variable(y, 0).atan2(Dual::<2>::variable(x, 1));
            let r2: f64 = x * x + y * y;
            assert_relative_eq!(r.re, f64::atan2(y, x), max_relative = 1e-15);
            assert_relative_eq!(r.eps[0], x / r2, max_relative = 1e-14);
            assert_relative_eq!(r.eps[1], -y / r2, max_relative = 1e-14);
        }
    }

    #[test]
    fn two_argument_chain_rule_and_constants() {
        let a = Dual::<2>::new(1.5, [1.0, 2.0]);
        let b = Dual::<2>::new(-0.5, [3.0, -1.0]);
        // f(a, b) = a b: value −0.75, ∂f/∂a = b, ∂f/∂b = a
        assert_eq!(chain2(a, b, -0.75, -0.5, 1.5), a * b);
        assert_eq!(chain2(2.0_f64, 3.0, 6.0, 3.0, f64::INFINITY), 6.0);
        assert!(Dual::<2>::constant(3.0).is_constant() && !a.is_constant());
        assert!(Scalar::is_constant(1.0_f64));
    }

    #[test]
    fn arithmetic_rules() {
        let a = Dual::<2>::new(1.5, [1.0, 2.0]);
        let b = Dual::<2>::new(-0.5, [3.0, -1.0]);
        assert_eq!(a + b, Dual::new(1.0, [4.0, 1.0]));
        assert_eq!(a - b, Dual::new(2.0, [-2.0, 3.0]));
        // product rule: a'b + ab'
        assert_eq!(a * b, Dual::new(-0.75, [-0.5 + 4.5, -1.0 - 1.5]));
        // quotient rule: (a'b − ab')/b²
        let q = a / b;
        assert_relative_eq!(q.re, -3.0);
        assert_relative_eq!(q.eps[0], (1.0 * -0.5 - 1.5 * 3.0) / 0.25);
        // b' = −1 in the second direction: (2·(−0.5) − 1.5·(−1))/0.25 = 2
        assert_relative_eq!(q.eps[1], 2.0);
        assert_eq!(-a, Dual::new(-1.5, [-1.0, -2.0]));
        assert_eq!(a + 1.0, Dual::new(2.5, [1.0, 2.0]));
        assert_eq!(a - 1.0, Dual::new(0.5, [1.0, 2.0]));
        assert_eq!(a * 2.0, Dual::new(3.0, [2.0, 4.0]));
        assert_eq!(a / 2.0, Dual::new(0.75, [0.5, 1.0]));
        assert_eq!(2.0 * a, a * 2.0);
        assert_eq!(1.0 + a, a + 1.0);
        assert_eq!(1.0 - a, Dual::new(-0.5, [-1.0, -2.0]));
        let r = 3.0 / a;
        assert_relative_eq!(r.re, 2.0);
        assert_relative_eq!(r.eps[1], -3.0 * 2.0 / (1.5 * 1.5));
        // chain: value and derivative supplied
        assert_eq!(a.chain(7.0, 2.0), Dual::new(7.0, [2.0, 4.0]));
        assert_eq!(Scalar::chain(1.5_f64, 7.0, 2.0), 7.0);
        assert_eq!(D1::cst(4.0).eps, [0.0]);
    }

    #[test]
    fn composites_match_central_differences() {
        // f(x) = exp(sin x) · √(1 + x²) / ln(2 + x) + atan2(x, 1 − x) · x^1.7
        fn f<T: Scalar>(x: T) -> T {
            x.sin().exp() * (x * x + 1.0).sqrt() / (x + 2.0).ln()
                + x.atan2(T::cst(1.0) - x) * x.powf(1.7)
                - (x * 0.5).acos() * (x * 0.3).asin()
                + (x.tan() * x.cos()).powi(3)
        }
        for &x in &[0.2, 0.7, 1.3] {
            let (v, dv) = d(f, x);
            assert_relative_eq!(v, f(x), max_relative = 1e-15);
            let fd = central(f::<f64>, x, 1e-5);
            assert_relative_eq!(dv, fd, max_relative = 1e-8);
        }
    }

    /// [`lift`] gives what evaluating the function in `Dual` arithmetic gives: the value
    /// bit for bit (the same f64 operations), the derivatives to rounding; and `f` itself
    /// for `f64`.
    #[test]
    fn lift_is_the_chain_rule() {
        struct F;
        impl LocalFunction<2, 2> for F {
            fn eval<L: Scalar>(&self, [x, y]: [L; 2]) -> [L; 2] {
                [x * y.sin() / (x + 2.0), (x * x + y * y).sqrt()]
            }
        }
        let x = Dual::<3>::new(0.7, [1.0, 0.5, -2.0]);
        let y = Dual::<3>::new(-1.2, [0.0, 3.0, 0.25]);
        let lifted = lift(&F, [x, y]);
        let direct = F.eval([x, y]);
        for (a, b) in lifted.iter().zip(&direct) {
            assert_eq!(a.re, b.re);
            for k in 0..3 {
                assert_relative_eq!(a.eps[k], b.eps[k], max_relative = 1e-14);
            }
        }
        assert_eq!(lift(&F, [0.7, -1.2]), F.eval([0.7, -1.2]));
    }

    #[test]
    fn several_directions_at_once() {
        // g(x, y) = x² y + sin(x y): ∂g/∂x = 2xy + y cos(xy), ∂g/∂y = x² + x cos(xy)
        let (x0, y0) = (0.6_f64, -1.1_f64);
        let x = Dual::<2>::variable(x0, 0);
        let y = Dual::<2>::variable(y0, 1);
        let g = x * x * y + (x * y).sin();
        let c = (x0 * y0).cos();
        assert_relative_eq!(g.eps[0], 2.0 * x0 * y0 + y0 * c, max_relative = 1e-15);
        assert_relative_eq!(g.eps[1], x0 * x0 + x0 * c, max_relative = 1e-15);
    }
}
