//! Time marching (physics.md §6): the Newmark-β scheme ([`newmark`]) with strong coupling
//! of the nonlinear loads, in modal coordinates ([`modal`]) and in the full order
//! ([`full_order`]), steps split at free-play contacts ([`contact_events`]); and the
//! exact discrete-time stepper of the linear(ised) model ([`lti`]).

pub mod contact_events;
pub mod full_order;
pub mod lti;
pub mod modal;
pub mod newmark;
