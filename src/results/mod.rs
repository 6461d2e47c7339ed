//! What runs produce, as typed data shared by the protocols, the writers and the report:
//! checks and their verdicts, costs, and the summary of a results folder.

pub mod check;
pub mod cost;
pub mod summary;

pub use check::{Check, Verdict};
pub use cost::{us_per_particle_step, Cost, CostTotals};
pub use summary::{Details, Summary};
