//! The periodic box: wrapping and minimum-image separations.

use nalgebra::{SMatrix, SVector};

/// Vector in D dimensions (length or velocity units by context).
pub type Vect<const D: usize> = SVector<f64, D>;

/// D×D tensor (units by context: stress, virial, velocity gradient).
pub type Tensor<const D: usize> = SMatrix<f64, D, D>;

/// A box periodic in every direction, spanning [0, L_k) along axis k.
#[derive(Clone, Copy, Debug)]
pub struct PeriodicBox<const D: usize> {
    /// Box lengths L_k (length).
    pub length: Vect<D>,
}

impl<const D: usize> PeriodicBox<D> {
    /// Box with the given edge lengths (length).
    pub fn new(length: Vect<D>) -> Self {
        Self { length }
    }

    /// Minimum-image separation r_i − r_j (length); valid while 2h < L_k / 2.
    #[inline]
    pub fn separation(&self, ri: &Vect<D>, rj: &Vect<D>) -> Vect<D> {
        let mut d = ri - rj;
        for k in 0..D {
            let l = self.length[k];
            d[k] -= l * (d[k] / l).round();
        }
        d
    }

    /// Position mapped back into [0, L_k) (length).
    #[inline]
    pub fn wrap(&self, r: &Vect<D>) -> Vect<D> {
        let mut w = *r;
        for k in 0..D {
            let l = self.length[k];
            w[k] = w[k].rem_euclid(l);
            // rem_euclid can return l itself for tiny negative inputs.
            if w[k] >= l {
                w[k] -= l;
            }
        }
        w
    }

    /// Volume (area in 2D) of the box (length^d).
    pub fn volume(&self) -> f64 {
        self.length.iter().product()
    }
}
