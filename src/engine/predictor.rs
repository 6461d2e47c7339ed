//! The predictor of the projection step: u* = u^n + Δt (ν∇²u + a), with the viscous term
//! integrated by Crank–Nicolson or Heun and discretised by the Laplacian or the central form.

use super::breakdown::Breakdown;
use super::consistent_laplacian;
use super::domain::Vect;
use super::isph::derivatives::{Consistency, Derivatives};
use super::isph::Simulation;
use super::linear_solve::{self, SolveStats, Tolerance};
use super::operators;
use super::settings::{ViscousIntegration, ViscousOperator};
use super::sparse::SymOp;
use nalgebra::SMatrix;
use rayon::prelude::*;

impl<const D: usize> Simulation<D> {
    /// Predictor u* = u^n + Δt (ν∇²u + a) with kinematic viscosity `nu` (length²/time; the
    /// fluid's, plus a polymer's implicit part), second order in time; returns viscous CG
    /// iterations.
    pub(super) fn predict(&mut self, dt: f64, nu: f64) -> Result<usize, Breakdown> {
        let n = self.len();
        let moments = self.moment_corrected();
        let quadratic = self.quadratic_gradient();
        let w = &mut self.work;
        let op = SymOp {
            pattern: &w.pattern,
            val: &w.neg_lap,
        };
        w.ustar.clear();
        if n == 0 {
            return Ok(0);
        }
        if nu == 0.0 {
            w.ustar
                .extend(self.vel.iter().zip(&w.acc).map(|(u, a)| u + a * dt));
            return Ok(0);
        }
        if self.settings.viscous_operator == ViscousOperator::Central {
            // Heun with the central operator L (validation refuses it with Crank–Nicolson):
            // ũ = u^n + Δt (νL u^n + a), u* = u^n + Δt (ν(L u^n + L ũ)/2 + a). grad_p and shift
            // are free until after the PPE: they hold L u^n and L ũ, and ustar holds ũ first.
            let (l1, l2) = (&mut w.grad_p, &mut w.shift);
            l1.resize(n, Vect::<D>::zeros());
            l2.resize(n, Vect::<D>::zeros());
            operators::central_viscous(&w.pairs, self.volume, &self.vel, l1);
            w.ustar
                .extend((0..n).map(|i| self.vel[i] + (l1[i] * nu + w.acc[i]) * dt));
            operators::central_viscous(&w.pairs, self.volume, &w.ustar, l2);
            for (i, u) in w.ustar.iter_mut().enumerate() {
                *u = self.vel[i] + ((l1[i] + l2[i]) * (0.5 * nu) + w.acc[i]) * dt;
            }
            return Ok(0);
        }
        let implicit = self.settings.viscous_integration != ViscousIntegration::Explicit;
        // With the fourth-order correction under Crank–Nicolson: γh² and M² u^n.
        let mut fourth: Option<(f64, Vec<Vect<D>>)> = None;
        if moments {
            // Deferred correction: the corrected Laplacian's difference from the matrix, taken
            // at u^n, joins the explicit acceleration (grad_u and grad_p are free until the
            // projection).
            w.grad_u.resize(n, SMatrix::zeros());
            w.grad_p.resize(n, Vect::<D>::zeros());
            // The moments need the corrections built, so the raw sums are not a choice here.
            let derivatives = Derivatives::new(
                Consistency::of(quadratic, true),
                &w.pairs,
                self.volume,
                &w.grad_corr,
                &w.psi,
            );
            let corr = self
                .settings
                .laplacian_correction
                .then_some(w.corr.as_slice());
            // δ(f), the consistent Laplacian's difference from the matrix, through f's
            // corrected gradient (left in `grad`).
            let defect_of =
                |f: &[Vect<D>], grad: &mut [SMatrix<f64, D, D>], out: &mut [Vect<D>]| {
                    derivatives.velocity_gradient(f, grad);
                    consistent_laplacian::laplacian_moment_defect(
                        &w.pairs,
                        self.volume,
                        &w.lap_tensor,
                        corr,
                        grad,
                        f,
                        out,
                    );
                };
            defect_of(&self.vel, &mut w.grad_u, &mut w.grad_p);
            w.acc
                .iter_mut()
                .zip(&w.grad_p)
                .for_each(|(a, d)| *a += d * nu);
            if self.settings.fourth_order_viscous {
                let (gamma_h2, _) =
                    consistent_laplacian::fourth_order_coefficient(&self.kernel, self.l0);
                // L u^n = δ − M u^n (δ in grad_p), then L(L u^n) the same way.
                let corrected = |f: &[Vect<D>], defect: &[Vect<D>]| -> Vec<Vect<D>> {
                    let mut out = defect.to_vec();
                    for (o, m) in out.iter_mut().zip(matrix_times(&op, f)) {
                        *o -= m;
                    }
                    out
                };
                let lap_u = corrected(&self.vel, &w.grad_p);
                let mut defect = vec![Vect::<D>::zeros(); n];
                defect_of(&lap_u, &mut w.grad_u, &mut defect);
                let mut lap2 = corrected(&lap_u, &defect);
                // Under Crank–Nicolson, −γh² M² (M the symmetric matrix) joins −M in the
                // solve: no step limit, and the term centred in time. Explicit, it would need
                // Δt νγh²λ_max² ≤ 1 (2.5× the steps of the bundled sweep at ω = 1) and, taken
                // at t^n, shift G′ (+0.024 → +0.036% of μω on a 32² sweep at ω = 20; README,
                // "Fourth-order viscous Laplacian"). Only the arrangement's part,
                // L² − M² = −(Mδ + δM) + δ², which vanishes on a lattice, stays explicit.
                if implicit {
                    let m2 = matrix_times(&op, &matrix_times(&op, &self.vel));
                    lap2.iter_mut().zip(&m2).for_each(|(l, m)| *l -= m);
                    fourth = Some((gamma_h2, m2));
                }
                w.acc
                    .iter_mut()
                    .zip(&lap2)
                    .for_each(|(a, l)| *a -= l * (nu * gamma_h2));
            }
        }
        // −∇²u^n, column-major n×D in w.rhs: every component in one pass over the matrix
        // (w.x holds u^n's columns until the solve's initial guess replaces them).
        w.x.resize(n * D, 0.0);
        w.rhs.resize(n * D, 0.0);
        w.x.par_chunks_mut(n).enumerate().for_each(|(c, x)| {
            x.iter_mut().zip(&self.vel).for_each(|(x, u)| *x = u[c]);
        });
        {
            let u: [&[f64]; D] = std::array::from_fn(|c| &w.x[c * n..(c + 1) * n]);
            let mut out = w.rhs.chunks_mut(n);
            let lap: [&mut [f64]; D] =
                std::array::from_fn(|_| out.next().expect("one column per component"));
            op.mul_cols(u, lap);
        }
        match self.settings.viscous_integration {
            ViscousIntegration::Explicit => {
                // Heun: a1 = ν∇²u^n + a, ũ = u^n + Δt a1, u* = u^n + Δt (a1 + ν∇²ũ + a)/2.
                // w.x is free until the PPE: it holds −∇²ũ.
                w.col.resize(n, 0.0);
                let lap_tilde = &mut w.x;
                for c in 0..D {
                    for i in 0..n {
                        w.col[i] = self.vel[i][c] + dt * (-nu * w.rhs[c * n + i] + w.acc[i][c]);
                    }
                    op.mul(&w.col, &mut lap_tilde[c * n..(c + 1) * n]);
                }
                w.ustar.extend((0..n).map(|i| {
                    let mut u = self.vel[i];
                    for c in 0..D {
                        let a1 = -nu * w.rhs[c * n + i] + w.acc[i][c];
                        let a2 = -nu * lap_tilde[c * n + i] + w.acc[i][c];
                        u[c] += 0.5 * dt * (a1 + a2);
                    }
                    u
                }));
                Ok(0)
            }
            ViscousIntegration::Implicit | ViscousIntegration::Auto => {
                // Crank–Nicolson: (I − Δt/2 ν∇²) u* = u^n + Δt/2 ν∇²u^n + Δt a, started from
                // the explicit step. (Adding the previous step's correction to its explicit step
                // was measured worse, 3.65 → 3.95 iterations at 10 000 particles and 13.3 →
                // 14.3 at 100 000: Crank–Nicolson flips the sign of the stiff modes every step,
                // so their correction alternates.)
                let theta = 0.5 * dt * nu;
                let (vel, acc) = (&self.vel, &w.acc);
                let fourth_lap =
                    |i: usize, c: usize| fourth.as_ref().map_or(0.0, |(g, m2)| g * m2[i][c]);
                w.x.par_chunks_mut(n)
                    .zip(w.rhs.par_chunks_mut(n))
                    .enumerate()
                    .for_each(|(c, (x, rhs))| {
                        for i in 0..n {
                            let lap = -rhs[i] - fourth_lap(i, c);
                            let (a, u) = (acc[i][c], vel[i][c]);
                            x[i] = u + dt * (nu * lap + a);
                            rhs[i] = u + theta * lap + dt * a;
                        }
                    });
                let tol = Tolerance {
                    relative: self.settings.viscous_tolerance,
                    max_iterations: self.settings.ppe_max_iterations,
                };
                let solved = match &fourth {
                    None => {
                        w.sys.resize(w.neg_lap.len(), 0.0);
                        w.sys
                            .par_iter_mut()
                            .zip(&w.neg_lap)
                            .with_min_len(4096)
                            .for_each(|(s, v)| *s = theta * v);
                        for &d in &w.pattern.diag {
                            w.sys[d] += 1.0;
                        }
                        let sys = SymOp {
                            pattern: &w.pattern,
                            val: &w.sys,
                        };
                        linear_solve::solve(
                            sys,
                            super::linear_solve::Preconditioner::Jacobi,
                            &w.rhs,
                            &mut w.x,
                            D,
                            tol,
                        )
                    }
                    Some((gamma_h2, _)) => {
                        fourth_order_solve(op, theta, *gamma_h2, &w.rhs, &mut w.x, D, tol)
                    }
                };
                let SolveStats { iterations, .. } = solved.map_err(|e| Breakdown::SolveFailed {
                    which: "viscous",
                    step: self.steps,
                    t: self.t,
                    reason: e.reason,
                })?;
                w.ustar
                    .extend((0..n).map(|i| Vect::<D>::from_fn(|c, _| w.x[c * n + i])));
                Ok(iterations)
            }
        }
    }
}

/// M f for the symmetric matrix `op` on each component of `f`.
fn matrix_times<const D: usize>(op: &SymOp<'_>, f: &[Vect<D>]) -> Vec<Vect<D>> {
    let n = f.len();
    let mut out = vec![Vect::<D>::zeros(); n];
    let (mut col, mut m) = (vec![0.0; n], vec![0.0; n]);
    for c in 0..D {
        col.iter_mut().zip(f).for_each(|(x, u)| *x = u[c]);
        op.mul(&col, &mut m);
        out.iter_mut().zip(&m).for_each(|(o, v)| o[c] = *v);
    }
    out
}

/// Solve (I + θM + θγh² M²) X = B for the `k` columns of `b` (M = −∇² the symmetric matrix
/// `m`, θ = νΔt/2): the Crank–Nicolson step of the fourth-order viscous Laplacian, matrix-free
/// (M² has the neighbours' neighbours), Jacobi-preconditioned by its exact diagonal
/// 1 + θM_ii + θγh² Σ_j M_ij².
fn fourth_order_solve(
    m: SymOp<'_>,
    theta: f64,
    gamma_h2: f64,
    b: &[f64],
    x: &mut [f64],
    k: usize,
    tol: Tolerance,
) -> Result<SolveStats, super::linear_solve::SolveFailure> {
    let n = m.pattern.n();
    let inv: Vec<f64> = (0..n)
        .into_par_iter()
        .map(|i| {
            let row = &m.val[m.pattern.col_ptr[i]..m.pattern.col_ptr[i + 1]];
            let squares: f64 = row.iter().map(|v| v * v).sum();
            1.0 / (1.0 + theta * m.val[m.pattern.diag[i]] + theta * gamma_h2 * squares)
        })
        .collect();
    let mut t = vec![0.0; n];
    let mut s = vec![0.0; n];
    super::cg::pcg(
        |p, q| {
            for (pc, qc) in p.chunks(n).zip(q.chunks_mut(n)) {
                m.mul(pc, &mut t);
                m.mul(&t, &mut s);
                qc.par_iter_mut()
                    .zip(pc.par_iter().zip(t.par_iter().zip(&s)))
                    .with_min_len(4096)
                    .for_each(|(q, (p, (t, s)))| *q = p + theta * (t + gamma_h2 * s));
            }
        },
        |r, z| {
            for (rc, zc) in r.chunks(n).zip(z.chunks_mut(n)) {
                zc.par_iter_mut()
                    .zip(rc.par_iter().zip(&inv))
                    .with_min_len(4096)
                    .for_each(|(z, (r, d))| *z = r * d);
            }
        },
        b,
        x,
        k,
        tol,
    )
}
