//! Shared helpers for the integration tests: lattices with their pair lists.
#![allow(dead_code)]

use rheo::engine::domain::{PeriodicBox, Vect};
use rheo::engine::kernel::WendlandC4;
use rheo::engine::neighbours::{build_pairs, Pairs};
use rheo::scenes::lattice::lattice;

/// A periodic unit box with n^D lattice particles, optionally perturbed by `jitter`·L0
/// (deterministic pseudo-random), and its pairs for h = h_over_dx·L0, η² = eta2_over_h2·h².
pub struct Cloud<const D: usize> {
    pub domain: PeriodicBox<D>,
    pub pos: Vec<Vect<D>>,
    pub l0: f64,
    pub volume: f64,
    pub kernel: WendlandC4<D>,
    pub pairs: Pairs<D>,
}

pub fn cloud<const D: usize>(n: usize, h_over_dx: f64, eta2_over_h2: f64, jitter: f64) -> Cloud<D> {
    let domain = PeriodicBox::new(Vect::<D>::repeat(1.0));
    let (mut pos, l0) = lattice(&domain, [n; D]);
    let mut state = 0x9E3779B97F4A7C15u64;
    for r in pos.iter_mut() {
        for k in 0..D {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            r[k] += 2.0 * jitter * l0 * u;
        }
        *r = domain.wrap(r);
    }
    let kernel = WendlandC4::<D>::new(h_over_dx * l0);
    let mut pairs = Pairs::default();
    build_pairs(
        &domain,
        &kernel,
        eta2_over_h2 * kernel.h * kernel.h,
        &pos,
        &mut pairs,
    );
    let volume = domain.volume() / pos.len() as f64;
    Cloud {
        domain,
        pos,
        l0,
        volume,
        kernel,
        pairs,
    }
}

/// Relative L2 error ‖a − b‖ / ‖b‖.
pub fn rel_l2(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

/// Least-squares scale s minimising ‖a − s b‖: the operator's mean gain against the exact value.
pub fn gain(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    num / den
}
