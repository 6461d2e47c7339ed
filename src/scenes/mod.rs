//! Initial conditions.

pub mod droplet;
pub mod film;
pub mod lattice;
pub mod taylor_green;
