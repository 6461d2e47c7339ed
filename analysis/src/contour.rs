//! Contour lines of a field sampled on a grid (marching squares), and the local Jacobian of
//! two fields with its condition number.

/// A contour segment in fractional grid coordinates (x index, y index).
pub type Segment = ((f64, f64), (f64, f64));

/// Segments of the level set z = `level` of `z[iy][ix]`; cells with a missing corner are skipped.
pub fn contour(z: &[Vec<Option<f64>>], level: f64) -> Vec<Segment> {
    let mut out = Vec::new();
    let ny = z.len();
    if ny < 2 {
        return out;
    }
    let nx = z[0].len();
    for iy in 0..ny - 1 {
        for ix in 0..nx.saturating_sub(1) {
            let c = [(ix, iy), (ix + 1, iy), (ix + 1, iy + 1), (ix, iy + 1)];
            let v: Vec<Option<f64>> = c
                .iter()
                .map(|&(x, y)| z[y].get(x).copied().flatten())
                .collect();
            if v.iter().any(|x| x.is_none_or(|x| !x.is_finite())) {
                continue;
            }
            let v: Vec<f64> = v.into_iter().flatten().collect();
            // Crossings on the four edges, in order around the cell.
            let mut cross = Vec::new();
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                let (va, vb) = (v[a] - level, v[b] - level);
                if (va < 0.0) != (vb < 0.0) {
                    let t = va / (va - vb);
                    let (pa, pb) = (c[a], c[b]);
                    cross.push((
                        pa.0 as f64 + t * (pb.0 as f64 - pa.0 as f64),
                        pa.1 as f64 + t * (pb.1 as f64 - pa.1 as f64),
                    ));
                }
            }
            match cross.len() {
                2 => out.push((cross[0], cross[1])),
                // A saddle: pair the crossings by the cell-centre value.
                4 => {
                    let centre = v.iter().sum::<f64>() / 4.0 - level;
                    if (centre < 0.0) == (v[0] - level < 0.0) {
                        out.push((cross[0], cross[3]));
                        out.push((cross[1], cross[2]));
                    } else {
                        out.push((cross[0], cross[1]));
                        out.push((cross[2], cross[3]));
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// Singular values (largest, smallest) of a 2×2 matrix [[a, b], [c, d]].
pub fn singular_values(a: f64, b: f64, c: f64, d: f64) -> (f64, f64) {
    // σ² are the eigenvalues of MᵀM: closed form from its trace and determinant.
    let s = a * a + b * b + c * c + d * d;
    let det = (a * d - b * c).abs();
    let disc = (s * s - 4.0 * det * det).max(0.0).sqrt();
    let hi = ((s + disc) / 2.0).sqrt();
    let lo = if hi > 0.0 { det / hi } else { 0.0 };
    (hi, lo)
}

/// Condition number σ_max/σ_min of a 2×2 matrix (∞ when singular).
pub fn condition_number(a: f64, b: f64, c: f64, d: f64) -> f64 {
    let (hi, lo) = singular_values(a, b, c, d);
    if lo > 0.0 {
        hi / lo
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contour_of_a_plane_is_its_level_line() {
        // z = x + y on a 4×4 grid: the level 3 line runs from (3, 0) to (0, 3).
        let z: Vec<Vec<Option<f64>>> = (0..4)
            .map(|y| (0..4).map(|x| Some((x + y) as f64)).collect())
            .collect();
        let segs = contour(&z, 2.5);
        assert!(!segs.is_empty());
        for (a, b) in segs {
            assert!((a.0 + a.1 - 2.5).abs() < 1e-12 && (b.0 + b.1 - 2.5).abs() < 1e-12);
        }
        assert!(contour(&z, 10.0).is_empty());
    }

    #[test]
    fn condition_numbers_of_known_matrices() {
        assert!((condition_number(1.0, 0.0, 0.0, 1.0) - 1.0).abs() < 1e-12);
        assert!((condition_number(10.0, 0.0, 0.0, 0.1) - 100.0).abs() < 1e-9);
        // A rotation times diag(3, 1): condition 3.
        let (c, s) = (0.6f64, 0.8f64);
        let k = condition_number(3.0 * c, -s, 3.0 * s, c);
        assert!((k - 3.0).abs() < 1e-12, "{k}");
        assert!(condition_number(1.0, 2.0, 2.0, 4.0).is_infinite());
    }
}
