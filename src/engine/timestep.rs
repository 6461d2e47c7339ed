//! Time-step limits (physics.md, "Time step").

use super::settings::{SolverSettings, ViscousIntegration, ViscousOperator};
use serde::{Deserialize, Serialize};

/// The limits that applied at one moment (time units); `f64::INFINITY` where a limit does not apply.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimestepLimits {
    /// CFL: cfl · L0 / u_max.
    pub cfl: f64,
    /// Viscous: factor · L0² / ν (explicit viscosity only).
    pub viscous: f64,
    /// Body force: factor · sqrt(h / |a|_max).
    pub body: f64,
    /// The force models' own limits (capillary), smallest of them.
    pub force: f64,
}

impl TimestepLimits {
    /// Limits for spacing `l0`, smoothing length `h` (length), speed `u_max` (length/time),
    /// kinematic viscosity `nu` (length²/time) and acceleration `a_max` (length/time²).
    pub fn new(s: &SolverSettings, l0: f64, h: f64, u_max: f64, nu: f64, a_max: f64) -> Self {
        let cfl = if u_max > 0.0 {
            s.cfl * l0 / u_max
        } else {
            f64::INFINITY
        };
        let viscous = match s.viscous_integration {
            // The central operator acts on compressive modes as 3ν∇² (∇²u + 2∇∇·u).
            ViscousIntegration::Explicit if nu > 0.0 => {
                let stiffer = match s.viscous_operator {
                    ViscousOperator::Laplacian | ViscousOperator::Auto => 1.0,
                    ViscousOperator::Central => 3.0,
                };
                s.viscous_factor * l0 * l0 / (nu * stiffer)
            }
            _ => f64::INFINITY,
        };
        let body = if a_max > 0.0 {
            s.body_factor * (h / a_max).sqrt()
        } else {
            f64::INFINITY
        };
        Self {
            cfl,
            viscous,
            body,
            force: f64::INFINITY,
        }
    }

    /// The smallest limit (time).
    pub fn min(&self) -> f64 {
        self.cfl.min(self.viscous).min(self.body).min(self.force)
    }
}
