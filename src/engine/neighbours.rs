//! Periodic cell-list neighbour search producing a CSR list of pairs with their kernel geometry.
//!
//! Cells are keyed by a hashed (linear) index and only occupied cells are stored, sorted, so the
//! cost follows the particles, not the volume of the box.

use super::domain::{PeriodicBox, Vect};
use super::kernel::WendlandC4;
use rayon::prelude::*;

/// Pairs within the kernel support, per particle (CSR), with the geometry every operator needs.
#[derive(Default, Clone, Debug)]
pub struct Pairs<const D: usize> {
    /// offsets[i]..offsets[i+1] are the pairs of particle i.
    pub offsets: Vec<usize>,
    /// Neighbour index j of each pair (j ≠ i).
    pub j: Vec<u32>,
    /// Minimum-image separation r_ij = r_i − r_j (length).
    pub rij: Vec<Vect<D>>,
    /// Kernel value W_ij (1/length^d).
    pub w: Vec<f64>,
    /// ∇_i W_ij (1/length^(d+1)).
    pub grad: Vec<Vect<D>>,
    /// F_ij = r_ij·∇_i W_ij / (r² + η²) (1/length^(d+2)), ≤ 0: the Brookshaw/Morris Laplacian weight.
    pub lap: Vec<f64>,
}

impl<const D: usize> Pairs<D> {
    /// Number of particles the list was built for.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// True when built for no particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Index range of particle i's pairs.
    #[inline]
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }

    /// Total number of (directed) pairs.
    pub fn count(&self) -> usize {
        self.j.len()
    }
}

/// Occupied cells, sorted by key, with the particles of each and, per occupied cell, the 3^D
/// neighbour cells as (member range, periodic image shift), so that no pair needs a rounding.
/// The members' positions are copied in cell order: a candidate scan then reads contiguous
/// memory instead of gathering from wherever the flow has taken each particle.
struct CellList<const D: usize> {
    cell_of: Vec<u32>,
    order: Vec<u32>,
    sorted: Vec<Vect<D>>,
    stencils: Vec<Vec<(u32, u32, Vect<D>)>>,
}

impl<const D: usize> CellList<D> {
    fn build(domain: &PeriodicBox<D>, pos: &[Vect<D>], radius: f64) -> Self {
        let mut ncell = [1i64; D];
        let mut size = Vect::<D>::zeros();
        for k in 0..D {
            ncell[k] = ((domain.length[k] / radius).floor() as i64).max(1);
            size[k] = domain.length[k] / ncell[k] as f64;
        }
        let coords = |r: &Vect<D>| {
            let mut c = [0i64; D];
            for k in 0..D {
                c[k] = ((r[k] / size[k]).floor() as i64).clamp(0, ncell[k] - 1);
            }
            c
        };
        let key_of = |c: &[i64; D]| {
            let mut key = 0u64;
            for k in (0..D).rev() {
                key = key * ncell[k] as u64 + c[k].rem_euclid(ncell[k]) as u64;
            }
            key
        };
        let mut keyed: Vec<(u64, u32)> = pos
            .par_iter()
            .enumerate()
            .map(|(i, r)| (key_of(&coords(r)), i as u32))
            .collect();
        keyed.par_sort_unstable();
        let mut keys = Vec::new();
        let mut starts = Vec::new();
        let mut cell_of = vec![0u32; pos.len()];
        for (n, &(k, i)) in keyed.iter().enumerate() {
            if keys.last() != Some(&k) {
                keys.push(k);
                starts.push(n as u32);
            }
            cell_of[i as usize] = (keys.len() - 1) as u32;
        }
        starts.push(keyed.len() as u32);
        let order: Vec<u32> = keyed.iter().map(|&(_, i)| i).collect();
        let sorted: Vec<Vect<D>> = order.par_iter().map(|&i| pos[i as usize]).collect();
        // One representative particle per occupied cell gives that cell's coordinates.
        let stencils = (0..keys.len())
            .into_par_iter()
            .map(|c| {
                let base = coords(&pos[order[starts[c] as usize] as usize]);
                let total = 3usize.pow(D as u32);
                let mut st = Vec::with_capacity(total);
                for s in 0..total {
                    let mut cc = base;
                    let mut shift = Vect::<D>::zeros();
                    let mut rem = s;
                    for k in 0..D {
                        cc[k] += (rem % 3) as i64 - 1;
                        rem /= 3;
                        if cc[k] < 0 {
                            shift[k] = -domain.length[k];
                        } else if cc[k] >= ncell[k] {
                            shift[k] = domain.length[k];
                        }
                    }
                    // A box of fewer than three cells repeats a cell under two shifts; only one
                    // image can lie within the radius since L > 2·radius is enforced by validation.
                    if let Ok(n) = keys.binary_search(&key_of(&cc)) {
                        st.push((starts[n], starts[n + 1], shift));
                    }
                }
                st
            })
            .collect();
        Self {
            cell_of,
            order,
            sorted,
            stencils,
        }
    }

    /// Visit every candidate j ≠ i with its separation r_i − r_j (nearest image).
    #[inline]
    fn for_candidates(&self, pos: &[Vect<D>], i: usize, mut f: impl FnMut(u32, Vect<D>)) {
        let ri = pos[i];
        for &(a, b, shift) in &self.stencils[self.cell_of[i] as usize] {
            let (a, b) = (a as usize, b as usize);
            for (&j, rj) in self.order[a..b].iter().zip(&self.sorted[a..b]) {
                if j as usize != i {
                    f(j, ri - rj - shift);
                }
            }
        }
    }
}

/// Split `data` into consecutive mutable slices at `offsets` (offsets[0] = 0, last = len).
pub(crate) fn split_at_offsets<'a, T>(
    mut data: &'a mut [T],
    offsets: &[usize],
) -> Vec<&'a mut [T]> {
    let mut out = Vec::with_capacity(offsets.len().saturating_sub(1));
    for w in offsets.windows(2) {
        let (head, tail) = data.split_at_mut(w[1] - w[0]);
        out.push(head);
        data = tail;
    }
    out
}

/// Build all pairs closer than the kernel support, with their kernel geometry; η² = eta2 (length²).
pub fn build_pairs<const D: usize>(
    domain: &PeriodicBox<D>,
    kernel: &WendlandC4<D>,
    eta2: f64,
    pos: &[Vect<D>],
    pairs: &mut Pairs<D>,
) {
    let radius = kernel.support();
    // Pairs at the support radius carry W = ∇W = 0; a lattice with 2h a whole number of
    // spacings puts neighbours exactly there, where rounding (which depends on where the lattice
    // sits in the box) would decide whether they count. Leaving them out keeps the neighbour
    // set a property of the particle arrangement alone.
    let r2max = radius * radius * (1.0 - 1e-9);
    let cells = CellList::build(domain, pos, radius);
    let n = pos.len();

    let counts: Vec<usize> = (0..n)
        .into_par_iter()
        .map(|i| {
            let mut c = 0;
            cells.for_candidates(pos, i, |_, d| c += (d.norm_squared() < r2max) as usize);
            c
        })
        .collect();

    pairs.offsets.clear();
    pairs.offsets.reserve(n + 1);
    pairs.offsets.push(0);
    let mut acc = 0;
    for c in &counts {
        acc += c;
        pairs.offsets.push(acc);
    }
    pairs.j.resize(acc, 0);
    pairs.rij.resize(acc, Vect::<D>::zeros());
    pairs.w.resize(acc, 0.0);
    pairs.grad.resize(acc, Vect::<D>::zeros());
    pairs.lap.resize(acc, 0.0);

    let js = split_at_offsets(&mut pairs.j, &pairs.offsets);
    let rs = split_at_offsets(&mut pairs.rij, &pairs.offsets);
    let ws = split_at_offsets(&mut pairs.w, &pairs.offsets);
    let gs = split_at_offsets(&mut pairs.grad, &pairs.offsets);
    let ls = split_at_offsets(&mut pairs.lap, &pairs.offsets);
    js.into_par_iter()
        .zip(rs)
        .zip(ws)
        .zip(gs)
        .zip(ls)
        .enumerate()
        .for_each_init(
            Vec::new,
            |found: &mut Vec<(u32, Vect<D>)>, (i, ((((jv, rv), wv), gv), lv))| {
                found.clear();
                cells.for_candidates(pos, i, |j, d| {
                    if d.norm_squared() < r2max {
                        found.push((j, d));
                    }
                });
                // Sorted neighbours give a reproducible summation order and a sorted sparse pattern.
                found.sort_unstable_by_key(|e| e.0);
                for (a, &(j, d)) in found.iter().enumerate() {
                    let r2 = d.norm_squared();
                    let r = r2.sqrt();
                    let dwr = kernel.dw_dr_over_r(r);
                    jv[a] = j;
                    rv[a] = d;
                    wv[a] = kernel.w(r);
                    gv[a] = d * dwr;
                    lv[a] = r2 * dwr / (r2 + eta2);
                }
            },
        );
}
