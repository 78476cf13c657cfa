//! Linear supersonic lifting-surface aerodynamics of the planform (lifting-surface.md).
//!
//! * [`rational_fit`]: Roger's rational function approximation of frequency-domain forces.

pub mod rational_fit;

/// Default Mach boxes along the root chord (from the convergence study of
/// `lifting_surface`'s tests).
pub const DEFAULT_BOXES: usize = 20;
/// Fewest and most Mach boxes along the root chord accepted.
pub const MIN_BOXES: usize = 4;
pub const MAX_BOXES: usize = 400;
/// Default lag terms of the rational function approximation.
pub const DEFAULT_LAGS: usize = 2;
