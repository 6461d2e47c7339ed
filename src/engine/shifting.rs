//! Fickian particle shifting (Lind et al. 2012), physics.md "Particle shifting".

use super::domain::Vect;
use super::neighbours::Pairs;
use super::settings::Shifting;
use rayon::prelude::*;

/// Tensile-instability term R in ∇C (Lind et al. 2012).
const LIND_R: f64 = 0.2;

/// Shift δr_i = −D ∇C_i with D = A h |u_i| Δt, capped at `max_fraction_of_h`·h (length).
/// `w_l0` = W(L0), the kernel at the initial spacing.
#[allow(clippy::too_many_arguments)]
pub fn shift_vectors<const D: usize>(
    pairs: &Pairs<D>,
    volume: f64,
    h: f64,
    w_l0: f64,
    dt: f64,
    vel: &[Vect<D>],
    cfg: &Shifting,
    out: &mut [Vect<D>],
) {
    let cap = cfg.max_fraction_of_h * h;
    out.par_iter_mut().enumerate().for_each(|(i, dr)| {
        let mut grad_c = Vect::<D>::zeros();
        for a in pairs.range(i) {
            let ratio = pairs.w[a] / w_l0;
            let r2 = ratio * ratio;
            grad_c += pairs.grad[a] * (1.0 + LIND_R * r2 * r2);
        }
        grad_c *= volume;
        let d = cfg.coefficient * h * vel[i].norm() * dt;
        let mut s = -grad_c * d;
        let n = s.norm();
        if n > cap {
            s *= cap / n;
        }
        *dr = s;
    });
}
