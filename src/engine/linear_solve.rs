//! Preconditioned conjugate gradients (faer) on the symmetric SPH matrices.

use super::sparse::{Pattern, SymOp};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::matrix_free::conjugate_gradient::{
    conjugate_gradient, conjugate_gradient_scratch, CgError, CgParams,
};
use faer::matrix_free::Precond;
use faer::{MatMut, MatRef, Par};
use faer_precond::{Ic0, JacobiPrecond};
use serde::{Deserialize, Serialize};

/// Preconditioner for the conjugate-gradient solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preconditioner {
    /// Diagonal scaling: cheap, parallel, more iterations.
    Jacobi,
    /// Zero-fill incomplete Cholesky: fewer iterations, sequential triangular solves.
    Ic0,
}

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

/// Solve A X = B for `k` columns stored column-major in `rhs` and `x` (x holds the initial guess).
#[allow(clippy::too_many_arguments)]
pub fn solve(
    pattern: &Pattern,
    val: &[f64],
    precond: Preconditioner,
    rhs: &[f64],
    x: &mut [f64],
    k: usize,
    rel_tol: f64,
    max_iters: usize,
) -> Result<SolveStats, SolveFailure> {
    let op = SymOp { pattern, val };
    match precond {
        Preconditioner::Ic0 => match Ic0::try_new(pattern.as_faer(val)) {
            Ok(m) => run(op, &m, rhs, x, k, rel_tol, max_iters),
            // IC(0) can break down on matrices that are not M-matrices: fall back rather than fail.
            Err(_) => run(op, &jacobi(pattern, val), rhs, x, k, rel_tol, max_iters),
        },
        Preconditioner::Jacobi => run(op, &jacobi(pattern, val), rhs, x, k, rel_tol, max_iters),
    }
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
    rel_tol: f64,
    max_iters: usize,
) -> Result<SolveStats, SolveFailure> {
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
