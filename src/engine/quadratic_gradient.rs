//! The quadratic-consistent pair gradient: weights ψ_ij with (∇f)_i = Σ_j (f_j − f_i) ψ_ij
//! exact for every quadratic f on any particle arrangement.
//!
//! The kernel-gradient correction L_i makes the gradient exact for linear fields only: on a
//! disordered arrangement the second moments Σ_j V r r ∇W do not vanish, so a quadratic field's
//! gradient is wrong by O(h |∇∇f|) and a projection built on it converges at first order. Here
//! ψ_ij comes from the weighted least-squares fit of f_j − f_i by a linear and a quadratic term
//! in d = (x_j − x_i)/h with weights V W_ij: with φ(d) = (d, d_a d_b for a ≤ b) and the moment
//! matrix M_i = Σ_j V W_ij φ φᵀ, ψ_ij = V W_ij [M_i⁻¹ φ(d_ij)]_(0..D) / h. For f_j − f_i = φ·c
//! exactly, Σ_j (f_j − f_i) ψ_ij = [M⁻¹ M c]_(0..D) / h, the gradient.

use super::domain::Vect;
use super::neighbours::Pairs;
use nalgebra::{DMatrix, DVector, SMatrix};
use rayon::prelude::*;

/// Smallest accepted ratio of the moment matrix's smallest to largest Cholesky pivot, squared:
/// below it (a particle with too few or too one-sided neighbours for five, or nine, fitted
/// coefficients) the fit would amplify noise, and the particle keeps the linear correction.
const MIN_PIVOT_RATIO2: f64 = 1e-8;

/// The pair weights ψ_ij (1/length), one per directed pair in pair order: the quadratic fit
/// where its moment matrix is well conditioned, else V L_i ∇_i W_ij with the linear correction.
pub fn quadratic_weights<const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    h: f64,
    linear: &[SMatrix<f64, D, D>],
    out: &mut Vec<Vect<D>>,
) {
    let m = D + D * (D + 1) / 2;
    let basis = |r: &Vect<D>| -> DVector<f64> {
        // d = (x_j − x_i)/h = −r_ij/h.
        let d = -r / h;
        let mut phi = DVector::zeros(m);
        for a in 0..D {
            phi[a] = d[a];
        }
        let mut k = D;
        for a in 0..D {
            for b in a..D {
                phi[k] = d[a] * d[b];
                k += 1;
            }
        }
        phi
    };
    out.clear();
    out.resize(pairs.count(), Vect::<D>::zeros());
    let chunks = super::neighbours::split_at_offsets(out, &pairs.offsets);
    chunks.into_par_iter().enumerate().for_each(|(i, psi)| {
        let range = pairs.range(i);
        let mut mm = DMatrix::<f64>::zeros(m, m);
        for a in range.clone() {
            let phi = basis(&pairs.rij[a]);
            mm.ger(volume * pairs.w[a], &phi, &phi, 1.0);
        }
        let conditioned = mm.clone().cholesky().filter(|c| {
            let l = c.l_dirty();
            let (lo, hi) = (0..m).fold((f64::INFINITY, 0.0_f64), |(lo, hi), k| {
                (lo.min(l[(k, k)]), hi.max(l[(k, k)]))
            });
            lo * lo >= MIN_PIVOT_RATIO2 * hi * hi
        });
        match conditioned {
            Some(chol) => {
                for (p, a) in psi.iter_mut().zip(range) {
                    let c = chol.solve(&basis(&pairs.rij[a]));
                    let scale = volume * pairs.w[a] / h;
                    *p = Vect::<D>::from_fn(|k, _| c[k] * scale);
                }
            }
            None => {
                for (p, a) in psi.iter_mut().zip(range) {
                    *p = linear[i] * pairs.grad[a] * volume;
                }
            }
        }
    });
}

/// Gradient over density (∇f)_i / ρ = Σ_j (f_j − f_i) ψ_ij / ρ (f's units per length).
pub fn gradient<const D: usize>(
    pairs: &Pairs<D>,
    psi: &[Vect<D>],
    density: f64,
    f: &[f64],
    out: &mut [Vect<D>],
) {
    out.par_iter_mut().enumerate().for_each(|(i, g)| {
        let mut s = Vect::<D>::zeros();
        for a in pairs.range(i) {
            s += psi[a] * (f[pairs.j[a] as usize] - f[i]);
        }
        *g = s / density;
    });
}

/// Divergence (∇·u)_i = Σ_j (u_j − u_i)·ψ_ij (1/time).
pub fn divergence<const D: usize>(
    pairs: &Pairs<D>,
    psi: &[Vect<D>],
    u: &[Vect<D>],
    out: &mut [f64],
) {
    out.par_iter_mut().enumerate().for_each(|(i, d)| {
        let mut s = 0.0;
        for a in pairs.range(i) {
            s += (u[pairs.j[a] as usize] - u[i]).dot(&psi[a]);
        }
        *d = s;
    });
}

/// Velocity gradient ∂u_a/∂x_b = Σ_j (u_j − u_i) ⊗ ψ_ij (1/time).
pub fn velocity_gradient<const D: usize>(
    pairs: &Pairs<D>,
    psi: &[Vect<D>],
    u: &[Vect<D>],
    out: &mut [SMatrix<f64, D, D>],
) {
    out.par_iter_mut().enumerate().for_each(|(i, g)| {
        let mut s = SMatrix::<f64, D, D>::zeros();
        for a in pairs.range(i) {
            s += (u[pairs.j[a] as usize] - u[i]) * psi[a].transpose();
        }
        *g = s;
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::domain::PeriodicBox;
    use crate::engine::kernel::WendlandC4;
    use crate::engine::neighbours::build_pairs;
    use crate::engine::operators::gradient_correction;

    /// A jittered lattice in a large box (the field is not periodic, so interior particles
    /// only are compared), its pairs and both corrections.
    fn disordered(n: usize, jitter: f64) -> (Vec<Vect<2>>, Pairs<2>, f64, Vec<Vect<2>>) {
        let l0 = 1.0 / n as f64;
        let kernel = WendlandC4::<2>::new(1.3 * l0);
        let domain = PeriodicBox::new(Vect::<2>::new(1.0, 1.0));
        // A deterministic scramble: no RNG dependency, different offsets on every particle.
        let mut pos = Vec::new();
        for a in 0..n {
            for b in 0..n {
                let s = ((a * 7919 + b * 104_729) % 1000) as f64 / 1000.0 - 0.5;
                let t = ((a * 15_485_863 + b * 32_452_843) % 997) as f64 / 997.0 - 0.5;
                pos.push(Vect::<2>::new(
                    (a as f64 + 0.5 + jitter * s) * l0,
                    (b as f64 + 0.5 + jitter * t) * l0,
                ));
            }
        }
        let mut pairs = Pairs::default();
        build_pairs(
            &domain,
            &kernel,
            0.01 * kernel.h * kernel.h,
            &pos,
            &mut pairs,
        );
        let volume = l0 * l0;
        let mut lin = Vec::new();
        gradient_correction(&pairs, volume, &mut lin);
        let mut psi = Vec::new();
        quadratic_weights(&pairs, volume, kernel.h, &lin, &mut psi);
        (pos, pairs, volume, psi)
    }

    #[test]
    fn reproduces_a_quadratic_gradient_on_a_disordered_arrangement() {
        let (pos, pairs, _, psi) = disordered(40, 0.6);
        // Far from the box's seam the minimum image equals the plain difference.
        let f: Vec<f64> = pos
            .iter()
            .map(|r| {
                1.0 + 2.0 * r[0] - 3.0 * r[1] + 5.0 * r[0] * r[0] - 4.0 * r[0] * r[1]
                    + 7.0 * r[1] * r[1]
            })
            .collect();
        let mut g = vec![Vect::<2>::zeros(); pos.len()];
        gradient(&pairs, &psi, 1.0, &f, &mut g);
        let mut worst: f64 = 0.0;
        for (r, gi) in pos.iter().zip(&g) {
            if (0.2..0.8).contains(&r[0]) && (0.2..0.8).contains(&r[1]) {
                let exact = Vect::<2>::new(
                    2.0 + 10.0 * r[0] - 4.0 * r[1],
                    -3.0 - 4.0 * r[0] + 14.0 * r[1],
                );
                worst = worst.max((gi - exact).norm() / exact.norm());
            }
        }
        // Exact up to rounding of the 5×5 solve.
        assert!(worst < 1e-10, "worst relative gradient error {worst:e}");
    }

    #[test]
    fn the_linear_correction_misses_what_the_quadratic_fit_gets() {
        // The same field through L_i: its error is the disorder's second moments times the
        // Hessian, far above rounding, so the test above measures what the fit adds.
        let (pos, pairs, volume, _) = disordered(40, 0.6);
        let mut lin = Vec::new();
        gradient_correction(&pairs, volume, &mut lin);
        let f: Vec<f64> = pos.iter().map(|r| r[0] * r[0] + r[1] * r[1]).collect();
        let mut g = vec![Vect::<2>::zeros(); pos.len()];
        crate::engine::operators::corrected_pressure_gradient(
            &pairs, volume, 1.0, &lin, &f, &mut g,
        );
        let worst = pos
            .iter()
            .zip(&g)
            .filter(|(r, _)| (0.2..0.8).contains(&r[0]) && (0.2..0.8).contains(&r[1]))
            .map(|(r, gi)| (gi - r * 2.0).norm())
            .fold(0.0, f64::max);
        assert!(worst > 1e-4, "linear correction's error {worst:e}");
    }
}
