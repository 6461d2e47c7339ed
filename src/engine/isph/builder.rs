//! Building a Simulation: the scene's particles, fluid, forces and settings, with the solver's
//! `auto` choices resolved once for the scene it is.

use super::{Fluid, Simulation, Timers, Work};
use crate::engine::domain::{PeriodicBox, Vect};
use crate::engine::force::ForceModel;
use crate::engine::free_surface::FreeSurface;
use crate::engine::kernel::WendlandC4;
use crate::engine::polymer::{OldroydB, PolymerState};
use crate::engine::settings::SolverSettings;

/// Everything a simulation is made of; `build` resolves the solver's `auto` choices for the
/// scene (with or without a free surface) once, so no later call can change them.
#[derive(Debug)]
pub struct SimulationBuilder<const D: usize> {
    domain: PeriodicBox<D>,
    pos: Vec<Vect<D>>,
    vel: Option<Vec<Vect<D>>>,
    l0: f64,
    h: f64,
    fluid: Fluid,
    settings: SolverSettings,
    forces: Vec<Box<dyn ForceModel<D>>>,
    free_surface: Option<FreeSurface>,
    polymer: Option<OldroydB>,
    speed_limit: f64,
}

impl<const D: usize> SimulationBuilder<D> {
    /// Particles at `pos` with spacing `l0` and smoothing length `h` (length) of `fluid` in
    /// `domain`, at rest, default solver settings, no force, no free surface.
    pub fn new(domain: PeriodicBox<D>, pos: Vec<Vect<D>>, l0: f64, h: f64, fluid: Fluid) -> Self {
        Self {
            domain,
            pos,
            vel: None,
            l0,
            h,
            fluid,
            settings: SolverSettings::default(),
            forces: Vec::new(),
            free_surface: None,
            polymer: None,
            speed_limit: f64::INFINITY,
        }
    }

    /// An Oldroyd-B polymer in the solvent (`None`: a Newtonian fluid), at rest (τ = 0).
    pub fn polymer(mut self, p: Option<OldroydB>) -> Self {
        self.polymer = p;
        self
    }

    /// Numerical settings (`auto` choices are resolved by `build`).
    pub fn settings(mut self, s: SolverSettings) -> Self {
        self.settings = s;
        self
    }

    /// The explicit force terms.
    pub fn forces(mut self, f: Vec<Box<dyn ForceModel<D>>>) -> Self {
        self.forces = f;
        self
    }

    /// Initial velocities, one per particle (length/time).
    pub fn velocities(mut self, v: Vec<Vect<D>>) -> Self {
        self.vel = Some(v);
        self
    }

    /// A free surface: Dirichlet PPE rows on surface particles (p = 0 plus any surface
    /// pressure a force model adds), tangential shifting near them.
    pub fn free_surface(mut self, fs: FreeSurface) -> Self {
        self.free_surface = Some(fs);
        self
    }

    /// Speed above which a step is declared runaway (length/time).
    pub fn speed_limit(mut self, u: f64) -> Self {
        self.speed_limit = u;
        self
    }

    /// The simulation; each particle has volume L0^d.
    pub fn build(self) -> Simulation<D> {
        let n = self.pos.len();
        let domain = self.domain;
        let pos: Vec<Vect<D>> = self.pos.iter().map(|r| domain.wrap(r)).collect();
        let vel = match self.vel {
            Some(v) if v.len() == n => v,
            _ => vec![Vect::<D>::zeros(); n],
        };
        Simulation {
            domain,
            kernel: WendlandC4::new(self.h),
            l0: self.l0,
            volume: self.l0.powi(D as i32),
            fluid: self.fluid,
            settings: self.settings.resolved(self.free_surface.is_some()),
            forces: self.forces,
            vel,
            pressure: vec![0.0; n],
            pos,
            t: 0.0,
            steps: 0,
            timers: Timers::default(),
            ppe_iterations_total: 0,
            viscous_iterations_total: 0,
            last_accel_max: 0.0,
            speed_limit: self.speed_limit,
            free_surface: self.free_surface,
            shepard: Vec::new(),
            surface: Vec::new(),
            polymer: self.polymer.map(|m| PolymerState::new(m, n)),
            work: Work::default(),
        }
    }
}
