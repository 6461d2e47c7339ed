//! A single-mode Maxwell (Oldroyd-B) fit to a measured sweep: the modulus G, relaxation time λ
//! and solvent viscosity η_s with their standard errors, so a fluid's linear rheology is a few
//! numbers. For fixed λ the model G′ = Gλ²ω²/(1+λ²ω²), G″ = Gλω/(1+λ²ω²) + η_s ω is linear in
//! (G, η_s): λ is found by a scan and a golden-section refinement in log λ, (G, η_s) by linear
//! least squares at each λ. Residuals are relative to each frequency's measured |G*|.

use nalgebra::{Matrix2, Matrix3, Vector2};
use serde::{Deserialize, Serialize};

/// The fitted single-mode Maxwell parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MaxwellFit {
    /// G = η_p/λ (pressure).
    pub modulus: f64,
    /// Its standard error (pressure), where the fit determines it.
    pub modulus_se: Option<f64>,
    /// λ (time).
    pub relaxation_time: f64,
    /// Its standard error (time), where the fit determines it.
    pub relaxation_time_se: Option<f64>,
    /// η_s (pressure·time).
    pub solvent_viscosity: f64,
    /// Its standard error (pressure·time), where the fit determines it.
    pub solvent_viscosity_se: Option<f64>,
    /// Root-mean-square of the relative residuals (dimensionless).
    pub rms_relative_residual: f64,
    /// Frequencies fitted.
    pub points: usize,
}

/// The best (G, η_s) for relaxation time `lambda` and the weighted sum of squared residuals.
fn linear_at(lambda: f64, w: &[f64], g1: &[f64], g2: &[f64], s: &[f64]) -> Option<(f64, f64, f64)> {
    let (mut a, mut b) = (Matrix2::zeros(), Vector2::zeros());
    let rows = |k: usize| {
        let x = lambda * w[k];
        let d = 1.0 + x * x;
        // G′ row: (x²/d, 0)·(G, η_s); G″ row: (x/d, ω).
        [([x * x / d, 0.0], g1[k]), ([x / d, w[k]], g2[k])]
    };
    for (k, sk) in s.iter().enumerate() {
        for (c, y) in rows(k) {
            let c = Vector2::new(c[0], c[1]) / *sk;
            a += c * c.transpose();
            b += c * (y / sk);
        }
    }
    let p = a.lu().solve(&b)?;
    let rss = (0..w.len())
        .flat_map(rows)
        .zip((0..w.len()).flat_map(|k| [s[k], s[k]]))
        .map(|((c, y), sk)| ((c[0] * p[0] + c[1] * p[1] - y) / sk).powi(2))
        .sum();
    Some((p[0], p[1], rss))
}

/// Fit G, λ, η_s to the measured (ω, G′, G″); None with fewer than two frequencies.
pub fn fit_maxwell(omega: &[f64], g_storage: &[f64], g_loss: &[f64]) -> Option<MaxwellFit> {
    let n = omega.len();
    if n < 2 || g_storage.len() != n || g_loss.len() != n {
        return None;
    }
    let s: Vec<f64> = (0..n)
        .map(|k| g_storage[k].hypot(g_loss[k]).max(1e-300))
        .collect();
    let (lo, hi) = omega
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
    // λ from well below 1/ω_max to well above 1/ω_min, in log.
    let (l0, l1) = ((0.01 / hi).ln(), (100.0 / lo).ln());
    let rss =
        |ll: f64| linear_at(ll.exp(), omega, g_storage, g_loss, &s).map_or(f64::INFINITY, |r| r.2);
    let steps = 200;
    let grid: Vec<f64> = (0..=steps)
        .map(|k| l0 + (l1 - l0) * k as f64 / steps as f64)
        .collect();
    let k = (0..grid.len()).min_by(|&a, &b| rss(grid[a]).total_cmp(&rss(grid[b])))?;
    // Golden section in the bracket around the best grid point.
    let (mut a, mut b) = (grid[k.saturating_sub(1)], grid[(k + 1).min(steps)]);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if rss(c) < rss(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let lambda = (0.5 * (a + b)).exp();
    let (modulus, eta_s, rss_min) = linear_at(lambda, omega, g_storage, g_loss, &s)?;
    if !(modulus.is_finite() && eta_s.is_finite() && lambda.is_finite() && rss_min.is_finite()) {
        return None;
    }
    // Standard errors from the Jacobian of the weighted residuals in (G, λ, η_s).
    let mut jtj = Matrix3::zeros();
    for k in 0..n {
        let (w, x) = (omega[k], lambda * omega[k]);
        let d = 1.0 + x * x;
        let r1 =
            nalgebra::Vector3::new(x * x / d, modulus * 2.0 * lambda * w * w / (d * d), 0.0) / s[k];
        let r2 = nalgebra::Vector3::new(x / d, modulus * w * (1.0 - x * x) / (d * d), w) / s[k];
        jtj += r1 * r1.transpose() + r2 * r2.transpose();
    }
    let dof = (2 * n).saturating_sub(3).max(1) as f64;
    let cov = jtj.try_inverse().map(|m| m * (rss_min / dof));
    let se = |i: usize| {
        cov.map(|c| c[(i, i)].max(0.0).sqrt())
            .filter(|v| v.is_finite())
    };
    Some(MaxwellFit {
        modulus,
        modulus_se: se(0),
        relaxation_time: lambda,
        relaxation_time_se: se(1),
        solvent_viscosity: eta_s,
        solvent_viscosity_se: se(2),
        rms_relative_residual: (rss_min / (2 * n) as f64).sqrt(),
        points: n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::moduli::maxwell_moduli;

    #[test]
    fn an_exact_maxwell_sweep_is_recovered() {
        let w = [1.0, 2.0, 4.0, 8.0, 16.0];
        let (g, lam, es) = (1.6, 0.25, 0.1);
        let (g1, g2): (Vec<f64>, Vec<f64>) =
            w.iter().map(|&w| maxwell_moduli(g, lam, es, w)).unzip();
        let f = fit_maxwell(&w, &g1, &g2).unwrap();
        assert!((f.modulus / g - 1.0).abs() < 1e-8, "{f:?}");
        assert!((f.relaxation_time / lam - 1.0).abs() < 1e-8, "{f:?}");
        assert!((f.solvent_viscosity / es - 1.0).abs() < 1e-8, "{f:?}");
        assert!(f.rms_relative_residual < 1e-8);
    }

    #[test]
    fn noise_shows_in_the_standard_errors_and_a_newtonian_sweep_gives_no_modulus() {
        let w = [1.0, 2.0, 4.0, 8.0, 16.0];
        let (g, lam, es) = (0.8, 0.5, 0.05);
        let noisy: Vec<(f64, f64)> = w
            .iter()
            .enumerate()
            .map(|(k, &w)| {
                let (a, b) = maxwell_moduli(g, lam, es, w);
                let e = 0.01 * if k % 2 == 0 { 1.0 } else { -1.0 };
                (a * (1.0 + e), b * (1.0 - e))
            })
            .collect();
        let (g1, g2): (Vec<f64>, Vec<f64>) = noisy.into_iter().unzip();
        let f = fit_maxwell(&w, &g1, &g2).unwrap();
        assert!((f.modulus / g - 1.0).abs() < 0.05, "{f:?}");
        assert!(f.modulus_se.is_some_and(|se| se > 0.0), "{f:?}");
        assert!((f.relaxation_time / lam - 1.0).abs() < 0.05, "{f:?}");
        // A Newtonian fluid: G' = 0, G'' = μω.
        let g2n: Vec<f64> = w.iter().map(|w| 0.1 * w).collect();
        let f = fit_maxwell(&w, &[0.0; 5], &g2n).unwrap();
        assert!(f.modulus.abs() < 1e-6 * 0.1 * 16.0, "{f:?}");
        assert!((f.solvent_viscosity / 0.1 - 1.0).abs() < 1e-6, "{f:?}");
    }
}
