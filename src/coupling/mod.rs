//! Coupling of structure and aerodynamics (physics.md §5–§7), grouped by concept:
//!
//! * [`model`]: the assembled aeroelastic model of one fin (modes, modal projection of the
//!   loads, the spindle's actuator) and what acts on its modal coordinates;
//! * [`loads`]: load models beside the exact strip loads: the lifting-surface correction,
//!   its Mach stations, the reduced-order (cubic) loads;
//! * [`equilibrium`]: the static aeroelastic equilibrium;
//! * [`marching`]: time marching (Newmark-β with strong coupling, the linear stepper);
//! * [`stability`]: linearisation, eigen-analysis, flutter search and tracking, the
//!   Zimmerman–Weissenburger margin, limit cycles, response-history metrics;
//! * [`simulation`]: the safe API over all of it (one fin in flight), with its linear
//!   model and output derivatives;
//! * [`scratch`]: buffers a clone does not copy (used by the steppers and the simulation).
//!
//! Dependencies point down this list (a module never imports one that imports it).

pub mod equilibrium;
pub mod loads;
pub mod marching;
pub mod model;
pub mod scratch;
pub mod simulation;
pub mod stability;
