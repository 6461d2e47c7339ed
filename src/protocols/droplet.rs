//! What the static and oscillating droplet protocols share: building the drop, its force
//! models, its speed scale, and the particle views the plots show.

use crate::config::droplet::{DropletExperiment, EllipseStart, Perturbation, SurfaceTensionConfig};
use crate::engine::domain::{PeriodicBox, Vect};
use crate::engine::force::ForceModel;
use crate::engine::isph::{Simulation, SimulationBuilder};
use crate::engine::kernel::WendlandC4;
use crate::physics::surface::{Csf, Pismf, PismfEnergy};
use crate::scenes::droplet::{adami_velocity, lattice_drop, mode2_semi_axes, stretched_drop};
use std::f64::consts::PI;

/// The force models of the experiment: the surface-tension model (none, CSF or PISMF) and the
/// fluid's PIF, which serves as PISMF's cohesion term (seed eq. 60; K_ij = 1 at uniform density).
pub fn forces<const D: usize>(exp: &DropletExperiment) -> Vec<Box<dyn ForceModel<D>>> {
    let mut forces = surface_forces::<D>(
        &exp.surface_tension,
        exp.kernel.h_over_dx,
        exp.droplet.spacing,
        exp.fluid.density,
        exp.solver.capillary_factor,
    );
    forces.extend(super::pif_force::<D>(&exp.fluid, exp.droplet.spacing));
    forces
}

/// The surface-tension model's force (none, CSF, PISMF or its energy form) with kernel h/L0
/// `h_over_dx`, spacing `l0` (length), density (mass/length^d) and the capillary time-step
/// factor.
pub fn surface_forces<const D: usize>(
    model: &SurfaceTensionConfig,
    h_over_dx: f64,
    l0: f64,
    density: f64,
    capillary_factor: f64,
) -> Vec<Box<dyn ForceModel<D>>> {
    let support_over_l0 = 2.0 * h_over_dx;
    // Lattice neighbours inside the support: the volume of a d-ball of radius 2h/L0.
    let neighbours = if D == 2 {
        PI * support_over_l0.powi(2)
    } else {
        4.0 / 3.0 * PI * support_over_l0.powi(3)
    };
    match *model {
        SurfaceTensionConfig::None => Vec::new(),
        SurfaceTensionConfig::Csf { sigma, curvature } => {
            vec![Box::new(Csf::new(sigma, curvature, capillary_factor))]
        }
        SurfaceTensionConfig::Pismf { gamma } => vec![Box::new(Pismf { gamma, neighbours })],
        SurfaceTensionConfig::PismfEnergy { gamma } => vec![Box::new(PismfEnergy::<D>::new(
            gamma,
            WendlandC4::new(h_over_dx * l0),
            l0,
            density,
        ))],
    }
}

/// The angle of the released ellipse's long axis from x (radians; 0 for other perturbations).
pub fn perturbation_angle(exp: &DropletExperiment) -> f64 {
    match exp.oscillation.perturbation {
        Perturbation::Ellipse { angle, .. } => angle.to_radians(),
        Perturbation::Velocity { .. } => 0.0,
    }
}

/// The drop of radius `radius` at rest (or perturbed, when `perturbed`) in the centre of its box.
pub fn build<const D: usize>(
    exp: &DropletExperiment,
    radius: f64,
    perturbed: bool,
) -> Simulation<D> {
    let l = exp.droplet.box_length;
    let l0 = exp.droplet.spacing;
    let domain = PeriodicBox::new(Vect::<D>::repeat(l));
    let centre = Vect::<D>::repeat(0.5 * l);
    let semi_axes = match (perturbed, exp.oscillation.perturbation) {
        (true, Perturbation::Ellipse { amplitude, .. }) => mode2_semi_axes::<D>(radius, amplitude),
        _ => Vect::<D>::repeat(radius),
    };
    let angle = if perturbed {
        perturbation_angle(exp)
    } else {
        0.0
    };
    let packing = exp.droplet.packing;
    let pos = match (perturbed, exp.oscillation.perturbation) {
        (
            true,
            Perturbation::Ellipse {
                start: EllipseStart::Stretched,
                ..
            },
        ) => stretched_drop(centre, radius, semi_axes, angle, l0, packing),
        _ => lattice_drop(centre, semi_axes, angle, l0, packing),
    };
    let mut b = SimulationBuilder::new(
        domain,
        pos.clone(),
        l0,
        exp.kernel.h_over_dx * l0,
        exp.fluid.fluid(),
    )
    .settings(exp.solver.clone())
    .forces(forces::<D>(exp))
    .free_surface(exp.free_surface);
    if perturbed {
        if let Perturbation::Velocity { v0, r0 } = exp.oscillation.perturbation {
            b = b.velocities(
                pos.iter()
                    .map(|r| adami_velocity(&(r - centre), v0, r0))
                    .collect(),
            );
        }
    }
    b.build()
}

/// Velocity scale of the drop (length/time): the capillary speed sqrt(σ/(ρR)), the speed a
/// force bound a reaches over R, and any initial velocity.
pub fn speed_scale<const D: usize>(
    exp: &DropletExperiment,
    sim: &Simulation<D>,
    radius: f64,
) -> f64 {
    let rho = exp.fluid.density;
    let capillary = exp
        .surface_tension
        .expected_sigma()
        .map_or(0.0, |s| (s / (rho * radius)).sqrt());
    let a = sim
        .forces()
        .iter()
        .map(|f| f.acceleration_bound(rho))
        .fold(0.0, f64::max);
    capillary.max((a * radius).sqrt()).max(sim.u_max())
}

/// Centre of mass of the particles (length); the drop sits mid-box, away from the wrap.
pub fn centre<const D: usize>(sim: &Simulation<D>) -> Vect<D> {
    sim.pos().iter().sum::<Vect<D>>() / sim.len() as f64
}

/// (x, y, pressure) of every particle, for the particle plots; a 3D drop is cut to the slab
/// |z − z_c| < L0 through its centre.
pub fn particle_view<const D: usize>(sim: &Simulation<D>) -> Vec<(f64, f64, f64)> {
    let c = centre(sim);
    sim.pos()
        .iter()
        .zip(sim.pressure())
        .filter(|(r, _)| D < 3 || (r[2] - c[2]).abs() < sim.l0())
        .map(|(r, &p)| (r[0], r[1], p))
        .collect()
}
