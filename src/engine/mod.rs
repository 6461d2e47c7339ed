//! The ISPH engine: particles in a periodic box advanced by a projection method, with a free
//! surface where the scene has one; the force terms it calls (`force`), the one time loop
//! (`driver`) and the frames snapshot writers take (`frame`).

pub mod amg;
pub mod breakdown;
mod cg;
pub mod consistent_laplacian;
pub mod domain;
pub mod driver;
pub mod force;
pub mod frame;
pub mod free_surface;
pub mod isph;
pub mod kernel;
pub mod linear_solve;
pub mod neighbours;
pub mod operators;
pub mod polymer;
pub mod ppe;
mod predictor;
pub mod quadratic_gradient;
pub mod settings;
pub mod shifting;
pub mod sparse;
pub mod timestep;
