//! The actuator of a spindle-mounted fin (mount.md): a spring k_θ with free-play g acting on
//! the pitch angle θ relative to the commanded deflection δ, and its describing function.
//!
//! Moment on the fin: M_act = −k_θ D(θ − δ) − c_θ θ̇ with the dead zone
//!
//! D(e) = 0 for |e| ≤ g,  D(e) = e − g sign(e) beyond,
//!
//! continuous in e, its slope jumping from 0 (in the gap) to 1 (in contact) at |e| = g;
//! g = 0 is the linear spring. The time steppers locate the crossings of |e| = g inside a
//! step ([`crossing_fraction`]) so that the kinks do not reduce Newmark's order.
//!
//! Describing function of the dead zone (Gelb & Vander Velde, *Multiple-Input Describing
//! Functions and Nonlinear System Design*, 1968, §2.3; Laurenson & Trn, AIAA J. 18(10),
//! 1980): for e = A sin ωt with A > g the fundamental of D(e) is k_eff(A)/k_θ · e with
//!
//! k_eff(A)/k_θ = 1 − (2/π) [asin(g/A) + (g/A) √(1 − (g/A)²)],
//!
//! rising from 0 at A = g to 1 as A → ∞ ([`effective_stiffness_ratio`]).

/// Where the fin is relative to the free-play gap.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contact {
    /// θ − δ < −g: the actuator pushes nose up.
    Negative,
    /// |θ − δ| ≤ g: no actuator stiffness.
    Gap,
    /// θ − δ > g: the actuator pushes nose down.
    Positive,
}

/// The dead-zone spring of the actuator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeadZone {
    /// Actuator stiffness k_θ [N·m/rad].
    pub stiffness: f64,
    /// Free-play half-width g \[rad\] (0: a linear spring).
    pub freeplay: f64,
}

impl DeadZone {
    /// D(e) \[rad\]: the spring's deflection for the relative rotation e = θ − δ \[rad\].
    #[inline]
    pub fn deflection(&self, e: f64) -> f64 {
        let g = self.freeplay;
        if e > g {
            e - g
        } else if e < -g {
            e + g
        } else {
            0.0
        }
    }

    /// dD/de: 1 in contact, 0 in the gap (the contact side at |e| = g exactly, so that
    /// g = 0 is the linear spring everywhere).
    #[inline]
    pub fn slope(&self, e: f64) -> f64 {
        if self.contact(e) == Contact::Gap {
            0.0
        } else {
            1.0
        }
    }

    /// The contact state of e = θ − δ (|e| = g counts as contact when g = 0, as the gap
    /// otherwise).
    #[inline]
    pub fn contact(&self, e: f64) -> Contact {
        let g = self.freeplay;
        if g == 0.0 {
            if e < 0.0 {
                Contact::Negative
            } else {
                Contact::Positive
            }
        } else if e > g {
            Contact::Positive
        } else if e < -g {
            Contact::Negative
        } else {
            Contact::Gap
        }
    }

    /// Whether the spring has a kink at all (free-play > 0).
    pub fn has_freeplay(&self) -> bool {
        self.freeplay > 0.0
    }
}

/// k_eff(A)/k_θ of the dead zone for the amplitude A of e = θ − δ (module docs); 0 for
/// A ≤ g, 1 for g = 0.
pub fn effective_stiffness_ratio(amplitude: f64, freeplay: f64) -> f64 {
    if freeplay <= 0.0 {
        return 1.0;
    }
    if amplitude <= freeplay {
        return 0.0;
    }
    let r = freeplay / amplitude;
    1.0 - 2.0 / std::f64::consts::PI * (r.asin() + r * (1.0 - r * r).sqrt())
}

/// The amplitude A > g with k_eff(A)/k_θ = `ratio` ∈ (0, 1) (the inverse of
/// [`effective_stiffness_ratio`], by bisection on A/g: the ratio is increasing in A).
pub fn amplitude_for_ratio(ratio: f64, freeplay: f64) -> f64 {
    let (mut lo, mut hi) = (1.0f64, 2.0f64);
    while effective_stiffness_ratio(hi * freeplay, freeplay) < ratio && hi < 1e12 {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if effective_stiffness_ratio(mid * freeplay, freeplay) < ratio {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi {
            break;
        }
    }
    0.5 * (lo + hi) * freeplay
}

/// The fraction τ ∈ (0, 1] of a step of length `dt` at which e(t) = θ(t) − δ first
/// reaches `level`, with θ on the step the cubic Hermite interpolant of (θ0, θ̇0) and
/// (θ1, θ̇1) (the Newmark trajectory is that cubic to the order of the method), or None if
/// it does not cross. `level` is the boundary being crossed (±g); the sign change of
/// e − level between the ends is bracketed and refined by bisection to machine precision.
pub fn crossing_fraction(
    (theta0, rate0): (f64, f64),
    (theta1, rate1): (f64, f64),
    dt: f64,
    delta: f64,
    level: f64,
) -> Option<f64> {
    let f = |t: f64| {
        let (t2, t3) = (t * t, t * t * t);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        h00 * theta0 + h10 * dt * rate0 + h01 * theta1 + h11 * dt * rate1 - delta - level
    };
    // the first sign change among a few sub-intervals (a cubic can cross and return),
    // refined by bisection; f(1) = θ1 − δ − level exactly (h01(1) = 1, the others 0)
    const PIECES: usize = 8;
    let side = |v: f64| v > 0.0;
    let (mut a, mut fa) = (0.0, f(0.0));
    for i in 1..=PIECES {
        let b = i as f64 / PIECES as f64;
        let fb = f(b);
        if side(fa) != side(fb) {
            let (mut lo, mut hi) = (a, b);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if side(f(mid)) == side(fa) {
                    lo = mid;
                } else {
                    hi = mid;
                }
                if hi - lo <= 4.0 * f64::EPSILON {
                    break;
                }
            }
            return Some(hi);
        }
        (a, fa) = (b, fb);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_zone_is_continuous_with_unit_slope_in_contact() {
        let d = DeadZone {
            stiffness: 800.0,
            freeplay: 0.01,
        };
        assert_eq!(d.deflection(0.005), 0.0);
        assert_eq!(d.deflection(-0.01), 0.0);
        assert!((d.deflection(0.03) - 0.02).abs() < 1e-15);
        assert!((d.deflection(-0.03) + 0.02).abs() < 1e-15);
        assert_eq!(d.contact(0.0), Contact::Gap);
        assert_eq!(d.contact(0.011), Contact::Positive);
        assert_eq!(d.contact(-0.011), Contact::Negative);
        assert_eq!((d.slope(0.0), d.slope(0.02)), (0.0, 1.0));
        let linear = DeadZone {
            stiffness: 800.0,
            freeplay: 0.0,
        };
        for e in [-0.1, 0.0, 0.2] {
            assert_eq!(linear.deflection(e), e);
            assert_eq!(linear.slope(e), 1.0);
        }
    }

    /// The describing function against the first Fourier sine coefficient of D(A sin φ),
    /// (1/(πA)) ∫₀^{2π} D(A sin φ) sin φ dφ, by the midpoint rule on 200 000 points; and its
    /// limits 0 at A = g and 1 − 4g/(πA) + O((g/A)³) for A ≫ g.
    #[test]
    fn describing_function_is_the_fundamental() {
        let g = 0.01;
        let d = DeadZone {
            stiffness: 1.0,
            freeplay: g,
        };
        for a_over_g in [1.001, 1.2, 2.0, 5.0, 30.0] {
            let a = a_over_g * g;
            let n = 200_000;
            let h = 2.0 * std::f64::consts::PI / n as f64;
            let b1: f64 = (0..n)
                .map(|i| {
                    let phi = (i as f64 + 0.5) * h;
                    d.deflection(a * phi.sin()) * phi.sin()
                })
                .sum::<f64>()
                * h
                / (std::f64::consts::PI * a);
            let df = effective_stiffness_ratio(a, g);
            eprintln!("A/g = {a_over_g}: k_eff/k = {df:.8} (Fourier {b1:.8})");
            assert!((df - b1).abs() < 1e-8, "A/g {a_over_g}: {df} vs {b1}");
        }
        assert_eq!(effective_stiffness_ratio(g, g), 0.0);
        let r = 1e-3;
        let big = effective_stiffness_ratio(g / r, g);
        assert!((big - (1.0 - 4.0 * r / std::f64::consts::PI)).abs() < 1e-8);
        // the inverse
        for ratio in [0.01, 0.3, 0.9, 0.999] {
            let a = amplitude_for_ratio(ratio, g);
            assert!(
                (effective_stiffness_ratio(a, g) - ratio).abs() < 1e-12,
                "{ratio}"
            );
        }
    }

    /// The crossing of a level by the cubic Hermite trajectory, against a cubic with a
    /// known root; None without a sign change.
    #[test]
    fn crossing_of_a_cubic_trajectory() {
        // θ(t) = 0.1 t³ on a step of 1: θ0 = 0, θ̇0 = 0, θ1 = 0.1, θ̇1 = 0.3; crosses 0.0125 at
        // t = 0.5
        let tau = crossing_fraction((0.0, 0.0), (0.1, 0.3), 1.0, 0.0, 0.0125).unwrap();
        assert!((tau - 0.5).abs() < 1e-14, "{tau}");
        // a linear trajectory with δ: θ = 0.2 + 0.4 t, δ = 0.1: e crosses 0.25 at t = 0.375
        let tau = crossing_fraction((0.2, 0.4), (0.6, 0.4), 1.0, 0.1, 0.25).unwrap();
        assert!((tau - 0.375).abs() < 1e-14, "{tau}");
        assert_eq!(
            crossing_fraction((0.0, 1.0), (1.0, 1.0), 1.0, 0.0, 2.0),
            None
        );
    }
}
