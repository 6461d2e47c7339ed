//! The ISPH projection step (physics.md, "ISPH step"): predictor, PPE, projection, advection,
//! shifting. Which force terms run is decided only by the list the scene hands in.

pub use super::breakdown::Breakdown;
use super::consistent_laplacian;
use super::domain::{PeriodicBox, Vect};
use super::force::ForceModel;
use super::free_surface::{self, FreeSurface};
use super::kernel::WendlandC4;
use super::neighbours::{build_pairs, Pairs};
use super::operators;
use super::polymer::PolymerState;
use super::ppe;
use super::quadratic_gradient;
use super::settings::{
    GradientConsistency, MomentCorrection, ProjectionPositions, SolverSettings, ViscousOperator,
};
use super::sparse::{Pattern, SymOp};
use derivatives::{Consistency, Derivatives};
use nalgebra::SMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

mod builder;
pub(super) mod derivatives;
mod forces;
mod increment;
mod limits;
mod observables;
mod rotational;
mod shift;
mod sweeps;
mod timers;
pub use builder::SimulationBuilder;
pub use timers::Timers;

/// Material constants of a Newtonian fluid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fluid {
    /// Rest density ρ0 (mass/length^d).
    pub density: f64,
    /// Dynamic viscosity μ (pressure·time).
    pub viscosity: f64,
}

/// What one step did.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepReport {
    /// Step size (time).
    pub dt: f64,
    /// PPE CG iterations (the projection sweeps' included).
    pub ppe_iterations: usize,
    /// Viscous CG iterations (implicit viscosity).
    pub viscous_iterations: usize,
    /// Largest speed after the step (length/time).
    pub u_max: f64,
    /// Largest particle displacement in the step (length).
    pub max_displacement: f64,
    /// Particles flagged as free surface (0 without a free surface).
    pub surface_particles: usize,
}

/// A particle system advanced by ISPH in a periodic box, optionally with a free surface. Built
/// by `SimulationBuilder`, which resolves the `auto` solver settings once it knows the scene.
#[derive(Debug)]
pub struct Simulation<const D: usize> {
    pub(super) domain: PeriodicBox<D>,
    pub(super) kernel: WendlandC4<D>,
    /// Initial particle spacing L0 (length).
    pub(super) l0: f64,
    /// Particle volume V = L0^d (length^d).
    pub(super) volume: f64,
    pub(super) fluid: Fluid,
    /// Settings with every `auto` resolved for this scene.
    pub(super) settings: SolverSettings,
    pub(super) forces: Vec<Box<dyn ForceModel<D>>>,
    pub(super) pos: Vec<Vect<D>>,
    pub(super) vel: Vec<Vect<D>>,
    /// Pressure (pressure units); mean zero in a periodic box.
    pub(super) pressure: Vec<f64>,
    pub(super) t: f64,
    pub(super) steps: usize,
    pub(super) timers: Timers,
    pub(super) ppe_iterations_total: usize,
    pub(super) viscous_iterations_total: usize,
    /// Largest force-model acceleration of the last step (length/time²).
    pub(super) last_accel_max: f64,
    /// Speed above which the run is declared runaway (length/time).
    pub(super) speed_limit: f64,
    pub(super) free_surface: Option<FreeSurface>,
    /// Shepard sums of the last step (free-surface scenes only).
    pub(super) shepard: Vec<f64>,
    /// Free-surface flags of the last step (free-surface scenes only).
    pub(super) surface: Vec<bool>,
    /// The polymer stress, in fluids that have a polymer.
    pub(super) polymer: Option<PolymerState<D>>,
    pub(super) work: Work<D>,
}

/// Buffers reused from step to step (the predictor in `predictor.rs` shares them).
#[derive(Debug, Default)]
pub(super) struct Work<const D: usize> {
    pub(super) pairs: Pairs<D>,
    pub(super) pattern: Pattern,
    pub(super) corr: Vec<f64>,
    pub(super) neg_lap: Vec<f64>,
    pub(super) sys: Vec<f64>,
    pub(super) acc: Vec<Vect<D>>,
    pub(super) ustar: Vec<Vect<D>>,
    pub(super) div: Vec<f64>,
    pub(super) rhs: Vec<f64>,
    pub(super) x: Vec<f64>,
    pub(super) col: Vec<f64>,
    pub(super) grad_p: Vec<Vect<D>>,
    pub(super) shift: Vec<Vect<D>>,
    /// The last step's Taylor correction of the velocity to the shifted positions, kept with
    /// `splitting: strang` only (empty otherwise, and once the run has ended on that state).
    pub(super) remap: Vec<Vect<D>>,
    pub(super) grad_u: Vec<SMatrix<f64, D, D>>,
    pub(super) grad_corr: Vec<SMatrix<f64, D, D>>,
    /// Quadratic-consistent pair gradient weights ψ_ij (with `gradient_consistency: quadratic`).
    pub(super) psi: Vec<Vect<D>>,
    pub(super) lap_tensor: Vec<SMatrix<f64, D, D>>,
    pub(super) band: Vec<bool>,
    pub(super) normal: Vec<Vect<D>>,
    pub(super) p_surface: Vec<f64>,
    pub(super) ppe: ppe::PpeWorkspace,
}

impl<const D: usize> Simulation<D> {
    /// Positions (length).
    pub fn pos(&self) -> &[Vect<D>] {
        &self.pos
    }

    /// Velocities (length/time).
    pub fn vel(&self) -> &[Vect<D>] {
        &self.vel
    }

    /// Pressure (pressure units).
    pub fn pressure(&self) -> &[f64] {
        &self.pressure
    }

    /// Time (time).
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Initial particle spacing L0 (length).
    pub fn l0(&self) -> f64 {
        self.l0
    }

    /// The kernel (carries h).
    pub fn kernel(&self) -> &WendlandC4<D> {
        &self.kernel
    }

    /// Particle volume V = L0^d (length^d).
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// The fluid.
    pub fn fluid(&self) -> Fluid {
        self.fluid
    }

    /// The solver settings as resolved for this scene.
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }

    /// The explicit force terms.
    pub fn forces(&self) -> &[Box<dyn ForceModel<D>>] {
        &self.forces
    }

    /// The periodic box.
    pub fn domain(&self) -> &PeriodicBox<D> {
        &self.domain
    }

    /// Whether the scene has a free surface.
    pub fn has_free_surface(&self) -> bool {
        self.free_surface.is_some()
    }

    /// Free-surface flags of the last step (empty without a free surface or before a step).
    pub fn surface(&self) -> &[bool] {
        &self.surface
    }

    /// Shepard sums of the last step (free-surface scenes only; dimensionless).
    pub fn shepard(&self) -> &[f64] {
        &self.shepard
    }

    /// Time spent per part of the step so far (s).
    pub fn timers(&self) -> Timers {
        self.timers
    }

    /// Forget the time spent so far (a benchmark's warm-up).
    pub fn reset_timers(&mut self) {
        self.timers = Timers::default();
    }

    /// PPE iterations summed over all steps.
    pub fn ppe_iterations_total(&self) -> usize {
        self.ppe_iterations_total
    }

    /// The preconditioner the last PPE solve used (`auto` resolved), if one has run.
    pub fn ppe_preconditioner(&self) -> Option<super::linear_solve::Preconditioner> {
        self.work.ppe.in_use()
    }

    /// Viscous CG iterations summed over all steps so far.
    pub fn viscous_iterations_total(&self) -> usize {
        self.viscous_iterations_total
    }

    /// The polymer stress τ of every particle (pressure), in a fluid that has a polymer.
    pub fn polymer_stress(&self) -> Option<&[SMatrix<f64, D, D>]> {
        self.polymer.as_ref().map(|p| p.tau.as_slice())
    }

    /// Set the speed above which a step is declared runaway (length/time).
    pub fn set_speed_limit(&mut self, u: f64) {
        self.speed_limit = u;
    }

    /// Shepard sums and surface flags at the current pair list.
    fn update_surface(&mut self) {
        let Some(fs) = self.free_surface else {
            return;
        };
        let w = &mut self.work;
        self.shepard.resize(self.pos.len(), 0.0);
        operators::shepard(&w.pairs, self.volume, self.kernel.w(0.0), &mut self.shepard);
        free_surface::detect(
            &self.shepard,
            fs.threshold,
            fs.hysteresis,
            &mut self.surface,
        );
        free_surface::near_surface(&w.pairs, &self.surface, &mut w.band);
        free_surface::shepard_gradient(&w.pairs, self.volume, &mut w.normal);
        if fs.corrected_gradient {
            operators::gradient_correction(&w.pairs, self.volume, &mut w.grad_corr);
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True for an empty system.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Neighbour pairs of the last step (empty before the first).
    pub fn pairs(&self) -> &Pairs<D> {
        &self.work.pairs
    }

    /// Rebuild the pair list at the current positions (done by `step`; public for diagnostics).
    pub fn update_pairs(&mut self) {
        let eta2 = self.settings.eta2_over_h2 * self.kernel.h * self.kernel.h;
        build_pairs(
            &self.domain,
            &self.kernel,
            eta2,
            &self.pos,
            &mut self.work.pairs,
        );
        self.work.pattern.rebuild(&self.work.pairs);
    }

    /// Advance by `dt` (time).
    pub fn step(&mut self, dt: f64) -> Result<StepReport, Breakdown> {
        let n = self.len();
        let clock = Instant::now();
        let positions = self.settings.projection_positions;
        let advected = positions != ProjectionPositions::Start;
        if advected {
            let domain = self.domain;
            self.pos
                .par_iter_mut()
                .zip(&self.vel)
                .for_each(|(r, u)| *r = domain.wrap(&(*r + u * dt)));
        }
        self.update_pairs();
        self.update_surface();
        let t_nb = clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        let moments = self.moment_corrected();
        let quadratic = self.quadratic_gradient();
        let w = &mut self.work;
        // The kernel-gradient correction where a periodic scene's operators or its polymer
        // need it (a free surface's is made with its flags).
        let surface_made_it = self.free_surface.is_some_and(|fs| fs.corrected_gradient);
        let kernel_correction = self.settings.kernel_correction;
        if (kernel_correction || moments || self.polymer.is_some()) && !surface_made_it {
            operators::gradient_correction(&w.pairs, self.volume, &mut w.grad_corr);
        }
        if quadratic {
            quadratic_gradient::quadratic_weights(
                &w.pairs,
                self.volume,
                self.kernel.h,
                &w.grad_corr,
                &mut w.psi,
            );
        }
        w.corr.resize(n, 1.0);
        // The moment correction's target operator is renormalised even where the matrix is not.
        if self.settings.laplacian_correction || moments {
            operators::laplacian_correction(&w.pairs, self.volume, &mut w.corr);
        }
        if moments {
            consistent_laplacian::laplacian_tensor(
                &w.pairs,
                self.volume,
                &w.corr,
                &mut w.lap_tensor,
            );
        }
        let corr = self
            .settings
            .laplacian_correction
            .then_some(w.corr.as_slice());
        operators::neg_laplacian_values(&w.pairs, &w.pattern, self.volume, corr, &mut w.neg_lap);
        let mut t_asm = clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        self.explicit_forces(dt);
        let w = &mut self.work;

        // The polymer's explicit force joins the others; its implicit part joins the viscosity.
        let nu = match &mut self.polymer {
            Some(p) => {
                let density = self.fluid.density;
                p.begin(
                    &w.pairs,
                    self.volume,
                    &w.grad_corr,
                    &self.vel,
                    (dt, density),
                    &mut w.acc,
                );
                (self.fluid.viscosity + p.model.implicit_viscosity(dt)) / density
            }
            None => self.fluid.viscosity / self.fluid.density,
        };
        let viscous_clock = Instant::now();
        let viscous_iterations = self.predict(dt, nu)?;
        let t_viscous = viscous_clock.elapsed().as_secs_f64();
        self.viscous_iterations_total += viscous_iterations;
        let t_predict = clock.elapsed().as_secs_f64() - t_viscous;

        let clock = Instant::now();
        let w = &mut self.work;
        w.div.resize(n, 0.0);
        Derivatives::new(
            Consistency::of(quadratic, kernel_correction),
            &w.pairs,
            self.volume,
            &w.grad_corr,
            &w.psi,
        )
        .divergence(&w.ustar, &mut w.div);
        // −∇²p = −ρ ∇·u*/Δt.
        let scale = -self.fluid.density / dt;
        w.rhs.clear();
        w.rhs.extend(w.div.iter().map(|d| d * scale));
        // The projection's gradient is corrected wherever the free surface made the matrices.
        let projection = Consistency::of(quadratic, kernel_correction || surface_made_it);
        let divergence = Consistency::of(quadratic, kernel_correction);
        if self.settings.incremental_projection {
            let midpoint = positions == ProjectionPositions::Midpoint;
            self.add_pressure_increment_defect(dt, divergence, projection, midpoint);
        }
        t_asm += clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        let w = &mut self.work;
        let op = SymOp {
            pattern: &w.pattern,
            val: &w.neg_lap,
        };
        let surface = self.free_surface.map(|_| ppe::Dirichlet {
            fixed: &self.surface,
            values: &w.p_surface,
        });
        let solved = ppe::solve(
            op,
            &mut w.rhs,
            surface,
            &mut self.pressure,
            &mut w.ppe,
            &self.settings,
        );
        let stats = solved.map_err(|e| Breakdown::SolveFailed {
            which: "PPE",
            step: self.steps,
            t: self.t,
            reason: e.reason,
        })?;
        let mut ppe_iterations = stats.iterations;
        if self.settings.projection_sweeps > 0 {
            ppe_iterations += self.projection_sweeps(dt, divergence, projection)?;
        }
        let t_solve = clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        let w = &mut self.work;
        w.grad_p.resize(n, Vect::<D>::zeros());
        Derivatives::new(projection, &w.pairs, self.volume, &w.grad_corr, &w.psi)
            .pressure_gradient(
                self.fluid.density,
                self.settings.pressure_gradient,
                &self.pressure,
                &mut w.grad_p,
            );
        if positions == ProjectionPositions::Midpoint {
            // The incremental projection's defect already took ∇u^n on these pairs.
            if !self.settings.incremental_projection {
                self.midstep_velocity_gradient(projection);
            }
            self.pressure_at_midstep(dt);
        }
        let w = &mut self.work;
        // u^{n+1} = u* − Δt ∇p/ρ, kept in ustar.
        w.ustar
            .par_iter_mut()
            .zip(&w.grad_p)
            .for_each(|(u, g)| *u -= g * dt);
        if let Some(p) = &mut self.polymer {
            p.end(&w.pairs, self.volume, &w.grad_corr, &w.ustar, dt);
        }
        if self.settings.rotational_pressure {
            self.rotate_pressure(dt, nu);
        }

        self.shift(dt, kernel_correction, quadratic);
        let w = &self.work;
        let domain = self.domain;
        let max_disp = self
            .pos
            .par_iter_mut()
            .zip(&self.vel)
            .zip(&w.ustar)
            .zip(&w.shift)
            .map(|(((r, u0), u1), s)| {
                // The step's displacement from x^n; advected particles have moved Δt u^n of it.
                let d = (u0 + u1) * (0.5 * dt) + s;
                let left = if advected { d - u0 * dt } else { d };
                *r = domain.wrap(&(*r + left));
                d.norm()
            })
            .reduce(|| 0.0, f64::max);
        self.carry_velocity_to_shift();
        std::mem::swap(&mut self.vel, &mut self.work.ustar);
        self.t += dt;
        self.steps += 1;
        self.ppe_iterations_total += ppe_iterations;
        let u_max = self.u_max();
        let t_rest = clock.elapsed().as_secs_f64();

        self.timers.neighbours += t_nb;
        self.timers.ppe_assembly += t_asm;
        self.timers.ppe_solve += t_solve;
        self.timers.predictor += t_viscous;
        self.timers.rest += t_rest + t_predict;
        self.check(dt, u_max, max_disp)?;
        Ok(StepReport {
            dt,
            ppe_iterations,
            viscous_iterations,
            u_max,
            max_displacement: max_disp,
            surface_particles: self.surface.iter().filter(|&&s| s).count(),
        })
    }

    /// ∇u^n on the configuration x* = x^n + Δt u^n the pairs describe, into `work.grad_u`
    /// (free from the predictor to the shifting), for `pressure_at_midstep`.
    fn midstep_velocity_gradient(&mut self, consistency: Consistency) {
        let n = self.len();
        let w = &mut self.work;
        w.grad_u.resize(n, SMatrix::zeros());
        Derivatives::new(consistency, &w.pairs, self.volume, &w.grad_corr, &w.psi)
            .velocity_gradient(&self.vel, &mut w.grad_u);
    }

    /// Map `work.grad_p`, the pressure gradient on the configuration x* = x^n + Δt u^n the
    /// pairs describe, to the mid-step one X = x* − Δt u^n/2: ∇_X p = (∂x*/∂X)ᵀ ∇p =
    /// (I + Δt/2 ∇u^n)ᵀ ∇p to O(Δt²), with the ∇u^n of `midstep_velocity_gradient`.
    fn pressure_at_midstep(&mut self, dt: f64) {
        let w = &mut self.work;
        let half = 0.5 * dt;
        w.grad_p
            .par_iter_mut()
            .zip(&w.grad_u)
            .for_each(|(g, gu)| *g += gu.transpose() * *g * half);
    }

    /// Whether the corrected operators are the quadratic fit's (asked for, with the kernel
    /// correction validation requires).
    pub(super) fn quadratic_gradient(&self) -> bool {
        self.settings.kernel_correction
            && self.settings.gradient_consistency == GradientConsistency::Quadratic
    }

    /// Whether the viscous term takes the consistent Laplacian's deferred correction: asked
    /// for (validation refuses it with the central form) and there is a viscosity.
    pub(super) fn moment_corrected(&self) -> bool {
        self.settings.moment_correction == MomentCorrection::Viscous
            && self.settings.viscous_operator == ViscousOperator::Laplacian
            && (self.fluid.viscosity > 0.0 || self.polymer.is_some())
    }

    fn check(&self, dt: f64, u_max: f64, max_disp: f64) -> Result<(), Breakdown> {
        let bad = |field| Breakdown::NonFinite {
            field,
            step: self.steps,
            t: self.t,
        };
        if !u_max.is_finite() {
            return Err(bad("velocity"));
        }
        if !max_disp.is_finite() {
            return Err(bad("position"));
        }
        if self.pressure.iter().any(|p| !p.is_finite()) {
            return Err(bad("pressure"));
        }
        if u_max > self.speed_limit {
            return Err(Breakdown::RunawaySpeed {
                step: self.steps,
                t: self.t,
                u_max,
                limit: self.speed_limit,
            });
        }
        if max_disp > self.kernel.h {
            return Err(Breakdown::Runaway {
                step: self.steps,
                t: self.t,
                displacement: max_disp,
                h: self.kernel.h,
                dt,
            });
        }
        Ok(())
    }
}
