//! Linearised stability and limit cycles (physics.md §7; the dissertation §2.9, §4.5):
//!
//! * [`eigen`]: eigenvalues and vectors of a real nonsymmetric matrix;
//! * [`linearisation`]: the LTI aeroelastic system about a static equilibrium, its modes;
//! * [`zimmerman_weissenburger`]: the flutter margin of a mode pair;
//! * [`flutter`]: the flutter point over dynamic pressure (root tracking, p-k);
//! * [`flutter_tracking`]: the flutter point continued along a flight;
//! * [`lco`]: free-play limit cycles by the describing function;
//! * [`shooting`]: free-play limit cycles as periodic orbits of the modal model (shooting,
//!   Floquet multipliers);
//! * [`time_history`]: stability metrics of a sampled response (FMDS, envelope).

pub mod eigen;
pub mod flutter;
pub mod flutter_tracking;
pub mod lco;
pub mod linearisation;
pub mod shooting;
pub mod time_history;
pub mod zimmerman_weissenburger;
