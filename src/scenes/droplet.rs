//! A drop cut from the square (cubic) or the 2D hexagonal lattice, centred in a periodic box.

use crate::config::droplet::Packing;
use crate::engine::domain::Vect;

/// Lattice points inside the ellipsoid Σ ((x'_k)/a_k)² < 1 around c, where x' is the offset
/// from c turned by −`angle` (radians) in the x–y plane and `semi_axes` are the a_k (length).
/// The square lattice has its sites at c + (k + ½) L0; the hexagonal one (2D only) has a site
/// at c, spacing a = L0 (2/√3)^½ along x and rows (√3/2) a apart, so that each particle has the
/// area L0² there too. Both are symmetric about c (mirror and fourfold, or sixfold), so a
/// circular drop has no mode-2 content of its own.
pub fn lattice_drop<const D: usize>(
    centre: Vect<D>,
    semi_axes: Vect<D>,
    angle: f64,
    l0: f64,
    packing: Packing,
) -> Vec<Vect<D>> {
    let (sin, cos) = angle.sin_cos();
    let inside = |r: &Vect<D>| {
        let turned = turn(r, sin, cos);
        let q: f64 = (0..D).map(|k| (turned[k] / semi_axes[k]).powi(2)).sum();
        q < 1.0
    };
    let reach = semi_axes.max();
    let sites: Vec<Vect<D>> = match packing {
        Packing::Square => {
            let k = (reach / l0).ceil() as i64 + 1;
            let side = (2 * k) as usize;
            (0..side.pow(D as u32))
                .map(|mut idx| {
                    let mut r = Vect::<D>::zeros();
                    for c in 0..D {
                        let kc = (idx % side) as i64 - k;
                        idx /= side;
                        r[c] = (kc as f64 + 0.5) * l0;
                    }
                    r
                })
                .collect()
        }
        Packing::Hexagonal => {
            assert_eq!(D, 2, "the hexagonal packing is a 2D lattice");
            let a = l0 * (2.0 / 3f64.sqrt()).sqrt();
            let row = 0.5 * 3f64.sqrt() * a;
            let (kx, ky) = (
                (reach / a).ceil() as i64 + 1,
                (reach / row).ceil() as i64 + 1,
            );
            (-ky..=ky)
                .flat_map(|j| {
                    // Odd rows sit half a spacing along x: the triangular lattice.
                    let shift = 0.5 * (j.rem_euclid(2)) as f64;
                    (-kx..=kx).map(move |i| {
                        let mut r = Vect::<D>::zeros();
                        r[0] = (i as f64 + shift) * a;
                        r[1] = j as f64 * row;
                        r
                    })
                })
                .collect()
        }
    };
    sites
        .into_iter()
        .filter(inside)
        .map(|r| centre + r)
        .collect()
}

/// `r` in axes turned by the angle whose sine and cosine are given, in the x–y plane (the
/// offset turned by minus that angle; pass −sin to turn back).
fn turn<const D: usize>(r: &Vect<D>, sin: f64, cos: f64) -> Vect<D> {
    let mut t = *r;
    t[0] = cos * r[0] + sin * r[1];
    t[1] = -sin * r[0] + cos * r[1];
    t
}

/// The circular (spherical) drop of radius `radius` (length) cut from the lattice, its sites
/// mapped affinely onto the ellipsoid of `semi_axes` turned by `angle` (radians) in the x–y
/// plane: offsets along the turned axis k are scaled by a_k/R. With the mode-2 semi-axes the map
/// keeps the area (volume), so the particle volume L0^d still fills the drop.
pub fn stretched_drop<const D: usize>(
    centre: Vect<D>,
    radius: f64,
    semi_axes: Vect<D>,
    angle: f64,
    l0: f64,
    packing: Packing,
) -> Vec<Vect<D>> {
    let (sin, cos) = angle.sin_cos();
    lattice_drop(centre, Vect::<D>::repeat(radius), 0.0, l0, packing)
        .into_iter()
        .map(|r| {
            let mut t = turn(&(r - centre), sin, cos);
            for k in 0..D {
                t[k] *= semi_axes[k] / radius;
            }
            centre + turn(&t, -sin, cos)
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
        for packing in [Packing::Square, Packing::Hexagonal] {
            let pts = lattice_drop(
                Vect::<2>::new(0.5, 0.5),
                Vect::<2>::repeat(0.2),
                0.0,
                l0,
                packing,
            );
            let r = equivalent_radius(2, pts.len(), l0 * l0);
            assert!((r / 0.2 - 1.0).abs() < 0.01, "{packing:?}: {r}");
        }
    }

    /// The hexagonal disc is sixfold symmetric about its centre, so its second moments are
    /// isotropic and its fourth ones too (Σx⁴ = Σy⁴ = 3Σx²y², as for a continuum disc), while the
    /// square lattice's are not (its Σx⁴ − 3Σx²y² is a few per cent of Σx⁴): the property that
    /// removes the central viscous operator's orientation dependence. Each site has six nearest
    /// neighbours at (2/√3)^½ L0.
    #[test]
    fn hexagonal_disc_has_isotropic_moments() {
        let (l0, c) = (0.01, Vect::<2>::new(0.5, 0.5));
        let moments = |packing| {
            let pts = lattice_drop(c, Vect::<2>::repeat(0.05), 0.0, l0, packing);
            pts.iter().fold([0.0; 5], |m, r| {
                let d = r - c;
                let (x2, y2) = (d[0] * d[0], d[1] * d[1]);
                [
                    m[0] + x2,
                    m[1] + y2,
                    m[2] + x2 * x2,
                    m[3] + y2 * y2,
                    m[4] + x2 * y2,
                ]
            })
        };
        let m = moments(Packing::Hexagonal);
        assert!((m[0] / m[1] - 1.0).abs() < 1e-12, "{m:?}");
        assert!((m[2] / m[3] - 1.0).abs() < 1e-12, "{m:?}");
        assert!((m[2] / (3.0 * m[4]) - 1.0).abs() < 1e-12, "{m:?}");
        let s = moments(Packing::Square);
        assert!((s[2] / (3.0 * s[4]) - 1.0).abs() > 0.01, "{s:?}");
        let pts = lattice_drop(c, Vect::<2>::repeat(0.02), 0.0, l0, Packing::Hexagonal);
        let nearest = pts
            .iter()
            .filter(|r| (*r - c).norm() > 1e-12)
            .map(|r| (r - c).norm())
            .fold(f64::INFINITY, f64::min);
        let ring = pts
            .iter()
            .filter(|r| ((*r - c).norm() / nearest - 1.0).abs() < 1e-9)
            .count();
        assert_eq!(ring, 6);
        assert!((nearest / (l0 * (2.0 / 3f64.sqrt()).sqrt()) - 1.0).abs() < 1e-12);
    }

    /// The second-moment deformation of `pts` about `c` along axes turned by `degrees`, and
    /// across them (dimensionless).
    fn deformation_moments(pts: &[Vect<2>], c: Vect<2>, degrees: f64) -> (f64, f64) {
        let (xx, yy, xy) = pts.iter().fold((0.0, 0.0, 0.0), |(a, b, e), r| {
            let d = r - c;
            (a + d[0] * d[0], b + d[1] * d[1], e + d[0] * d[1])
        });
        let (s, co) = (2.0 * degrees.to_radians()).sin_cos();
        let along = ((xx - yy) * co + 2.0 * xy * s) / (xx + yy);
        let across = (-(xx - yy) * s + 2.0 * xy * co) / (xx + yy);
        (along, across)
    }

    /// A turned ellipse's second moments are the continuum ellipse's, (a² − b²)/(a² + b²) along
    /// its long axis and none across, at 0° and at 45° to the square lattice and at 0° and 30°
    /// to the hexagonal one (its mirror lines; R/L0 = 24, ε = 0.05). Along: within 10%, because
    /// the lattice's staircase edge moves the small difference I_xx − I_yy (measured: −6.4% at 0°,
    /// −3.1% at 45°); across: zero by symmetry, to rounding (a hexagonal ellipse at 45°, off its
    /// mirror lines, has 1.5% of the along moment across).
    #[test]
    fn turned_ellipse_has_the_moments_of_the_continuum_one() {
        let (l0, radius, eps) = (0.2 / 24.0, 0.2, 0.05);
        let ax = mode2_semi_axes::<2>(radius, eps);
        let expect = (ax[0].powi(2) - ax[1].powi(2)) / (ax[0].powi(2) + ax[1].powi(2));
        for (degrees, packing) in [
            (0.0f64, Packing::Square),
            (45.0, Packing::Square),
            (0.0, Packing::Hexagonal),
            (30.0, Packing::Hexagonal),
        ] {
            let c = Vect::<2>::new(0.5, 0.5);
            let pts = lattice_drop(c, ax, degrees.to_radians(), l0, packing);
            let (along, across) = deformation_moments(&pts, c, degrees);
            println!("{packing:?} {degrees}°: along {along}, across {across}, continuum {expect}");
            assert!(
                (along / expect - 1.0).abs() < 0.1,
                "{degrees}°: {along} vs {expect}"
            );
            assert!(across.abs() < 1e-9 * expect, "{degrees}°: {across}");
        }
    }

    /// A stretched ellipse's second moments are the continuum ellipse's at any angle and on
    /// either lattice, to rounding: the circle it is mapped from has isotropic second moments
    /// (fourfold or sixfold symmetry), and the map scales them by the semi-axes' squares.
    #[test]
    fn stretched_ellipse_has_the_continuum_moments_at_any_angle() {
        let (l0, radius, eps) = (0.2 / 24.0, 0.2, 0.05);
        let ax = mode2_semi_axes::<2>(radius, eps);
        let expect = (ax[0].powi(2) - ax[1].powi(2)) / (ax[0].powi(2) + ax[1].powi(2));
        let c = Vect::<2>::new(0.5, 0.5);
        for packing in [Packing::Square, Packing::Hexagonal] {
            let n = lattice_drop(c, Vect::<2>::repeat(radius), 0.0, l0, packing).len();
            for degrees in [0.0f64, 17.0, 30.0, 45.0] {
                let pts = stretched_drop(c, radius, ax, degrees.to_radians(), l0, packing);
                assert_eq!(pts.len(), n);
                let (along, across) = deformation_moments(&pts, c, degrees);
                assert!(
                    (along / expect - 1.0).abs() < 1e-9,
                    "{packing:?} {degrees}°: {along}"
                );
                assert!(
                    across.abs() < 1e-9 * expect,
                    "{packing:?} {degrees}°: {across}"
                );
            }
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
