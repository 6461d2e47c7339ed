//! The oscillating droplet (physics.md, "Oscillating droplet"): a drop set ringing in mode 2.
//! The deformation (I_xx − I_yy)/(I_xx + I_yy) of its second moments is fitted by a damped
//! cosine. The checks compare the damped period and the decay rate with the exact linear
//! theory of a viscous drop (analysis/viscous_drop.rs), reduced the same way, and σ comes from
//! the period through that theory; Rayleigh's period and Lamb's damping, its small-viscosity
//! limits, are kept as columns for comparison.

use super::{droplet, RunContext};
use crate::config::droplet::{DropletExperiment, Perturbation, SurfaceTensionConfig};
use crate::engine::driver::{Adaptive, Flow};
use crate::engine::free_surface;
use crate::engine::isph::{Simulation, StepReport};
use crate::results::{Check, Cost};
use crate::scenes::droplet::equivalent_radius;
use rheo_analysis::droplet::{
    fft_omega, fit_damped_cosine, rayleigh_omega, sigma_from_omega, viscous_damping_rate,
    DampedCosine,
};
use rheo_analysis::viscous_drop::ViscousDrop;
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

/// Mode-2 deformation along axes turned by `angle` (radians) from x, about the centre of
/// mass: ((I_xx − I_yy) cos 2θ + 2 I_xy sin 2θ)/(I_xx + I_yy), (I_xx − I_yy)/(I_xx + I_yy) at
/// θ = 0 (dimensionless).
pub fn deformation<const D: usize>(sim: &Simulation<D>, angle: f64) -> f64 {
    let c = droplet::centre(sim);
    let (xx, yy, xy) = sim.pos().iter().fold((0.0, 0.0, 0.0), |(a, b, e), r| {
        let d = r - c;
        (a + d[0] * d[0], b + d[1] * d[1], e + d[0] * d[1])
    });
    let (s, co) = (2.0 * angle).sin_cos();
    ((xx - yy) * co + 2.0 * xy * s) / (xx + yy)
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

/// Uniform samples the deformation is fitted at (and the exact reference with it).
const FIT_SAMPLES: usize = 1024;

/// Run the oscillating drop.
pub fn run<const D: usize>(exp: &DropletExperiment, ctx: &RunContext<'_>) -> OscillatingRun {
    let clock = Instant::now();
    let mut sim = droplet::build::<D>(exp, exp.droplet.radius, true);
    let r_eq = equivalent_radius(D, sim.len(), sim.volume());
    let t_run = duration(exp, D, r_eq);
    let scale = droplet::speed_scale(exp, &sim, r_eq);
    sim.set_speed_limit(100.0 * scale.max(sim.l0() / t_run));
    let first_view = droplet::particle_view(&sim);
    let angle = droplet::perturbation_angle(exp);
    let mut samples = vec![(0.0, deformation(&sim, angle))];
    let limit = MAX_DEFORMATION.max(1.5 * samples[0].1.abs());
    let mut observe = |sim: &Simulation<D>, _: &StepReport| {
        let d = deformation(sim, angle);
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
    let (t, y) = uniform(&samples, FIT_SAMPLES);
    let fit = fit_damped_cosine(&t, &y);
    let failure = failure.or_else(|| {
        fit.is_none()
            .then(|| "the damped-cosine fit of the deformation did not converge, or the record is shorter than the period it finds".into())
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
    /// Period of the undamped oscillator 2π/sqrt(ω_d² + λ²) (time).
    pub period_natural: Option<f64>,
    /// Period from the FFT peak (time).
    pub period_fft: Option<f64>,
    /// Fitted amplitude decay rate (1/time).
    pub damping_rate: Option<f64>,
    /// The Ohnesorge number μ/sqrt(ρσR) of the reference σ (dimensionless).
    pub ohnesorge: Option<f64>,
    /// The exact theory's damped period, reduced like the run (time): see `ExactReference`.
    pub period_exact: Option<f64>,
    /// The exact theory's decay rate, reduced like the run (1/time).
    pub damping_rate_exact: Option<f64>,
    /// period_damped / period_exact − 1.
    pub period_exact_error: Option<f64>,
    /// damping_rate / damping_rate_exact − 1.
    pub damping_exact_error: Option<f64>,
    /// How the exact reference was reduced.
    pub reference: Option<ExactReference>,
    /// Damped period of the exact capillary normal mode (time).
    pub mode_period: Option<f64>,
    /// Decay rate of the exact capillary normal mode (1/time).
    pub mode_rate: Option<f64>,
    /// Rayleigh (2D) / Lamb (3D) inviscid period of the prescribed σ (time), for comparison.
    pub period_rayleigh: Option<f64>,
    /// period_natural / period_rayleigh − 1 (comparison only).
    pub period_rayleigh_error: Option<f64>,
    /// Lamb's small-viscosity decay rate of mode 2 (1/time), for comparison.
    pub damping_rate_lamb: f64,
    /// damping_rate / damping_rate_lamb − 1 (comparison only).
    pub damping_lamb_error: Option<f64>,
    /// σ whose exact theory, reduced like the run, has the measured damped period.
    pub sigma: Option<f64>,
    /// σ from the natural frequency by Rayleigh's (2D) or Lamb's (3D) inviscid relation.
    pub sigma_rayleigh: Option<f64>,
    /// σ prescribed (None for PISMF).
    pub sigma_expected: Option<f64>,
    /// Relative σ error (absolute where σ_expected = 0).
    pub sigma_error: Option<f64>,
}

/// How the exact linear theory is reduced to a period and a rate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExactReference {
    /// The response of the drop released at rest from the mode-2 shape (all the viscous modes
    /// included), sampled like the run and fitted by the same damped cosine over the same
    /// window: measured and reference are reduced the same way.
    ReleasedShape,
    /// The capillary normal mode alone: a velocity perturbation excites other modes this
    /// reduction leaves out, so it holds once they have decayed.
    NormalMode,
}

/// The exact viscous drop of the experiment at σ and radius R.
fn viscous_drop(exp: &DropletExperiment, sigma: f64, radius: f64) -> ViscousDrop {
    ViscousDrop {
        dim: exp.dimension,
        mode: exp.oscillation.mode as usize,
        density: exp.fluid.density,
        viscosity: exp.fluid.viscosity,
        sigma,
        radius,
    }
}

/// The exact theory's (damped period, decay rate) at σ, reduced as `how` says over the run's
/// window [0, t_end] with the run's 1024 uniform samples.
fn exact_reduced(
    exp: &DropletExperiment,
    sigma: f64,
    radius: f64,
    t_end: f64,
    how: ExactReference,
) -> Option<(f64, f64)> {
    let drop = viscous_drop(exp, sigma, radius);
    match how {
        ExactReference::NormalMode => drop.normal_mode().map(|m| (m.period(), m.rate)),
        ExactReference::ReleasedShape => {
            let t: Vec<f64> = (0..FIT_SAMPLES)
                .map(|k| t_end * k as f64 / (FIT_SAMPLES - 1) as f64)
                .collect();
            let y = drop.released_response(&t)?;
            fit_damped_cosine(&t, &y).map(|f| (2.0 * PI / f.omega, f.rate))
        }
    }
}

/// σ whose reduced exact period is `period`: the period goes nearly as σ^(−1/2), so
/// σ ← σ (P(σ)/P)² converges in a few steps from `start`.
fn sigma_from_period(
    exp: &DropletExperiment,
    period: f64,
    start: f64,
    radius: f64,
    t_end: f64,
    how: ExactReference,
) -> Option<f64> {
    let mut sigma = start;
    for _ in 0..12 {
        let (p, _) = exact_reduced(exp, sigma, radius, t_end, how)?;
        let next = sigma * (p / period).powi(2);
        if !next.is_finite() || next <= 0.0 {
            return None;
        }
        let done = (next / sigma - 1.0).abs() < 1e-7;
        sigma = next;
        if done {
            return Some(sigma);
        }
    }
    Some(sigma)
}

/// Reduce a run to the published figures.
pub fn measure(exp: &DropletExperiment, r: &OscillatingRun) -> Measured {
    let d = exp.dimension;
    let rho = exp.fluid.density;
    let expected = exp.surface_tension.expected_sigma();
    let fit = r.fit.filter(|_| r.failure.is_none());
    let natural = fit.map(|f| f.natural_omega());
    let period_damped = fit.map(|f| 2.0 * PI / f.omega);
    let period_rayleigh = expected
        .filter(|&s| s > 0.0)
        .map(|s| 2.0 * PI / rayleigh_omega(d, s, rho, r.radius));
    let period_natural = natural.map(|w| 2.0 * PI / w);
    let lamb = viscous_damping_rate(d, exp.fluid.viscosity / rho, r.radius);
    let damping_rate = fit.map(|f| f.rate);
    let sigma_rayleigh = natural.map(|w| sigma_from_omega(d, w, rho, r.radius));
    let how = match exp.oscillation.perturbation {
        Perturbation::Ellipse { .. } => ExactReference::ReleasedShape,
        Perturbation::Velocity { .. } => ExactReference::NormalMode,
    };
    // σ from the measured period through the exact theory; the reference is that of the
    // prescribed σ where there is one, else of the σ the drop's own frequency gives.
    let sigma = period_damped.zip(sigma_rayleigh).and_then(|(p, s0)| {
        sigma_from_period(
            exp,
            p,
            expected.filter(|&s| s > 0.0).unwrap_or(s0),
            r.radius,
            r.t_end,
            how,
        )
    });
    let reference_sigma = expected.filter(|&s| s > 0.0).or(sigma);
    let exact = fit
        .and(reference_sigma)
        .and_then(|s| exact_reduced(exp, s, r.radius, r.t_end, how));
    let mode = reference_sigma.and_then(|s| viscous_drop(exp, s, r.radius).normal_mode());
    Measured {
        period_damped,
        period_natural,
        period_fft: r.omega_fft.map(|w| 2.0 * PI / w),
        damping_rate,
        ohnesorge: reference_sigma.map(|s| viscous_drop(exp, s, r.radius).ohnesorge()),
        period_exact: exact.map(|e| e.0),
        damping_rate_exact: exact.map(|e| e.1),
        period_exact_error: period_damped
            .zip(exact)
            .map(|(p, e)| p / e.0 - 1.0)
            .filter(|_| expected.is_some_and(|s| s > 0.0)),
        damping_exact_error: damping_rate
            .zip(exact)
            .filter(|(_, e)| e.1 > 0.0)
            .map(|(l, e)| l / e.1 - 1.0),
        reference: exact.map(|_| how),
        mode_period: mode.map(|m| m.period()),
        mode_rate: mode.map(|m| m.rate),
        period_rayleigh,
        period_rayleigh_error: period_natural
            .zip(period_rayleigh)
            .map(|(a, b)| a / b - 1.0),
        damping_rate_lamb: lamb,
        damping_lamb_error: damping_rate.filter(|_| lamb > 0.0).map(|l| l / lamb - 1.0),
        sigma,
        sigma_rayleigh,
        sigma_expected: expected,
        sigma_error: sigma.and_then(|s| super::static_droplet::sigma_error(s, expected)),
    }
}

/// The exact linear response of the drop released from its initial shape, in the run's
/// deformation units (its first sample times η(t)/η(0)), at 400 times over the run; None
/// without a prescribed σ or for a velocity perturbation.
pub fn exact_deformation(
    exp: &DropletExperiment,
    r: &OscillatingRun,
    m: &Measured,
) -> Option<Vec<(f64, f64)>> {
    if m.reference != Some(ExactReference::ReleasedShape) {
        return None;
    }
    let sigma = m.sigma_expected.filter(|&s| s > 0.0)?;
    let d0 = r.deformation.first()?.1;
    let t: Vec<f64> = (0..=400).map(|k| r.t_end * k as f64 / 400.0).collect();
    let y = viscous_drop(exp, sigma, r.radius).released_response(&t)?;
    Some(t.into_iter().zip(y).map(|(t, y)| (t, d0 * y)).collect())
}

/// The checks, all against the exact linear theory of the viscous drop (valid for small
/// deformation at any Ohnesorge number below the overdamped limit): the damped period and σ
/// where σ is prescribed, the decay rate wherever there is a viscosity (at the σ the drop's
/// frequency gives when none is prescribed); without a reference, the measured period
/// unreferenced. Rayleigh's and Lamb's small-viscosity limits are table columns only.
pub fn checks(exp: &DropletExperiment, r: &OscillatingRun, m: &Measured) -> Vec<Check> {
    let tol = exp.checks.resolved(exp.dimension);
    let mut checks = Vec::new();
    let label = match m.reference {
        Some(ExactReference::NormalMode) => "exact viscous normal mode",
        _ => "exact viscous theory (released shape, same fit)",
    };
    let prescribed = m.sigma_expected.filter(|&s| s > 0.0);
    if prescribed.is_some() {
        checks.push(Check::relative(
            format!("{label}: damped period of mode 2"),
            m.period_damped,
            m.period_exact.unwrap_or(f64::NAN),
            tol.period_relative,
        ));
    }
    if let Some(s) = prescribed {
        checks.push(Check::relative(
            "sigma from the damped period by the exact theory",
            m.sigma,
            s,
            tol.sigma_relative,
        ));
    }
    if exp.fluid.viscosity > 0.0 && (prescribed.is_some() || m.damping_rate_exact.is_some()) {
        checks.push(Check::relative(
            format!("{label}: damping rate of mode 2"),
            m.damping_rate,
            m.damping_rate_exact.unwrap_or(f64::NAN),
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
