//! The assembled aeroelastic model of one fin: structure, normal modes and aerodynamics
//! with the modal projection of the loads ([`aeroelastic`]), the spindle's dead-zone
//! actuator ([`actuator`]), and the terms that act on the modal coordinates at one flight
//! condition ([`modal_terms`]).

pub mod actuator;
pub mod aeroelastic;
pub mod modal_terms;
