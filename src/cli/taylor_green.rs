//! `rheo taylor-green`: the Taylor–Green vortex benchmark other SPH codes publish (Re = 100,
//! 100×100 particles, t = 0.5), with its cost and its errors against the exact solution.

use crate::config::{self, taylor_green::TaylorGreenExperiment};
use crate::output::summary::{self, Check, CostTotals};
use crate::protocols::taylor_green::{self, TaylorGreenRun};
use anyhow::{Context, Result};
use rheo_analysis::plot::{write_linear, LinearChart, Series};
use rheo_analysis::table::{write_csv_and_parquet, Row, Value};
use serde_json::json;
use std::path::{Path, PathBuf};

/// The outcome of `rheo taylor-green`.
pub struct TaylorGreenOutcome {
    /// The experiment.
    pub exp: TaylorGreenExperiment,
    /// The run.
    pub run: TaylorGreenRun,
    /// Output folder.
    pub dir: PathBuf,
}

/// The table row of a run.
pub fn table_row(exp: &TaylorGreenExperiment, r: &TaylorGreenRun) -> Row {
    let cols: Vec<(&str, Value)> = vec![
        ("reynolds", exp.reynolds.into()),
        ("particles_per_side", exp.particles.into()),
        ("h_over_dx", exp.kernel.h_over_dx.into()),
        ("t_end", r.t_end.into()),
        ("u_max", r.u_max.into()),
        ("u_exact", r.u_exact.into()),
        ("u_max_error", r.u_max_error.into()),
        ("l1_velocity", r.l1_velocity.into()),
        ("l1_pressure", r.l1_pressure.into()),
        ("energy_rate", r.energy_rate.into()),
        ("energy_rate_exact", r.energy_rate_exact.into()),
        (
            "energy_rate_error",
            (r.energy_rate / r.energy_rate_exact - 1.0).into(),
        ),
        (
            "max_step_displacement_over_h",
            r.max_step_displacement_over_h.into(),
        ),
    ];
    let mut row: Row = cols.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
    row.extend(super::droplet::cost_and_status(&r.cost, &r.failure));
    row
}

/// The self-check: max|u| at the end against U e^{bt}.
pub fn checks(exp: &TaylorGreenExperiment, r: &TaylorGreenRun) -> Vec<Check> {
    let c = Check::relative(
        format!(
            "Taylor-Green: max|u| against U exp(-8 pi^2 t/Re) at t = {}",
            exp.t_end
        ),
        r.failure.is_none().then_some(r.u_max),
        r.u_exact,
        exp.checks.u_max_relative,
    );
    vec![match &r.failure {
        Some(f) => c.with_note(f.clone()),
        None => c,
    }]
}

fn write_files(o: &TaylorGreenOutcome) -> Result<()> {
    let (exp, r, dir) = (&o.exp, &o.run, &o.dir);
    write_csv_and_parquet(&[table_row(exp, r)], &dir.join("taylor_green"))?;
    let samples: Vec<Row> = r
        .history
        .iter()
        .map(|&(t, u, e)| {
            vec![
                ("t".to_string(), t.into()),
                ("u_max".to_string(), u.into()),
                ("kinetic_energy".to_string(), e.into()),
            ]
        })
        .collect();
    write_csv_and_parquet(&samples, &dir.join("series").join("history"))?;
    let b = crate::scenes::taylor_green::decay_rate(1.0 / exp.reynolds, 1.0);
    let t1 = r.t_end;
    let series = vec![
        Series {
            label: "max|u| (rheo)".into(),
            points: r.history.iter().map(|s| (s.0, s.1)).collect(),
            line: true,
            colour: 0,
        },
        Series {
            label: "U exp(bt), exact".into(),
            points: (0..=100)
                .map(|k| {
                    let t = t1 * k as f64 / 100.0;
                    (t, (b * t).exp())
                })
                .collect(),
            line: true,
            colour: 1,
        },
    ];
    write_linear(
        &LinearChart {
            title: format!(
                "{}: Re = {}, {}² particles",
                exp.name, exp.reynolds, exp.particles
            ),
            x_label: "t".into(),
            y_label: "max|u|".into(),
            log_y: true,
            series,
        },
        &dir.join("decay"),
    )
    .map_err(|e| anyhow::anyhow!("plotting: {e}"))
}

/// Run the Taylor–Green experiment of the file at `path`.
pub fn run(path: &Path, out: Option<&Path>) -> Result<TaylorGreenOutcome> {
    let exp = config::load_taylor_green(path)?;
    let dir = super::results_folder(&exp.name, &exp.output, out);
    std::fs::create_dir_all(dir.join("series"))
        .with_context(|| format!("creating {}", dir.display()))?;
    let pool = super::pool(exp.threads)?;
    let run = pool.install(|| taylor_green::run(&exp));
    let o = TaylorGreenOutcome { exp, run, dir };
    write_files(&o)?;
    let c = &o.run.cost;
    let cost = CostTotals::of([(c.particles, c.steps, c.wall_s, o.run.failure.is_some())]);
    summary::write(
        &o.dir,
        "taylor_green",
        path,
        &o.exp,
        &checks(&o.exp, &o.run),
        cost,
        json!({ "run": o.run }),
    )?;
    Ok(o)
}

/// Print the benchmark line.
pub fn print(o: &TaylorGreenOutcome) {
    let (e, r) = (&o.exp, &o.run);
    println!("| Re | particles | h/L0 | t | steps | wall s | µs/particle-step | PPE iterations | max|u| | exact | error | L1 u | L1 p | energy rate error |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    println!(
        "| {} | {} | {} | {:.4} | {} | {:.1} | {:.2} | {:.1} | {:.5} | {:.5} | {:+.3}% | {:.3}% | {:.2}% | {:+.3}% |",
        e.reynolds,
        r.cost.particles,
        e.kernel.h_over_dx,
        r.t_end,
        r.cost.steps,
        r.cost.wall_s,
        r.cost.us_per_particle_step,
        r.cost.ppe_iterations_mean,
        r.u_max,
        r.u_exact,
        100.0 * r.u_max_error,
        100.0 * r.l1_velocity,
        100.0 * r.l1_pressure,
        100.0 * (r.energy_rate / r.energy_rate_exact - 1.0)
    );
    if let Some(f) = &r.failure {
        println!("FAILED: {f}");
    }
    println!("results in {}", o.dir.display());
}
