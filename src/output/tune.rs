//! The files of a tuning: `tune.csv/.parquet` (every guess and run against the target) and the
//! summary.

use super::{opt, row};
use crate::config::tune::PifTune;
use crate::results::summary::Details;
use crate::results::{CostTotals, Summary};
use crate::studies::tune::Tuned;
use anyhow::Result;
use rheo_analysis::table::{write_csv_and_parquet, Row};
use std::path::Path;

/// Write the tuning `t` of the file `file` into `dir`.
pub fn write(dir: &Path, file: &str, tune: &PifTune, t: &Tuned) -> Result<()> {
    let target = &tune.target;
    let rows: Vec<Row> = t
        .steps
        .iter()
        .map(|s| {
            row(vec![
                ("step", s.kind.clone().into()),
                (t.axes[0].column(), s.params[0].into()),
                (t.axes[1].column(), s.params[1].into()),
                ("mu_eff", opt(s.mu_eff)),
                ("mu_eff_target", target.mu_eff.into()),
                (
                    "mu_eff_error",
                    opt(s.mu_eff.map(|m| m / target.mu_eff - 1.0)),
                ),
                ("sigma", opt(s.sigma)),
                ("sigma_target", target.sigma.into()),
                ("sigma_error", opt(s.sigma.map(|x| x / target.sigma - 1.0))),
                ("particles", s.cost.particles.into()),
                ("steps", s.cost.steps.into()),
                ("wall_s", s.cost.wall_s.into()),
                (
                    "diagnostic",
                    s.diagnostic.clone().unwrap_or_default().into(),
                ),
            ])
        })
        .collect();
    if !rows.is_empty() {
        write_csv_and_parquet(&rows, &dir.join("tune"))?;
    }
    let runs = t.steps.iter().filter(|s| s.kind.starts_with("run"));
    let summary = Summary::new(
        &tune.name,
        file,
        serde_json::to_value(tune)?,
        t.checks.clone(),
        CostTotals::of(runs.map(|s| (&s.cost, s.diagnostic.is_some()))),
        Details::Tune,
    )
    .with_finding(&t.finding);
    super::summary::write(dir, &summary)
}
