//! The pressure's time order on the Taylor–Green step (README, "Rotational pressure"): runs of
//! Δt0, Δt0/2, Δt0/4, Δt0/8 against one of Δt0/16 from the same lattice, unshifted by default
//! so that every run keeps the same particles, with and without `rotational_pressure`. Prints
//! each run's L1 pressure difference from the Δt0/16 run and its L1 pressure error against the
//! exact vortex at the step's end t and at its middle t − Δt/2 (where a Crank–Nicolson
//! projection's pressure sits). A diagnostic of the time order, not a check.
//!
//! The second column removes the part of the difference that a value LAG steps behind the
//! step's end would have, LAG (Δt − Δt_ref) Dp/Dt with the exact material derivative.
//!
//! `cargo run --release --example pressure_time_order -- SETTINGS T_END N STEPS0 LAG`, e.g.
//! `-- incremental 0.1 64 25 0.5`; SETTINGS is a comma list of `incremental`, `rotational`,
//! `shifted`, `advected`, `start`, `nomoment` (the defaults otherwise); LAG defaults to 0.5.

use rheo::engine::settings::{MomentCorrection, ProjectionPositions, SolverSettings};
use rheo::protocols::taylor_green::exact;
use rheo::scenes::taylor_green::simulation;

/// Pressures less their mean, positions and velocities after `steps` equal steps to `t_end`.
type State = (Vec<f64>, Vec<[f64; 2]>, Vec<[f64; 2]>);

fn run(n: usize, t_end: f64, steps: usize, s: &SolverSettings) -> State {
    let mut sim = simulation(n, 100.0, 1.5, s.clone());
    let dt = t_end / steps as f64;
    for k in 0..steps {
        if let Err(e) = sim.step(dt) {
            eprintln!("step {k} of {steps}: {e}");
            std::process::exit(1);
        }
    }
    let mean = sim.pressure().iter().sum::<f64>() / sim.len() as f64;
    (
        sim.pressure().iter().map(|p| p - mean).collect(),
        sim.pos().iter().map(|r| [r[0], r[1]]).collect(),
        sim.vel().iter().map(|u| [u[0], u[1]]).collect(),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or(default.to_string());
    let mut s = SolverSettings::default();
    s.shifting.enabled = false;
    for v in arg(0, "default").split(',') {
        match v {
            "incremental" => s.incremental_projection = true,
            "rotational" => s.rotational_pressure = true,
            "shifted" => s.shifting.enabled = true,
            "advected" => s.projection_positions = ProjectionPositions::Advected,
            "start" => s.projection_positions = ProjectionPositions::Start,
            "nomoment" => s.moment_correction = MomentCorrection::Off,
            "default" => {}
            other => panic!("unknown setting `{other}`"),
        }
    }
    let t_end: f64 = arg(1, "0.1").parse().expect("T_END");
    let n: usize = arg(2, "64").parse().expect("N");
    let steps0: usize = arg(3, "25").parse().expect("STEPS0");
    let levels = [1usize, 2, 4, 8, 16];
    let runs: Vec<State> = levels
        .iter()
        .map(|&k| run(n, t_end, steps0 * k, &s))
        .collect();
    let (ref_p, _, _) = runs.last().expect("five runs");
    let nu = 0.01;
    // The exact material derivative Dp/Dt at (x, t_end), by central differences along the
    // exact path: a particle value that lags by Δt/2 differs from the end value by Δt/2 Dp/Dt.
    let material = |x: [f64; 2]| {
        let (u, v, _) = exact(x, nu, t_end);
        let e = 1e-6;
        let ahead = exact([x[0] + e * u, x[1] + e * v], nu, t_end + e).2;
        let behind = exact([x[0] - e * u, x[1] - e * v], nu, t_end - e).2;
        (ahead - behind) / (2.0 * e)
    };
    let dt_ref = t_end / (steps0 * 16) as f64;
    let lag: f64 = arg(4, "0.5").parse().expect("LAG");
    println!("steps, dt, L1 p against the Δt0/16 run (%), the same with each run's p + LAG (Δt − Δt_ref) Dp/Dt (%), against exact at t (%), at t − Δt/2 (%), at t − Δt/2 and x − Δt u/2 (%)");
    for (k, (p, pos, vel)) in levels.iter().zip(&runs) {
        let steps = steps0 * k;
        let dt = t_end / steps as f64;
        let (mut norm, mut own, mut lagged, mut end, mut mid, mut back) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..p.len() {
            let pe = exact(pos[i], nu, t_end).2;
            norm += pe.abs();
            own += (p[i] - ref_p[i]).abs();
            lagged += (p[i] - ref_p[i] + lag * (dt - dt_ref) * material(pos[i])).abs();
            end += (p[i] - pe).abs();
            mid += (p[i] - exact(pos[i], nu, t_end - 0.5 * dt).2).abs();
            let x = [
                pos[i][0] - 0.5 * dt * vel[i][0],
                pos[i][1] - 0.5 * dt * vel[i][1],
            ];
            back += (p[i] - exact(x, nu, t_end - 0.5 * dt).2).abs();
        }
        println!(
            "{steps}, {dt:.3e}, {:.4e}, {:.4e}, {:.4e}, {:.4e}, {:.4e}",
            100.0 * own / norm,
            100.0 * lagged / norm,
            100.0 * end / norm,
            100.0 * mid / norm,
            100.0 * back / norm
        );
    }
}
