//! Refusals of the SAOS protocol: the box, the oscillation and its frequencies.

use super::*;

/// Validate a SAOS experiment.
pub fn saos(e: &SaosExperiment) -> Result<(), Refusal> {
    name(&e.name)?;
    let d = e.dimension;
    dimension(d)?;
    positive("fluid.density", e.fluid.density)?;
    polymer(&e.fluid, &e.solver)?;
    if e.fluid.polymer.is_some() {
        // η_s = 0 is the upper-convected Maxwell fluid: the polymer's implicit part still
        // gives the viscous solve a positive viscosity.
        non_negative("fluid.viscosity", e.fluid.viscosity)?;
    } else {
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
    }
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
    kernel(&e.kernel)?;
    let volume: f64 = e.domain.length.iter().product();
    // In floating point: a product of large counts must be refused, not overflow.
    let n: f64 = e.domain.particles.iter().map(|&p| p as f64).product();
    let l0 = (volume / n).powf(1.0 / d as f64);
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
    let box_min = e
        .domain
        .length
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    pif(&e.fluid.pif, support, box_min)?;
    match &e.saos.amplitude {
        AmplitudeSpec::One(a) => positive("saos.amplitude", *a)?,
        AmplitudeSpec::PerOmega(v) => {
            let n = e.saos.omega.values().len();
            if v.len() != n {
                return refuse(
                    "saos.amplitude",
                    format!("gives {} amplitudes for {n} frequencies: one per saos.omega, or a single number", v.len()),
                );
            }
            for (k, &a) in v.iter().enumerate() {
                positive(&format!("saos.amplitude[{k}]"), a)?;
            }
        }
    }
    match &e.saos.omega {
        OmegaSpec::List(v) => {
            if v.is_empty() {
                return refuse("saos.omega", "needs at least one frequency");
            }
            for (k, &w) in v.iter().enumerate() {
                positive(&format!("saos.omega[{k}]"), w)?;
            }
            distinct("saos.omega", v, |w| w)?;
        }
        OmegaSpec::Range(OmegaRange { from, to, points }) => {
            positive("saos.omega.from", *from)?;
            positive("saos.omega.to", *to)?;
            if to < from {
                return refuse(
                    "saos.omega.to",
                    format!("must not be below saos.omega.from ({to} < {from})"),
                );
            }
            if to == from && *points > 1 {
                return refuse(
                    "saos.omega.points",
                    format!("must be 1 when saos.omega.from = saos.omega.to ({from}): the {points} points would be one frequency run {points} times"),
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
    if e.saos.transient_periods == 0 {
        return refuse(
            "saos.transient_periods",
            "must be at least 1: the steady-state test compares each period with the one before, so the first period is always transient",
        );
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
    // Each period takes at least min_steps_per_period steps; past 10⁹ a run never ends (and
    // its step counters would overflow).
    let per = e.saos.min_steps_per_period as f64;
    if per > 1e9 {
        return refuse(
            "saos.min_steps_per_period",
            format!(
                "must be at most 10⁹ (got {}): one period alone would take longer",
                e.saos.min_steps_per_period
            ),
        );
    }
    for (field, periods) in [
        ("saos.periods", e.saos.periods),
        ("saos.max_transient_periods", e.saos.max_transient_periods),
    ] {
        let steps = periods as f64 * per;
        if steps > 1e9 {
            return refuse(
                field,
                format!("{periods} periods of at least saos.min_steps_per_period = {} steps take {steps:.3e} steps, more than 10⁹", e.saos.min_steps_per_period),
            );
        }
    }
    solver(&e.solver)?;
    if let Some(dt) = e.solver.dt {
        // A fixed step sets each period's steps; past the protocol's bound it would not end.
        let slowest = e
            .saos
            .omega
            .values()
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        let steps = 2.0 * std::f64::consts::PI / slowest / dt;
        if steps > crate::protocols::saos::MAX_STEPS_PER_PERIOD {
            return refuse(
                "solver.dt",
                format!(
                    "{} makes a period at ω = {slowest} take {steps:.3e} steps, more than {:.0e}; choose a larger step, or none (the step limits choose it)",
                    shown(dt),
                    crate::protocols::saos::MAX_STEPS_PER_PERIOD
                ),
            );
        }
    }
    positive("checks.g_loss_relative", e.checks.g_loss_relative)?;
    positive("checks.g_storage_relative", e.checks.g_storage_relative)?;
    positive(
        "checks.viscoelastic_relative",
        e.checks.viscoelastic_relative,
    )?;
    unused_tolerances(e)?;
    output(&e.output)?;
    threads(e.threads)?;
    let runs = concurrent(e.saos.omega.values().len(), e.threads);
    memory::check("box.particles", d, n, e.kernel.h_over_dx, runs)
}

/// Refuse a tolerance set away from its default that no check of this fluid reads: a
/// Newtonian one for an Oldroyd-B fluid, or the Oldroyd-B one for a Newtonian fluid, would
/// otherwise be ignored while the checks held another. (A PIF fluid has no reference, so it
/// reads none; maps patch their PIF into files that set the Newtonian ones, which stay allowed.)
fn unused_tolerances(e: &SaosExperiment) -> Result<(), Refusal> {
    if e.fluid.pif.is_some() {
        return Ok(());
    }
    let (c, d) = (&e.checks, crate::config::ChecksConfig::default());
    if e.fluid.polymer.is_some() {
        for (field, x, default) in [
            (
                "checks.g_loss_relative",
                c.g_loss_relative,
                d.g_loss_relative,
            ),
            (
                "checks.g_storage_relative",
                c.g_storage_relative,
                d.g_storage_relative,
            ),
        ] {
            if x != default {
                return refuse(
                    field,
                    "is the Newtonian checks' tolerance, and this fluid's polymer makes its checks Oldroyd-B ones: set checks.viscoelastic_relative instead",
                );
            }
        }
    } else if c.viscoelastic_relative != d.viscoelastic_relative {
        return refuse(
            "checks.viscoelastic_relative",
            "is the Oldroyd-B checks' tolerance, and this fluid has no polymer: set checks.g_loss_relative and checks.g_storage_relative instead",
        );
    }
    Ok(())
}
