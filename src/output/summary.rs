//! `summary.json`: the typed `Summary` of a results folder, written and read back.

use crate::results::Summary;
use anyhow::{Context, Result};
use std::path::Path;

/// Write `dir/summary.json`.
pub fn write(dir: &Path, summary: &Summary) -> Result<()> {
    super::write_file(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(summary)?.as_bytes(),
    )
}

/// Read `dir/summary.json`.
pub fn read(dir: &Path) -> Result<Summary> {
    let f = dir.join("summary.json");
    let text = std::fs::read_to_string(&f).with_context(|| format!("reading {}", f.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", f.display()))
}
