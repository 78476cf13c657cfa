//! Four `f64` lanes with element-wise arithmetic: the interleaved surface marches of
//! [`super::strip::shock_expansion::march_chains`] evaluate their common small turns, and
//! the loads the nodal piston increments of four surfaces, in one instruction stream
//! (vectorised by the compiler), lane by lane the same IEEE operations as the scalar code
//! ([`Arithmetic`]), so each lane's result is bit for bit that of the scalar evaluation.

use super::dual::Scalar;
use std::ops::{Add, Div, Mul, Sub};

/// The arithmetic of a formula written once for a [`Scalar`] and for [`Lanes`] (no branch on
/// values: a lane-dependent term enters through a 0/1 mask).
pub trait Arithmetic:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// The constant `v` (in every lane).
    fn splat(v: f64) -> Self;
    /// √x.
    fn root(self) -> Self;
}

impl<T: Scalar> Arithmetic for T {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        T::cst(v)
    }
    #[inline(always)]
    fn root(self) -> Self {
        self.sqrt()
    }
}

impl Arithmetic for Lanes {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Lanes([v; 4])
    }
    #[inline(always)]
    fn root(self) -> Self {
        self.sqrt()
    }
}

/// Four `f64` values operated on element by element.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(align(32))]
pub struct Lanes(pub [f64; 4]);

impl Lanes {
    /// √x in each lane.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        let mut x = self.0;
        for v in &mut x {
            *v = v.sqrt();
        }
        Lanes(x)
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: Lanes) -> Lanes {
                let mut x = self.0;
                for (v, w) in x.iter_mut().zip(o.0) {
                    *v $op w;
                }
                Lanes(x)
            }
        }
        impl $tr<f64> for Lanes {
            type Output = Lanes;
            #[inline(always)]
            fn $f(self, o: f64) -> Lanes {
                let mut x = self.0;
                for v in &mut x {
                    *v $op o;
                }
                Lanes(x)
            }
        }
    };
}

lane_op!(Add, add, +=);
lane_op!(Sub, sub, -=);
lane_op!(Mul, mul, *=);
lane_op!(Div, div, /=);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn element_wise() {
        let a = Lanes([1.0, 2.0, 3.0, 4.0]);
        let b = Lanes([0.5, -1.0, 2.0, 8.0]);
        assert_eq!(a + b, Lanes([1.5, 1.0, 5.0, 12.0]));
        assert_eq!(a - b, Lanes([0.5, 3.0, 1.0, -4.0]));
        assert_eq!(a * b, Lanes([0.5, -2.0, 6.0, 32.0]));
        assert_eq!(a / b, Lanes([2.0, -2.0, 1.5, 0.5]));
        assert_eq!(a * 2.0 - 1.0, Lanes([1.0, 3.0, 5.0, 7.0]));
        assert_eq!((b + 1.0) / 0.5, Lanes([3.0, 0.0, 6.0, 18.0]));
        assert_eq!(Lanes([4.0, 9.0, 0.25, 2.0]).sqrt().0[..3], [2.0, 3.0, 0.5]);
    }
}
