//! Taylor–Green vortex in the unit periodic square (physics.md, "Taylor–Green vortex").

use crate::engine::domain::{PeriodicBox, Vect};
use crate::engine::isph::{Fluid, Simulation, SimulationBuilder};
use crate::engine::settings::SolverSettings;
use crate::scenes::lattice::lattice;
use std::f64::consts::PI;

/// Velocity of the vortex with peak speed `u0` (length/time) at `r` in a box of side `l`, t = 0.
pub fn velocity(r: &Vect<2>, u0: f64, l: f64) -> Vect<2> {
    let k = 2.0 * PI / l;
    Vect::<2>::new(
        -u0 * (k * r[0]).cos() * (k * r[1]).sin(),
        u0 * (k * r[0]).sin() * (k * r[1]).cos(),
    )
}

/// Decay rate b of the velocity, u ∝ e^{bt}, for kinematic viscosity `nu` and box side `l` (1/time).
pub fn decay_rate(nu: f64, l: f64) -> f64 {
    let k = 2.0 * PI / l;
    -2.0 * k * k * nu
}

/// The vortex with U = 1 in the unit box at Reynolds number `re` on an n×n lattice, h = h_over_dx·L0.
pub fn simulation(n: usize, re: f64, h_over_dx: f64, settings: SolverSettings) -> Simulation<2> {
    simulation_offset(n, 0.0, re, h_over_dx, settings)
}

/// The vortex on the n×n lattice moved by `offset` of its spacing along both axes (0 ≤ offset
/// < 1): at 0 an n ≡ 2 (mod 4) lattice has rows on the separatrices x, y = 1/4, 3/4, which the
/// mirror symmetry of the flow and the shift keep there; at ½ the n ≡ 0 lattice has them.
pub fn simulation_offset(
    n: usize,
    offset: f64,
    re: f64,
    h_over_dx: f64,
    settings: SolverSettings,
) -> Simulation<2> {
    let domain = PeriodicBox::new(Vect::<2>::new(1.0, 1.0));
    let (mut pos, l0) = lattice(&domain, [n, n]);
    for r in pos.iter_mut() {
        r.apply(|x| *x = (*x + offset * l0).rem_euclid(1.0));
    }
    let fluid = Fluid {
        density: 1.0,
        viscosity: 1.0 / re,
    };
    let vel = pos.iter().map(|r| velocity(r, 1.0, 1.0)).collect();
    SimulationBuilder::new(domain, pos, l0, h_over_dx * l0, fluid)
        .settings(settings)
        .velocities(vel)
        // The flow only decays: ten times its initial peak speed is a runaway.
        .speed_limit(10.0)
        .build()
}
