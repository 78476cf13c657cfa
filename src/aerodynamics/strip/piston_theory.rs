//! Local piston theory: the unsteady pressure increment about the shock-expansion
//! solution (physics.md §4.3; the dissertation §3.3.1 and §4.3.2; Zhang, Ye & Liu, local
//! piston theory, AIAA J. 2009).
//!
//! With the local SE state (P_SE, a_SE, M_SE) as the piston's cylinder conditions,
//!
//! P_PT = γ P_SE [ c1 (w1/a) + c2 (2 w0 w1 + w1²)/a² + c3 (3 w0² w1 + 3 w0 w1² + w1³)/a³ ],
//!
//! a = a_SE, with w1 the surface's normal velocity into the flow and w0 the steady normal
//! velocity relative to the local flow. It is the cubic piston expansion
//! γ P [c1 W + c2 W² + c3 W³] in W = (w0 + w1)/a with the steady part (w1 = 0) removed,
//! since the SE solution already carries it.
//!
//! Which w0 ([`PistonDownwash`]): the SE state is computed on the instantaneous deformed
//! surface, so the local flow it describes is already tangent to the surface and the steady
//! normal velocity relative to it is zero: **w0 = 0** (the default, [`PistonDownwash::Motion`]:
//! LPT sees the motion-induced normal velocity only; physics.md §4.3 as corrected). The
//! dissertation's reading (its §4.3.2), w0 = V_SE tan δ_s with δ_s the local surface
//! inclination to the free stream, expands about a flow that has not turned and so counts
//! the steady turn twice; it is kept as [`PistonDownwash::SurfaceInclination`] for
//! comparison with the dissertation.

use super::piston_coefficients::{piston_coefficients_prepared, CoefficientSet};
use crate::aerodynamics::dual::Scalar;
use std::fmt;

/// The steady normal velocity w0 about which the piston expansion is taken (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PistonDownwash {
    /// w0 = 0: the SE flow is tangent to the deformed surface; LPT sees the motion only
    /// (default).
    #[default]
    Motion,
    /// w0 = V_SE tan δ_s, δ_s the surface inclination to the free stream (the
    /// dissertation's form, which counts the steady turn twice).
    SurfaceInclination,
}

/// Order of the piston expansion kept in the unsteady increment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PistonOrder {
    /// c1 term only: linear in w1.
    First,
    /// Adds the c2 terms.
    Second,
    /// Adds the c3 terms (default).
    #[default]
    Third,
}

impl PistonOrder {
    /// From 1, 2 or 3.
    pub fn from_number(n: i64) -> Option<Self> {
        match n {
            1 => Some(Self::First),
            2 => Some(Self::Second),
            3 => Some(Self::Third),
            _ => None,
        }
    }

    /// 1, 2 or 3.
    pub fn number(self) -> u8 {
        match self {
            Self::First => 1,
            Self::Second => 2,
            Self::Third => 3,
        }
    }
}

impl fmt::Display for PistonOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.number())
    }
}

/// The LPT pressure increment P_PT \[Pa\] at one surface point.
///
/// `p_se` \[Pa\], `a_se` [m/s], `mach_se` \[1\]: local SE state; `w0`, `w1` [m/s]: steady and
/// unsteady downwash (positive into the flow). For the shock-corrected coefficient set,
/// the compression c3 is used when the total downwash w0 + w1 is into the flow.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn piston_increment<T: Scalar>(
    p_se: T,
    a_se: T,
    mach_se: T,
    w0: T,
    w1: T,
    order: PistonOrder,
    set: CoefficientSet,
    gamma: f64,
) -> T {
    let inv_a = T::cst(1.0) / a_se;
    piston_increment_normalised(p_se, mach_se, w0 * inv_a, w1 * inv_a, order, set, gamma)
}

/// [`piston_increment`] in piston Mach numbers u0 = w0/a, u1 = w1/a \[1\]:
/// P_PT = γ P_SE [c1 u1 + c2 (2 u0 u1 + u1²) + c3 (3 u0² u1 + 3 u0 u1² + u1³)] \[Pa\]
/// (terms kept per `order`; c_i at `mach_se`).
#[inline]
pub fn piston_increment_normalised<T: Scalar>(
    p_se: T,
    mach_se: T,
    u0: T,
    u1: T,
    order: PistonOrder,
    set: CoefficientSet,
    gamma: f64,
) -> T {
    let b2 = (mach_se - 1.0) * (mach_se + 1.0);
    let q = T::cst(1.0) / (mach_se * b2);
    piston_increment_prepared(p_se, mach_se, b2, q, u0, u1, order, set, gamma)
}

/// [`piston_increment_normalised`] given m² = M_SE² − 1 and q = 1/(M_SE m²) (see
/// [`piston_coefficients_prepared`]).
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn piston_increment_prepared<T: Scalar>(
    p_se: T,
    mach_se: T,
    b2: T,
    q: T,
    u0: T,
    u1: T,
    order: PistonOrder,
    set: CoefficientSet,
    gamma: f64,
) -> T {
    let compression = (u0 + u1).re() > 0.0;
    let [c1, c2, c3] = piston_coefficients_prepared(mach_se, b2, q, gamma, set, compression);
    let mut s = c1;
    if order != PistonOrder::First {
        // c1 + c2 (2u0 + u1) [+ c3 (3u0² + 3u0 u1 + u1²)], times u1 below
        let mut quadratic = c2 * (u0 * 2.0 + u1);
        if order == PistonOrder::Third {
            quadratic = quadratic + c3 * ((u0 + u1) * u0 * 3.0 + u1 * u1);
        }
        s = s + quadratic;
    }
    p_se * s * u1 * gamma
}

#[cfg(test)]
mod tests {
    use super::super::piston_coefficients::piston_coefficients;
    use super::*;

    /// The increment is the full cubic in (w0 + w1) minus its steady part.
    #[test]
    fn increment_is_cubic_difference() {
        let (p, a, m, g) = (2.0e4, 300.0, 2.5, 1.4);
        let set = CoefficientSet::VanDyke;
        let [c1, c2, c3] = piston_coefficients(m, g, set, true);
        let cubic = |w: f64| g * p * (c1 * w / a + c2 * (w / a).powi(2) + c3 * (w / a).powi(3));
        for (w0, w1) in [(10.0, 3.0), (-20.0, 1.5), (0.0, -4.0)] {
            let lpt = piston_increment(p, a, m, w0, w1, PistonOrder::Third, set, g);
            let exact = cubic(w0 + w1) - cubic(w0);
            assert!((lpt - exact).abs() < 1e-9 * exact.abs(), "{lpt} vs {exact}");
        }
    }

    /// First order is linear in w1 and independent of w0.
    #[test]
    fn first_order_is_linear() {
        let f = |w1: f64| {
            piston_increment(
                2.0e4,
                300.0,
                2.5,
                7.0,
                w1,
                PistonOrder::First,
                CoefficientSet::VanDyke,
                1.4,
            )
        };
        assert!((f(2.0) - 2.0 * f(1.0)).abs() < 1e-12 * f(2.0).abs());
        assert!((f(-3.0) + 3.0 * f(1.0)).abs() < 1e-12 * f(1.0).abs());
        let g = piston_increment(
            2.0e4,
            300.0,
            2.5,
            -50.0,
            1.0,
            PistonOrder::First,
            CoefficientSet::VanDyke,
            1.4,
        );
        assert_eq!(f(1.0), g);
        // Classical piston theory: Δp = ρ a V... first order: γ p c1 w/a = ρ a² c1 w / a.
        let rho_a = 1.4 * 2.0e4 / 300.0; // γ p / a = ρ a
        assert!((f(1.0) - rho_a * 2.5 / (2.5f64 * 2.5 - 1.0).sqrt()).abs() < 1e-12 * f(1.0));
    }
}
