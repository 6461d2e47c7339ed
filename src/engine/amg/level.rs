//! One level of the AMG hierarchy and its hybrid block Gauss–Seidel smoother (module doc of
//! `amg.rs`), on compressed rows with 32-bit columns and values.

use super::{Csr, BLOCK_ROWS};
use rayon::prelude::*;

/// One level of the hierarchy: its matrix split into the diagonal, the off-diagonal part
/// within each row's smoother block (columns local to the block) and the part between blocks
/// (32-bit columns: the cycle is bound by memory traffic), and the prolongator from the next
/// coarser level with its transpose, the restriction, both applied as gathers.
#[derive(Clone, Debug)]
pub(super) struct Level {
    pub(super) diag: Vec<f64>,
    pub(super) inner: Lean,
    pub(super) between: Lean,
    /// Block k holds rows starts[k]..starts[k + 1].
    pub(super) starts: Vec<usize>,
    pub(super) p: Lean,
    pub(super) r: Lean,
}

impl Level {
    pub(super) fn new(a: &Csr, diag: Vec<f64>, p: &Csr, r: &Csr) -> Self {
        let n = a.nrows();
        let blocks = (n / BLOCK_ROWS).max(1);
        let starts: Vec<usize> = (0..=blocks).map(|k| k * n / blocks).collect();
        let block = |i: usize| starts.partition_point(|&s| s <= i) - 1;
        // Four independent copies: built side by side.
        let ((inner, between), (p, r)) = rayon::join(
            || {
                rayon::join(
                    || {
                        Lean::mapped(a, |i, j| {
                            let b = block(i);
                            (i != j && block(j) == b).then(|| j - starts[b])
                        })
                    },
                    || Lean::mapped(a, |i, j| (block(j) != block(i)).then_some(j)),
                )
            },
            || {
                rayon::join(
                    || Lean::mapped(p, |_, j| Some(j)),
                    || Lean::mapped(r, |_, j| Some(j)),
                )
            },
        );
        Level {
            diag,
            inner,
            between,
            starts,
            p,
            r,
        }
    }

    /// The rows of x, cut at the block boundaries.
    pub(super) fn blocks_of<'a>(&self, mut x: &'a mut [f64]) -> Vec<&'a mut [f64]> {
        let mut out = Vec::with_capacity(self.starts.len() - 1);
        for w in self.starts.windows(2) {
            let (head, tail) = x.split_at_mut(w[1] - w[0]);
            out.push(head);
            x = tail;
        }
        out
    }

    /// One hybrid Gauss–Seidel sweep on A x = b, forward or backward within each block, the
    /// other blocks' values taken from `old` (none: they are zero).
    pub(super) fn sweep(&self, b: &[f64], x: &mut [f64], old: Option<&[f64]>, backward: bool) {
        let starts = &self.starts;
        self.blocks_of(x)
            .into_par_iter()
            .enumerate()
            .for_each(|(k, xb)| {
                let (s, len) = (starts[k], xb.len());
                let mut row = |l: usize| {
                    let i = s + l;
                    let mut v = b[i] - self.inner.row_dot(i, xb);
                    if let Some(old) = old {
                        v -= self.between.row_dot(i, old);
                    }
                    xb[l] = v / self.diag[i];
                };
                if backward {
                    (0..len).rev().for_each(&mut row);
                } else {
                    (0..len).for_each(&mut row);
                }
            });
    }

    /// b − A x.
    pub(super) fn residual(&self, b: &[f64], x: &[f64]) -> Vec<f64> {
        let mut res = vec![0.0; b.len()];
        let starts = &self.starts;
        self.blocks_of(&mut res)
            .into_par_iter()
            .enumerate()
            .for_each(|(k, rb)| {
                let s = starts[k];
                let xb = &x[s..starts[k + 1]];
                for (l, r) in rb.iter_mut().enumerate() {
                    let i = s + l;
                    *r = b[i]
                        - self.diag[i] * x[i]
                        - self.inner.row_dot(i, xb)
                        - self.between.row_dot(i, x);
                }
            });
        res
    }
}

/// Compressed rows with 32-bit columns and values, for the cycle: a preconditioner needs no
/// more precision, and the cycle is bound by the bytes it reads. The rounded matrix is still
/// symmetric, so the V-cycle stays a symmetric operator.
#[derive(Clone, Debug)]
pub(super) struct Lean {
    pub(super) ptr: Vec<usize>,
    pub(super) col: Vec<u32>,
    pub(super) val: Vec<f32>,
}

impl Lean {
    /// The entries (i, j) of `a` that `column` keeps, stored at the column it returns.
    pub(super) fn mapped(a: &Csr, column: impl Fn(usize, usize) -> Option<usize>) -> Self {
        let mut l = Lean {
            ptr: vec![0],
            col: Vec::with_capacity(a.col.len()),
            val: Vec::with_capacity(a.val.len()),
        };
        for i in 0..a.nrows() {
            for k in a.ptr[i]..a.ptr[i + 1] {
                if let Some(c) = column(i, a.col[k]) {
                    l.col.push(c as u32);
                    l.val.push(a.val[k] as f32);
                }
            }
            l.ptr.push(l.col.len());
        }
        l
    }

    pub(super) fn nrows(&self) -> usize {
        self.ptr.len() - 1
    }

    /// Σ_k a_ik x_k over row i, in four partial sums: one running sum would be a chain of
    /// dependent additions, and in a Gauss–Seidel sweep nothing else can overlap it.
    #[inline]
    pub(super) fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let (s, e) = (self.ptr[i], self.ptr[i + 1]);
        let (col, val) = (&self.col[s..e], &self.val[s..e]);
        let mut acc = [0.0f64; 4];
        let mut cc = col.chunks_exact(4);
        let mut vc = val.chunks_exact(4);
        for (c4, v4) in (&mut cc).zip(&mut vc) {
            for k in 0..4 {
                acc[k] += v4[k] as f64 * x[c4[k] as usize];
            }
        }
        let tail: f64 = cc
            .remainder()
            .iter()
            .zip(vc.remainder())
            .map(|(&c, &v)| v as f64 * x[c as usize])
            .sum();
        (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
    }
}
