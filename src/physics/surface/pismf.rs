//! Particle interaction surface minimisation force (Akinci et al. 2013; seed eqs. 58–61).
//!
//! n_i = h Σ_j V ∇_i W_ij is dimensionless, O(1) at the surface, ~0 inside, and points into the
//! fluid (physics.md's sign, also that of SPlisHSPlasH's Akinci model). Each neighbour pair
//! exerts F_ij = −γ m_i (n_i − n_j): antisymmetric, so momentum is kept. It pushes the surface
//! layer out and pulls the layer below in; that normal repulsion across the surface is what
//! makes the tangential pressure of the layer lower than the normal one, i.e. a positive
//! tension. (An earlier version used the outward normal: the same force with the opposite
//! sign, whose flat-surface tension is negative. Measured: its drops broke up into fingers by
//! t ≈ 0.2 at γ = 10; with this sign they run their 0.3 s up to γ = 300, shedding a few surface
//! particles without a cohesion force.) With uniform density K_ij = 2ρ0/(ρ_i + ρ_j) = 1. γ is a coefficient: the surface tension it produces is measured
//! by the droplet protocols.

use crate::engine::domain::{Tensor, Vect};
use crate::engine::force::{ForceContext, ForceModel};
use rayon::prelude::*;

/// PISMF surface term with coefficient γ.
#[derive(Clone, Copy, Debug)]
pub struct Pismf {
    /// γ (1/time²: force per unit mass per unit of normal difference).
    pub gamma: f64,
    /// Typical neighbour count, for the a-priori acceleration bound (dimensionless).
    pub neighbours: f64,
}

impl<const D: usize> ForceModel<D> for Pismf {
    fn name(&self) -> &'static str {
        "pismf"
    }

    fn add_acceleration(&self, ctx: &ForceContext<'_, D>, acc: &mut [Vect<D>]) {
        let pairs = ctx.pairs;
        let g = ctx.shepard_gradient();
        let h = ctx.kernel.h;
        acc.par_iter_mut().enumerate().for_each(|(i, a)| {
            let ni = g[i] * h;
            let mut f = Vect::<D>::zeros();
            for k in pairs.range(i) {
                f -= ni - g[pairs.j[k] as usize] * h;
            }
            *a += f * self.gamma;
        });
    }

    /// r_ij ⊗ F_ij with F_ij = −γ m (n_i − n_j): the pair is not central (the tensor is not
    /// symmetric), but it is a pair force, so its virial is the pair's share of the stress.
    fn add_virial(&self, ctx: &ForceContext<'_, D>, w: &mut [Tensor<D>]) {
        let pairs = ctx.pairs;
        let g = ctx.shepard_gradient();
        let (h, m) = (ctx.kernel.h, ctx.density * ctx.volume);
        w.par_iter_mut().enumerate().for_each(|(i, wi)| {
            for k in pairs.range(i) {
                let f = (g[i] - g[pairs.j[k] as usize]) * (-self.gamma * m * h);
                *wi += pairs.rij[k] * f.transpose() * 0.5;
            }
        });
    }

    /// |n| ≲ 1 at a surface, so |a| ≤ γ · (neighbour count).
    fn acceleration_bound(&self, _density: f64) -> f64 {
        self.gamma * self.neighbours
    }
}
