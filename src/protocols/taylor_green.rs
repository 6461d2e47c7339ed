//! The Taylor–Green vortex run to a set time, with the errors other SPH codes publish:
//! max|u| against U e^{bt}, and the L1 velocity and pressure errors against the exact field.

use super::RunContext;
use crate::config::taylor_green::TaylorGreenExperiment;
use crate::engine::domain::Vect;
use crate::engine::driver::{self, Adaptive, Flow};
use crate::engine::isph::{Simulation, StepReport};
use crate::engine::settings::SolverSettings;
use crate::results::{Check, Cost};
use crate::scenes::taylor_green;
use rheo_analysis::convergence::relative_l1_difference;
use rheo_analysis::fit::exponential_rate;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::time::Instant;

/// One recorded step: (t, max|u|, kinetic energy).
pub type Sample = (f64, f64, f64);

/// Everything one Taylor–Green run produced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaylorGreenRun {
    /// None on success, else the diagnostic that stopped the run.
    pub failure: Option<String>,
    /// Time reached (time).
    pub t_end: f64,
    /// max|u| at the end (length/time).
    pub u_max: f64,
    /// U e^{bt} at the end (length/time).
    pub u_exact: f64,
    /// max|u| / (U e^{bt}) − 1.
    pub u_max_error: f64,
    /// Σ|u_i − u(x_i)| / Σ|u(x_i)| at the end.
    pub l1_velocity: f64,
    /// Σ|p_i − p̄ − p(x_i)| / Σ|p(x_i)| at the end (the ISPH pressure is fixed up to a constant).
    pub l1_pressure: f64,
    /// Least-squares rate of the kinetic energy over the run (1/time).
    pub energy_rate: f64,
    /// The exact energy rate 2b (1/time).
    pub energy_rate_exact: f64,
    /// Largest single-step particle displacement over the run, in units of h.
    pub max_step_displacement_over_h: f64,
    /// The companion run at half the step, with `step_halving` (None otherwise).
    #[serde(default)]
    pub step_halving: Option<StepHalving>,
    /// The cost.
    pub cost: Cost,
    /// (t, max|u|, E_k) every step.
    pub history: Vec<Sample>,
}

impl TaylorGreenRun {
    /// The record of a vortex that never finished (its run was interrupted).
    pub fn not_run() -> Self {
        Self {
            failure: Some(crate::engine::driver::INTERRUPTED.into()),
            t_end: 0.0,
            u_max: f64::NAN,
            u_exact: f64::NAN,
            u_max_error: f64::NAN,
            l1_velocity: f64::NAN,
            l1_pressure: f64::NAN,
            energy_rate: f64::NAN,
            energy_rate_exact: f64::NAN,
            max_step_displacement_over_h: f64::NAN,
            step_halving: None,
            cost: Cost::default(),
            history: Vec::new(),
        }
    }

    /// The energy-rate error, rate / exact − 1.
    pub fn energy_rate_error(&self) -> f64 {
        self.energy_rate / self.energy_rate_exact - 1.0
    }
}

/// The vortex again at half the step, against this run particle by particle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepHalving {
    /// Σ|u_i(Δt) − u_i(Δt/2)| / Σ|u(x_i)| at the end: the time error's estimate, C Δt^p (1 − 2^−p)
    /// for a scheme of order p.
    pub l1_velocity: f64,
    /// Σ|e_i(Δt) − e_i(Δt/2)| / Σ|u(x_i)|, e_i = u_i − u_exact(x_i) each at its own run's
    /// positions: the same estimate with the runs' different particle paths taken out to first
    /// order (a shifted run's particles end O(Δt) apart, and ∇u·Δx counts in `l1_velocity`).
    #[serde(default = "not_measured")]
    pub l1_velocity_error: f64,
    /// max_i |x_i(Δt) − x_i(Δt/2)| at the end (length).
    pub max_position: f64,
    /// What the companion run cost.
    pub cost: Cost,
}

/// NaN: what a run record written before `l1_velocity_error` existed reads as it.
fn not_measured() -> f64 {
    f64::NAN
}

impl StepHalving {
    /// The record of a companion run that did not finish.
    fn not_run() -> Self {
        Self {
            l1_velocity: f64::NAN,
            l1_velocity_error: f64::NAN,
            max_position: f64::NAN,
            cost: Cost::default(),
        }
    }
}

/// The exact field at `r` and time `t` for U = 1, L = 1, ρ = 1: (u, v, p).
pub fn exact(r: [f64; 2], nu: f64, t: f64) -> (f64, f64, f64) {
    let k = 2.0 * PI;
    let decay = (taylor_green::decay_rate(nu, 1.0) * t).exp();
    let u = -(k * r[0]).cos() * (k * r[1]).sin() * decay;
    let v = (k * r[0]).sin() * (k * r[1]).cos() * decay;
    let p = -0.25 * ((2.0 * k * r[0]).cos() + (2.0 * k * r[1]).cos()) * decay * decay;
    (u, v, p)
}

/// L1 errors (velocity, pressure) of the simulation against the exact field at its time.
pub fn l1_errors(sim: &Simulation<2>, nu: f64) -> (f64, f64) {
    let p = sim.pressure();
    let mean_p = p.iter().sum::<f64>() / sim.len().max(1) as f64;
    let (mut du, mut u, mut dp, mut pe_sum) = (0.0, 0.0, 0.0, 0.0);
    for ((r, v), &pi) in sim.pos().iter().zip(sim.vel()).zip(p) {
        let (ue, ve, pe) = exact([r[0], r[1]], nu, sim.t());
        du += (v[0] - ue).hypot(v[1] - ve);
        u += ue.hypot(ve);
        dp += (pi - mean_p - pe).abs();
        pe_sum += pe.abs();
    }
    (du / u, dp / pe_sum)
}

/// A vortex driven to its end time.
struct Driven {
    /// The simulation as it ended.
    sim: Simulation<2>,
    /// Every step's sample.
    history: Vec<Sample>,
    /// Largest single-step displacement (h).
    max_disp: f64,
    /// Wall time (s).
    wall: f64,
    /// The diagnostic, if it broke down.
    failure: Option<String>,
}

/// Drive the vortex of `exp` to `exp.t_end` with `solver`, reporting progress as `unit`.
fn drive(
    exp: &TaylorGreenExperiment,
    solver: SolverSettings,
    unit: &str,
    ctx: &RunContext<'_>,
) -> Driven {
    let mut sim = taylor_green::simulation_offset(
        exp.particles,
        exp.lattice_offset,
        exp.reynolds,
        exp.kernel.h_over_dx,
        solver,
    );
    let h = sim.kernel().h;
    let clock = Instant::now();
    let mut history = vec![(0.0, sim.u_max(), sim.kinetic_energy())];
    let mut max_disp = 0.0f64;
    let mut observe = |sim: &Simulation<2>, r: &StepReport| {
        max_disp = max_disp.max(r.max_displacement / h);
        history.push((sim.t(), r.u_max, sim.kinetic_energy()));
        ctx.report(unit, sim.t(), exp.t_end, "decaying");
        Flow::Continue
    };
    let mut rule = Adaptive {
        t_end: exp.t_end,
        u_floor: 1.0,
        cap: f64::INFINITY,
    };
    let failure = super::drive_run(
        &mut sim,
        &mut rule,
        &mut [&mut observe],
        "taylor_green",
        ctx,
    );
    Driven {
        sim,
        history,
        max_disp,
        wall: clock.elapsed().as_secs_f64(),
        failure,
    }
}

/// The step-halving estimate of `main`'s time error: the same vortex at exactly half its step
/// (`main_dt`, time), compared particle by particle (no particle changes index between runs).
fn halve_step(
    exp: &TaylorGreenExperiment,
    main: &Simulation<2>,
    main_dt: f64,
    ctx: &RunContext<'_>,
) -> (StepHalving, Option<String>) {
    let solver = SolverSettings {
        dt: Some(0.5 * main_dt),
        ..exp.solver.clone()
    };
    // Its snapshots would overwrite the run's own.
    let quiet = RunContext {
        snapshots: None,
        ..*ctx
    };
    let half = drive(exp, solver, "vortex at half the step", &quiet);
    let cost = Cost::of(&half.sim, half.wall);
    if let Some(f) = half.failure {
        let failed = StepHalving {
            cost,
            ..StepHalving::not_run()
        };
        // An interrupt stays an interrupt, so that the run is not kept and resumes.
        let why = if f == driver::INTERRUPTED {
            f
        } else {
            format!("the companion run at half the step: {f}")
        };
        return (failed, Some(why));
    }
    let (sim, nu) = (&half.sim, 1.0 / exp.reynolds);
    let pairs = |v: &[Vect<2>]| -> Vec<[f64; 2]> { v.iter().map(|u| [u[0], u[1]]).collect() };
    // Normalised as the L1 error is, by the exact speed at the finer run's particles.
    let exact_u: Vec<[f64; 2]> = sim
        .pos()
        .iter()
        .map(|r| {
            let (u, v, _) = exact([r[0], r[1]], nu, sim.t());
            [u, v]
        })
        .collect();
    let error = |s: &Simulation<2>| -> Vec<[f64; 2]> {
        s.pos()
            .iter()
            .zip(s.vel())
            .map(|(r, u)| {
                let (ue, ve, _) = exact([r[0], r[1]], nu, s.t());
                [u[0] - ue, u[1] - ve]
            })
            .collect()
    };
    let max_position = main
        .pos()
        .iter()
        .zip(sim.pos())
        .map(|(a, b)| sim.domain().separation(a, b).norm())
        .fold(0.0, f64::max);
    let halving = StepHalving {
        l1_velocity: relative_l1_difference(&pairs(main.vel()), &pairs(sim.vel()), &exact_u),
        l1_velocity_error: relative_l1_difference(&error(main), &error(sim), &exact_u),
        max_position,
        cost,
    };
    (halving, None)
}

/// Run the vortex of `exp` (and, with `step_halving`, its companion at half the step); a run
/// that breaks down returns its diagnostic and what it reached (a companion that breaks down
/// fails the run: its errors are then NaN).
pub fn run(exp: &TaylorGreenExperiment, ctx: &RunContext<'_>) -> TaylorGreenRun {
    let nu = 1.0 / exp.reynolds;
    let Driven {
        sim,
        history,
        max_disp,
        wall,
        mut failure,
    } = drive(exp, exp.solver.clone(), "vortex", ctx);
    let cost = Cost::of(&sim, wall);
    let mut step_halving = None;
    if exp.step_halving && failure.is_none() {
        // Validation makes `dt` fixed; the steps taken are the equal ones that reach t_end.
        debug_assert!(exp.solver.dt.is_some(), "step halving needs a fixed step");
        let dt = sim.t() / sim.steps().max(1) as f64;
        let (halving, broke) = halve_step(exp, &sim, dt, ctx);
        step_halving = Some(halving);
        failure = broke;
    }
    let u_exact = (taylor_green::decay_rate(nu, 1.0) * sim.t()).exp();
    let (l1_velocity, l1_pressure) = if failure.is_none() {
        l1_errors(&sim, nu)
    } else {
        (f64::NAN, f64::NAN)
    };
    let (t, e): (Vec<f64>, Vec<f64>) = history.iter().map(|s| (s.0, s.2)).unzip();
    TaylorGreenRun {
        t_end: sim.t(),
        u_max: sim.u_max(),
        u_exact,
        u_max_error: sim.u_max() / u_exact - 1.0,
        l1_velocity,
        l1_pressure,
        energy_rate: exponential_rate(&t, &e).unwrap_or(f64::NAN),
        energy_rate_exact: 2.0 * taylor_green::decay_rate(nu, 1.0),
        max_step_displacement_over_h: max_disp,
        step_halving,
        failure,
        cost,
        history,
    }
}

/// The self-checks against the exact vortex: max|u| at the end against U e^{bt}, and, where the
/// file sets their tolerances, the L1 velocity and pressure errors at the end and the
/// kinetic-energy rate over the run against 2b.
pub fn checks(exp: &TaylorGreenExperiment, r: &TaylorGreenRun) -> Vec<Check> {
    let ok = r.failure.is_none();
    let t = exp.t_end;
    let mut out = vec![Check::relative(
        format!("Taylor-Green: max|u| against U exp(-8 pi^2 t/Re) at t = {t}"),
        ok.then_some(r.u_max),
        r.u_exact,
        exp.checks.u_max_relative,
    )];
    // An L1 error is its own error against the exact field (reference 0).
    let l1 = |name: &str, value: f64, tol: f64| {
        Check::from_error(
            format!("Taylor-Green: L1 {name} error against the exact field at t = {t}"),
            ok.then_some(value),
            Some(0.0),
            ok.then_some(value),
            tol,
        )
    };
    if let Some(tol) = exp.checks.l1_velocity {
        out.push(l1("velocity", r.l1_velocity, tol));
    }
    if let Some(tol) = exp.checks.l1_pressure {
        out.push(l1("pressure", r.l1_pressure, tol));
    }
    if let Some(tol) = exp.checks.energy_rate_relative {
        out.push(Check::relative(
            "Taylor-Green: kinetic-energy rate against 2b = -16 pi^2/Re",
            ok.then_some(r.energy_rate),
            r.energy_rate_exact,
            tol,
        ));
    }
    match &r.failure {
        Some(f) => out
            .into_iter()
            .map(|c| c.with_note(format!("the run stopped: {f}")))
            .collect(),
        None => out,
    }
}
