//! The SAOS driving force F_x = A sin(l y) sin(ω t) per unit volume (physics.md, "SAOS").

use crate::engine::domain::Vect;
use crate::engine::force::{ForceContext, ForceModel};
use rayon::prelude::*;

/// Oscillating shear body force along axis 0, modulated along axis 1.
#[derive(Clone, Copy, Debug)]
pub struct OscillatoryShearForce {
    /// A: force per unit volume (pressure/length).
    pub amplitude: f64,
    /// l = 2π/L_y (1/length).
    pub wavenumber: f64,
    /// ω (1/time).
    pub omega: f64,
}

impl<const D: usize> ForceModel<D> for OscillatoryShearForce {
    fn name(&self) -> &'static str {
        "oscillatory_shear"
    }

    fn add_acceleration(&self, ctx: &ForceContext<'_, D>, acc: &mut [Vect<D>]) {
        let s = self.amplitude / ctx.density * (self.omega * ctx.t).sin();
        acc.par_iter_mut()
            .zip(ctx.pos.par_iter())
            .for_each(|(a, r)| a[0] += s * (self.wavenumber * r[1]).sin());
    }

    fn acceleration_bound(&self, density: f64) -> f64 {
        self.amplitude / density
    }
}
