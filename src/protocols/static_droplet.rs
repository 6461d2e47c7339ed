//! The static droplet (physics.md, "Static droplet"): a drop settles under its surface force;
//! the inner pressure against the free surface's p = 0 gives σ = Δp R (2D) or Δp R/2 (3D).
//! The inner pressure is the mechanical one: the PPE pressure plus the virial pressure of any
//! pair force (PIF, PISMF), measured on the same particles.

use super::film::{self, FilmRun};
use super::oscillating_droplet::deformation;
use super::{droplet, RunContext};
use crate::config::droplet::{DropletExperiment, EllipseStart, Perturbation, SurfaceTensionConfig};
use crate::config::film::FilmExperiment;
use crate::engine::driver::{Adaptive, Flow};
use crate::engine::free_surface;
use crate::engine::isph::{Simulation, StepReport};
use crate::results::summary::InverseRadiusFit;
use crate::results::{Check, Cost};
use crate::scenes::droplet::equivalent_radius;
use rheo_analysis::droplet::{fit_inverse_radius, laplace_sigma};
use rheo_analysis::viscous_drop::ViscousDrop;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// One sample of the settling drop.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time (time).
    pub t: f64,
    /// Kinetic energy (energy).
    pub kinetic_energy: f64,
    /// Largest speed (length/time).
    pub u_max: f64,
    /// Mechanical pressure within R/2 of the centre: the PPE pressure plus the pair-force
    /// virial pressure (pressure).
    pub p_inner: f64,
    /// The virial part alone (pressure).
    pub p_virial: f64,
    /// Mode-2 deformation (I_xx − I_yy)/(I_xx + I_yy) (dimensionless).
    #[serde(default)]
    pub deformation: f64,
}

/// Everything one static drop produced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StaticRun {
    /// Radius asked for (length).
    pub radius_nominal: f64,
    /// Radius of a circle (sphere) of the fluid's area (volume) (length).
    pub radius: f64,
    /// None on success, else the diagnostic that stopped the run.
    pub failure: Option<String>,
    /// Whether the kinetic energy fell below the set fraction of its peak.
    pub settled: bool,
    /// Time reached (time).
    pub t_end: f64,
    /// Inner mechanical pressure (PPE + pair virial) averaged over the end of the run (pressure).
    pub p_inner: f64,
    /// Its pair-virial part (pressure): with PIF the PPE pressure alone carries the bulk
    /// virial pressure's opposite, an offset that does not scale as 1/R.
    pub p_virial: f64,
    /// Its standard deviation over that window (pressure).
    pub p_inner_std: f64,
    /// σ = Δp R (2D) or Δp R/2 (3D) with p_out = 0.
    pub sigma: f64,
    /// Parasitic currents: max |u| at the end (length/time).
    pub u_max_end: f64,
    /// Mode-2 deformation at the start (dimensionless): 0 for a circle.
    #[serde(default)]
    pub deformation_start: f64,
    /// Mode-2 deformation at the end (dimensionless).
    #[serde(default)]
    pub deformation_end: f64,
    /// Particles flagged as free surface at the end.
    pub surface_particles: usize,
    /// Particles with no neighbour at the end (they left the drop).
    pub isolated_particles: usize,
    /// The cost.
    pub cost: Cost,
    /// The settling history.
    pub samples: Vec<Sample>,
    /// (distance from the centre, pressure) per particle at the end.
    pub profile: Vec<(f64, f64)>,
    /// Particles (x, y, p) at the start and at the end.
    pub views: [Vec<(f64, f64, f64)>; 2],
}

/// Error of a measured σ against the expected one: relative where σ_expected > 0, absolute
/// where it is 0 (no force), none where it is not prescribed (PISMF).
pub fn sigma_error(measured: f64, expected: Option<f64>) -> Option<f64> {
    match expected {
        Some(e) if e > 0.0 => Some(measured / e - 1.0),
        Some(_) => Some(measured),
        None => None,
    }
}

/// Run one static drop of radius `radius`.
pub fn run<const D: usize>(
    exp: &DropletExperiment,
    radius: f64,
    ctx: &RunContext<'_>,
) -> StaticRun {
    let clock = Instant::now();
    // A drop released from an ellipse is the oscillating drop's initial shape, at rest.
    let mut sim = match exp.equilibrium.initial_ellipse {
        Some(amplitude) => {
            let mut shaped = exp.clone();
            shaped.oscillation.perturbation = Perturbation::Ellipse {
                amplitude,
                angle: 0.0,
                start: EllipseStart::Cut,
            };
            droplet::build::<D>(&shaped, radius, true)
        }
        None => droplet::build::<D>(exp, radius, false),
    };
    let deformation_start = deformation(&sim, 0.0);
    let r_eq = equivalent_radius(D, sim.len(), sim.volume());
    let q = &exp.equilibrium;
    let scale = droplet::speed_scale(exp, &sim, r_eq);
    sim.set_speed_limit(if scale > 0.0 {
        100.0 * scale
    } else {
        100.0 * sim.l0() / q.duration
    });
    let first_view = droplet::particle_view(&sim);
    let mut samples = Vec::new();
    let mut peak = 0.0f64;
    let mut settled = false;
    let unit = format!("R = {radius}");
    let mut observe = |sim: &Simulation<D>, _: &StepReport| {
        let c = droplet::centre(sim);
        let inner = |i: usize| (sim.pos()[i] - c).norm() < 0.5 * r_eq;
        let (sum, count) = (0..sim.len())
            .filter(|&i| inner(i))
            .fold((0.0, 0usize), |(s, n), i| (s + sim.pressure()[i], n + 1));
        let p_virial = sim.virial_pressure(inner);
        let ke = sim.kinetic_energy();
        peak = peak.max(ke);
        samples.push(Sample {
            t: sim.t(),
            kinetic_energy: ke,
            u_max: sim.u_max(),
            p_inner: sum / count.max(1) as f64 + p_virial,
            p_virial,
            deformation: deformation(sim, 0.0),
        });
        ctx.report(&unit, sim.t(), q.duration, "settling");
        settled = sim.steps() >= 20 && peak > 0.0 && ke < q.kinetic_energy_ratio * peak;
        // A drop released from an ellipse passes through rest at every turn of its
        // oscillation: it runs the whole duration.
        if settled && q.initial_ellipse.is_none() {
            Flow::Stop
        } else {
            Flow::Continue
        }
    };
    // A drop at rest with no force would take no step limit at all: never step more coarsely
    // than 1/200 of the run.
    let mut rule = Adaptive {
        t_end: q.duration,
        u_floor: 0.0,
        cap: q.duration / 200.0,
    };
    let stem = format!("static_R{radius}");
    let failure = super::drive_run(&mut sim, &mut rule, &mut [&mut observe], &stem, ctx);
    let t_end = sim.t();
    let window: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.t >= t_end * (1.0 - q.average_fraction))
        .collect();
    let n = window.len().max(1) as f64;
    let p_inner = window.iter().map(|s| s.p_inner).sum::<f64>() / n;
    let p_virial = window.iter().map(|s| s.p_virial).sum::<f64>() / n;
    let p_inner_std = (window
        .iter()
        .map(|s| (s.p_inner - p_inner).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    let c = droplet::centre(&sim);
    let profile = sim
        .pos()
        .iter()
        .zip(sim.pressure())
        .map(|(r, &p)| ((r - c).norm(), p))
        .collect();
    let no_samples = window.is_empty() || !p_inner.is_finite();
    StaticRun {
        radius_nominal: radius,
        radius: r_eq,
        settled,
        t_end,
        p_inner,
        p_virial,
        p_inner_std,
        sigma: laplace_sigma(D, p_inner, r_eq),
        u_max_end: sim.u_max(),
        deformation_start,
        deformation_end: deformation(&sim, 0.0),
        surface_particles: sim.surface().iter().filter(|&&s| s).count(),
        isolated_particles: free_surface::isolated(sim.pairs()),
        cost: Cost::of(&sim, clock.elapsed().as_secs_f64()),
        samples,
        profile,
        views: [first_view, droplet::particle_view(&sim)],
        failure: failure.or_else(|| no_samples.then(|| "no pressure samples".into())),
    }
}

/// The final deformation the exact linear theory gives a drop released at rest from its
/// initial shape (dimensionless): D_0 Z(t_end); None without a prescribed σ or an ellipse.
pub fn relaxed_deformation(exp: &DropletExperiment, r: &StaticRun) -> Option<f64> {
    exp.equilibrium.initial_ellipse?;
    let sigma = exp.surface_tension.expected_sigma().filter(|&s| s > 0.0)?;
    let drop = ViscousDrop {
        dim: exp.dimension,
        mode: 2,
        density: exp.fluid.density,
        viscosity: exp.fluid.viscosity,
        sigma,
        radius: r.radius,
    };
    let z = drop.released_response(&[r.t_end])?;
    Some(r.deformation_start * z[0])
}

/// The parasitic capillary number max|u| μ/σ at the end (dimensionless), where σ is prescribed.
pub fn capillary_number(exp: &DropletExperiment, r: &StaticRun) -> Option<f64> {
    let sigma = exp.surface_tension.expected_sigma().filter(|&s| s > 0.0)?;
    Some(r.u_max_end * exp.fluid.viscosity / sigma)
}

/// The fit p_in = p_offset + σ/R (2D; 2σ/R in 3D) over the radii that ran.
pub fn fit(exp: &DropletExperiment, runs: &[StaticRun]) -> Option<InverseRadiusFit> {
    let ok: Vec<&StaticRun> = runs.iter().filter(|r| r.failure.is_none()).collect();
    fit_inverse_radius(
        exp.dimension,
        &ok.iter().map(|r| r.radius).collect::<Vec<_>>(),
        &ok.iter().map(|r| r.p_inner).collect::<Vec<_>>(),
    )
    .map(|(p_offset, sigma)| InverseRadiusFit { p_offset, sigma })
}

/// The checks: with a prescribed σ > 0 (CSF), the Laplace σ at each radius and from the fit;
/// otherwise each σ measured, unreferenced, and each run's completion.
pub fn checks(
    exp: &DropletExperiment,
    runs: &[StaticRun],
    fit: Option<InverseRadiusFit>,
) -> Vec<Check> {
    let tol = exp.checks.sigma_relative;
    let mut checks = Vec::new();
    match exp.surface_tension.expected_sigma().filter(|&s| s > 0.0) {
        Some(sigma) => {
            for r in runs {
                let mut c = Check::relative(
                    format!("Laplace: sigma = dp*R at R = {}", r.radius_nominal),
                    r.failure.is_none().then_some(r.sigma),
                    sigma,
                    tol,
                );
                if let Some(f) = &r.failure {
                    c = c.with_note(format!("the run stopped: {f}"));
                }
                checks.push(c);
            }
            if runs.len() > 1 {
                checks.push(Check::relative(
                    "Laplace: sigma from the fit p_in = p_offset + sigma/R",
                    fit.map(|f| f.sigma),
                    sigma,
                    tol,
                ));
            }
            // Released from an ellipse, the drop must come back to the circle of equal area
            // as the exact linear response says: a check the pressure condition does not
            // imply (a lattice-locked or parasitic-current-driven shape would stall).
            for r in runs
                .iter()
                .filter(|_| exp.equilibrium.initial_ellipse.is_some())
            {
                let reference = relaxed_deformation(exp, r);
                let measured = r.failure.is_none().then_some(r.deformation_end);
                let error = measured
                    .zip(reference)
                    .map(|(m, z)| (m - z) / r.deformation_start.abs());
                checks.push(
                    Check::from_error(
                        format!(
                            "relaxation to the circle: final deformation at R = {} against the exact viscous response",
                            r.radius_nominal
                        ),
                        measured,
                        reference,
                        error,
                        exp.checks.relaxation_relative,
                    )
                    .with_note("error = (D_end − D_0 Z(t_end)) / |D_0|"),
                );
                checks.push(Check::reported(
                    format!("parasitic capillary number max|u| mu/sigma at R = {}", r.radius_nominal),
                    measured.and(capillary_number(exp, r)),
                    0.0,
                    None,
                    "reported: the parasitic current of the relaxed drop, including what is left of its decaying oscillation",
                ));
            }
        }
        None => {
            let why = match exp.surface_tension.expected_sigma() {
                Some(_) => "no surface force: only the stability of the drop is judged",
                None => "the model's sigma is not prescribed: it is what is measured",
            };
            for r in runs {
                checks.push(match &r.failure {
                    Some(f) => {
                        Check::stopped(format!("static drop at R = {}", r.radius_nominal), f)
                    }
                    None => Check::unreferenced(
                        format!("sigma = dp*R at R = {}", r.radius_nominal),
                        Some(r.sigma),
                        why,
                    ),
                });
            }
            if runs.len() > 1 {
                checks.push(Check::unreferenced(
                    "sigma from the fit p_in = p_offset + sigma/R",
                    fit.map(|f| f.sigma),
                    why,
                ));
            }
        }
    }
    checks
}

/// The checks of the film run beside the drops: the film's own (its references and mechanical
/// equilibrium, named `film: …`), and the drops' σ from the 1/R fit beside the film's σ plus
/// any prescribed CSF σ — whether σ adds up. That row is reported, not judged: with pair
/// forces the drop's inner pressure carries an offset near the bulk pair pressure that does not
/// scale as 1/R, of which σ/R is a few per cent, so the fit does not resolve σ (issue 13).
pub fn film_checks(
    exp: &DropletExperiment,
    film_exp: &FilmExperiment,
    fit: Option<InverseRadiusFit>,
    run: &FilmRun,
) -> Vec<Check> {
    let mut checks: Vec<Check> = film::checks(
        film_exp,
        std::slice::from_ref(run),
        &film::references(film_exp),
    )
    .into_iter()
    .map(|mut c| {
        c.check = format!("film: {}", c.check);
        c
    })
    .collect();
    let prescribed = match exp.surface_tension {
        SurfaceTensionConfig::Csf { sigma, .. } => sigma,
        _ => 0.0,
    };
    let film_sigma = run.failure.is_none().then_some(run.sigma);
    let Some(reference) = film_sigma.map(|s| s + prescribed) else {
        return checks;
    };
    let measured = fit.map(|f| f.sigma);
    let what = if prescribed > 0.0 {
        "sigma from the 1/R fit against the film's sigma plus the prescribed CSF sigma"
    } else {
        "sigma from the 1/R fit against the film's sigma"
    };
    checks.push(Check::reported(
        what,
        measured,
        reference,
        measured.map(|m| m / reference - 1.0),
        "reported, not judged: the drops' inner pressure carries a pair-pressure offset that does not scale as 1/R, and σ/R is a few per cent of it; trust the film's σ for pair forces",
    ));
    checks
}
