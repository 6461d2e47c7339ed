//! Fits of decays and rates.

/// Least-squares rate r of y(t) ≈ C e^{rt} from positive samples (1/time); None if fewer than
/// two samples or all at one time.
pub fn exponential_rate(t: &[f64], y: &[f64]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(y)
        .filter(|(_, y)| **y > 0.0)
        .map(|(t, y)| (*t, y.ln()))
        .collect();
    let n = pts.len() as f64;
    if pts.len() < 2 {
        return None;
    }
    let (mt, my) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mt) * (p.1 - my), b + (p.0 - mt).powi(2))
    });
    (den > 0.0).then(|| num / den)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_the_rate_of_an_exact_exponential() {
        let t: Vec<f64> = (0..50).map(|k| 0.01 * k as f64).collect();
        let y: Vec<f64> = t.iter().map(|t| 3.0 * (-1.579 * t).exp()).collect();
        assert!((exponential_rate(&t, &y).unwrap() + 1.579).abs() < 1e-12);
        assert!(exponential_rate(&t[..1], &y[..1]).is_none());
    }
}
