//! The files of a stability study: `stability.csv/.parquet` (one row per case), each case's
//! energy history and the energy plot.

use super::{plot_error, row};
use crate::config::study::StabilityStudy;
use crate::studies::stability::CaseResult;
use anyhow::{Context, Result};
use rheo_analysis::plot::{write_linear, LinearChart, Series};
use rheo_analysis::table::{write_csv_and_parquet, Row};
use std::path::Path;

fn case_row(study: &StabilityStudy, r: &CaseResult) -> Row {
    let c = study.cases.iter().find(|c| c.name == r.name);
    let dt = match (c.and_then(|c| c.dt), r.fixed_dt) {
        (Some(d), _) => format!("{}x {:?}", d.factor, d.limit),
        (None, Some(f)) => format!("fixed {f}"),
        (None, None) => "adaptive".to_string(),
    };
    row(vec![
        ("case", r.name.clone().into()),
        (
            "protocol",
            c.map_or(String::new(), |c| format!("{:?}", c.case)).into(),
        ),
        ("time_step", dt.into()),
        ("binding_limit", r.binding_limit.clone().into()),
        ("dt_over_smallest_limit", r.dt_over_smallest_limit.into()),
        ("status", if r.stable { "stable" } else { "stopped" }.into()),
        ("steps", r.cost.steps.into()),
        ("t_end", r.t_end.into()),
        ("duration", r.duration.into()),
        (
            "max_step_displacement_over_h",
            r.max_step_displacement_over_h.into(),
        ),
        ("dt_mean", r.dt_mean.into()),
        ("energy_start", r.energy[0].into()),
        ("energy_peak", r.energy[1].into()),
        ("energy_end", r.energy[2].into()),
        ("particles", r.cost.particles.into()),
        ("wall_s", r.cost.wall_s.into()),
        ("us_per_particle_step", r.cost.us_per_particle_step.into()),
        (
            "diagnostic",
            r.diagnostic.clone().unwrap_or_default().into(),
        ),
    ])
}

/// The table of the cases finished so far.
pub fn write_table(study: &StabilityStudy, results: &[&CaseResult], dir: &Path) -> Result<()> {
    let rows: Vec<Row> = results.iter().map(|r| case_row(study, r)).collect();
    write_csv_and_parquet(&rows, &dir.join("stability"))?;
    Ok(())
}

/// Each case's energy history and the plot of all of them.
pub fn write_energies(study: &StabilityStudy, results: &[&CaseResult], dir: &Path) -> Result<()> {
    let series_dir = dir.join("series");
    std::fs::create_dir_all(&series_dir)
        .with_context(|| format!("creating {}", series_dir.display()))?;
    let mut series = Vec::new();
    for (k, r) in results.iter().enumerate() {
        let samples: Vec<Row> = r
            .history
            .iter()
            .map(|&(t, e)| row(vec![("t", t.into()), ("kinetic_energy", e.into())]))
            .collect();
        write_csv_and_parquet(&samples, &series_dir.join(format!("energy_{}", r.name)))?;
        // Each case on its own clock and scale: t/duration against E/E_peak.
        let peak = r.energy[1].max(f64::MIN_POSITIVE);
        series.push(Series {
            label: format!(
                "{} ({})",
                r.name,
                if r.stable { "stable" } else { "stopped" }
            ),
            points: r
                .history
                .iter()
                .map(|&(t, e)| (t / r.duration, e / peak))
                .collect(),
            line: true,
            colour: k,
        });
    }
    write_linear(
        &LinearChart {
            title: format!("{}: kinetic energy of each case", study.name),
            x_label: "t / duration".into(),
            y_label: "E_k / peak E_k".into(),
            log_y: true,
            series,
        },
        &dir.join("energy"),
    )
    .map_err(plot_error)
}
