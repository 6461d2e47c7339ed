//! `rheo bench`: what one ISPH step costs, per particle and split by part of the step, on the
//! 2D SAOS box at several sizes and thread counts, and on one drop in boxes of two sizes (the
//! empty box must cost nothing). Every bench scene is an experiment file's JSON, parsed and
//! validated like any other, so a bad size is refused with the reason.

use crate::config::droplet::DropletExperiment;
use crate::config::{ConfigError, SaosExperiment};
use crate::engine::driver::{self, FixedSteps};
use crate::engine::isph::{Simulation, Timers};
use crate::engine::linear_solve::Preconditioner;
use crate::experiment::{Experiment, Protocol};
use crate::protocols::{droplet, saos};
use crate::runner::pool;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::path::Path;
use std::time::Instant;

/// Steps taken before timing, so that the shear flow (or the drop's surface) has developed; at
/// least `auto`'s preconditioner trial (the cold solve and two refresh windows) is added, so
/// that what is timed is the preconditioner it chose.
pub const WARM_UP: usize = 10;

/// One measured case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchCase {
    /// What was timed: `saos` or `drop in box k× its diameter`.
    pub scene: String,
    /// Particles.
    pub particles: usize,
    /// Threads.
    pub threads: usize,
    /// Timed steps.
    pub steps: usize,
    /// Wall time of the timed steps (s).
    pub wall_s: f64,
    /// Per-part times of the timed steps (s).
    pub timers: Timers,
    /// Mean PPE iterations of the timed steps.
    pub ppe_iterations: f64,
    /// Mean viscous CG iterations per step (0 where the viscous term is explicit).
    #[serde(default)]
    pub viscous_iterations: f64,
    /// The PPE preconditioner the timed steps used (`auto` resolved).
    #[serde(default)]
    pub preconditioner: String,
    /// Steps run before timing.
    #[serde(default)]
    pub warm_up_steps: usize,
}

/// The SAOS bench scene: the bundled Newtonian box at `n`×`n` particles, ω = 10, with the
/// preconditioner and its refresh period, and with `polymer` the bundled Oldroyd-B fluid
/// (η_s 0.1, η_p 0.4, λ 0.25); refused like any experiment file (`source` names the flags it
/// came from).
pub fn saos_experiment(
    n: usize,
    dimension: usize,
    (preconditioner, refresh): (Preconditioner, usize),
    polymer: bool,
    fourth_order_viscous: bool,
    source: &str,
) -> Result<SaosExperiment, ConfigError> {
    let mut fluid = json!({"density": 1.0, "viscosity": 0.1});
    if polymer {
        fluid["polymer"] = json!({"viscosity": 0.4, "relaxation_time": 0.25});
    }
    let value = json!({
        "name": "bench", "dimension": dimension, "fluid": fluid,
        "box": {"length": vec![1.0; dimension], "particles": vec![n; dimension]},
        "saos": {"amplitude": 0.5, "omega": [10.0], "periods": 1, "transient_periods": 1},
        "solver": {"preconditioner": preconditioner, "preconditioner_refresh": refresh,
                   "fourth_order_viscous": fourth_order_viscous},
        "threads": 1
    });
    match Protocol::Saos.parse(&value, source, Path::new("."))? {
        Experiment::Saos(e) => Ok(e),
        _ => unreachable!("a SAOS parse gives a SAOS experiment"),
    }
}

/// The drop bench scene: one CSF drop (R = 0.2, L0 = 0.01, σ = 1) in a periodic box `scale`
/// times its diameter.
pub fn droplet_experiment(scale: f64) -> Result<DropletExperiment, ConfigError> {
    let value = json!({
        "name": "bench-drop", "dimension": 2, "fluid": {"density": 1.0, "viscosity": 0.05},
        "surface_tension": {"model": "csf", "sigma": 1.0},
        "droplet": {"radius": 0.2, "spacing": 0.01, "box": scale * 0.4},
        "kernel": {"h_over_dx": 1.5}, "threads": 1
    });
    match Protocol::StaticDroplet.parse(&value, "<bench drop>", Path::new("."))? {
        Experiment::StaticDroplet(e) => Ok(e),
        _ => unreachable!("a droplet parse gives a droplet experiment"),
    }
}

fn time<const D: usize>(
    mut sim: Simulation<D>,
    dt: f64,
    steps: usize,
    scene: String,
    threads: usize,
) -> anyhow::Result<BenchCase> {
    let warm_up = WARM_UP.max(
        sim.settings()
            .preconditioner_refresh
            .saturating_mul(2)
            .saturating_add(1),
    );
    let mut warm = FixedSteps { dt, steps: warm_up };
    driver::drive(&mut sim, &mut warm, &mut [], None).map_err(|e| anyhow::anyhow!("{e}"))?;
    sim.reset_timers();
    let it0 = sim.ppe_iterations_total();
    let vi0 = sim.viscous_iterations_total();
    let clock = Instant::now();
    let mut timed = FixedSteps { dt, steps };
    driver::drive(&mut sim, &mut timed, &mut [], None).map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(BenchCase {
        scene,
        particles: sim.len(),
        threads,
        steps,
        wall_s: clock.elapsed().as_secs_f64(),
        timers: sim.timers(),
        ppe_iterations: (sim.ppe_iterations_total() - it0) as f64 / steps.max(1) as f64,
        viscous_iterations: (sim.viscous_iterations_total() - vi0) as f64 / steps.max(1) as f64,
        preconditioner: sim
            .ppe_preconditioner()
            .map_or_else(|| "none".into(), |p| format!("{p:?}").to_lowercase()),
        warm_up_steps: warm_up,
    })
}

/// Time `steps` steps of the SAOS scene `exp` on `threads` threads.
pub fn measure_saos(
    exp: &SaosExperiment,
    threads: usize,
    steps: usize,
) -> anyhow::Result<BenchCase> {
    let omega = 10.0;
    let dt = 2.0 * std::f64::consts::PI / omega / exp.saos.min_steps_per_period as f64;
    let scene = match (exp.fluid.polymer.is_some(), exp.dimension) {
        (true, 3) => "saos 3D, Oldroyd-B",
        (false, 3) => "saos 3D",
        (true, _) => "saos, Oldroyd-B",
        (false, _) => "saos",
    };
    let scene = if exp.solver.fourth_order_viscous {
        format!("{scene}, fourth-order viscous")
    } else {
        scene.to_string()
    };
    pool(Some(threads))?.install(|| match exp.dimension {
        3 => time(
            saos::build::<3>(exp, omega),
            dt,
            steps,
            scene.clone(),
            threads,
        ),
        _ => time(saos::build::<2>(exp, omega), dt, steps, scene, threads),
    })
}

/// Time `steps` steps of the drop scene of box `scale` on `threads` threads.
pub fn measure_droplet(scale: f64, threads: usize, steps: usize) -> anyhow::Result<BenchCase> {
    let exp = droplet_experiment(scale)?;
    pool(Some(threads))?.install(|| {
        let sim = droplet::build::<2>(&exp, exp.droplet.radius, false);
        let dt = sim.limits(0.0).min();
        time(
            sim,
            dt,
            steps,
            format!("drop in a box {scale}x its diameter"),
            threads,
        )
    })
}
