//! The time-step limits of a simulation's present state: the CFL, viscous and body-force
//! limits of `timestep.rs`, the force models' own, and the fourth-order viscous term's.

use super::super::consistent_laplacian;
use super::super::settings::ViscousIntegration;
use super::super::timestep::TimestepLimits;
use super::Simulation;

impl<const D: usize> Simulation<D> {
    /// Time-step limits now; `u_floor` (length/time) stands in for u_max before the flow starts.
    pub fn limits(&self, u_floor: f64) -> TimestepLimits {
        let a_bound = self
            .forces
            .iter()
            .map(|f| f.acceleration_bound(self.fluid.density))
            .fold(self.last_accel_max, f64::max);
        let mut limits = TimestepLimits::new(
            &self.settings,
            self.l0,
            self.kernel.h,
            self.u_max().max(u_floor),
            self.fluid.viscosity / self.fluid.density,
            a_bound,
        );
        limits.force = self
            .forces
            .iter()
            .map(|f| f.timestep_limit(self.fluid.density, self.kernel.h))
            .fold(f64::INFINITY, f64::min);
        let explicit = self.settings.viscous_integration == ViscousIntegration::Explicit;
        if self.settings.fourth_order_viscous && self.moment_corrected() && explicit {
            // Past this step Crank–Nicolson takes the matrix's −γh² M² implicitly
            // (`predictor.rs`); under Heun, a mode of eigenvalue λ is stable while
            // −νγh² L(L u^n) takes Δt νγh²λ² ≤ 2, and half of that at the checkerboard's
            // λ_max leaves room for a disordered set's larger one.
            let (gamma_h2, lambda) =
                consistent_laplacian::fourth_order_coefficient(&self.kernel, self.l0);
            let nu = self.fluid.viscosity / self.fluid.density;
            limits.viscous = limits.viscous.min(1.0 / (nu * gamma_h2 * lambda * lambda));
        }
        limits
    }
}
