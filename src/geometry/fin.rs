//! The fin definition: planform, section, material, mesh density, retained modes, hinge
//! line and root mount (physics.md §2; `docs/mount.md` for the mount). The file format,
//! every key with its unit, default and limit, is documented for users in
//! `docs/fin-format.md`; a test keeps that document, the example files
//! `examples/fins/*.json` and this module in step.
//!
//! The JSON file keeps lengths in metres and angles in degrees. Every value is validated
//! when a [`Fin`] is built, and a violation is reported as a [`FinError`] that names the
//! key, its value and the allowed range. Missing keys take the defaults (the ATM wing of
//! physics.md §8); unknown keys are an error.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Largest number of retained normal modes the model supports (and the FMU exposes).
pub const MAX_MODES: usize = 16;
/// Largest chordwise element count accepted (keeps the problem within memory).
pub const MAX_CHORDWISE: usize = 200;
/// Largest spanwise element count accepted.
pub const MAX_SPANWISE: usize = 400;
/// Largest section thickness-to-chord ratio for which the method is valid (physics.md §2).
pub const MAX_THICKNESS_RATIO: f64 = 0.10;
/// Largest leading-edge sweep magnitude, degrees (open bound).
pub const MAX_SWEEP_DEG: f64 = 80.0;
/// Largest free-play half-width accepted \[rad\] (5.7°; control-surface free-play limits
/// are a few hundredths of a degree to about a degree, MIL-A-8870C §3.1.1).
pub const MAX_FREEPLAY_RAD: f64 = 0.1;

/// Planform of the trapezoidal fin. Lengths in m, sweep in degrees.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Planform {
    /// Root chord c_r \[m\].
    pub root_chord: f64,
    /// Tip chord c_t \[m\].
    pub tip_chord: f64,
    /// Span b, root to tip \[m\].
    pub span: f64,
    /// Leading-edge sweep Λ_LE \[deg\].
    pub sweep_le: f64,
}

/// Symmetric section: a flat of constant thickness between two linear bevels. Lengths in m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Section {
    /// Thickness t of the flat \[m\].
    pub thickness: f64,
    /// Streamwise length of the leading-edge bevel l_LE \[m\] (0: blunt uniform plate).
    pub le_bevel: f64,
    /// Streamwise length of the trailing-edge bevel l_TE \[m\].
    pub te_bevel: f64,
}

/// Isotropic linear-elastic material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Young's modulus E \[Pa\].
    pub youngs_modulus: f64,
    /// Poisson's ratio ν \[1\].
    pub poisson_ratio: f64,
    /// Density ρ [kg/m³].
    pub density: f64,
}

/// Element counts of the structural/aerodynamic grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeshDensity {
    /// Elements along the chord n_c.
    pub chordwise: usize,
    /// Elements along the span n_s (streamwise strips).
    pub spanwise: usize,
}

/// Hinge line of the all-moving fin: spanwise axis (parallel to y) at x = `x_root` \[m\]
/// from the root leading edge.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Hinge {
    /// Hinge-line position aft of the root leading edge \[m\].
    pub x_root: f64,
}

/// How the root chord is held (`docs/mount.md`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MountKind {
    /// The root chord is fully clamped (w = θ_x = θ_y = 0): the default.
    #[default]
    Clamped,
    /// The root chord is attached to a rigid root rib that pitches about the hinge axis
    /// (`hinge.x_root`), held by the actuator: an all-movable fin.
    Spindle,
}

/// The `mount` section as read from JSON. The four spindle keys are optional (`None`:
/// not given) and belong to `kind = "spindle"` only; [`Fin::spindle`] applies their
/// defaults.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Mount {
    pub kind: MountKind,
    /// Actuator (hinge) stiffness k_θ \[N·m/rad\]; required for a spindle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hinge_stiffness: Option<f64>,
    /// Viscous hinge damping c_θ \[N·m·s/rad\]; default 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hinge_damping: Option<f64>,
    /// Free-play half-width g \[rad\]; default 0 (the linear spring).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub freeplay: Option<f64>,
    /// Spindle and actuator inertia I_s about the hinge axis \[kg·m²\]; default 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spindle_inertia: Option<f64>,
}

/// A validated spindle mount with the defaults applied (`docs/mount.md`): the
/// actuator moment on the fin is M_act = −k_θ D(θ − δ) − c_θ θ̇, D the dead zone of
/// half-width g.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spindle {
    /// Actuator stiffness k_θ \[N·m/rad\] (> 0).
    pub hinge_stiffness: f64,
    /// Viscous hinge damping c_θ \[N·m·s/rad\] (≥ 0).
    pub hinge_damping: f64,
    /// Free-play half-width g \[rad\] (0 ≤ g ≤ [`MAX_FREEPLAY_RAD`]).
    pub freeplay: f64,
    /// Spindle and actuator inertia I_s about the hinge axis \[kg·m²\] (≥ 0).
    pub spindle_inertia: f64,
}

/// The raw fin definition as read from JSON. Use [`Fin::new`] to validate it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FinDefinition {
    pub planform: Planform,
    pub section: Section,
    pub material: Material,
    pub mesh: MeshDensity,
    /// Number of retained normal modes.
    pub modes: usize,
    /// Aerodynamic static-correction vectors added to the modes (0: none; at most
    /// 2 `modes` and `modes + aero_vectors` ≤ [`MAX_MODES`]): the static responses to the aerodynamic
    /// loads of the lowest modes, in the order: mode 1's displacement load, its velocity
    /// load, mode 2's, … (`crate::coupling::model::aerodynamic_corrections`).
    pub aero_vectors: usize,
    pub hinge: Hinge,
    /// Root mount (default clamped).
    pub mount: Mount,
}

impl Default for Planform {
    fn default() -> Self {
        Self {
            root_chord: 0.1,
            tip_chord: 0.1,
            span: 0.22,
            sweep_le: 30.0,
        }
    }
}
impl Default for Section {
    fn default() -> Self {
        Self {
            thickness: 0.002,
            le_bevel: 0.015,
            te_bevel: 0.015,
        }
    }
}
impl Default for Material {
    fn default() -> Self {
        Self {
            youngs_modulus: 73.1e9,
            poisson_ratio: 0.33,
            density: 2780.0,
        }
    }
}
impl Default for MeshDensity {
    fn default() -> Self {
        Self {
            chordwise: 20,
            spanwise: 44,
        }
    }
}
impl Default for Hinge {
    fn default() -> Self {
        Self { x_root: 0.05 }
    }
}
impl Default for FinDefinition {
    /// The ATM wing (approximated Torii–Matsuzaki wing) of physics.md §8.
    fn default() -> Self {
        Self {
            planform: Planform::default(),
            section: Section::default(),
            material: Material::default(),
            mesh: MeshDensity::default(),
            modes: 6,
            aero_vectors: 0,
            hinge: Hinge::default(),
            mount: Mount::default(),
        }
    }
}

/// Why a fin definition was rejected. Every variant names the key and its value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FinError {
    /// `key` = `value` lies outside the interval `[min, max]` (bounds open where stated).
    OutOfRange {
        key: &'static str,
        value: f64,
        min: f64,
        max: f64,
        min_open: bool,
        max_open: bool,
    },
    /// A bevel is not shorter than half the smaller chord.
    BevelTooLong {
        key: &'static str,
        value: f64,
        half_chord: f64,
    },
    /// Thickness-to-chord ratio above [`MAX_THICKNESS_RATIO`] at the smaller chord.
    TooThick {
        thickness: f64,
        chord: f64,
        ratio: f64,
    },
    /// Too few chordwise elements to place a node line on each bevel break line.
    ChordwiseTooCoarse { chordwise: usize, required: usize },
    /// A key that `mount.kind = "spindle"` requires is missing.
    SpindleKeyMissing { key: &'static str },
    /// A spindle key was given with `mount.kind = "clamped"`.
    SpindleKeyWithClamp { key: &'static str, value: f64 },
    /// The JSON text could not be parsed (syntax, wrong type or unknown key); `line`/`column`
    /// locate it. The message itself is in [`FinFileError`].
    Parse { line: usize, column: usize },
}

impl fmt::Display for FinError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            FinError::OutOfRange { key, value, min, max, min_open, max_open } => write!(
                f,
                "fin definition: `{key}` = {value} is outside the allowed range {}{min}, {max}{}",
                if min_open { "(" } else { "[" },
                if max_open { ")" } else { "]" }
            ),
            FinError::BevelTooLong { key, value, half_chord } => write!(
                f,
                "fin definition: `{key}` = {value} m must be shorter than half the smaller chord ({half_chord} m)"
            ),
            FinError::TooThick { thickness, chord, ratio } => write!(
                f,
                "fin definition: `section.thickness` = {thickness} m gives t/c = {ratio:.4} at chord {chord} m; the method allows t/c <= {MAX_THICKNESS_RATIO}"
            ),
            FinError::ChordwiseTooCoarse { chordwise, required } => write!(
                f,
                "fin definition: `mesh.chordwise` = {chordwise} cannot put node lines on both bevel break lines; at least {required} elements are needed"
            ),
            FinError::SpindleKeyMissing { key } => write!(
                f,
                "fin definition: `{key}` is required with `mount.kind` = \"spindle\" (it sets the fin's pitch frequency; it has no default)"
            ),
            FinError::SpindleKeyWithClamp { key, value } => write!(
                f,
                "fin definition: `{key}` = {value} belongs to `mount.kind` = \"spindle\"; a clamped fin takes no other mount key"
            ),
            FinError::Parse { line, column } => {
                write!(f, "fin definition: invalid JSON at line {line}, column {column}")
            }
        }
    }
}

impl std::error::Error for FinError {}

/// A fin file that could not be read: the typed error plus the parser's message.
#[derive(Clone, Debug, PartialEq)]
pub struct FinFileError {
    pub error: FinError,
    pub detail: String,
}

impl fmt::Display for FinFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.detail.is_empty() {
            write!(f, "{}", self.error)
        } else {
            write!(f, "{}: {}", self.error, self.detail)
        }
    }
}

impl std::error::Error for FinFileError {}

impl From<FinError> for FinFileError {
    fn from(error: FinError) -> Self {
        Self {
            error,
            detail: String::new(),
        }
    }
}

/// A validated fin definition.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Fin {
    def: FinDefinition,
}

fn open_positive(key: &'static str, value: f64) -> Result<(), FinError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(FinError::OutOfRange {
            key,
            value,
            min: 0.0,
            max: f64::INFINITY,
            min_open: true,
            max_open: true,
        })
    }
}

fn in_range(
    key: &'static str,
    value: f64,
    (min, min_open): (f64, bool),
    (max, max_open): (f64, bool),
) -> Result<(), FinError> {
    let above = if min_open { value > min } else { value >= min };
    let below = if max_open { value < max } else { value <= max };
    if value.is_finite() && above && below {
        Ok(())
    } else {
        Err(FinError::OutOfRange {
            key,
            value,
            min,
            max,
            min_open,
            max_open,
        })
    }
}

fn count_in_range(key: &'static str, value: usize, min: usize, max: usize) -> Result<(), FinError> {
    if (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(FinError::OutOfRange {
            key,
            value: value as f64,
            min: min as f64,
            max: max as f64,
            min_open: false,
            max_open: false,
        })
    }
}

impl Fin {
    /// Validates a definition (the rules listed in `docs/fin-format.md`; physics.md §2).
    pub fn new(def: FinDefinition) -> Result<Self, FinError> {
        let p = &def.planform;
        let s = &def.section;
        let m = &def.material;
        open_positive("planform.root_chord", p.root_chord)?;
        open_positive("planform.tip_chord", p.tip_chord)?;
        open_positive("planform.span", p.span)?;
        in_range(
            "planform.sweep_le",
            p.sweep_le,
            (-MAX_SWEEP_DEG, true),
            (MAX_SWEEP_DEG, true),
        )?;
        open_positive("section.thickness", s.thickness)?;
        let min_chord = p.root_chord.min(p.tip_chord);
        for (key, value) in [
            ("section.le_bevel", s.le_bevel),
            ("section.te_bevel", s.te_bevel),
        ] {
            in_range(key, value, (0.0, false), (f64::INFINITY, true))?;
            if value >= 0.5 * min_chord {
                return Err(FinError::BevelTooLong {
                    key,
                    value,
                    half_chord: 0.5 * min_chord,
                });
            }
        }
        let ratio = s.thickness / min_chord;
        if ratio > MAX_THICKNESS_RATIO {
            return Err(FinError::TooThick {
                thickness: s.thickness,
                chord: min_chord,
                ratio,
            });
        }
        open_positive("material.youngs_modulus", m.youngs_modulus)?;
        in_range(
            "material.poisson_ratio",
            m.poisson_ratio,
            (-1.0, true),
            (0.5, true),
        )?;
        open_positive("material.density", m.density)?;
        count_in_range("mesh.chordwise", def.mesh.chordwise, 2, MAX_CHORDWISE)?;
        count_in_range("mesh.spanwise", def.mesh.spanwise, 2, MAX_SPANWISE)?;
        let regions = chord_regions(&def);
        let required = regions.iter().filter(|&&l| l > 0.0).count();
        if def.mesh.chordwise < required {
            return Err(FinError::ChordwiseTooCoarse {
                chordwise: def.mesh.chordwise,
                required,
            });
        }
        count_in_range("modes", def.modes, 1, MAX_MODES)?;
        count_in_range(
            "aero_vectors",
            def.aero_vectors,
            0,
            (MAX_MODES - def.modes).min(2 * def.modes),
        )?;
        in_range(
            "hinge.x_root",
            def.hinge.x_root,
            (0.0, false),
            (p.root_chord, false),
        )?;
        validate_mount(&def.mount)?;
        Ok(Self { def })
    }

    /// Parses and validates a JSON fin definition.
    pub fn from_json(text: &str) -> Result<Self, FinFileError> {
        let def: FinDefinition = serde_json::from_str(text).map_err(|e| FinFileError {
            error: FinError::Parse {
                line: e.line(),
                column: e.column(),
            },
            detail: e.to_string(),
        })?;
        Ok(Self::new(def)?)
    }

    /// The definition as JSON (pretty-printed).
    pub fn to_json(&self) -> String {
        // Cannot fail: plain structs of numbers (serde_json fails only on maps with
        // non-string keys or a failing writer).
        serde_json::to_string_pretty(&self.def).unwrap_or_default()
    }

    /// The validated definition.
    pub fn definition(&self) -> &FinDefinition {
        &self.def
    }

    /// The spindle mount with its defaults applied, `None` for a clamped fin.
    pub fn spindle(&self) -> Option<Spindle> {
        let m = &self.def.mount;
        match (m.kind, m.hinge_stiffness) {
            (MountKind::Spindle, Some(hinge_stiffness)) => Some(Spindle {
                hinge_stiffness,
                hinge_damping: m.hinge_damping.unwrap_or(0.0),
                freeplay: m.freeplay.unwrap_or(0.0),
                spindle_inertia: m.spindle_inertia.unwrap_or(0.0),
            }),
            _ => None,
        }
    }

    /// Chord at spanwise station y \[m\].
    pub fn chord_at(&self, y: f64) -> f64 {
        let p = &self.def.planform;
        p.root_chord + (p.tip_chord - p.root_chord) * y / p.span
    }

    /// Leading-edge x at spanwise station y \[m\].
    pub fn leading_edge_at(&self, y: f64) -> f64 {
        y * self.def.planform.sweep_le.to_radians().tan()
    }

    /// Planform area S_ref = b (c_r + c_t)/2 \[m²\] (reference area of the coefficients).
    pub fn planform_area(&self) -> f64 {
        let p = &self.def.planform;
        0.5 * p.span * (p.root_chord + p.tip_chord)
    }

    /// Mean aerodynamic chord of the trapezoid, c̄ = (2/3) c_r (1 + λ + λ²)/(1 + λ),
    /// λ = c_t/c_r \[m\] (reference length of the moment coefficients).
    pub fn mean_aerodynamic_chord(&self) -> f64 {
        let p = &self.def.planform;
        let l = p.tip_chord / p.root_chord;
        2.0 / 3.0 * p.root_chord * (1.0 + l + l * l) / (1.0 + l)
    }

    /// Moment of inertia of the fin about the hinge axis (parallel to y through
    /// x = x_h on the root), in closed form \[kg·m²\]:
    ///
    /// I_h = ρ ∫₀ᵇ g(y) dy,  g(y) = ∫₀^c(y) [t(s) (a + s)² + t(s)³/12] ds,  a(y) = x_LE(y) − x_h,
    ///
    /// s the chordwise distance from the leading edge and t(s) the section: t s/l_LE on the
    /// leading-edge bevel, t on the flat, t (c − s)/l_TE on the trailing-edge bevel. With the
    /// thickness moments m_k = ∫ t(s) s^k ds,
    ///
    /// * m₀ = t (c − (l_LE + l_TE)/2),
    /// * m₁ = t [l_LE²/3 + ((c − l_TE)² − l_LE²)/2 + c l_TE/2 − l_TE²/3],
    /// * m₂ = t [l_LE³/4 + ((c − l_TE)³ − l_LE³)/3 + c² l_TE/2 − 2c l_TE²/3 + l_TE³/4],
    /// * ∫ t³/12 ds = t³ [(l_LE + l_TE)/48 + (c − l_LE − l_TE)/12] (rotary inertia of the
    ///   section, ~t²/(12 (x − x_h)²) of the total: 10⁻⁴ for the ATM wing),
    ///
    /// g = a² m₀ + 2a m₁ + m₂ + ∫ t³/12 ds is a cubic in y (a and c are linear in y), so
    /// Simpson's rule ∫₀ᵇ g dy = (b/6)[g(0) + 4 g(b/2) + g(b)] is exact.
    pub fn hinge_inertia(&self) -> f64 {
        let d = &self.def;
        let (t, ll, lt) = (d.section.thickness, d.section.le_bevel, d.section.te_bevel);
        let g = |y: f64| {
            let c = self.chord_at(y);
            let a = self.leading_edge_at(y) - d.hinge.x_root;
            let f = c - lt;
            let m0 = t * (c - 0.5 * (ll + lt));
            let m1 = t * (ll * ll / 3.0 + 0.5 * (f * f - ll * ll) + 0.5 * c * lt - lt * lt / 3.0);
            let m2 = t
                * (0.25 * ll.powi(3) + (f.powi(3) - ll.powi(3)) / 3.0 + 0.5 * c * c * lt
                    - 2.0 / 3.0 * c * lt * lt
                    + 0.25 * lt.powi(3));
            let rotary = t.powi(3) * ((ll + lt) / 48.0 + (c - ll - lt) / 12.0);
            a * a * m0 + 2.0 * a * m1 + m2 + rotary
        };
        let b = d.planform.span;
        d.material.density * b / 6.0 * (g(0.0) + 4.0 * g(0.5 * b) + g(b))
    }

    /// Element counts (leading-edge bevel, flat, trailing-edge bevel) along the chord.
    ///
    /// The chordwise elements are shared among the three regions in proportion to their
    /// lengths at the root (largest-remainder rounding, at least one element in each
    /// region of non-zero length), so the bevel break lines always lie on node lines.
    pub fn chordwise_split(&self) -> [usize; 3] {
        split_elements(self.def.mesh.chordwise, chord_regions(&self.def))
    }
}

/// The mount rules: a clamp takes no spindle key; a spindle needs `hinge_stiffness`
/// (finite, > 0) and accepts `hinge_damping` ≥ 0, `freeplay` in [0, [`MAX_FREEPLAY_RAD`]] and
/// `spindle_inertia` ≥ 0 (all finite).
fn validate_mount(m: &Mount) -> Result<(), FinError> {
    let keys = [
        ("mount.hinge_stiffness", m.hinge_stiffness),
        ("mount.hinge_damping", m.hinge_damping),
        ("mount.freeplay", m.freeplay),
        ("mount.spindle_inertia", m.spindle_inertia),
    ];
    match m.kind {
        MountKind::Clamped => match keys.iter().find(|(_, v)| v.is_some()) {
            Some(&(key, Some(value))) => Err(FinError::SpindleKeyWithClamp { key, value }),
            _ => Ok(()),
        },
        MountKind::Spindle => {
            let stiffness = m.hinge_stiffness.ok_or(FinError::SpindleKeyMissing {
                key: "mount.hinge_stiffness",
            })?;
            open_positive("mount.hinge_stiffness", stiffness)?;
            let unbounded = (f64::INFINITY, true);
            if let Some(c) = m.hinge_damping {
                in_range("mount.hinge_damping", c, (0.0, false), unbounded)?;
            }
            if let Some(g) = m.freeplay {
                in_range("mount.freeplay", g, (0.0, false), (MAX_FREEPLAY_RAD, false))?;
            }
            if let Some(i) = m.spindle_inertia {
                in_range("mount.spindle_inertia", i, (0.0, false), unbounded)?;
            }
            Ok(())
        }
    }
}

/// Root lengths of the (leading-edge bevel, flat, trailing-edge bevel) regions \[m\].
fn chord_regions(def: &FinDefinition) -> [f64; 3] {
    let s = &def.section;
    [
        s.le_bevel,
        def.planform.root_chord - s.le_bevel - s.te_bevel,
        s.te_bevel,
    ]
}

/// Largest-remainder apportionment of `n` elements to regions of the given lengths, with
/// at least one element for each non-empty region; equal bevels get equal counts. `n` must be at least the number of
/// non-empty regions.
fn split_elements(n: usize, lengths: [f64; 3]) -> [usize; 3] {
    let total: f64 = lengths.iter().sum();
    let nonempty: Vec<usize> = (0..3).filter(|&k| lengths[k] > 0.0).collect();
    let mut counts = [0usize; 3];
    for &k in &nonempty {
        counts[k] = 1;
    }
    let spare = n - nonempty.len();
    // Ideal share of the elements left after the guaranteed one per region.
    let ideal: Vec<f64> = (0..3)
        .map(|k| {
            if lengths[k] > 0.0 {
                (n as f64 * lengths[k] / total - 1.0).max(0.0)
            } else {
                0.0
            }
        })
        .collect();
    let ideal_sum: f64 = ideal.iter().sum();
    let share: Vec<f64> = ideal
        .iter()
        .map(|&v| {
            if ideal_sum > 0.0 {
                v * spare as f64 / ideal_sum
            } else {
                0.0
            }
        })
        .collect();
    let mut given = 0;
    for k in 0..3 {
        let whole = share[k].floor() as usize;
        counts[k] += whole;
        given += whole;
    }
    let mut order: Vec<usize> = nonempty.clone();
    order.sort_by(|&a, &b| {
        let ra = share[a] - share[a].floor();
        let rb = share[b] - share[b].floor();
        rb.total_cmp(&ra).then(a.cmp(&b))
    });
    for &k in order.iter().cycle().take(spare - given) {
        counts[k] += 1;
    }
    // Equal bevels keep equal counts (a symmetric section stays symmetric on the grid):
    // an odd element left over from a tie goes to the flat.
    if lengths[0] == lengths[2] && counts[0] != counts[2] && lengths[1] > 0.0 {
        let k = if counts[0] > counts[2] { 0 } else { 2 };
        counts[k] -= 1;
        counts[1] += 1;
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(f: impl FnOnce(&mut FinDefinition)) -> Result<Fin, FinError> {
        let mut d = FinDefinition::default();
        f(&mut d);
        Fin::new(d)
    }

    fn key_of(e: FinError) -> &'static str {
        match e {
            FinError::OutOfRange { key, .. }
            | FinError::BevelTooLong { key, .. }
            | FinError::SpindleKeyMissing { key }
            | FinError::SpindleKeyWithClamp { key, .. } => key,
            FinError::TooThick { .. } => "section.thickness",
            FinError::ChordwiseTooCoarse { .. } => "mesh.chordwise",
            FinError::Parse { .. } => "<json>",
        }
    }

    #[test]
    fn default_is_the_atm_wing_and_valid() {
        let fin = Fin::new(FinDefinition::default()).unwrap();
        assert_eq!(fin.chordwise_split(), [3, 14, 3]);
        assert!((fin.planform_area() - 0.022).abs() < 1e-15);
        assert!((fin.mean_aerodynamic_chord() - 0.1).abs() < 1e-15);
        assert!((fin.leading_edge_at(0.22) - 0.22 * 30f64.to_radians().tan()).abs() < 1e-15);
    }

    #[test]
    fn each_rule_names_its_key() {
        type Mutation = Box<dyn Fn(&mut FinDefinition)>;
        let cases: Vec<(&str, Mutation)> = vec![
            (
                "planform.root_chord",
                Box::new(|d| d.planform.root_chord = 0.0),
            ),
            (
                "planform.root_chord",
                Box::new(|d| d.planform.root_chord = f64::NAN),
            ),
            (
                "planform.tip_chord",
                Box::new(|d| d.planform.tip_chord = -0.1),
            ),
            (
                "planform.span",
                Box::new(|d| d.planform.span = f64::INFINITY),
            ),
            (
                "planform.sweep_le",
                Box::new(|d| d.planform.sweep_le = 80.0),
            ),
            (
                "planform.sweep_le",
                Box::new(|d| d.planform.sweep_le = -85.0),
            ),
            ("section.thickness", Box::new(|d| d.section.thickness = 0.0)),
            (
                "section.thickness",
                Box::new(|d| d.section.thickness = 0.0101),
            ),
            (
                "section.le_bevel",
                Box::new(|d| d.section.le_bevel = -0.001),
            ),
            ("section.le_bevel", Box::new(|d| d.section.le_bevel = 0.05)),
            ("section.te_bevel", Box::new(|d| d.section.te_bevel = 0.06)),
            (
                "material.youngs_modulus",
                Box::new(|d| d.material.youngs_modulus = 0.0),
            ),
            (
                "material.poisson_ratio",
                Box::new(|d| d.material.poisson_ratio = 0.5),
            ),
            (
                "material.poisson_ratio",
                Box::new(|d| d.material.poisson_ratio = -1.0),
            ),
            ("material.density", Box::new(|d| d.material.density = -1.0)),
            ("mesh.chordwise", Box::new(|d| d.mesh.chordwise = 1)),
            ("mesh.chordwise", Box::new(|d| d.mesh.chordwise = 2)),
            ("mesh.spanwise", Box::new(|d| d.mesh.spanwise = 1)),
            ("mesh.spanwise", Box::new(|d| d.mesh.spanwise = 100_000)),
            ("modes", Box::new(|d| d.modes = 0)),
            ("modes", Box::new(|d| d.modes = MAX_MODES + 1)),
            (
                "aero_vectors",
                Box::new(|d| d.aero_vectors = MAX_MODES - d.modes + 1),
            ),
            ("hinge.x_root", Box::new(|d| d.hinge.x_root = 0.2)),
            ("hinge.x_root", Box::new(|d| d.hinge.x_root = f64::NAN)),
            (
                "mount.hinge_stiffness",
                Box::new(|d| d.mount.kind = MountKind::Spindle),
            ),
            (
                "mount.hinge_stiffness",
                Box::new(|d| d.mount.hinge_stiffness = Some(800.0)),
            ),
            (
                "mount.hinge_damping",
                Box::new(|d| d.mount.hinge_damping = Some(0.0)),
            ),
            ("mount.freeplay", Box::new(|d| d.mount.freeplay = Some(0.0))),
            (
                "mount.spindle_inertia",
                Box::new(|d| d.mount.spindle_inertia = Some(f64::NAN)),
            ),
            ("mount.hinge_stiffness", Box::new(|d| spindle(d, 0.0))),
            ("mount.hinge_stiffness", Box::new(|d| spindle(d, -800.0))),
            (
                "mount.hinge_stiffness",
                Box::new(|d| spindle(d, f64::INFINITY)),
            ),
            (
                "mount.hinge_damping",
                Box::new(|d| {
                    spindle(d, 800.0);
                    d.mount.hinge_damping = Some(-1e-3);
                }),
            ),
            (
                "mount.hinge_damping",
                Box::new(|d| {
                    spindle(d, 800.0);
                    d.mount.hinge_damping = Some(f64::NAN);
                }),
            ),
            (
                "mount.freeplay",
                Box::new(|d| {
                    spindle(d, 800.0);
                    d.mount.freeplay = Some(-1e-4);
                }),
            ),
            (
                "mount.freeplay",
                Box::new(|d| {
                    spindle(d, 800.0);
                    d.mount.freeplay = Some(MAX_FREEPLAY_RAD * (1.0 + 1e-12));
                }),
            ),
            (
                "mount.spindle_inertia",
                Box::new(|d| {
                    spindle(d, 800.0);
                    d.mount.spindle_inertia = Some(-1e-6);
                }),
            ),
            (
                "mount.spindle_inertia",
                Box::new(|d| {
                    spindle(d, 800.0);
                    d.mount.spindle_inertia = Some(f64::INFINITY);
                }),
            ),
        ];
        for (key, f) in cases {
            let err = with(|d| f(d)).expect_err(key);
            assert_eq!(key_of(err), key, "{err}");
            assert!(err.to_string().contains(key), "{err}");
        }
    }

    fn spindle(d: &mut FinDefinition, hinge_stiffness: f64) {
        d.mount.kind = MountKind::Spindle;
        d.mount.hinge_stiffness = Some(hinge_stiffness);
    }

    #[test]
    fn mount_limits_are_inclusive_where_stated() {
        let fin = with(|d| {
            spindle(d, 1e-9);
            d.mount.hinge_damping = Some(0.0);
            d.mount.freeplay = Some(MAX_FREEPLAY_RAD);
            d.mount.spindle_inertia = Some(0.0);
        })
        .unwrap();
        assert_eq!(
            fin.spindle(),
            Some(Spindle {
                hinge_stiffness: 1e-9,
                hinge_damping: 0.0,
                freeplay: MAX_FREEPLAY_RAD,
                spindle_inertia: 0.0,
            })
        );
        assert_eq!(Fin::default().spindle(), None);
    }

    #[test]
    fn mount_json_defaults_errors_and_round_trip() {
        // The spindle example of the interface specification (docs/mount.md has its like).
        let fin = Fin::from_json(
            r#"{"hinge": {"x_root": 0.05},
                "mount": {"kind": "spindle", "hinge_stiffness": 800.0, "hinge_damping": 0.0,
                          "freeplay": 0.0, "spindle_inertia": 0.0}}"#,
        )
        .unwrap();
        assert_eq!(fin.spindle().unwrap().hinge_stiffness, 800.0);
        // Missing spindle keys take their defaults (0); the round trip keeps what was given.
        let fin = Fin::from_json(
            r#"{"mount": {"kind": "spindle", "hinge_stiffness": 50.0, "freeplay": 0.002}}"#,
        )
        .unwrap();
        assert_eq!(
            fin.spindle(),
            Some(Spindle {
                hinge_stiffness: 50.0,
                hinge_damping: 0.0,
                freeplay: 0.002,
                spindle_inertia: 0.0,
            })
        );
        let json = fin.to_json();
        assert!(!json.contains("hinge_damping"), "{json}");
        assert_eq!(Fin::from_json(&json).unwrap(), fin);
        // A clamped fin writes its mount as {"kind": "clamped"} and reads it back.
        let json = Fin::default().to_json();
        assert!(json.contains("\"kind\": \"clamped\""), "{json}");
        assert_eq!(Fin::from_json(&json).unwrap(), Fin::default());
        assert_eq!(Fin::from_json(r#"{"mount": {}}"#).unwrap(), Fin::default());
        let err = Fin::from_json(r#"{"mount": {"kind": "spindle"}}"#).unwrap_err();
        assert_eq!(
            err.error,
            FinError::SpindleKeyMissing {
                key: "mount.hinge_stiffness"
            }
        );
        assert!(err.to_string().contains("required"), "{err}");
        let err = Fin::from_json(r#"{"mount": {"freeplay": 0.01}}"#).unwrap_err();
        assert_eq!(
            err.error,
            FinError::SpindleKeyWithClamp {
                key: "mount.freeplay",
                value: 0.01
            }
        );
        assert!(err.to_string().contains("clamped"), "{err}");
        for bad in [
            r#"{"mount": {"kind": "hinged"}}"#,
            r#"{"mount": {"kind": "spindle", "hinge_stiffness": 1.0, "backlash": 0.1}}"#,
            r#"{"mount": {"kind": "spindle", "hinge_stiffness": "stiff"}}"#,
        ] {
            let err = Fin::from_json(bad).unwrap_err();
            assert!(matches!(err.error, FinError::Parse { .. }), "{bad}: {err}");
        }
        let err = Fin::from_json(
            r#"{"mount": {"kind": "spindle", "hinge_stiffness": 800.0, "freeplay": 0.2}}"#,
        )
        .unwrap_err();
        assert!(
            err.to_string().contains("`mount.freeplay` = 0.2") && err.to_string().contains("0.1]"),
            "{err}"
        );
    }

    /// The closed form of [`Fin::hinge_inertia`] against direct quadrature of
    /// ρ ∫∫ (t (x − x_h)² + t³/12) dx dy: composite Simpson in s on each region of the
    /// section (the integrand is a cubic there: exact) and 5-point Gauss–Legendre in y, for
    /// the ATM wing and a tapered, swept fin with unequal bevels and the hinge aft.
    #[test]
    fn hinge_inertia_closed_form_matches_quadrature() {
        let quadrature = |fin: &Fin| {
            let d = fin.definition();
            let (t, ll, lt) = (d.section.thickness, d.section.le_bevel, d.section.te_bevel);
            let b = d.planform.span;
            let gl = [
                (0.0, 128.0 / 225.0),
                (-0.538_469_310_105_683, 0.478_628_670_499_366_5),
                (0.538_469_310_105_683, 0.478_628_670_499_366_5),
                (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
                (0.906_179_845_938_664, 0.236_926_885_056_189_1),
            ];
            let mut total = 0.0;
            for (xi, w) in gl {
                let y = 0.5 * b * (1.0 + xi);
                let c = fin.chord_at(y);
                let x0 = fin.leading_edge_at(y);
                let thickness = |s: f64| {
                    if s < ll {
                        t * s / ll
                    } else if s > c - lt {
                        t * (c - s) / lt
                    } else {
                        t
                    }
                };
                let integrand = |s: f64| {
                    let th = thickness(s);
                    th * (x0 + s - d.hinge.x_root).powi(2) + th.powi(3) / 12.0
                };
                let mut strip = 0.0;
                for (lo, hi) in [(0.0, ll), (ll, c - lt), (c - lt, c)] {
                    let h = hi - lo;
                    // Midpoints stay inside the region (no kink at the ends).
                    strip += h / 6.0
                        * (integrand(lo + 1e-15 * h)
                            + 4.0 * integrand(0.5 * (lo + hi))
                            + integrand(hi - 1e-15 * h));
                }
                total += 0.5 * b * w * strip;
            }
            d.material.density * total
        };
        let atm = Fin::default();
        let other = with(|d| {
            d.planform.tip_chord = 0.06;
            d.planform.sweep_le = 45.0;
            d.section.le_bevel = 0.02;
            d.section.te_bevel = 0.01;
            d.hinge.x_root = 0.07;
        })
        .unwrap();
        for fin in [atm, other] {
            let (exact, quad) = (fin.hinge_inertia(), quadrature(&fin));
            eprintln!("I_h closed form {exact:.9e} kg m^2, quadrature {quad:.9e}");
            assert!((exact - quad).abs() < 1e-12 * exact, "{exact} vs {quad}");
        }
    }

    #[test]
    fn tapered_and_uniform_plates_are_accepted() {
        // Tip chord larger than root chord is allowed; zero bevels give a uniform plate.
        let fin = with(|d| {
            d.planform.tip_chord = 0.12;
            d.section.le_bevel = 0.0;
            d.section.te_bevel = 0.0;
            d.mesh.chordwise = 2;
        })
        .unwrap();
        assert_eq!(fin.chordwise_split(), [0, 2, 0]);
        // One bevel: two regions, needs two elements.
        let fin = with(|d| {
            d.section.te_bevel = 0.0;
            d.mesh.chordwise = 2;
        })
        .unwrap();
        assert_eq!(fin.chordwise_split(), [1, 1, 0]);
        assert!(with(|d| d.mesh.chordwise = 3).is_ok());
    }

    #[test]
    fn split_is_proportional_and_sums_to_n() {
        for n in 3..60 {
            let s = split_elements(n, [0.015, 0.07, 0.015]);
            assert_eq!(s.iter().sum::<usize>(), n);
            assert!(s.iter().all(|&c| c >= 1));
            assert_eq!(
                s[0], s[2],
                "symmetric section gives a symmetric split at n = {n}"
            );
        }
        assert_eq!(split_elements(40, [0.015, 0.07, 0.015]), [6, 28, 6]);
    }

    #[test]
    fn json_defaults_unknown_keys_and_round_trip() {
        let fin = Fin::from_json(r#"{"modes": 4, "mesh": {"chordwise": 10}}"#).unwrap();
        assert_eq!(fin.definition().modes, 4);
        assert_eq!(fin.definition().mesh.spanwise, 44);
        let again = Fin::from_json(&fin.to_json()).unwrap();
        assert_eq!(again, fin);
        let err = Fin::from_json(r#"{"planform": {"root_cord": 0.1}}"#).unwrap_err();
        assert!(matches!(err.error, FinError::Parse { .. }));
        assert!(err.to_string().contains("root_cord"), "{err}");
        let err = Fin::from_json(r#"{"colour": "red"}"#).unwrap_err();
        assert!(err.to_string().contains("colour"), "{err}");
        let err = Fin::from_json(r#"{"modes": 40}"#).unwrap_err();
        assert!(err.to_string().contains("`modes` = 40"), "{err}");
        let err = Fin::from_json(r#"{"modes": -1}"#).unwrap_err();
        assert!(matches!(err.error, FinError::Parse { .. }), "{err}");
    }

    /// `docs/fin-format.md` lists every key of the definition in its group's table with the
    /// default this module uses, and its examples are valid fins: `examples/fins/atm.json` is
    /// the default, `examples/fins/magnesium_plate.json` the plate of issue 11.
    #[test]
    fn the_format_document_and_the_examples_match_the_definition() {
        let doc = include_str!("../../docs/fin-format.md");
        let atm = Fin::from_json(include_str!("../../examples/fins/atm.json")).unwrap();
        assert_eq!(atm, Fin::default());
        let plate =
            Fin::from_json(include_str!("../../examples/fins/magnesium_plate.json")).unwrap();
        assert_eq!(plate.definition().mesh.spanwise, 40);
        let spindle = Fin::from_json(include_str!("../../examples/fins/atm_spindle.json")).unwrap();
        assert_eq!(spindle.definition().mount.kind, MountKind::Spindle);
        assert_eq!(spindle.definition().mount.freeplay, Some(0.005));
        let defaults = serde_json::to_value(FinDefinition::default()).unwrap();
        let mut keys = 0;
        for (group, value) in defaults.as_object().unwrap() {
            let section = doc
                .split(&format!("### `{group}`"))
                .nth(1)
                .unwrap_or_else(|| panic!("no section for `{group}`"));
            let section = section.split("\n### ").next().unwrap();
            let entries: Vec<(String, serde_json::Value)> = match value.as_object() {
                Some(o) => o.iter().map(|(k, v)| (k.clone(), v.clone())).collect(),
                None => vec![(group.clone(), value.clone())],
            };
            for (key, default) in entries {
                let row = section
                    .lines()
                    .find(|l| l.starts_with(&format!("| `{key}` |")))
                    .unwrap_or_else(|| panic!("no row for `{group}.{key}`"));
                let cells: Vec<&str> = row.split('|').map(str::trim).collect();
                match default.as_str() {
                    Some(text) => assert_eq!(cells[3], format!("`\"{text}\"`"), "{row}"),
                    None => {
                        let documented: f64 = cells[3].parse().unwrap_or_else(|_| panic!("{row}"));
                        assert_eq!(Some(documented), default.as_f64(), "{group}.{key}: {row}");
                    }
                }
                keys += 1;
            }
        }
        assert_eq!(keys, 16);
    }
}
