//! Planar-film surface tension: the exact cleaving energy of a perfect square (cubic) lattice
//! for a pair potential, and the block-averaged standard error of a correlated time series.

/// Σ over the lattice bonds crossing a cut between two rows (planes), per unit area, of
/// g(r, r_n², r_t²) (r_t² the mean square over the d − 1 tangential axes), for bonds up to
/// `range`: a bond m rows high crosses the cut m times per lateral site.
fn crossing_bonds(dim: usize, l0: f64, range: f64, g: impl Fn(f64, f64, f64) -> f64) -> f64 {
    let k = (range / l0).ceil() as i64 + 1;
    let lateral: Vec<f64> = if dim == 2 {
        (-k..=k).map(|i| (i * i) as f64).collect()
    } else {
        (-k..=k)
            .flat_map(|i| (-k..=k).map(move |j| (i * i + j * j) as f64))
            .collect()
    };
    let mut sum = 0.0;
    for m in 1..=k {
        for &s2 in &lateral {
            let r = l0 * (s2 + (m * m) as f64).sqrt();
            if r <= range {
                let rn2 = (m * m) as f64 * l0 * l0;
                let rt2 = s2 * l0 * l0 / (dim - 1) as f64;
                sum += m as f64 * g(r, rn2, rt2);
            }
        }
    }
    sum / l0.powi(dim as i32 - 1)
}

/// Cleaving energy per unit area of the square (d = 2) or cubic (d = 3) lattice of spacing
/// `l0` split between two lattice rows (planes), for the pair potential `u` (energy, zero
/// beyond `range`): σ = −(1/2) Σ_{bonds crossing the cut} u(r) per unit area (energy/length^(d−1)).
/// Splitting makes two surfaces, hence the half.
pub fn square_lattice_cleave(dim: usize, l0: f64, range: f64, u: impl Fn(f64) -> f64) -> f64 {
    -0.5 * crossing_bonds(dim, l0, range, |r, _, _| u(r))
}

/// Surface stress of the same lattice for the central pair force `f` (force, f > 0 repulsive,
/// zero beyond `range`): the Kirkwood–Buff anisotropy the missing bonds leave,
/// σ = −(1/2) Σ_{bonds crossing the cut} (r_n² − r_t²) f(r)/r per unit area
/// (energy/length^(d−1)). For a liquid (a uniform pair distribution) it equals the cleaving
/// energy; for a lattice it does not (Shuttleworth).
pub fn square_lattice_surface_stress(
    dim: usize,
    l0: f64,
    range: f64,
    f: impl Fn(f64) -> f64,
) -> f64 {
    -0.5 * crossing_bonds(dim, l0, range, |r, rn2, rt2| (rn2 - rt2) * f(r) / r)
}

/// Mean of `x` and its standard error from `blocks` equal block means (the spread of block
/// means over √blocks), which stays honest for a correlated series whose correlation time is
/// shorter than a block; None with fewer samples than blocks.
pub fn block_mean(x: &[f64], blocks: usize) -> Option<(f64, f64)> {
    if blocks < 2 || x.len() < blocks {
        return None;
    }
    let len = x.len() / blocks;
    let means: Vec<f64> = (0..blocks)
        .map(|b| x[b * len..(b + 1) * len].iter().sum::<f64>() / len as f64)
        .collect();
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let bm = means.iter().sum::<f64>() / blocks as f64;
    let var = means.iter().map(|m| (m - bm).powi(2)).sum::<f64>() / (blocks - 1) as f64;
    Some((mean, (var / blocks as f64).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Linde PIF potential u(r) = ∫_r^x2 f ds for f = S[(r − q)²/p − 1].
    fn pif_potential(s: f64, x2: f64, phi: f64) -> impl Fn(f64) -> f64 {
        let q = x2 * (1.0 + phi).sqrt() / (1.0 + (1.0 + phi).sqrt());
        let p = (x2 - q).powi(2);
        let anti = move |r: f64| s * ((r - q).powi(3) / (3.0 * p) - r);
        move |r| if r <= x2 { anti(x2) - anti(r) } else { 0.0 }
    }

    #[test]
    fn square_cleave_matches_the_independent_sum() {
        // shared/reference/pif_sigma.py, row cut ("10"), L0 = 1/32, x2 = 0.06.
        for (s, phi, expected) in [(0.03, 4.0, 0.0196), (0.1, 1.0, 0.0580), (0.01, 8.0, 0.0066)] {
            let sigma = square_lattice_cleave(2, 1.0 / 32.0, 0.06, pif_potential(s, 0.06, phi));
            assert!(
                (sigma - expected).abs() < 0.6e-4 * (expected / 0.0066).max(1.0),
                "S {s} phi {phi}: {sigma}"
            );
        }
    }

    #[test]
    fn cleave_counts_bonds_by_hand() {
        // Nearest neighbours only (range between L0 and √2 L0), u = −1: in 2D one bond per
        // site crosses a row cut, σ = 1/(2 L0); in 3D one per site, σ = 1/(2 L0²).
        let u = |_r: f64| -1.0;
        assert!((square_lattice_cleave(2, 0.5, 0.6, u) - 1.0).abs() < 1e-12);
        assert!((square_lattice_cleave(3, 0.5, 0.6, u) - 2.0).abs() < 1e-12);
        // With diagonals (range < 2 L0): 3 bonds cross per site in 2D, 5 in 3D.
        assert!((square_lattice_cleave(2, 1.0, 1.5, u) - 1.5).abs() < 1e-12);
        assert!((square_lattice_cleave(3, 1.0, 1.5, u) - 2.5).abs() < 1e-12);
    }

    #[test]
    fn surface_stress_counts_bonds_by_hand() {
        // f = −1 (attraction) between nearest neighbours only: the one vertical bond per site
        // crossing the cut has r_n² − r_t² = L0², so σ = L0/(2 L0^(d−1)).
        let f = |_r: f64| -1.0;
        assert!((square_lattice_surface_stress(2, 1.0, 1.2, f) - 0.5).abs() < 1e-12);
        assert!((square_lattice_surface_stress(3, 1.0, 1.2, f) - 0.5).abs() < 1e-12);
        // Diagonal bonds (±1, 1) have r_n² = r_t² in 2D and add nothing; in 3D each of the
        // four has r_n² − r_t² = 1 − 1/2 over r = √2.
        assert!((square_lattice_surface_stress(2, 1.0, 1.5, f) - 0.5).abs() < 1e-12);
        let expected3 = 0.5 * (1.0 + 4.0 * 0.5 / 2f64.sqrt());
        assert!((square_lattice_surface_stress(3, 1.0, 1.5, f) - expected3).abs() < 1e-12);
    }

    #[test]
    fn lattice_surface_stress_is_not_its_cleaving_energy() {
        // An independent Python sum of the same bonds (S 0.03, x2 0.06, φ 3, L0 1/32):
        // surface stress 0.0121289, cleaving energy 0.0191646.
        let (s, x2, phi) = (0.03, 0.06, 3.0);
        let q = x2 * (1.0f64 + phi).sqrt() / (1.0 + (1.0f64 + phi).sqrt());
        let p = (x2 - q).powi(2);
        let f = move |r: f64| s * ((r - q).powi(2) / p - 1.0);
        let stress = square_lattice_surface_stress(2, 1.0 / 32.0, x2, f);
        let energy = square_lattice_cleave(2, 1.0 / 32.0, x2, pif_potential(s, x2, phi));
        assert!((stress - 0.012128906).abs() < 1e-8, "{stress}");
        assert!((energy - 0.019164648).abs() < 1e-8, "{energy}");
    }

    #[test]
    fn block_error_of_independent_noise_is_sigma_over_root_n() {
        // Deterministic uniform noise (splitmix64) of variance 1/12: the standard error of
        // the mean is sqrt(1/12/N).
        let n = 4096;
        let splitmix = |k: u64| {
            let mut z = k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        let x: Vec<f64> = (0..n as u64)
            .map(|k| (splitmix(k) >> 11) as f64 / (1u64 << 53) as f64)
            .collect();
        let (mean, se) = block_mean(&x, 16).unwrap();
        let expected = (1.0 / 12.0 / n as f64).sqrt();
        assert!((mean - 0.5).abs() < 4.0 * expected);
        assert!(
            se > 0.5 * expected && se < 1.6 * expected,
            "se {se} against {expected}"
        );
        assert!(block_mean(&x[..3], 8).is_none());
    }

    #[test]
    fn block_error_sees_a_slow_drift() {
        // A linear drift has independent-noise error ~0 but block means that differ.
        let x: Vec<f64> = (0..800).map(|k| k as f64 / 800.0).collect();
        let (_, se) = block_mean(&x, 8).unwrap();
        // Block means 1/16 + b/8: their spread over √8.
        let sd = (((0..8).map(|b| (b as f64 - 3.5).powi(2)).sum::<f64>() / 7.0).sqrt()) / 8.0;
        assert!((se - sd / 8f64.sqrt()).abs() < 1e-9);
    }
}
