//! The preconditioners of the symmetric SPH matrices and their conjugate-gradient solves
//! (`cg.rs`).

use super::amg::{Amg, Csr};
use super::sparse::{Pattern, SymOp};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::matrix_free::Precond;
use faer::{MatMut, MatRef, Par};
use faer_precond::{Ic0, Ict};
use rayon::prelude::*;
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
    /// ICT, and AMG from the first refresh window in which ICT needs more than
    /// `AUTO_AMG_ABOVE` iterations a solve (`CachedPreconditioner::record`).
    Auto,
}

/// Mean ICT iterations a solve above which `auto` takes AMG for the rest of the run. AMG's
/// count stays at 8–11 whatever N (tests/operators.rs), ICT's grows with N; per iteration, its
/// set-up shared over the refresh window, an AMG solve costs more than ICT's. Measured
/// (`rheo bench`, one thread, minima of repeats, PPE solve in µs per particle-step): the SAOS
/// box at 2 500 particles, ICT 10 iterations 1.19 against AMG 8.8 iterations 1.10; at 10 000,
/// ICT 17 iterations 1.86 against AMG 8.9 iterations 1.26; a 7 236-particle drop (R/L0 = 48),
/// whose warm-started solves need 3–9 ICT iterations, runs at 2.20 µs per particle-step in all
/// with ICT and 2.45 with AMG. AMG pays once ICT needs more than the 8–11 AMG does, and 12 is
/// the bound on PPE iterations.
pub const AUTO_AMG_ABOVE: f64 = 12.0;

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
    /// The kind the factor was asked for (a fallback may differ).
    built: Option<Preconditioner>,
    /// Solves so far.
    solves: usize,
    /// Solves and ICT iterations in `auto`'s current window.
    window: (usize, usize),
    /// `auto` has switched to AMG.
    auto_amg: bool,
}

enum Factor {
    Ic0(Ic0<usize, f64>),
    Ict(Ict<usize, f64>),
    Amg(Box<Amg>),
    /// The inverse diagonal.
    Jacobi(Vec<f64>),
}

impl std::fmt::Debug for CachedPreconditioner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CachedPreconditioner {{ age: {} }}", self.age)
    }
}

impl Factor {
    /// The factor of `kind` (`auto` builds ICT: its move to AMG is the cache's, `record`).
    fn build(kind: Preconditioner, pattern: &Pattern, val: &[f64]) -> Self {
        let a = pattern.as_faer(val);
        // Incomplete factorisations can break down on matrices that are not M-matrices: fall
        // back to Jacobi rather than fail. An AMG hierarchy that does not coarsen or whose
        // coarsest matrix fails its Cholesky falls back to ICT.
        match kind {
            Preconditioner::Ic0 => Ic0::try_new(a)
                .map(Factor::Ic0)
                .unwrap_or_else(|_| Factor::Jacobi(jacobi(pattern, val))),
            Preconditioner::Ict | Preconditioner::Auto => Ict::try_new(a)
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
            Preconditioner::Jacobi => Factor::Jacobi(jacobi(pattern, val)),
        }
    }

    /// What was built (a fallback names itself).
    fn kind(&self) -> Preconditioner {
        match self {
            Factor::Ic0(_) => Preconditioner::Ic0,
            Factor::Ict(_) => Preconditioner::Ict,
            Factor::Amg(_) => Preconditioner::Amg,
            Factor::Jacobi(_) => Preconditioner::Jacobi,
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
            Factor::Jacobi(inv) => super::cg::pcg(
                |p, q| mul(op, p, q, k),
                |r, z| {
                    // z = D⁻¹ r, column by column, on all threads.
                    z.par_chunks_mut(inv.len())
                        .zip(r.par_chunks(inv.len()))
                        .for_each(|(z, r)| {
                            z.par_iter_mut()
                                .zip(r)
                                .zip(inv)
                                .with_min_len(4096)
                                .for_each(|((z, r), d)| *z = r * d)
                        })
                },
                rhs,
                x,
                k,
                tol,
            ),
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
        let kind = match settings.preconditioner {
            Preconditioner::Auto if self.auto_amg => Preconditioner::Amg,
            Preconditioner::Auto => Preconditioner::Ict,
            k => k,
        };
        let tol = Tolerance {
            relative: settings.ppe_tolerance,
            max_iterations: settings.ppe_max_iterations,
        };
        // Validation refuses a refresh period of 0.
        let refresh = settings.preconditioner_refresh;
        let stale =
            self.age >= refresh || kind == Preconditioner::Jacobi || Some(kind) != self.built;
        let stats = if self.factor.is_none() || stale {
            self.rebuild_and_run(kind, op, rhs, x, tol)?
        } else {
            self.age += 1;
            let guess = x.to_vec();
            match self
                .factor
                .as_ref()
                .expect("factor present")
                .run(op, rhs, x, 1, tol)
            {
                Ok(s) => {
                    // Many more iterations than right after a rebuild: refresh on the next
                    // solve.
                    if s.iterations > 2 * self.fresh_iterations + 5 {
                        self.age = refresh;
                    }
                    s
                }
                Err(_) => {
                    x.copy_from_slice(&guess);
                    self.rebuild_and_run(kind, op, rhs, x, tol)?
                }
            }
        };
        if settings.preconditioner == Preconditioner::Auto {
            self.record(stats.iterations, refresh);
        }
        Ok(stats)
    }

    /// The preconditioner the last solve used (`auto` resolved; a fallback names itself).
    pub fn in_use(&self) -> Option<Preconditioner> {
        self.factor.as_ref().map(Factor::kind)
    }

    /// Count one ICT solve of `auto` and close its window after `window` solves, switching to
    /// AMG when the window's mean exceeds `AUTO_AMG_ABOVE`. The first, cold-started solve
    /// does not count: a warm start is what the run's other solves have. Iterations, not wall
    /// time, so that the choice, and with it the result, does not depend on the machine's load.
    fn record(&mut self, iterations: usize, window: usize) {
        self.solves += 1;
        if self.solves == 1 || self.auto_amg {
            return;
        }
        self.window.0 += 1;
        self.window.1 += iterations;
        if self.window.0 < window {
            return;
        }
        self.auto_amg = self.window.1 as f64 > AUTO_AMG_ABOVE * self.window.0 as f64;
        self.window = (0, 0);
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
        self.built = Some(kind);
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

fn jacobi(pattern: &Pattern, val: &[f64]) -> Vec<f64> {
    pattern.diag.iter().map(|&d| 1.0 / val[d]).collect()
}

/// q = A p on k columns in one pass over the matrix.
fn mul(op: SymOp<'_>, p: &[f64], q: &mut [f64], k: usize) {
    let n = op.pattern.n();
    match k {
        2 => {
            let (q0, q1) = q.split_at_mut(n);
            op.mul_cols([&p[..n], &p[n..]], [q0, q1]);
        }
        3 => {
            let (q0, rest) = q.split_at_mut(n);
            let (q1, q2) = rest.split_at_mut(n);
            op.mul_cols([&p[..n], &p[n..2 * n], &p[2 * n..]], [q0, q1, q2]);
        }
        _ => {
            for (pc, qc) in p.chunks(n).zip(q.chunks_mut(n)) {
                op.mul(pc, qc);
            }
        }
    }
}

/// CG with one of faer's preconditioners (applied on one thread: the incomplete factors'
/// triangular solves are sequential, and the AMG cycle runs its own threads).
fn run<P: Precond<f64>>(
    op: SymOp<'_>,
    precond: &P,
    rhs: &[f64],
    x: &mut [f64],
    k: usize,
    tol: Tolerance,
) -> Result<SolveStats, SolveFailure> {
    let n = op.pattern.n();
    let mut mem = MemBuffer::new(precond.apply_scratch(k, Par::Seq));
    super::cg::pcg(
        |p, q| mul(op, p, q, k),
        |r, z| {
            precond.apply(
                MatMut::from_column_major_slice_mut(z, n, k),
                MatRef::from_column_major_slice(r, n, k),
                Par::Seq,
                MemStack::new(&mut mem),
            )
        },
        rhs,
        x,
        k,
        tol,
    )
}
