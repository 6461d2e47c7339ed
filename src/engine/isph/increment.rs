//! The incremental projection: the PPE solved for the pressure's change over the step.
//!
//! The PPE's matrix is the SPH Laplacian L, while the velocity is corrected by the discrete
//! gradient G and its divergence measured by D; L ≠ D·G. Solving L p = ρ D u*/Δt for the whole
//! pressure leaves D u^{n+1} = (L − D G) p Δt/ρ, an O(Δt) residual every step that makes the
//! step first order in time (README, "Projection sweeps"). The incremental (Goda / van Kan)
//! projection predicts with the old pressure, u* − Δt G p^n/ρ, and solves for the increment
//! δp = p^{n+1} − p^n. Written for p^{n+1} with the predictor's pressure term moved to the
//! right-hand side, that is L p^{n+1} = ρ D u*/Δt + (L − D G) p^n: the same matrix, the same
//! unknown, and a right-hand side corrected by p^n, after which u^{n+1} = u* − Δt G p^{n+1}/ρ
//! as before. The residual becomes D u^{n+1} = (L − D G)(p^{n+1} − p^n) Δt/ρ, set by the
//! pressure's change over the step instead of the pressure, for one solve per step plus a
//! Shepard average, a gradient, a divergence and a product with the matrix. What it leaves is
//! a floor that the sweeps do not reach either, the same at every Δt (tests/projection_sweeps.rs),
//! so the step is second order in time (step halving, tests/taylor_green.rs).
//!
//! D·G does not see the lattice's odd–even modes (a checkerboard's corrected gradient vanishes
//! on a lattice) while L does, so predicting with p^n itself would keep whatever such modes p^n
//! holds, step after step, where the one-solve projection sets them afresh from ∇·u*: measured
//! on Taylor–Green 100², t = 0.25, the L1 pressure error grew to 4.68% (0.41% with one solve)
//! and the L1 velocity error to 0.125% (0.012%). The prediction is therefore the Shepard average
//! of p^n, which damps those modes each step and moves a smooth pressure by O(h² ∇²p), an error
//! that only (L − D G) passes on (a first-order term in Δt, but of size h²: the sharper
//! prediction 2S − S² did not move the step-halving figures, README): 0.41% and 0.013% there,
//! and the time order stays two.

use super::derivatives::{Consistency, Derivatives};
use super::Simulation;
use crate::engine::domain::Vect;
use crate::engine::operators;
use crate::engine::sparse::SymOp;
use rayon::prelude::*;

impl<const D: usize> Simulation<D> {
    /// Add the predicted pressure's defect (D G − L) p̃ (pressure/length²), p̃ the Shepard
    /// average of p^n, to the PPE's right-hand side `work.rhs` (the system is −L p = −ρ D u*/Δt),
    /// with the step's divergence and gradient families and, with the mid-step map, the gradient
    /// the projection will apply.
    pub(super) fn add_pressure_increment_defect(
        &mut self,
        dt: f64,
        divergence: Consistency,
        gradient: Consistency,
        midpoint: bool,
    ) {
        let n = self.len();
        let w = &mut self.work;
        // grad_p, col and x are free here (the projection's gradient and the sweeps overwrite
        // grad_p and col later; x held the viscous solve's columns).
        w.grad_p.resize(n, Vect::<D>::zeros());
        w.col.resize(n, 0.0);
        // The old pressure's Shepard average predicts; see the module comment.
        w.x.resize(n, 0.0);
        operators::shepard_average(&w.pairs, self.kernel.w(0.0), &self.pressure, &mut w.x);
        Derivatives::new(gradient, &w.pairs, self.volume, &w.grad_corr, &w.psi).pressure_gradient(
            self.fluid.density,
            self.settings.pressure_gradient,
            &w.x,
            &mut w.grad_p,
        );
        if midpoint {
            self.midstep_velocity_gradient(gradient);
            self.pressure_at_midstep(dt);
        }
        let w = &mut self.work;
        w.div.resize(n, 0.0);
        Derivatives::new(divergence, &w.pairs, self.volume, &w.grad_corr, &w.psi)
            .divergence(&w.grad_p, &mut w.div);
        let op = SymOp {
            pattern: &w.pattern,
            val: &w.neg_lap,
        };
        // −L p̃.
        op.mul(&w.x, &mut w.col);
        let density = self.fluid.density;
        w.rhs
            .par_iter_mut()
            .zip(&w.col)
            .zip(&w.div)
            .for_each(|((b, neg_lap_p), div_grad_p)| *b += neg_lap_p + density * div_grad_p);
    }
}
