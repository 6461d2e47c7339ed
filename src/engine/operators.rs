//! Discrete SPH operators over the pair list (physics.md, "Discrete operators").
//! All assume equal particle volumes V = m/ρ0, as the lattice scenes have.

use super::domain::Vect;
use super::neighbours::{split_at_offsets, Pairs};
use super::settings::GradientForm;
use super::sparse::Pattern;
use nalgebra::SMatrix;
use rayon::prelude::*;

/// Shepard sum S_i = Σ_j V W_ij including the particle itself (dimensionless); `w0` = W(0).
pub fn shepard<const D: usize>(pairs: &Pairs<D>, volume: f64, w0: f64, out: &mut [f64]) {
    out.par_iter_mut().enumerate().for_each(|(i, s)| {
        *s = volume * (w0 + pairs.w[pairs.range(i)].iter().sum::<f64>());
    });
}

/// The Shepard average of a scalar field, (W(0) f_i + Σ_j W_ij f_j) / (W(0) + Σ_j W_ij) (the
/// field's units); `w0` = W(0) (1/length^d). Exact for a constant, O(h² ∇²f) off a smooth
/// field, and it damps the lattice's odd–even modes.
pub fn shepard_average<const D: usize>(pairs: &Pairs<D>, w0: f64, f: &[f64], out: &mut [f64]) {
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        let r = pairs.range(i);
        let (mut num, mut den) = (w0 * f[i], w0);
        for (w, &j) in pairs.w[r.clone()].iter().zip(&pairs.j[r]) {
            num += w * f[j as usize];
            den += w;
        }
        *o = num / den;
    });
}

/// The central viscous operator per unit ν, 2(d+2) Σ_j V (W′/r)_ij (u_ij·r̂_ij) r̂_ij
/// (1/time·velocity per length²): ∇²u + 2∇(∇·u) in the bulk; a pair dashpot, so momentum is
/// kept. It takes W′/r itself, not the Laplacian weight F = r²(W′/r)/(r² + η²): η² keeps that
/// weight's 1/r² finite, which this form does not need (W′/r is finite at r = 0), and it lowers
/// the second moment by 1.5% at h = 1.5 L0, η² = 0.01 h² (0.9788 against 0.9939 on the hexagonal
/// lattice): a 1.5% low viscosity.
pub fn central_viscous<const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    vel: &[Vect<D>],
    out: &mut [Vect<D>],
) {
    let k = 2.0 * (D as f64 + 2.0) * volume;
    out.par_iter_mut().enumerate().for_each(|(i, a)| {
        let mut s = Vect::<D>::zeros();
        for p in pairs.range(i) {
            let r = pairs.rij[p];
            let r2 = r.norm_squared();
            if r2 > 0.0 {
                let uij = vel[i] - vel[pairs.j[p] as usize];
                let dw_over_r = pairs.grad[p].dot(&r) / r2;
                s += r * (dw_over_r * uij.dot(&r) / r2);
            }
        }
        *a = s * k;
    });
}

/// Second-moment renormalisation c_i = −d / Σ_j V r_ij² F_ij of the Laplacian (1 on a continuum).
pub fn laplacian_correction<const D: usize>(pairs: &Pairs<D>, volume: f64, out: &mut [f64]) {
    out.par_iter_mut().enumerate().for_each(|(i, c)| {
        let r = pairs.range(i);
        let m: f64 = pairs.rij[r.clone()]
            .iter()
            .zip(&pairs.lap[r])
            .map(|(d, f)| d.norm_squared() * f)
            .sum();
        *c = if m < 0.0 {
            -(D as f64) / (volume * m)
        } else {
            1.0
        };
    });
}

/// Values of −∇² on `pattern` (positive diagonal): off-diagonal 2V c̄_ij F_ij, c̄_ij = (c_i + c_j)/2.
/// The symmetric mean keeps the matrix symmetric and the viscous force momentum-conserving.
pub fn neg_laplacian_values<const D: usize>(
    pairs: &Pairs<D>,
    pattern: &Pattern,
    volume: f64,
    corr: Option<&[f64]>,
    val: &mut Vec<f64>,
) {
    val.resize(pattern.row_idx.len(), 0.0);
    // Each column i is written only from particle i's own pairs: split by columns.
    let cols = split_at_offsets(val, &pattern.col_ptr);
    cols.into_par_iter().enumerate().for_each(|(i, col)| {
        let base = pattern.col_ptr[i];
        let mut diag = 0.0;
        for a in pairs.range(i) {
            let j = pairs.j[a] as usize;
            let c = corr.map_or(1.0, |c| 0.5 * (c[i] + c[j]));
            let v = 2.0 * volume * c * pairs.lap[a];
            col[pattern.pair_entry[a] - base] = v;
            diag -= v;
        }
        col[pattern.diag[i] - base] = diag;
    });
}

/// Velocity divergence (∇·u)_i = Σ_j V (u_j − u_i)·∇_i W_ij (1/time).
pub fn divergence<const D: usize>(pairs: &Pairs<D>, volume: f64, u: &[Vect<D>], out: &mut [f64]) {
    out.par_iter_mut().enumerate().for_each(|(i, d)| {
        let mut s = 0.0;
        for a in pairs.range(i) {
            s += (u[pairs.j[a] as usize] - u[i]).dot(&pairs.grad[a]);
        }
        *d = volume * s;
    });
}

/// Corrected velocity divergence Σ_j V (u_j − u_i)·(L_i ∇_i W_ij) (1/time): the trace of the
/// corrected velocity gradient, exact for linear fields where the correction is.
pub fn corrected_divergence<const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    correction: &[SMatrix<f64, D, D>],
    u: &[Vect<D>],
    out: &mut [f64],
) {
    out.par_iter_mut().enumerate().for_each(|(i, d)| {
        let mut g = SMatrix::<f64, D, D>::zeros();
        for a in pairs.range(i) {
            g += (u[pairs.j[a] as usize] - u[i]) * pairs.grad[a].transpose();
        }
        // tr(G Lᵀ) with G = Σ (u_j − u_i) ⊗ ∇W: the divergence of Σ (u_j − u_i) ⊗ (L ∇W).
        *d = volume * (g * correction[i].transpose()).trace();
    });
}

/// Pressure gradient over density (∇p/ρ)_i (length/time²) in the chosen form, for uniform ρ0.
pub fn pressure_gradient<const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    density: f64,
    form: GradientForm,
    p: &[f64],
    out: &mut [Vect<D>],
) {
    // With m_j = ρ0 V and ρ_i = ρ0, both symmetric forms reduce to (V/ρ0) Σ (p_i + p_j) ∇W.
    let scale = volume / density;
    out.par_iter_mut().enumerate().for_each(|(i, g)| {
        let mut s = Vect::<D>::zeros();
        for a in pairs.range(i) {
            let pj = p[pairs.j[a] as usize];
            let f = match form {
                GradientForm::Symmetric | GradientForm::SymmetricProduct => p[i] + pj,
                GradientForm::Difference => pj - p[i],
            };
            s += pairs.grad[a] * f;
        }
        *g = s * scale;
    });
}

/// Velocity gradient (∇u)_i with entries ∂u_a/∂x_b (1/time), difference form (exact for constants).
pub fn velocity_gradient<const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    u: &[Vect<D>],
    out: &mut [SMatrix<f64, D, D>],
) {
    out.par_iter_mut().enumerate().for_each(|(i, g)| {
        let mut s = SMatrix::<f64, D, D>::zeros();
        for a in pairs.range(i) {
            s += (u[pairs.j[a] as usize] - u[i]) * pairs.grad[a].transpose();
        }
        *g = s * volume;
    });
}

/// Kernel-gradient correction L_i = (Σ_j V r_ji ⊗ ∇_i W_ij)^-1 (dimensionless), which makes the
/// difference-form gradient exact for linear fields even where the support is truncated (a free
/// surface). Falls back to the identity where the moment matrix is singular (too few neighbours).
pub fn gradient_correction<const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    out: &mut Vec<SMatrix<f64, D, D>>,
) {
    out.clear();
    out.resize(pairs.len(), SMatrix::identity());
    out.par_iter_mut().enumerate().for_each(|(i, l)| {
        let mut m = SMatrix::<f64, D, D>::zeros();
        for a in pairs.range(i) {
            m -= pairs.rij[a] * pairs.grad[a].transpose();
        }
        m *= volume;
        // A particle with only a few neighbours on one side gives a near-singular moment
        // matrix whose inverse would amplify noise: keep the raw gradient there.
        // Const-generic D has no fixed-size inverse in nalgebra; a D×D heap copy is cheap.
        let dm = nalgebra::DMatrix::from_column_slice(D, D, m.as_slice());
        if dm.determinant() > 0.05 {
            if let Some(inv) = dm.try_inverse() {
                l.copy_from_slice(inv.as_slice());
            }
        }
    });
}

/// Corrected pressure gradient over density L_i Σ_j V (p_j − p_i) ∇_i W_ij / ρ0 (length/time²).
pub fn corrected_pressure_gradient<const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    density: f64,
    correction: &[SMatrix<f64, D, D>],
    p: &[f64],
    out: &mut [Vect<D>],
) {
    let scale = volume / density;
    out.par_iter_mut().enumerate().for_each(|(i, g)| {
        let mut s = Vect::<D>::zeros();
        for a in pairs.range(i) {
            s += pairs.grad[a] * (p[pairs.j[a] as usize] - p[i]);
        }
        *g = correction[i] * s * scale;
    });
}

/// Corrected velocity gradient L_ab = ∂u_a/∂x_b (1/time): Σ_j V (u_j − u_i) ⊗ (L_i ∇_i W_ij),
/// exact for linear fields wherever the correction is (the raw gradient's lattice gain is −1.6%
/// at h = 1.3 L0).
pub fn corrected_velocity_gradient<const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    correction: &[SMatrix<f64, D, D>],
    u: &[Vect<D>],
    out: &mut [SMatrix<f64, D, D>],
) {
    out.par_iter_mut().enumerate().for_each(|(i, g)| {
        let mut s = SMatrix::<f64, D, D>::zeros();
        for a in pairs.range(i) {
            s += (u[pairs.j[a] as usize] - u[i]) * (correction[i] * pairs.grad[a]).transpose();
        }
        *g = s * volume;
    });
}

/// Divergence of a symmetric tensor field, (∇·τ)_a = ∂τ_ab/∂x_b (tensor units/length), in the
/// conservative pair form Σ_j V (τ_i + τ_j)·∇̃_ij with the symmetrised corrected kernel gradient
/// ∇̃_ij = ½(L_i + L_j) ∇_i W_ij: antisymmetric in the pair, so the forces it makes keep the
/// total momentum, and exact for linear τ where the correction is uniform (a lattice, sheared
/// or not).
pub fn tensor_divergence<const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    correction: &[SMatrix<f64, D, D>],
    tau: &[SMatrix<f64, D, D>],
    out: &mut [Vect<D>],
) {
    out.par_iter_mut().enumerate().for_each(|(i, d)| {
        let mut s = Vect::<D>::zeros();
        for a in pairs.range(i) {
            let j = pairs.j[a] as usize;
            let g = (correction[i] + correction[j]) * pairs.grad[a] * 0.5;
            s += (tau[i] + tau[j]) * g;
        }
        *d = s * volume;
    });
}
