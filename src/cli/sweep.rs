//! `rheo sweep`: a SAOS frequency sweep, its tables, plots, summary and Newtonian check.

use crate::config::{self, SaosExperiment};
use crate::output::summary::{self, Check, CostTotals};
use crate::output::vtk::Snapshots;
use crate::protocols::saos::{self, SaosRun};
use anyhow::{Context, Result};
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use rheo_analysis::harmonics::third_harmonic_ratio;
use rheo_analysis::moduli::{moduli, standard_errors, Moduli, SaosSetup};
use rheo_analysis::plot::{write_loglog, LogLogChart, Series};
use rheo_analysis::table::{write_csv_and_parquet, write_series, Row, Value};
use serde_json::json;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// One row of the sweep table, with its Newtonian reference and check.
#[derive(Clone, Debug)]
pub struct SweepRow {
    /// The run.
    pub run: SaosRun,
    /// Moduli, where the run succeeded.
    pub moduli: Option<Moduli>,
    /// Reference (G′, G″) of the Newtonian fluid (pressure).
    pub reference: (f64, f64),
    /// G″/G″_ref − 1.
    pub g_loss_rel_error: Option<f64>,
    /// (G′ − G′_ref)/|G*_ref|.
    pub g_storage_rel_error: Option<f64>,
    /// Standard errors of (G′, G″) from the per-period scatter (pressure).
    pub standard_errors: Option<(f64, f64)>,
    /// I3/I1 of V(t).
    pub i3_over_i1: Option<f64>,
    /// The Newtonian check held.
    pub pass: bool,
}

fn setup(exp: &SaosExperiment, omega: f64) -> SaosSetup {
    SaosSetup {
        density: exp.fluid.density,
        amplitude: exp.saos.amplitude,
        wavenumber: 2.0 * PI / exp.domain.length[1],
        omega,
    }
}

/// Turn a finished run into a checked row.
pub fn analyse(exp: &SaosExperiment, run: SaosRun) -> SweepRow {
    let s = setup(exp, run.omega);
    let mu = exp.fluid.viscosity;
    let reference: (f64, f64) = (0.0, mu * run.omega);
    let g_ref_abs = reference.0.hypot(reference.1);
    let m = run.amplitudes.map(|a| moduli(&s, &a));
    let g_loss_rel_error = m.map(|m| m.g_loss / reference.1 - 1.0);
    let g_storage_rel_error = m.map(|m| (m.g_storage - reference.0) / g_ref_abs);
    let pass = run.failure.is_none()
        && g_loss_rel_error.is_some_and(|e| e.abs() <= exp.checks.g_loss_relative)
        && g_storage_rel_error.is_some_and(|e| e.abs() <= exp.checks.g_storage_relative);
    let i3_over_i1 = if run.uniform_sampling && run.failure.is_none() {
        third_harmonic_ratio(&run.v, exp.saos.periods)
    } else {
        None
    };
    SweepRow {
        standard_errors: standard_errors(&s, &run.per_period),
        moduli: m,
        reference,
        g_loss_rel_error,
        g_storage_rel_error,
        i3_over_i1,
        pass,
        run,
    }
}

fn opt(x: Option<f64>) -> Value {
    Value::F64(x.unwrap_or(f64::NAN))
}

/// The table row (column names as documented in README).
pub fn table_row(exp: &SaosExperiment, r: &SweepRow) -> Row {
    let m = r.moduli;
    let a = r.run.amplitudes;
    let particle_steps = (r.run.particles * r.run.steps).max(1) as f64;
    let l = 2.0 * PI / exp.domain.length[1];
    let viscous_ratio = exp.fluid.density * r.run.omega / (exp.fluid.viscosity * l * l);
    let cols: Vec<(&str, Value)> = vec![
        ("omega", r.run.omega.into()),
        (
            "status",
            if r.run.failure.is_some() {
                "failed"
            } else {
                "ok"
            }
            .into(),
        ),
        ("v0", opt(a.map(|a| a.v0))),
        ("w0", opt(a.map(|a| a.w0))),
        ("G_storage", opt(m.map(|m| m.g_storage))),
        ("G_loss", opt(m.map(|m| m.g_loss))),
        ("tan_delta", opt(m.map(|m| m.tan_delta))),
        ("G_abs", opt(m.map(|m| m.g_abs))),
        ("eta_abs", opt(m.map(|m| m.eta_abs))),
        ("strain_amplitude", opt(m.map(|m| m.strain_amplitude))),
        ("i3_over_i1", opt(r.i3_over_i1)),
        ("G_storage_se", opt(r.standard_errors.map(|s| s.0))),
        ("G_loss_se", opt(r.standard_errors.map(|s| s.1))),
        ("G_storage_ref", r.reference.0.into()),
        ("G_loss_ref", r.reference.1.into()),
        ("G_storage_rel_error", opt(r.g_storage_rel_error)),
        ("G_loss_rel_error", opt(r.g_loss_rel_error)),
        ("check", if r.pass { "pass" } else { "fail" }.into()),
        ("inertia_ratio", opt(m.map(|m| m.inertia_ratio))),
        ("rho_omega_over_mu_l2", viscous_ratio.into()),
        ("transient_periods", r.run.transient_periods.into()),
        ("steady", r.run.steady.into()),
        (
            "steps_per_period",
            r.run.steps_per_period.min(r.run.steps).into(),
        ),
        ("particles", r.run.particles.into()),
        ("steps", r.run.steps.into()),
        ("wall_s", r.run.wall_s.into()),
        (
            "us_per_particle_step",
            (r.run.wall_s * 1e6 / particle_steps).into(),
        ),
        ("ppe_iterations_mean", r.run.ppe_iterations_mean.into()),
        (
            "diagnostic",
            r.run.failure.clone().unwrap_or_default().into(),
        ),
    ];
    cols.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

/// Where the results go: `--out`, else the file's `output.folder`, else `reports/<name>`.
pub fn output_folder(exp: &SaosExperiment, out: Option<&Path>) -> PathBuf {
    super::results_folder(&exp.name, &exp.output, out)
}

fn write_table(exp: &SaosExperiment, rows: &[SweepRow], dir: &Path) -> Result<()> {
    let mut sorted: Vec<&SweepRow> = rows.iter().collect();
    sorted.sort_by(|a, b| a.run.omega.total_cmp(&b.run.omega));
    let table: Vec<Row> = sorted.iter().map(|r| table_row(exp, r)).collect();
    write_csv_and_parquet(&table, &dir.join("saos"))?;
    Ok(())
}

fn write_plot(exp: &SaosExperiment, rows: &[SweepRow], dir: &Path) -> Result<()> {
    let mut ok: Vec<&SweepRow> = rows.iter().filter(|r| r.moduli.is_some()).collect();
    ok.sort_by(|a, b| a.run.omega.total_cmp(&b.run.omega));
    let (w_lo, w_hi) = rows.iter().fold((f64::INFINITY, 0.0f64), |(a, b), r| {
        (a.min(r.run.omega), b.max(r.run.omega))
    });
    let (w_lo, w_hi) = if w_hi > w_lo {
        (w_lo, w_hi)
    } else {
        (w_lo / 2.0, w_hi * 2.0)
    };
    let line: Vec<(f64, f64)> = (0..=40)
        .map(|k| {
            let w = w_lo * (w_hi / w_lo).powf(k as f64 / 40.0);
            (w, exp.fluid.viscosity * w)
        })
        .collect();
    let chart = LogLogChart {
        title: format!(
            "{}: SAOS moduli (Newtonian μ = {})",
            exp.name, exp.fluid.viscosity
        ),
        x_label: "angular frequency ω (rad/s)".into(),
        y_label: "modulus (Pa)".into(),
        series: vec![
            Series {
                label: "G″ theory = μω".into(),
                points: line,
                line: true,
                colour: 0,
            },
            Series {
                label: "G″ measured".into(),
                points: ok
                    .iter()
                    .map(|r| (r.run.omega, r.moduli.unwrap().g_loss))
                    .collect(),
                line: false,
                colour: 0,
            },
            Series {
                label: "|G′| measured (theory: G′ = 0)".into(),
                points: ok
                    .iter()
                    .map(|r| (r.run.omega, r.moduli.unwrap().g_storage.abs()))
                    .collect(),
                line: false,
                colour: 1,
            },
        ],
    };
    write_loglog(&chart, &dir.join("moduli")).map_err(|e| anyhow::anyhow!("plotting moduli: {e}"))
}

fn run_one(exp: &SaosExperiment, omega: f64, bar: &ProgressBar, dir: &Path) -> SaosRun {
    let report = |done: usize, expected: usize, steady: bool| {
        bar.set_length(expected as u64);
        bar.set_position(done as u64);
        bar.set_message(if steady { "measuring" } else { "settling" });
    };
    let snapshots = exp
        .output
        .snapshot_every
        .map(|every| Snapshots::new(&dir.join("snapshots"), &format!("omega_{omega}"), every))
        .transpose();
    let run = match snapshots {
        Ok(snaps) => match exp.dimension {
            3 => saos::run::<3>(exp, omega, &report, snaps),
            _ => saos::run::<2>(exp, omega, &report, snaps),
        },
        Err(e) => SaosRun::failed(omega, format!("creating the snapshot folder: {e}")),
    };
    bar.finish_with_message(if run.failure.is_some() {
        "FAILED"
    } else {
        "done"
    });
    run
}

/// Outcome of a sweep.
pub struct SweepOutcome {
    /// Rows, sorted by ω.
    pub rows: Vec<SweepRow>,
    /// Output folder.
    pub dir: PathBuf,
}

/// Run the sweep of the file at `path`, writing results to `out` (or the default folder).
pub fn run(path: &Path, out: Option<&Path>, quiet: bool) -> Result<SweepOutcome> {
    let exp = config::load_saos(path)?;
    let dir = output_folder(&exp, out);
    std::fs::create_dir_all(dir.join("series"))
        .with_context(|| format!("creating {}", dir.display()))?;
    let omegas = exp.saos.omega.values();
    let multi = MultiProgress::new();
    if quiet {
        multi.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let style =
        ProgressStyle::with_template("ω = {prefix:>9} [{bar:30}] {pos}/{len} periods {msg}")
            .expect("valid template")
            .progress_chars("=> ");
    let mut rows = Vec::<SweepRow>::new();
    let mut write_error: Option<anyhow::Error> = None;
    super::run_parallel(
        exp.threads,
        &omegas,
        |&omega| {
            let bar = multi.add(
                ProgressBar::new(1)
                    .with_style(style.clone())
                    .with_prefix(format!("{omega:.4}")),
            );
            run_one(&exp, omega, &bar, &dir)
        },
        |run| {
            let series = dir.join("series").join(format!("omega_{}.csv", run.omega));
            let written = write_series(&series, ["t", "V"], &run.t, &run.v)
                .with_context(|| format!("writing {}", series.display()));
            rows.push(analyse(&exp, run));
            // Rewrite the table after every frequency so an interrupted sweep keeps its results.
            if let Err(e) = written.and_then(|_| write_table(&exp, &rows, &dir)) {
                write_error.get_or_insert(e);
            }
        },
    )?;
    rows.sort_by(|a, b| a.run.omega.total_cmp(&b.run.omega));
    if let Some(e) = write_error {
        return Err(e.context("writing results"));
    }
    write_plot(&exp, &rows, &dir)?;
    write_summary(&exp, path, &rows, &dir)?;
    Ok(SweepOutcome { rows, dir })
}

fn write_summary(exp: &SaosExperiment, path: &Path, rows: &[SweepRow], dir: &Path) -> Result<()> {
    // G'' = mu*omega is the reference only when the fluid is Newtonian by construction.
    let newtonian = exp.fluid.pif.is_none();
    let mut checks = Vec::new();
    for r in rows.iter().filter(|_| newtonian) {
        let w = r.run.omega;
        let note = r.run.failure.clone();
        let mut loss = Check::from_error(
            format!("G'' = mu*omega at omega = {w}"),
            r.moduli.map(|m| m.g_loss),
            Some(r.reference.1),
            r.g_loss_rel_error,
            exp.checks.g_loss_relative,
        );
        let mut storage = Check::from_error(
            format!("G' = 0 at omega = {w}"),
            r.moduli.map(|m| m.g_storage),
            Some(r.reference.0),
            r.g_storage_rel_error,
            exp.checks.g_storage_relative,
        )
        .with_note("error is G'/|G*_ref|");
        if let Some(n) = note {
            loss = loss.with_note(n.clone());
            storage = storage.with_note(n);
        }
        checks.push(loss);
        checks.push(storage);
    }
    let cost = CostTotals::of(rows.iter().map(|r| {
        (
            r.run.particles,
            r.run.steps,
            r.run.wall_s,
            r.run.failure.is_some(),
        )
    }));
    summary::write(dir, "saos", path, exp, &checks, cost, json!({}))
}

/// Print the short table and the check verdict.
pub fn print(exp_name: &str, outcome: &SweepOutcome) {
    println!(
        "{:>9} {:>11} {:>11} {:>11} {:>10} {:>10} {:>7} {:>8} {:>7}  check",
        "omega", "G'", "G''", "mu*omega", "G'' err", "G'/|G*|", "steps", "wall s", "us/p-s"
    );
    for r in &outcome.rows {
        let m = r.moduli;
        let f = |x: Option<f64>, p: usize| x.map_or("-".to_string(), |x| format!("{x:.p$e}"));
        let pct = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{:+.3}%", 100.0 * x));
        let ps = (r.run.particles * r.run.steps).max(1) as f64;
        println!(
            "{:>9.4} {:>11} {:>11} {:>11.4e} {:>10} {:>10} {:>7} {:>8.1} {:>7.2}  {}",
            r.run.omega,
            f(m.map(|m| m.g_storage), 3),
            f(m.map(|m| m.g_loss), 4),
            r.reference.1,
            pct(r.g_loss_rel_error),
            pct(r.g_storage_rel_error),
            r.run.steps,
            r.run.wall_s,
            r.run.wall_s * 1e6 / ps,
            if r.pass {
                "pass".to_string()
            } else {
                format!("FAIL {}", r.run.failure.clone().unwrap_or_default())
            }
        );
    }
    let all = outcome.rows.iter().all(|r| r.pass);
    println!(
        "{exp_name}: Newtonian check (G'' = mu*omega, G' = 0) {} at {} of {} frequencies; results in {}",
        if all { "HELD" } else { "DID NOT HOLD" },
        outcome.rows.iter().filter(|r| r.pass).count(),
        outcome.rows.len(),
        outcome.dir.display()
    );
}
