//! What a protocol reads off a running simulation beyond its state: speeds, kinetic energy and
//! the pair forces' virial (the part of the mechanical stress the PPE pressure does not hold).

use super::Simulation;
use crate::engine::domain::Tensor;
use crate::engine::force::ForceContext;
use rayon::prelude::*;

impl<const D: usize> Simulation<D> {
    /// Largest speed (length/time).
    pub fn u_max(&self) -> f64 {
        self.vel
            .par_iter()
            .map(|u| u.norm())
            .reduce(|| 0.0, f64::max)
    }

    /// Kinetic energy per unit mass summed over particles, Σ ½|u|² V ρ0 (energy).
    pub fn kinetic_energy(&self) -> f64 {
        // In particle order on one thread: rayon's sum splits the work differently from run
        // to run, and the last digit of the energy series moved with it; O(N) once a sample.
        0.5 * self.fluid.density
            * self.volume
            * self.vel.iter().map(|u| u.norm_squared()).sum::<f64>()
    }

    /// Mean pair-force virial pressure (pressure) of the particles `select` picks, from the
    /// last step's pairs: Σ_i ½ Σ_j r_ij·F_ij / (d N V). The PPE pressure of a fluid with pair
    /// forces is only part of its mechanical pressure; this is the rest. 0 with no pair force.
    pub fn virial_pressure(&self, select: impl Fn(usize) -> bool) -> f64 {
        let w = self.virials();
        let (sum, count) = (0..w.len())
            .filter(|&i| select(i))
            .fold((0.0, 0usize), |(s, c), i| (s + w[i].trace(), c + 1));
        if count == 0 {
            return 0.0;
        }
        sum / (D as f64 * count as f64 * self.volume)
    }

    /// Each particle's share of the pair-force virial tensor, ½ Σ_j r_ij ⊗ F_ij (energy),
    /// from the last step's pairs; empty before the first step, zeros with no pair force.
    pub fn virials(&self) -> Vec<Tensor<D>> {
        self.virials_of(|_| true)
    }

    /// The same from the force models whose name `select` picks (a film's σ by force).
    pub fn virials_of(&self, select: impl Fn(&str) -> bool) -> Vec<Tensor<D>> {
        let n = self.len();
        if self.work.pairs.len() != n {
            return Vec::new();
        }
        let ctx = ForceContext {
            pos: &self.pos,
            vel: &self.vel,
            pairs: &self.work.pairs,
            volume: self.volume,
            density: self.fluid.density,
            t: self.t,
            kernel: &self.kernel,
            l0: self.l0,
            surface: self.free_surface.map(|_| self.surface.as_slice()),
            // Before the first step the engine has no Shepard gradients: models compute them.
            shepard_gradient: (self.free_surface.is_some() && self.work.normal.len() == n)
                .then_some(self.work.normal.as_slice()),
        };
        let mut w = vec![Tensor::<D>::zeros(); n];
        for f in self.forces.iter().filter(|f| select(f.name())) {
            f.add_virial(&ctx, &mut w);
        }
        w
    }
}
