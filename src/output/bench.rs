//! The files of `rheo bench`: `bench.csv/.parquet` (one row per case: µs per particle-step,
//! split by part of the step, PPE iterations, speed-up over one thread) and the summary.

use super::row;
use crate::results::summary::Details;
use crate::results::{us_per_particle_step, Cost, CostTotals, Summary};
use crate::studies::bench::BenchCase;
use anyhow::Result;
use rheo_analysis::table::{write_csv_and_parquet, Row};
use std::path::Path;

/// µs per particle-step of `seconds` spent over case `c`'s timed steps.
pub fn us(c: &BenchCase, seconds: f64) -> f64 {
    us_per_particle_step(seconds, c.particles as f64 * c.steps as f64)
}

/// The row of one case; `base` is the same scene's µs per particle-step on its first thread
/// count, for the speed-up.
pub fn case_row(c: &BenchCase, base: f64) -> Row {
    let total = us(c, c.wall_s);
    row(vec![
        ("scene", c.scene.clone().into()),
        ("particles", c.particles.into()),
        ("threads", c.threads.into()),
        ("steps", c.steps.into()),
        ("wall_s", c.wall_s.into()),
        ("us_per_particle_step", total.into()),
        ("neighbours_us", us(c, c.timers.neighbours).into()),
        ("ppe_assembly_us", us(c, c.timers.ppe_assembly).into()),
        ("ppe_solve_us", us(c, c.timers.ppe_solve).into()),
        ("predictor_us", us(c, c.timers.predictor).into()),
        ("rest_us", us(c, c.timers.rest).into()),
        ("ppe_iterations", c.ppe_iterations.into()),
        ("viscous_iterations", c.viscous_iterations.into()),
        ("preconditioner", c.preconditioner.clone().into()),
        ("warm_up_steps", c.warm_up_steps.into()),
        ("speed_up", (base / total).into()),
    ])
}

/// Write the cases (each with its base for the speed-up) and the summary into `dir`.
pub fn write(dir: &Path, config: serde_json::Value, cases: &[(BenchCase, f64)]) -> Result<()> {
    let rows: Vec<Row> = cases.iter().map(|(c, b)| case_row(c, *b)).collect();
    write_csv_and_parquet(&rows, &dir.join("bench"))?;
    let costs: Vec<Cost> = cases
        .iter()
        .map(|(c, _)| Cost::new(c.particles, c.steps, c.wall_s))
        .collect();
    let summary = Summary::new(
        "bench",
        "(command-line flags)",
        config,
        Vec::new(),
        CostTotals::of(costs.iter().map(|c| (c, false))),
        Details::Bench,
    );
    super::summary::write(dir, &summary)
}
