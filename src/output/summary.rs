//! `summary.json`: the one record every results folder carries, in a shape `rheo report` can
//! read without knowing the protocol: what ran (kind, experiment file, config, rheo version),
//! each check against theory with its tolerance, and what the run cost.

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::path::Path;

/// One self-check against an analytic or independent reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// What is checked, e.g. "G'' = mu*omega at omega = 10".
    pub check: String,
    /// The measured value (None when the run failed).
    pub measured: Option<f64>,
    /// The reference value.
    pub reference: Option<f64>,
    /// The error the tolerance applies to (relative unless `note` says otherwise).
    pub error: Option<f64>,
    /// The largest |error| that passes.
    pub tolerance: f64,
    /// |error| ≤ tolerance and the run succeeded.
    pub pass: bool,
    /// Why it failed when there is no error to show (a diagnostic), or how the error is defined.
    #[serde(default)]
    pub note: Option<String>,
}

impl Check {
    /// A check of `measured` against `reference` by relative error, |m/r − 1| ≤ `tolerance`.
    pub fn relative(
        check: impl Into<String>,
        measured: Option<f64>,
        reference: f64,
        tolerance: f64,
    ) -> Self {
        let error = measured
            .filter(|m| m.is_finite())
            .map(|m| m / reference - 1.0);
        Self::from_error(check, measured, Some(reference), error, tolerance)
    }

    /// A check whose error was computed by the caller (e.g. G′ measured against |G*|).
    pub fn from_error(
        check: impl Into<String>,
        measured: Option<f64>,
        reference: Option<f64>,
        error: Option<f64>,
        tolerance: f64,
    ) -> Self {
        let error = error.filter(|e| e.is_finite());
        Self {
            check: check.into(),
            measured: measured.filter(|m| m.is_finite()),
            reference,
            pass: error.is_some_and(|e| e.abs() <= tolerance),
            error,
            tolerance,
            note: None,
        }
    }

    /// A check that is a condition rather than an error against a tolerance.
    pub fn holds(
        check: impl Into<String>,
        measured: Option<f64>,
        pass: bool,
        note: impl Into<String>,
    ) -> Self {
        Self {
            check: check.into(),
            measured: measured.filter(|m| m.is_finite()),
            reference: None,
            error: None,
            tolerance: 0.0,
            pass,
            note: Some(note.into()),
        }
    }

    /// The same check with a note attached.
    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.note = Some(note.into());
        self
    }
}

/// What a protocol run cost in total.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CostTotals {
    /// Runs (frequencies, radii, resolutions…).
    pub runs: usize,
    /// Runs that stopped with a diagnostic.
    pub failed: usize,
    /// Particles of the largest run.
    pub particles: usize,
    /// Steps, summed over runs.
    pub steps: usize,
    /// Particle-steps, summed over runs.
    pub particle_steps: usize,
    /// Wall time summed over runs (s); runs in parallel overlap.
    pub wall_s: f64,
    /// Wall time per particle-step (µs).
    pub us_per_particle_step: f64,
}

impl CostTotals {
    /// Totals of runs given as (particles, steps, wall time in s, failed).
    pub fn of(runs: impl IntoIterator<Item = (usize, usize, f64, bool)>) -> Self {
        let mut c = Self::default();
        for (particles, steps, wall_s, failed) in runs {
            c.runs += 1;
            c.failed += usize::from(failed);
            c.particles = c.particles.max(particles);
            c.steps += steps;
            c.particle_steps += particles * steps;
            c.wall_s += wall_s;
        }
        c.us_per_particle_step = 1e6 * c.wall_s / c.particle_steps.max(1) as f64;
        c
    }
}

/// Write `dir/summary.json`: the common record, then the protocol's own fields in `extra`
/// (an object whose keys are added at the top level).
pub fn write(
    dir: &Path,
    kind: &str,
    experiment_file: &Path,
    config: &impl Serialize,
    checks: &[Check],
    cost: CostTotals,
    extra: Value,
) -> Result<()> {
    let mut summary = json!({
        "kind": kind,
        "rheo_version": crate::provenance::describe(),
        "experiment_file": experiment_file.display().to_string(),
        "config": config,
        "checks": checks,
        "all_pass": checks.iter().all(|c| c.pass),
        "cost": cost,
    });
    if let (Value::Object(s), Value::Object(e)) = (&mut summary, extra) {
        s.extend(e);
    }
    let f = dir.join("summary.json");
    std::fs::write(&f, serde_json::to_string_pretty(&summary)?)
        .with_context(|| format!("writing {}", f.display()))
}
