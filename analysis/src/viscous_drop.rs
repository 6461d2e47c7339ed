//! The exact linear theory of a viscous drop in vacuum (physics.md, "Oscillating droplet"):
//! the normal modes of the linearised Navier–Stokes equations in a disc (2D) or a sphere (3D)
//! with a free surface (no tangential stress, normal stress balanced by σ times the curvature,
//! kinematic condition), and the initial-value response of a drop released from rest with a
//! mode-n deformation. Rayleigh's period and Lamb's damping are its Oh → 0 limits; at the
//! Ohnesorge numbers SPH drops run at (Oh ≈ 0.1) they are off by 3% and 20%.
//!
//! Derivation (in units ρ = R = σ = 1, time sqrt(ρR³/σ), ν = Oh = μ/sqrt(ρσR)): with time
//! dependence e^{st}, u = ∇φ + (vortical part), φ = a rⁿ Yₙ, p = −sφ, and the vortical part
//! built on I_ν(x r) (2D: ψ = I_n, ν = n; 3D: the poloidal field of i_n, ν = n + ½), x² = s/Oh.
//! With q = x I'/I of the radial function at r = 1 and β its amplitude, the three surface
//! conditions reduce to a 2×2 system in (a, β) after eliminating the surface displacement η:
//!   tangential:  T_a a + (x² + c − 2q) β = 0,
//!   normal:      s a + 2Oh n[(n−1) a + P (q−1) β] + K η = 0,
//!   kinematic:   s η − η(0) = n (a + P β),
//! with (2D) T_a = 2n(n−1), c = 2n², P = 1, K = n² − 1 and (3D) T_a = 2(n−1), c = 2(n²+n−1),
//! P = n + 1, K = (n−1)(n+2). Its determinant is the dispersion relation; its solution with
//! η(0) = 1 is the Laplace transform of the released drop's η(t), inverted here by the residue
//! of the capillary pair plus a fixed-Talbot inversion of the rest (whose singularities, the
//! purely viscous modes, lie on the negative real axis where Talbot's contour is accurate).

use complex_bessel::{besseli_seq, Scaling};
use num_complex::Complex64 as C;
use std::f64::consts::PI;

/// A viscous drop: dimension 2 or 3, mode n ≥ 2, density, dynamic viscosity, σ and radius
/// (any consistent units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViscousDrop {
    /// 2 (disc) or 3 (sphere).
    pub dim: usize,
    /// Mode number n ≥ 2.
    pub mode: usize,
    /// ρ (mass/volume).
    pub density: f64,
    /// μ (mass/(length·time)).
    pub viscosity: f64,
    /// σ (force/length in 3D, force in 2D).
    pub sigma: f64,
    /// R (length).
    pub radius: f64,
}

/// The capillary normal mode: s = −rate + i·omega (1/time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalMode {
    /// Amplitude decay rate −Re s (1/time).
    pub rate: f64,
    /// Damped angular frequency Im s (1/time).
    pub omega: f64,
}

impl NormalMode {
    /// Damped period 2π/ω (time).
    pub fn period(&self) -> f64 {
        2.0 * PI / self.omega
    }
}

impl ViscousDrop {
    /// The time unit sqrt(ρR³/σ) (time).
    pub fn time_unit(&self) -> f64 {
        (self.density * self.radius.powi(3) / self.sigma).sqrt()
    }

    /// The Ohnesorge number μ/sqrt(ρσR) (dimensionless).
    pub fn ohnesorge(&self) -> f64 {
        self.viscosity / (self.density * self.sigma * self.radius).sqrt()
    }

    /// Rayleigh's inviscid angular frequency (1/time): sqrt(n(n²−1)σ/(ρR³)) in 2D,
    /// sqrt(n(n−1)(n+2)σ/(ρR³)) in 3D.
    pub fn rayleigh_omega(&self) -> f64 {
        let n = self.mode as f64;
        (n * self.k() / self.time_unit().powi(2)).sqrt()
    }

    /// Lamb's small-viscosity decay rate (1/time): 2n(n−1)ν/R² in 2D, (n−1)(2n+1)ν/R² in 3D.
    pub fn lamb_rate(&self) -> f64 {
        let n = self.mode as f64;
        let c = if self.dim == 2 {
            2.0 * n * (n - 1.0)
        } else {
            (n - 1.0) * (2.0 * n + 1.0)
        };
        c * self.viscosity / (self.density * self.radius * self.radius)
    }

    /// The curvature factor K: the curvature change per unit displacement of mode n (R = 1).
    fn k(&self) -> f64 {
        let n = self.mode as f64;
        if self.dim == 2 {
            n * n - 1.0
        } else {
            (n - 1.0) * (n + 2.0)
        }
    }

    /// q = x I_ν'(x)/I_ν(x) + (n − ν) for the radial function of the vortical part, in the
    /// form n + x I_{ν+1}(x)/I_ν(x) that holds for both dimensions. It is even in x, so the
    /// branch of sqrt(s/Oh) does not matter.
    fn q(&self, x: C) -> C {
        let n = self.mode as f64;
        let nu = if self.dim == 2 { n } else { n + 0.5 };
        let ratio = match besseli_seq(nu, x, 2, Scaling::Exponential) {
            Ok(r) if r.values[0].norm() > 1e-280 && r.values[1].is_finite() => {
                r.values[1] / r.values[0]
            }
            // I_ν underflows only where |x|² ≪ ν: the continued fraction's first two terms.
            _ => x / (2.0 * (nu + 1.0) + x * x / (2.0 * (nu + 2.0))),
        };
        n + x * ratio
    }

    /// The 2×2 system at dimensionless s: rows (normal, tangential), and the kinematic
    /// weights (n, nP), with the η(0) = 1 initial condition moved to the right-hand side.
    fn system(&self, s: C) -> ([[C; 2]; 2], f64) {
        let n = self.mode as f64;
        let oh = self.ohnesorge();
        let (t_a, c, p) = if self.dim == 2 {
            (2.0 * n * (n - 1.0), 2.0 * n * n, 1.0)
        } else {
            (2.0 * (n - 1.0), 2.0 * (n * n + n - 1.0), n + 1.0)
        };
        let kk = self.k();
        let x2 = s / oh;
        let q = self.q(x2.sqrt());
        let normal = [
            s + 2.0 * oh * n * (n - 1.0) + kk * n / s,
            2.0 * oh * n * p * (q - 1.0) + kk * n * p / s,
        ];
        let tangential = [C::from(t_a), x2 + c - 2.0 * q];
        ([normal, tangential], p)
    }

    /// The dispersion function Δ(S) at dimensionless S = s·sqrt(ρR³/σ): zero at a normal mode.
    pub fn dispersion(&self, s: C) -> C {
        let (m, _) = self.system(s);
        m[0][0] * m[1][1] - m[0][1] * m[1][0]
    }

    /// Laplace transform of η(T)/η(0) for the drop released from rest (T in the time unit):
    /// Cramer's rule with right-hand side (−K/s, 0) gives 1/s + nK(pT_a − T_b)/(s²Δ).
    pub fn released_transform(&self, s: C) -> C {
        let (m, _) = self.system(s);
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        1.0 / s + self.pole_numerator(s) / det
    }

    /// nK(pT_a − T_b)/s²: the transform's part that has the normal modes as poles.
    fn pole_numerator(&self, s: C) -> C {
        let (m, p) = self.system(s);
        let n = self.mode as f64;
        n * self.k() * (p * m[1][0] - m[1][1]) / (s * s)
    }

    /// The capillary mode in the time unit, followed by Newton's method from Lamb's and
    /// Rayleigh's values at a small Ohnesorge number up to the drop's. None once the pair has
    /// become overdamped (no oscillation) or the search fails.
    fn mode_dimensionless(&self) -> Option<C> {
        let target = self.ohnesorge();
        let n = self.mode as f64;
        let w0 = (n * self.k()).sqrt();
        // Lamb's rate in the time unit is c·Oh; start where it is within a few per mille.
        let lamb = self.lamb_rate() * self.time_unit();
        if target == 0.0 {
            return Some(C::new(0.0, w0));
        }
        let steps = 24;
        let start = (target / 1e3).min(1e-4);
        let mut drop = *self;
        let mut s = C::new(-lamb * start / target.max(1e-300), w0);
        for k in 0..=steps {
            let oh = start * (target / start).powf(k as f64 / steps as f64);
            drop.viscosity = oh * (self.density * self.sigma * self.radius).sqrt();
            s = drop.newton(s)?;
        }
        (s.im > 1e-9 * w0).then_some(s)
    }

    /// Newton's method on Δ with a central-difference derivative.
    fn newton(&self, mut s: C) -> Option<C> {
        for _ in 0..60 {
            let f = self.dispersion(s);
            let h = 1e-6 * s.norm().max(1.0);
            let df = (self.dispersion(s + h) - self.dispersion(s - h)) / (2.0 * h);
            let step = f / df;
            if !step.is_finite() {
                return None;
            }
            s -= step;
            if step.norm() <= 1e-13 * s.norm() {
                return Some(s);
            }
        }
        None
    }

    /// The capillary normal mode (1/time), None if it is overdamped or not found.
    pub fn normal_mode(&self) -> Option<NormalMode> {
        let s = self.mode_dimensionless()? / self.time_unit();
        Some(NormalMode {
            rate: -s.re,
            omega: s.im,
        })
    }

    /// η(t)/η(0) of the drop released from rest with a mode-n deformation, at times t (time).
    /// None if the capillary mode is not found.
    pub fn released_response(&self, t: &[f64]) -> Option<Vec<f64>> {
        let s1 = self.mode_dimensionless()?;
        let h = 1e-6 * s1.norm();
        // Residue of the transform at the simple zero s1 of Δ.
        let d_disp = (self.dispersion(s1 + h) - self.dispersion(s1 - h)) / (2.0 * h);
        let residue = self.pole_numerator(s1) / d_disp;
        if self.ohnesorge() == 0.0 {
            // Inviscid: the cosine is the whole response.
            return Some(
                t.iter()
                    .map(|&ti| (s1.im * ti / self.time_unit()).cos())
                    .collect(),
            );
        }
        let rest = |s: C| {
            self.released_transform(s) - residue / (s - s1) - residue.conj() / (s - s1.conj())
        };
        let unit = self.time_unit();
        Some(
            t.iter()
                .map(|&ti| {
                    let tt = ti / unit;
                    if tt <= 0.0 {
                        return 1.0;
                    }
                    2.0 * (residue * (s1 * tt).exp()).re + talbot(&rest, tt, TALBOT_NODES)
                })
                .collect(),
        )
    }
}

/// Nodes of the fixed-Talbot inversion: about 0.6 M digits in exact arithmetic, limited in
/// double precision by e^{0.4M}·ε (3e-11 at 32).
pub const TALBOT_NODES: usize = 32;

/// The inverse Laplace transform of `f` at t > 0 by the fixed Talbot contour (Abate and
/// Valkó 2004): s(θ) = rθ(cot θ + i), r = 2M/(5t). Accurate when every singularity of `f`
/// lies on or near the negative real axis.
pub fn talbot(f: &dyn Fn(C) -> C, t: f64, m: usize) -> f64 {
    let r = 2.0 * m as f64 / (5.0 * t);
    let mut sum = 0.5 * (f(C::from(r)) * (r * t).exp()).re;
    for k in 1..m {
        let th = k as f64 * PI / m as f64;
        let cot = th.cos() / th.sin();
        let s = C::new(r * th * cot, r * th);
        let sigma = th + (th * cot - 1.0) * cot;
        sum += ((s * t).exp() * f(s) * C::new(1.0, sigma)).re;
    }
    sum * r / m as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drop2(mu: f64) -> ViscousDrop {
        ViscousDrop {
            dim: 2,
            mode: 2,
            density: 1.0,
            viscosity: mu,
            sigma: 1.0,
            radius: 0.2,
        }
    }

    #[test]
    fn talbot_inverts_known_transforms() {
        // e^{−3t} and t e^{−t}: singularities on the negative real axis.
        for &t in &[0.05, 0.3, 1.0, 4.0] {
            let a = talbot(&|s: C| 1.0 / (s + 3.0), t, TALBOT_NODES);
            assert!((a - (-3.0 * t).exp()).abs() < 1e-9, "t = {t}: {a}");
            let b = talbot(&|s: C| 1.0 / ((s + 1.0) * (s + 1.0)), t, TALBOT_NODES);
            assert!((b - t * (-t).exp()).abs() < 1e-9, "t = {t}: {b}");
        }
    }

    #[test]
    fn bessel_ratio_matches_its_series() {
        // I_{n+1}(x)/I_n(x) for small x from the power series, n = 2, x = 0.3 + 0.2i.
        let d = drop2(0.05);
        let x = C::new(0.3, 0.2);
        let series = |nu: f64, x: C| -> C {
            let mut term = C::from(1.0);
            let mut sum = C::from(1.0);
            for k in 1..30 {
                term *= x * x / 4.0 / (k as f64 * (nu + k as f64));
                sum += term;
            }
            sum * (x / 2.0).powf(nu)
        };
        // The series without 1/Γ(ν+1): Γ(3)/Γ(4) = 1/3 restores the ratio.
        let expect = 2.0 + x * series(3.0, x) / series(2.0, x) / 3.0;
        assert!((d.q(x) - expect).norm() < 1e-12 * expect.norm());
    }

    #[test]
    fn inviscid_limit_is_rayleigh_and_lamb() {
        // Oh = 0.0022: the period is within 0.3% of Rayleigh's. The rate approaches Lamb's
        // like sqrt(Oh) (the vortical boundary layer's correction), so a quarter of Oh halves
        // its deviation.
        for dim in [2, 3] {
            let d = |mu| ViscousDrop { dim, ..drop2(mu) };
            let m = d(0.001).normal_mode().unwrap();
            let natural = m.omega.hypot(m.rate);
            assert!((natural / d(0.001).rayleigh_omega() - 1.0).abs() < 3e-3);
            let dev = |mu: f64| 1.0 - d(mu).normal_mode().unwrap().rate / d(mu).lamb_rate();
            let (a, b) = (dev(1e-4), dev(2.5e-5));
            assert!(a > 0.0 && b > 0.0 && a < 0.01, "dim {dim}: {a} {b}");
            assert!((a / b - 2.0).abs() < 0.15, "dim {dim}: {a} {b}");
        }
    }

    #[test]
    fn large_modes_tend_to_planar_capillary_waves() {
        // Deep-water viscous capillary waves (Lamb 1932 §349): (s + 2νk²)² + σk³/ρ =
        // 4ν²k³ sqrt(k² + s/ν), solved here by Newton; a disc with n = 80, k = n/R.
        let (rho, mu, sig, k) = (1.0, 0.05, 1.0, 10.0);
        let nu = mu / rho;
        let g = |s: C| {
            (s + 2.0 * nu * k * k).powi(2) + sig * k.powi(3) / rho
                - 4.0 * nu * nu * k.powi(3) * (k * k + s / nu).sqrt()
        };
        let mut s = C::new(-2.0 * nu * k * k, (sig * k.powi(3) / rho).sqrt());
        for _ in 0..50 {
            let h = 1e-7 * s.norm();
            s -= g(s) / ((g(s + h) - g(s - h)) / (2.0 * h));
        }
        let disc = ViscousDrop {
            dim: 2,
            mode: 80,
            density: rho,
            viscosity: mu,
            sigma: sig,
            radius: 80.0 / k,
        };
        let m = disc.normal_mode().unwrap();
        assert!((m.rate / -s.re - 1.0).abs() < 0.01, "{m:?} {s}");
        assert!((m.omega / s.im - 1.0).abs() < 0.01, "{m:?} {s}");
    }

    #[test]
    fn adami_drop_against_the_independent_reference() {
        // ρ 1, μ 0.05, σ 1, R 0.2 (Oh = 0.112): decay 4.0610, damped ω 26.5600 from the
        // independent mpmath implementation (shared/reference/drop2d.py), and the issue's
        // 4.06 and period 0.2366.
        let m = drop2(0.05).normal_mode().unwrap();
        assert!((m.rate / 4.0610 - 1.0).abs() < 1e-4, "{m:?}");
        assert!((m.omega / 26.5600 - 1.0).abs() < 1e-4, "{m:?}");
        // Another fluid (ρ 1.3, μ 0.08, σ 0.5, R 0.25): 2.9608 and 11.4213.
        let other = ViscousDrop {
            density: 1.3,
            viscosity: 0.08,
            sigma: 0.5,
            radius: 0.25,
            ..drop2(0.0)
        };
        let m = other.normal_mode().unwrap();
        assert!((m.rate / 2.9608 - 1.0).abs() < 1e-4, "{m:?}");
        assert!((m.omega / 11.4213 - 1.0).abs() < 1e-4, "{m:?}");
        // 3D, R 0.2005, μ 0.05: 4.9897 and 30.5176 (shared/reference/drop3d.py).
        let sphere = ViscousDrop {
            dim: 3,
            radius: 0.2005,
            ..drop2(0.05)
        };
        let m = sphere.normal_mode().unwrap();
        assert!((m.rate / 4.9897 - 1.0).abs() < 1e-4, "{m:?}");
        assert!((m.omega / 30.5176 - 1.0).abs() < 1e-4, "{m:?}");
    }

    #[test]
    fn released_response_starts_at_rest_and_rings_at_the_mode() {
        let d = drop2(0.05);
        let m = d.normal_mode().unwrap();
        let dt = 1e-4;
        let y = d.released_response(&[1e-6, dt, 2.0 * dt]).unwrap();
        // η(0) = 1 and η'(0) = 0 (released from rest).
        assert!((y[0] - 1.0).abs() < 1e-6, "{y:?}");
        assert!((y[2] - y[1]).abs() / dt < 0.05 * m.omega, "{y:?}");
        // Late, the capillary mode is all that is left: successive maxima a period apart
        // shrink by e^{−rate·T}.
        let t: Vec<f64> = (0..4000).map(|k| 0.3 + k as f64 * 1e-4).collect();
        let z = d.released_response(&t).unwrap();
        let peaks: Vec<(f64, f64)> = (1..z.len() - 1)
            .filter(|&k| z[k] > z[k - 1] && z[k] >= z[k + 1])
            .map(|k| (t[k], z[k]))
            .collect();
        assert!(!peaks.is_empty());
        let zz = d.released_response(&[peaks[0].0 + m.period()]).unwrap()[0];
        let ratio = zz / peaks[0].1;
        assert!(
            (ratio / (-m.rate * m.period()).exp() - 1.0).abs() < 2e-3,
            "{ratio}"
        );
    }

    #[test]
    fn released_ellipse_against_the_independent_inversion() {
        // shared/reference/drop2d_ivp.py (mpmath, 25 digits, its own Talbot): the bundled
        // ellipse R = 0.19967, μ 0.05, released from rest.
        let d = ViscousDrop {
            radius: 0.19967,
            ..drop2(0.05)
        };
        let w0 = d.rayleigh_omega();
        let tr = 2.0 * PI / w0;
        let at = [tr / 4.0, tr / 2.0, tr, 2.0 * tr, 3.0 * tr];
        let expect = [0.141067, -0.629419, 0.383973, 0.138953, 0.047930];
        let got = d.released_response(&at).unwrap();
        for (g, e) in got.iter().zip(expect) {
            assert!((g - e).abs() < 2e-6, "{got:?}");
        }
        // The same damped-cosine model fitted over [0, 3 T_Rayleigh] at 160 points: rate
        // 4.0334, ω_d 26.6134 in the reference (its own Levenberg–Marquardt).
        let t: Vec<f64> = (0..160).map(|k| 3.0 * tr * k as f64 / 159.0).collect();
        let y = d.released_response(&t).unwrap();
        let fit = crate::droplet::fit_damped_cosine(&t, &y).unwrap();
        assert!((fit.rate / 4.0334 - 1.0).abs() < 1e-3, "{fit:?}");
        assert!((fit.omega / 26.6134 - 1.0).abs() < 1e-4, "{fit:?}");
        // 3D (drop3d_ivp.py): R 0.2005, over [0, 2T] at 120 points: 4.9409 and 30.5120.
        let s = ViscousDrop {
            dim: 3,
            radius: 0.2005,
            ..drop2(0.05)
        };
        let tr = 2.0 * PI / s.rayleigh_omega();
        let t: Vec<f64> = (0..120).map(|k| 2.0 * tr * k as f64 / 119.0).collect();
        let fit = crate::droplet::fit_damped_cosine(&t, &s.released_response(&t).unwrap()).unwrap();
        assert!((fit.rate / 4.9409 - 1.0).abs() < 1e-3, "{fit:?}");
        assert!((fit.omega / 30.5120 - 1.0).abs() < 1e-4, "{fit:?}");
    }

    #[test]
    fn overdamped_drops_have_no_capillary_mode() {
        assert!(drop2(5.0).normal_mode().is_none());
    }
}
