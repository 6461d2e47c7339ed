//! The files of a tuning: `tune.csv/.parquet` (every guess and run against the target) and the
//! summary.

use super::{opt, row};
use crate::config::tune::{PifTune, Property};
use crate::results::summary::Details;
use crate::results::{CostTotals, Summary};
use crate::studies::tune::Tuned;
use anyhow::Result;
use rheo_analysis::table::{write_csv_and_parquet, Row};
use std::path::Path;

/// Write the tuning `t` of the file `file` into `dir`.
pub fn write(dir: &Path, file: &str, tune: &PifTune, t: &Tuned) -> Result<()> {
    let pairs = tune.target.pairs();
    let rows: Vec<Row> = t
        .steps
        .iter()
        .map(|s| {
            let mut cells = vec![
                ("step".to_string(), s.kind.clone().into()),
                (t.axes[0].column().to_string(), s.params[0].into()),
                (t.axes[1].column().to_string(), s.params[1].into()),
            ];
            for (p, v) in pairs {
                let got = s.values.get(p);
                cells.push((p.name().to_string(), opt(got)));
                cells.push((format!("{}_target", p.name()), v.into()));
                cells.push((format!("{}_error", p.name()), opt(got.map(|m| m / v - 1.0))));
            }
            // The untargeted rheology, measured by the same runs, for the record.
            for p in [Property::MuEff, Property::Modulus, Property::RelaxationTime] {
                if pairs[0].0 != p {
                    cells.push((p.name().to_string(), opt(s.values.get(p))));
                }
            }
            cells.extend(row(vec![
                ("particles", s.cost.particles.into()),
                ("steps", s.cost.steps.into()),
                ("wall_s", s.cost.wall_s.into()),
                (
                    "diagnostic",
                    s.diagnostic.clone().unwrap_or_default().into(),
                ),
            ]));
            cells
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
