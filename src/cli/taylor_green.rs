//! `rheo taylor-green`: the Taylor–Green vortex benchmark other SPH codes publish (Re = 100,
//! 100×100 particles, t = 0.5), with its cost and its error against U e^{−8π²t/Re}.

use crate::engine::settings::SolverSettings;
use crate::scenes::taylor_green;
use anyhow::Result;
use rheo_analysis::fit::exponential_rate;
use std::time::Instant;

/// Result of one Taylor–Green run.
#[derive(Clone, Copy, Debug)]
pub struct TaylorGreenResult {
    /// Particles.
    pub particles: usize,
    /// Steps.
    pub steps: usize,
    /// Wall time (s).
    pub wall_s: f64,
    /// max|u| at the end (length/time).
    pub u_max: f64,
    /// U e^{bt} at the end (length/time).
    pub u_exact: f64,
    /// Mean PPE iterations.
    pub ppe_iterations: f64,
    /// Least-squares rate of the kinetic energy over the run (1/time).
    pub energy_rate: f64,
    /// The exact energy rate 2b = −16π²ν (1/time).
    pub energy_rate_exact: f64,
}

/// Run the vortex in the unit box at Reynolds number `re` (U = 1, L = 1) to `t_end`.
pub fn run(
    n: usize,
    re: f64,
    t_end: f64,
    h_over_dx: f64,
    settings: SolverSettings,
) -> Result<TaylorGreenResult> {
    let nu = 1.0 / re;
    let mut sim = taylor_green::simulation(n, re, h_over_dx, settings);
    let clock = Instant::now();
    let (mut t, mut e) = (vec![0.0], vec![sim.kinetic_energy()]);
    while sim.t < t_end * (1.0 - 1e-12) {
        let dt = sim.limits(1.0).min().min(t_end - sim.t);
        sim.step(dt)?;
        t.push(sim.t);
        e.push(sim.kinetic_energy());
    }
    Ok(TaylorGreenResult {
        particles: sim.len(),
        steps: sim.steps,
        wall_s: clock.elapsed().as_secs_f64(),
        u_max: sim.u_max(),
        u_exact: (taylor_green::decay_rate(nu, 1.0) * sim.t).exp(),
        ppe_iterations: sim.ppe_iterations_total as f64 / sim.steps.max(1) as f64,
        energy_rate: exponential_rate(&t, &e).unwrap_or(f64::NAN),
        energy_rate_exact: 2.0 * taylor_green::decay_rate(nu, 1.0),
    })
}

/// Print the benchmark line.
pub fn print(n: usize, re: f64, t_end: f64, h_over_dx: f64) -> Result<()> {
    let r = run(n, re, t_end, h_over_dx, SolverSettings::default())?;
    println!("| Re | particles | h/L0 | t | steps | wall s | µs/particle-step | PPE iterations | max|u| | exact | error | energy rate error |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    println!(
        "| {re} | {} | {h_over_dx} | {t_end} | {} | {:.1} | {:.2} | {:.1} | {:.5} | {:.5} | {:+.3}% | {:+.3}% |",
        r.particles,
        r.steps,
        r.wall_s,
        r.wall_s * 1e6 / (r.particles * r.steps) as f64,
        r.ppe_iterations,
        r.u_max,
        r.u_exact,
        100.0 * (r.u_max / r.u_exact - 1.0),
        100.0 * (r.energy_rate / r.energy_rate_exact - 1.0)
    );
    Ok(())
}
