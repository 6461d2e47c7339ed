//! Preconditioned conjugate gradients on k right-hand sides at once (a velocity's components,
//! or one pressure), each column its own CG sharing the passes over the matrix. The vector
//! operations run on all threads; every reduction is summed in fixed chunks of `CHUNK` rows,
//! each chunk in row order and the chunks in order, so the result does not depend on the
//! thread count. It replaces faer's block CG, whose vector operations ran on one thread
//! (`Par::Seq`) and, for k > 1, as small dense products.

use super::linear_solve::{SolveFailure, SolveStats, Tolerance};
use rayon::prelude::*;

/// Rows per reduction chunk and parallel task.
const CHUNK: usize = 4096;

/// Σ_i a_i b_i in fixed chunks.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let parts: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>())
        .collect();
    parts.iter().sum()
}

/// x += α p and r −= α q; returns ‖r‖² after the update, in fixed chunks.
fn step(x: &mut [f64], r: &mut [f64], p: &[f64], q: &[f64], alpha: f64) -> f64 {
    let parts: Vec<f64> = x
        .par_chunks_mut(CHUNK)
        .zip(r.par_chunks_mut(CHUNK))
        .zip(p.par_chunks(CHUNK).zip(q.par_chunks(CHUNK)))
        .map(|((x, r), (p, q))| {
            let mut s = 0.0;
            for (((xi, ri), pi), qi) in x.iter_mut().zip(r.iter_mut()).zip(p).zip(q) {
                *xi += alpha * pi;
                *ri -= alpha * qi;
                s += *ri * *ri;
            }
            s
        })
        .collect();
    parts.iter().sum()
}

/// p = z + β p.
fn direction(p: &mut [f64], z: &[f64], beta: f64) {
    p.par_chunks_mut(CHUNK)
        .zip(z.par_chunks(CHUNK))
        .for_each(|(p, z)| {
            for (pi, zi) in p.iter_mut().zip(z) {
                *pi = zi + beta * *pi;
            }
        });
}

/// Solve A X = B for the `k` columns of `b` (column-major, n rows each), `x` holding the
/// initial guess. `mul(p, q)` sets q = A p and `precond(r, z)` sets z = M⁻¹ r, both on all k
/// columns. Stops when ‖R‖_F ≤ `tol.relative` ‖B‖_F, the criterion of faer's block CG.
pub fn pcg(
    mut mul: impl FnMut(&[f64], &mut [f64]),
    mut precond: impl FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    k: usize,
    tol: Tolerance,
) -> Result<SolveStats, SolveFailure> {
    let n = b.len() / k;
    let cols = |j: usize| j * n..(j + 1) * n;
    let b_norm = (0..k)
        .map(|j| {
            let c = &b[cols(j)];
            dot(c, c)
        })
        .sum::<f64>()
        .sqrt();
    if b_norm == 0.0 {
        x.fill(0.0);
        return Ok(SolveStats {
            iterations: 0,
            rel_residual: 0.0,
        });
    }
    let threshold = tol.relative * b_norm;
    let mut r = vec![0.0; n * k];
    mul(x, &mut r);
    r.par_iter_mut().zip(b).for_each(|(ri, bi)| *ri = bi - *ri);
    let norm = |r: &[f64]| {
        (0..k)
            .map(|j| {
                let c = &r[cols(j)];
                dot(c, c)
            })
            .sum::<f64>()
            .sqrt()
    };
    let mut res = norm(&r);
    if res < threshold {
        return Ok(SolveStats {
            iterations: 0,
            rel_residual: res / b_norm,
        });
    }
    let mut z = vec![0.0; n * k];
    precond(&r, &mut z);
    let mut rho: Vec<f64> = (0..k).map(|j| dot(&r[cols(j)], &z[cols(j)])).collect();
    let mut p = z.clone();
    let mut q = vec![0.0; n * k];
    for iter in 0..tol.max_iterations {
        mul(&p, &mut q);
        let mut rr = 0.0;
        for (j, &rho_j) in rho.iter().enumerate() {
            let c = cols(j);
            // A column already solved exactly (r = 0) has nothing left to move.
            if rho_j == 0.0 {
                rr += dot(&r[c.clone()], &r[c]);
                continue;
            }
            let pq = dot(&p[c.clone()], &q[c.clone()]);
            if pq <= 0.0 || !pq.is_finite() {
                return Err(SolveFailure {
                    reason: "operator is not positive definite".into(),
                    rel_residual: f64::NAN,
                });
            }
            let alpha = rho_j / pq;
            rr += step(
                &mut x[c.clone()],
                &mut r[c.clone()],
                &p[c.clone()],
                &q[c],
                alpha,
            );
        }
        res = rr.sqrt();
        if res < threshold {
            return Ok(SolveStats {
                iterations: iter + 1,
                rel_residual: res / b_norm,
            });
        }
        precond(&r, &mut z);
        for (j, rho_j) in rho.iter_mut().enumerate() {
            let c = cols(j);
            let next = dot(&r[c.clone()], &z[c.clone()]);
            if next < 0.0 || !next.is_finite() {
                return Err(SolveFailure {
                    reason: "preconditioner is not positive definite".into(),
                    rel_residual: f64::NAN,
                });
            }
            let beta = if *rho_j == 0.0 { 0.0 } else { next / *rho_j };
            direction(&mut p[c.clone()], &z[c], beta);
            *rho_j = next;
        }
    }
    Err(SolveFailure {
        reason: format!(
            "no convergence in {} iterations (relative residual {:.2e})",
            tol.max_iterations,
            res / b_norm
        ),
        rel_residual: res / b_norm,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 1D Dirichlet Laplacian tridiag(−1, 2, −1), n rows.
    fn laplacian(x: &[f64], y: &mut [f64]) {
        let n = x.len();
        for i in 0..n {
            let l = if i > 0 { x[i - 1] } else { 0.0 };
            let r = if i + 1 < n { x[i + 1] } else { 0.0 };
            y[i] = 2.0 * x[i] - l - r;
        }
    }

    /// Two columns, one of them zero: each reaches the exact solution of its own system, the
    /// zero column stays zero, and unpreconditioned CG needs at most n iterations.
    #[test]
    fn each_column_solves_its_own_system() {
        let n = 50;
        let exact: Vec<f64> = (0..n).map(|i| ((i + 1) as f64 * 0.3).sin()).collect();
        let mut b = vec![0.0; 2 * n];
        laplacian(&exact, &mut b[..n]);
        let mut x = vec![0.0; 2 * n];
        let tol = Tolerance {
            relative: 1e-12,
            max_iterations: 200,
        };
        let s = pcg(
            |p, q| {
                for (pc, qc) in p.chunks(n).zip(q.chunks_mut(n)) {
                    laplacian(pc, qc);
                }
            },
            |r, z| z.copy_from_slice(r),
            &b,
            &mut x,
            2,
            tol,
        )
        .unwrap();
        assert!(s.iterations <= n, "{}", s.iterations);
        let err = x[..n]
            .iter()
            .zip(&exact)
            .map(|(a, e)| (a - e).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-9, "{err}");
        assert!(x[n..].iter().all(|&v| v == 0.0));
    }

    /// An indefinite operator is reported, not iterated on.
    #[test]
    fn an_indefinite_operator_is_refused() {
        let b = vec![1.0, 1.0];
        let mut x = vec![0.0; 2];
        let e = pcg(
            |p, q| {
                q[0] = -p[0];
                q[1] = -p[1];
            },
            |r, z| z.copy_from_slice(r),
            &b,
            &mut x,
            1,
            Tolerance {
                relative: 1e-10,
                max_iterations: 10,
            },
        )
        .unwrap_err();
        assert!(e.reason.contains("not positive definite"), "{}", e.reason);
    }
}
