//! Taylor–Green vortex in the unit periodic square (physics.md, "Taylor–Green vortex").

use crate::engine::domain::Vect;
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
