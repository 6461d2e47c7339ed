//! Dynamic moduli from the SAOS amplitudes (physics.md, "SAOS" [66–72]).

use crate::fourier::Amplitudes;
use serde::{Deserialize, Serialize};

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
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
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

/// Decay rate (1/time) of the slowest free mode of the SAOS box's single mode l (1/length):
/// μl²/ρ for a Newtonian fluid (η_p = 0); for Oldroyd-B, −max Re s over the roots of
/// ρλs² + (ρ + η_s λ l²)s + (η_s + η_p) l² = 0 (physics.md, "Single mode of the box").
pub fn slowest_decay_rate(density: f64, eta_s: f64, eta_p: f64, lambda: f64, l: f64) -> f64 {
    let l2 = l * l;
    if eta_p == 0.0 || lambda == 0.0 {
        return eta_s * l2 / density;
    }
    let (a, b, c) = (
        density * lambda,
        density + eta_s * lambda * l2,
        (eta_s + eta_p) * l2,
    );
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        // A complex pair: both decay at b/(2a).
        b / (2.0 * a)
    } else {
        // Two real roots: the slower is the one nearer zero.
        (b - disc.sqrt()) / (2.0 * a)
    }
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
    //! The reference here is independent of the formulas above: the single-mode equations of
    //! motion of the SAOS box are integrated numerically (RK4) from rest until the transient
    //! has died, and the steady signal is projected. With v_x = V(t) sin(ly) and the shear
    //! stress T(t) cos(ly) of a polymer, ρ dV/dt = A sin ωt − η_s l² V − l T, and the Maxwell
    //! (upper-convected, linear in SAOS) law λ dT/dt = η_p l V − T.
    use super::*;
    use crate::fourier::least_squares;
    use std::f64::consts::PI;

    fn setup(omega: f64) -> SaosSetup {
        SaosSetup {
            density: 1.3,
            amplitude: 0.5,
            wavenumber: 2.0 * PI / 0.8,
            omega,
        }
    }

    /// Integrate the mode from rest for `settle` time, then record `periods` whole periods
    /// (`per` steps each) of V; η_p = 0 is a Newtonian fluid of viscosity η_s.
    fn integrate(
        s: &SaosSetup,
        eta_s: f64,
        eta_p: f64,
        lambda: f64,
        settle: f64,
    ) -> (Vec<f64>, Vec<f64>) {
        let (rho, a, l, w) = (s.density, s.amplitude, s.wavenumber, s.omega);
        let period = 2.0 * PI / w;
        let per = 400;
        let dt = period / per as f64;
        // Finer steps where the fluid's own rates are faster than the drive.
        let fast = (eta_s * l * l / rho).max(if eta_p > 0.0 { 1.0 / lambda } else { 0.0 });
        let sub = ((fast * dt / 0.05).ceil() as usize).max(1);
        let h = dt / sub as f64;
        let f = |t: f64, y: [f64; 2]| -> [f64; 2] {
            let dv = (a * (w * t).sin() - eta_s * l * l * y[0] - l * y[1]) / rho;
            let dt_ = if eta_p > 0.0 {
                (eta_p * l * y[0] - y[1]) / lambda
            } else {
                0.0
            };
            [dv, dt_]
        };
        let mut y = [0.0, 0.0];
        let mut t = 0.0;
        let n_settle = (settle / period).ceil() as usize * per;
        let (mut ts, mut vs) = (Vec::new(), Vec::new());
        for k in 0..n_settle + 4 * per {
            for _ in 0..sub {
                let k1 = f(t, y);
                let k2 = f(
                    t + h / 2.0,
                    [y[0] + h / 2.0 * k1[0], y[1] + h / 2.0 * k1[1]],
                );
                let k3 = f(
                    t + h / 2.0,
                    [y[0] + h / 2.0 * k2[0], y[1] + h / 2.0 * k2[1]],
                );
                let k4 = f(t + h, [y[0] + h * k3[0], y[1] + h * k3[1]]);
                for c in 0..2 {
                    y[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
                }
                t += h;
            }
            if k >= n_settle {
                ts.push(t);
                vs.push(y[0]);
            }
        }
        (ts, vs)
    }

    #[test]
    fn the_newtonian_mode_gives_g_loss_mu_omega_and_zero_g_storage() {
        let mu = 0.2;
        for &w in &[0.3, 3.0, 30.0, 300.0] {
            let s = setup(w);
            // The transient decays at μl²/ρ ≈ 9.5 /s: 4 s leave e^{-38} of it.
            let (t, v) = integrate(&s, mu, 0.0, 1.0, 4.0);
            let a = least_squares(&t, &v, w).unwrap();
            let m = moduli(&s, &a);
            assert!(
                (m.g_loss / (mu * w) - 1.0).abs() < 1e-6,
                "ω {w}: G'' {}",
                m.g_loss
            );
            assert!(
                m.g_storage.abs() < 1e-6 * m.g_abs.max(s.density * w * w),
                "ω {w}: G' {}",
                m.g_storage
            );
            // The closed form agrees with the integration.
            let exact = newtonian_amplitudes(&s, mu);
            assert!((exact.v0 / a.v0 - 1.0).abs() < 1e-6 && (exact.w0 / a.w0 - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn the_maxwell_mode_gives_the_maxwell_moduli() {
        let (eta_s, eta_p, lambda) = (0.01, 0.6, 0.4);
        for &w in &[0.5, 2.5, 12.0] {
            let s = setup(w);
            // The slowest transient relaxes at about 1/λ: 40 λ leave e^{-40}.
            let (t, v) = integrate(&s, eta_s, eta_p, lambda, 40.0 * lambda);
            let m = moduli(&s, &least_squares(&t, &v, w).unwrap());
            let (gp, gpp) = maxwell_moduli(eta_p / lambda, lambda, eta_s, w);
            let scale = gp.hypot(gpp);
            assert!(
                (m.g_storage - gp).abs() < 1e-5 * scale,
                "ω {w}: G' {} against {gp}",
                m.g_storage
            );
            assert!(
                (m.g_loss - gpp).abs() < 1e-5 * scale,
                "ω {w}: G'' {} against {gpp}",
                m.g_loss
            );
        }
    }

    #[test]
    fn the_slowest_free_mode_matches_the_reference_example() {
        // physics.md's example, from ../shared/reference/oldroyd_saos.py: ρ 1, L 1, η_s 0.1,
        // η_p 0.4, λ 0.25 gives s = −3.97 ± 7.95i.
        let r = slowest_decay_rate(1.0, 0.1, 0.4, 0.25, 2.0 * PI);
        assert!((r - 3.97).abs() < 0.01, "{r}");
        assert!((slowest_decay_rate(1.0, 0.1, 0.0, 1.0, 2.0 * PI) - 0.4 * PI * PI).abs() < 1e-12);
        // Real roots (ρ 1, l 1, η_s 1, η_p 0.1, λ 0.1: 0.1s² + 1.1s + 1.1 = 0, so
        // s² + 11s + 11 = 0, s = −1.112, −9.888): the slower one limits.
        let slow = slowest_decay_rate(1.0, 1.0, 0.1, 0.1, 1.0);
        assert!((slow - (11.0 - 77f64.sqrt()) / 2.0).abs() < 1e-12, "{slow}");
    }

    #[test]
    fn standard_errors_vanish_for_identical_periods_and_need_two() {
        let s = setup(3.0);
        let a = newtonian_amplitudes(&s, 0.2);
        assert!(standard_errors(&s, &[a]).is_none());
        let (se_p, se_pp) = standard_errors(&s, &[a, a, a]).unwrap();
        assert!(se_p.abs() < 1e-15 && se_pp.abs() < 1e-15);
    }
}
