//! Small-amplitude oscillatory shear in a periodic box (physics.md, "SAOS" and "SAOS numerics").
//!
//! Drives F_x = A sin(l y) sin(ωt), waits until the response is steady (a minimum number of
//! transient periods, then until successive periods agree), records the projected amplitude
//! V(t) = Σ v_x sin(l y) / Σ sin²(l y) over whole measured periods, and reduces it to G′, G″,
//! tan δ, |G*|, |η*|, γ0 and I3/I1, each with its error against the reference where the fluid
//! has one.

use super::{RunContext, TimeStep};
use crate::config::SaosExperiment;
use crate::engine::domain::{PeriodicBox, Vect};
use crate::engine::driver::Flow;
use crate::engine::force::ForceModel;
use crate::engine::isph::{Simulation, SimulationBuilder, StepReport};
use crate::physics::body_force::OscillatoryShearForce;
use crate::results::{Check, Cost};
use crate::scenes::lattice::lattice;
use rheo_analysis::fourier::{least_squares, Amplitudes};
use rheo_analysis::harmonics::third_harmonic_ratio;
use rheo_analysis::moduli::{moduli, standard_errors, Moduli, SaosSetup};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::time::Instant;

/// Everything one frequency of a sweep produced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SaosRun {
    /// ω (1/time).
    pub omega: f64,
    /// None on success, else the diagnostic that stopped the run.
    pub failure: Option<String>,
    /// Least-squares amplitudes over all measured periods.
    pub amplitudes: Option<Amplitudes>,
    /// Amplitudes of each measured period (for the standard error).
    pub per_period: Vec<Amplitudes>,
    /// Times of the measured samples (time).
    pub t: Vec<f64>,
    /// Projected amplitude V at those times (length/time).
    pub v: Vec<f64>,
    /// Periods discarded as transient.
    pub transient_periods: usize,
    /// Whether successive periods agreed within the tolerance before measuring.
    pub steady: bool,
    /// Whether every measured period used the same number of steps (needed by the FFT).
    pub uniform_sampling: bool,
    /// Fewest steps a whole period used (0 before one finished).
    pub steps_per_period: usize,
    /// The cost.
    pub cost: Cost,
}

/// The reference moduli of the fluid at one frequency, where theory gives them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// G′ (pressure).
    pub g_storage: f64,
    /// G″ (pressure).
    pub g_loss: f64,
}

impl Reference {
    /// |G*| (pressure).
    pub fn magnitude(&self) -> f64 {
        self.g_storage.hypot(self.g_loss)
    }
}

/// The figures of one frequency.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Moduli, where the run succeeded.
    pub moduli: Option<Moduli>,
    /// Standard errors of (G′, G″) from the per-period scatter (pressure).
    pub standard_errors: Option<(f64, f64)>,
    /// I3/I1 of V(t).
    pub i3_over_i1: Option<f64>,
    /// The reference moduli: a Newtonian fluid's (0, μω); none for a PIF fluid.
    pub reference: Option<Reference>,
    /// G″/G″_ref − 1.
    pub g_loss_rel_error: Option<f64>,
    /// (G′ − G′_ref)/|G*_ref|.
    pub g_storage_rel_error: Option<f64>,
}

/// The forcing and box of `exp` at `omega`, for the analysis.
pub fn setup(exp: &SaosExperiment, omega: f64) -> SaosSetup {
    SaosSetup {
        density: exp.fluid.density,
        amplitude: exp.saos.amplitude,
        wavenumber: wavenumber(exp),
        omega,
    }
}

/// l = 2π/L_y (1/length).
pub fn wavenumber(exp: &SaosExperiment) -> f64 {
    2.0 * PI / exp.domain.length[1]
}

/// The reference moduli of the fluid at `omega`: G′ = 0, G″ = μω when it is Newtonian by
/// construction (no pair force); none otherwise.
pub fn reference(exp: &SaosExperiment, omega: f64) -> Option<Reference> {
    exp.fluid.pif.is_none().then_some(Reference {
        g_storage: 0.0,
        g_loss: exp.fluid.viscosity * omega,
    })
}

/// Reduce a run to its figures.
pub fn measure(exp: &SaosExperiment, run: &SaosRun) -> Measured {
    let s = setup(exp, run.omega);
    let m = run.amplitudes.map(|a| moduli(&s, &a));
    let reference = reference(exp, run.omega);
    let g_loss_rel_error = m.zip(reference).map(|(m, r)| m.g_loss / r.g_loss - 1.0);
    let g_storage_rel_error = m
        .zip(reference)
        .map(|(m, r)| (m.g_storage - r.g_storage) / r.magnitude());
    let i3_over_i1 = if run.uniform_sampling && run.failure.is_none() {
        third_harmonic_ratio(&run.v, exp.saos.periods)
    } else {
        None
    };
    Measured {
        moduli: m,
        standard_errors: standard_errors(&s, &run.per_period),
        i3_over_i1,
        reference,
        g_loss_rel_error,
        g_storage_rel_error,
    }
}

/// The checks of a sweep, one group per frequency: G″ and G′ against the reference; where the
/// fluid has none, the measured moduli as unreferenced rows, or the run's stop.
pub fn checks(exp: &SaosExperiment, runs: &[(SaosRun, Measured)]) -> Vec<Vec<Check>> {
    runs.iter().map(|(r, m)| run_checks(exp, r, m)).collect()
}

fn run_checks(exp: &SaosExperiment, r: &SaosRun, m: &Measured) -> Vec<Check> {
    let mut out = Vec::new();
    {
        let w = r.omega;
        match (m.reference, &r.failure) {
            (Some(rf), failure) => {
                let mut loss = Check::from_error(
                    format!("G'' = mu*omega at omega = {w}"),
                    m.moduli.map(|m| m.g_loss),
                    Some(rf.g_loss),
                    m.g_loss_rel_error,
                    exp.checks.g_loss_relative,
                );
                let mut storage = Check::from_error(
                    format!("G' = 0 at omega = {w}"),
                    m.moduli.map(|m| m.g_storage),
                    Some(rf.g_storage),
                    m.g_storage_rel_error,
                    exp.checks.g_storage_relative,
                )
                .with_note("error is G'/|G*_ref|");
                if let Some(f) = failure {
                    loss = loss.with_note(format!("the run stopped: {f}"));
                    storage = storage.with_note(format!("the run stopped: {f}"));
                }
                out.push(loss);
                out.push(storage);
            }
            (None, Some(f)) => out.push(Check::stopped(format!("SAOS run at omega = {w}"), f)),
            (None, None) => {
                let why = "a PIF fluid has no analytic SAOS reference";
                out.push(Check::unreferenced(
                    format!("G'' at omega = {w}"),
                    m.moduli.map(|m| m.g_loss),
                    why,
                ));
                out.push(Check::unreferenced(
                    format!("G' at omega = {w}"),
                    m.moduli.map(|m| m.g_storage),
                    why,
                ));
            }
        }
    }
    out
}

/// Build the SAOS simulation of `exp` at frequency `omega`, at rest on its lattice.
pub fn build<const D: usize>(exp: &SaosExperiment, omega: f64) -> Simulation<D> {
    let length = Vect::<D>::from_fn(|k, _| exp.domain.length[k]);
    let domain = PeriodicBox::new(length);
    let counts: [usize; D] = std::array::from_fn(|k| exp.domain.particles[k]);
    let (pos, l0) = lattice(&domain, counts);
    let force = OscillatoryShearForce {
        amplitude: exp.saos.amplitude,
        wavenumber: wavenumber(exp),
        omega,
    };
    let mut forces: Vec<Box<dyn ForceModel<D>>> = vec![Box::new(force)];
    forces.extend(super::pif_force::<D>(&exp.fluid, l0));
    SimulationBuilder::new(
        domain,
        pos,
        l0,
        exp.kernel.h_over_dx * l0,
        exp.fluid.fluid(),
    )
    .settings(exp.solver.clone())
    .forces(forces)
    // A response faster than 1000× the inertial bound A/(ρω) is no longer physics.
    .speed_limit(1e3 * exp.saos.amplitude / (exp.fluid.density * omega))
    .build()
}

/// Projected amplitude V = Σ v_x sin(l y) / Σ sin²(l y) (length/time).
pub fn projected_amplitude<const D: usize>(sim: &Simulation<D>, wavenumber: f64) -> f64 {
    let (num, den) = sim
        .pos()
        .iter()
        .zip(sim.vel())
        .fold((0.0, 0.0), |(a, b), (r, u)| {
            let s = (wavenumber * r[1]).sin();
            (a + u[0] * s, b + s * s)
        });
    num / den
}

/// A whole number of steps to the end of a period. With an adaptive step, a flow that outgrew
/// the step chosen at the period start halves the remaining steps' size, which keeps a whole
/// number of steps in the period.
struct PeriodSteps {
    t_end: f64,
    remaining: usize,
    adaptive: bool,
    last_dt: Option<f64>,
}

impl<const D: usize> TimeStep<D> for PeriodSteps {
    fn next(&mut self, sim: &Simulation<D>) -> Option<f64> {
        if self.remaining == 0 {
            return None;
        }
        if let Some(dt) = self.last_dt {
            if self.adaptive && sim.limits(0.0).min() * 1.25 < dt {
                self.remaining *= 2;
            }
        }
        let dt = (self.t_end - sim.t()) / self.remaining as f64;
        self.remaining -= 1;
        self.last_dt = Some(dt);
        Some(dt)
    }
}

/// Run one frequency to completion or failure.
pub fn run<const D: usize>(exp: &SaosExperiment, omega: f64, ctx: &RunContext<'_>) -> SaosRun {
    let clock = Instant::now();
    let mut sim = build::<D>(exp, omega);
    let cfg = &exp.saos;
    let period = 2.0 * PI / omega;
    let l = wavenumber(exp);
    let unit = format!("omega = {omega}");
    let mut out = SaosRun {
        omega,
        failure: None,
        amplitudes: None,
        per_period: Vec::new(),
        t: Vec::new(),
        v: Vec::new(),
        transient_periods: 0,
        steady: false,
        uniform_sampling: true,
        steps_per_period: 0,
        cost: Cost::default(),
    };
    let mut snapshots = match ctx.snapshots(&format!("omega_{omega}")) {
        Ok(s) => s,
        Err(e) => {
            out.failure = Some(e);
            return out;
        }
    };
    // Before the flow exists, bound its speed by the inertial response A/(ρω).
    let mut u_est = cfg.amplitude / (exp.fluid.density * omega);
    let mut previous: Option<Amplitudes> = None;
    let mut measuring = false;
    let mut measured_steps: Option<usize> = None;
    let mut k = 0usize;
    let result = loop {
        let limit = exp.solver.dt.unwrap_or_else(|| sim.limits(u_est).min());
        let mut steps = cfg
            .min_steps_per_period
            .max((period / limit).ceil() as usize);
        // Measured periods keep one step count (uniform samples for the FFT) unless the flow
        // demands clearly more: u_est already carries a 10% margin and the halving guard still
        // protects the step.
        if let Some(n) = measured_steps {
            if steps * 4 <= n * 5 {
                steps = n;
            }
        }
        let mut rule = PeriodSteps {
            t_end: (k + 1) as f64 * period,
            remaining: steps,
            adaptive: exp.solver.dt.is_none(),
            last_dt: None,
        };
        let (mut tp, mut vp) = (Vec::new(), Vec::new());
        let mut u_peak = 0.0f64;
        let mut sample = |sim: &Simulation<D>, r: &StepReport| {
            u_peak = u_peak.max(r.u_max);
            tp.push(sim.t());
            vp.push(projected_amplitude(sim, l));
            Flow::Continue
        };
        if let Some(f) = super::drive(
            &mut sim,
            &mut rule,
            &mut [&mut sample],
            snapshots.as_mut(),
            ctx,
        ) {
            break Err(f);
        }
        let steps_this_period = tp.len();
        out.steps_per_period = match out.steps_per_period {
            0 => steps_this_period,
            n => n.min(steps_this_period),
        };
        u_est = 1.1 * u_peak;
        let Some(fit) = least_squares(&tp, &vp, omega) else {
            break Err("too few samples in a period to fit its amplitude".into());
        };
        k += 1;
        if measuring {
            match measured_steps {
                None => measured_steps = Some(steps_this_period),
                Some(n) if n != steps_this_period => out.uniform_sampling = false,
                _ => {}
            }
            out.per_period.push(fit);
            out.t.extend(tp);
            out.v.extend(vp);
            ctx.report(
                &unit,
                k as f64,
                (out.transient_periods + cfg.periods) as f64,
                "measuring",
            );
            if out.per_period.len() == cfg.periods {
                break Ok(());
            }
        } else {
            let change = previous.map(|p| (fit.v0 - p.v0).hypot(fit.w0 - p.w0) / fit.magnitude());
            let settled = change.is_some_and(|c| c <= cfg.steady_tolerance);
            if std::env::var_os("RHEO_TRACE").is_some() {
                eprintln!(
                    "omega {omega} period {k}: v0 {:.6e} w0 {:.6e} change {change:?}",
                    fit.v0, fit.w0
                );
            }
            previous = Some(fit);
            // Validation keeps transient_periods ≥ 1: the first period's fit is what the
            // second is compared with.
            if k >= cfg.transient_periods && (settled || k >= cfg.max_transient_periods) {
                measuring = true;
                out.steady = settled;
                out.transient_periods = k;
            }
            ctx.report(
                &unit,
                k as f64,
                (k.max(cfg.transient_periods) + cfg.periods) as f64,
                "settling",
            );
        }
    };
    out.cost = Cost::of(&sim, clock.elapsed().as_secs_f64());
    match result {
        Ok(()) => out.amplitudes = least_squares(&out.t, &out.v, omega),
        Err(e) => out.failure = Some(e),
    }
    out
}
