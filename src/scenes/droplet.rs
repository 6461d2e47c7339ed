//! A drop cut from the square (cubic) lattice, centred in a periodic box.

use crate::engine::domain::Vect;

/// Lattice points c + (k + ½) L0 inside the ellipsoid Σ ((x'_k)/a_k)² < 1, where x' is the
/// offset from c turned by −`angle` (radians) in the x–y plane and `semi_axes` are the a_k
/// (length); the lattice is symmetric about c, so a circular drop has no mode-2 content of its
/// own.
pub fn lattice_drop<const D: usize>(
    centre: Vect<D>,
    semi_axes: Vect<D>,
    angle: f64,
    l0: f64,
) -> Vec<Vect<D>> {
    let (sin, cos) = angle.sin_cos();
    let reach = semi_axes.max();
    let k = (reach / l0).ceil() as i64 + 1;
    let side = (2 * k) as usize;
    let total = side.pow(D as u32);
    (0..total)
        .filter_map(|mut idx| {
            let mut r = Vect::<D>::zeros();
            for c in 0..D {
                let kc = (idx % side) as i64 - k;
                idx /= side;
                r[c] = (kc as f64 + 0.5) * l0;
            }
            let mut turned = r;
            turned[0] = cos * r[0] + sin * r[1];
            turned[1] = -sin * r[0] + cos * r[1];
            let q: f64 = (0..D).map(|k| (turned[k] / semi_axes[k]).powi(2)).sum();
            (q < 1.0).then_some(centre + r)
        })
        .collect()
}

/// Semi-axes of the mode-2 ellipse (ellipsoid) of amplitude ε with the volume of a sphere of
/// radius R: R(1 + ε) along x and R (1 + ε)^(−1/(d−1)) across (length).
pub fn mode2_semi_axes<const D: usize>(radius: f64, amplitude: f64) -> Vect<D> {
    let across = radius * (1.0 + amplitude).powf(-1.0 / (D as f64 - 1.0));
    Vect::<D>::from_fn(|c, _| {
        if c == 0 {
            radius * (1.0 + amplitude)
        } else {
            across
        }
    })
}

/// The Adami et al. (2010) mode-2 velocity at offset (x, y) from the centre (length/time);
/// further axes (3D) are left at rest.
pub fn adami_velocity<const D: usize>(offset: &Vect<D>, v0: f64, r0: f64) -> Vect<D> {
    let (x, y) = (offset[0], offset[1]);
    let r = offset.norm();
    let mut u = Vect::<D>::zeros();
    if r == 0.0 {
        return u;
    }
    let e = (-r / r0).exp() / r0;
    u[0] = v0 * x * (1.0 - y * y / (r0 * r)) * e;
    u[1] = -v0 * y * (1.0 - x * x / (r0 * r)) * e;
    u
}

/// Volume-equivalent radius of n particles of volume V: (nV/π)^(1/2) in 2D, (3nV/4π)^(1/3) in
/// 3D (length).
pub fn equivalent_radius(dim: usize, n: usize, volume: f64) -> f64 {
    let v = n as f64 * volume;
    if dim == 2 {
        (v / std::f64::consts::PI).sqrt()
    } else {
        (3.0 * v / (4.0 * std::f64::consts::PI)).cbrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disc_area_matches_the_circle() {
        let l0 = 0.01;
        let pts = lattice_drop(Vect::<2>::new(0.5, 0.5), Vect::<2>::repeat(0.2), 0.0, l0);
        let r = equivalent_radius(2, pts.len(), l0 * l0);
        assert!((r / 0.2 - 1.0).abs() < 0.01, "{r}");
    }

    /// A turned ellipse's second moments are the continuum ellipse's, (a² − b²)/(a² + b²) along
    /// its long axis and none across, at 0° and at 45° to the lattice (R/L0 = 24, ε = 0.05).
    /// Along: within 10%, because the lattice's staircase edge moves the small difference
    /// I_xx − I_yy (measured: −6.4% at 0°, −3.1% at 45°); across: zero by symmetry, to rounding.
    #[test]
    fn turned_ellipse_has_the_moments_of_the_continuum_one() {
        let (l0, radius, eps) = (0.2 / 24.0, 0.2, 0.05);
        let ax = mode2_semi_axes::<2>(radius, eps);
        let expect = (ax[0].powi(2) - ax[1].powi(2)) / (ax[0].powi(2) + ax[1].powi(2));
        for degrees in [0.0f64, 45.0] {
            let c = Vect::<2>::new(0.5, 0.5);
            let pts = lattice_drop(c, ax, degrees.to_radians(), l0);
            let (xx, yy, xy) = pts.iter().fold((0.0, 0.0, 0.0), |(a, b, e), r| {
                let d = r - c;
                (a + d[0] * d[0], b + d[1] * d[1], e + d[0] * d[1])
            });
            let (s, co) = (2.0 * degrees.to_radians()).sin_cos();
            let along = ((xx - yy) * co + 2.0 * xy * s) / (xx + yy);
            let across = (-(xx - yy) * s + 2.0 * xy * co) / (xx + yy);
            println!("{degrees}°: along {along}, across {across}, continuum {expect}");
            assert!(
                (along / expect - 1.0).abs() < 0.1,
                "{degrees}°: {along} vs {expect}"
            );
            assert!(across.abs() < 1e-9 * expect, "{degrees}°: {across}");
        }
    }

    #[test]
    fn ellipse_keeps_the_area() {
        let a = mode2_semi_axes::<2>(1.0, 0.1);
        assert!((a[0] * a[1] - 1.0).abs() < 1e-12);
        let b = mode2_semi_axes::<3>(1.0, 0.1);
        assert!((b[0] * b[1] * b[2] - 1.0).abs() < 1e-12);
    }
}
