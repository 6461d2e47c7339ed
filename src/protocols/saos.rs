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
use rheo_analysis::maxwell::{fit_maxwell, MaxwellFit};
use rheo_analysis::moduli::{
    maxwell_moduli, moduli, slowest_decay_rate, standard_errors, Moduli, SaosSetup,
};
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

/// Which analytic fluid a reference belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// G′ = 0, G″ = μω.
    Newtonian,
    /// G′ = η_p λω²/(1 + λ²ω²), G″ = η_s ω + η_p ω/(1 + λ²ω²).
    OldroydB,
}

/// The reference moduli of the fluid at one frequency, where theory gives them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// G′ (pressure).
    pub g_storage: f64,
    /// G″ (pressure).
    pub g_loss: f64,
    /// The fluid it is the exact answer for.
    pub model: Model,
    /// λω, for Oldroyd-B (dimensionless).
    pub lambda_omega: Option<f64>,
    /// Inertia ratio (ρω²/l²)/|G*_ref| (dimensionless).
    pub inertia_ratio: f64,
}

impl Reference {
    /// |G*| (pressure).
    pub fn magnitude(&self) -> f64 {
        self.g_storage.hypot(self.g_loss)
    }

    /// Where the checks hold it to its tolerance: always for a Newtonian fluid; for Oldroyd-B
    /// where 0.1 ≤ λω ≤ 10 and the inertia ratio is at most 1 (beyond, G′ is a small difference
    /// of large terms, or the polymer barely shows: the figures are reported, not held).
    pub fn held(&self) -> bool {
        match self.model {
            Model::Newtonian => true,
            Model::OldroydB => {
                let x = self.lambda_omega.unwrap_or(0.0);
                (0.1..=10.0).contains(&x) && self.inertia_ratio <= 1.0
            }
        }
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
    /// The reference moduli: a Newtonian or Oldroyd-B fluid's; none for a PIF fluid.
    pub reference: Option<Reference>,
    /// G″/G″_ref − 1.
    pub g_loss_rel_error: Option<f64>,
    /// Newtonian: (G′ − 0)/|G*_ref|; Oldroyd-B: G′/G′_ref − 1.
    pub g_storage_rel_error: Option<f64>,
    /// tan δ / tan δ_ref − 1 (Oldroyd-B).
    pub tan_delta_rel_error: Option<f64>,
}

/// A at frequency `omega` (force per unit volume): the sweep's one amplitude, or its entry for
/// this ω.
pub fn amplitude(exp: &SaosExperiment, omega: f64) -> f64 {
    let k = exp
        .saos
        .omega
        .values()
        .iter()
        .position(|&w| w == omega)
        .unwrap_or(0);
    exp.saos.amplitude.at(k)
}

/// The forcing and box of `exp` at `omega`, for the analysis.
pub fn setup(exp: &SaosExperiment, omega: f64) -> SaosSetup {
    SaosSetup {
        density: exp.fluid.density,
        amplitude: amplitude(exp, omega),
        wavenumber: wavenumber(exp),
        omega,
    }
}

/// l = 2π/L_y (1/length).
pub fn wavenumber(exp: &SaosExperiment) -> f64 {
    2.0 * PI / exp.domain.length[1]
}

/// The reference moduli of the fluid at `omega`: a Newtonian fluid's G′ = 0, G″ = μω, or an
/// Oldroyd-B fluid's (`maxwell_moduli` with G = η_p/λ); none with a pair force.
pub fn reference(exp: &SaosExperiment, omega: f64) -> Option<Reference> {
    if exp.fluid.pif.is_some() {
        return None;
    }
    let eta_s = exp.fluid.viscosity;
    let l = wavenumber(exp);
    let inertia = exp.fluid.density * omega * omega / (l * l);
    Some(match exp.fluid.polymer {
        None => Reference {
            g_storage: 0.0,
            g_loss: eta_s * omega,
            model: Model::Newtonian,
            lambda_omega: None,
            inertia_ratio: inertia / (eta_s * omega),
        },
        Some(p) => {
            let lam = p.relaxation_time;
            let (g1, g2) = maxwell_moduli(p.viscosity / lam, lam, eta_s, omega);
            Reference {
                g_storage: g1,
                g_loss: g2,
                model: Model::OldroydB,
                lambda_omega: Some(lam * omega),
                inertia_ratio: inertia / g1.hypot(g2),
            }
        }
    })
}

/// Reduce a run to its figures.
pub fn measure(exp: &SaosExperiment, run: &SaosRun) -> Measured {
    let s = setup(exp, run.omega);
    let m = run.amplitudes.map(|a| moduli(&s, &a));
    let reference = reference(exp, run.omega);
    let both = m.zip(reference);
    let g_loss_rel_error = both.map(|(m, r)| m.g_loss / r.g_loss - 1.0);
    let g_storage_rel_error = both.map(|(m, r)| match r.model {
        Model::Newtonian => (m.g_storage - r.g_storage) / r.magnitude(),
        Model::OldroydB => m.g_storage / r.g_storage - 1.0,
    });
    let tan_delta_rel_error = both
        .filter(|(_, r)| r.model == Model::OldroydB)
        .map(|(m, r)| m.tan_delta / (r.g_loss / r.g_storage) - 1.0);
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
        tan_delta_rel_error,
    }
}

/// The single-mode Maxwell fit (G, λ, η_s with standard errors) to the moduli of the runs that
/// finished: a Newtonian fluid gives G → 0, an Oldroyd-B fluid its own parameters.
pub fn maxwell_fit(runs: &[(SaosRun, Measured)]) -> Option<MaxwellFit> {
    let ok: Vec<(f64, Moduli)> = runs
        .iter()
        .filter(|(r, _)| r.failure.is_none())
        .filter_map(|(r, m)| m.moduli.map(|md| (r.omega, md)))
        .collect();
    fit_maxwell(
        &ok.iter().map(|x| x.0).collect::<Vec<_>>(),
        &ok.iter().map(|x| x.1.g_storage).collect::<Vec<_>>(),
        &ok.iter().map(|x| x.1.g_loss).collect::<Vec<_>>(),
    )
}

/// The checks of a sweep, one group per frequency: the moduli against the reference (G″ and
/// G′ = 0 for a Newtonian fluid; G′, G″ and tan δ for Oldroyd-B, held where the reference is
/// well conditioned and reported beyond); where the fluid has none, the measured moduli as
/// unreferenced rows, or the run's stop.
pub fn checks(exp: &SaosExperiment, runs: &[(SaosRun, Measured)]) -> Vec<Vec<Check>> {
    runs.iter()
        .map(|(r, m)| {
            let checks = run_checks(exp, r, m);
            match unsteady_note(exp, r) {
                Some(note) => checks.into_iter().map(|c| c.with_note(&note)).collect(),
                None => checks,
            }
        })
        .collect()
}

/// Why a finished run's moduli are of a response still drifting: its periods never agreed
/// within the tolerance before measuring began (None for a steady or a stopped run).
fn unsteady_note(exp: &SaosExperiment, r: &SaosRun) -> Option<String> {
    (r.failure.is_none() && !r.steady && r.amplitudes.is_some()).then(|| {
        format!(
            "not steady: successive periods still differed by more than saos.steady_tolerance = {} after {} transient periods (saos.max_transient_periods = {}); the moduli are of a drifting response",
            exp.saos.steady_tolerance, r.transient_periods, exp.saos.max_transient_periods
        )
    })
}

fn run_checks(exp: &SaosExperiment, r: &SaosRun, m: &Measured) -> Vec<Check> {
    let w = r.omega;
    let md = m.moduli;
    let stopped = |c: Check| match &r.failure {
        Some(f) => c.with_note(format!("the run stopped: {f}")),
        None => c,
    };
    match (m.reference, &r.failure) {
        (Some(rf), _) if rf.model == Model::Newtonian => vec![
            stopped(Check::from_error(
                format!("G'' = mu*omega at omega = {w}"),
                md.map(|m| m.g_loss),
                Some(rf.g_loss),
                m.g_loss_rel_error,
                exp.checks.g_loss_relative,
            )),
            stopped(
                Check::from_error(
                    format!("G' = 0 at omega = {w}"),
                    md.map(|m| m.g_storage),
                    Some(rf.g_storage),
                    m.g_storage_rel_error,
                    exp.checks.g_storage_relative,
                )
                .with_note("error is G'/|G*_ref|"),
            ),
        ],
        (Some(rf), _) => {
            let tol = exp.checks.viscoelastic_relative;
            let rows = [
                (
                    "G'",
                    md.map(|m| m.g_storage),
                    rf.g_storage,
                    m.g_storage_rel_error,
                    tol,
                ),
                (
                    "G''",
                    md.map(|m| m.g_loss),
                    rf.g_loss,
                    m.g_loss_rel_error,
                    tol,
                ),
                // A ratio's relative error is at most the sum of its parts'.
                (
                    "tan delta",
                    md.map(|m| m.tan_delta),
                    rf.g_loss / rf.g_storage,
                    m.tan_delta_rel_error,
                    2.0 * tol,
                ),
            ];
            rows.into_iter()
                .map(|(name, measured, reference, error, tol)| {
                    let check = format!("{name} = Oldroyd-B at omega = {w}");
                    if rf.held() {
                        stopped(Check::from_error(check, measured, Some(reference), error, tol))
                    } else {
                        Check::reported(
                            check,
                            measured,
                            reference,
                            error,
                            format!(
                                "reported, not held: lambda*omega = {:.3}, inertia ratio {:.3} (held for 0.1 <= lambda*omega <= 10 and a ratio <= 1)",
                                rf.lambda_omega.unwrap_or(f64::NAN),
                                rf.inertia_ratio
                            ),
                        )
                    }
                })
                .collect()
        }
        (None, Some(f)) => vec![Check::stopped(format!("SAOS run at omega = {w}"), f)],
        (None, None) => {
            let why = "a PIF fluid has no analytic SAOS reference";
            vec![
                Check::unreferenced(format!("G'' at omega = {w}"), md.map(|m| m.g_loss), why),
                Check::unreferenced(format!("G' at omega = {w}"), md.map(|m| m.g_storage), why),
            ]
        }
    }
}

/// Build the SAOS simulation of `exp` at frequency `omega`, at rest on its lattice.
pub fn build<const D: usize>(exp: &SaosExperiment, omega: f64) -> Simulation<D> {
    let length = Vect::<D>::from_fn(|k, _| exp.domain.length[k]);
    let domain = PeriodicBox::new(length);
    let counts: [usize; D] = std::array::from_fn(|k| exp.domain.particles[k]);
    let (pos, l0) = lattice(&domain, counts);
    let force = OscillatoryShearForce {
        amplitude: amplitude(exp, omega),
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
    .polymer(exp.fluid.oldroyd_b())
    // A response faster than 1000× the inertial bound A/(ρω) is no longer physics.
    .speed_limit(1e3 * amplitude(exp, omega) / (exp.fluid.density * omega))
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

/// Periods that eight slowest decay times of the fluid's free modes span at `omega` (0 without
/// a model: a PIF fluid relies on the steady test alone).
pub fn settling_periods(exp: &SaosExperiment, omega: f64) -> usize {
    if exp.fluid.pif.is_some() {
        return 0;
    }
    let (eta_p, lam) = exp
        .fluid
        .polymer
        .map_or((0.0, 0.0), |p| (p.viscosity, p.relaxation_time));
    let rate = slowest_decay_rate(
        exp.fluid.density,
        exp.fluid.viscosity,
        eta_p,
        lam,
        wavenumber(exp),
    );
    if !rate.is_finite() || rate <= 0.0 {
        return 0;
    }
    // e^−8 = 3e-4 of the start-up transient is left: below what the operators' 0.5–1% errors
    // allow to see (six decay times left 0.25%, a quarter of the 1% budget).
    let periods = 8.0 / rate * omega / (2.0 * PI);
    // Capped so an absurd rate cannot turn into an endless wait (max_transient_periods rules).
    periods.ceil().min(1e6) as usize
}

/// A whole number of steps to the end of a period. With an adaptive step, a flow that outgrew
/// the step chosen at the period start halves the remaining steps' size, which keeps a whole
/// number of steps in the period.
struct PeriodSteps {
    t_end: f64,
    remaining: usize,
    adaptive: bool,
    last_dt: Option<f64>,
    /// Set when the halving asked for more than `MAX_STEPS_PER_PERIOD` steps.
    stalled: bool,
}

/// The most steps a period may take: beyond, the limits have collapsed (a pair force or a
/// speed far past what the scene can step) and the run would not end.
pub const MAX_STEPS_PER_PERIOD: f64 = 1e7;

/// Why a period was not stepped when its limit asks for `steps` steps.
fn stalled(steps: f64) -> String {
    format!("a period would take {steps:.3e} steps (more than {MAX_STEPS_PER_PERIOD:.0e}): the time-step limits collapsed")
}

impl<const D: usize> TimeStep<D> for PeriodSteps {
    fn next(&mut self, sim: &Simulation<D>) -> Option<f64> {
        if self.remaining == 0 {
            return None;
        }
        if let Some(dt) = self.last_dt {
            if self.adaptive && sim.limits(0.0).min() * 1.25 < dt {
                self.remaining = self.remaining.saturating_mul(2);
                if self.remaining as f64 > MAX_STEPS_PER_PERIOD {
                    self.stalled = true;
                    return None;
                }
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
    let mut u_est = amplitude(exp, omega) / (exp.fluid.density * omega);
    // The fluid's own free modes must have died before a period counts: at least eight times
    // the slowest decay time where the fluid's model gives it (physics.md), whatever the
    // tolerance test says of two nearly equal periods.
    let min_transient = settling_periods(exp, omega)
        .min(cfg.max_transient_periods)
        .max(cfg.transient_periods);
    let mut previous: Option<Amplitudes> = None;
    let mut measuring = false;
    let mut measured_steps: Option<usize> = None;
    let mut k = 0usize;
    let result = loop {
        let limit = exp.solver.dt.unwrap_or_else(|| sim.limits(u_est).min());
        let wanted = (period / limit).ceil();
        // NaN too: a limit that is not a number steps nothing.
        if wanted.is_nan() || wanted > MAX_STEPS_PER_PERIOD {
            break Err(stalled(wanted));
        }
        let mut steps = cfg.min_steps_per_period.max(wanted as usize);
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
            stalled: false,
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
        if rule.stalled {
            break Err(stalled(rule.remaining as f64));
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
                esay!(
                    "omega {omega} period {k}: v0 {:.6e} w0 {:.6e} change {change:?}",
                    fit.v0,
                    fit.w0
                );
            }
            previous = Some(fit);
            // Validation keeps transient_periods ≥ 1: the first period's fit is what the
            // second is compared with.
            if k >= min_transient && (settled || k >= cfg.max_transient_periods) {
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
