//! Droplet references and measurements (physics.md, "Static droplet" and "Oscillating droplet"):
//! Young–Laplace, the Rayleigh/Lamb mode-2 period, viscous damping, and the damped-cosine fit.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{Dyn, OMatrix, OVector, U5};
use rustfft::{num_complex::Complex, FftPlanner};
use std::f64::consts::PI;

/// Surface tension from the Laplace jump Δp (pressure) at radius R (length): Δp·R in 2D,
/// Δp·R/2 in 3D (force in 2D, force/length in 3D).
pub fn laplace_sigma(dim: usize, dp: f64, radius: f64) -> f64 {
    if dim == 2 {
        dp * radius
    } else {
        0.5 * dp * radius
    }
}

/// Laplace jump σ/R (2D) or 2σ/R (3D) (pressure).
pub fn laplace_jump(dim: usize, sigma: f64, radius: f64) -> f64 {
    if dim == 2 {
        sigma / radius
    } else {
        2.0 * sigma / radius
    }
}

/// Mode-2 angular frequency of an inviscid drop in vacuum (1/time): ω² = 6σ/(ρR³) in 2D
/// (Rayleigh), 8σ/(ρR³) in 3D (Lamb).
pub fn rayleigh_omega(dim: usize, sigma: f64, density: f64, radius: f64) -> f64 {
    let k = if dim == 2 { 6.0 } else { 8.0 };
    (k * sigma / (density * radius.powi(3))).sqrt()
}

/// σ from a measured mode-2 angular frequency ω (1/time): the Rayleigh/Lamb relation inverted.
pub fn sigma_from_omega(dim: usize, omega: f64, density: f64, radius: f64) -> f64 {
    let k = if dim == 2 { 6.0 } else { 8.0 };
    density * radius.powi(3) * omega * omega / k
}

/// Amplitude decay rate of mode 2 by viscosity (1/time): 2n(n−1)ν/R² = 4ν/R² in 2D,
/// (n−1)(2n+1)ν/R² = 5ν/R² in 3D (Lamb), for kinematic viscosity ν (length²/time).
pub fn viscous_damping_rate(dim: usize, nu: f64, radius: f64) -> f64 {
    let k = if dim == 2 { 4.0 } else { 5.0 };
    k * nu / (radius * radius)
}

/// Least-squares fit of p_in = p_offset + b/R over several radii; returns (p_offset, σ) with
/// σ = b (2D) or b/2 (3D). Needs two distinct radii.
pub fn fit_inverse_radius(dim: usize, radii: &[f64], p_in: &[f64]) -> Option<(f64, f64)> {
    let n = radii.len();
    if n < 2 || p_in.len() != n {
        return None;
    }
    let x: Vec<f64> = radii.iter().map(|r| 1.0 / r).collect();
    let mx = x.iter().sum::<f64>() / n as f64;
    let my = p_in.iter().sum::<f64>() / n as f64;
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x.iter().zip(p_in).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = sxy / sxx;
    let offset = my - b * mx;
    Some((offset, if dim == 2 { b } else { 0.5 * b }))
}

/// y(t) = offset + amplitude e^(−rate t) cos(omega t + phase).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DampedCosine {
    /// Mean level (signal units).
    pub offset: f64,
    /// Amplitude at t = 0 (signal units).
    pub amplitude: f64,
    /// Decay rate (1/time).
    pub rate: f64,
    /// Angular frequency of the damped oscillation (1/time).
    pub omega: f64,
    /// Phase (radians).
    pub phase: f64,
}

impl DampedCosine {
    /// The model at time t.
    pub fn eval(&self, t: f64) -> f64 {
        self.offset + self.amplitude * (-self.rate * t).exp() * (self.omega * t + self.phase).cos()
    }

    /// Undamped natural frequency sqrt(ω_d² + λ²) (1/time): a damped oscillator's ω_d is
    /// below the frequency the inviscid theory predicts.
    pub fn natural_omega(&self) -> f64 {
        (self.omega * self.omega + self.rate * self.rate).sqrt()
    }
}

/// Angular frequency of the strongest spectral peak (1/time), from a zero-padded FFT of the
/// mean-removed signal sampled uniformly at times `t`, refined by a parabola through the peak.
pub fn fft_omega(t: &[f64], y: &[f64]) -> Option<f64> {
    let n = y.len();
    if n < 8 || t.len() != n {
        return None;
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    if dt <= 0.0 {
        return None;
    }
    let mean = y.iter().sum::<f64>() / n as f64;
    let m = (8 * n).next_power_of_two();
    let mut buf: Vec<Complex<f64>> = (0..m)
        .map(|k| Complex::new(if k < n { y[k] - mean } else { 0.0 }, 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(m).process(&mut buf);
    let mag: Vec<f64> = buf[..m / 2].iter().map(|c| c.norm()).collect();
    let k = (1..mag.len() - 1).max_by(|&a, &b| mag[a].total_cmp(&mag[b]))?;
    let (a, b, c) = (mag[k - 1], mag[k], mag[k + 1]);
    let den = a - 2.0 * b + c;
    let shift = if den != 0.0 { 0.5 * (a - c) / den } else { 0.0 };
    Some(2.0 * PI * (k as f64 + shift) / (m as f64 * dt))
}

struct DampedProblem<'a> {
    t: &'a [f64],
    y: &'a [f64],
    p: OVector<f64, U5>,
}

impl DampedProblem<'_> {
    fn model(&self) -> DampedCosine {
        DampedCosine {
            offset: self.p[0],
            amplitude: self.p[1],
            rate: self.p[2],
            omega: self.p[3],
            phase: self.p[4],
        }
    }
}

impl LeastSquaresProblem<f64, Dyn, U5> for DampedProblem<'_> {
    type ResidualStorage = nalgebra::storage::Owned<f64, Dyn>;
    type JacobianStorage = nalgebra::storage::Owned<f64, Dyn, U5>;
    type ParameterStorage = nalgebra::storage::Owned<f64, U5>;

    fn set_params(&mut self, x: &OVector<f64, U5>) {
        self.p = *x;
    }

    fn params(&self) -> OVector<f64, U5> {
        self.p
    }

    fn residuals(&self) -> Option<OVector<f64, Dyn>> {
        let m = self.model();
        Some(OVector::<f64, Dyn>::from_iterator(
            self.t.len(),
            self.t.iter().zip(self.y).map(|(&t, &y)| m.eval(t) - y),
        ))
    }

    fn jacobian(&self) -> Option<OMatrix<f64, Dyn, U5>> {
        let m = self.model();
        let mut j = OMatrix::<f64, Dyn, U5>::zeros(self.t.len());
        for (r, &t) in self.t.iter().enumerate() {
            let e = (-m.rate * t).exp();
            let arg = m.omega * t + m.phase;
            let (s, c) = arg.sin_cos();
            j[(r, 0)] = 1.0;
            j[(r, 1)] = e * c;
            j[(r, 2)] = -t * m.amplitude * e * c;
            j[(r, 3)] = -t * m.amplitude * e * s;
            j[(r, 4)] = -m.amplitude * e * s;
        }
        Some(j)
    }
}

/// Fit a damped cosine to (t, y) by Levenberg–Marquardt, started from the FFT frequency and
/// the linear least-squares amplitude and phase at that frequency. None when it does not
/// converge or when the record is shorter than the period it finds: a clean fraction of a
/// period can be fitted exactly, but a simulated one (surface noise, the release transient)
/// constrains a curvature more than a period (a drop run for 0.08 periods gave 4.7·10⁶).
pub fn fit_damped_cosine(t: &[f64], y: &[f64]) -> Option<DampedCosine> {
    let omega0 = fft_omega(t, y)?;
    let t0 = t[0];
    let span = t[t.len() - 1] - t0;
    // Linear start: offset, a cos + b sin at ω0 with no damping.
    let shifted: Vec<f64> = t.iter().map(|v| v - t0).collect();
    // v0 sin ωt + w0 cos ωt = A cos(ωt + φ) with w0 = A cos φ, v0 = −A sin φ.
    let lin = crate::fourier::least_squares(&shifted, y, omega0)?;
    let phase = (-lin.v0).atan2(lin.w0);
    let start = OVector::<f64, U5>::from_column_slice(&[
        lin.offset,
        lin.magnitude(),
        1.0 / span,
        omega0,
        phase,
    ]);
    let problem = DampedProblem {
        t: &shifted,
        y,
        p: start,
    };
    let (solved, report) = LevenbergMarquardt::new().minimize(problem);
    if !report.termination.was_successful() {
        return None;
    }
    let mut m = solved.model();
    if !(m.omega.is_finite() && m.rate.is_finite()) {
        return None;
    }
    if m.amplitude < 0.0 {
        m.amplitude = -m.amplitude;
        m.phase += PI;
    }
    if m.omega < 0.0 {
        m.omega = -m.omega;
        m.phase = -m.phase;
    }
    if 2.0 * PI / m.omega > span {
        return None;
    }
    // Back to the caller's time origin.
    m.amplitude *= (m.rate * t0).exp();
    m.phase -= m.omega * t0;
    m.phase = m.phase.rem_euclid(2.0 * PI);
    Some(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rayleigh_inverts_to_sigma() {
        let w = rayleigh_omega(2, 1.0, 1.0, 0.2);
        // Adami et al. set-up: T = 2π sqrt(ρR³/(6σ)) = 0.2294.
        assert_relative_eq!(2.0 * PI / w, 0.229_43, max_relative = 1e-4);
        assert_relative_eq!(sigma_from_omega(2, w, 1.0, 0.2), 1.0, max_relative = 1e-12);
        let w3 = rayleigh_omega(3, 0.5, 2.0, 0.3);
        assert_relative_eq!(sigma_from_omega(3, w3, 2.0, 0.3), 0.5, max_relative = 1e-12);
    }

    #[test]
    fn inverse_radius_fit_recovers_offset_and_sigma() {
        let r = [0.1, 0.15, 0.2, 0.3];
        let p: Vec<f64> = r.iter().map(|r| 0.3 + laplace_jump(2, 2.5, *r)).collect();
        let (off, s) = fit_inverse_radius(2, &r, &p).unwrap();
        assert_relative_eq!(off, 0.3, epsilon = 1e-12);
        assert_relative_eq!(s, 2.5, max_relative = 1e-12);
        let p3: Vec<f64> = r.iter().map(|r| -0.1 + laplace_jump(3, 0.7, *r)).collect();
        let (_, s3) = fit_inverse_radius(3, &r, &p3).unwrap();
        assert_relative_eq!(s3, 0.7, max_relative = 1e-12);
    }

    #[test]
    fn a_record_shorter_than_a_period_is_no_measurement() {
        let y = |t: f64| 0.08 * (-4.0 * t).exp() * (27.0 * t + 0.7).cos();
        // A third of the period 2π/27 = 0.233 (which this clean signal would fit exactly, so
        // only the rule refuses it), then two periods.
        for (span, measured) in [(0.078, false), (0.47, true)] {
            let t: Vec<f64> = (0..400).map(|k| span * k as f64 / 399.0).collect();
            let v: Vec<f64> = t.iter().map(|&t| y(t)).collect();
            let f = fit_damped_cosine(&t, &v);
            assert_eq!(f.is_some(), measured, "span {span}: {f:?}");
            if let Some(f) = f {
                assert_relative_eq!(f.omega, 27.0, max_relative = 1e-6);
            }
        }
    }

    #[test]
    fn damped_cosine_fit_recovers_parameters_with_noise() {
        let truth = DampedCosine {
            offset: 0.01,
            amplitude: 0.08,
            rate: 4.0,
            omega: 27.0,
            phase: 0.7,
        };
        let t: Vec<f64> = (0..600).map(|k| 0.05 + k as f64 * 1e-3).collect();
        // Deterministic pseudo-noise at 1% of the amplitude.
        let y: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(k, &t)| truth.eval(t) + 8e-4 * ((k as f64 * 12.9898).sin() * 43758.5453).fract())
            .collect();
        let f = fit_damped_cosine(&t, &y).unwrap();
        assert_relative_eq!(f.omega, truth.omega, max_relative = 2e-3);
        assert_relative_eq!(f.rate, truth.rate, max_relative = 2e-2);
        assert_relative_eq!(f.amplitude, truth.amplitude, max_relative = 1e-2);
        let fft = fft_omega(&t, &y).unwrap();
        assert_relative_eq!(fft, truth.omega, max_relative = 0.05);
    }

    #[test]
    fn damping_rates_follow_lamb() {
        // Adami set-up: τ = R²/(4ν) = 0.2.
        assert_relative_eq!(
            1.0 / viscous_damping_rate(2, 0.05, 0.2),
            0.2,
            max_relative = 1e-12
        );
        assert_relative_eq!(viscous_damping_rate(3, 0.1, 1.0), 0.5, max_relative = 1e-12);
    }
}
