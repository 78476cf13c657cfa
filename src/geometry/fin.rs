//! The fin definition: planform, section, material, mesh density, retained modes and hinge
//! line (physics.md §2). The file format, every key with its unit, default and limit, is
//! documented for users in `docs/fin-format.md`; a test keeps that document, the example
//! files `examples/fins/*.json` and this module in step.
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
    pub hinge: Hinge,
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
            hinge: Hinge::default(),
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
        in_range(
            "hinge.x_root",
            def.hinge.x_root,
            (0.0, false),
            (p.root_chord, false),
        )?;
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

    /// Element counts (leading-edge bevel, flat, trailing-edge bevel) along the chord.
    ///
    /// The chordwise elements are shared among the three regions in proportion to their
    /// lengths at the root (largest-remainder rounding, at least one element in each
    /// region of non-zero length), so the bevel break lines always lie on node lines.
    pub fn chordwise_split(&self) -> [usize; 3] {
        split_elements(self.def.mesh.chordwise, chord_regions(&self.def))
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
            FinError::OutOfRange { key, .. } | FinError::BevelTooLong { key, .. } => key,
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
            ("hinge.x_root", Box::new(|d| d.hinge.x_root = 0.2)),
            ("hinge.x_root", Box::new(|d| d.hinge.x_root = f64::NAN)),
        ];
        for (key, f) in cases {
            let err = with(|d| f(d)).expect_err(key);
            assert_eq!(key_of(err), key, "{err}");
            assert!(err.to_string().contains(key), "{err}");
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
                let documented: f64 = cells[3].parse().unwrap_or_else(|_| panic!("{row}"));
                assert_eq!(Some(documented), default.as_f64(), "{group}.{key}: {row}");
                keys += 1;
            }
        }
        assert_eq!(keys, 14);
    }
}
