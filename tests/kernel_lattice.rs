//! Kernel partition of unity and vanishing gradient sum on periodic lattices in 1D, 2D and 3D.

mod common;
use common::cloud;
use rheo::engine::domain::Vect;
use rheo::engine::operators::shepard;

fn check<const D: usize>(n: usize, h_over_dx: f64) -> (f64, f64) {
    let c = cloud::<D>(n, h_over_dx, 0.01, 0.0);
    let mut s = vec![0.0; c.pos.len()];
    shepard(&c.pairs, c.volume, c.kernel.w(0.0), &mut s);
    let unity = s.iter().map(|x| (x - 1.0).abs()).fold(0.0, f64::max);
    let grad = (0..c.pos.len())
        .map(|i| {
            let g: Vect<D> = c.pairs.range(i).map(|a| c.pairs.grad[a]).sum::<Vect<D>>() * c.volume;
            g.norm() * c.kernel.h
        })
        .fold(0.0, f64::max);
    (unity, grad)
}

/// The lattice quadrature error of Σ V W is about 0.6–0.9% at h = 1.3 L0 (an independent direct
/// sum of the Wendland polynomial gives 6.35e-3 in 1D and 8.46e-3 in 2D) and falls below 1e-3 at
/// h = 2 L0; the gradient sum vanishes by lattice symmetry.
fn assert_unity<const D: usize>(n: usize) {
    let (coarse, grad) = check::<D>(n, 1.3);
    assert!(coarse < 1e-2, "{D}D h=1.3: max |S − 1| = {coarse:e}");
    assert!(grad < 1e-12, "{D}D: max |Σ V ∇W|·h = {grad:e}");
    let (fine, _) = check::<D>(n, 2.0);
    assert!(fine < 1e-3, "{D}D h=2: max |S − 1| = {fine:e}");
}

#[test]
fn shepard_sum_is_one_and_gradient_sum_vanishes_in_1d() {
    assert_unity::<1>(64);
    // Exact value of the 1D lattice sum at h = 1.3 L0, computed independently.
    let (unity, _) = check::<1>(64, 1.3);
    assert!((unity - 6.34941546452783e-3).abs() < 1e-12);
}

#[test]
fn shepard_sum_is_one_and_gradient_sum_vanishes_in_2d() {
    assert_unity::<2>(32);
}

#[test]
fn shepard_sum_is_one_and_gradient_sum_vanishes_in_3d() {
    assert_unity::<3>(16);
}
