//! The consistent Laplacian of the viscous term's deferred correction: exact for every
//! quadratic field on any particle arrangement (sheared, disordered), where the symmetric
//! renormalised matrix is exact only for a lattice's isotropic part.
//!
//! L_i f = 2V Σ_j F_ij s_ij [(f_i − f_j) − r_ij·(∇f)_i] with s_ij = e_ijᵀ B_i e_ij (e = r/|r|).
//! For a quadratic f the bracket is −½ r_ijᵀ H r_ij, so L_i f = B_i : T_i : H with
//! T_i = −V Σ_j F_ij r_ij² e⊗e⊗e⊗e; B_i solves B_i : T_i = I (D(D+1)/2 equations), which
//! makes L_i f = tr H. On an isotropic support B_i = c_i I, the scalar renormalisation.

use super::domain::Vect;
use super::kernel::WendlandC4;
use super::neighbours::Pairs;
use nalgebra::{Const, DimMin, SMatrix, SVector};
use rayon::prelude::*;
use std::ops::{AddAssign, Mul, Sub};

/// The symmetric index pairs (a, b), a ≤ b, of a D×D tensor and their multiplicity (1 or 2),
/// in the first K = D(D+1)/2 entries.
fn sym_pairs<const D: usize, const K: usize>() -> [(usize, usize, f64); K] {
    let mut v = [(0, 0, 0.0); K];
    let mut n = 0;
    for a in 0..D {
        v[n] = (a, a, 1.0);
        n += 1;
    }
    for a in 0..D {
        for b in a + 1..D {
            v[n] = (a, b, 2.0);
            n += 1;
        }
    }
    debug_assert_eq!(n, K);
    v
}

/// B_i of every particle (dimensionless, the tensor that replaces the scalar c_i). Falls back
/// to `fallback_c` I where the moment system is singular (too few neighbours).
pub fn laplacian_tensor<const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    fallback_c: &[f64],
    out: &mut Vec<SMatrix<f64, D, D>>,
) {
    out.clear();
    out.resize(pairs.len(), SMatrix::zeros());
    // The system's size K = D(D+1)/2 as a constant, so every particle's solve stays on the
    // stack (a heap matrix a particle and a vector a pair cost 0.8 µs a particle-step).
    match D {
        1 => tensors::<D, 1>(pairs, volume, fallback_c, out),
        2 => tensors::<D, 3>(pairs, volume, fallback_c, out),
        3 => tensors::<D, 6>(pairs, volume, fallback_c, out),
        _ => unreachable!("the engine runs in 1, 2 or 3 dimensions"),
    }
}

/// `laplacian_tensor` with K = D(D+1)/2 symmetric components.
fn tensors<const D: usize, const K: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    fallback_c: &[f64],
    out: &mut [SMatrix<f64, D, D>],
) where
    Const<K>: DimMin<Const<K>, Output = Const<K>>,
{
    let sym = sym_pairs::<D, K>();
    out.par_iter_mut().enumerate().for_each(|(i, b)| {
        // t[(ab)(cd)] = −V Σ_j F r² q_ab q_cd, q = e⊗e in symmetric components.
        let mut t = SMatrix::<f64, K, K>::zeros();
        for a in pairs.range(i) {
            let r = pairs.rij[a];
            let r2 = r.norm_squared();
            if r2 == 0.0 {
                continue;
            }
            let q = SVector::<f64, K>::from_fn(|u, _| r[sym[u].0] * r[sym[u].1] / r2);
            let f = -volume * pairs.lap[a] * r2;
            for u in 0..K {
                for v in 0..K {
                    t[(u, v)] += f * q[u] * q[v];
                }
            }
        }
        // Row (cd): Σ_(ab) mult_ab B_ab t[(ab)(cd)] = δ_cd.
        let m = SMatrix::<f64, K, K>::from_fn(|row, col| sym[col].2 * t[(col, row)]);
        let rhs = SVector::<f64, K>::from_fn(|u, _| f64::from(sym[u].0 == sym[u].1));
        let solved = m
            .lu()
            .solve(&rhs)
            .filter(|s| s.iter().all(|x| x.is_finite()));
        *b = match solved {
            Some(s) => {
                let mut bm = SMatrix::<f64, D, D>::zeros();
                for (u, &(x, y, _)) in sym.iter().enumerate() {
                    bm[(x, y)] = s[u];
                    bm[(y, x)] = s[u];
                }
                bm
            }
            None => SMatrix::<f64, D, D>::identity() * fallback_c[i],
        };
    });
}

/// The consistent Laplacian's difference from the symmetric matrix (∇²u's units):
/// δ_i = 2V Σ_j F_ij [(s_ij − c̄_ij)(u_i − u_j) − s_ij (∇u)_i r_ij], where the matrix is
/// 2V Σ_j c̄_ij F_ij (u_i − u_j) with c̄_ij = (c_i + c_j)/2 (`c`, when `symmetric`) or 1, and
/// `grad` is the corrected ∇u. Added to the matrix's Laplacian it gives the consistent one.
pub fn laplacian_moment_defect<const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    tensor: &[SMatrix<f64, D, D>],
    c: Option<&[f64]>,
    grad: &[SMatrix<f64, D, D>],
    u: &[Vect<D>],
    out: &mut [Vect<D>],
) {
    let along = |i: usize, r: &Vect<D>| grad[i] * r;
    defect(pairs, volume, tensor, c, u, along, Vect::<D>::zeros(), out);
}

/// δ_i for values of any kind; `along(i, r)` is (∇f)_i r.
#[allow(clippy::too_many_arguments)]
fn defect<T, const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    tensor: &[SMatrix<f64, D, D>],
    c: Option<&[f64]>,
    f: &[T],
    along: impl Fn(usize, &Vect<D>) -> T + Sync,
    zero: T,
    out: &mut [T],
) where
    T: Copy + Send + Sync + Sub<Output = T> + Mul<f64, Output = T> + AddAssign,
{
    out.par_iter_mut().enumerate().for_each(|(i, d)| {
        let mut sum = zero;
        for a in pairs.range(i) {
            let j = pairs.j[a] as usize;
            let r = pairs.rij[a];
            let r2 = r.norm_squared();
            if r2 == 0.0 {
                continue;
            }
            let s = (r.transpose() * tensor[i] * r)[(0, 0)] / r2;
            let cbar = c.map_or(1.0, |c| 0.5 * (c[i] + c[j]));
            sum += ((f[i] - f[j]) * (s - cbar) - along(i, &r) * s) * pairs.lap[a];
        }
        *d = sum * (2.0 * volume);
    });
}

/// The fourth-order correction's coefficient γh² (length²) and the Laplacian's largest
/// eigenvalue on the lattice (1/length²), from sums of F = −W′/r over the cubic lattice of
/// spacing `l0`. A Laplacian exact for quadratics gets a smooth mode e^{ik·x} as
/// −k²(1 − γ(kh)²): its fourth moment, ΣF (k·r)⁴/24 against ΣF (k·r)²/2, averaged over the
/// directions of k, gives γh² = ΣF r⁴ / (4(D+2) ΣF r²). So ∇²u = L u − γh² L(L u) + O(h⁴) on
/// the smooth part (README, "Fourth-order viscous Laplacian"). The largest eigenvalue is the
/// symbol C Σ F (1 − cos k·r) at the lattice's corner mode k = (π/L0, …), the checkerboard,
/// 2C Σ_{odd} F over the sites with an odd index sum (C = 2D/ΣF r², the normalisation; a
/// scan over k finds no larger value at h = 1.2–2 L0 in 2D).
pub fn fourth_order_coefficient<const D: usize>(kernel: &WendlandC4<D>, l0: f64) -> (f64, f64) {
    let m = (kernel.support() / l0).ceil() as i64 + 1;
    let (mut odd, mut f2, mut f4) = (0.0, 0.0, 0.0);
    let side = (2 * m + 1) as usize;
    for cell in 0..side.pow(D as u32) {
        let (mut r2, mut sum) = (0.0, 0i64);
        let mut c = cell;
        for _ in 0..D {
            let k = (c % side) as i64 - m;
            c /= side;
            let x = k as f64 * l0;
            r2 += x * x;
            sum += k;
        }
        if r2 == 0.0 {
            continue;
        }
        let f = -kernel.dw_dr_over_r(r2.sqrt());
        if sum % 2 != 0 {
            odd += f;
        }
        f2 += f * r2;
        f4 += f * r2 * r2;
    }
    let d = D as f64;
    (f4 / (4.0 * (d + 2.0) * f2), 2.0 * (2.0 * d / f2) * odd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fourth_order_coefficient_and_the_largest_eigenvalue_match_the_lattice_symbol() {
        // Independent references (a Python sum over the lattice, F = −W′/r): γh² = 0.1203 L0²
        // and 0.0917 L0² at h = 1.5 and 1.3 L0, and the symbol's largest value over a 61 × 61
        // scan of k, 3.8526 and 4.9211 / L0².
        for (h, gamma, lambda) in [(1.5, 0.1203, 3.8526), (1.3, 0.0917, 4.9211)] {
            let l0 = 0.02;
            let (g, l) = fourth_order_coefficient(&WendlandC4::<2>::new(h * l0), l0);
            assert!((g / (l0 * l0) / gamma - 1.0).abs() < 1e-3, "{h}: {g}");
            assert!((l * l0 * l0 / lambda - 1.0).abs() < 1e-4, "{h}: {l}");
        }
    }
}
