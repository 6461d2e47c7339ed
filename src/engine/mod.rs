//! The ISPH engine: particles in a periodic box advanced by a projection method.

pub mod domain;
pub mod isph;
pub mod kernel;
pub mod linear_solve;
pub mod neighbours;
pub mod operators;
pub mod ppe;
pub mod settings;
pub mod shifting;
pub mod sparse;
pub mod timestep;
