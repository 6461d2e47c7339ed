//! Force models, one per file, each implementing the engine's `ForceModel`: the SAOS body
//! force, the PIF pair force and the surface-tension models.

pub mod body_force;
pub mod pif;
pub mod surface;

pub use crate::engine::force::{ForceContext, ForceModel};
