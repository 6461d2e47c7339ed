//! Symmetric sparse operators over the neighbour pattern, applied in parallel (`cg.rs`).

use super::neighbours::{split_at_offsets, Pairs};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use rayon::prelude::*;

/// Sparsity pattern of a matrix with one row per particle: its neighbours plus the diagonal,
/// rows sorted. Symmetric, so the CSC arrays double as CSR.
#[derive(Default, Clone, Debug)]
pub struct Pattern {
    /// Column start offsets (n + 1).
    pub col_ptr: Vec<usize>,
    /// Row indices, sorted within each column.
    pub row_idx: Vec<usize>,
    /// The same row indices in 32 bits, for the mat-vec: a third fewer bytes an entry to read.
    pub row32: Vec<u32>,
    /// Index of the diagonal entry of each column.
    pub diag: Vec<usize>,
    /// Matrix entry of each pair of the neighbour list (same order as `Pairs`).
    pub pair_entry: Vec<usize>,
}

impl Pattern {
    /// Pattern of the neighbour list `pairs` with the diagonal inserted.
    pub fn from_pairs<const D: usize>(pairs: &Pairs<D>) -> Self {
        let mut p = Pattern::default();
        p.rebuild(pairs);
        p
    }

    /// Make this the pattern of `pairs`, reusing the buffers. Column i holds particle i's
    /// pairs plus its diagonal, so it starts at offsets[i] + i and every column can be
    /// filled on its own thread.
    pub fn rebuild<const D: usize>(&mut self, pairs: &Pairs<D>) {
        let n = pairs.len();
        let m = pairs.count();
        self.col_ptr.clear();
        self.col_ptr
            .extend(pairs.offsets.iter().enumerate().map(|(i, &o)| o + i));
        self.row_idx.resize(m + n, 0);
        self.row32.resize(m + n, 0);
        self.diag.resize(n, 0);
        self.pair_entry.resize(m, 0);
        let rows = split_at_offsets(&mut self.row_idx, &self.col_ptr);
        let rows32 = split_at_offsets(&mut self.row32, &self.col_ptr);
        let entries = split_at_offsets(&mut self.pair_entry, &pairs.offsets);
        rows.into_par_iter()
            .zip(rows32)
            .zip(entries)
            .zip(self.diag.par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .for_each(|(i, (((row, row32), entry), diag))| {
                let base = pairs.offsets[i] + i;
                let js = &pairs.j[pairs.range(i)];
                // The neighbours are sorted: the diagonal goes before the first j > i.
                let below = js.partition_point(|&j| (j as usize) < i);
                for (a, &j) in js.iter().enumerate() {
                    let slot = a + usize::from(a >= below);
                    row[slot] = j as usize;
                    row32[slot] = j;
                    entry[a] = base + slot;
                }
                row[below] = i;
                row32[below] = i as u32;
                *diag = base + below;
            });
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

/// A symmetric matrix on a `Pattern` and its parallel mat-vec.
#[derive(Debug, Clone, Copy)]
pub struct SymOp<'a> {
    /// The pattern.
    pub pattern: &'a Pattern,
    /// Values, one per pattern entry.
    pub val: &'a [f64],
}

impl SymOp<'_> {
    /// Values and 32-bit columns of row i.
    #[inline]
    fn row(&self, i: usize) -> (&[f64], &[u32]) {
        let r = self.pattern.col_ptr[i]..self.pattern.col_ptr[i + 1];
        (&self.val[r.clone()], &self.pattern.row32[r])
    }

    /// y = A x for one column. Two rows at a time: each row's sum is one chain of dependent
    /// additions, in entry order (so the result is that of the plain loop), and two chains
    /// in flight hide each other's latency.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        const CHUNK: usize = 256;
        y.par_chunks_mut(CHUNK).enumerate().for_each(|(c, yc)| {
            let first = c * CHUNK;
            for (k, y2) in yc.chunks_mut(2).enumerate() {
                let i = first + 2 * k;
                if let [ya, yb] = y2 {
                    (*ya, *yb) = row_pair(self.row(i), self.row(i + 1), x);
                } else {
                    y2[0] = row_pair(self.row(i), (&[], &[]), x).0;
                }
            }
        });
    }

    /// y_k = A x_k for K columns (a velocity's components) in one pass over the matrix, each
    /// sum in entry order as in `mul`.
    pub fn mul_cols<const K: usize>(&self, x: [&[f64]; K], y: [&mut [f64]; K]) {
        const CHUNK: usize = 256;
        let blocks = self.pattern.n().div_ceil(CHUNK);
        let mut chunks = y.map(|v| v.chunks_mut(CHUNK));
        let blocks: Vec<[&mut [f64]; K]> = (0..blocks)
            .map(|_| std::array::from_fn(|k| chunks[k].next().expect("one chunk per block")))
            .collect();
        blocks.into_par_iter().enumerate().for_each(|(c, mut yb)| {
            for r in 0..yb[0].len() {
                let (v, cols) = self.row(c * CHUNK + r);
                let mut s = [0.0; K];
                for (&a, &j) in v.iter().zip(cols) {
                    for (sk, xk) in s.iter_mut().zip(&x) {
                        *sk += a * xk[j as usize];
                    }
                }
                for (yk, sk) in yb.iter_mut().zip(s) {
                    yk[r] = sk;
                }
            }
        });
    }
}

/// (Σ_k a_k x[c_k], Σ_k b_k x[d_k]) for rows a and b, each summed in entry order.
#[inline]
fn row_pair(a: (&[f64], &[u32]), b: (&[f64], &[u32]), x: &[f64]) -> (f64, f64) {
    let m = a.0.len().min(b.0.len());
    let (mut sa, mut sb) = (0.0, 0.0);
    let both = a.0[..m]
        .iter()
        .zip(&a.1[..m])
        .zip(b.0[..m].iter().zip(&b.1[..m]));
    for ((&va, &ca), (&vb, &cb)) in both {
        sa += va * x[ca as usize];
        sb += vb * x[cb as usize];
    }
    for (&va, &ca) in a.0[m..].iter().zip(&a.1[m..]) {
        sa += va * x[ca as usize];
    }
    for (&vb, &cb) in b.0[m..].iter().zip(&b.1[m..]) {
        sb += vb * x[cb as usize];
    }
    (sa, sb)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pairs with the neighbour lists `lists` (sorted), geometry left at zero.
    fn pairs_of(lists: &[&[u32]]) -> Pairs<2> {
        let mut p = Pairs::<2>::default();
        p.offsets.push(0);
        for l in lists {
            p.j.extend_from_slice(l);
            p.offsets.push(p.j.len());
        }
        p
    }

    /// Every column is its sorted neighbours with the diagonal inserted, and `diag` and
    /// `pair_entry` point at i and at each pair's j, also when a larger pattern is reused.
    #[test]
    fn columns_are_the_sorted_neighbours_and_the_diagonal() {
        let lists: [&[u32]; 5] = [&[1, 3], &[0, 2, 3, 4], &[1], &[0, 1, 4], &[1, 3]];
        let pairs = pairs_of(&lists);
        let mut reused = Pattern::from_pairs(&pairs_of(&[&[1, 2, 3], &[0, 2, 3], &[0], &[]]));
        reused.rebuild(&pairs);
        for p in [Pattern::from_pairs(&pairs), reused] {
            assert_eq!(p.n(), 5);
            for (i, l) in lists.iter().enumerate() {
                let mut want: Vec<usize> = l.iter().map(|&j| j as usize).collect();
                want.push(i);
                want.sort_unstable();
                let col = &p.row_idx[p.col_ptr[i]..p.col_ptr[i + 1]];
                assert_eq!(col, want.as_slice(), "column {i}");
                assert_eq!(p.row_idx[p.diag[i]], i);
                for a in pairs.range(i) {
                    assert_eq!(p.row_idx[p.pair_entry[a]], pairs.j[a] as usize);
                    assert!((p.col_ptr[i]..p.col_ptr[i + 1]).contains(&p.pair_entry[a]));
                }
            }
            assert_eq!(*p.col_ptr.last().unwrap(), p.row_idx.len());
            let wide: Vec<usize> = p.row32.iter().map(|&r| r as usize).collect();
            assert_eq!(wide, p.row_idx);
        }
    }

    /// The mat-vec equals the dense product, summed in the same order, for an odd number of
    /// rows (the pairwise loop's lone last row) and rows of unequal length.
    #[test]
    fn the_mat_vec_is_the_dense_product() {
        let lists: [&[u32]; 5] = [&[1, 3], &[0, 2, 3, 4], &[1], &[0, 1, 4], &[1, 3]];
        let p = Pattern::from_pairs(&pairs_of(&lists));
        let val: Vec<f64> = (0..p.row_idx.len()).map(|k| 0.3 + 0.7 * k as f64).collect();
        let x = [1.5, -2.0, 0.25, 3.0, -0.5];
        let mut dense = [[0.0; 5]; 5];
        for (i, row) in dense.iter_mut().enumerate() {
            for k in p.col_ptr[i]..p.col_ptr[i + 1] {
                row[p.row_idx[k]] = val[k];
            }
        }
        let mut y = [0.0; 5];
        SymOp {
            pattern: &p,
            val: &val,
        }
        .mul(&x, &mut y);
        for (i, (row, &yi)) in dense.iter().zip(&y).enumerate() {
            let want = row
                .iter()
                .zip(&x)
                .filter(|(&a, _)| a != 0.0)
                .fold(0.0, |s, (&a, &xj)| s + a * xj);
            assert_eq!(yi, want, "row {i}");
        }
        // Two columns in one pass give each column's single mat-vec exactly.
        let x1 = [0.5, 4.0, -1.25, 2.0, 7.0];
        let op = SymOp {
            pattern: &p,
            val: &val,
        };
        let (mut z0, mut z1, mut y1) = ([0.0; 5], [0.0; 5], [0.0; 5]);
        op.mul(&x1, &mut y1);
        op.mul_cols([&x, &x1], [&mut z0, &mut z1]);
        assert_eq!((z0, z1), (y, y1));
        // And three.
        let x2 = [-3.0, 0.25, 1.5, -0.75, 2.5];
        let (mut y2, mut w0, mut w1, mut w2) = ([0.0; 5], [0.0; 5], [0.0; 5], [0.0; 5]);
        op.mul(&x2, &mut y2);
        op.mul_cols([&x, &x1, &x2], [&mut w0, &mut w1, &mut w2]);
        assert_eq!((w0, w1, w2), (y, y1, y2));
    }
}
