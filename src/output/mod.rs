//! Files a run writes besides its tables and plots: the summary record and particle snapshots.

pub mod summary;
pub mod vtk;
