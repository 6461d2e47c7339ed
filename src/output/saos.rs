//! The files of a SAOS sweep: `saos.csv/.parquet` (one row per frequency), `moduli.svg/png`
//! and `series/omega_<ω>.csv`.

use super::{opt, plot_error, row};
use crate::config::SaosExperiment;
use crate::protocols::saos::{self, Measured, SaosRun};
use crate::results::{Check, Verdict};
use anyhow::{Context, Result};
use rheo_analysis::plot::{write_loglog, LogLogChart, Series};
use rheo_analysis::table::{write_csv_and_parquet, write_series, Row};
use std::path::Path;

/// The table row of one frequency (column names as documented in README); `verdict` is its
/// checks' combined verdict.
pub fn table_row(exp: &SaosExperiment, r: &SaosRun, m: &Measured, verdict: Verdict) -> Row {
    let md = m.moduli;
    let a = r.amplitudes;
    let l = saos::wavenumber(exp);
    let viscous_ratio = exp.fluid.density * r.omega / (exp.fluid.viscosity * l * l);
    let check = verdict.word().to_lowercase();
    row(vec![
        ("omega", r.omega.into()),
        (
            "status",
            if r.failure.is_some() { "failed" } else { "ok" }.into(),
        ),
        ("v0", opt(a.map(|a| a.v0))),
        ("w0", opt(a.map(|a| a.w0))),
        ("G_storage", opt(md.map(|m| m.g_storage))),
        ("G_loss", opt(md.map(|m| m.g_loss))),
        ("tan_delta", opt(md.map(|m| m.tan_delta))),
        ("G_abs", opt(md.map(|m| m.g_abs))),
        ("eta_abs", opt(md.map(|m| m.eta_abs))),
        ("strain_amplitude", opt(md.map(|m| m.strain_amplitude))),
        ("i3_over_i1", opt(m.i3_over_i1)),
        ("G_storage_se", opt(m.standard_errors.map(|s| s.0))),
        ("G_loss_se", opt(m.standard_errors.map(|s| s.1))),
        (
            "reference",
            m.reference
                .map_or("none", |r| match r.model {
                    saos::Model::Newtonian => "newtonian",
                    saos::Model::OldroydB => "oldroyd_b",
                })
                .into(),
        ),
        ("G_storage_ref", opt(m.reference.map(|r| r.g_storage))),
        ("G_loss_ref", opt(m.reference.map(|r| r.g_loss))),
        (
            "tan_delta_ref",
            opt(m.reference.map(|r| r.g_loss / r.g_storage)),
        ),
        ("G_storage_rel_error", opt(m.g_storage_rel_error)),
        ("G_loss_rel_error", opt(m.g_loss_rel_error)),
        ("tan_delta_rel_error", opt(m.tan_delta_rel_error)),
        (
            "lambda_omega",
            opt(m.reference.and_then(|r| r.lambda_omega)),
        ),
        ("check", check.into()),
        ("inertia_ratio", opt(md.map(|m| m.inertia_ratio))),
        ("rho_omega_over_mu_l2", viscous_ratio.into()),
        ("transient_periods", r.transient_periods.into()),
        ("steady", r.steady.into()),
        ("steps_per_period", r.steps_per_period.into()),
        ("particles", r.cost.particles.into()),
        ("steps", r.cost.steps.into()),
        ("wall_s", r.cost.wall_s.into()),
        ("us_per_particle_step", r.cost.us_per_particle_step.into()),
        ("ppe_iterations_mean", r.cost.ppe_iterations_mean.into()),
        ("diagnostic", r.failure.clone().unwrap_or_default().into()),
    ])
}

/// `saos.csv` and `saos.parquet`; `checks[k]` are run k's checks.
pub fn write_table(
    exp: &SaosExperiment,
    runs: &[(SaosRun, Measured)],
    checks: &[Vec<Check>],
    dir: &Path,
) -> Result<()> {
    let table: Vec<Row> = runs
        .iter()
        .zip(checks)
        .map(|((r, m), c)| table_row(exp, r, m, Verdict::combine(c.iter().map(|c| c.verdict))))
        .collect();
    write_csv_and_parquet(&table, &dir.join("saos"))?;
    Ok(())
}

/// `series/omega_<ω>.csv`: t and V(t) over the measured periods.
pub fn write_run(r: &SaosRun, dir: &Path) -> Result<()> {
    let series = dir.join("series");
    std::fs::create_dir_all(&series).with_context(|| format!("creating {}", series.display()))?;
    let f = series.join(format!("omega_{}.csv", r.omega));
    write_series(&f, ["t", "V"], &r.t, &r.v).with_context(|| format!("writing {}", f.display()))
}

/// `moduli.svg/png`: G′, G″ and tan δ against ω, log–log, measured against the fluid's
/// theory curves (Newtonian: G″ = μω; Oldroyd-B: both moduli and tan δ).
pub fn write_plot(exp: &SaosExperiment, runs: &[(SaosRun, Measured)], dir: &Path) -> Result<()> {
    let ok: Vec<(f64, rheo_analysis::moduli::Moduli)> = runs
        .iter()
        .filter_map(|(r, m)| m.moduli.map(|md| (r.omega, md)))
        .collect();
    let (w_lo, w_hi) = runs.iter().fold((f64::INFINITY, 0.0f64), |(a, b), (r, _)| {
        (a.min(r.omega), b.max(r.omega))
    });
    let (w_lo, w_hi) = if w_hi > w_lo {
        (w_lo / 1.5, w_hi * 1.5)
    } else {
        (w_lo / 2.0, w_hi * 2.0)
    };
    let curve = |f: &dyn Fn(saos::Reference) -> f64| -> Vec<(f64, f64)> {
        (0..=60)
            .filter_map(|k| {
                let w = w_lo * (w_hi / w_lo).powf(k as f64 / 60.0);
                saos::reference(exp, w)
                    .map(|r| (w, f(r)))
                    .filter(|p| p.1 > 0.0)
            })
            .collect()
    };
    let oldroyd = exp.fluid.polymer.is_some() && exp.fluid.pif.is_none();
    let line = |label: &str, points: Vec<(f64, f64)>, colour: usize| Series {
        label: label.into(),
        points,
        line: true,
        colour,
    };
    let dots = |label: &str, points: Vec<(f64, f64)>, colour: usize| Series {
        label: label.into(),
        points,
        line: false,
        colour,
    };
    let mut series = Vec::new();
    if exp.fluid.pif.is_none() {
        series.push(line("G″ theory", curve(&|r| r.g_loss), 0));
    }
    if oldroyd {
        series.push(line("G′ theory (Oldroyd-B)", curve(&|r| r.g_storage), 1));
        series.push(line("tan δ theory", curve(&|r| r.g_loss / r.g_storage), 2));
    }
    series.push(dots(
        "G″ measured",
        ok.iter().map(|(w, m)| (*w, m.g_loss)).collect(),
        0,
    ));
    series.push(dots(
        if oldroyd || exp.fluid.pif.is_some() {
            "G′ measured"
        } else {
            "|G′| measured (theory: G′ = 0)"
        },
        ok.iter().map(|(w, m)| (*w, m.g_storage.abs())).collect(),
        1,
    ));
    if oldroyd || exp.fluid.pif.is_some() {
        series.push(dots(
            "tan δ measured (dimensionless)",
            ok.iter()
                .filter(|(_, m)| m.tan_delta > 0.0)
                .map(|(w, m)| (*w, m.tan_delta))
                .collect(),
            2,
        ));
    }
    let fluid = match (&exp.fluid.polymer, &exp.fluid.pif) {
        (_, Some(_)) => format!("PIF fluid, solvent μ = {}", exp.fluid.viscosity),
        (Some(p), None) => format!(
            "Oldroyd-B: η_s = {}, η_p = {}, λ = {}",
            exp.fluid.viscosity, p.viscosity, p.relaxation_time
        ),
        (None, None) => format!("Newtonian μ = {}", exp.fluid.viscosity),
    };
    let chart = LogLogChart {
        title: format!("{}: SAOS moduli ({fluid})", exp.name),
        x_label: "angular frequency ω (rad/s)".into(),
        y_label: "modulus (Pa); tan δ".into(),
        series,
    };
    write_loglog(&chart, &dir.join("moduli")).map_err(plot_error)
}
