//! The seeded generator of valid fins and flight conditions.
//!
//! A [`Sample`] is drawn from a seed, dimension by dimension ([`DIMENSIONS`]): each
//! dimension has its own random stream, derived from the seed and the dimension's name, so
//! adding a dimension (a mount, an aerodynamics option) or changing how one is drawn leaves
//! the values of all the others unchanged for every seed, and the regression seeds keep
//! their fins.
//!
//! Every sample is a valid input by construction: it passes [`aerofin::geometry::Fin::new`]
//! (t/c ≤ 0.099 at the smaller chord, bevels below 0.45 of it, hinge on the root chord, at
//! least six chordwise elements for the three chord regions), and its flight condition is
//! in the FMU's input ranges (M > 1, q ≥ 0, |α| ≤ 45°). Whether the method can answer at
//! that condition (attached shocks, an equilibrium, flutter in the range) is what the
//! campaign finds out.
//!
//! To extend it: add the field to [`Sample`] with its default, write a `fn(&mut Rng, &mut
//! Sample)` that draws it, and append it to [`DIMENSIONS`] under a new name.

use aerofin::aerodynamics::gas::free_stream::highest_dynamic_pressure;
use aerofin::aerodynamics::loads::AeroSettings;
use aerofin::aerodynamics::strip::piston_coefficients::CoefficientSet;
use aerofin::aerodynamics::strip::piston_theory::{PistonDownwash, PistonOrder};
use aerofin::aerodynamics::Aerodynamics;
use aerofin::geometry::fin::{FinDefinition, Mount, MountKind};

/// SplitMix64 (Steele, Lea & Flood, OOPSLA 2014).
pub struct Rng(u64);

impl Rng {
    /// The stream of dimension `name` of sample `seed`.
    pub fn stream(seed: u64, name: &str) -> Self {
        // FNV-1a of the name, mixed with the seed.
        let h = name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        });
        let mut r = Rng(seed ^ h);
        r.next();
        r
    }
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// Log-uniform in [lo, hi].
    pub fn log_range(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }
    /// Uniform integer in [lo, hi].
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next() % (hi - lo + 1) as u64) as usize
    }
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// Flight condition. Incidence in degrees as on the command line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flight {
    pub mach: f64,
    pub alpha_deg: f64,
    /// Dynamic pressure \[Pa\].
    pub q: f64,
    /// Static temperature \[K\] (None: the standard atmosphere).
    pub static_temperature: Option<f64>,
    /// Actuator command δ \[deg\] (spindle-mounted fins only).
    pub delta_deg: f64,
}

/// One campaign sample: a fin, its aerodynamic settings and a flight condition.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub seed: u64,
    pub fin: FinDefinition,
    /// Name of the material drawn ("random" between magnesium and steel).
    pub material: &'static str,
    pub aero: AeroSettings,
    pub flight: Flight,
}

impl Default for Sample {
    fn default() -> Self {
        Self {
            seed: 0,
            fin: FinDefinition::default(),
            material: "default",
            aero: AeroSettings::default(),
            flight: Flight {
                mach: 2.0,
                alpha_deg: 0.0,
                q: 0.0,
                static_temperature: None,
                delta_deg: 0.0,
            },
        }
    }
}

/// A dimension of the sample space: its name (the stream) and how it is drawn.
pub type Dimension = (&'static str, fn(&mut Rng, &mut Sample));

/// The dimensions, drawn in this order (later ones may depend on earlier ones' values).
pub const DIMENSIONS: &[Dimension] = &[
    ("planform", planform),
    ("section", section),
    ("material", material),
    ("mesh", mesh),
    ("hinge", hinge),
    ("aerodynamics", aerodynamics),
    ("flight", flight),
    ("mount", mount),
];

/// The sample of `seed`.
pub fn sample(seed: u64) -> Sample {
    let mut s = Sample {
        seed,
        ..Sample::default()
    };
    for (name, draw) in DIMENSIONS {
        draw(&mut Rng::stream(seed, name), &mut s);
    }
    s
}

/// Root chord 3–40 cm; taper ratio 0.2–1 (untapered in a third of the samples); span
/// 0.5–3.5 root chords; leading-edge sweep 0–60° to 0.01° (so that the FMU's rad value
/// converts back to the same degrees).
fn planform(rng: &mut Rng, s: &mut Sample) {
    let p = &mut s.fin.planform;
    p.root_chord = rng.log_range(0.03, 0.4);
    p.tip_chord = if rng.chance(1.0 / 3.0) {
        p.root_chord
    } else {
        p.root_chord * rng.range(0.2, 1.0)
    };
    p.span = p.root_chord * rng.range(0.5, 3.5);
    p.sweep_le = (rng.range(0.0, 60.0) * 100.0).round() / 100.0;
}

/// t/c 0.01–0.099 at the smaller chord; each bevel 5–45 % of the smaller chord, or none
/// (a blunt edge) in one case of ten.
fn section(rng: &mut Rng, s: &mut Sample) {
    let c = s.fin.planform.root_chord.min(s.fin.planform.tip_chord);
    let sec = &mut s.fin.section;
    sec.thickness = c * rng.range(0.01, 0.099);
    let bevel = |rng: &mut Rng| {
        if rng.chance(0.1) {
            0.0
        } else {
            c * rng.range(0.05, 0.45)
        }
    };
    sec.le_bevel = bevel(rng);
    sec.te_bevel = bevel(rng);
}

/// (name, E \[Pa\], ν, ρ \[kg/m³\]): magnesium AZ31B, aluminium 7075-T6, titanium
/// Ti-6Al-4V, steel AISI 4340 (handbook values).
const MATERIALS: [(&str, f64, f64, f64); 4] = [
    ("magnesium", 45e9, 0.35, 1770.0),
    ("aluminium", 71.7e9, 0.33, 2810.0),
    ("titanium", 113.8e9, 0.342, 4430.0),
    ("steel", 205e9, 0.29, 7850.0),
];

/// One of [`MATERIALS`], or (in half of the samples) a random one between magnesium and
/// steel: E 43–210 GPa log-uniform, ν 0.25–0.35, ρ 1700–8000 kg/m³.
fn material(rng: &mut Rng, s: &mut Sample) {
    let m = &mut s.fin.material;
    if rng.chance(0.5) {
        let (name, e, nu, rho) = MATERIALS[rng.int(0, MATERIALS.len() - 1)];
        (m.youngs_modulus, m.poisson_ratio, m.density) = (e, nu, rho);
        s.material = name;
    } else {
        m.youngs_modulus = rng.log_range(43e9, 210e9);
        m.poisson_ratio = rng.range(0.25, 0.35);
        m.density = rng.range(1700.0, 8000.0);
        s.material = "random";
    }
}

/// 6–24 chordwise × 6–60 spanwise elements, 2–16 modes.
fn mesh(rng: &mut Rng, s: &mut Sample) {
    s.fin.mesh.chordwise = rng.int(6, 24);
    s.fin.mesh.spanwise = rng.int(6, 60);
    s.fin.modes = rng.int(2, 16);
}

/// Hinge line anywhere on the root chord.
fn hinge(rng: &mut Rng, s: &mut Sample) {
    s.fin.hinge.x_root = s.fin.planform.root_chord * rng.unit();
}

/// The default (third-order Van Dyke SE/LPT with the lifting-surface correction, w0 = 0)
/// in half of the samples, else a random piston order and coefficient set, strips alone
/// or corrected (8–32 boxes, 0–4 lags), and either piston downwash.
fn aerodynamics(rng: &mut Rng, s: &mut Sample) {
    if rng.chance(0.5) {
        s.aero = AeroSettings::default();
        return;
    }
    let order = rng.int(1, 3) as i64;
    let coefficients = [
        CoefficientSet::VanDyke,
        CoefficientSet::Lighthill,
        CoefficientSet::Nastran,
        CoefficientSet::ShockCorrected,
    ][rng.int(0, 3)];
    let aerodynamics = if rng.chance(0.5) {
        Aerodynamics::Strip
    } else {
        Aerodynamics::LiftingSurface {
            boxes: rng.int(8, 32),
            lags: rng.int(0, 4),
        }
    };
    let piston_downwash = if rng.chance(0.5) {
        PistonDownwash::Motion
    } else {
        PistonDownwash::SurfaceInclination
    };
    s.aero = AeroSettings {
        piston_order: PistonOrder::from_number(order).unwrap_or_default(),
        coefficients,
        piston_downwash,
        aerodynamics,
    };
}

/// Clamped in three samples of four; else a spindle: k_θ log-uniform over 0.1–100 × the
/// fin's aerodynamic pitch scale q_ref S c (q_ref 50 kPa, S the planform area, c the root
/// chord), so that the soft and the stiff actuator are both drawn for every fin size;
/// c_θ 0 or up to 1 % of critical for the rigid fin on the spring (estimated with the
/// fin's mass and root chord); free-play 0 or up to 0.01 rad in half; spindle inertia 0 or
/// up to the fin's own estimate m c²/12; a command δ of 0–2°.
fn mount(rng: &mut Rng, s: &mut Sample) {
    if !rng.chance(0.25) {
        return;
    }
    let p = &s.fin.planform;
    let area = 0.5 * (p.root_chord + p.tip_chord) * p.span;
    let k_theta = 50e3 * area * p.root_chord * rng.log_range(0.1, 100.0);
    let mass = s.fin.material.density * area * s.fin.section.thickness;
    let pitch_inertia = mass * p.root_chord * p.root_chord / 12.0;
    let critical = 2.0 * (k_theta * pitch_inertia).sqrt();
    s.fin.mount = Mount {
        kind: MountKind::Spindle,
        hinge_stiffness: Some(k_theta),
        hinge_damping: Some(if rng.chance(0.5) {
            0.0
        } else {
            0.01 * critical * rng.unit()
        }),
        freeplay: Some(if rng.chance(0.5) {
            0.0
        } else {
            0.01 * rng.unit()
        }),
        spindle_inertia: Some(if rng.chance(0.5) {
            0.0
        } else {
            pitch_inertia * rng.unit()
        }),
    };
    s.flight.delta_deg = (rng.range(0.0, 2.0) * 1000.0).round() / 1000.0;
}

/// M 1.2–5; α 0–5° (to 0.001°); a static temperature 150–320 K in 30 % of the samples;
/// q log-uniform 100 Pa – 150 kPa (still air in 5 %), with the standard atmosphere at most
/// its sea-level value at that Mach number.
fn flight(rng: &mut Rng, s: &mut Sample) {
    let f = &mut s.flight;
    f.mach = rng.range(1.2, 5.0);
    f.alpha_deg = (rng.range(0.0, 5.0) * 1000.0).round() / 1000.0;
    f.static_temperature = rng.chance(0.3).then(|| rng.range(150.0, 320.0));
    let q_max = if f.static_temperature.is_some() {
        150e3
    } else {
        150e3f64.min(highest_dynamic_pressure(f.mach))
    };
    f.q = if rng.chance(0.05) {
        0.0
    } else {
        rng.log_range(100.0, q_max)
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use aerofin::geometry::Fin;

    /// Every sample of the first 2000 seeds is a valid fin; the streams are independent.
    #[test]
    fn samples_are_valid_fins() {
        for seed in 0..2000 {
            let s = sample(seed);
            if let Err(e) = Fin::new(s.fin) {
                panic!("seed {seed}: {e}");
            }
            assert_eq!(s, sample(seed));
        }
        assert_ne!(sample(1).fin, sample(2).fin);
    }
}
