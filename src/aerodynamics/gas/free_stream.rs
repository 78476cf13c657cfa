//! The free stream of a flight condition (physics.md §4.1).
//!
//! From the Mach number M∞, the dynamic pressure q∞ and the incidence α:
//! P∞ = 2 q∞ / (γ M∞²); T∞ from the 1976 U.S. Standard Atmosphere at pressure P∞ (unless
//! a static temperature is given); a∞ = √(γ R T∞), V∞ = M∞ a∞, ρ∞ = P∞ / (R T∞).

use super::atmosphere::{temperature_at_pressure, AtmosphereError, P_MAX_PA, P_MIN_PA};
use std::fmt;

/// Ratio of specific heats of air, γ.
pub const GAMMA: f64 = 1.4;
/// Specific gas constant of air R [J/(kg·K)] (physics.md §4.1).
pub const GAS_CONSTANT: f64 = 287.05;

/// Largest incidence magnitude accepted \[rad\] (the strip method is meaningless beyond).
pub const MAX_INCIDENCE_RAD: f64 = std::f64::consts::FRAC_PI_4;

/// A flight condition as the user gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowCondition {
    /// Free-stream Mach number M∞ \[1\] (> 1).
    pub mach: f64,
    /// Dynamic pressure q∞ \[Pa\] (≥ 0).
    pub dynamic_pressure: f64,
    /// Incidence α \[rad\], positive nose up.
    pub alpha: f64,
    /// Static temperature T∞ \[K\]; `None`: the standard atmosphere at P∞.
    pub static_temperature: Option<f64>,
}

/// Free-stream state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeStream {
    pub mach: f64,
    /// q∞ \[Pa\].
    pub dynamic_pressure: f64,
    /// α \[rad\].
    pub alpha: f64,
    /// P∞ \[Pa\].
    pub pressure: f64,
    /// T∞ \[K\].
    pub temperature: f64,
    /// ρ∞ [kg/m³].
    pub density: f64,
    /// a∞ [m/s].
    pub speed_of_sound: f64,
    /// V∞ [m/s].
    pub velocity: f64,
}

/// A flight condition the model cannot use; names the quantity and its limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlowError {
    /// M∞ ≤ 1 or not finite.
    Mach { value: f64 },
    /// q∞ < 0 or not finite.
    DynamicPressure { value: f64 },
    /// |α| beyond [`MAX_INCIDENCE_RAD`] or not finite.
    Incidence { value: f64 },
    /// Static temperature ≤ 0 or not finite.
    Temperature { value: f64 },
    /// P∞ outside the standard atmosphere's range.
    Atmosphere(AtmosphereError),
}

impl fmt::Display for FlowError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            FlowError::Mach { value } => write!(f, "Mach = {value} is not supersonic: Mach must be > 1"),
            FlowError::DynamicPressure { value } => write!(f, "dynamic pressure q = {value} Pa must be finite and >= 0"),
            FlowError::Incidence { value } => write!(
                f,
                "incidence alpha = {value} rad ({:.3} deg) is outside [-{MAX_INCIDENCE_RAD:.4}, {MAX_INCIDENCE_RAD:.4}] rad",
                value.to_degrees()
            ),
            FlowError::Temperature { value } => write!(f, "static temperature = {value} K must be finite and > 0"),
            FlowError::Atmosphere(e) => write!(f, "free-stream pressure: {e}"),
        }
    }
}

impl std::error::Error for FlowError {}

impl FreeStream {
    /// Validates a flight condition and derives the free-stream state. At q∞ = 0 (still
    /// air) the pressure is zero and the temperature is that of the given value or of the
    /// standard atmosphere's upper limit is not needed: T∞ is set to the sea-level value
    /// only to keep a∞ finite; all loads vanish with P∞.
    pub fn new(c: FlowCondition) -> Result<Self, FlowError> {
        if !(c.mach.is_finite() && c.mach > 1.0) {
            return Err(FlowError::Mach { value: c.mach });
        }
        if !(c.dynamic_pressure.is_finite() && c.dynamic_pressure >= 0.0) {
            return Err(FlowError::DynamicPressure {
                value: c.dynamic_pressure,
            });
        }
        if !(c.alpha.is_finite() && c.alpha.abs() <= MAX_INCIDENCE_RAD) {
            return Err(FlowError::Incidence { value: c.alpha });
        }
        let pressure = 2.0 * c.dynamic_pressure / (GAMMA * c.mach * c.mach);
        let temperature = match c.static_temperature {
            Some(t) if t.is_finite() && t > 0.0 => t,
            Some(t) => return Err(FlowError::Temperature { value: t }),
            None if pressure == 0.0 => STILL_AIR_TEMPERATURE,
            None => temperature_at_pressure(pressure).map_err(FlowError::Atmosphere)?,
        };
        let speed_of_sound = (GAMMA * GAS_CONSTANT * temperature).sqrt();
        Ok(Self {
            mach: c.mach,
            dynamic_pressure: c.dynamic_pressure,
            alpha: c.alpha,
            pressure,
            temperature,
            density: pressure / (GAS_CONSTANT * temperature),
            speed_of_sound,
            velocity: c.mach * speed_of_sound,
        })
    }
}

/// The dynamic pressure at which P∞ = 2q/(γM²) is the 1976 U.S. Standard Atmosphere's
/// lowest pressure (0.3734 Pa, 86 km) \[Pa\]: q = γ/2 M² P(86 km) (1.65 Pa at M 2.51, 2.35 Pa at M 3). The
/// smallest positive q the standard atmosphere gives a temperature for, and the lowest q the
/// flutter search resolves ([`crate::coupling::stability::flutter::FlutterAnalysis::q_lowest`]).
pub fn lowest_dynamic_pressure(mach: f64) -> f64 {
    0.5 * GAMMA * mach * mach * P_MIN_PA
}

/// The dynamic pressure at which P∞ is the standard atmosphere's sea-level pressure
/// (101 325 Pa) \[Pa\]: q = γ/2 M² P₀, the largest q it gives a temperature for.
pub fn highest_dynamic_pressure(mach: f64) -> f64 {
    0.5 * GAMMA * mach * mach * P_MAX_PA
}

/// Temperature used at q∞ = 0, where no pressure altitude exists (sea level, 288.15 K).
const STILL_AIR_TEMPERATURE: f64 = 288.15;

#[cfg(test)]
mod tests {
    use super::*;

    fn cond(mach: f64, q: f64, alpha_deg: f64) -> FlowCondition {
        FlowCondition {
            mach,
            dynamic_pressure: q,
            alpha: alpha_deg.to_radians(),
            static_temperature: None,
        }
    }

    /// At the lowest and highest dynamic pressure of the standard atmosphere the free stream
    /// exists (P∞ within the table to its rounding slack), just outside it does not.
    #[test]
    fn standard_atmosphere_dynamic_pressure_range() {
        for k in 0..=400 {
            let mach = 1.0 + 1e-6 + k as f64 * 0.0225;
            for (q, inside) in [
                (lowest_dynamic_pressure(mach), true),
                (highest_dynamic_pressure(mach), true),
                (lowest_dynamic_pressure(mach) * (1.0 - 1e-9), false),
                (highest_dynamic_pressure(mach) * (1.0 + 1e-9), false),
            ] {
                let fs = FreeStream::new(FlowCondition {
                    dynamic_pressure: q,
                    ..cond(mach, 0.0, 0.0)
                });
                assert_eq!(fs.is_ok(), inside, "M {mach}, q {q}: {fs:?}");
            }
        }
        assert!((lowest_dynamic_pressure(2.51) - 1.6465).abs() < 1e-3);
    }

    /// physics.md §8: q = 108 kPa, M = 2.51 → P∞ = 24 490 Pa, T∞ = 219.93 K, ρ∞ = 0.3879;
    /// q = 113.5 kPa → 25 740 Pa, 222.01 K, 0.4038 kg/m³.
    #[test]
    fn spot_values() {
        for (q, p, t, rho) in [
            (108e3, 24_490.0, 219.93, 0.3879),
            (113.5e3, 25_740.0, 222.01, 0.4038),
        ] {
            let fs = FreeStream::new(cond(2.51, q, 0.5)).unwrap();
            // The spec prints P∞ to four significant digits (25 740 for 25 736.6 Pa).
            assert!((fs.pressure - p).abs() < 5e-4 * p, "{}", fs.pressure);
            assert!((fs.temperature - t).abs() < 0.02, "{}", fs.temperature);
            assert!((fs.density - rho).abs() < 2e-4, "{}", fs.density);
            assert!((fs.velocity - 2.51 * (1.4f64 * 287.05 * fs.temperature).sqrt()).abs() < 1e-9);
        }
    }

    #[test]
    fn rejects_bad_conditions() {
        assert!(matches!(
            FreeStream::new(cond(0.9, 1e5, 0.0)),
            Err(FlowError::Mach { .. })
        ));
        assert!(matches!(
            FreeStream::new(cond(f64::NAN, 1e5, 0.0)),
            Err(FlowError::Mach { .. })
        ));
        assert!(matches!(
            FreeStream::new(cond(2.0, -1.0, 0.0)),
            Err(FlowError::DynamicPressure { .. })
        ));
        assert!(matches!(
            FreeStream::new(cond(2.0, 1e5, 60.0)),
            Err(FlowError::Incidence { .. })
        ));
        let mut c = cond(2.0, 1e5, 0.0);
        c.static_temperature = Some(0.0);
        assert!(matches!(
            FreeStream::new(c),
            Err(FlowError::Temperature { .. })
        ));
        assert!(FreeStream::new(cond(1.0, 1e5, 0.0))
            .unwrap_err()
            .to_string()
            .contains("Mach"));
        let still = FreeStream::new(cond(2.0, 0.0, 0.0)).unwrap();
        assert_eq!(still.pressure, 0.0);
    }
}
