//! # AeroelasticFin
//!
//! A supersonic aeroelastic missile-fin model (SE/LPT): a cantilevered trapezoidal fin as a
//! Mindlin–Reissner plate finite-element model reduced to its normal modes, steady loads
//! from 2-D strip shock-expansion theory, unsteady increments from third-order local piston
//! theory, Newmark-β time marching with strong coupling, and linearised stability analysis.
//!
//! The crate reads top-down, one pipeline stage per module:
//!
//! * [`geometry`]: the fin definition and its structural/aerodynamic grid;
//! * [`structure`]: plate finite elements, assembly and normal modes;
//! * [`aerodynamics`]: atmosphere, gas dynamics, shock-expansion strips, piston theory, loads;
//! * [`coupling`]: Newmark time marching, static equilibrium, linearisation, stability;
//! * [`fmi`]: the FMI 2.0 Co-Simulation C ABI, a thin layer over the safe API above.
//!
//! Method and references: M.-C. Meijer, *Aeroelastic prediction methods in supersonic flows
//! for missile design* (MSc dissertation, University of the Witwatersrand), "the
//! dissertation" in the docs. "physics.md" (cited with its section numbers throughout) is
//! the project's physics specification, kept outside this repository; every formula it
//! specifies is stated, with its source, in the module that implements it. The fin
//! definition format is documented in `docs/fin-format.md`.

pub mod aerodynamics;
pub mod coupling;
pub mod fmi;
pub mod geometry;
pub mod model;
pub mod structure;
