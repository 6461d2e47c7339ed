//! `rheo droplet`: static drops (one or several radii), the Laplace measurement of σ, its
//! table, plots and summary.

use crate::config::{self, droplet::DropletExperiment};
use crate::output::summary::{self, Check, CostTotals};
use crate::protocols::droplet::Cost;
use crate::protocols::static_droplet::{self, StaticRun};
use anyhow::{Context, Result};
use rheo_analysis::droplet::{fit_inverse_radius, laplace_jump};
use rheo_analysis::plot::{write_linear, write_particles, LinearChart, ParticlePlot, Series};
use rheo_analysis::table::{write_csv_and_parquet, Row, Value};
use serde_json::json;
use std::path::{Path, PathBuf};

/// The outcome of `rheo droplet`.
pub struct StaticOutcome {
    /// The experiment.
    pub exp: DropletExperiment,
    /// One run per radius, sorted by radius.
    pub runs: Vec<StaticRun>,
    /// (p_offset, σ) of the fit p_in = p_offset + σ/R over the successful radii (2D).
    pub fit: Option<(f64, f64)>,
    /// Output folder.
    pub dir: PathBuf,
}

/// Error of a measured σ against the expected one: relative where σ_expected > 0, absolute
/// where it is 0 (no force), none where it is not prescribed (PISMF).
pub fn sigma_error(measured: f64, expected: Option<f64>) -> Option<f64> {
    match expected {
        Some(e) if e > 0.0 => Some(measured / e - 1.0),
        Some(_) => Some(measured),
        None => None,
    }
}

/// The table row of one run.
pub fn table_row(exp: &DropletExperiment, r: &StaticRun) -> Row {
    let expected = exp.surface_tension.expected_sigma();
    let opt = |x: Option<f64>| Value::F64(x.unwrap_or(f64::NAN));
    let cols: Vec<(&str, Value)> = vec![
        ("model", exp.surface_tension.name().into()),
        ("radius_nominal", r.radius_nominal.into()),
        ("radius", r.radius.into()),
        ("p_inner", r.p_inner.into()),
        ("p_virial", r.p_virial.into()),
        ("p_inner_std", r.p_inner_std.into()),
        (
            "laplace_jump_expected",
            opt(expected.map(|s| laplace_jump(exp.dimension, s, r.radius))),
        ),
        ("sigma", r.sigma.into()),
        ("sigma_expected", opt(expected)),
        // A run that broke down measured nothing.
        (
            "sigma_error",
            opt(sigma_error(r.sigma, expected).filter(|_| r.failure.is_none())),
        ),
        ("u_max_parasitic", r.u_max_end.into()),
        ("settled", r.settled.into()),
        ("t_end", r.t_end.into()),
        ("surface_particles", r.surface_particles.into()),
        ("isolated_particles", r.isolated_particles.into()),
    ];
    let mut row: Row = cols.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
    row.extend(super::droplet::cost_and_status(&r.cost, &r.failure));
    row
}

/// The cost and status columns both droplet tables end with.
pub fn cost_and_status(cost: &Cost, failure: &Option<String>) -> Row {
    let cols: Vec<(&str, Value)> = vec![
        ("particles", cost.particles.into()),
        ("steps", cost.steps.into()),
        ("wall_s", cost.wall_s.into()),
        ("us_per_particle_step", cost.us_per_particle_step.into()),
        ("ppe_iterations_mean", cost.ppe_iterations_mean.into()),
        (
            "status",
            if failure.is_some() { "failed" } else { "ok" }.into(),
        ),
        ("diagnostic", failure.clone().unwrap_or_default().into()),
    ];
    cols.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

fn write_table(exp: &DropletExperiment, runs: &[StaticRun], dir: &Path) -> Result<()> {
    let mut sorted: Vec<&StaticRun> = runs.iter().collect();
    sorted.sort_by(|a, b| a.radius_nominal.total_cmp(&b.radius_nominal));
    let rows: Vec<Row> = sorted.iter().map(|r| table_row(exp, r)).collect();
    write_csv_and_parquet(&rows, &dir.join("static"))?;
    Ok(())
}

fn write_run_files(exp: &DropletExperiment, r: &StaticRun, dir: &Path) -> Result<()> {
    let tag = format!("R{}", r.radius_nominal);
    let series = |name: &str| dir.join("series").join(format!("{name}_{tag}"));
    let hist: Vec<Row> = r
        .samples
        .iter()
        .map(|s| {
            vec![
                ("t".to_string(), s.t.into()),
                ("kinetic_energy".to_string(), s.kinetic_energy.into()),
                ("u_max".to_string(), s.u_max.into()),
                ("p_inner".to_string(), s.p_inner.into()),
                ("p_virial".to_string(), s.p_virial.into()),
            ]
        })
        .collect();
    if !hist.is_empty() {
        write_csv_and_parquet(&hist, &series("history"))?;
    }
    let p_label = "pressure p (Pa)".to_string();
    let mut profile = vec![Series {
        label: "particles".into(),
        points: r.profile.clone(),
        line: false,
        colour: 0,
    }];
    if let Some(s) = exp.surface_tension.expected_sigma() {
        let jump = laplace_jump(exp.dimension, s, r.radius);
        profile.push(Series {
            label: format!("Laplace jump σ/R = {jump:.4e}"),
            points: vec![
                (0.0, jump),
                (r.radius, jump),
                (r.radius, 0.0),
                (1.3 * r.radius, 0.0),
            ],
            line: true,
            colour: 1,
        });
    }
    let plot = |e: String| anyhow::anyhow!("plotting: {e}");
    write_linear(
        &LinearChart {
            title: format!(
                "{}: pressure against distance from the centre, R = {:.4}",
                exp.name, r.radius
            ),
            x_label: "r (m)".into(),
            y_label: p_label,
            log_y: false,
            series: profile,
        },
        &dir.join(format!("pressure_profile_{tag}")),
    )
    .map_err(plot)?;
    write_linear(
        &LinearChart {
            title: format!(
                "{}: kinetic energy while settling, R = {:.4}",
                exp.name, r.radius
            ),
            x_label: "t (s)".into(),
            y_label: "kinetic energy (J)".into(),
            log_y: true,
            series: vec![Series {
                label: "E_k".into(),
                points: r.samples.iter().map(|s| (s.t, s.kinetic_energy)).collect(),
                line: true,
                colour: 0,
            }],
        },
        &dir.join(format!("kinetic_energy_{tag}")),
    )
    .map_err(plot)?;
    write_views(
        &r.views,
        &format!(
            "{}: particles at the {{when}}, R = {:.4}",
            exp.name, r.radius
        ),
        &dir.join(format!("particles_{{when}}_{tag}")),
    )
}

/// The particle plots at the start and the end of a run; `{when}` in `title` and `stem` becomes
/// "start" or "end".
pub fn write_views(views: &[Vec<(f64, f64, f64)>; 2], title: &str, stem: &Path) -> Result<()> {
    for (view, when) in views.iter().zip(["start", "end"]) {
        let stem = PathBuf::from(stem.to_string_lossy().replace("{when}", when));
        write_particles(
            &ParticlePlot {
                title: title.replace("{when}", when),
                field: "p (Pa)".into(),
                particles: view.clone(),
                marker: 2,
            },
            &stem,
        )
        .map_err(|e| anyhow::anyhow!("plotting: {e}"))?;
    }
    Ok(())
}

/// Run the static-drop experiment of the file at `path`.
pub fn run(path: &Path, out: Option<&Path>) -> Result<StaticOutcome> {
    let exp = config::load_droplet(path, false)?;
    let dir = super::results_folder(&exp.name, &exp.output, out);
    std::fs::create_dir_all(dir.join("series"))
        .with_context(|| format!("creating {}", dir.display()))?;
    let radii = exp.droplet.static_radii();
    let mut runs: Vec<StaticRun> = Vec::new();
    let mut write_error: Option<anyhow::Error> = None;
    super::run_parallel(
        exp.threads,
        &radii,
        |&r| match exp.dimension {
            3 => static_droplet::run::<3>(&exp, r, &dir),
            _ => static_droplet::run::<2>(&exp, r, &dir),
        },
        |run| {
            let w = write_run_files(&exp, &run, &dir);
            runs.push(run);
            // Rewritten after every radius: an interrupted experiment keeps what it finished.
            if let Err(e) = w.and_then(|_| write_table(&exp, &runs, &dir)) {
                write_error.get_or_insert(e);
            }
        },
    )?;
    if let Some(e) = write_error {
        return Err(e.context("writing results"));
    }
    runs.sort_by(|a, b| a.radius_nominal.total_cmp(&b.radius_nominal));
    let ok: Vec<&StaticRun> = runs.iter().filter(|r| r.failure.is_none()).collect();
    let fit = fit_inverse_radius(
        exp.dimension,
        &ok.iter().map(|r| r.radius).collect::<Vec<_>>(),
        &ok.iter().map(|r| r.p_inner).collect::<Vec<_>>(),
    );
    let outcome = StaticOutcome {
        exp,
        runs,
        fit,
        dir,
    };
    write_summary(&outcome, path)?;
    Ok(outcome)
}

fn write_summary(o: &StaticOutcome, path: &Path) -> Result<()> {
    let expected = o.exp.surface_tension.expected_sigma();
    let runs: Vec<_> = o
        .runs
        .iter()
        .map(|r| {
            json!({
                "run": r,
                "sigma_expected": expected,
                "sigma_error": sigma_error(r.sigma, expected),
            })
        })
        .collect();
    let fit = o.fit.map(|(off, s)| {
        json!({
            "p_offset": off,
            "sigma": s,
            "sigma_error": sigma_error(s, expected),
        })
    });
    // Checks need a σ to be relative to: CSF's prescribed one.
    let mut checks = Vec::new();
    if let Some(sigma) = expected.filter(|&s| s > 0.0) {
        let tol = o.exp.checks.sigma_relative;
        for r in &o.runs {
            let mut c = Check::relative(
                format!("Laplace: sigma = dp*R at R = {}", r.radius_nominal),
                r.failure.is_none().then_some(r.sigma),
                sigma,
                tol,
            );
            if let Some(f) = &r.failure {
                c = c.with_note(f.clone());
            }
            checks.push(c);
        }
        if o.runs.len() > 1 {
            checks.push(Check::relative(
                "Laplace: sigma from the fit p_in = p_offset + sigma/R",
                o.fit.map(|f| f.1),
                sigma,
                tol,
            ));
        }
    }
    let cost = CostTotals::of(o.runs.iter().map(|r| {
        (
            r.cost.particles,
            r.cost.steps,
            r.cost.wall_s,
            r.failure.is_some(),
        )
    }));
    summary::write(
        &o.dir,
        "static_droplet",
        path,
        &o.exp,
        &checks,
        cost,
        json!({ "runs": runs, "inverse_radius_fit": fit }),
    )
}

/// Print the table: measured σ beside the expected one and the error.
pub fn print(o: &StaticOutcome) {
    let expected = o.exp.surface_tension.expected_sigma();
    let fmt = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.4e}"));
    let err = |x: Option<f64>| match (x, expected) {
        (Some(e), Some(s)) if s > 0.0 => format!("{:+.2}%", 100.0 * e),
        (Some(e), _) => format!("{e:+.2e}"),
        _ => "-".into(),
    };
    println!(
        "{:>8} {:>8} {:>11} {:>11} {:>11} {:>11} {:>9} {:>10} {:>6} {:>7} {:>8} {:>7}  status",
        "R",
        "R_eq",
        "dp",
        "p_virial",
        "sigma",
        "expected",
        "error",
        "u_parasit",
        "N",
        "steps",
        "wall s",
        "us/p-s"
    );
    for r in &o.runs {
        println!(
            "{:>8.4} {:>8.4} {:>11.4e} {:>11.4e} {:>11.4e} {:>11} {:>9} {:>10.3e} {:>6} {:>7} {:>8.1} {:>7.2}  {}",
            r.radius_nominal,
            r.radius,
            r.p_inner,
            r.p_virial,
            r.sigma,
            fmt(expected),
            err(sigma_error(r.sigma, expected).filter(|_| r.failure.is_none())),
            r.u_max_end,
            r.cost.particles,
            r.cost.steps,
            r.cost.wall_s,
            r.cost.us_per_particle_step,
            match &r.failure {
                Some(f) => format!("FAILED: {f}"),
                None if r.settled => "settled".into(),
                None => "ran to duration".into(),
            }
        );
    }
    if let Some((off, s)) = o.fit {
        println!(
            "fit p_in = p_offset + sigma/R over {} radii: sigma = {s:.4e} (expected {}, error {}), p_offset = {off:.3e}",
            o.runs.iter().filter(|r| r.failure.is_none()).count(),
            fmt(expected),
            err(sigma_error(s, expected)),
        );
    }
    println!("{}: results in {}", o.exp.name, o.dir.display());
}
