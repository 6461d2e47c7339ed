//! Stability studies: named hard cases, each stepped to its duration (adaptive, or a multiple
//! of one time-step limit), never panicking: a breakdown becomes the case's diagnostic.

use crate::config::droplet::DropletExperiment;
use crate::config::study::{CaseExpectation, DtOverride, LimitKind, StabilityCase, StabilityStudy};
use crate::engine::driver::{out_of_reach, Flow, TimeStep};
use crate::engine::isph::{Simulation, StepReport};
use crate::engine::timestep::TimestepLimits;
use crate::experiment::Experiment;
use crate::protocols::{droplet, film, saos, RunContext};
use crate::results::summary::CaseOutcome;
use crate::results::{Check, Cost};
use crate::runner::{run_units, Plan, Record};
use crate::scenes::taylor_green;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// What one hard case did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// Case name.
    pub name: String,
    /// Reached its duration without a breakdown.
    pub stable: bool,
    /// The diagnostic that stopped it.
    pub diagnostic: Option<String>,
    /// It asked for a multiple of a limit that does not apply in its scene, so it did not
    /// run: a fault of the file, which no expectation can make a pass.
    #[serde(default)]
    pub inapplicable: bool,
    /// Time it stopped at (or reached) (time).
    pub t_end: f64,
    /// Its duration (time).
    pub duration: f64,
    /// Largest single-step particle displacement, in units of h.
    pub max_step_displacement_over_h: f64,
    /// Mean step (time).
    pub dt_mean: f64,
    /// The experiment's fixed `solver.dt` that the case stepped with (time); none when adaptive.
    #[serde(default)]
    pub fixed_dt: Option<f64>,
    /// The limits at the first step (time; infinite where a limit does not apply).
    pub limits_at_start: TimestepLimits,
    /// Which limit was the smallest at the first step.
    pub binding_limit: String,
    /// First step over the smallest limit (> 1 means the step exceeded every safe bound).
    pub dt_over_smallest_limit: f64,
    /// Kinetic energy at the start, its peak, and at the end (energy).
    pub energy: [f64; 3],
    /// The cost.
    pub cost: Cost,
    /// (t, kinetic energy) every step.
    pub history: Vec<(f64, f64)>,
}

impl Record for CaseResult {
    fn failure(&self) -> Option<&str> {
        self.diagnostic.as_deref()
    }
}

fn pick(l: &TimestepLimits, k: LimitKind) -> f64 {
    match k {
        LimitKind::Cfl => l.cfl,
        LimitKind::Viscous => l.viscous,
        LimitKind::Body => l.body,
        LimitKind::Force => l.force,
    }
}

/// The case's step: `factor` × one limit, or the smallest limit capped at `cap`; the first
/// step's limits are recorded.
struct CaseStep {
    duration: f64,
    u_floor: f64,
    cap: f64,
    over: Option<DtOverride>,
    first: Option<(TimestepLimits, String, f64)>,
    /// Why the case could not start: not a run, so no verdict on its stability.
    refused: Option<String>,
    /// Why the run stopped short of its duration after it started.
    stalled: Option<String>,
}

impl<const D: usize> TimeStep<D> for CaseStep {
    fn next(&mut self, sim: &Simulation<D>) -> Option<f64> {
        if sim.t() >= self.duration * (1.0 - 1e-12) {
            return None;
        }
        let limits = sim.limits(self.u_floor);
        let dt = match self.over {
            Some(DtOverride { limit, factor }) => {
                let l = pick(&limits, limit);
                if !l.is_finite() {
                    self.refused = Some(format!(
                        "the {limit:?} limit does not apply in this scene (it is infinite), so it cannot be exceeded; choose a limit that applies (cases[].dt.limit)"
                    ));
                    return None;
                }
                factor * l
            }
            // The experiment's fixed step is what the case tests, as in its own protocol.
            None => sim
                .settings()
                .dt
                .unwrap_or_else(|| limits.min().min(self.cap)),
        };
        if let Some(d) = out_of_reach(sim, self.duration - sim.t(), dt) {
            if sim.steps() == 0 {
                // Not a verdict on the case's stability: the case was never a run (a failed
                // check).
                self.refused = Some(d);
            } else {
                // Limits that collapsed mid-run (a NaN speed, a step of zero): the run stopped,
                // and an unstable case says so.
                self.stalled = Some(d);
            }
            return None;
        }
        if self.first.is_none() {
            let named = [
                (LimitKind::Cfl, limits.cfl),
                (LimitKind::Viscous, limits.viscous),
                (LimitKind::Body, limits.body),
                (LimitKind::Force, limits.force),
            ];
            let (k, smallest) = named
                .into_iter()
                .fold((LimitKind::Cfl, f64::INFINITY), |a, b| {
                    if b.1 < a.1 {
                        b
                    } else {
                        a
                    }
                });
            self.first = Some((limits, format!("{k:?}").to_lowercase(), dt / smallest));
        }
        Some(dt.min(self.duration - sim.t()))
    }

    fn stalled(&self, _sim: &Simulation<D>) -> Option<String> {
        self.stalled.clone()
    }
}

/// Step `sim` to the case's duration.
fn drive<const D: usize>(
    mut sim: Simulation<D>,
    case: &StabilityCase,
    u_floor: f64,
    max_dt: f64,
    ctx: &RunContext<'_>,
) -> CaseResult {
    let clock = Instant::now();
    let h = sim.kernel().h;
    let e0 = sim.kinetic_energy();
    let limits_at_start = sim.limits(u_floor);
    let mut history = vec![(0.0, e0)];
    let mut energy = [e0, e0, e0];
    let mut max_disp = 0.0f64;
    // A scene with no motion and no force sets no limit: never step more coarsely than 1/100
    // of the run (or than the protocol's own resolution, `max_dt`).
    let mut rule = CaseStep {
        duration: case.duration,
        u_floor,
        cap: max_dt.min(case.duration / 100.0),
        over: case.dt,
        first: None,
        refused: None,
        stalled: None,
    };
    let mut observe = |sim: &Simulation<D>, r: &StepReport| {
        max_disp = max_disp.max(r.max_displacement / h);
        let e = sim.kinetic_energy();
        energy[1] = energy[1].max(e);
        energy[2] = e;
        history.push((sim.t(), e));
        ctx.report(&case.name, sim.t(), case.duration, "stepping");
        Flow::Continue
    };
    let diagnostic = crate::protocols::drive(&mut sim, &mut rule, &mut [&mut observe], None, ctx);
    let inapplicable = diagnostic.is_none() && rule.refused.is_some();
    let diagnostic = diagnostic.or(rule.refused.take());
    let (limits, binding, ratio) =
        rule.first
            .take()
            .unwrap_or((limits_at_start, String::new(), f64::NAN));
    CaseResult {
        name: case.name.clone(),
        stable: diagnostic.is_none(),
        diagnostic,
        inapplicable,
        t_end: sim.t(),
        duration: case.duration,
        max_step_displacement_over_h: max_disp,
        dt_mean: sim.t() / sim.steps().max(1) as f64,
        fixed_dt: sim.settings().dt.filter(|_| case.dt.is_none()),
        limits_at_start: limits,
        binding_limit: binding,
        dt_over_smallest_limit: ratio,
        energy,
        cost: Cost::of(&sim, clock.elapsed().as_secs_f64()),
        history,
    }
}

/// Build the case's scene and run it.
pub fn run_case(case: &StabilityCase, exp: &Experiment, ctx: &RunContext<'_>) -> CaseResult {
    match exp {
        Experiment::TaylorGreen(e) => {
            let sim = taylor_green::simulation_offset(
                e.particles,
                e.lattice_offset,
                e.reynolds,
                e.kernel.h_over_dx,
                e.solver.clone(),
            );
            drive(sim, case, 1.0, f64::INFINITY, ctx)
        }
        Experiment::Saos(e) => {
            let w = e.saos.omega.values()[0];
            // Before the flow exists, bound its speed by the inertial response A/(ρω).
            let u = saos::amplitude(e, w) / (e.fluid.density * w);
            // The protocol's fewest steps per period still hold.
            let per_period = 2.0 * std::f64::consts::PI / w / e.saos.min_steps_per_period as f64;
            match e.dimension {
                3 => drive(saos::build::<3>(e, w), case, u, per_period, ctx),
                _ => drive(saos::build::<2>(e, w), case, u, per_period, ctx),
            }
        }
        Experiment::StaticDroplet(e) | Experiment::OscillatingDroplet(e) => {
            let perturbed = matches!(exp, Experiment::OscillatingDroplet(_));
            fn go<const D: usize>(
                e: &DropletExperiment,
                perturbed: bool,
                case: &StabilityCase,
                ctx: &RunContext<'_>,
            ) -> CaseResult {
                let mut sim = droplet::build::<D>(e, e.droplet.radius, perturbed);
                let u = droplet::speed_scale(e, &sim, e.droplet.radius);
                sim.set_speed_limit(100.0 * u.max(sim.l0() / case.duration));
                drive(sim, case, u, f64::INFINITY, ctx)
            }
            match e.dimension {
                3 => go::<3>(e, perturbed, case, ctx),
                _ => go::<2>(e, perturbed, case, ctx),
            }
        }
        Experiment::Film(e) => {
            let base = e.cases()[0];
            match e.dimension {
                3 => {
                    let (sim, u) = film::build::<3>(e, base);
                    drive(sim, case, u, f64::INFINITY, ctx)
                }
                _ => {
                    let (sim, u) = film::build::<2>(e, base);
                    drive(sim, case, u, f64::INFINITY, ctx)
                }
            }
        }
    }
}

/// The check of a case: it runs, or it stops with a diagnostic (a NaN that got through without
/// one is the failure); where the file says which, that is what is judged.
pub fn check(case: &StabilityCase, r: &CaseResult) -> Check {
    let clean = r.stable && r.energy.iter().all(|e| e.is_finite());
    let what = match &r.diagnostic {
        Some(d) => format!("stopped: {d}"),
        None => "ran to its duration".into(),
    };
    if r.inapplicable {
        return Check::holds(
            format!("stability: `{}` can run as its file asks", r.name),
            None,
            false,
            format!("it did not run: {what}"),
        );
    }
    match case.expect {
        None => Check::holds(
            format!(
                "stability: `{}` runs stably or stops with a diagnostic",
                r.name
            ),
            Some(r.max_step_displacement_over_h),
            clean || r.diagnostic.is_some(),
            what,
        ),
        Some(CaseExpectation::Stable) => Check::holds(
            format!("stability: `{}` runs stably", r.name),
            Some(r.max_step_displacement_over_h),
            clean,
            what,
        ),
        Some(CaseExpectation::Stops) => Check::holds(
            format!("stability: `{}` stops with a diagnostic", r.name),
            Some(r.max_step_displacement_over_h),
            true,
            "",
        )
        .expected(r.diagnostic.is_some(), &what),
    }
}

/// The case as the summary records it.
pub fn outcome(r: &CaseResult) -> CaseOutcome {
    CaseOutcome {
        name: r.name.clone(),
        stable: r.stable,
        diagnostic: r.diagnostic.clone(),
        steps: r.cost.steps,
        t_end: r.t_end,
        max_step_displacement_over_h: r.max_step_displacement_over_h,
        dt_over_smallest_limit: r
            .dt_over_smallest_limit
            .is_finite()
            .then_some(r.dt_over_smallest_limit),
        binding_limit: r.binding_limit.clone(),
    }
}

/// Run every case (in parallel); `done` sees each as it finishes.
pub fn run(
    study: &StabilityStudy,
    exps: &[Experiment],
    plan: &Plan<'_>,
    ctx: &RunContext<'_>,
    mut done: impl FnMut(&CaseResult, bool),
) -> anyhow::Result<Vec<Option<CaseResult>>> {
    let items: Vec<usize> = (0..study.cases.len()).collect();
    run_units(
        &Plan {
            concurrent: true,
            ..*plan
        },
        &items,
        |&k| format!("case{k}"),
        |&k| run_case(&study.cases[k], &exps[k], ctx),
        |_, r, kept| done(r, kept),
    )
}

#[cfg(test)]
mod tests {
    use super::{CaseStep, DtOverride, LimitKind};
    use crate::engine::driver::TimeStep;
    use crate::engine::settings::SolverSettings;
    use crate::scenes::taylor_green;

    fn rule(factor: f64) -> CaseStep {
        CaseStep {
            duration: 0.1,
            u_floor: 1.0,
            cap: f64::INFINITY,
            over: Some(DtOverride {
                limit: LimitKind::Cfl,
                factor,
            }),
            first: None,
            refused: None,
            stalled: None,
        }
    }

    /// A step of zero before the first step: the case never ran (refused, no verdict); after
    /// steps were taken: the run stopped (stalled, an unstable case).
    #[test]
    fn limits_collapsed_before_the_run_refuse_it_and_after_stop_it() {
        let mut sim = taylor_green::simulation(8, 100.0, 1.3, SolverSettings::default());
        let mut before = rule(0.0);
        assert_eq!(TimeStep::<2>::next(&mut before, &sim), None);
        assert!(before.refused.is_some() && before.stalled.is_none());
        let mut good = rule(0.5);
        let dt = TimeStep::<2>::next(&mut good, &sim).unwrap();
        sim.step(dt).unwrap();
        let mut after = rule(0.0);
        assert_eq!(TimeStep::<2>::next(&mut after, &sim), None);
        assert!(after.refused.is_none());
        let why = TimeStep::<2>::stalled(&after, &sim).unwrap();
        assert!(why.contains("at step 1"), "{why}");
    }
}
