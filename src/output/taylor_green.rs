//! The files of a Taylor–Green run: `taylor_green.csv/.parquet`, `decay.svg/png` and
//! `series/history`.

use super::{cost_and_status, plot_error, row};
use crate::config::taylor_green::TaylorGreenExperiment;
use crate::protocols::taylor_green::TaylorGreenRun;
use anyhow::{Context, Result};
use rheo_analysis::plot::{write_linear, LinearChart, Series};
use rheo_analysis::table::{write_csv_and_parquet, Row};
use std::path::Path;

/// The table row of a run.
pub fn table_row(exp: &TaylorGreenExperiment, r: &TaylorGreenRun) -> Row {
    let mut cols = row(vec![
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
        ("energy_rate_error", r.energy_rate_error().into()),
        (
            "max_step_displacement_over_h",
            r.max_step_displacement_over_h.into(),
        ),
    ]);
    // Blank without step halving, so every Taylor–Green table has the same columns.
    let half = r.step_halving.as_ref();
    cols.extend(row(vec![
        (
            "l1_velocity_dt_halving",
            half.map_or(f64::NAN, |h| h.l1_velocity).into(),
        ),
        (
            "l1_velocity_error_dt_halving",
            half.map_or(f64::NAN, |h| h.l1_velocity_error).into(),
        ),
        (
            "max_position_dt_halving",
            half.map_or(f64::NAN, |h| h.max_position).into(),
        ),
        ("dt_halving_steps", half.map_or(0, |h| h.cost.steps).into()),
        (
            "dt_halving_wall_s",
            half.map_or(f64::NAN, |h| h.cost.wall_s).into(),
        ),
    ]));
    cols.extend(cost_and_status(&r.cost, r.failure.as_deref()));
    cols
}

/// The table, the history and the decay plot.
pub fn write(exp: &TaylorGreenExperiment, r: &TaylorGreenRun, dir: &Path) -> Result<()> {
    write_csv_and_parquet(&[table_row(exp, r)], &dir.join("taylor_green"))?;
    let samples: Vec<Row> = r
        .history
        .iter()
        .map(|&(t, u, e)| {
            row(vec![
                ("t", t.into()),
                ("u_max", u.into()),
                ("kinetic_energy", e.into()),
            ])
        })
        .collect();
    let series_dir = dir.join("series");
    std::fs::create_dir_all(&series_dir)
        .with_context(|| format!("creating {}", series_dir.display()))?;
    write_csv_and_parquet(&samples, &series_dir.join("history"))?;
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
    .map_err(plot_error)
}
