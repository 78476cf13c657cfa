//! The assembled aeroelastic model of one fin: structure, normal modes and aerodynamics
//! with the modal projection of the loads ([`aeroelastic`]), the spindle's dead-zone
//! actuator ([`actuator`]), the aerodynamic static-correction vectors of its basis
//! ([`aerodynamic_corrections`]), and the terms that act on the modal coordinates at one
//! flight condition ([`modal_terms`]).

pub mod actuator;
pub mod aerodynamic_corrections;
pub mod aeroelastic;
pub mod modal_terms;
