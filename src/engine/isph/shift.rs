//! Particle shifting after the projection: the shift vectors and the first-order Taylor
//! correction of the velocity carried to the shifted position.

use super::derivatives::{Consistency, Derivatives};
use super::Simulation;
use crate::engine::domain::Vect;
use crate::engine::settings::ShiftSplitting;
use crate::engine::shifting::{shift_vectors, ShiftInput, SurfaceBand};
use nalgebra::SMatrix;
use rayon::prelude::*;

impl<const D: usize> Simulation<D> {
    /// Fill `work.shift` (length) for a step of `dt` (time) and `work.grad_u` (1/time) with ∇u
    /// of `work.ustar` for the remap; zero shifts when shifting is off.
    pub(super) fn shift(&mut self, dt: f64, kernel_correction: bool, quadratic: bool) {
        let n = self.len();
        let w = &mut self.work;
        w.shift.clear();
        w.shift.resize(n, Vect::<D>::zeros());
        w.remap.clear();
        if self.settings.shifting.enabled {
            let input = ShiftInput {
                pairs: &w.pairs,
                volume: self.volume,
                h: self.kernel.h,
                w_l0: self.kernel.w(self.l0),
                dt,
                vel: &w.ustar,
                cfg: &self.settings.shifting,
                surface: self.free_surface.map(|_| SurfaceBand {
                    band: &w.band,
                    normal: &w.normal,
                }),
            };
            shift_vectors(&input, &mut w.shift);
            w.grad_u.resize(n, SMatrix::zeros());
            Derivatives::new(
                Consistency::of(quadratic, kernel_correction),
                &w.pairs,
                self.volume,
                &w.grad_corr,
                &w.psi,
            )
            .velocity_gradient(&w.ustar, &mut w.grad_u);
        }
    }

    /// Carry `work.ustar` (length/time) to the shifted positions by its first-order Taylor
    /// correction ∇u·δr. Called after the positions have moved, so that the trapezoidal
    /// displacement uses the fluid's u^{n+1}: taking the corrected velocity into it moved each
    /// particle a further Δt ∇u·δr/2 that the velocity it carries does not follow, an O(Δt δr)
    /// error a step and so a first-order one in time (step halving of the error fields, 100²,
    /// shifted, incremental: order 1.77 before, 1.96 after).
    pub(super) fn carry_velocity_to_shift(&mut self) {
        if !self.settings.shifting.enabled {
            return;
        }
        let w = &mut self.work;
        // Kept only where the run will end half a shift back.
        if self.settings.shifting.splitting == ShiftSplitting::Strang {
            w.remap
                .par_extend(w.grad_u.par_iter().zip(&w.shift).map(|(g, s)| g * s));
        }
        w.ustar
            .par_iter_mut()
            .zip(&w.grad_u)
            .zip(&w.shift)
            .for_each(|((u, g), s)| *u += g * s);
    }

    /// End the run on the Strang splitting's state: take back half of the last step's shift
    /// (positions by δr/2, velocities by half their correction). Once, after a step that
    /// finished; a no-op without shifting or with `splitting: lie`.
    pub(crate) fn end_half_a_shift_back(&mut self) {
        let w = &mut self.work;
        if w.remap.len() != self.pos.len() {
            return;
        }
        let domain = self.domain;
        self.pos
            .par_iter_mut()
            .zip(&w.shift)
            .for_each(|(r, s)| *r = domain.wrap(&(*r - s * 0.5)));
        self.vel
            .par_iter_mut()
            .zip(&w.remap)
            .for_each(|(u, c)| *u -= c * 0.5);
        w.remap.clear();
    }
}
