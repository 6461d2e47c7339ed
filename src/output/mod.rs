//! Everything that writes or reads result files: tables, plots and series of each protocol and
//! study, `summary.json`, the record store that makes runs resumable, and VTK snapshots. Every
//! file is written under a temporary name and renamed into place.

pub mod bench;
pub mod convergence;
pub mod droplet;
pub mod experiment;
pub mod film;
pub mod map;
pub mod saos;
pub mod stability;
pub mod store;
pub mod summary;
pub mod taylor_green;
pub mod tune;
pub mod vtk;

use anyhow::{Context, Result};
use rheo_analysis::table::{partial, Row, Value};
use std::path::Path;

/// Write `bytes` to `path` atomically (temporary name, then rename).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = partial(path);
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))
}

/// A table row from (column, value) pairs.
pub fn row(cols: Vec<(&str, Value)>) -> Row {
    cols.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

/// A number cell, empty where there is none.
pub fn opt(x: Option<f64>) -> Value {
    Value::F64(x.unwrap_or(f64::NAN))
}

/// The cost and status columns every run table ends with.
pub fn cost_and_status(cost: &crate::results::Cost, failure: Option<&str>) -> Row {
    row(vec![
        ("particles", cost.particles.into()),
        ("steps", cost.steps.into()),
        ("wall_s", cost.wall_s.into()),
        ("us_per_particle_step", cost.us_per_particle_step.into()),
        ("ppe_iterations_mean", cost.ppe_iterations_mean.into()),
        (
            "status",
            if failure.is_some() { "failed" } else { "ok" }.into(),
        ),
        ("diagnostic", failure.unwrap_or_default().into()),
    ])
}

/// A plotting error as an anyhow error.
pub fn plot_error(e: String) -> anyhow::Error {
    anyhow::anyhow!("plotting: {e}")
}
