//! Amplitudes of a sampled oscillation: v0 (in phase with sin ωt) and w0 (with cos ωt).

/// In-phase and quadrature amplitudes of V(t) ≈ v0 sin ωt + w0 cos ωt (+ c).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Amplitudes {
    /// Amplitude of sin ωt (units of V).
    pub v0: f64,
    /// Amplitude of cos ωt (units of V).
    pub w0: f64,
    /// Constant offset c (units of V; zero for the projection).
    pub offset: f64,
}

impl Amplitudes {
    /// √(v0² + w0²) (units of V).
    pub fn magnitude(&self) -> f64 {
        self.v0.hypot(self.w0)
    }
}

/// Classical Fourier projection v0 = (2/M) Σ V sin ωt, w0 = (2/M) Σ V cos ωt; exact when the M
/// uniform samples cover a whole number of periods (physics.md [70–71]).
pub fn project(t: &[f64], v: &[f64], omega: f64) -> Amplitudes {
    let m = t.len() as f64;
    let (s, c) = t.iter().zip(v).fold((0.0, 0.0), |(s, c), (&t, &v)| {
        (s + v * (omega * t).sin(), c + v * (omega * t).cos())
    });
    Amplitudes {
        v0: 2.0 * s / m,
        w0: 2.0 * c / m,
        offset: 0.0,
    }
}

/// Least-squares fit V(t) ≈ v0 sin ωt + w0 cos ωt + c: robust to non-uniform samples and to a
/// slowly settling mean. Returns None for fewer than three samples or a singular system.
pub fn least_squares(t: &[f64], v: &[f64], omega: f64) -> Option<Amplitudes> {
    if t.len() < 3 || t.len() != v.len() {
        return None;
    }
    // Normal equations of the 3-parameter linear model.
    let mut a = [[0.0f64; 3]; 3];
    let mut b = [0.0f64; 3];
    for (&t, &y) in t.iter().zip(v) {
        let phi = [(omega * t).sin(), (omega * t).cos(), 1.0];
        for r in 0..3 {
            b[r] += phi[r] * y;
            for c in 0..3 {
                a[r][c] += phi[r] * phi[c];
            }
        }
    }
    let x = solve3(a, b)?;
    Some(Amplitudes {
        v0: x[0],
        w0: x[1],
        offset: x[2],
    })
}

/// Gaussian elimination with partial pivoting on a 3×3 system.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    for col in 0..3 {
        let piv = (col..3).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() <= 1e-13 * scale {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        let pivot_row = a[col];
        for r in col + 1..3 {
            let f = a[r][col] / pivot_row[col];
            for (x, p) in a[r].iter_mut().zip(pivot_row.iter()).skip(col) {
                *x -= f * p;
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for r in (0..3).rev() {
        let s: f64 = (r + 1..3).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signal(
        n_per: usize,
        periods: usize,
        omega: f64,
        v0: f64,
        w0: f64,
        c: f64,
    ) -> (Vec<f64>, Vec<f64>) {
        let dt = 2.0 * std::f64::consts::PI / omega / n_per as f64;
        let t: Vec<f64> = (1..=n_per * periods).map(|k| k as f64 * dt).collect();
        let v = t
            .iter()
            .map(|&t| v0 * (omega * t).sin() + w0 * (omega * t).cos() + c)
            .collect();
        (t, v)
    }

    #[test]
    fn projection_recovers_exact_sinusoid() {
        let (t, v) = signal(100, 6, 3.0, 0.123, -0.456, 0.0);
        let a = project(&t, &v, 3.0);
        assert!(
            (a.v0 - 0.123).abs() < 1e-9 && (a.w0 + 0.456).abs() < 1e-9,
            "{a:?}"
        );
    }

    #[test]
    fn least_squares_recovers_sinusoid_with_offset_and_uneven_samples() {
        let (mut t, _) = signal(37, 4, 30.0, 0.0, 0.0, 0.0);
        // Uneven spacing: the projection would be biased, least squares is not.
        t.iter_mut()
            .enumerate()
            .for_each(|(k, x)| *x += 1e-3 * ((k * 7919) % 13) as f64 / 13.0);
        let v: Vec<f64> = t
            .iter()
            .map(|&t| 2.5 * (30.0 * t).sin() + 0.7 * (30.0 * t).cos() - 0.3)
            .collect();
        let a = least_squares(&t, &v, 30.0).unwrap();
        assert!(
            (a.v0 - 2.5).abs() < 1e-9 && (a.w0 - 0.7).abs() < 1e-9 && (a.offset + 0.3).abs() < 1e-9
        );
    }

    #[test]
    fn least_squares_rejects_too_few_samples() {
        assert!(least_squares(&[0.0, 1.0], &[1.0, 2.0], 1.0).is_none());
    }
}
