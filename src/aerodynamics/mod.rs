//! Supersonic aerodynamics (physics.md §4), grouped by stage of the method:
//!
//! * [`gas`]: the 1976 U.S. Standard Atmosphere and the free stream, and the gas-dynamic
//!   relations (isentropic flow, oblique shock, Prandtl–Meyer expansion);
//! * [`strip`]: 2-D strip theory: shock-expansion marching along one surface of a
//!   streamwise strip, and local piston theory about the SE state;
//! * [`lifting_surface`]: the linear supersonic lifting surface (Mach box method), steady and
//!   harmonic generalised forces, with their strip-theory counterpart on the same boxes;
//! * [`loads`]: the SE/LPT loads of the deformed, moving fin (nodal forces, resultants);
//! * [`dual`]: forward-mode dual numbers, so that every load has exact derivatives.
//!
//! Everything that feeds the loads is generic over [`dual::Scalar`].

pub mod dual;
pub mod gas;
pub mod lifting_surface;
pub mod loads;
pub mod strip;
