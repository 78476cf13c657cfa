//! U.S. Standard Atmosphere, 1976 (NOAA-S/T 76-1562, NOAA/NASA/USAF, 1976),
//! 0–86 km geometric altitude: the seven geopotential layers of linear
//! molecular-scale temperature T_M up to H = 84.852 km'. `f64` only.
//!
//! Constants (Standard, Tables 2–4): g0 = 9.80665 m²/(s² m'),
//! R* = 8314.32 J/(kmol K), M0 = 28.9644 kg/kmol (R = R*/M0 = 287.053 J/(kg K)),
//! r0 = 6 356 766 m, γ = 1.4, P0 = 101 325 Pa, T0 = 288.15 K.
//!
//! Per layer b (base H_b, T_M,b, P_b, lapse L_b = dT_M/dH (K/m')), eqs. 33a
//! and 33b of the Standard:
//! * T_M = T_M,b + L_b (H − H_b)
//! * L_b ≠ 0: P = P_b [T_M,b / T_M]^(g0 M0/(R* L_b))
//! * L_b = 0: P = P_b exp(−g0 M0 (H − H_b)/(R* T_M,b))
//!
//! and exactly invertible in closed form:
//! * L_b ≠ 0: T_M = T_M,b (P/P_b)^(−R* L_b/(g0 M0)), H = H_b + (T_M − T_M,b)/L_b
//! * L_b = 0: H = H_b − (R* T_M,b/(g0 M0)) ln(P/P_b)
//!
//! Geopotential H (m') and geometric Z (m) altitude (eq. 18): H = r0 Z/(r0 + Z).
//! Density ρ = P M0/(R* T_M), speed of sound a = √(γ R* T_M/M0). Kinetic
//! temperature T = T_M · M/M0 with M/M0 = 1 below
//! Z = 80 km and from the Standard's Table 8 (0.5 km steps, linearly
//! interpolated here) between 80 and 86 km; it differs from T_M by at most
//! 0.042 % (0.079 K at 86 km). Density and speed of sound do not depend on it.

use std::fmt;

/// Standard sea-level gravity g0 (m²/(s² m')).
pub const G0: f64 = 9.80665;
/// Universal gas constant R* of the Standard (J/(kmol K)).
pub const R_STAR: f64 = 8314.32;
/// Sea-level mean molar mass M0 (kg/kmol).
pub const M0: f64 = 28.9644;
/// Specific gas constant of air R = R*/M0 (J/(kg K)) (287.053).
pub const R_AIR: f64 = R_STAR / M0;
/// Effective Earth radius r0 for the H–Z conversion (m).
pub const R0_M: f64 = 6_356_766.0;
/// Ratio of specific heats used for the speed of sound.
pub const GAMMA: f64 = 1.4;
/// Upper limit: geometric altitude 86 km (m).
pub const Z_MAX_M: f64 = 86_000.0;
/// Upper limit as geopotential altitude, r0·86 km/(r0 + 86 km) = 84 852.046 m'.
pub const H_MAX_M: f64 = R0_M * Z_MAX_M / (R0_M + Z_MAX_M);

/// Layer bases: geopotential altitude H_b (m') (Standard, Table 4).
const H_B: [f64; 7] = [
    0.0, 11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0,
];
/// Molecular-scale temperature at the layer bases (K) (Table 4).
const T_B: [f64; 7] = [288.15, 216.65, 216.65, 228.65, 270.65, 270.65, 214.65];
/// Lapse rates L_b (K/m') (Table 4).
const L_B: [f64; 7] = [-0.0065, 0.0, 0.001, 0.0028, 0.0, -0.0028, -0.002];
/// Base pressures (Pa): the layer equations chained upward from P0 with the
/// constants above (40-digit evaluation; the Standard's Table 4 prints
/// 1.01325e5, 2.2632e4, 5.4748e3, 8.6801e2, 1.1090e2, 6.6938e1, 3.9564).
/// `base_pressures_are_the_chained_layer_equations` re-derives them.
const P_B: [f64; 7] = [
    101_325.0,
    22_632.063_973_462_93,
    5_474.888_669_677_78,
    868.018_684_755_227_3,
    110.906_305_554_965_88,
    66.938_873_118_687_27,
    3.956_420_428_040_728_7,
];
/// Pressure at the top, H = 84 852.046 m' (Z = 86 km) (Pa).
pub const P_MIN_PA: f64 = 0.373_380_461_831_057_9;
/// Pressure at the bottom (Z = 0) (Pa).
pub const P_MAX_PA: f64 = 101_325.0;

/// Table 8 of the Standard: M/M0 at Z = 80.0, 80.5, …, 86.0 km.
const MOLAR_MASS_RATIO: [f64; 13] = [
    1.0, 0.999996, 0.999989, 0.999971, 0.999941, 0.999909, 0.999870, 0.999829, 0.999786, 0.999741,
    0.999694, 0.999641, 0.999579,
];
const Z_TABLE8_M: f64 = 80_000.0;
const DZ_TABLE8_M: f64 = 500.0;

/// Atmospheric state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtmosphereState {
    /// Kinetic temperature T (K) (equal to T_M below 80 km).
    pub temperature_k: f64,
    /// Pressure (Pa).
    pub pressure_pa: f64,
    /// Density (kg/m³).
    pub density_kg_m3: f64,
    /// Speed of sound (m/s).
    pub speed_of_sound_m_s: f64,
}

/// Out-of-range or invalid inputs, with the offending value and the valid range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AtmosphereError {
    /// Geopotential altitude outside [0, 84 852.046] m'.
    GeopotentialAltitudeOutOfRange {
        altitude_m: f64,
        min_m: f64,
        max_m: f64,
    },
    /// Geometric altitude outside [0, 86 000] m.
    GeometricAltitudeOutOfRange {
        altitude_m: f64,
        min_m: f64,
        max_m: f64,
    },
    /// Pressure outside [P(86 km), P0] = [0.37338, 101325] Pa.
    PressureOutOfRange {
        pressure_pa: f64,
        min_pa: f64,
        max_pa: f64,
    },
    /// NaN or infinite input.
    NonFinite,
}

impl fmt::Display for AtmosphereError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::GeopotentialAltitudeOutOfRange {
                altitude_m,
                min_m,
                max_m,
            } => write!(
                f,
                "geopotential altitude {altitude_m} m' outside the 1976 U.S. Standard \
                 Atmosphere range [{min_m}, {max_m}] m' (0-86 km geometric)"
            ),
            Self::GeometricAltitudeOutOfRange {
                altitude_m,
                min_m,
                max_m,
            } => write!(
                f,
                "geometric altitude {altitude_m} m outside the 1976 U.S. Standard Atmosphere \
                 range [{min_m}, {max_m}] m"
            ),
            Self::PressureOutOfRange {
                pressure_pa,
                min_pa,
                max_pa,
            } => write!(
                f,
                "pressure {pressure_pa} Pa outside the 1976 U.S. Standard Atmosphere range \
                 [{min_pa}, {max_pa}] Pa (0-86 km geometric)"
            ),
            Self::NonFinite => write!(f, "non-finite input to the standard atmosphere"),
        }
    }
}

impl std::error::Error for AtmosphereError {}

/// Geopotential altitude H = r0 Z/(r0 + Z) (m') from geometric Z (m) (eq. 18).
#[inline]
pub fn geopotential_from_geometric(z_m: f64) -> f64 {
    R0_M * z_m / (R0_M + z_m)
}

/// Geometric altitude Z = r0 H/(r0 − H) (m) from geopotential H (m').
#[inline]
pub fn geometric_from_geopotential(h_m: f64) -> f64 {
    R0_M * h_m / (R0_M - h_m)
}

/// Index of the layer containing geopotential altitude `h` (0 ≤ h ≤ H_MAX).
#[inline]
fn layer_of_altitude(h: f64) -> usize {
    H_B[1..].iter().filter(|&&hb| h >= hb).count()
}

/// Index of the layer containing pressure `p` (P_MIN ≤ p ≤ P0).
#[inline]
fn layer_of_pressure(p: f64) -> usize {
    P_B[1..].iter().filter(|&&pb| p <= pb).count()
}

/// M/M0 at geometric altitude Z (Table 8, linear interpolation).
#[inline]
fn molar_mass_ratio(z_m: f64) -> f64 {
    if z_m <= Z_TABLE8_M {
        return 1.0;
    }
    let s = ((z_m - Z_TABLE8_M) / DZ_TABLE8_M).min(12.0);
    let i = (s as usize).min(11);
    let f = s - i as f64;
    MOLAR_MASS_RATIO[i] + f * (MOLAR_MASS_RATIO[i + 1] - MOLAR_MASS_RATIO[i])
}

/// State from pressure and molecular-scale temperature at geopotential H.
#[inline]
fn state(p: f64, t_m: f64, h_m: f64) -> AtmosphereState {
    let ratio = molar_mass_ratio(geometric_from_geopotential(h_m));
    AtmosphereState {
        temperature_k: t_m * ratio,
        pressure_pa: p,
        density_kg_m3: p / (R_AIR * t_m),
        speed_of_sound_m_s: (GAMMA * R_AIR * t_m).sqrt(),
    }
}

/// State at geopotential altitude `h_m` (m'), 0 ≤ H ≤ 84 852.046 m'.
pub fn at_geopotential_altitude(h_m: f64) -> Result<AtmosphereState, AtmosphereError> {
    if !h_m.is_finite() {
        return Err(AtmosphereError::NonFinite);
    }
    if !(0.0..=H_MAX_M).contains(&h_m) {
        return Err(AtmosphereError::GeopotentialAltitudeOutOfRange {
            altitude_m: h_m,
            min_m: 0.0,
            max_m: H_MAX_M,
        });
    }
    let i = layer_of_altitude(h_m);
    let dh = h_m - H_B[i];
    let (tb, lb, pb) = (T_B[i], L_B[i], P_B[i]);
    let t_m = tb + lb * dh;
    let p = if lb == 0.0 {
        pb * (-G0 * dh / (R_AIR * tb)).exp()
    } else {
        pb * (tb / t_m).powf(G0 / (R_AIR * lb))
    };
    Ok(state(p, t_m, h_m))
}

/// State at geometric altitude `z_m` (m), 0 ≤ Z ≤ 86 000 m.
pub fn at_geometric_altitude(z_m: f64) -> Result<AtmosphereState, AtmosphereError> {
    if !z_m.is_finite() {
        return Err(AtmosphereError::NonFinite);
    }
    if !(0.0..=Z_MAX_M).contains(&z_m) {
        return Err(AtmosphereError::GeometricAltitudeOutOfRange {
            altitude_m: z_m,
            min_m: 0.0,
            max_m: Z_MAX_M,
        });
    }
    at_geopotential_altitude(geopotential_clamped(z_m))
}

/// H(Z), kept inside [0, H_MAX] against rounding at Z = 86 km.
#[inline]
fn geopotential_clamped(z_m: f64) -> f64 {
    geopotential_from_geometric(z_m).min(H_MAX_M)
}

/// Geopotential altitude H (m') and molecular-scale temperature T_M (K) at
/// pressure `p_pa` (exact per-layer inverse).
#[inline]
fn invert_pressure(p_pa: f64) -> Result<(f64, f64), AtmosphereError> {
    if !p_pa.is_finite() {
        return Err(AtmosphereError::NonFinite);
    }
    // 1e−12 relative slack so that the pressure computed at exactly 0 or 86 km
    // (which may round an ulp past the constants) is accepted.
    if !(P_MIN_PA * (1.0 - 1e-12)..=P_MAX_PA * (1.0 + 1e-12)).contains(&p_pa) {
        return Err(AtmosphereError::PressureOutOfRange {
            pressure_pa: p_pa,
            min_pa: P_MIN_PA,
            max_pa: P_MAX_PA,
        });
    }
    let i = layer_of_pressure(p_pa);
    let (hb, tb, lb, pb) = (H_B[i], T_B[i], L_B[i], P_B[i]);
    let (h, t_m) = if lb == 0.0 {
        (hb - R_AIR * tb / G0 * (p_pa / pb).ln(), tb)
    } else {
        let t_m = tb * (p_pa / pb).powf(-R_AIR * lb / G0);
        (hb + (t_m - tb) / lb, t_m)
    };
    Ok((h.clamp(0.0, H_MAX_M), t_m))
}

/// Geopotential altitude (m') at which the standard pressure equals `p_pa`
/// (valid for 0.37338 Pa ≤ p ≤ 101 325 Pa, i.e. 0–86 km geometric).
pub fn geopotential_altitude_at_pressure(p_pa: f64) -> Result<f64, AtmosphereError> {
    invert_pressure(p_pa).map(|(h, _)| h)
}

/// Kinetic temperature (K) at the altitude where the standard pressure is
/// `p_pa` (physics.md §4.1: T∞ at P∞). Below 80 km this is T_M; the speed of
/// sound and density at that pressure are in [`at_pressure`].
pub fn temperature_at_pressure(p_pa: f64) -> Result<f64, AtmosphereError> {
    invert_pressure(p_pa).map(|(h, t_m)| t_m * molar_mass_ratio(geometric_from_geopotential(h)))
}

/// d ln T / d ln P of the standard atmosphere at the pressure `p_pa` (T the kinetic
/// temperature of [`temperature_at_pressure`]), exactly, from the layer equations of the
/// module docs: d ln T_M/d ln P = −R* L_b/(g0 M0) in a gradient layer, 0 in an isothermal
/// one, plus above 80 km the molar-mass ratio's slope, d ln(M/M0)/dz · dz/dH · dH/d ln P
/// with dH/d ln P = −R* T_M/(g0 M0) (hydrostatic) and dz/dH = r0²/(r0 − H)² (the ratio is
/// linear between its table points; at a table point, the slope of the segment above).
pub fn log_temperature_slope_at_pressure(p_pa: f64) -> Result<f64, AtmosphereError> {
    let (h, t_m) = invert_pressure(p_pa)?;
    let lb = L_B[layer_of_pressure(p_pa)];
    let mut slope = -R_AIR * lb / G0;
    let z = geometric_from_geopotential(h);
    if z > Z_TABLE8_M {
        let s = ((z - Z_TABLE8_M) / DZ_TABLE8_M).min(12.0);
        let i = (s as usize).min(11);
        let dratio_dz = (MOLAR_MASS_RATIO[i + 1] - MOLAR_MASS_RATIO[i]) / DZ_TABLE8_M;
        let dz_dh = (R0_M / (R0_M - h)).powi(2);
        let dh_dlnp = -R_AIR * t_m / G0;
        slope += dratio_dz / molar_mass_ratio(z) * dz_dh * dh_dlnp;
    }
    Ok(slope)
}

/// Full state at the altitude where the standard pressure is `p_pa`.
pub fn at_pressure(p_pa: f64) -> Result<AtmosphereState, AtmosphereError> {
    invert_pressure(p_pa).map(|(h, t_m)| state(p_pa, t_m, h))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// |value − printed| ≤ one unit of the printed last digit.
    fn within_one_unit(value: f64, printed: f64, unit: f64) {
        assert!(
            (value - printed).abs() <= unit * (1.0 + 1e-9),
            "{value} vs printed {printed} (unit {unit})"
        );
    }

    /// The exact d ln T/d ln P against central differences of ln T(ln P) in every layer
    /// and in the molar-mass band above 80 km.
    #[test]
    fn log_temperature_slope_against_central_differences() {
        for p in [
            9.0e4, 3.0e4, 1.0e4, 3.0e3, 500.0, 80.0, 10.0, 1.5, 0.8, 0.45,
        ] {
            let exact = log_temperature_slope_at_pressure(p).unwrap();
            let h = 1e-6;
            let t = |lp: f64| temperature_at_pressure(lp.exp()).unwrap().ln();
            let fd = (t(p.ln() + h) - t(p.ln() - h)) / (2.0 * h);
            assert!(
                (exact - fd).abs() <= 1e-7 * exact.abs().max(1e-3),
                "p {p}: {exact} vs {fd}"
            );
        }
    }

    #[test]
    fn base_pressures_are_the_chained_layer_equations() {
        let mut p = P_MAX_PA;
        let tops = [
            11_000.0, 20_000.0, 32_000.0, 47_000.0, 51_000.0, 71_000.0, H_MAX_M,
        ];
        for i in 0..7 {
            // (f64 chaining vs the 40-digit constants: a few ulp)
            assert_relative_eq!(P_B[i], p, max_relative = 1e-14);
            let dh = tops[i] - H_B[i];
            let t_top = T_B[i] + L_B[i] * dh;
            p = if L_B[i] == 0.0 {
                p * (-G0 * dh / (R_AIR * T_B[i])).exp()
            } else {
                p * (T_B[i] / t_top).powf(G0 / (R_AIR * L_B[i]))
            };
            // base temperatures continue the previous layer's line
            if i < 6 {
                assert_relative_eq!(T_B[i + 1], t_top, max_relative = 1e-14);
            }
        }
        assert_relative_eq!(P_MIN_PA, p, max_relative = 1e-14);
        assert_relative_eq!(R_AIR, 287.053, max_relative = 1e-6);
        within_one_unit(H_MAX_M, 84_852.0, 0.1);
    }

    // U.S. Standard Atmosphere 1976, Table 4 (layer bases, geopotential) and
    // Table I (geometric altitude): T [K], P [Pa], ρ [kg/m³] as printed.
    #[test]
    fn published_tables() {
        let s = at_geopotential_altitude(0.0).unwrap();
        within_one_unit(s.temperature_k, 288.150, 1e-3);
        within_one_unit(s.pressure_pa, 101_325.0, 1e-9);
        within_one_unit(s.density_kg_m3, 1.2250, 1e-4);
        within_one_unit(s.speed_of_sound_m_s, 340.294, 1e-3);
        // geopotential layer bases (Table 4)
        for (h, t, p, unit) in [
            (11_000.0, 216.65, 22_632.0, 1.0),
            (20_000.0, 216.65, 5_474.9, 0.1),
            (32_000.0, 228.65, 868.02, 0.01),
            (47_000.0, 270.65, 110.91, 0.01),
            (51_000.0, 270.65, 66.939, 1e-3),
            (71_000.0, 214.65, 3.9564, 1e-4),
        ] {
            let s = at_geopotential_altitude(h).unwrap();
            within_one_unit(s.temperature_k, t, 1e-9);
            within_one_unit(s.pressure_pa, p, unit);
        }
        // geometric altitudes (Table I)
        for (z, t, p, rho, pu, ru) in [
            (10_000.0, 223.252, 2.6500e4, 4.1351e-1, 1.0, 1e-5),
            (20_000.0, 216.650, 5.5293e3, 8.8910e-2, 0.1, 1e-6),
            (30_000.0, 226.509, 1.1970e3, 1.8410e-2, 0.1, 1e-6),
            (50_000.0, 270.650, 7.9779e1, 1.0269e-3, 1e-3, 1e-7),
            (80_000.0, 198.639, 1.0524e0, 1.8458e-5, 1e-4, 1e-9),
            (86_000.0, 186.87, 3.7338e-1, 6.958e-6, 1e-5, 1e-9),
        ] {
            let s = at_geometric_altitude(z).unwrap();
            within_one_unit(s.temperature_k, t, if z == 86_000.0 { 1e-2 } else { 1e-3 });
            within_one_unit(s.pressure_pa, p, pu);
            within_one_unit(s.density_kg_m3, rho, ru);
        }
    }

    // physics.md §8 spot values (from the dissertation): P∞ = 24 490 Pa →
    // T∞ = 219.93 K, ρ∞ = 0.3879 kg/m³ (R = 287.05); P∞ = 25 740 Pa →
    // T∞ = 222.01 K.
    #[test]
    fn spec_spot_values() {
        let t = temperature_at_pressure(24_490.0).unwrap();
        within_one_unit(t, 219.93, 0.02);
        within_one_unit(24_490.0 / (287.05 * t), 0.3879, 1e-4);
        let t = temperature_at_pressure(25_740.0).unwrap();
        within_one_unit(t, 222.01, 0.02);
        // the same through the altitude
        let h = geopotential_altitude_at_pressure(24_490.0).unwrap();
        within_one_unit(
            at_geopotential_altitude(h).unwrap().temperature_k,
            219.93,
            0.02,
        );
    }

    #[test]
    fn round_trips() {
        // altitude → pressure → altitude over the whole range, including the
        // layer boundaries
        let mut z = 0.0;
        while z <= Z_MAX_M {
            let h = geopotential_from_geometric(z);
            let s = at_geopotential_altitude(h).unwrap();
            let h_back = geopotential_altitude_at_pressure(s.pressure_pa).unwrap();
            assert!(
                (h_back - h).abs() <= 1e-7 * (1.0 + h),
                "H {h}: back {h_back}"
            );
            let t = temperature_at_pressure(s.pressure_pa).unwrap();
            assert_relative_eq!(t, s.temperature_k, max_relative = 1e-12);
            let sp = at_pressure(s.pressure_pa).unwrap();
            assert_relative_eq!(sp.density_kg_m3, s.density_kg_m3, max_relative = 1e-12);
            assert_relative_eq!(
                sp.speed_of_sound_m_s,
                s.speed_of_sound_m_s,
                max_relative = 1e-12
            );
            z += 250.0;
        }
        for &h in &H_B {
            let p = at_geopotential_altitude(h).unwrap().pressure_pa;
            let h_back = geopotential_altitude_at_pressure(p).unwrap();
            assert!((h_back - h).abs() <= 1e-7, "H {h}: back {h_back}");
        }
        // geometric ↔ geopotential
        for &z in &[0.0, 1234.5, 50_000.0, 86_000.0] {
            assert_relative_eq!(
                geometric_from_geopotential(geopotential_from_geometric(z)),
                z,
                max_relative = 1e-14
            );
        }
        // ideal gas and a² = γ R T_M
        let s = at_geometric_altitude(12_345.0).unwrap();
        assert_relative_eq!(
            s.pressure_pa,
            s.density_kg_m3 * R_AIR * s.temperature_k,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            s.speed_of_sound_m_s.powi(2),
            1.4 * R_AIR * s.temperature_k,
            max_relative = 1e-14
        );
    }

    #[test]
    fn kinetic_temperature_above_80_km() {
        // T = T_M · M/M0 with Table 8; at 86 km M/M0 = 0.999579 and
        // T_M = 186.946 K (Table 4: 214.65 − 2 × 13.852)
        let s = at_geometric_altitude(86_000.0).unwrap();
        assert_relative_eq!(s.temperature_k, 186.945_908 * 0.999579, max_relative = 1e-8);
        // between table points: 83.25 km halfway between 0.999870 and 0.999829
        assert_relative_eq!(
            molar_mass_ratio(83_250.0),
            0.5 * (0.999870 + 0.999829),
            max_relative = 1e-15
        );
        assert_eq!(molar_mass_ratio(79_999.0), 1.0);
        // continuous at 80 km
        let a = at_geometric_altitude(80_000.0 - 1e-6).unwrap();
        let b = at_geometric_altitude(80_000.0 + 1e-6).unwrap();
        assert_relative_eq!(a.temperature_k, b.temperature_k, max_relative = 1e-9);
    }

    #[test]
    fn errors_name_the_value_and_range() {
        assert_eq!(
            temperature_at_pressure(200_000.0),
            Err(AtmosphereError::PressureOutOfRange {
                pressure_pa: 200_000.0,
                min_pa: P_MIN_PA,
                max_pa: P_MAX_PA
            })
        );
        let msg = temperature_at_pressure(0.1).unwrap_err().to_string();
        assert!(msg.contains("0.1 Pa") && msg.contains("101325"), "{msg}");
        assert!(at_geometric_altitude(86_001.0).is_err());
        assert!(at_geometric_altitude(-1.0).is_err());
        assert!(at_geopotential_altitude(84_900.0).is_err());
        assert_eq!(
            at_geopotential_altitude(f64::NAN),
            Err(AtmosphereError::NonFinite)
        );
        assert_eq!(
            geopotential_altitude_at_pressure(f64::INFINITY),
            Err(AtmosphereError::NonFinite)
        );
        // both ends are inside
        assert!(temperature_at_pressure(P_MIN_PA).is_ok());
        assert!(temperature_at_pressure(P_MAX_PA).is_ok());
    }
}
