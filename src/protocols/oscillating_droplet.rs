//! The oscillating droplet (physics.md, "Oscillating droplet"): a drop set ringing in mode 2.
//! The deformation (I_xx − I_yy)/(I_xx + I_yy) of its second moments is fitted by a damped
//! cosine; the natural frequency gives σ through Rayleigh's (2D) or Lamb's (3D) relation, and
//! the decay rate is compared with Lamb's viscous damping.

use super::{droplet, RunContext};
use crate::config::droplet::{DropletExperiment, SurfaceTensionConfig};
use crate::engine::driver::{Adaptive, Flow};
use crate::engine::free_surface;
use crate::engine::isph::{Simulation, StepReport};
use crate::results::{Check, Cost};
use crate::scenes::droplet::equivalent_radius;
use rheo_analysis::droplet::{
    fft_omega, fit_damped_cosine, rayleigh_omega, sigma_from_omega, viscous_damping_rate,
    DampedCosine,
};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::time::Instant;

/// Everything one oscillating drop produced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OscillatingRun {
    /// Radius of a circle (sphere) of the fluid's area (volume) (length).
    pub radius: f64,
    /// None on success, else the diagnostic that stopped the run (or the fit).
    pub failure: Option<String>,
    /// Time reached (time).
    pub t_end: f64,
    /// The fitted damped cosine of the deformation.
    pub fit: Option<DampedCosine>,
    /// Angular frequency of the FFT peak (1/time), the cross-check.
    pub omega_fft: Option<f64>,
    /// Particles flagged as free surface at the end.
    pub surface_particles: usize,
    /// Particles with no neighbour at the end.
    pub isolated_particles: usize,
    /// The cost.
    pub cost: Cost,
    /// (t, deformation) samples.
    pub deformation: Vec<(f64, f64)>,
    /// Particles (x, y, p) at the start and at the end.
    pub views: [Vec<(f64, f64, f64)>; 2],
}

impl OscillatingRun {
    /// The record of a drop that never finished (its run was interrupted).
    pub fn not_run() -> Self {
        Self {
            radius: f64::NAN,
            failure: Some(crate::engine::driver::INTERRUPTED.into()),
            t_end: 0.0,
            fit: None,
            omega_fft: None,
            surface_particles: 0,
            isolated_particles: 0,
            cost: Cost::default(),
            deformation: Vec::new(),
            views: [Vec::new(), Vec::new()],
        }
    }
}

/// |deformation| beyond which a run is stopped as no longer a small-amplitude oscillation (or
/// 1.5× the initial one, if larger): an ellipse of axis ratio sqrt(3), five times the bundled
/// ε = 0.05 ellipse's 0.1 (dimensionless).
pub const MAX_DEFORMATION: f64 = 0.5;

/// Mode-2 deformation (I_xx − I_yy)/(I_xx + I_yy) about the centre of mass (dimensionless).
pub fn deformation<const D: usize>(sim: &Simulation<D>) -> f64 {
    let c = droplet::centre(sim);
    let (xx, yy) = sim.pos().iter().fold((0.0, 0.0), |(a, b), r| {
        let d = r - c;
        (a + d[0] * d[0], b + d[1] * d[1])
    });
    (xx - yy) / (xx + yy)
}

/// Run length (time): `duration`, or `periods` Rayleigh periods of the prescribed σ.
pub fn duration(exp: &DropletExperiment, dim: usize, radius: f64) -> f64 {
    let o = &exp.oscillation;
    match (o.duration, o.periods, exp.surface_tension) {
        (Some(t), _, _) => t,
        (None, Some(p), SurfaceTensionConfig::Csf { sigma, .. }) => {
            p * 2.0 * PI / rayleigh_omega(dim, sigma, exp.fluid.density, radius)
        }
        // Validation refuses the other combinations.
        _ => f64::NAN,
    }
}

/// Run the oscillating drop.
pub fn run<const D: usize>(exp: &DropletExperiment, ctx: &RunContext<'_>) -> OscillatingRun {
    let clock = Instant::now();
    let mut sim = droplet::build::<D>(exp, exp.droplet.radius, true);
    let r_eq = equivalent_radius(D, sim.len(), sim.volume());
    let t_run = duration(exp, D, r_eq);
    let scale = droplet::speed_scale(exp, &sim, r_eq);
    sim.set_speed_limit(100.0 * scale.max(sim.l0() / t_run));
    let first_view = droplet::particle_view(&sim);
    let mut samples = vec![(0.0, deformation(&sim))];
    let limit = MAX_DEFORMATION.max(1.5 * samples[0].1.abs());
    let mut observe = |sim: &Simulation<D>, _: &StepReport| {
        let d = deformation(sim);
        samples.push((sim.t(), d));
        ctx.report("drop", sim.t(), t_run, "ringing");
        if d.abs() > limit {
            return Flow::Fail(format!(
                "the drop left the small-amplitude regime at t = {:.4e}: |deformation| = \
                 {:.3} > {limit:.3} (a growing oscillation or a break-up); Rayleigh's \
                 period does not apply",
                sim.t(),
                d.abs()
            ));
        }
        Flow::Continue
    };
    // At least 400 samples over the run, so the fit sees every period well resolved.
    let mut rule = Adaptive {
        t_end: t_run,
        u_floor: 0.0,
        cap: t_run / 400.0,
    };
    let failure = super::drive_run(&mut sim, &mut rule, &mut [&mut observe], "oscillating", ctx);
    // The fit and the FFT want uniform samples: resample the record linearly.
    let (t, y) = uniform(&samples, 1024);
    let fit = fit_damped_cosine(&t, &y);
    let failure = failure.or_else(|| {
        fit.is_none()
            .then(|| "the damped-cosine fit of the deformation did not converge".into())
    });
    OscillatingRun {
        radius: r_eq,
        t_end: sim.t(),
        fit,
        omega_fft: fft_omega(&t, &y),
        surface_particles: sim.surface().iter().filter(|&&s| s).count(),
        isolated_particles: free_surface::isolated(sim.pairs()),
        cost: Cost::of(&sim, clock.elapsed().as_secs_f64()),
        deformation: samples,
        views: [first_view, droplet::particle_view(&sim)],
        failure,
    }
}

/// `n` uniform samples of a piecewise-linear record.
fn uniform(samples: &[(f64, f64)], n: usize) -> (Vec<f64>, Vec<f64>) {
    if samples.len() < 2 {
        return (Vec::new(), Vec::new());
    }
    let (t0, t1) = (samples[0].0, samples[samples.len() - 1].0);
    let mut k = 0;
    (0..n)
        .map(|i| {
            let t = t0 + (t1 - t0) * i as f64 / (n - 1) as f64;
            while k + 2 < samples.len() && samples[k + 1].0 < t {
                k += 1;
            }
            let (a, b) = (samples[k], samples[k + 1]);
            let s = if b.0 > a.0 {
                (t - a.0) / (b.0 - a.0)
            } else {
                0.0
            };
            (t, a.1 + s * (b.1 - a.1))
        })
        .unzip()
}

/// Measured and expected figures of an oscillating drop.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Period of the damped oscillation 2π/ω_d (time).
    pub period_damped: Option<f64>,
    /// Period of the undamped oscillator 2π/sqrt(ω_d² + λ²) (time), comparable with Rayleigh.
    pub period_natural: Option<f64>,
    /// Period from the FFT peak (time).
    pub period_fft: Option<f64>,
    /// Rayleigh (2D) / Lamb (3D) period of the prescribed σ (time).
    pub period_rayleigh: Option<f64>,
    /// period_natural / period_rayleigh − 1.
    pub period_error: Option<f64>,
    /// Fitted amplitude decay rate (1/time).
    pub damping_rate: Option<f64>,
    /// Lamb's viscous decay rate of mode 2 (1/time).
    pub damping_rate_theory: f64,
    /// damping_rate / damping_rate_theory − 1.
    pub damping_error: Option<f64>,
    /// σ from the natural frequency.
    pub sigma: Option<f64>,
    /// σ prescribed (None for PISMF).
    pub sigma_expected: Option<f64>,
    /// Relative σ error (absolute where σ_expected = 0).
    pub sigma_error: Option<f64>,
}

/// Reduce a run to the published figures.
pub fn measure(exp: &DropletExperiment, r: &OscillatingRun) -> Measured {
    let d = exp.dimension;
    let rho = exp.fluid.density;
    let expected = exp.surface_tension.expected_sigma();
    let fit = r.fit.filter(|_| r.failure.is_none());
    let natural = fit.map(|f| f.natural_omega());
    let period_rayleigh = expected
        .filter(|&s| s > 0.0)
        .map(|s| 2.0 * PI / rayleigh_omega(d, s, rho, r.radius));
    let period_natural = natural.map(|w| 2.0 * PI / w);
    let theory = viscous_damping_rate(d, exp.fluid.viscosity / rho, r.radius);
    let damping_rate = fit.map(|f| f.rate);
    let sigma = natural.map(|w| sigma_from_omega(d, w, rho, r.radius));
    Measured {
        period_damped: fit.map(|f| 2.0 * PI / f.omega),
        period_natural,
        period_fft: r.omega_fft.map(|w| 2.0 * PI / w),
        period_rayleigh,
        period_error: period_natural
            .zip(period_rayleigh)
            .map(|(a, b)| a / b - 1.0),
        damping_rate,
        damping_rate_theory: theory,
        damping_error: damping_rate
            .filter(|_| theory > 0.0)
            .map(|l| l / theory - 1.0),
        sigma,
        sigma_expected: expected,
        sigma_error: sigma.and_then(|s| super::static_droplet::sigma_error(s, expected)),
    }
}

/// Lamb's mode-2 damping written out for the check's name: 4ν/R² in 2D, 5ν/R² in 3D.
pub fn lamb_label(dim: usize) -> &'static str {
    if dim == 2 {
        "Lamb: damping rate 4 nu / R^2 of mode 2"
    } else {
        "Lamb: damping rate 5 nu / R^2 of mode 2"
    }
}

/// The checks: period and σ against Rayleigh (2D) or Lamb (3D) where σ is prescribed, the
/// damping rate against Lamb's; without a reference, the measured period unreferenced.
pub fn checks(exp: &DropletExperiment, r: &OscillatingRun, m: &Measured) -> Vec<Check> {
    let tol = &exp.checks;
    let mut checks = Vec::new();
    if let Some(t) = m.period_rayleigh {
        checks.push(Check::relative(
            "Rayleigh: natural period of mode 2",
            m.period_natural,
            t,
            tol.period_relative,
        ));
    }
    if let Some(s) = m.sigma_expected.filter(|&s| s > 0.0) {
        checks.push(Check::relative(
            "Rayleigh: sigma from the natural frequency",
            m.sigma,
            s,
            tol.sigma_relative,
        ));
    }
    if m.damping_rate_theory > 0.0 {
        checks.push(Check::relative(
            lamb_label(exp.dimension),
            m.damping_rate,
            m.damping_rate_theory,
            tol.damping_relative,
        ));
    }
    if checks.is_empty() {
        checks.push(match &r.failure {
            Some(f) => Check::stopped("oscillating drop", f),
            None => Check::unreferenced(
                "natural period of mode 2",
                m.period_natural,
                "no prescribed sigma or viscosity gives a reference period",
            ),
        });
    } else if let Some(f) = &r.failure {
        checks = checks
            .into_iter()
            .map(|c| c.with_note(format!("the run stopped: {f}")))
            .collect();
    }
    checks
}
