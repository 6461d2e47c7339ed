//! rheo: a numerical rheometer built on incompressible SPH.

pub mod engine;
pub mod physics;
pub mod scenes;
