//! Continuum surface force f = σ κ n δ_s for a single fluid with a free surface.
//!
//! Integrated across the interface, the CSF force is the Young–Laplace jump p_in − p_out = σκ.
//! In this ISPH the free-surface particles carry Dirichlet rows of the PPE, and a body force on
//! them cannot be balanced by a pressure gradient: it is measured to throw the outer layer
//! inward at the first step. So the model delivers its integrated form, the jump, as the
//! surface particles' pressure: p_s = σ κ_s with p_out = 0, and the PPE carries it inside.
//! The curvature comes from a quadratic fit to the surface particles (`Csf::fit_curvature`,
//! the default) or from the surface divergence of the unit normal (`Csf::curvature`), and is
//! taken to the fluid's edge half a spacing beyond the surface particles' centres.

use crate::engine::domain::Vect;
use crate::engine::force::{ForceContext, ForceModel};
use nalgebra::{DMatrix, SMatrix};
use rayon::prelude::*;

/// CSF with a prescribed surface tension.
#[derive(Clone, Copy, Debug)]
pub struct Csf {
    /// σ (force/length in 3D, force in 2D).
    pub sigma: f64,
    /// |g| h above which a particle is in the transition band and has a normal (dimensionless).
    pub band_threshold: f64,
    /// c in the capillary limit Δt ≤ c sqrt(ρ h³ / (2π σ)) (dimensionless).
    pub capillary_factor: f64,
    /// How the surface particles' curvature is estimated.
    pub method: CurvatureMethod,
}

/// Curvature estimators for the surface particles (measured on lattice-cut drops in README).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum CurvatureMethod {
    /// Surface divergence of the unit normal (physics.md).
    SurfaceDivergence,
    /// Weighted quadratic height fit to the surface particles within 4h, in the frame of the
    /// normal: a staircase of lattice particles scatters about the fitted arc instead of
    /// biasing it.
    #[default]
    SurfaceFit,
}

impl Csf {
    /// CSF of surface tension `sigma`, curvature by `method`, capillary factor `capillary_factor`.
    pub fn new(sigma: f64, method: CurvatureMethod, capillary_factor: f64) -> Self {
        Self {
            sigma,
            method,
            capillary_factor,
            band_threshold: 0.1,
        }
    }

    /// Curvature (1/length) of every surface particle from a weighted least-squares quadratic
    /// η(s) fitted to the surface particles up to two surface-neighbour hops away (within 4h),
    /// in the frame of the particle's normal: κ = −2 tr(γ) (the sum of principal curvatures
    /// where the fitted slope is small), with weights W(r/2).
    pub fn fit_curvature<const D: usize>(
        &self,
        ctx: &ForceContext<'_, D>,
        surface: &[bool],
    ) -> Vec<Option<f64>> {
        let pairs = ctx.pairs;
        let k = ctx.kernel;
        let g = ctx.shepard_gradient();
        let reach = 2.0 * k.support();
        (0..pairs.len())
            .into_par_iter()
            .map(|i| {
                if !surface[i] || g[i].norm() == 0.0 {
                    return None;
                }
                let n = -g[i].normalize();
                // Tangent basis by Gram–Schmidt against the axes.
                let mut tangents: Vec<Vect<D>> = Vec::with_capacity(D - 1);
                for axis in 0..D {
                    let mut t = Vect::<D>::zeros();
                    t[axis] = 1.0;
                    t -= n * n.dot(&t);
                    for u in &tangents {
                        t -= u * u.dot(&t);
                    }
                    if t.norm() > 1e-6 && tangents.len() < D - 1 {
                        tangents.push(t.normalize());
                    }
                }
                // Surface particles within two hops, as offsets from i.
                let mut offsets: Vec<Vect<D>> = vec![Vect::<D>::zeros()];
                let mut seen: Vec<usize> = vec![i];
                for a in pairs.range(i) {
                    let j = pairs.j[a] as usize;
                    if !surface[j] {
                        continue;
                    }
                    let dj = -pairs.rij[a];
                    if !seen.contains(&j) {
                        seen.push(j);
                        offsets.push(dj);
                    }
                    for b in pairs.range(j) {
                        let m = pairs.j[b] as usize;
                        let dm = dj - pairs.rij[b];
                        if surface[m] && !seen.contains(&m) && dm.norm() < reach {
                            seen.push(m);
                            offsets.push(dm);
                        }
                    }
                }
                // Basis: 1, s_a, s_a s_b (a ≤ b).
                let nq = (D - 1) * D / 2;
                let nb = 1 + (D - 1) + nq;
                if offsets.len() < nb + 2 {
                    return None;
                }
                let mut ata = DMatrix::<f64>::zeros(nb, nb);
                let mut atb = nalgebra::DVector::<f64>::zeros(nb);
                let mut row = vec![0.0; nb];
                for d in &offsets {
                    let wgt = k.w(0.5 * d.norm());
                    let st: Vec<f64> = tangents.iter().map(|t| t.dot(d)).collect();
                    row[0] = 1.0;
                    row[1..D].copy_from_slice(&st);
                    let mut q = D;
                    for a in 0..D - 1 {
                        for b in a..D - 1 {
                            row[q] = st[a] * st[b];
                            q += 1;
                        }
                    }
                    let eta = n.dot(d);
                    for r in 0..nb {
                        atb[r] += wgt * row[r] * eta;
                        for c in 0..nb {
                            ata[(r, c)] += wgt * row[r] * row[c];
                        }
                    }
                }
                let coef = ata.lu().solve(&atb)?;
                // Diagonal quadratic coefficients γ_aa sit at the start of each a-block.
                let mut trace = 0.0;
                let mut q = D;
                for a in 0..D - 1 {
                    trace += coef[q];
                    q += D - 1 - a;
                }
                let slope2: f64 = (0..D - 1).map(|a| coef[1 + a] * coef[1 + a]).sum();
                let kappa = -2.0 * trace / (1.0 + slope2).powf(1.5);
                kappa.is_finite().then_some(kappa)
            })
            .collect()
    }

    /// Curvature κ (1/length, positive for a convex drop) of every band particle by the surface
    /// divergence of the normal; `None` outside the band.
    ///
    /// The normal is n̂ = −g/|g|. The curvature is the surface divergence of n̂ (physics.md,
    /// after Duan et al.): with S = Σ V (n̂_j − n̂_i) ⊗ ∇W and M = Σ V (r_j − r_i) ⊗ ∇W over the
    /// band neighbours, ∇n̂ ≈ S M⁻¹ (exact for a linear normal field on the truncated support),
    /// and κ = tr((I − n̂n̂ᵀ) ∇n̂) keeps only the tangential derivatives; the normal derivative is
    /// not curvature and, across a band two particles thick, mostly noise. A lattice cut to a
    /// circle has a staircase surface whose facets and steps bias this estimate (README); averaging
    /// κ over the band was tried and raised the bias.
    pub fn curvature<const D: usize>(&self, ctx: &ForceContext<'_, D>) -> Vec<Option<f64>> {
        let pairs = ctx.pairs;
        let h = ctx.kernel.h;
        let g = ctx.shepard_gradient();
        let normal: Vec<Option<Vect<D>>> = g
            .iter()
            .map(|gi| (gi.norm() * h > self.band_threshold).then(|| -gi.normalize()))
            .collect();
        (0..pairs.len())
            .into_par_iter()
            .map(|i| {
                let ni = normal[i]?;
                let mut s = SMatrix::<f64, D, D>::zeros();
                let mut m = SMatrix::<f64, D, D>::zeros();
                for a in pairs.range(i) {
                    if let Some(nj) = normal[pairs.j[a] as usize] {
                        s += (nj - ni) * pairs.grad[a].transpose();
                        m -= pairs.rij[a] * pairs.grad[a].transpose();
                    }
                }
                let sm = DMatrix::from_column_slice(D, D, s.as_slice());
                let mm = DMatrix::from_column_slice(D, D, m.as_slice());
                let j = sm * mm.try_inverse()?;
                let p = DMatrix::<f64>::identity(D, D)
                    - DMatrix::from_column_slice(D, 1, ni.as_slice())
                        * DMatrix::from_row_slice(1, D, ni.as_slice());
                let kappa = (p * j).trace();
                kappa.is_finite().then_some(kappa)
            })
            .collect()
    }
}

impl<const D: usize> ForceModel<D> for Csf {
    fn name(&self) -> &'static str {
        "csf"
    }

    fn add_acceleration(&self, _ctx: &ForceContext<'_, D>, _acc: &mut [Vect<D>]) {}

    fn add_surface_pressure(&self, ctx: &ForceContext<'_, D>, p: &mut [f64]) {
        let Some(surface) = ctx.surface else {
            return;
        };
        let k: Vec<Option<f64>> = match self.method {
            CurvatureMethod::SurfaceDivergence => self.curvature(ctx),
            CurvatureMethod::SurfaceFit => self.fit_curvature(ctx, surface),
        };
        // The fluid's edge lies half a particle spacing outside a surface particle's centre;
        // parallel surfaces of a sphere (circle) have κ/(1 + κδ/(d−1)).
        let half = 0.5 * ctx.l0;
        let dm1 = D as f64 - 1.0;
        p.par_iter_mut()
            .zip(surface)
            .zip(&k)
            .for_each(|((p, &s), k)| {
                if let (true, Some(kappa)) = (s, *k) {
                    *p += self.sigma * kappa / (1.0 + kappa * half / dm1);
                }
            });
    }

    fn acceleration_bound(&self, _density: f64) -> f64 {
        0.0
    }

    /// Brackbill et al. (1992): Δt ≤ c sqrt(ρ h³ / (2π σ)).
    fn timestep_limit(&self, density: f64, h: f64) -> f64 {
        if self.sigma > 0.0 {
            self.capillary_factor
                * (density * h.powi(3) / (2.0 * std::f64::consts::PI * self.sigma)).sqrt()
        } else {
            f64::INFINITY
        }
    }
}
