//! Harmonic content of a periodic response, via rustfft.

use rustfft::{num_complex::Complex, FftPlanner};

/// Ratio |X(3ω)| / |X(ω)| of the third to the first harmonic of `v`, sampled uniformly over
/// exactly `periods` whole periods (so the fundamental falls on bin `periods`).
pub fn third_harmonic_ratio(v: &[f64], periods: usize) -> Option<f64> {
    let m = v.len();
    if periods == 0 || 3 * periods >= m / 2 {
        return None;
    }
    let mean = v.iter().sum::<f64>() / m as f64;
    let mut buf: Vec<Complex<f64>> = v.iter().map(|&x| Complex::new(x - mean, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(m).process(&mut buf);
    let i1 = buf[periods].norm();
    if i1 == 0.0 {
        return None;
    }
    Some(buf[3 * periods].norm() / i1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn recovers_known_third_harmonic() {
        let (n, periods) = (64, 5);
        let v: Vec<f64> = (0..n * periods)
            .map(|k| {
                let x = 2.0 * PI * k as f64 / n as f64;
                1.5 * x.sin() + 0.3 * x.cos() + 0.045 * (3.0 * x + 0.4).sin() + 0.2
            })
            .collect();
        let r = third_harmonic_ratio(&v, periods).unwrap();
        let expect = 0.045 / 1.5f64.hypot(0.3);
        assert!((r - expect).abs() < 1e-12, "{r} vs {expect}");
    }

    #[test]
    fn pure_sinusoid_has_no_third_harmonic() {
        let v: Vec<f64> = (0..400)
            .map(|k| (2.0 * PI * k as f64 / 100.0).sin())
            .collect();
        assert!(third_harmonic_ratio(&v, 4).unwrap() < 1e-12);
    }
}
