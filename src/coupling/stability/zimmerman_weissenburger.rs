//! The Zimmerman–Weissenburger flutter margin of a pair of aeroelastic modes
//! (N. H. Zimmerman and J. T. Weissenburger, J. Aircraft 1(4), 1964; the dissertation
//! §2.9, eq. 2.53): the Routh–Hurwitz discriminant of the pair's quartic, positive while
//! the pair is stable and zero at flutter.

use nalgebra::Complex;

/// The normalised Zimmerman–Weissenburger flutter margin of two modes λ = σ ± i ω
/// (the dissertation eq. 2.53), divided by ((|λ1|² + |λ2|²)/2)², the mean squared natural
/// frequency squared (|λ|² = σ² + ω² = ω_n²; for lightly damped modes ((ω1² + ω2²)/2)² to
/// O(ζ²), and still positive when both modes are overdamped, ω = 0): positive stable, zero
/// at flutter.
///
/// Undamped pair (σ1 = σ2 = 0, the structure in still air without structural damping):
/// the ratio (σ2 − σ1)/(σ2 + σ1) of eq. 2.53 is 0/0 there; it is taken as 0, its value for
/// every pair of equal decay rates σ1 = σ2 → 0, so the margin is the frequency separation
/// ((ω2² − ω1²)/2)² (the limit along other directions lies between 0 and that value).
pub fn zimmerman_weissenburger(a: Complex<f64>, b: Complex<f64>) -> f64 {
    let (s1, w1, s2, w2) = (a.re, a.im, b.re, b.im);
    let dw = (w2 * w2 - w1 * w1) / 2.0;
    let sw = (w2 * w2 + w1 * w1) / 2.0;
    let ms = (s2 + s1) / 2.0;
    let ratio = if s1 == 0.0 && s2 == 0.0 {
        0.0
    } else {
        (s2 - s1) / (s2 + s1)
    };
    let fm = (dw + (s2 * s2 - s1 * s1) / 2.0).powi(2) + 4.0 * s1 * s2 * (sw + 2.0 * ms * ms)
        - (ratio * dw + 2.0 * ms * ms).powi(2);
    let scale = (a.norm_sqr() + b.norm_sqr()) / 2.0;
    fm / (scale * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ZW margin against the Routh–Hurwitz form of the pair's quartic
    /// (λ² − 2σ1λ + |λ1|²)(λ² − 2σ2λ + |λ2|²) = λ⁴ + a3λ³ + a2λ² + a1λ + a0,
    /// F = (a1/a3) a2 − (a1/a3)² − a0 (the same algebra), for damped pairs; the undamped pair
    /// gets the equal-rate limit ((ω2² − ω1²)/2)², which the damped formula approaches along
    /// σ1 = σ2 → 0.
    #[test]
    fn zimmerman_weissenburger_margin() {
        let routh = |a: Complex<f64>, b: Complex<f64>| {
            let (s1, w1, s2, w2) = (a.re, a.im, b.re, b.im);
            let (p1, p2) = (s1 * s1 + w1 * w1, s2 * s2 + w2 * w2);
            let a3 = -2.0 * (s1 + s2);
            let a2 = p1 + p2 + 4.0 * s1 * s2;
            let a1 = -2.0 * (s1 * p2 + s2 * p1);
            let a0 = p1 * p2;
            let m = a1 / a3;
            let scale = (p1 + p2) / 2.0;
            (a2 * m - m * m - a0) / (scale * scale)
        };
        for (a, b) in [
            (Complex::new(-3.0, 100.0), Complex::new(-1.0, 140.0)),
            (Complex::new(-0.5, 100.0), Complex::new(0.7, 104.0)),
            (Complex::new(-20.0, 60.0), Complex::new(-20.0, 61.0)),
        ] {
            let (zw, r) = (zimmerman_weissenburger(a, b), routh(a, b));
            assert!(
                (zw - r).abs() <= 1e-9 * r.abs().max(1e-6),
                "{a} {b}: {zw} vs {r}"
            );
        }
        let (w1, w2) = (100.0f64, 140.0f64);
        let undamped = zimmerman_weissenburger(Complex::new(0.0, w1), Complex::new(-0.0, w2));
        let want = ((w2 * w2 - w1 * w1) / (w2 * w2 + w1 * w1)).powi(2);
        assert!((undamped - want).abs() <= 1e-15, "{undamped} vs {want}");
        let near = zimmerman_weissenburger(Complex::new(-1e-6, w1), Complex::new(-1e-6, w2));
        assert!((near - want).abs() <= 1e-9, "{near} vs {want}");
        // Two overdamped modes (the less stable root of each real pair, ω = 0): finite.
        let real = zimmerman_weissenburger(Complex::new(-3.0, 0.0), Complex::new(-40.0, 0.0));
        assert!(real.is_finite(), "{real}");
    }
}
