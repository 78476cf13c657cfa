//! Gas dynamics of a perfect gas (γ = 1.4): the atmosphere and free stream the fin flies in,
//! and the relations across the waves that strip theory marches through.
//!
//! * [`atmosphere`]: the 1976 U.S. Standard Atmosphere, T(P) and its inverse;
//! * [`free_stream`]: the flight condition (M∞, q∞, α) as a free-stream state;
//! * [`isentropic`]: isentropic ratios;
//! * [`oblique_shock`]: the θ–β–M relation, Rankine–Hugoniot jumps, detachment;
//! * [`prandtl_meyer`]: the Prandtl–Meyer function, its inverse and expansion fans;
//! * [`small_turn`]: small compressions and expansions alike by series in the turn.

pub mod atmosphere;
pub mod free_stream;
pub mod isentropic;
pub mod oblique_shock;
pub mod prandtl_meyer;
pub mod small_turn;
