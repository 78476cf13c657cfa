//! Fin geometry: the fin definition (planform, section, material, mesh) and the grid.

pub mod fin;
pub mod mesh;

pub use fin::{Fin, FinError, MountKind, Spindle};
pub use mesh::Mesh;
