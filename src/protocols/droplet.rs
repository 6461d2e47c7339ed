//! What the static and oscillating droplet protocols share: building the drop, choosing the
//! time step, driving the run with snapshots, and the cost record.

use crate::config::droplet::{DropletExperiment, Perturbation, SurfaceTensionConfig};
use crate::engine::domain::{PeriodicBox, Vect};
use crate::engine::isph::{Simulation, Timers};
use crate::output::vtk::Snapshots;
use crate::physics::surface::{Csf, Pismf};
use crate::physics::ForceModel;
use crate::scenes::droplet::{adami_velocity, lattice_drop, mode2_semi_axes};
use serde::Serialize;
use std::f64::consts::PI;
use std::path::Path;

/// What a run cost.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Cost {
    /// Particles.
    pub particles: usize,
    /// Steps taken.
    pub steps: usize,
    /// Wall time (s).
    pub wall_s: f64,
    /// Wall time per particle per step (µs).
    pub us_per_particle_step: f64,
    /// Mean PPE iterations per step.
    pub ppe_iterations_mean: f64,
    /// Time per part of the step (s).
    pub timers: Timers,
}

impl Cost {
    /// The cost of `sim` so far, given the wall time `wall_s` (s).
    pub fn of<const D: usize>(sim: &Simulation<D>, wall_s: f64) -> Self {
        let ps = (sim.len() * sim.steps.max(1)) as f64;
        Self {
            particles: sim.len(),
            steps: sim.steps,
            wall_s,
            us_per_particle_step: 1e6 * wall_s / ps,
            ppe_iterations_mean: sim.ppe_iterations_total as f64 / sim.steps.max(1) as f64,
            timers: sim.timers,
        }
    }
}

/// The force models of the experiment: the surface-tension model (none, CSF or PISMF) and the
/// fluid's PIF, which serves as PISMF's cohesion term (seed eq. 60; K_ij = 1 at uniform density).
pub fn forces<const D: usize>(exp: &DropletExperiment) -> Vec<Box<dyn ForceModel<D>>> {
    let mut forces = surface_forces::<D>(exp);
    forces.extend(super::pif_force::<D>(&exp.fluid, exp.droplet.spacing));
    forces
}

fn surface_forces<const D: usize>(exp: &DropletExperiment) -> Vec<Box<dyn ForceModel<D>>> {
    let support_over_l0 = 2.0 * exp.kernel.h_over_dx;
    // Lattice neighbours inside the support: the volume of a d-ball of radius 2h/L0.
    let neighbours = if D == 2 {
        PI * support_over_l0.powi(2)
    } else {
        4.0 / 3.0 * PI * support_over_l0.powi(3)
    };
    match exp.surface_tension {
        SurfaceTensionConfig::None => Vec::new(),
        SurfaceTensionConfig::Csf { sigma, curvature } => vec![Box::new(Csf::new(
            sigma,
            curvature,
            exp.solver.capillary_factor,
        ))],
        SurfaceTensionConfig::Pismf { gamma } => vec![Box::new(Pismf { gamma, neighbours })],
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
        (true, Perturbation::Ellipse { amplitude }) => mode2_semi_axes::<D>(radius, amplitude),
        _ => Vect::<D>::repeat(radius),
    };
    let pos = lattice_drop(centre, semi_axes, l0);
    let fluid = exp.fluid.fluid();
    let mut sim = Simulation::new(
        domain,
        pos,
        l0,
        exp.kernel.h_over_dx * l0,
        fluid,
        exp.solver.resolved(true),
        forces::<D>(exp),
    )
    .with_free_surface(exp.free_surface);
    if perturbed {
        if let Perturbation::Velocity { v0, r0 } = exp.oscillation.perturbation {
            for (u, r) in sim.vel.iter_mut().zip(&sim.pos) {
                *u = adami_velocity(&(r - centre), v0, r0);
            }
        }
    }
    sim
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
        .forces
        .iter()
        .map(|f| f.acceleration_bound(rho))
        .fold(0.0, f64::max);
    capillary.max((a * radius).sqrt()).max(sim.u_max())
}

/// Centre of mass of the particles (length); the drop sits mid-box, away from the wrap.
pub fn centre<const D: usize>(sim: &Simulation<D>) -> Vect<D> {
    sim.pos.iter().sum::<Vect<D>>() / sim.len() as f64
}

/// Advance `sim` to `duration` (or until `stop` says so), writing snapshots; the time step is the
/// smallest limit, at most `dt_cap`. Returns the diagnostic when the run broke down.
pub fn drive<const D: usize>(
    sim: &mut Simulation<D>,
    duration: f64,
    dt_cap: f64,
    mut snapshots: Option<&mut Snapshots>,
    mut after_step: impl FnMut(&Simulation<D>) -> bool,
) -> Option<String> {
    if let Some(s) = snapshots.as_deref_mut() {
        if let Err(e) = s.write(sim) {
            return Some(format!("writing a snapshot: {e}"));
        }
    }
    while sim.t < duration * (1.0 - 1e-12) {
        let dt = sim
            .settings
            .dt
            .unwrap_or_else(|| sim.limits(0.0).min().min(dt_cap))
            .min(duration - sim.t);
        if let Err(e) = sim.step(dt) {
            return Some(e.to_string());
        }
        if let Some(s) = snapshots.as_deref_mut() {
            if let Err(e) = s.maybe_write(sim) {
                return Some(format!("writing a snapshot: {e}"));
            }
        }
        if after_step(sim) {
            break;
        }
    }
    None
}

/// Snapshot writer for a run, when the experiment asks for one.
pub fn snapshots(
    exp: &DropletExperiment,
    folder: &Path,
    stem: &str,
) -> std::io::Result<Option<Snapshots>> {
    exp.output
        .snapshot_every
        .map(|every| Snapshots::new(&folder.join("snapshots"), stem, every))
        .transpose()
}

/// (x, y, pressure) of every particle, for the particle plots; a 3D drop is cut to the slab
/// |z − z_c| < L0 through its centre.
pub fn particle_view<const D: usize>(sim: &Simulation<D>) -> Vec<(f64, f64, f64)> {
    let c = centre(sim);
    sim.pos
        .iter()
        .zip(&sim.pressure)
        .filter(|(r, _)| D < 3 || (r[2] - c[2]).abs() < sim.l0)
        .map(|(r, &p)| (r[0], r[1], p))
        .collect()
}
