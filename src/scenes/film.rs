//! A planar film cut from the square (cubic) lattice: `columns` sites along x (and z), `rows`
//! along y, centred on y = `centre`; periodic along x (and z) by construction.

use crate::engine::domain::Vect;

/// Lattice sites ((i + ½) L0, centre + (j − rows/2 + ½) L0, (k + ½) L0) (length).
pub fn lattice_film<const D: usize>(
    columns: usize,
    rows: usize,
    l0: f64,
    centre: f64,
) -> Vec<Vect<D>> {
    let lateral = columns.pow(D as u32 - 1);
    (0..rows)
        .flat_map(|j| {
            (0..lateral).map(move |mut idx| {
                let mut r = Vect::<D>::zeros();
                r[1] = centre + (j as f64 - 0.5 * rows as f64 + 0.5) * l0;
                for c in (0..D).filter(|&c| c != 1) {
                    r[c] = ((idx % columns) as f64 + 0.5) * l0;
                    idx /= columns;
                }
                r
            })
        })
        .collect()
}

/// `sites` each moved by a uniform offset in [−a, a] along every axis (length), from a
/// splitmix64 stream seeded by `seed`: reproducible disorder.
pub fn displaced<const D: usize>(mut sites: Vec<Vect<D>>, a: f64, seed: u64) -> Vec<Vect<D>> {
    let mut state = seed;
    let mut uniform = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64
    };
    for r in sites.iter_mut() {
        for c in 0..D {
            r[c] += a * (2.0 * uniform() - 1.0);
        }
    }
    sites
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn film_is_centred_and_fills_its_columns() {
        let p = lattice_film::<3>(4, 6, 0.5, 10.0);
        assert_eq!(p.len(), 4 * 4 * 6);
        let yc = p.iter().map(|r| r[1]).sum::<f64>() / p.len() as f64;
        assert!((yc - 10.0).abs() < 1e-12);
        let (lo, hi) = p
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), r| (a.min(r[2]), b.max(r[2])));
        assert_eq!((lo, hi), (0.25, 1.75));
    }

    #[test]
    fn displacements_are_bounded_and_reproducible() {
        let sites = lattice_film::<2>(8, 8, 1.0, 0.0);
        let a = displaced(sites.clone(), 0.2, 7);
        assert_eq!(a, displaced(sites.clone(), 0.2, 7));
        assert_ne!(a, displaced(sites.clone(), 0.2, 8));
        let worst = a
            .iter()
            .zip(&sites)
            .map(|(x, s)| (x - s).amax())
            .fold(0.0, f64::max);
        assert!(worst <= 0.2 && worst > 0.15, "{worst}");
    }
}
