//! The fin's variable table: every `ScalarVariable` of the AeroelasticFin FMU, with the
//! value references the model ([`super::FinModel`]) reads and writes.
//!
//! `modelDescription.xml`, the GUID, the documentation's variable table and the glue's
//! checks are all derived from [`VARIABLES`] (through [`super::INFO`]). The table is
//! ordered by value reference (a unit test checks it), so lookup is a binary search, and a
//! variable's index in `<ModelVariables>` (1-based, used by the model structure) is its
//! position in the table plus one.

use crate::fmi::variables::{EnumerationItem, EnumerationType, Start, Variable};

/// The maximum number of retained modes the FMU exposes (`x[1]`…`x[16]`, `f[1]`…`f[16]`).
pub const MAX_MODES: usize = 16;

/// Value references, grouped by hundreds: 0 inputs, 100 outputs, 200 modal coordinates,
/// 300 fin definition, 400 solver settings, 500 calculated parameters.
pub mod vr {
    use crate::fmi::ValueReference;

    /// Input `Mach`.
    pub const MACH: ValueReference = 0;
    /// Input `q`.
    pub const Q: ValueReference = 1;
    /// Input `alpha`.
    pub const ALPHA: ValueReference = 2;
    /// Input `delta` (the actuator command of a spindle-mounted fin).
    pub const DELTA: ValueReference = 3;

    /// Output `tip_deflection`.
    pub const TIP_DEFLECTION: ValueReference = 100;
    /// Output `tip_le_deflection`.
    pub const TIP_LE_DEFLECTION: ValueReference = 101;
    /// Output `tip_te_deflection`.
    pub const TIP_TE_DEFLECTION: ValueReference = 102;
    /// Output `tip_twist`.
    pub const TIP_TWIST: ValueReference = 103;
    /// Output `hinge_moment`.
    pub const HINGE_MOMENT: ValueReference = 104;
    /// Output `CN`.
    pub const CN: ValueReference = 105;
    /// Output `CA`.
    pub const CA: ValueReference = 106;
    /// Output `CM`.
    pub const CM: ValueReference = 107;
    /// Output `CL`.
    pub const CL: ValueReference = 108;
    /// Output `CD`.
    pub const CD: ValueReference = 109;
    /// Output `CH`.
    pub const CH: ValueReference = 110;
    /// Output `flutter_margin`.
    pub const FLUTTER_MARGIN: ValueReference = 111;
    /// Output `q_flutter`.
    pub const Q_FLUTTER: ValueReference = 112;
    /// Output `flutter_frequency`.
    pub const FLUTTER_FREQUENCY: ValueReference = 113;
    /// Output `zw_flutter_margin`.
    pub const ZW_FLUTTER_MARGIN: ValueReference = 114;
    /// Output `min_damping_ratio`.
    pub const MIN_DAMPING_RATIO: ValueReference = 115;
    /// Output `fin_rotation`.
    pub const FIN_ROTATION: ValueReference = 116;
    /// Output `actuator_moment`.
    pub const ACTUATOR_MOMENT: ValueReference = 117;
    /// Output `lco_amplitude`.
    pub const LCO_AMPLITUDE: ValueReference = 118;
    /// Output `x[1]`; `x[i]` is `X_FIRST + i - 1` for `i` in `1..=MAX_MODES`.
    pub const X_FIRST: ValueReference = 200;

    /// Parameter `planform.root_chord`.
    pub const ROOT_CHORD: ValueReference = 300;
    /// Parameter `planform.tip_chord`.
    pub const TIP_CHORD: ValueReference = 301;
    /// Parameter `planform.span`.
    pub const SPAN: ValueReference = 302;
    /// Parameter `planform.sweep_le`.
    pub const SWEEP_LE: ValueReference = 303;
    /// Parameter `section.thickness`.
    pub const THICKNESS: ValueReference = 304;
    /// Parameter `section.le_bevel`.
    pub const LE_BEVEL: ValueReference = 305;
    /// Parameter `section.te_bevel`.
    pub const TE_BEVEL: ValueReference = 306;
    /// Parameter `material.youngs_modulus`.
    pub const YOUNGS_MODULUS: ValueReference = 307;
    /// Parameter `material.poisson_ratio`.
    pub const POISSON_RATIO: ValueReference = 308;
    /// Parameter `material.density`.
    pub const DENSITY: ValueReference = 309;
    /// Parameter `mesh.chordwise` (Integer).
    pub const MESH_CHORDWISE: ValueReference = 310;
    /// Parameter `mesh.spanwise` (Integer).
    pub const MESH_SPANWISE: ValueReference = 311;
    /// Parameter `modes` (Integer).
    pub const MODES: ValueReference = 312;
    /// Parameter `hinge.x_root`.
    pub const HINGE_X_ROOT: ValueReference = 313;
    /// Parameter `mount.kind` (Enumeration `MountKind`).
    pub const MOUNT_KIND: ValueReference = 314;
    /// Parameter `mount.hinge_stiffness`.
    pub const HINGE_STIFFNESS: ValueReference = 315;
    /// Parameter `mount.hinge_damping`.
    pub const HINGE_DAMPING: ValueReference = 316;
    /// Parameter `mount.freeplay`.
    pub const FREEPLAY: ValueReference = 317;
    /// Parameter `mount.spindle_inertia`.
    pub const SPINDLE_INERTIA: ValueReference = 318;
    /// Parameter `aero_vectors` (Integer).
    pub const AERO_VECTORS: ValueReference = 319;

    /// Parameter `solver.piston_order` (Integer).
    pub const PISTON_ORDER: ValueReference = 400;
    /// Parameter `solver.piston_coefficients` (Enumeration `PistonCoefficients`).
    pub const PISTON_COEFFICIENTS: ValueReference = 401;
    /// Parameter `solver.formulation` (Enumeration `Formulation`).
    pub const FORMULATION: ValueReference = 402;
    /// Parameter `solver.structural_damping`.
    pub const STRUCTURAL_DAMPING: ValueReference = 403;
    /// Parameter `solver.dt`.
    pub const DT: ValueReference = 404;
    /// Parameter `solver.coupling_tolerance`.
    pub const COUPLING_TOLERANCE: ValueReference = 405;
    /// Parameter `solver.max_coupling_iterations` (Integer).
    pub const MAX_COUPLING_ITERATIONS: ValueReference = 406;
    /// Parameter `solver.start_at_equilibrium` (Boolean).
    pub const START_AT_EQUILIBRIUM: ValueReference = 407;
    /// Parameter `solver.static_temperature`.
    pub const STATIC_TEMPERATURE: ValueReference = 408;
    /// Parameter `solver.initial_modal_velocity`.
    pub const INITIAL_MODAL_VELOCITY: ValueReference = 409;
    /// Parameter `solver.perturb_mode` (Integer).
    pub const PERTURB_MODE: ValueReference = 410;
    /// Parameter `solver.aerodynamics` (Enumeration `Aerodynamics`).
    pub const AERODYNAMICS: ValueReference = 411;
    /// Parameter `solver.lifting_surface_boxes` (Integer).
    pub const LIFTING_SURFACE_BOXES: ValueReference = 412;
    /// Parameter `solver.lag_terms` (Integer).
    pub const LAG_TERMS: ValueReference = 413;
    /// Parameter `solver.piston_downwash` (Enumeration `PistonDownwash`).
    pub const PISTON_DOWNWASH: ValueReference = 414;
    /// Parameter `solver.reduced_loads_tolerance`.
    pub const REDUCED_LOADS_TOLERANCE: ValueReference = 415;

    /// Calculated parameter `f[1]`; `f[i]` is `F_FIRST + i - 1` for `i` in `1..=MAX_MODES`.
    pub const F_FIRST: ValueReference = 500;
    /// Calculated parameter `mass`.
    pub const MASS: ValueReference = 520;
}

/// `solver.piston_coefficients`: the piston-theory coefficient set (physics.md section 4.3).
pub static PISTON_COEFFICIENTS: EnumerationType = EnumerationType {
    name: "PistonCoefficients",
    description: "Coefficient set of local piston theory",
    items: &[
        EnumerationItem {
            name: "VanDyke",
            value: 1,
            description: "Donovan / Van Dyke coefficients at the local Mach number",
        },
        EnumerationItem {
            name: "Lighthill",
            value: 2,
            description: "Lighthill's hypersonic coefficients 1, (gamma+1)/4, (gamma+1)/12",
        },
        EnumerationItem {
            name: "Nastran",
            value: 3,
            description: "MSC NASTRAN piston theory: Van Dyke c1, c2 with Lighthill c3",
        },
        EnumerationItem {
            name: "ShockCorrected",
            value: 4,
            description: "Van Dyke with the oblique-shock third-order term in compression",
        },
    ],
};

/// `solver.formulation`: the structural formulation of the coupled dynamics.
pub static FORMULATION: EnumerationType = EnumerationType {
    name: "Formulation",
    description: "Formulation of the coupled aeroelastic dynamics",
    items: &[
        EnumerationItem {
            name: "modal",
            value: 1,
            description: "Nonlinear, in the retained normal modes",
        },
        EnumerationItem {
            name: "full_order",
            value: 2,
            description: "Nonlinear, in all unconstrained finite-element DOF",
        },
        EnumerationItem {
            name: "linearised",
            value: 3,
            description: "Linearised about the static aeroelastic equilibrium",
        },
    ],
};

/// `solver.aerodynamics`: the aerodynamic method (physics.md section 4.3a).
pub static AERODYNAMICS: EnumerationType = EnumerationType {
    name: "Aerodynamics",
    description: "Aerodynamics of the loads",
    items: &[
        EnumerationItem {
            name: "LiftingSurface",
            value: 1,
            description: "SE/LPT with the linear supersonic lifting-surface correction (tip and \
                          root Mach cones, sweep, frequency dependence)",
        },
        EnumerationItem {
            name: "Strip",
            value: 2,
            description: "SE/LPT on 2-D strips alone",
        },
    ],
};

/// `solver.piston_downwash`: the steady downwash w0 of local piston theory (section 4.3).
pub static PISTON_DOWNWASH: EnumerationType = EnumerationType {
    name: "PistonDownwash",
    description: "Steady normal velocity w0 about which local piston theory is expanded",
    items: &[
        EnumerationItem {
            name: "Motion",
            value: 1,
            description: "w0 = 0: the SE flow is tangent to the deformed surface, LPT sees the \
                          motion-induced normal velocity only",
        },
        EnumerationItem {
            name: "SurfaceInclination",
            value: 2,
            description: "w0 = V_SE tan(surface inclination), the dissertation's form (counts \
                          the steady turn twice; for comparison)",
        },
    ],
};

/// `mount.kind`: the root mount (mount.md).
pub static MOUNT_KIND: EnumerationType = EnumerationType {
    name: "MountKind",
    description: "Root mount of the fin",
    items: &[
        EnumerationItem {
            name: "Clamped",
            value: 1,
            description: "Root chord fully clamped",
        },
        EnumerationItem {
            name: "Spindle",
            value: 2,
            description: "All-movable fin: rigid root rib pitching about the hinge axis, held by the actuator (stiffness, damping, free-play)",
        },
    ],
};

/// Every enumeration type, in `<TypeDefinitions>` order.
pub static ENUMERATION_TYPES: &[&EnumerationType] = &[
    &PISTON_COEFFICIENTS,
    &FORMULATION,
    &AERODYNAMICS,
    &PISTON_DOWNWASH,
    &MOUNT_KIND,
];
macro_rules! modal_coordinate {
    ($i:literal) => {
        Variable::real(
            concat!("x[", $i, "]"),
            vr::X_FIRST + $i - 1,
            concat!(
                "Modal coordinate of mode ",
                $i,
                " (mass-normalised modes; 0 beyond the retained modes)"
            ),
        )
        .output()
    };
}

macro_rules! natural_frequency {
    ($i:literal) => {
        Variable::real(
            concat!("f[", $i, "]"),
            vr::F_FIRST + $i - 1,
            concat!(
                "Natural frequency of structural mode ",
                $i,
                " in vacuo (0 beyond the retained modes)"
            ),
        )
        .calculated_parameter()
        .unit("Hz")
    };
}

/// 30° in rad.
// 30° exactly as `30f64.to_radians()`, so that it converts back to 30.0° (FRAC_PI_6 does not).
const DEG30: f64 = 30.0 * (std::f64::consts::PI / 180.0);
/// 0.5° in rad (the start incidence).
const DEG05: f64 = std::f64::consts::PI / 360.0;
/// π/2.
const HALF_PI: f64 = std::f64::consts::FRAC_PI_2;

/// Every variable of the FMU, ordered by value reference.
///
/// Start values: the ATM wing of physics.md section 8 for the fin definition; the inputs
/// start at a supersonic condition well below flutter (M = 2.51, q = 50 kPa, α = 0.5°).
pub static VARIABLES: &[Variable] = &[
    // ---- inputs ----
    Variable::real("Mach", vr::MACH, "Free-stream Mach number (must be > 1)")
        .input(2.51)
        .unit("1")
        .min(1.0),
    Variable::real("q", vr::Q, "Free-stream dynamic pressure")
        .input(50_000.0)
        .unit("Pa")
        .min(0.0),
    Variable::real(
        "alpha",
        vr::ALPHA,
        "Fin incidence (angle of attack), positive nose up",
    )
    .input(DEG05)
    .unit("rad")
    .display("deg"),
    Variable::real(
        "delta",
        vr::DELTA,
        "Commanded fin deflection (actuator command) of a spindle-mounted fin, positive nose up; \
         ignored by a clamped fin",
    )
    .input(0.0)
    .unit("rad")
    .display("deg"),
    // ---- outputs ----
    Variable::real(
        "tip_deflection",
        vr::TIP_DEFLECTION,
        "Transverse deflection of the tip at mid-chord",
    )
    .output()
    .unit("m"),
    Variable::real(
        "tip_le_deflection",
        vr::TIP_LE_DEFLECTION,
        "Transverse deflection of the tip leading edge",
    )
    .output()
    .unit("m"),
    Variable::real(
        "tip_te_deflection",
        vr::TIP_TE_DEFLECTION,
        "Transverse deflection of the tip trailing edge",
    )
    .output()
    .unit("m"),
    Variable::real(
        "tip_twist",
        vr::TIP_TWIST,
        "Elastic twist of the tip chord, positive nose up",
    )
    .output()
    .unit("rad")
    .display("deg"),
    Variable::real(
        "hinge_moment",
        vr::HINGE_MOMENT,
        "Aerodynamic moment about the hinge axis x = hinge.x_root, positive nose up",
    )
    .output()
    .unit("N.m"),
    Variable::real(
        "CN",
        vr::CN,
        "Normal-force coefficient (S_ref = planform area)",
    )
    .output()
    .unit("1"),
    Variable::real("CA", vr::CA, "Axial-force coefficient")
        .output()
        .unit("1"),
    Variable::real(
        "CM",
        vr::CM,
        "Pitching-moment coefficient about the root leading edge (mean aerodynamic chord)",
    )
    .output()
    .unit("1"),
    Variable::real("CL", vr::CL, "Lift coefficient")
        .output()
        .unit("1"),
    Variable::real("CD", vr::CD, "Drag coefficient")
        .output()
        .unit("1"),
    Variable::real("CH", vr::CH, "Hinge-moment coefficient")
        .output()
        .unit("1"),
    Variable::real(
        "flutter_margin",
        vr::FLUTTER_MARGIN,
        "1 - q/q_flutter at the current Mach number and incidence (1 in still air, 0 at flutter)",
    )
    .output()
    .unit("1"),
    Variable::real(
        "q_flutter",
        vr::Q_FLUTTER,
        "Flutter dynamic pressure at the current Mach number and incidence (0: no flutter in \
         the search range; gamma/2 Mach^2 x 0.3734 Pa, the lowest q resolved, when a mode is \
         unstable there already: flutter at or below that q)",
    )
    .output()
    .unit("Pa"),
    Variable::real(
        "flutter_frequency",
        vr::FLUTTER_FREQUENCY,
        "Frequency of the flutter mode at q_flutter",
    )
    .output()
    .unit("Hz"),
    Variable::real(
        "zw_flutter_margin",
        vr::ZW_FLUTTER_MARGIN,
        "Normalised Zimmerman-Weissenburger flutter margin of the coupling mode pair",
    )
    .output()
    .unit("1"),
    Variable::real(
        "min_damping_ratio",
        vr::MIN_DAMPING_RATIO,
        "Smallest damping ratio of the linearised aeroelastic modes",
    )
    .output()
    .unit("1"),
    Variable::real(
        "fin_rotation",
        vr::FIN_ROTATION,
        "Pitch rotation of a spindle-mounted fin about the hinge axis, positive nose up (0 when clamped)",
    )
    .output()
    .unit("rad")
    .display("deg"),
    Variable::real(
        "actuator_moment",
        vr::ACTUATOR_MOMENT,
        "Moment of the actuator on a spindle-mounted fin, -k D(theta - delta) - c dtheta/dt, positive nose up (0 when clamped)",
    )
    .output()
    .unit("N.m"),
    Variable::real(
        "lco_amplitude",
        vr::LCO_AMPLITUDE,
        "Free-play limit-cycle amplitude of the fin rotation at the current inputs (describing function, the largest stable one; 0 when none)",
    )
    .output()
    .unit("rad")
    .display("deg"),
    modal_coordinate!(1),
    modal_coordinate!(2),
    modal_coordinate!(3),
    modal_coordinate!(4),
    modal_coordinate!(5),
    modal_coordinate!(6),
    modal_coordinate!(7),
    modal_coordinate!(8),
    modal_coordinate!(9),
    modal_coordinate!(10),
    modal_coordinate!(11),
    modal_coordinate!(12),
    modal_coordinate!(13),
    modal_coordinate!(14),
    modal_coordinate!(15),
    modal_coordinate!(16),
    // ---- fin definition ----
    Variable::real("planform.root_chord", vr::ROOT_CHORD, "Root chord c_r")
        .parameter(Start::Real(0.1))
        .unit("m")
        .min(0.0),
    Variable::real("planform.tip_chord", vr::TIP_CHORD, "Tip chord c_t")
        .parameter(Start::Real(0.1))
        .unit("m")
        .min(0.0),
    Variable::real("planform.span", vr::SPAN, "Span b (root to tip)")
        .parameter(Start::Real(0.22))
        .unit("m")
        .min(0.0),
    Variable::real(
        "planform.sweep_le",
        vr::SWEEP_LE,
        "Leading-edge sweep angle",
    )
    .parameter(Start::Real(DEG30))
    .unit("rad")
    .display("deg")
    .min(-HALF_PI)
    .max(HALF_PI),
    Variable::real(
        "section.thickness",
        vr::THICKNESS,
        "Thickness t of the flat",
    )
    .parameter(Start::Real(0.002))
    .unit("m")
    .min(0.0),
    Variable::real(
        "section.le_bevel",
        vr::LE_BEVEL,
        "Streamwise length of the leading-edge bevel",
    )
    .parameter(Start::Real(0.015))
    .unit("m")
    .min(0.0),
    Variable::real(
        "section.te_bevel",
        vr::TE_BEVEL,
        "Streamwise length of the trailing-edge bevel",
    )
    .parameter(Start::Real(0.015))
    .unit("m")
    .min(0.0),
    Variable::real(
        "material.youngs_modulus",
        vr::YOUNGS_MODULUS,
        "Young's modulus E",
    )
    .parameter(Start::Real(73.1e9))
    .unit("Pa")
    .min(0.0),
    Variable::real(
        "material.poisson_ratio",
        vr::POISSON_RATIO,
        "Poisson's ratio nu",
    )
    .parameter(Start::Real(0.33))
    .unit("1")
    .min(-1.0)
    .max(0.5),
    Variable::real("material.density", vr::DENSITY, "Density rho")
        .parameter(Start::Real(2780.0))
        .unit("kg/m3")
        .min(0.0),
    Variable::integer(
        "mesh.chordwise",
        vr::MESH_CHORDWISE,
        "Number of chordwise elements",
    )
    .parameter(Start::Integer(20))
    .min(3.0),
    Variable::integer(
        "mesh.spanwise",
        vr::MESH_SPANWISE,
        "Number of spanwise elements",
    )
    .parameter(Start::Integer(44))
    .min(1.0),
    Variable::integer("modes", vr::MODES, "Number of retained normal modes")
        .parameter(Start::Integer(6))
        .min(1.0)
        .max(MAX_MODES as f64),
    Variable::real(
        "hinge.x_root",
        vr::HINGE_X_ROOT,
        "Chordwise position of the spanwise hinge axis, from the root leading edge",
    )
    .parameter(Start::Real(0.05))
    .unit("m"),
    Variable::enumeration(
        &MOUNT_KIND,
        "mount.kind",
        vr::MOUNT_KIND,
        "Root mount: clamped, or a spindle on the hinge axis held by the actuator",
    )
    .parameter(Start::Integer(1)),
    Variable::real(
        "mount.hinge_stiffness",
        vr::HINGE_STIFFNESS,
        "Actuator (hinge) stiffness k_theta of a spindle mount (ignored when clamped)",
    )
    .parameter(Start::Real(800.0))
    .unit("N.m/rad")
    .min(0.0),
    Variable::real(
        "mount.hinge_damping",
        vr::HINGE_DAMPING,
        "Viscous hinge damping c_theta of a spindle mount (ignored when clamped)",
    )
    .parameter(Start::Real(0.0))
    .unit("N.m.s/rad")
    .min(0.0),
    Variable::real(
        "mount.freeplay",
        vr::FREEPLAY,
        "Free-play half-width g of the actuator of a spindle mount (0: a linear spring; ignored when clamped)",
    )
    .parameter(Start::Real(0.0))
    .unit("rad")
    .display("deg")
    .min(0.0)
    .max(crate::geometry::fin::MAX_FREEPLAY_RAD),
    Variable::real(
        "mount.spindle_inertia",
        vr::SPINDLE_INERTIA,
        "Spindle and actuator inertia I_s about the hinge axis (ignored when clamped)",
    )
    .parameter(Start::Real(0.0))
    .unit("kg.m2")
    .min(0.0),
    Variable::integer(
        "aero_vectors",
        vr::AERO_VECTORS,
        "Aerodynamic static-correction vectors added to the modes (0: none; at most 2 modes, modes + aero_vectors <= 16)",
    )
    .parameter(Start::Integer(0))
    .min(0.0)
    .max(MAX_MODES as f64),
    // ---- solver settings ----
    Variable::integer(
        "solver.piston_order",
        vr::PISTON_ORDER,
        "Order of local piston theory",
    )
    .parameter(Start::Integer(3))
    .min(1.0)
    .max(3.0),
    Variable::enumeration(
        &PISTON_COEFFICIENTS,
        "solver.piston_coefficients",
        vr::PISTON_COEFFICIENTS,
        "Coefficient set of local piston theory",
    )
    .parameter(Start::Integer(1)),
    Variable::enumeration(
        &FORMULATION,
        "solver.formulation",
        vr::FORMULATION,
        "Formulation of the coupled dynamics",
    )
    .parameter(Start::Integer(1)),
    Variable::real(
        "solver.structural_damping",
        vr::STRUCTURAL_DAMPING,
        "Modal structural damping ratio zeta_s",
    )
    .parameter(Start::Real(0.0))
    .unit("1")
    .min(0.0)
    .max(1.0),
    Variable::real(
        "solver.dt",
        vr::DT,
        "Internal time step of the Newmark scheme (0 = T_min/pi^2)",
    )
    .parameter(Start::Real(0.0))
    .unit("s")
    .min(0.0),
    Variable::real(
        "solver.coupling_tolerance",
        vr::COUPLING_TOLERANCE,
        "Relative tolerance of the strong-coupling iteration",
    )
    .parameter(Start::Real(1e-10))
    .unit("1")
    .min(0.0),
    Variable::integer(
        "solver.max_coupling_iterations",
        vr::MAX_COUPLING_ITERATIONS,
        "Iteration cap of the strong-coupling iteration per sub-step",
    )
    .parameter(Start::Integer(50))
    .min(1.0),
    Variable::boolean(
        "solver.start_at_equilibrium",
        vr::START_AT_EQUILIBRIUM,
        "Start at the static aeroelastic equilibrium (true) or undeformed (false)",
    )
    .parameter(Start::Boolean(true)),
    Variable::real(
        "solver.static_temperature",
        vr::STATIC_TEMPERATURE,
        "Free-stream static temperature (0 = standard atmosphere at the static pressure)",
    )
    .parameter(Start::Real(0.0))
    .unit("K")
    .min(0.0),
    Variable::real(
        "solver.initial_modal_velocity",
        vr::INITIAL_MODAL_VELOCITY,
        "Initial velocity of modal coordinate solver.perturb_mode, for disturbance studies",
    )
    .parameter(Start::Real(0.0))
    .unit("1/s"),
    Variable::integer(
        "solver.perturb_mode",
        vr::PERTURB_MODE,
        "Mode that receives solver.initial_modal_velocity",
    )
    .parameter(Start::Integer(1))
    .min(1.0)
    .max(MAX_MODES as f64),
    Variable::enumeration(
        &AERODYNAMICS,
        "solver.aerodynamics",
        vr::AERODYNAMICS,
        "Aerodynamics: SE/LPT with the lifting-surface correction, or strips alone",
    )
    .parameter(Start::Integer(1)),
    Variable::integer(
        "solver.lifting_surface_boxes",
        vr::LIFTING_SURFACE_BOXES,
        "Mach boxes along the root chord of the lifting-surface correction",
    )
    .parameter(Start::Integer(
        crate::aerodynamics::lifting_surface::DEFAULT_BOXES as i32,
    ))
    .min((2 * crate::aerodynamics::lifting_surface::MIN_CHORDWISE_BOXES) as f64)
    .max(crate::aerodynamics::lifting_surface::MAX_CHORDWISE_BOXES as f64),
    Variable::integer(
        "solver.lag_terms",
        vr::LAG_TERMS,
        "Lag terms of the rational function approximation of the lifting-surface correction",
    )
    .parameter(Start::Integer(
        crate::aerodynamics::lifting_surface::rational_fit::DEFAULT_LAGS as i32,
    ))
    .min(0.0)
    .max(4.0),
    Variable::enumeration(
        &PISTON_DOWNWASH,
        "solver.piston_downwash",
        vr::PISTON_DOWNWASH,
        "Steady downwash w0 of local piston theory: 0 (Motion) or the surface inclination",
    )
    .parameter(Start::Integer(1)),
    Variable::real(
        "solver.reduced_loads_tolerance",
        vr::REDUCED_LOADS_TOLERANCE,
        "0: exact SE/LPT loads in the modal sub-iteration; > 0: the reduced-order cubic load \
         model (at most 8 modes), fitted at a held flight condition, with its measured relative \
         error within this value (e.g. 1e-8), exact outside its trust region",
    )
    .parameter(Start::Real(0.0))
    .unit("1")
    .min(0.0)
    .max(0.01),
    // ---- calculated parameters ----
    natural_frequency!(1),
    natural_frequency!(2),
    natural_frequency!(3),
    natural_frequency!(4),
    natural_frequency!(5),
    natural_frequency!(6),
    natural_frequency!(7),
    natural_frequency!(8),
    natural_frequency!(9),
    natural_frequency!(10),
    natural_frequency!(11),
    natural_frequency!(12),
    natural_frequency!(13),
    natural_frequency!(14),
    natural_frequency!(15),
    natural_frequency!(16),
    Variable::real("mass", vr::MASS, "Mass of the fin")
        .calculated_parameter()
        .unit("kg"),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::model_description::UNITS;
    use crate::fmi::variables::{combination_is_valid, Kind};
    use crate::fmi::ValueReference;
    use std::collections::HashSet;

    fn by_name(name: &str) -> Option<&'static Variable> {
        super::super::INFO.by_name(name)
    }
    fn by_vr(vr: ValueReference) -> Option<&'static Variable> {
        super::super::INFO.variable(vr)
    }
    fn index_of(vr: ValueReference) -> Option<usize> {
        super::super::INFO.index_of(vr)
    }

    #[test]
    fn the_table_is_consistent() {
        assert_eq!(super::super::INFO.check(), Ok(()));
    }

    #[test]
    fn every_unit_used_is_defined() {
        for v in VARIABLES {
            if let Some(u) = v.unit {
                let def = UNITS.iter().find(|d| d.name == u);
                assert!(def.is_some(), "{}: unit {u} undefined", v.name);
                if let (Some(d), Some(def)) = (v.display_unit, def) {
                    assert!(def.display_units.iter().any(|x| x.name == d));
                }
            }
        }
    }

    #[test]
    fn ordered_by_value_reference_and_unique() {
        for w in VARIABLES.windows(2) {
            assert!(
                w[0].value_reference < w[1].value_reference,
                "{} and {} out of order",
                w[0].name,
                w[1].name
            );
        }
        let names: HashSet<_> = VARIABLES.iter().map(|v| v.name).collect();
        assert_eq!(names.len(), VARIABLES.len());
    }

    #[test]
    fn every_combination_is_allowed_by_fmi2() {
        for v in VARIABLES {
            assert!(
                combination_is_valid(v),
                "{} has an invalid combination",
                v.name
            );
        }
    }

    #[test]
    fn start_values_are_within_bounds_and_enumerations_valid() {
        for v in VARIABLES {
            let start = match v.start {
                Some(Start::Real(x)) => Some(x),
                Some(Start::Integer(i)) => Some(f64::from(i)),
                _ => None,
            };
            if let Some(s) = start {
                assert!(s.is_finite());
                assert!(v.min.is_none_or(|m| s >= m), "{} below min", v.name);
                assert!(v.max.is_none_or(|m| s <= m), "{} above max", v.name);
            }
            if let (Kind::Enumeration(t), Some(Start::Integer(i))) = (v.kind, v.start) {
                assert!(t.item(i).is_some(), "{}: start not an item", v.name);
            }
            if v.display_unit.is_some() {
                assert!(v.unit.is_some(), "{}: displayUnit without unit", v.name);
            }
        }
    }

    #[test]
    fn contract_names_are_present() {
        for name in [
            "Mach",
            "q",
            "alpha",
            "tip_deflection",
            "tip_le_deflection",
            "tip_te_deflection",
            "tip_twist",
            "hinge_moment",
            "CN",
            "CA",
            "CM",
            "CL",
            "CD",
            "CH",
            "flutter_margin",
            "q_flutter",
            "flutter_frequency",
            "zw_flutter_margin",
            "min_damping_ratio",
            "x[1]",
            "x[16]",
            "planform.root_chord",
            "planform.tip_chord",
            "planform.span",
            "planform.sweep_le",
            "section.thickness",
            "section.le_bevel",
            "section.te_bevel",
            "material.youngs_modulus",
            "material.poisson_ratio",
            "material.density",
            "mesh.chordwise",
            "mesh.spanwise",
            "modes",
            "hinge.x_root",
            "solver.piston_order",
            "solver.piston_coefficients",
            "solver.formulation",
            "solver.structural_damping",
            "solver.dt",
            "solver.coupling_tolerance",
            "solver.max_coupling_iterations",
            "solver.start_at_equilibrium",
            "solver.static_temperature",
            "solver.initial_modal_velocity",
            "solver.perturb_mode",
            "f[1]",
            "f[16]",
            "mass",
        ] {
            assert!(by_name(name).is_some(), "{name} missing");
        }
        assert_eq!(by_name("x[16]").map(|v| v.value_reference), Some(215));
        assert_eq!(by_name("f[16]").map(|v| v.value_reference), Some(515));
        assert_eq!(by_vr(vr::MACH).map(|v| v.name), Some("Mach"));
        assert_eq!(index_of(vr::MACH), Some(1));
        assert!(by_vr(99).is_none());
    }

    #[test]
    fn angles_are_rad_displayed_in_deg() {
        for name in ["alpha", "tip_twist", "planform.sweep_le"] {
            let v = by_name(name).unwrap();
            assert_eq!(v.unit, Some("rad"));
            assert_eq!(v.display_unit, Some("deg"));
        }
        let start = |name| match by_name(name).unwrap().start {
            Some(Start::Real(x)) => x,
            _ => f64::NAN,
        };
        assert!((start("planform.sweep_le") - 30f64.to_radians()).abs() < 1e-15);
        assert!((start("alpha") - 0.5f64.to_radians()).abs() < 1e-17);
    }
}
