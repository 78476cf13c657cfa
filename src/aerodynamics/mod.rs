//! Supersonic aerodynamics (physics.md §4), grouped by stage of the method:
//!
//! * [`gas`]: the 1976 U.S. Standard Atmosphere and the free stream, and the gas-dynamic
//!   relations (isentropic flow, oblique shock, Prandtl–Meyer expansion);
//! * [`strip`]: 2-D strip theory: shock-expansion marching along one surface of a
//!   streamwise strip, and local piston theory about the SE state;
//! * [`lifting_surface`]: the linear supersonic lifting surface (Mach box method), steady and
//!   harmonic generalised forces, with their strip-theory counterpart on the same boxes, and the rational function
//!   approximation of frequency-domain forces;
//! * [`loads`]: the SE/LPT loads of the deformed, moving fin (nodal forces, resultants);
//! * [`dual`]: forward-mode dual numbers, so that every load has exact derivatives;
//! * [`lanes`]: four `f64` lanes, for the interleaved marches of the `f64` loads.
//!
//! Everything that feeds the loads is generic over [`dual::Scalar`].

pub mod dual;
pub mod gas;
pub mod lanes;
pub mod lifting_surface;
pub mod loads;
pub mod strip;

/// Which aerodynamics the loads use (physics.md §4.3a).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aerodynamics {
    /// SE/LPT plus the linear lifting-surface correction Δp_3D − Δp_PT1 (default): tip and
    /// root Mach cones, sweep and frequency effects that strips cannot see.
    LiftingSurface {
        /// Mach boxes along the root chord.
        boxes: usize,
        /// Lag terms of the rational function approximation (0–4).
        lags: usize,
    },
    /// SE/LPT alone (2-D strips).
    Strip,
}

impl Default for Aerodynamics {
    fn default() -> Self {
        Self::LiftingSurface {
            boxes: lifting_surface::DEFAULT_BOXES,
            lags: lifting_surface::rational_fit::DEFAULT_LAGS,
        }
    }
}
