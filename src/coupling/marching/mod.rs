//! Time marching (physics.md §6): Newmark-β with strong coupling of the nonlinear loads,
//! modal and full order, with the free-play contact events ([`newmark`]), and the exact
//! discrete-time stepper of the linear(ised) model ([`lti`]).

pub mod lti;
pub mod newmark;
