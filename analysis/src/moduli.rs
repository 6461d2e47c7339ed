//! Dynamic moduli from the SAOS amplitudes (physics.md, "SAOS" [66–72]).

use crate::fourier::Amplitudes;
use serde::Serialize;

/// The forcing and box of a SAOS measurement.
#[derive(Clone, Copy, Debug)]
pub struct SaosSetup {
    /// Density ρ (mass/length^d).
    pub density: f64,
    /// Forcing amplitude A, force per unit volume.
    pub amplitude: f64,
    /// Wavenumber l = 2π/L_y (1/length).
    pub wavenumber: f64,
    /// Angular frequency ω (1/time).
    pub omega: f64,
}

/// Material functions at one frequency.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Moduli {
    /// Storage modulus G′ (pressure).
    pub g_storage: f64,
    /// Loss modulus G″ (pressure).
    pub g_loss: f64,
    /// tan δ = G″/G′ (dimensionless; infinite for G′ = 0).
    pub tan_delta: f64,
    /// |G*| (pressure).
    pub g_abs: f64,
    /// |η*| = |G*|/ω (pressure·time).
    pub eta_abs: f64,
    /// Strain amplitude γ0 = l |V| / ω (dimensionless).
    pub strain_amplitude: f64,
    /// Inertia ratio ρω²/l² / |G*|: how ill-conditioned G′ is (dimensionless).
    pub inertia_ratio: f64,
}

/// G′ = ρω²/l² + Aω w0/(l²|V|²), G″ = Aω v0/(l²|V|²) and what follows from them.
pub fn moduli(s: &SaosSetup, a: &Amplitudes) -> Moduli {
    let l2 = s.wavenumber * s.wavenumber;
    let v2 = a.v0 * a.v0 + a.w0 * a.w0;
    let inertia = s.density * s.omega * s.omega / l2;
    let g_storage = inertia + s.amplitude * s.omega * a.w0 / (l2 * v2);
    let g_loss = s.amplitude * s.omega * a.v0 / (l2 * v2);
    let g_abs = g_storage.hypot(g_loss);
    Moduli {
        g_storage,
        g_loss,
        tan_delta: g_loss / g_storage,
        g_abs,
        eta_abs: g_abs / s.omega,
        strain_amplitude: s.wavenumber * v2.sqrt() / s.omega,
        inertia_ratio: inertia / g_abs,
    }
}

/// Newtonian response v0, w0 of viscosity μ (physics.md [72]): the independent reference.
pub fn newtonian_amplitudes(s: &SaosSetup, viscosity: f64) -> Amplitudes {
    let l2 = s.wavenumber * s.wavenumber;
    let den = l2 * l2 * viscosity * viscosity + s.density * s.density * s.omega * s.omega;
    Amplitudes {
        v0: s.amplitude * l2 * viscosity / den,
        w0: -s.amplitude * s.density * s.omega / den,
        offset: 0.0,
    }
}

/// Maxwell / Oldroyd-B moduli (G′, G″) for modulus G, relaxation time λ and solvent viscosity η_s.
pub fn maxwell_moduli(g: f64, lambda: f64, eta_s: f64, omega: f64) -> (f64, f64) {
    let wl = omega * lambda;
    let d = 1.0 + wl * wl;
    (g * wl * wl / d, g * wl / d + eta_s * omega)
}

/// Standard error of G′ and G″ from per-period amplitudes (scatter of the periods / √P).
pub fn standard_errors(s: &SaosSetup, per_period: &[Amplitudes]) -> Option<(f64, f64)> {
    let p = per_period.len();
    if p < 2 {
        return None;
    }
    let m: Vec<Moduli> = per_period.iter().map(|a| moduli(s, a)).collect();
    let se = |f: &dyn Fn(&Moduli) -> f64| {
        let mean = m.iter().map(f).sum::<f64>() / p as f64;
        let var = m.iter().map(|x| (f(x) - mean).powi(2)).sum::<f64>() / (p - 1) as f64;
        (var / p as f64).sqrt()
    };
    Some((se(&|x| x.g_storage), se(&|x| x.g_loss)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fourier::project;

    fn setup(omega: f64) -> SaosSetup {
        SaosSetup {
            density: 1.3,
            amplitude: 0.5,
            wavenumber: 2.0 * std::f64::consts::PI / 0.8,
            omega,
        }
    }

    #[test]
    fn newtonian_amplitudes_give_g_loss_mu_omega_and_zero_g_storage() {
        for &w in &[0.1, 1.0, 30.0, 1000.0] {
            let s = setup(w);
            let m = moduli(&s, &newtonian_amplitudes(&s, 0.07));
            assert!((m.g_loss / (0.07 * w) - 1.0).abs() < 1e-9);
            assert!(m.g_storage.abs() < 1e-9 * m.g_abs.max(s.density * w * w));
        }
    }

    #[test]
    fn moduli_recovered_from_a_synthetic_signal_to_1e9() {
        let s = setup(3.0);
        let exact = newtonian_amplitudes(&s, 0.2);
        let n = 200;
        let dt = 2.0 * std::f64::consts::PI / s.omega / n as f64;
        let t: Vec<f64> = (0..6 * n).map(|k| k as f64 * dt).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|&t| exact.v0 * (3.0 * t).sin() + exact.w0 * (3.0 * t).cos())
            .collect();
        let a = project(&t, &v, s.omega);
        assert!((a.v0 - exact.v0).abs() < 1e-9 && (a.w0 - exact.w0).abs() < 1e-9);
        let m = moduli(&s, &a);
        assert!((m.g_loss - 0.6).abs() < 1e-9 && m.g_storage.abs() < 1e-9);
    }

    #[test]
    fn maxwell_amplitudes_give_maxwell_moduli() {
        // Build the response of a Maxwell fluid from G* and check the inversion returns G*.
        let s = setup(2.0);
        let (gp, gpp) = maxwell_moduli(1.5, 0.4, 0.01, s.omega);
        // V = A / (l² G*/(iω) + iωρ) with G* = G′ + iG″.
        let (l2, w) = (s.wavenumber * s.wavenumber, s.omega);
        let (re, im) = (l2 * gpp / w, -l2 * gp / w + w * s.density);
        let d = re * re + im * im;
        let a = Amplitudes {
            v0: s.amplitude * re / d,
            w0: -s.amplitude * im / d,
            offset: 0.0,
        };
        let m = moduli(&s, &a);
        assert!((m.g_storage - gp).abs() < 1e-9 && (m.g_loss - gpp).abs() < 1e-9);
    }
}
