//! Load models on the modal coordinates beside the exact SE/LPT strip loads: the linear
//! lifting-surface correction ([`correction`], lifting-surface.md), its tabulation in Mach
//! for flight ([`mach_stations`]), and the reduced-order cubic loads ([`cubic_loads`]).

pub mod correction;
pub mod cubic_loads;
pub mod mach_stations;
