//! Initial conditions.

pub mod lattice;
pub mod taylor_green;
