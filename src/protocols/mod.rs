//! Experiments: what is driven, what is recorded, when it is done.

pub mod droplet;
pub mod oscillating_droplet;
pub mod saos;
pub mod static_droplet;
pub mod taylor_green;

use crate::config::FluidConfig;
use crate::physics::{pif::Pif, ForceModel};

/// The fluid's PIF force model, if it has one, for particles of spacing `l0` (length).
pub fn pif_force<const D: usize>(fluid: &FluidConfig, l0: f64) -> Option<Box<dyn ForceModel<D>>> {
    fluid.pif.map(|p| {
        Box::new(Pif {
            strength: p.strength,
            range: p.range,
            ratio: p.ratio,
            mass: fluid.density * l0.powi(D as i32),
        }) as Box<dyn ForceModel<D>>
    })
}
