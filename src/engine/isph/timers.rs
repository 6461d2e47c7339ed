//! Wall time per part of the ISPH step, for the cost columns and `rheo bench`.

use serde::{Deserialize, Serialize};

/// Wall time spent in each part of the step (seconds, accumulated).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timers {
    /// Cell list and pair geometry.
    pub neighbours: f64,
    /// Laplacian renormalisation, matrix values, PPE right-hand side.
    pub ppe_assembly: f64,
    /// PPE preconditioner build and CG iterations.
    pub ppe_solve: f64,
    /// The viscous predictor (its Crank–Nicolson solve, where implicit).
    #[serde(default)]
    pub predictor: f64,
    /// Everything else (forces, projection, shifting, advection).
    pub rest: f64,
}

impl Timers {
    /// Sum of all parts (seconds).
    pub fn total(&self) -> f64 {
        self.neighbours + self.ppe_assembly + self.ppe_solve + self.predictor + self.rest
    }

    /// The part-by-part sum of two timers (s).
    pub fn plus(&self, o: &Timers) -> Timers {
        Timers {
            neighbours: self.neighbours + o.neighbours,
            ppe_assembly: self.ppe_assembly + o.ppe_assembly,
            ppe_solve: self.ppe_solve + o.ppe_solve,
            predictor: self.predictor + o.predictor,
            rest: self.rest + o.rest,
        }
    }
}
