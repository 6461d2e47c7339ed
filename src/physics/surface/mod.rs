//! Surface-tension force models for free-surface scenes (physics.md, "CSF" and "PISMF").
//! One model per file; both build on the Shepard gradient g_i = Σ_j V ∇_i W_ij, which points into
//! the fluid at the surface and vanishes inside.

pub mod csf;
pub mod pismf;
pub mod pismf_energy;

pub use csf::{Csf, CurvatureMethod};
pub use pismf::Pismf;
pub use pismf_energy::PismfEnergy;
