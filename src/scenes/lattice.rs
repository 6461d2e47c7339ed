//! A periodic box filled with a regular lattice of particles.

use crate::engine::domain::{PeriodicBox, Vect};

/// Cell-centred lattice with `counts[k]` particles along axis k of `domain`; returns positions
/// and the mean spacing L0 = (V_box/N)^(1/d) (length).
pub fn lattice<const D: usize>(domain: &PeriodicBox<D>, counts: [usize; D]) -> (Vec<Vect<D>>, f64) {
    let n: usize = counts.iter().product();
    let mut pos = Vec::with_capacity(n);
    for flat in 0..n {
        let mut rem = flat;
        let mut r = Vect::<D>::zeros();
        for k in 0..D {
            let idx = rem % counts[k];
            rem /= counts[k];
            r[k] = (idx as f64 + 0.5) * domain.length[k] / counts[k] as f64;
        }
        pos.push(r);
    }
    let l0 = (domain.volume() / n as f64).powf(1.0 / D as f64);
    (pos, l0)
}
