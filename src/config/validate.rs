//! Refuse configs that parse but cannot be run, naming the field and the reason, before any
//! simulation starts.

use super::{OmegaSpec, SaosExperiment};
use crate::engine::settings::SolverSettings;

/// (dotted field path, reason).
pub type Refusal = (String, String);

fn refuse<T>(field: impl Into<String>, reason: impl Into<String>) -> Result<T, Refusal> {
    Err((field.into(), reason.into()))
}

fn positive(field: &str, x: f64) -> Result<(), Refusal> {
    if !x.is_finite() {
        return refuse(field, format!("must be a finite number (got {x})"));
    }
    if x < 0.0 {
        return refuse(field, format!("must not be negative (got {x})"));
    }
    if x == 0.0 {
        return refuse(field, "must be positive (got 0)");
    }
    Ok(())
}

fn in_range(field: &str, x: f64, lo: f64, hi: f64) -> Result<(), Refusal> {
    if !(x.is_finite() && x > lo && x <= hi) {
        return refuse(field, format!("must lie in ({lo}, {hi}] (got {x})"));
    }
    Ok(())
}

/// Validate the numerical settings of the `solver` block.
pub fn solver(s: &SolverSettings) -> Result<(), Refusal> {
    in_range("solver.ppe_tolerance", s.ppe_tolerance, 0.0, 0.1)?;
    if s.ppe_max_iterations == 0 {
        return refuse("solver.ppe_max_iterations", "must be at least 1");
    }
    if s.preconditioner_refresh == 0 {
        return refuse(
            "solver.preconditioner_refresh",
            "must be at least 1 (1 rebuilds every step)",
        );
    }
    if !(s.eta2_over_h2.is_finite() && (0.0..1.0).contains(&s.eta2_over_h2)) {
        return refuse(
            "solver.eta2_over_h2",
            format!("must lie in [0, 1) (got {})", s.eta2_over_h2),
        );
    }
    in_range("solver.cfl", s.cfl, 0.0, 1.0)?;
    in_range("solver.viscous_factor", s.viscous_factor, 0.0, 1.0)?;
    in_range("solver.body_factor", s.body_factor, 0.0, 1.0)?;
    if let Some(dt) = s.dt {
        positive("solver.dt", dt)?;
    }
    if !(s.shifting.coefficient.is_finite() && s.shifting.coefficient >= 0.0) {
        return refuse(
            "solver.shifting.coefficient",
            format!("must be ≥ 0 (got {})", s.shifting.coefficient),
        );
    }
    in_range(
        "solver.shifting.max_fraction_of_h",
        s.shifting.max_fraction_of_h,
        0.0,
        1.0,
    )?;
    Ok(())
}

/// Validate a SAOS experiment.
pub fn saos(e: &SaosExperiment) -> Result<(), Refusal> {
    if e.name.trim().is_empty() || e.name.contains(['/', '\\']) || e.name.contains("..") {
        return refuse(
            "name",
            "must be a non-empty folder name without '/', '\\' or '..'",
        );
    }
    let d = e.dimension;
    if d != 2 && d != 3 {
        return refuse("dimension", format!("must be 2 or 3 (got {d})"));
    }
    positive("fluid.density", e.fluid.density)?;
    positive("fluid.viscosity", e.fluid.viscosity).map_err(|(f, r)| {
        if e.fluid.viscosity == 0.0 {
            (
                f,
                "must be positive: an inviscid fluid has no steady oscillatory response".into(),
            )
        } else {
            (f, r)
        }
    })?;
    if e.domain.length.len() != d {
        return refuse(
            "box.length",
            format!(
                "needs {d} values for dimension {d} (got {})",
                e.domain.length.len()
            ),
        );
    }
    if e.domain.particles.len() != d {
        return refuse(
            "box.particles",
            format!(
                "needs {d} values for dimension {d} (got {})",
                e.domain.particles.len()
            ),
        );
    }
    for (k, &l) in e.domain.length.iter().enumerate() {
        positive(&format!("box.length[{k}]"), l)?;
    }
    for (k, &n) in e.domain.particles.iter().enumerate() {
        if n == 0 {
            return refuse(format!("box.particles[{k}]"), "must be at least 1 (got 0)");
        }
    }
    let spacing: Vec<f64> = (0..d)
        .map(|k| e.domain.length[k] / e.domain.particles[k] as f64)
        .collect();
    let (smin, smax) = spacing
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &s| (a.min(s), b.max(s)));
    if smax > 1.5 * smin {
        return refuse(
            "box.particles",
            format!("lattice spacing differs by more than 1.5× between axes ({smin:.4e} to {smax:.4e}); give each axis particles in proportion to its length"),
        );
    }
    if !(e.kernel.h_over_dx.is_finite() && (1.0..=3.0).contains(&e.kernel.h_over_dx)) {
        return refuse(
            "kernel.h_over_dx",
            format!("must lie in [1, 3] (got {})", e.kernel.h_over_dx),
        );
    }
    let volume: f64 = e.domain.length.iter().product();
    let n: usize = e.domain.particles.iter().product();
    let l0 = (volume / n as f64).powf(1.0 / d as f64);
    let support = 2.0 * e.kernel.h_over_dx * l0;
    for (k, &l) in e.domain.length.iter().enumerate() {
        if support >= 0.5 * l {
            return refuse(
                format!("box.length[{k}]"),
                format!(
                    "kernel support 2h = {support:.4e} is not below half the box length ({:.4e}): a particle would meet two images of one neighbour; enlarge the box, add particles or lower kernel.h_over_dx",
                    0.5 * l
                ),
            );
        }
    }
    positive("saos.amplitude", e.saos.amplitude)?;
    match &e.saos.omega {
        OmegaSpec::List(v) => {
            if v.is_empty() {
                return refuse("saos.omega", "needs at least one frequency");
            }
            for (k, &w) in v.iter().enumerate() {
                positive(&format!("saos.omega[{k}]"), w)?;
            }
        }
        OmegaSpec::Range { from, to, points } => {
            positive("saos.omega.from", *from)?;
            positive("saos.omega.to", *to)?;
            if to < from {
                return refuse(
                    "saos.omega.to",
                    format!("must not be below saos.omega.from ({to} < {from})"),
                );
            }
            if *points == 0 || *points > 1000 {
                return refuse(
                    "saos.omega.points",
                    format!("must lie in 1..=1000 (got {points})"),
                );
            }
        }
    }
    if e.saos.periods == 0 {
        return refuse("saos.periods", "must be at least 1 (got 0)");
    }
    in_range("saos.steady_tolerance", e.saos.steady_tolerance, 0.0, 0.5)?;
    if e.saos.max_transient_periods < e.saos.transient_periods {
        return refuse(
            "saos.max_transient_periods",
            "must not be below saos.transient_periods",
        );
    }
    if e.saos.min_steps_per_period < 8 {
        return refuse(
            "saos.min_steps_per_period",
            format!(
                "must be at least 8 to resolve a period (got {})",
                e.saos.min_steps_per_period
            ),
        );
    }
    solver(&e.solver)?;
    positive("checks.g_loss_relative", e.checks.g_loss_relative)?;
    positive("checks.g_storage_relative", e.checks.g_storage_relative)?;
    if e.threads == Some(0) {
        return refuse("threads", "must be at least 1");
    }
    Ok(())
}
