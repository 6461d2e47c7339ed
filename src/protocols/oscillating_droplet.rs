//! The oscillating droplet (physics.md, "Oscillating droplet"): a drop set ringing in mode 2.
//! The deformation (I_xx − I_yy)/(I_xx + I_yy) of its second moments is fitted by a damped
//! cosine; the natural frequency gives σ through Rayleigh's (2D) or Lamb's (3D) relation.

use super::droplet::{self, Cost};
use crate::config::droplet::{DropletExperiment, SurfaceTensionConfig};
use crate::engine::free_surface;
use crate::engine::isph::Simulation;
use crate::scenes::droplet::equivalent_radius;
use rheo_analysis::droplet::{fft_omega, fit_damped_cosine, rayleigh_omega, DampedCosine};
use serde::Serialize;
use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

/// Everything one oscillating drop produced.
#[derive(Clone, Debug, Serialize)]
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
    #[serde(skip)]
    pub deformation: Vec<(f64, f64)>,
    /// Particles (x, y, p) at the start and at the end.
    #[serde(skip)]
    pub views: [Vec<(f64, f64, f64)>; 2],
}

/// |deformation| beyond which a run is stopped as no longer a small-amplitude oscillation (or
/// 1.5× the initial one, if larger): an ellipse of axis ratio sqrt(3), five times the bundled
/// ε = 0.05 ellipse's 0.1 (dimensionless).
pub const MAX_DEFORMATION: f64 = 0.5;

/// Mode-2 deformation (I_xx − I_yy)/(I_xx + I_yy) about the centre of mass (dimensionless).
pub fn deformation<const D: usize>(sim: &Simulation<D>) -> f64 {
    let c = droplet::centre(sim);
    let (xx, yy) = sim.pos.iter().fold((0.0, 0.0), |(a, b), r| {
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

/// Run the oscillating drop; snapshots (if asked for) go under `folder`.
pub fn run<const D: usize>(exp: &DropletExperiment, folder: &Path) -> OscillatingRun {
    let clock = Instant::now();
    let mut sim = droplet::build::<D>(exp, exp.droplet.radius, true);
    let r_eq = equivalent_radius(D, sim.len(), sim.volume);
    let t_run = duration(exp, D, r_eq);
    let scale = droplet::speed_scale(exp, &sim, r_eq);
    sim.speed_limit = 100.0 * scale.max(sim.l0 / t_run);
    // At least 400 samples over the run, so the fit sees every period well resolved.
    let dt_cap = t_run / 400.0;
    let first_view = droplet::particle_view(&sim);
    let mut samples = vec![(0.0, deformation(&sim))];
    let mut failure = None;
    let mut snaps = match droplet::snapshots(exp, folder, "oscillating") {
        Ok(s) => s,
        Err(e) => {
            failure = Some(format!("creating the snapshot folder: {e}"));
            None
        }
    };
    if failure.is_none() {
        let mut left_linear = None;
        let limit = MAX_DEFORMATION.max(1.5 * samples[0].1.abs());
        failure = droplet::drive(&mut sim, t_run, dt_cap, snaps.as_mut(), |sim| {
            let d = deformation(sim);
            samples.push((sim.t, d));
            if d.abs() > limit {
                left_linear = Some(format!(
                    "the drop left the small-amplitude regime at t = {:.4e}: |deformation| = \
                     {:.3} > {limit:.3} (a growing oscillation or a break-up); Rayleigh's \
                     period does not apply",
                    sim.t,
                    d.abs()
                ));
            }
            left_linear.is_some()
        });
        failure = failure.or(left_linear);
    }
    // The fit and the FFT want uniform samples: resample the record linearly.
    let (t, y) = uniform(&samples, 1024);
    let fit = fit_damped_cosine(&t, &y);
    if failure.is_none() && fit.is_none() {
        failure = Some("the damped-cosine fit of the deformation did not converge".into());
    }
    OscillatingRun {
        radius: r_eq,
        t_end: sim.t,
        fit,
        omega_fft: fft_omega(&t, &y),
        surface_particles: sim.surface.iter().filter(|&&s| s).count(),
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
