//! Preconditioned conjugate gradients (faer) on the symmetric SPH matrices.

use super::amg::{Amg, Csr};
use super::sparse::{Pattern, SymOp};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::matrix_free::conjugate_gradient::{
    conjugate_gradient, conjugate_gradient_scratch, CgError, CgParams,
};
use faer::matrix_free::Precond;
use faer::{MatMut, MatRef, Par};
use faer_precond::{Ic0, Ict, JacobiPrecond};
use serde::{Deserialize, Serialize};

/// Preconditioner for the conjugate-gradient solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preconditioner {
    /// Diagonal scaling: cheap, parallel, more iterations.
    Jacobi,
    /// Zero-fill incomplete Cholesky: fewer iterations, sequential triangular solves.
    Ic0,
    /// Threshold incomplete Cholesky (drop tolerance 1e-3, fill up to 5× the pattern): fewer
    /// iterations than IC(0) at a costlier factorisation.
    Ict,
    /// Smoothed-aggregation algebraic multigrid, one V(1,1) cycle (`amg.rs`): iterations that
    /// do not grow with N.
    Amg,
    /// AMG from `AMG_FROM_UNKNOWNS` unknowns, ICT below.
    Auto,
}

/// Unknowns from which `auto` takes AMG. Measured (`rheo bench`, one thread, minima of two
/// runs): the 2D SAOS box's PPE solve costs 1.46 (ICT) against 1.39 µs per particle-step (AMG)
/// at 2 500 particles, 2.00 against 1.49 at 10 000 and 3.66 against 2.34 at 40 000, and the
/// bundled 1 804-particle drop runs 13% slower with AMG; the crossover lies between 2 500 and
/// 10 000, and 5 000 is their geometric mean.
pub const AMG_FROM_UNKNOWNS: usize = 5000;

/// What a solve cost and reached.
#[derive(Clone, Copy, Debug, Default)]
pub struct SolveStats {
    /// CG iterations.
    pub iterations: usize,
    /// Final ‖r‖/‖b‖.
    pub rel_residual: f64,
}

/// A solve that did not converge.
#[derive(Clone, Debug)]
pub struct SolveFailure {
    /// Why (operator not positive definite, or no convergence).
    pub reason: String,
    /// Final ‖r‖/‖b‖ where known.
    pub rel_residual: f64,
}

/// A factorised preconditioner kept across steps. Particle indices are stable, so a factor of a
/// recent matrix stays a good (SPD) preconditioner for the current one even when the neighbour
/// pattern has changed; it is rebuilt every `refresh` solves, or sooner when the iteration count
/// shows it has gone stale.
#[derive(Default)]
pub struct CachedPreconditioner {
    factor: Option<Factor>,
    age: usize,
    fresh_iterations: usize,
}

enum Factor {
    Ic0(Ic0<usize, f64>),
    Ict(Ict<usize, f64>),
    Amg(Box<Amg>),
    Jacobi(JacobiPrecond<f64>),
}

impl std::fmt::Debug for CachedPreconditioner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CachedPreconditioner {{ age: {} }}", self.age)
    }
}

impl Factor {
    fn build(kind: Preconditioner, pattern: &Pattern, val: &[f64]) -> Self {
        let a = pattern.as_faer(val);
        // Incomplete factorisations can break down on matrices that are not M-matrices: fall
        // back to Jacobi rather than fail. An AMG hierarchy that does not coarsen or whose
        // coarsest matrix fails its Cholesky falls back to ICT.
        let kind = match kind {
            Preconditioner::Auto if pattern.n() >= AMG_FROM_UNKNOWNS => Preconditioner::Amg,
            Preconditioner::Auto => Preconditioner::Ict,
            k => k,
        };
        match kind {
            Preconditioner::Ic0 => Ic0::try_new(a)
                .map(Factor::Ic0)
                .unwrap_or_else(|_| Factor::Jacobi(jacobi(pattern, val))),
            Preconditioner::Ict => Ict::try_new(a)
                .map(Factor::Ict)
                .unwrap_or_else(|_| Factor::Jacobi(jacobi(pattern, val))),
            Preconditioner::Amg => Amg::new(Csr {
                ncols: pattern.n(),
                ptr: pattern.col_ptr.clone(),
                col: pattern.row_idx.clone(),
                val: val.to_vec(),
            })
            .map(|m| Factor::Amg(Box::new(m)))
            .unwrap_or_else(|| Self::build(Preconditioner::Ict, pattern, val)),
            Preconditioner::Jacobi | Preconditioner::Auto => Factor::Jacobi(jacobi(pattern, val)),
        }
    }

    fn run(
        &self,
        op: SymOp<'_>,
        rhs: &[f64],
        x: &mut [f64],
        k: usize,
        tol: Tolerance,
    ) -> Result<SolveStats, SolveFailure> {
        match self {
            Factor::Ic0(m) => run(op, m, rhs, x, k, tol),
            Factor::Ict(m) => run(op, m, rhs, x, k, tol),
            Factor::Amg(m) => run(op, m.as_ref(), rhs, x, k, tol),
            Factor::Jacobi(m) => run(op, m, rhs, x, k, tol),
        }
    }
}

/// Where a conjugate-gradient solve stops.
#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    /// Relative residual ‖r‖/‖b‖ to reach.
    pub relative: f64,
    /// Iteration cap.
    pub max_iterations: usize,
}

impl CachedPreconditioner {
    /// Solve A x = b (one column) with the preconditioner kind, refresh period, tolerance and
    /// iteration cap of `settings`, reusing the cached factor while it is at most
    /// `preconditioner_refresh` solves old; Jacobi is always rebuilt (it costs nothing).
    pub fn solve_with(
        &mut self,
        op: SymOp<'_>,
        rhs: &[f64],
        x: &mut [f64],
        settings: &super::settings::SolverSettings,
    ) -> Result<SolveStats, SolveFailure> {
        let kind = settings.preconditioner;
        let tol = Tolerance {
            relative: settings.ppe_tolerance,
            max_iterations: settings.ppe_max_iterations,
        };
        // Validation refuses a refresh period of 0.
        let refresh = settings.preconditioner_refresh;
        let stale = self.age >= refresh || kind == Preconditioner::Jacobi;
        if self.factor.is_none() || stale {
            return self.rebuild_and_run(kind, op, rhs, x, tol);
        }
        self.age += 1;
        let guess = x.to_vec();
        match self
            .factor
            .as_ref()
            .expect("factor present")
            .run(op, rhs, x, 1, tol)
        {
            Ok(s) => {
                // Many more iterations than right after a rebuild: refresh on the next solve.
                if s.iterations > 2 * self.fresh_iterations + 5 {
                    self.age = refresh;
                }
                Ok(s)
            }
            Err(_) => {
                x.copy_from_slice(&guess);
                self.rebuild_and_run(kind, op, rhs, x, tol)
            }
        }
    }

    fn rebuild_and_run(
        &mut self,
        kind: Preconditioner,
        op: SymOp<'_>,
        rhs: &[f64],
        x: &mut [f64],
        tol: Tolerance,
    ) -> Result<SolveStats, SolveFailure> {
        let f = Factor::build(kind, op.pattern, op.val);
        let r = f.run(op, rhs, x, 1, tol);
        self.factor = Some(f);
        self.age = 1;
        if let Ok(s) = &r {
            self.fresh_iterations = s.iterations;
        }
        r
    }
}

/// Solve A X = B for `k` columns stored column-major in `rhs` and `x` (x holds the initial guess),
/// with a preconditioner built for this matrix.
pub fn solve(
    op: SymOp<'_>,
    precond: Preconditioner,
    rhs: &[f64],
    x: &mut [f64],
    k: usize,
    tol: Tolerance,
) -> Result<SolveStats, SolveFailure> {
    Factor::build(precond, op.pattern, op.val).run(op, rhs, x, k, tol)
}

fn jacobi(pattern: &Pattern, val: &[f64]) -> JacobiPrecond<f64> {
    JacobiPrecond::from_inverse_diagonal(pattern.diag.iter().map(|&d| 1.0 / val[d]).collect())
}

fn run<P: Precond<f64>>(
    op: SymOp<'_>,
    precond: &P,
    rhs: &[f64],
    x: &mut [f64],
    k: usize,
    tol: Tolerance,
) -> Result<SolveStats, SolveFailure> {
    let (rel_tol, max_iters) = (tol.relative, tol.max_iterations);
    let n = op.pattern.n();
    let par = Par::Seq;
    let mut mem = MemBuffer::new(conjugate_gradient_scratch(precond, op, k, par));
    let b = MatRef::from_column_major_slice(rhs, n, k);
    let out = MatMut::from_column_major_slice_mut(x, n, k);
    let params = CgParams {
        rel_tolerance: rel_tol,
        max_iters,
        ..Default::default()
    };
    // MaybeNonZero (the default) so that the warm start is used and the residual initialised.
    match conjugate_gradient(
        out,
        precond,
        op,
        b,
        params,
        |_| {},
        par,
        MemStack::new(&mut mem),
    ) {
        Ok(info) => Ok(SolveStats {
            iterations: info.iter_count,
            rel_residual: info.rel_residual,
        }),
        Err(CgError::NoConvergence { rel_residual, .. }) => Err(SolveFailure {
            reason: format!(
                "no convergence in {max_iters} iterations (relative residual {rel_residual:.2e})"
            ),
            rel_residual,
        }),
        Err(CgError::NonPositiveDefiniteOperator) => Err(SolveFailure {
            reason: "operator is not positive definite".into(),
            rel_residual: f64::NAN,
        }),
        Err(CgError::NonPositiveDefinitePreconditioner) => Err(SolveFailure {
            reason: "preconditioner is not positive definite".into(),
            rel_residual: f64::NAN,
        }),
    }
}
