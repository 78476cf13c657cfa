//! The trapezoidal planform on a wall, as the lifting-surface method sees it (physics.md §1–2).
//!
//! Body axes: x aft from the root leading edge, y outboard along the span, z up. The root
//! chord c_r lies on the wall y = 0 (a reflection plane), the streamwise tip chord c_t at
//! y = b. Leading edge x_LE(y) = y tan Λ_LE, chord c(y) = c_r + (c_t − c_r) y/b, trailing
//! edge x_TE(y) = x_LE(y) + c(y), so tan Λ_TE = tan Λ_LE − (c_r − c_t)/b.
//!
//! An edge is *supersonic* when the normal Mach number exceeds one, |tan Λ| < β
//! (β = √(M² − 1)), and *subsonic* otherwise: ahead of a subsonic leading edge the flow is
//! disturbed (the diaphragm carries upwash), behind a subsonic trailing edge the wake
//! influences the wing (Kutta condition, Δp = 0 at the edge).

use super::LiftingSurfaceError;

/// Largest leading-edge sweep magnitude \[rad\] (80°, open bound, as for the fin definition).
pub const MAX_SWEEP_RAD: f64 = 80.0 * std::f64::consts::PI / 180.0;

/// Trapezoidal planform with its root on the wall. Lengths in m, sweep in rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Planform {
    /// Root chord c_r \[m\], on the wall y = 0.
    pub root_chord: f64,
    /// Tip chord c_t \[m\] at y = b (0: pointed tip, e.g. a delta wing).
    pub tip_chord: f64,
    /// Span b \[m\], root to tip.
    pub span: f64,
    /// Leading-edge sweep Λ_LE \[rad\], positive swept back, |Λ_LE| < 80°.
    pub sweep_le_rad: f64,
}

impl Planform {
    /// The planform of a fin definition (which keeps the sweep in degrees).
    pub fn from_fin(p: &crate::geometry::fin::Planform) -> Self {
        Self {
            root_chord: p.root_chord,
            tip_chord: p.tip_chord,
            span: p.span,
            sweep_le_rad: p.sweep_le.to_radians(),
        }
    }

    /// Checks every dimension; the error names the quantity and its allowed range.
    pub fn validate(&self) -> Result<(), LiftingSurfaceError> {
        let check = |quantity: &'static str, value: f64, min: f64, max: f64, min_open: bool| {
            let below = if min_open { value <= min } else { value < min };
            if !value.is_finite() || below || value >= max {
                Err(LiftingSurfaceError::Planform {
                    quantity,
                    value,
                    min,
                    max,
                    min_open,
                })
            } else {
                Ok(())
            }
        };
        check("root_chord [m]", self.root_chord, 0.0, f64::INFINITY, true)?;
        check("tip_chord [m]", self.tip_chord, 0.0, f64::INFINITY, false)?;
        check("span [m]", self.span, 0.0, f64::INFINITY, true)?;
        check(
            "|sweep_le_rad| [rad]",
            self.sweep_le_rad.abs(),
            0.0,
            MAX_SWEEP_RAD,
            false,
        )
    }

    /// tan Λ_LE.
    pub fn tan_le(&self) -> f64 {
        self.sweep_le_rad.tan()
    }

    /// tan Λ_TE = tan Λ_LE − (c_r − c_t)/b.
    pub fn tan_te(&self) -> f64 {
        self.tan_le() - (self.root_chord - self.tip_chord) / self.span
    }

    /// Leading edge x_LE(y) \[m\].
    pub fn x_le(&self, y: f64) -> f64 {
        y * self.tan_le()
    }

    /// Local chord c(y) \[m\].
    pub fn chord(&self, y: f64) -> f64 {
        self.root_chord + (self.tip_chord - self.root_chord) * y / self.span
    }

    /// Trailing edge x_TE(y) \[m\].
    pub fn x_te(&self, y: f64) -> f64 {
        self.x_le(y) + self.chord(y)
    }

    /// Planform area S = (c_r + c_t) b / 2 \[m²\].
    pub fn area(&self) -> f64 {
        0.5 * (self.root_chord + self.tip_chord) * self.span
    }

    /// Most upstream x of the planform \[m\] (root or tip leading edge).
    pub fn x_min(&self) -> f64 {
        self.x_le(self.span).min(0.0)
    }

    /// Most downstream x of the planform \[m\] (root or tip trailing edge).
    pub fn x_max(&self) -> f64 {
        self.x_te(self.span).max(self.root_chord)
    }

    /// Whether (x, y) lies on the closed planform.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        (0.0..=self.span).contains(&y) && x >= self.x_le(y) && x <= self.x_te(y)
    }

    /// The nearest point of the planform in the streamwise sense: y clamped to [0, b], then
    /// x clamped to [x_LE(y), x_TE(y)].
    pub fn clamp(&self, x: f64, y: f64) -> (f64, f64) {
        let y = y.clamp(0.0, self.span);
        (x.clamp(self.x_le(y), self.x_te(y)), y)
    }

    /// Leading edge subsonic: |tan Λ_LE| > β.
    pub fn leading_edge_is_subsonic(&self, beta: f64) -> bool {
        self.tan_le().abs() > beta
    }

    /// Trailing edge subsonic: |tan Λ_TE| > β.
    pub fn trailing_edge_is_subsonic(&self, beta: f64) -> bool {
        self.tan_te().abs() > beta
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn atm() -> Planform {
        Planform::from_fin(&crate::geometry::fin::Planform::default())
    }

    #[test]
    fn atm_edges_and_area() {
        let p = atm();
        let t = 30f64.to_radians().tan();
        assert!((p.x_le(0.22) - 0.22 * t).abs() < 1e-15);
        assert!((p.x_te(0.11) - (0.11 * t + 0.1)).abs() < 1e-15);
        assert!((p.area() - 0.022).abs() < 1e-15);
        assert!((p.tan_te() - t).abs() < 1e-15);
        // M 1.3: β = 0.831 > tan 30° = 0.577, both edges supersonic; M 1.1: β = 0.458, subsonic.
        let beta = |m: f64| (m * m - 1.0).sqrt();
        assert!(!p.leading_edge_is_subsonic(beta(1.3)));
        assert!(p.leading_edge_is_subsonic(beta(1.1)));
        assert!(p.trailing_edge_is_subsonic(beta(1.1)));
        assert!(p.contains(0.05, 0.0) && p.contains(0.22 * t, 0.22));
        assert!(!p.contains(0.0, 0.1));
        let (x, y) = p.clamp(-1.0, 0.3);
        assert_eq!((x, y), (0.22 * t, 0.22));
    }

    #[test]
    fn invalid_planforms_name_the_quantity() {
        let mut p = atm();
        p.span = 0.0;
        let e = p.validate().unwrap_err().to_string();
        println!("{e}");
        assert!(e.contains("span") && e.contains("(0"));
        let mut p = atm();
        p.sweep_le_rad = 85f64.to_radians();
        let e = p.validate().unwrap_err().to_string();
        println!("{e}");
        assert!(e.contains("sweep"));
        let mut p = atm();
        p.tip_chord = f64::NAN;
        assert!(p.validate().is_err());
        p.tip_chord = 0.0;
        assert!(p.validate().is_ok());
    }
}
