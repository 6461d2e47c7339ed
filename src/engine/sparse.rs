//! Symmetric sparse operators over the neighbour pattern, applied in parallel, for faer's CG.

use super::neighbours::Pairs;
use faer::dyn_stack::{MemStack, StackReq};
use faer::matrix_free::LinOp;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{MatMut, MatRef, Par};
use rayon::prelude::*;

/// Sparsity pattern of a matrix with one row per particle: its neighbours plus the diagonal,
/// rows sorted. Symmetric, so the CSC arrays double as CSR.
#[derive(Default, Clone, Debug)]
pub struct Pattern {
    /// Column start offsets (n + 1).
    pub col_ptr: Vec<usize>,
    /// Row indices, sorted within each column.
    pub row_idx: Vec<usize>,
    /// Index of the diagonal entry of each column.
    pub diag: Vec<usize>,
    /// Matrix entry of each pair of the neighbour list (same order as `Pairs`).
    pub pair_entry: Vec<usize>,
}

impl Pattern {
    /// Pattern of the neighbour list `pairs` with the diagonal inserted.
    pub fn from_pairs<const D: usize>(pairs: &Pairs<D>) -> Self {
        let n = pairs.len();
        let mut p = Pattern {
            col_ptr: Vec::with_capacity(n + 1),
            row_idx: Vec::with_capacity(pairs.count() + n),
            diag: Vec::with_capacity(n),
            pair_entry: vec![0; pairs.count()],
        };
        p.col_ptr.push(0);
        for i in 0..n {
            let mut placed = false;
            for a in pairs.range(i) {
                let j = pairs.j[a] as usize;
                if !placed && j > i {
                    p.diag.push(p.row_idx.len());
                    p.row_idx.push(i);
                    placed = true;
                }
                p.pair_entry[a] = p.row_idx.len();
                p.row_idx.push(j);
            }
            if !placed {
                p.diag.push(p.row_idx.len());
                p.row_idx.push(i);
            }
            p.col_ptr.push(p.row_idx.len());
        }
        p
    }

    /// Number of rows (particles).
    pub fn n(&self) -> usize {
        self.diag.len()
    }

    /// faer view of the matrix with values `val` on this pattern.
    pub fn as_faer<'a>(&'a self, val: &'a [f64]) -> SparseColMatRef<'a, usize, f64> {
        let n = self.n();
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        SparseColMatRef::new(sym, val)
    }
}

/// A symmetric matrix on a `Pattern`, as a faer linear operator (parallel mat-vec).
#[derive(Debug, Clone, Copy)]
pub struct SymOp<'a> {
    /// The pattern.
    pub pattern: &'a Pattern,
    /// Values, one per pattern entry.
    pub val: &'a [f64],
}

impl SymOp<'_> {
    /// y = A x for one column.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        let p = self.pattern;
        y.par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(i, yi)| {
                let mut s = 0.0;
                for k in p.col_ptr[i]..p.col_ptr[i + 1] {
                    s += self.val[k] * x[p.row_idx[k]];
                }
                *yi = s;
            });
    }
}

impl LinOp<f64> for SymOp<'_> {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        self.pattern.n()
    }
    fn ncols(&self) -> usize {
        self.pattern.n()
    }
    fn apply(
        &self,
        mut out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        _par: Par,
        _stack: &mut MemStack,
    ) {
        for c in 0..rhs.ncols() {
            let x = rhs
                .col(c)
                .try_as_col_major()
                .expect("contiguous column")
                .as_slice();
            let y = out
                .as_mut()
                .col_mut(c)
                .try_as_col_major_mut()
                .expect("contiguous column")
                .as_slice_mut();
            self.mul(x, y);
        }
    }
    fn conj_apply(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        self.apply(out, rhs, par, stack)
    }
}
