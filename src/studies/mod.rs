//! Studies over experiments, each calling the one experiment runner: convergence ladders,
//! stability cases, PIF-parameter maps, tuning on a map, and the bundled validation set.

pub mod bench;
pub mod converge;
pub mod map;
pub mod stability;
pub mod tune;
pub mod validate;
