//! Smoothed-aggregation algebraic multigrid (SA-AMG) as a CG preconditioner for the SPH
//! pressure Poisson matrix. ICT's iteration count grows with N (10 → 18 → 34 at 2.5k → 10k →
//! 40k particles); a multigrid V-cycle's does not, because each level removes the error
//! components the smoother leaves at its own scale.
//!
//! Setup (Vaněk, Mandel & Brezina 1996): strength of connection |a_ij| ≥ θ max_k |a_ik|;
//! greedy aggregation over the strong graph; the tentative prolongator (one aggregate, one
//! coarse unknown, the constant the Laplacian annihilates); one damped-Jacobi sweep on it,
//! P = (I − ω D⁻¹A) P_t with ω = 4/(3ρ) and ρ ≥ ρ(D⁻¹A) from Gershgorin; the Galerkin coarse
//! matrix PᵀAP. Levels are added until the coarsest has at most `COARSEST` unknowns, which are
//! solved by dense Cholesky. The cycle is V(1,1): forward Gauss–Seidel before the coarse
//! correction and backward after it, so the preconditioner is symmetric positive definite and
//! CG may use it. The sweeps are hybrid: each level's rows are cut into contiguous blocks of
//! about `BLOCK_ROWS` (particle order is spatial, so a block is a slab), Gauss–Seidel within a
//! block and Jacobi between blocks, so that blocks run on separate threads. The pre-smoother
//! is M = D + L_in (L_in: the lower part within blocks), the post-smoother its transpose, and
//! M + Mᵀ − A = D − A_between is diagonally dominant for a Laplacian, so the cycle stays
//! symmetric positive definite. The blocks are fixed by the matrix, not by the thread count,
//! so the result does not depend on how many threads run.
//!
//! Rows with no strong connection (the pinned particle of a periodic PPE, Dirichlet rows of a
//! free surface: identity rows) belong to no aggregate; the smoother solves them exactly.

use faer::dyn_stack::{MemStack, StackReq};
use faer::matrix_free::{LinOp, Precond};
use faer::{MatMut, MatRef, Par};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

mod level;
use level::Level;

/// Strength threshold θ, against the row's largest off-diagonal entry: |a_ij| ≥ θ max_k |a_ik|.
/// The symmetric measure |a_ij|/√(a_ii a_jj) finds nothing strong at θ = 0.08 in a 3D SPH row,
/// whose ≈ 110 neighbours share the diagonal (measured: no aggregate at all). Measured on the
/// periodic SPH PPE (h = 1.5 L0, CG iterations to 1e-8 at 64², 160² / 16³, 24³): θ = 0.1
/// gives 11, 17 / –; 0.25 gives 12, 15 / 10, 11; 0.5 gives 9, 12 / 8, 8; 0.65 gives 9, 11 /
/// 8, 8 at a costlier cycle (smaller aggregates).
const THETA: f64 = 0.5;
/// Largest coarsest level factorised densely; a hierarchy that stops coarsening above it is
/// refused (its dense factor would not fit: 20 000 unknowns are 3.2 GB).
const DENSE_LIMIT: usize = 2000;
/// Unknowns at or below which the coarsest level is factorised densely.
const COARSEST: usize = 256;
/// Most levels built.
const MAX_LEVELS: usize = 12;
/// Rows per smoother block (at least one block a level).
const BLOCK_ROWS: usize = 4096;
/// Rows per parallel task of the set-up (products, strength, level split): enough work to
/// outweigh a task's dispatch, and independent of the thread count.
const SETUP_ROWS: usize = 1024;

/// A sparse matrix in compressed rows.
#[derive(Clone, Debug, Default)]
pub struct Csr {
    /// Number of columns.
    pub ncols: usize,
    /// Row start offsets (rows + 1).
    pub ptr: Vec<usize>,
    /// Column of each entry.
    pub col: Vec<usize>,
    /// Value of each entry.
    pub val: Vec<f64>,
}

impl Csr {
    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.ptr.len() - 1
    }

    /// y = A x.
    #[cfg(test)]
    fn mul(&self, x: &[f64], y: &mut [f64]) {
        for (i, yi) in y.iter_mut().enumerate() {
            let mut s = 0.0;
            for k in self.ptr[i]..self.ptr[i + 1] {
                s += self.val[k] * x[self.col[k]];
            }
            *yi = s;
        }
    }

    /// The transpose.
    fn transpose(&self) -> Csr {
        let mut count = vec![0usize; self.ncols + 1];
        for &c in &self.col {
            count[c + 1] += 1;
        }
        for c in 0..self.ncols {
            count[c + 1] += count[c];
        }
        let mut next = count.clone();
        let mut col = vec![0; self.col.len()];
        let mut val = vec![0.0; self.val.len()];
        for i in 0..self.nrows() {
            for k in self.ptr[i]..self.ptr[i + 1] {
                let c = self.col[k];
                col[next[c]] = i;
                val[next[c]] = self.val[k];
                next[c] += 1;
            }
        }
        Csr {
            ncols: self.nrows(),
            ptr: count,
            col,
            val,
        }
    }

    /// The product A B (Gustavson's row-by-row algorithm with a dense accumulator), rows in
    /// parallel runs of `SETUP_ROWS`. Each row is summed in the same order whichever thread
    /// takes it, so the product does not depend on the thread count.
    fn matmul(&self, b: &Csr) -> Csr {
        let n = self.nrows();
        let runs: Vec<(Vec<usize>, Vec<usize>, Vec<f64>)> = (0..n.div_ceil(SETUP_ROWS))
            .into_par_iter()
            .map_init(
                || (vec![0.0; b.ncols], vec![usize::MAX; b.ncols], Vec::new()),
                |(acc, mark, row), r| {
                    let rows = r * SETUP_ROWS..((r + 1) * SETUP_ROWS).min(n);
                    let (mut len, mut col, mut val) = (Vec::new(), Vec::new(), Vec::new());
                    for i in rows {
                        row.clear();
                        for k in self.ptr[i]..self.ptr[i + 1] {
                            let (j, a) = (self.col[k], self.val[k]);
                            for m in b.ptr[j]..b.ptr[j + 1] {
                                let c = b.col[m];
                                if mark[c] != i {
                                    mark[c] = i;
                                    acc[c] = 0.0;
                                    row.push(c);
                                }
                                acc[c] += a * b.val[m];
                            }
                        }
                        row.sort_unstable();
                        for &c in row.iter() {
                            col.push(c);
                            val.push(acc[c]);
                        }
                        len.push(row.len());
                    }
                    (len, col, val)
                },
            )
            .collect();
        let mut out = Csr {
            ncols: b.ncols,
            ptr: Vec::with_capacity(n + 1),
            col: Vec::with_capacity(runs.iter().map(|r| r.1.len()).sum()),
            val: Vec::new(),
        };
        out.val.reserve(out.col.capacity());
        out.ptr.push(0);
        for (len, col, val) in runs {
            for l in len {
                out.ptr.push(out.ptr.last().unwrap() + l);
            }
            out.col.extend(col);
            out.val.extend(val);
        }
        out
    }
}

/// The hierarchy, built once per preconditioner refresh.
#[derive(Clone, Debug)]
pub struct Amg {
    levels: Vec<Level>,
    coarse: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    coarse_n: usize,
}

/// Aggregate the strong graph of `a`: each row's aggregate, `None` for rows with no strong
/// connection; and the number of aggregates.
fn aggregate(a: &Csr) -> (Vec<Option<usize>>, usize) {
    let n = a.nrows();
    let strong: Vec<Vec<usize>> = (0..n)
        .into_par_iter()
        .with_min_len(SETUP_ROWS)
        .map(|i| {
            let row = a.ptr[i]..a.ptr[i + 1];
            let largest = row
                .clone()
                .filter(|&k| a.col[k] != i)
                .map(|k| a.val[k].abs())
                .fold(0.0, f64::max);
            row.filter(|&k| a.col[k] != i && largest > 0.0 && a.val[k].abs() >= THETA * largest)
                .map(|k| a.col[k])
                .collect()
        })
        .collect();
    let mut agg: Vec<Option<usize>> = vec![None; n];
    let mut count = 0;
    // Phase 1: a root whose strong neighbours are all free takes them all.
    for i in 0..n {
        if agg[i].is_some() || strong[i].is_empty() || strong[i].iter().any(|&j| agg[j].is_some()) {
            continue;
        }
        agg[i] = Some(count);
        for &j in &strong[i] {
            agg[j] = Some(count);
        }
        count += 1;
    }
    // Phase 2: a free row joins the aggregate of a strong neighbour from phase 1.
    let phase1 = agg.clone();
    for i in 0..n {
        if agg[i].is_none() {
            if let Some(g) = strong[i].iter().find_map(|&j| phase1[j]) {
                agg[i] = Some(g);
            }
        }
    }
    // Phase 3: what is left forms aggregates with its free strong neighbours.
    for i in 0..n {
        if agg[i].is_some() || strong[i].is_empty() {
            continue;
        }
        agg[i] = Some(count);
        for &j in &strong[i] {
            if agg[j].is_none() {
                agg[j] = Some(count);
            }
        }
        count += 1;
    }
    (agg, count)
}

/// The smoothed prolongator P = (I − ω D⁻¹A) P_t of the aggregation `agg` into `count`
/// coarse unknowns.
fn prolongator(a: &Csr, diag: &[f64], agg: &[Option<usize>], count: usize) -> Csr {
    // ρ(D⁻¹A) ≤ max_i Σ_j |a_ij| / a_ii (Gershgorin); a maximum is exact in any order.
    let rho = (0..a.nrows())
        .into_par_iter()
        .with_min_len(SETUP_ROWS)
        .map(|i| {
            (a.ptr[i]..a.ptr[i + 1])
                .map(|k| a.val[k].abs())
                .sum::<f64>()
                / diag[i]
        })
        .reduce(|| 0.0, f64::max);
    let omega = 4.0 / (3.0 * rho);
    let mut tentative = Csr {
        ncols: count,
        ptr: vec![0],
        col: Vec::new(),
        val: Vec::new(),
    };
    for g in agg {
        if let Some(g) = g {
            tentative.col.push(*g);
            tentative.val.push(1.0);
        }
        tentative.ptr.push(tentative.col.len());
    }
    // S = I − ω D⁻¹ A, then P = S P_t.
    let mut s = a.clone();
    for (i, d) in diag.iter().enumerate() {
        for k in s.ptr[i]..s.ptr[i + 1] {
            s.val[k] *= -omega / d;
            if s.col[k] == i {
                s.val[k] += 1.0;
            }
        }
    }
    s.matmul(&tentative)
}

fn diagonal(a: &Csr) -> Vec<f64> {
    (0..a.nrows())
        .map(|i| {
            (a.ptr[i]..a.ptr[i + 1])
                .find(|&k| a.col[k] == i)
                .map_or(1.0, |k| a.val[k])
        })
        .collect()
}

impl Amg {
    /// Build the hierarchy of the symmetric positive definite matrix `a`; `None` if the
    /// coarsest matrix is not positive definite (the caller falls back to another
    /// preconditioner).
    pub fn new(a: Csr) -> Option<Self> {
        let mut levels = Vec::new();
        let mut a = a;
        while a.nrows() > COARSEST && levels.len() < MAX_LEVELS {
            let diag = diagonal(&a);
            let (agg, count) = aggregate(&a);
            // Aggregation that no longer coarsens (every row isolated) ends the hierarchy.
            if count == 0 || count * 10 > a.nrows() * 9 {
                break;
            }
            let p = prolongator(&a, &diag, &agg, count);
            let r = p.transpose();
            let coarse = r.matmul(&a.matmul(&p));
            levels.push(Level::new(&a, diag, &p, &r));
            a = coarse;
        }
        let n = a.nrows();
        if n > DENSE_LIMIT {
            return None;
        }
        let mut dense = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            for k in a.ptr[i]..a.ptr[i + 1] {
                dense[(i, a.col[k])] = a.val[k];
            }
        }
        let coarse = dense.cholesky()?;
        Some(Self {
            levels,
            coarse,
            coarse_n: n,
        })
    }

    /// Number of levels, the dense coarsest one included.
    pub fn depth(&self) -> usize {
        self.levels.len() + 1
    }

    /// Rows of the finest level.
    fn n(&self) -> usize {
        self.levels.first().map_or(self.coarse_n, |l| l.diag.len())
    }

    /// x = M⁻¹ b by one V(1,1) cycle from x = 0.
    pub fn apply(&self, b: &[f64], x: &mut [f64]) {
        self.cycle(0, b, x);
    }

    fn cycle(&self, l: usize, b: &[f64], x: &mut [f64]) {
        let Some(level) = self.levels.get(l) else {
            let sol = self.coarse.solve(&DVector::from_column_slice(b));
            x.copy_from_slice(sol.as_slice());
            return;
        };
        x.iter_mut().for_each(|v| *v = 0.0);
        level.sweep(b, x, None, false);
        let res = level.residual(b, x);
        let nc = level.r.nrows();
        let mut bc = vec![0.0; nc];
        bc.par_iter_mut()
            .enumerate()
            .with_min_len(1024)
            .for_each(|(c, v)| *v = level.r.row_dot(c, &res));
        let mut xc = vec![0.0; nc];
        self.cycle(l + 1, &bc, &mut xc);
        x.par_iter_mut()
            .enumerate()
            .with_min_len(1024)
            .for_each(|(i, xi)| *xi += level.p.row_dot(i, &xc));
        let old = x.to_vec();
        level.sweep(b, x, Some(&old), true);
    }
}

impl LinOp<f64> for Amg {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        self.n()
    }
    fn ncols(&self) -> usize {
        self.n()
    }
    fn apply(&self, mut out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _par: Par, _: &mut MemStack) {
        for c in 0..rhs.ncols() {
            let b = rhs
                .col(c)
                .try_as_col_major()
                .expect("contiguous column")
                .as_slice();
            let x = out
                .as_mut()
                .col_mut(c)
                .try_as_col_major_mut()
                .expect("contiguous column")
                .as_slice_mut();
            Amg::apply(self, b, x);
        }
    }
    fn conj_apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, par: Par, st: &mut MemStack) {
        // Real and symmetric: its conjugate is itself.
        LinOp::apply(self, out, rhs, par, st)
    }
}

impl Precond<f64> for Amg {}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 5-point Laplacian of an m × m grid with Dirichlet boundaries (SPD).
    fn poisson(m: usize) -> Csr {
        let n = m * m;
        let mut a = Csr {
            ncols: n,
            ptr: vec![0],
            col: Vec::new(),
            val: Vec::new(),
        };
        for y in 0..m {
            for x in 0..m {
                let i = y * m + x;
                let mut push = |j: usize, v: f64| {
                    a.col.push(j);
                    a.val.push(v);
                };
                if y > 0 {
                    push(i - m, -1.0);
                }
                if x > 0 {
                    push(i - 1, -1.0);
                }
                push(i, 4.0);
                if x + 1 < m {
                    push(i + 1, -1.0);
                }
                if y + 1 < m {
                    push(i + m, -1.0);
                }
                a.ptr.push(a.col.len());
            }
        }
        a
    }

    /// Preconditioned CG iterations to a relative residual of 1e-8.
    fn pcg(a: &Csr, m: &Amg, b: &[f64]) -> usize {
        let n = b.len();
        let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        let mut x = vec![0.0; n];
        let mut r = b.to_vec();
        let mut z = vec![0.0; n];
        m.apply(&r, &mut z);
        let mut p = z.clone();
        let mut rz = dot(&r, &z);
        let b0 = dot(b, b).sqrt();
        let mut ap = vec![0.0; n];
        for it in 1..500 {
            a.mul(&p, &mut ap);
            let alpha = rz / dot(&p, &ap);
            for k in 0..n {
                x[k] += alpha * p[k];
                r[k] -= alpha * ap[k];
            }
            if dot(&r, &r).sqrt() <= 1e-8 * b0 {
                return it;
            }
            m.apply(&r, &mut z);
            let rz_new = dot(&r, &z);
            for k in 0..n {
                p[k] = z[k] + rz_new / rz * p[k];
            }
            rz = rz_new;
        }
        500
    }

    #[test]
    fn the_galerkin_product_matches_a_dense_one() {
        let a = poisson(5);
        let (agg, count) = aggregate(&a);
        let p = prolongator(&a, &diagonal(&a), &agg, count);
        let coarse = p.transpose().matmul(&a.matmul(&p));
        let dense = |m: &Csr| {
            let mut d = DMatrix::<f64>::zeros(m.nrows(), m.ncols);
            for i in 0..m.nrows() {
                for k in m.ptr[i]..m.ptr[i + 1] {
                    d[(i, m.col[k])] += m.val[k];
                }
            }
            d
        };
        let expect = dense(&p).transpose() * dense(&a) * dense(&p);
        assert!((dense(&coarse) - expect).amax() < 1e-12);
        assert!(count > 1 && count < 25 / 2, "aggregates: {count}");
    }

    /// A multigrid preconditioner's iteration count does not grow with the grid: CG on the
    /// 5-point Laplacian takes about as many iterations at 256² as at 64² (plain CG grows
    /// linearly with m: hundreds here).
    #[test]
    fn iterations_do_not_grow_with_the_grid() {
        let its: Vec<usize> = [64, 256]
            .iter()
            .map(|&m| {
                let a = poisson(m);
                let amg = Amg::new(a.clone()).expect("SPD");
                assert!(amg.depth() >= 3, "a hierarchy at m = {m}");
                let b: Vec<f64> = (0..m * m)
                    .map(|k| ((k * 7919) % 101) as f64 - 50.0)
                    .collect();
                pcg(&a, &amg, &b)
            })
            .collect();
        println!("AMG-CG iterations at 64², 256²: {its:?}");
        assert!(its[1] <= 20, "{its:?}");
        assert!(its[1] as f64 <= 1.5 * its[0] as f64, "{its:?}");
    }
}
