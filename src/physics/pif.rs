//! Particle interaction force (Linde; physics.md "Particle interaction force"): a pair force
//! F_i = Σ_j f(r_ij) r_ij/|r_ij|, repulsive where f > 0, with
//! f(r) = S [(r − q)²/p − 1] for r ≤ x2 and 0 beyond, p = (x2 − q)²,
//! q = x2 sqrt(1 + φ)/(1 + sqrt(1 + φ)), so that f(0) = φS, f(q) = −S and f(x2) = 0.

use crate::engine::domain::{Tensor, Vect};
use crate::engine::force::{ForceContext, ForceModel};
use rayon::prelude::*;
use std::f64::consts::PI;

/// The PIF pair law and the particle mass it accelerates.
#[derive(Clone, Copy, Debug)]
pub struct Pif {
    /// S, the attractive peak (force).
    pub strength: f64,
    /// x2, the range (length).
    pub range: f64,
    /// φ, the repulsive/attractive peak ratio (dimensionless).
    pub ratio: f64,
    /// Particle mass ρ0 V (mass).
    pub mass: f64,
}

impl Pif {
    /// q, where the attraction peaks (length).
    pub fn q(&self) -> f64 {
        let s = (1.0 + self.ratio).sqrt();
        self.range * s / (1.0 + s)
    }

    /// x1 = 2q − x2, where f changes sign (length).
    pub fn zero_crossing(&self) -> f64 {
        2.0 * self.q() - self.range
    }

    /// f(r) (force): positive pushes the pair apart.
    pub fn pair_force(&self, r: f64) -> f64 {
        if r > self.range {
            return 0.0;
        }
        let q = self.q();
        let p = (self.range - q).powi(2);
        self.strength * ((r - q).powi(2) / p - 1.0)
    }

    /// Pair potential u(r) = ∫_r^x2 f(s) ds (energy): zero at x2 and beyond, negative where
    /// the pair attracts on balance.
    pub fn potential(&self, r: f64) -> f64 {
        if r >= self.range {
            return 0.0;
        }
        let q = self.q();
        let p = (self.range - q).powi(2);
        let anti = |s: f64| self.strength * ((s - q).powi(3) / (3.0 * p) - s);
        anti(self.range) - anti(r)
    }

    /// Pair stiffness max|f′| = 2S/(x2 − q) (force/length), reached at r = x2.
    pub fn stiffness(&self) -> f64 {
        2.0 * self.strength / (self.range - self.q())
    }
}

impl<const D: usize> ForceModel<D> for Pif {
    fn name(&self) -> &'static str {
        "pif"
    }

    fn add_acceleration(&self, ctx: &ForceContext<'_, D>, acc: &mut [Vect<D>]) {
        let pairs = ctx.pairs;
        let inv_m = 1.0 / self.mass;
        acc.par_iter_mut().enumerate().for_each(|(i, a)| {
            let mut f = Vect::<D>::zeros();
            for k in pairs.range(i) {
                let rij = pairs.rij[k];
                let r = rij.norm();
                if r > 0.0 && r <= self.range {
                    f += rij * (self.pair_force(r) / r);
                }
            }
            *a += f * inv_m;
        });
    }

    /// r_ij ⊗ F_ij = r_ij ⊗ r_ij f(r)/r for a central pair force.
    fn add_virial(&self, ctx: &ForceContext<'_, D>, w: &mut [Tensor<D>]) {
        let pairs = ctx.pairs;
        w.par_iter_mut().enumerate().for_each(|(i, wi)| {
            for k in pairs.range(i) {
                let rij = pairs.rij[k];
                let r = rij.norm();
                if r > 0.0 && r <= self.range {
                    *wi += rij * rij.transpose() * (0.5 * self.pair_force(r) / r);
                }
            }
        });
    }

    /// Every partner within x2 pulling at the peak: S · (partners in a ball of radius x2) / m.
    fn acceleration_bound(&self, density: f64) -> f64 {
        let ball = if D == 2 {
            PI * self.range.powi(2)
        } else {
            4.0 / 3.0 * PI * self.range.powi(3)
        };
        let partners = ball * density / self.mass;
        self.strength * partners / self.mass
    }

    /// Δt ≤ 0.1 · 2π sqrt(m/k) for the pair stiffness k (physics.md).
    fn timestep_limit(&self, _density: f64, _h: f64) -> f64 {
        if self.strength > 0.0 {
            0.1 * 2.0 * PI * (self.mass / self.stiffness()).sqrt()
        } else {
            f64::INFINITY
        }
    }
}

impl Pif {
    /// ∫0^x2 r^k f(r) dr, exactly (f is a quadratic in r on [0, x2]).
    pub fn moment(&self, k: i32) -> f64 {
        let (x, q) = (self.range, self.q());
        let p = (x - q).powi(2);
        let kf = k as f64;
        let quad = x.powi(k + 3) / (kf + 3.0) - 2.0 * q * x.powi(k + 2) / (kf + 2.0)
            + q * q * x.powi(k + 1) / (kf + 1.0);
        self.strength * (quad / p - x.powi(k + 1) / (kf + 1.0))
    }

    /// Virial first guess of the surface tension at number density `n` (1/length^d), sharp
    /// surface (physics.md): −(1/3) n² ∫ r³ f dr in 2D, −(π/8) n² ∫ r⁴ f dr in 3D.
    pub fn virial_sigma(&self, d: usize, n: f64) -> f64 {
        if d == 2 {
            -n * n * self.moment(3) / 3.0
        } else {
            -PI / 8.0 * n * n * self.moment(4)
        }
    }

    /// Virial bulk pressure of the pair force at number density `n` (pressure):
    /// (n²/2d) ∫ r f(r) dV, i.e. (π/2) n² ∫ r² f dr in 2D and (2π/3) n² ∫ r³ f dr in 3D.
    pub fn virial_pressure(&self, d: usize, n: f64) -> f64 {
        if d == 2 {
            PI / 2.0 * n * n * self.moment(2)
        } else {
            2.0 * PI / 3.0 * n * n * self.moment(3)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn potential_is_minus_the_antiderivative_of_the_force() {
        let p = Pif {
            strength: 0.7,
            range: 0.2,
            ratio: 2.0,
            mass: 1.0,
        };
        // u(r) − u(r + δ) = ∫_r^{r+δ} f ≈ δ f(r + δ/2), and u vanishes at and beyond x2.
        let d = 1e-5;
        for k in 1..20 {
            let r = 0.01 * k as f64;
            let du = p.potential(r) - p.potential(r + d);
            assert!((du / d - p.pair_force(r + 0.5 * d)).abs() < 1e-7, "r = {r}");
        }
        assert_eq!(p.potential(0.2), 0.0);
        assert_eq!(p.potential(0.3), 0.0);
    }

    #[test]
    fn moments_match_quadrature() {
        let p = Pif {
            strength: 2.0,
            range: 0.3,
            ratio: 3.0,
            mass: 1.0,
        };
        for k in 0..5 {
            // Composite Simpson on 2000 intervals: exact for the quintic and lower integrands
            // up to round-off.
            let m = 2000;
            let h = p.range / m as f64;
            let g = |r: f64| r.powi(k) * p.pair_force(r);
            let s: f64 = (0..=m)
                .map(|j| {
                    let w = if j == 0 || j == m {
                        1.0
                    } else if j % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    w * g(j as f64 * h)
                })
                .sum::<f64>()
                * h
                / 3.0;
            assert!(
                (p.moment(k) - s).abs() < 1e-12 * s.abs().max(1e-3),
                "k = {k}"
            );
        }
    }
}
