//! Refuse configs that parse but cannot be run, naming the field and the reason, before any
//! simulation starts.

use super::droplet::{DropletExperiment, Packing, Perturbation, SurfaceTensionConfig};
use super::taylor_green::TaylorGreenExperiment;
use super::{
    memory, AmplitudeSpec, FluidConfig, KernelConfig, OmegaRange, OmegaSpec, SaosExperiment,
};
use crate::engine::settings::{
    GradientConsistency, MomentCorrection, SolverSettings, ViscousIntegration, ViscousOperator,
};

mod droplet;
mod saos;
pub use droplet::droplet;
pub use saos::saos;

/// (dotted field path, reason).
pub type Refusal = (String, String);

pub(super) fn refuse<T>(field: impl Into<String>, reason: impl Into<String>) -> Result<T, Refusal> {
    Err((field.into(), reason.into()))
}

/// The magnitudes an input may have, in its own units: any physical value in any unit system
/// lies far inside, and beyond them products of a few inputs (a step count, a pair force, a
/// cell count) leave the floating-point range or a file name grows past the file system's limit.
const MAGNITUDE: (f64, f64) = (1e-50, 1e50);

/// `x` as a message shows it: in full where that is short, else in exponent form.
pub(super) fn shown(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Refuse a non-zero `x` outside [`MAGNITUDE`].
fn within_magnitude(field: &str, x: f64) -> Result<(), Refusal> {
    let (lo, hi) = MAGNITUDE;
    if x != 0.0 && !(lo..=hi).contains(&x.abs()) {
        return refuse(
            field,
            format!(
                "must lie between 10⁻⁵⁰ and 10⁵⁰ in magnitude (got {}): products of such inputs leave the floating-point range",
                shown(x)
            ),
        );
    }
    Ok(())
}

pub(super) fn positive(field: &str, x: f64) -> Result<(), Refusal> {
    if !x.is_finite() {
        return refuse(field, format!("must be a finite number (got {x})"));
    }
    if x < 0.0 {
        return refuse(field, format!("must not be negative (got {})", shown(x)));
    }
    if x == 0.0 {
        return refuse(field, "must be positive (got 0)");
    }
    within_magnitude(field, x)
}

pub(super) fn in_range(field: &str, x: f64, lo: f64, hi: f64) -> Result<(), Refusal> {
    if !(x.is_finite() && x > lo && x <= hi) {
        return refuse(
            field,
            format!("must lie in ({lo}, {hi}] (got {})", shown(x)),
        );
    }
    within_magnitude(field, x)
}

/// The most extra PPE solves a step may take (`solver.projection_sweeps`).
const MAX_PROJECTION_SWEEPS: usize = 10;

/// Validate the numerical settings of the `solver` block.
pub fn solver(s: &SolverSettings) -> Result<(), Refusal> {
    in_range("solver.ppe_tolerance", s.ppe_tolerance, 0.0, 0.1)?;
    in_range("solver.viscous_tolerance", s.viscous_tolerance, 0.0, 0.1)?;
    if s.ppe_max_iterations == 0 {
        return refuse("solver.ppe_max_iterations", "must be at least 1");
    }
    if s.preconditioner_refresh == 0 {
        return refuse(
            "solver.preconditioner_refresh",
            "must be at least 1 (1 rebuilds every step)",
        );
    }
    if s.projection_sweeps > MAX_PROJECTION_SWEEPS {
        return refuse(
            "solver.projection_sweeps",
            format!(
                "must be at most {MAX_PROJECTION_SWEEPS} (got {}): each sweep is one more PPE solve, and three already reach second order in time",
                s.projection_sweeps
            ),
        );
    }
    if s.incremental_projection && s.projection_sweeps > 0 {
        return refuse(
            "solver.incremental_projection",
            "is an alternative to solver.projection_sweeps (both remove the first-order residual divergence; together they were not measured): set one of them",
        );
    }
    if s.rotational_pressure
        && (s.viscous_integration == ViscousIntegration::Explicit
            || s.viscous_operator == ViscousOperator::Central)
    {
        return refuse(
            "solver.rotational_pressure",
            "corrects the pressure for the Crank–Nicolson viscous solve, which an explicit viscosity does not take: set solver.viscous_integration to \"implicit\" or \"auto\" with the \"laplacian\" operator",
        );
    }
    if s.fourth_order_viscous
        && (s.viscous_operator == ViscousOperator::Central
            || s.moment_correction == MomentCorrection::Off
            || !s.kernel_correction)
    {
        return refuse(
            "solver.fourth_order_viscous",
            "corrects the moment-corrected viscous Laplacian, which needs solver.kernel_correction, the \"laplacian\" operator and solver.moment_correction \"auto\" or \"viscous\"",
        );
    }
    if !(s.eta2_over_h2.is_finite() && (0.0..1.0).contains(&s.eta2_over_h2)) {
        return refuse(
            "solver.eta2_over_h2",
            format!("must lie in [0, 1) (got {})", s.eta2_over_h2),
        );
    }
    if s.viscous_operator == ViscousOperator::Central
        && s.viscous_integration == ViscousIntegration::Implicit
    {
        return refuse(
            "solver.viscous_operator",
            "\"central\" is integrated explicitly only: set solver.viscous_integration to \"explicit\" or \"auto\"",
        );
    }
    if s.gradient_consistency == GradientConsistency::Quadratic && !s.kernel_correction {
        return refuse(
            "solver.gradient_consistency",
            "\"quadratic\" replaces the kernel-gradient correction's operators: set solver.kernel_correction to true or the consistency to \"linear\"",
        );
    }
    moment_correction(s, false)?;
    in_range("solver.cfl", s.cfl, 0.0, 1.0)?;
    in_range("solver.viscous_factor", s.viscous_factor, 0.0, 1.0)?;
    in_range("solver.body_factor", s.body_factor, 0.0, 1.0)?;
    // A step of 10⁻⁴ of its limit already takes hundreds of times the default's steps; far
    // below, a run never ends (10⁻⁶⁰ overflowed the SAOS step count).
    for (field, x) in [
        ("solver.cfl", s.cfl),
        ("solver.viscous_factor", s.viscous_factor),
        ("solver.body_factor", s.body_factor),
    ] {
        if x < 1e-4 {
            return refuse(
                field,
                format!("{} is below 10⁻⁴ of the limit: such steps are far smaller than any accuracy needs", shown(x)),
            );
        }
    }
    in_range("solver.capillary_factor", s.capillary_factor, 0.0, 1.0)?;
    if let Some(dt) = s.dt {
        positive("solver.dt", dt)?;
    }
    non_negative("solver.shifting.coefficient", s.shifting.coefficient)?;
    in_range(
        "solver.shifting.max_fraction_of_h",
        s.shifting.max_fraction_of_h,
        0.0,
        1.0,
    )?;
    Ok(())
}

/// Refuse a name that is not a plain folder name.
pub fn name(name: &str) -> Result<(), Refusal> {
    if name.trim().is_empty()
        || name.trim() == "."
        || name.contains(['/', '\\'])
        || name.contains("..")
    {
        return refuse(
            "name",
            "must be a non-empty folder name, not '.', without '/', '\\' or '..' (it names the results folder under reports/)",
        );
    }
    file_name_part("name", name)
}

/// Refuse a name that becomes part of a file or folder name but that no file system takes
/// (a control character, NUL included) or that nears the 255-byte limit of a file name once
/// rheo's prefixes and suffixes are added.
pub fn file_name_part(field: &str, name: &str) -> Result<(), Refusal> {
    if name.chars().any(char::is_control) {
        return refuse(
            field,
            "must not hold control characters: it becomes part of a file name",
        );
    }
    if name.len() > 100 {
        return refuse(
            field,
            format!(
                "must be at most 100 bytes long (got {}): it becomes part of a file name, whose limit is 255",
                name.len()
            ),
        );
    }
    Ok(())
}

pub(super) fn dimension(d: usize) -> Result<(), Refusal> {
    if d != 2 && d != 3 {
        return refuse("dimension", format!("must be 2 or 3 (got {d})"));
    }
    Ok(())
}

pub(super) fn kernel(k: &KernelConfig) -> Result<(), Refusal> {
    if !(k.h_over_dx.is_finite() && (1.0..=3.0).contains(&k.h_over_dx)) {
        return refuse(
            "kernel.h_over_dx",
            format!("must lie in [1, 3] (got {})", k.h_over_dx),
        );
    }
    Ok(())
}

/// More worker threads than this is a typo, not a machine.
const MAX_THREADS: usize = 1024;

/// Validate a `threads` field (`field` names it).
pub fn threads_field(field: &str, t: Option<usize>) -> Result<(), Refusal> {
    match t {
        Some(0) => refuse(field, "must be at least 1"),
        Some(n) if n > MAX_THREADS => {
            refuse(field, format!("must be at most {MAX_THREADS} (got {n})"))
        }
        _ => Ok(()),
    }
}

fn threads(t: Option<usize>) -> Result<(), Refusal> {
    threads_field("threads", t)
}

/// How many runs of an experiment with `units` units go at once on `threads` (all cores by
/// default).
pub(super) fn concurrent(units: usize, threads: Option<usize>) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    units.min(threads.unwrap_or(cores)).max(1)
}

/// Refuse a list (`field`) in which a value repeats: each value is one run, and a repeat
/// would run twice into one record and count twice in a fit. `key` is what makes two values
/// the same run (the value itself, or what it rounds to).
pub(crate) fn distinct(
    field: &str,
    values: &[f64],
    key: impl Fn(f64) -> f64,
) -> Result<(), Refusal> {
    for (k, &x) in values.iter().enumerate() {
        if let Some(j) = values[..k].iter().position(|&y| key(y) == key(x)) {
            return refuse(
                format!("{field}[{k}]"),
                format!(
                    "repeats {field}[{j}] ({x} and {}): each value is run once",
                    values[j]
                ),
            );
        }
    }
    Ok(())
}

pub(super) fn non_negative(field: &str, x: f64) -> Result<(), Refusal> {
    if !(x.is_finite() && x >= 0.0) {
        return refuse(
            field,
            format!("must be a finite number ≥ 0 (got {})", shown(x)),
        );
    }
    within_magnitude(field, x)
}

/// The time at which the Taylor–Green vortex at `reynolds` has decayed to 10⁻¹² of its start
/// (e^{−8π² t/Re}); past it, its errors would be relative to round-off.
pub fn taylor_green_lifetime(reynolds: f64) -> f64 {
    12.0 * std::f64::consts::LN_10 * reynolds / (8.0 * std::f64::consts::PI.powi(2))
}

/// Validate a Taylor–Green experiment.
pub fn taylor_green(e: &TaylorGreenExperiment) -> Result<(), Refusal> {
    name(&e.name)?;
    positive("reynolds", e.reynolds)?;
    if e.particles < 8 {
        return refuse(
            "particles",
            format!("must be at least 8 per side (got {})", e.particles),
        );
    }
    positive("t_end", e.t_end)?;
    let longest = taylor_green_lifetime(e.reynolds);
    if e.t_end > longest {
        return refuse(
            "t_end",
            format!("{} is past the time at which the vortex has decayed to 10⁻¹² of its start (e^(−8π² t/Re), t = {longest:.4e} at Re = {}): its errors would be relative to round-off", e.t_end, e.reynolds),
        );
    }
    if !(0.0..1.0).contains(&e.lattice_offset) {
        return refuse(
            "lattice_offset",
            format!(
                "must lie in [0, 1): a fraction of the lattice spacing (got {})",
                e.lattice_offset
            ),
        );
    }
    kernel(&e.kernel)?;
    let support = 2.0 * e.kernel.h_over_dx / e.particles as f64;
    if support >= 0.5 {
        return refuse(
            "particles",
            format!("gives a kernel support 2h = {support:.3} not below half the unit box; use more particles or a smaller kernel.h_over_dx"),
        );
    }
    solver(&e.solver)?;
    if let Some(dt) = e.solver.dt {
        // With step_halving the companion run takes twice the steps.
        let (runs, of) = if e.step_halving {
            (2.0, "2 t_end / dt (the step-halving companion)")
        } else {
            (1.0, "t_end / dt")
        };
        let steps = runs * e.t_end / dt;
        if steps > 1e9 {
            return refuse(
                "solver.dt",
                format!(
                    "{} takes {of} = {steps:.3e} steps, more than 10⁹",
                    shown(dt)
                ),
            );
        }
    }
    if e.step_halving && e.solver.dt.is_none() {
        // With steps chosen by the CFL limits the two runs' steps are not in the ratio 2.
        return refuse(
            "step_halving",
            "needs a fixed `solver.dt`: the companion run takes exactly half of this run's step",
        );
    }
    positive("checks.u_max_relative", e.checks.u_max_relative)?;
    for (field, tol) in [
        ("checks.l1_velocity", e.checks.l1_velocity),
        ("checks.l1_pressure", e.checks.l1_pressure),
        ("checks.energy_rate_relative", e.checks.energy_rate_relative),
    ] {
        if let Some(t) = tol {
            positive(field, t)?;
        }
    }
    output(&e.output)?;
    threads(e.threads)?;
    let n = e.particles as f64;
    memory::check("particles", 2, n * n, e.kernel.h_over_dx, 1)
}

/// The free-surface block: the detection threshold is a fraction of the full Shepard sum.
pub(super) fn free_surface(fs: &crate::engine::free_surface::FreeSurface) -> Result<(), Refusal> {
    if !(fs.threshold.is_finite() && fs.threshold > 0.0 && fs.threshold < 1.0) {
        return refuse(
            "free_surface.threshold",
            format!(
                "must lie in (0, 1): it is a fraction of the full Shepard sum (got {})",
                fs.threshold
            ),
        );
    }
    let band = fs.hysteresis;
    if !(band.is_finite() && band >= 0.0 && fs.threshold + band <= 1.0) {
        return refuse(
            "free_surface.hysteresis",
            format!(
                "must lie in [0, 1 − threshold] = [0, {}]: the surface flag is released at \
                 threshold + hysteresis, a fraction of the full Shepard sum (got {band})",
                1.0 - fs.threshold
            ),
        );
    }
    Ok(())
}

/// The polymer block: λ > 0, η_p ≥ 0, and a solver that integrates it (its implicit part
/// joins the Crank–Nicolson viscous solve with the Laplacian operator).
fn polymer(fluid: &FluidConfig, s: &SolverSettings) -> Result<(), Refusal> {
    let Some(p) = fluid.polymer else {
        return Ok(());
    };
    positive("fluid.polymer.relaxation_time", p.relaxation_time)?;
    non_negative("fluid.polymer.viscosity", p.viscosity)?;
    if s.viscous_integration == ViscousIntegration::Explicit {
        return refuse(
            "solver.viscous_integration",
            "a polymer's stress is advanced with the implicit viscous solve (no elastic-wave time-step limit): use \"implicit\" or \"auto\"",
        );
    }
    if s.viscous_operator == ViscousOperator::Central {
        return refuse(
            "solver.viscous_operator",
            "a polymer joins the implicit Laplacian viscous solve: use \"laplacian\" or \"auto\"",
        );
    }
    if s.fourth_order_viscous {
        // Its ν would include the polymer's implicit part, which depends on the step; not
        // measured.
        return refuse(
            "solver.fourth_order_viscous",
            "is for Newtonian fluids (with a polymer it was not measured): set it to false",
        );
    }
    Ok(())
}

/// The moment correction is the Laplacian form's: refused where the viscous operator is (or,
/// with a free surface, `auto` makes it) the central one.
pub fn moment_correction(s: &SolverSettings, free_surface: bool) -> Result<(), Refusal> {
    if s.moment_correction == MomentCorrection::Viscous
        && s.resolved(free_surface).viscous_operator == ViscousOperator::Central
    {
        return refuse(
            "solver.moment_correction",
            "the moment correction is the Laplacian form's, and this scene's viscous operator is central: set solver.viscous_operator to \"laplacian\" or the correction to \"off\"",
        );
    }
    Ok(())
}

/// The incremental projection and the rotational pressure are refused with a free surface:
/// they were measured in periodic boxes only (README, "Incremental projection" and "Rotational
/// pressure"), and the rotational pressure would move the surface's p = 0.
pub fn periodic_only(s: &SolverSettings, free_surface: bool) -> Result<(), Refusal> {
    if !free_surface {
        return Ok(());
    }
    for (field, on) in [
        ("solver.incremental_projection", s.incremental_projection),
        ("solver.rotational_pressure", s.rotational_pressure),
        ("solver.fourth_order_viscous", s.fourth_order_viscous),
    ] {
        if on {
            return refuse(
                field,
                "is for periodic boxes without a free surface (it was not measured with one): set it to false",
            );
        }
    }
    Ok(())
}

/// The PIF block: S ≥ 0, φ > 0, 0 < x2 ≤ the kernel support and below half the box.
pub(super) fn pif(p: &Option<super::PifConfig>, support: f64, box_min: f64) -> Result<(), Refusal> {
    let Some(p) = p else {
        return Ok(());
    };
    non_negative("fluid.pif.strength", p.strength)?;
    if !(p.ratio.is_finite() && p.ratio > 0.0) {
        return refuse(
            "fluid.pif.ratio",
            format!(
                "must be positive: φ is the repulsive/attractive peak ratio (got {})",
                shown(p.ratio)
            ),
        );
    }
    within_magnitude("fluid.pif.ratio", p.ratio)?;
    positive("fluid.pif.range", p.range)?;
    if p.range > support {
        return refuse(
            "fluid.pif.range",
            format!("x2 = {} reaches beyond the kernel support 2h = {support:.4e}: the pair list holds no partners that far", p.range),
        );
    }
    if p.range >= 0.5 * box_min {
        return refuse(
            "fluid.pif.range",
            format!(
                "x2 = {} is not below half the box ({:.4e})",
                p.range,
                0.5 * box_min
            ),
        );
    }
    Ok(())
}

pub(super) fn output(o: &super::OutputConfig) -> Result<(), Refusal> {
    if o.snapshot_every == Some(0) {
        return refuse(
            "output.snapshot_every",
            "must be at least 1 (or leave it out)",
        );
    }
    Ok(())
}
