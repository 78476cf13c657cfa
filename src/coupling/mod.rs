//! Coupling of structure and aerodynamics (physics.md §5–§7): the assembled aeroelastic
//! model, static equilibrium, Newmark time marching with strong coupling, linearisation
//! and stability.

pub mod actuator;
pub mod aeroelastic;
pub mod correction;
pub mod cubic_loads;
pub mod eigen;
pub mod equilibrium;
pub mod flutter_tracking;
pub mod lco;
pub mod lti;
pub mod mach_stations;
pub mod newmark;
pub mod output_derivatives;
pub mod simulation;
pub mod stability;
pub mod state_space;
pub mod time_history;
