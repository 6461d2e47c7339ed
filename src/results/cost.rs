//! What a run cost: particles, steps, wall time and µs per particle-step, one way for all.

use crate::engine::isph::{Simulation, Timers};
use serde::{Deserialize, Serialize};

/// Wall time per particle per step (µs) of `wall_s` seconds over `particle_steps`; 0 for a
/// run that took no step.
pub fn us_per_particle_step(wall_s: f64, particle_steps: f64) -> f64 {
    if particle_steps > 0.0 {
        1e6 * wall_s / particle_steps
    } else {
        0.0
    }
}

/// The cost of one run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Cost {
    /// Particles.
    pub particles: usize,
    /// Steps taken.
    pub steps: usize,
    /// Wall time (s).
    pub wall_s: f64,
    /// Wall time per particle per step (µs).
    pub us_per_particle_step: f64,
    /// Mean PPE conjugate-gradient iterations per step.
    pub ppe_iterations_mean: f64,
    /// Time per part of the step (s).
    pub timers: Timers,
}

impl Cost {
    /// The cost of `sim` so far, given the wall time `wall_s` (s).
    pub fn of<const D: usize>(sim: &Simulation<D>, wall_s: f64) -> Self {
        Self::new(sim.len(), sim.steps(), wall_s)
            .with_solver(sim.ppe_iterations_total(), sim.timers())
    }

    /// A cost from its counts (particles, steps, wall time in s).
    pub fn new(particles: usize, steps: usize, wall_s: f64) -> Self {
        Self {
            particles,
            steps,
            wall_s,
            us_per_particle_step: us_per_particle_step(wall_s, particles as f64 * steps as f64),
            ppe_iterations_mean: 0.0,
            timers: Timers::default(),
        }
    }

    fn with_solver(mut self, ppe_iterations_total: usize, timers: Timers) -> Self {
        self.ppe_iterations_mean = ppe_iterations_total as f64 / self.steps.max(1) as f64;
        self.timers = timers;
        self
    }

    /// The cost of several runs done one after another as one (steps and wall time add,
    /// particles are the step-weighted mean so particles × steps stays the particle-steps).
    pub fn sum(costs: impl IntoIterator<Item = Cost>) -> Self {
        let (mut ps, mut steps, mut wall, mut iters) = (0.0, 0usize, 0.0, 0.0);
        let mut timers = Timers::default();
        for c in costs {
            ps += c.particles as f64 * c.steps as f64;
            steps += c.steps;
            wall += c.wall_s;
            iters += c.ppe_iterations_mean * c.steps as f64;
            timers = timers.plus(&c.timers);
        }
        let particles = if steps > 0 {
            (ps / steps as f64).round() as usize
        } else {
            0
        };
        let mut c = Self::new(particles, steps, wall);
        c.ppe_iterations_mean = iters / steps.max(1) as f64;
        c.timers = timers;
        c
    }
}

/// What the runs of an experiment cost in total.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CostTotals {
    /// Runs (frequencies, radii, resolutions…).
    pub runs: usize,
    /// Runs that stopped with a diagnostic.
    pub failed: usize,
    /// Particles of the largest run.
    pub particles: usize,
    /// Steps, summed over runs.
    pub steps: usize,
    /// Particle-steps, summed over runs.
    pub particle_steps: f64,
    /// Wall time summed over runs (s); runs in parallel overlap.
    pub wall_s: f64,
    /// Wall time per particle-step (µs).
    pub us_per_particle_step: f64,
}

impl CostTotals {
    /// Totals of runs given as (cost, failed).
    pub fn of<'a>(runs: impl IntoIterator<Item = (&'a Cost, bool)>) -> Self {
        let mut t = Self::default();
        for (c, failed) in runs {
            t.runs += 1;
            t.failed += usize::from(failed);
            t.particles = t.particles.max(c.particles);
            t.steps += c.steps;
            t.particle_steps += c.particles as f64 * c.steps as f64;
            t.wall_s += c.wall_s;
        }
        t.us_per_particle_step = us_per_particle_step(t.wall_s, t.particle_steps);
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summed_costs_keep_the_particle_steps() {
        let a = Cost::new(100, 10, 1.0);
        let b = Cost::new(300, 30, 2.0);
        let s = Cost::sum([a, b]);
        assert_eq!(s.steps, 40);
        assert_eq!(s.particles * s.steps, 100 * 10 + 300 * 30);
        assert!((s.us_per_particle_step - 3e6 / 10_000.0).abs() < 1e-9);
        let t = CostTotals::of([(&a, false), (&b, true)]);
        assert_eq!((t.runs, t.failed, t.particles, t.steps), (2, 1, 300, 40));
        assert_eq!(us_per_particle_step(1.0, 0.0), 0.0);
    }
}
