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
        ("G_storage_ref", opt(m.reference.map(|r| r.g_storage))),
        ("G_loss_ref", opt(m.reference.map(|r| r.g_loss))),
        ("G_storage_rel_error", opt(m.g_storage_rel_error)),
        ("G_loss_rel_error", opt(m.g_loss_rel_error)),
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

/// `moduli.svg/png`: G″ and |G′| against ω with the reference (G″ = μω for a Newtonian fluid).
pub fn write_plot(exp: &SaosExperiment, runs: &[(SaosRun, Measured)], dir: &Path) -> Result<()> {
    let ok: Vec<(f64, rheo_analysis::moduli::Moduli)> = runs
        .iter()
        .filter_map(|(r, m)| m.moduli.map(|md| (r.omega, md)))
        .collect();
    let (w_lo, w_hi) = runs.iter().fold((f64::INFINITY, 0.0f64), |(a, b), (r, _)| {
        (a.min(r.omega), b.max(r.omega))
    });
    let (w_lo, w_hi) = if w_hi > w_lo {
        (w_lo, w_hi)
    } else {
        (w_lo / 2.0, w_hi * 2.0)
    };
    let mut series = Vec::new();
    if exp.fluid.pif.is_none() {
        series.push(Series {
            label: "G″ theory = μω".into(),
            points: (0..=40)
                .map(|k| {
                    let w = w_lo * (w_hi / w_lo).powf(k as f64 / 40.0);
                    (w, exp.fluid.viscosity * w)
                })
                .collect(),
            line: true,
            colour: 0,
        });
    }
    series.push(Series {
        label: "G″ measured".into(),
        points: ok.iter().map(|(w, m)| (*w, m.g_loss)).collect(),
        line: false,
        colour: 0,
    });
    series.push(Series {
        label: if exp.fluid.pif.is_none() {
            "|G′| measured (theory: G′ = 0)".into()
        } else {
            "|G′| measured".into()
        },
        points: ok.iter().map(|(w, m)| (*w, m.g_storage.abs())).collect(),
        line: false,
        colour: 1,
    });
    let title = if exp.fluid.pif.is_none() {
        format!(
            "{}: SAOS moduli (Newtonian μ = {})",
            exp.name, exp.fluid.viscosity
        )
    } else {
        format!(
            "{}: SAOS moduli (PIF fluid, solvent μ = {})",
            exp.name, exp.fluid.viscosity
        )
    };
    let chart = LogLogChart {
        title,
        x_label: "angular frequency ω (rad/s)".into(),
        y_label: "modulus (Pa)".into(),
        series,
    };
    write_loglog(&chart, &dir.join("moduli")).map_err(plot_error)
}
