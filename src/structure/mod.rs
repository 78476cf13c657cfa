//! Structure: the Mindlin–Reissner plate finite-element model of the fin and its normal
//! modes (physics.md §3; the dissertation §4.2 and Appendix B).

pub mod assembly;
pub mod lanczos;
pub mod mindlin_plate;
pub mod modes;
pub mod sparse;
pub mod static_correction;
