//! Energy-based PISMF: the force that minimises the surface energy E = (γ/2) Σ_k |n_k|², with
//! n_k = h Σ_j V ∇_k W_kj (physics.md, "PISMF"). Akinci's −γ(n_i − n_j) is not the gradient of
//! any energy, and a drop ringing under it gained energy; this one is, by construction.
//!
//! Derivation. n_k depends on x_i through its own pairs (k = i: ∂n_i/∂x_i = hV Σ_j H_ij) and
//! through the pair (k, i) of each neighbour k (∂n_k/∂x_i = −hV H_ki), where H = ∇∇W =
//! W″ r̂r̂ + (W′/r)(I − r̂r̂) is the kernel Hessian, symmetric and even in r. So
//! F_i = −∂E/∂x_i = −γ hV Σ_j H_ij (n_i − n_j): a pair force F_ij = −γ hV H_ij (n_i − n_j),
//! antisymmetric (momentum kept pair by pair), not central.
//!
//! Limit. Σ|n|² over a surface layer of width w goes as 1/w, so E is lowered by diluting the
//! surface (test `the_energy_falls_as_the_surface_layer_spreads`). ISPH keeps only the interior
//! incompressible, so under this force alone a film or a drop sheds its surface layer.

use crate::engine::domain::{Tensor, Vect};
use crate::engine::force::{ForceContext, ForceModel};
use crate::engine::kernel::WendlandC4;
use crate::engine::neighbours::Pairs;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Energy-based PISMF with coefficient γ.
#[derive(Clone, Copy, Debug)]
pub struct PismfEnergy<const D: usize> {
    /// γ (energy): the surface energy is (γ/2) Σ_k |n_k|².
    pub gamma: f64,
    /// Particle mass ρ0 V (mass).
    pub mass: f64,
    /// The kernel, for the a-priori bounds.
    pub kernel: WendlandC4<D>,
    /// Particle volume V (length^d).
    pub volume: f64,
}

/// The kernel Hessian ∇∇W at separation `rij` (1/length^(d+2)).
fn hessian<const D: usize>(kernel: &WendlandC4<D>, rij: &Vect<D>) -> Tensor<D> {
    let r = rij.norm();
    let d1 = kernel.dw_dr_over_r(r);
    if r == 0.0 {
        return Tensor::<D>::identity() * d1;
    }
    let e = rij / r;
    let radial = e * e.transpose();
    radial * kernel.d2w_dr2(r) + (Tensor::<D>::identity() - radial) * d1
}

impl<const D: usize> PismfEnergy<D> {
    /// The model for particles of spacing `l0` and density `density` (mass/length^d) under
    /// kernel `kernel`.
    pub fn new(gamma: f64, kernel: WendlandC4<D>, l0: f64, density: f64) -> Self {
        let volume = l0.powi(D as i32);
        Self {
            gamma,
            mass: density * volume,
            kernel,
            volume,
        }
    }

    /// The surface normals n_k = h Σ_j V ∇_k W_kj (dimensionless) from the Shepard gradients.
    pub fn normals(&self, shepard_gradient: &[Vect<D>]) -> Vec<Vect<D>> {
        shepard_gradient.iter().map(|g| g * self.kernel.h).collect()
    }

    /// The surface energy (γ/2) Σ_k |n_k|² (energy) of the particles with pairs `pairs`.
    pub fn energy(&self, pairs: &Pairs<D>) -> f64 {
        let mut g = Vec::new();
        crate::engine::free_surface::shepard_gradient(pairs, self.volume, &mut g);
        0.5 * self.gamma
            * self
                .normals(&g)
                .iter()
                .map(|n| n.norm_squared())
                .sum::<f64>()
    }

    /// F_ij for each pair of particle i (force).
    fn pair_forces<'a>(
        &'a self,
        pairs: &'a Pairs<D>,
        n: &'a [Vect<D>],
        i: usize,
    ) -> impl Iterator<Item = (usize, Vect<D>)> + 'a {
        let c = -self.gamma * self.kernel.h * self.volume;
        pairs.range(i).map(move |k| {
            let j = pairs.j[k] as usize;
            (k, hessian(&self.kernel, &pairs.rij[k]) * (n[i] - n[j]) * c)
        })
    }

    /// Partners within the support on the lattice: the volume of a d-ball of radius 2h over V.
    fn partners(&self) -> f64 {
        let s = self.kernel.support();
        let ball = if D == 2 {
            PI * s * s
        } else {
            4.0 / 3.0 * PI * s.powi(3)
        };
        ball / self.volume
    }
}

impl<const D: usize> ForceModel<D> for PismfEnergy<D> {
    fn name(&self) -> &'static str {
        "pismf_energy"
    }

    fn add_acceleration(&self, ctx: &ForceContext<'_, D>, acc: &mut [Vect<D>]) {
        let n = self.normals(&ctx.shepard_gradient());
        let pairs = ctx.pairs;
        let inv_m = 1.0 / self.mass;
        acc.par_iter_mut().enumerate().for_each(|(i, a)| {
            let f: Vect<D> = self.pair_forces(pairs, &n, i).map(|(_, f)| f).sum();
            *a += f * inv_m;
        });
    }

    /// r_ij ⊗ F_ij: a pair force, so its virial is its share of the stress.
    fn add_virial(&self, ctx: &ForceContext<'_, D>, w: &mut [Tensor<D>]) {
        let n = self.normals(&ctx.shepard_gradient());
        let pairs = ctx.pairs;
        w.par_iter_mut().enumerate().for_each(|(i, wi)| {
            for (k, f) in self.pair_forces(pairs, &n, i) {
                *wi += pairs.rij[k] * f.transpose() * 0.5;
            }
        });
    }

    /// Derived from an energy: its normal part on the surface layer stays a force.
    fn keeps_surface_normal(&self) -> bool {
        true
    }

    /// |H| ≤ |W′/r|(0) (the largest curvature of the Wendland kernel, at r = 0), |n_i − n_j| ≤ 2:
    /// |a| ≤ 2 γ h V |H|max · partners / m.
    fn acceleration_bound(&self, _density: f64) -> f64 {
        let hmax = self.kernel.dw_dr_over_r(0.0).abs();
        2.0 * self.gamma * self.kernel.h * self.volume * hmax * self.partners() / self.mass
    }

    /// The energy is quadratic in the displacements with stiffness at most
    /// k = γ (hV |H|max)² · partners (moving one particle changes every partner's n by
    /// hV H δ): Δt ≤ 0.1 · 2π sqrt(m/k), as for the PIF pair stiffness.
    fn timestep_limit(&self, _density: f64, _h: f64) -> f64 {
        let hmax = self.kernel.dw_dr_over_r(0.0).abs();
        let k = self.gamma * (self.kernel.h * self.volume * hmax).powi(2) * self.partners();
        if k > 0.0 {
            0.1 * 2.0 * PI * (self.mass / k).sqrt()
        } else {
            f64::INFINITY
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// F = −∂E/∂x: the force on a particle of a jittered slab (free surfaces, so n ≠ 0)
    /// against central differences of the energy as it moves.
    #[test]
    fn force_is_minus_the_gradient_of_the_energy() {
        use crate::engine::domain::PeriodicBox;
        use crate::engine::force::ForceContext;
        use crate::engine::neighbours::build_pairs;
        let l0 = 0.1;
        let domain = PeriodicBox::new(Vect::<2>::new(1.0, 3.0));
        let mut pos = Vec::new();
        for i in 0..10 {
            for j in 0..6 {
                let wobble = 0.07 * ((3 * i + 7 * j) as f64).sin();
                pos.push(Vect::<2>::new(
                    (i as f64 + 0.5 + wobble) * l0,
                    1.0 + (j as f64 + 0.3 * wobble) * l0,
                ));
            }
        }
        let kernel = WendlandC4::<2>::new(1.5 * l0);
        let model = PismfEnergy::<2>::new(0.3, kernel, l0, 1.0);
        let pairs_of = |p: &[Vect<2>]| {
            let mut pairs = Pairs::default();
            build_pairs(&domain, &kernel, 0.0, p, &mut pairs);
            pairs
        };
        let pairs = pairs_of(&pos);
        let vel = vec![Vect::<2>::zeros(); pos.len()];
        let ctx = ForceContext {
            pos: &pos,
            vel: &vel,
            pairs: &pairs,
            volume: model.volume,
            density: 1.0,
            t: 0.0,
            kernel: &kernel,
            l0,
            surface: None,
            shepard_gradient: None,
        };
        let mut acc = vec![Vect::<2>::zeros(); pos.len()];
        model.add_acceleration(&ctx, &mut acc);
        let d = 1e-6;
        for i in [0, 7, 23, 31] {
            for c in 0..2 {
                let moved = |s: f64| {
                    let mut p = pos.clone();
                    p[i][c] += s;
                    model.energy(&pairs_of(&p))
                };
                let force = -(moved(d) - moved(-d)) / (2.0 * d);
                let got = acc[i][c] * model.mass;
                assert!(
                    (got - force).abs() < 1e-5 * force.abs().max(1e-3),
                    "particle {i} axis {c}: {got} against {force}"
                );
            }
        }
    }

    /// H is the Hessian of W(|r|): compare it with central differences of the gradient.
    #[test]
    fn hessian_is_the_derivative_of_the_kernel_gradient() {
        let k = WendlandC4::<3>::new(0.7);
        let grad = |r: &Vect<3>| r * k.dw_dr_over_r(r.norm());
        let r = Vect::<3>::new(0.31, -0.42, 0.2);
        let h = hessian(&k, &r);
        let d = 1e-6;
        for c in 0..3 {
            let mut e = Vect::<3>::zeros();
            e[c] = d;
            let col = (grad(&(r + e)) - grad(&(r - e))) / (2.0 * d);
            for a in 0..3 {
                assert!((h[(a, c)] - col[a]).abs() < 1e-6 * h.amax(), "{a}{c}");
            }
        }
    }

    /// Why this energy cannot hold a free surface by itself: on a lattice slab (6 columns, 12
    /// rows, L0 = 1, h = 1.5 L0, γ = 1) E falls as the outer rows move out, by 36% at a gap of
    /// 1.2 L0 and 48% at 1.5 L0, so nothing in it keeps the surface layer at the bulk density.
    /// ISPH holds only the interior incompressible (the surface rows are Dirichlet), and a film or
    /// drop under this force alone spreads. Reference: an independent brute-force Python sum of
    /// (1/2)|h Σ V ∇W|² with the same Wendland C4 kernel, per unit width.
    #[test]
    fn the_energy_falls_as_the_surface_layer_spreads() {
        use crate::engine::domain::PeriodicBox;
        use crate::engine::neighbours::build_pairs;
        let domain = PeriodicBox::new(Vect::<2>::new(6.0, 40.0));
        let kernel = WendlandC4::<2>::new(1.5);
        let model = PismfEnergy::<2>::new(1.0, kernel, 1.0, 1.0);
        let per_width = |outer_gap: f64| {
            let mut y = vec![10.0];
            for row in 1..12 {
                let gap = if row == 1 || row == 11 {
                    outer_gap
                } else {
                    1.0
                };
                y.push(y[row - 1] + gap);
            }
            let pos: Vec<Vect<2>> = y
                .iter()
                .flat_map(|&y| (0..6).map(move |i| Vect::<2>::new(i as f64 + 0.5, y)))
                .collect();
            let mut pairs = Pairs::default();
            build_pairs(&domain, &kernel, 0.0, &pos, &mut pairs);
            model.energy(&pairs) / 6.0
        };
        let python = [
            (1.0, 0.475795109518292),
            (1.1, 0.37971915885836016),
            (1.2, 0.30679067484243683),
            (1.5, 0.24727430945639942),
        ];
        let mut last = f64::INFINITY;
        for (gap, reference) in python {
            let e = per_width(gap);
            assert!(
                (e / reference - 1.0).abs() < 1e-9,
                "gap {gap}: {e} against {reference}"
            );
            assert!(e < last, "gap {gap}: {e} does not fall below {last}");
            last = e;
        }
    }
}
