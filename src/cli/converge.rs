//! `rheo converge`: one validation case at a ladder of resolutions and solver settings; error
//! against the analytic value, cost, and the fitted convergence order of each setting.

use crate::config::study::{self, ConvergenceStudy, Experiment};
use crate::output::summary::{self, Check, CostTotals};
use crate::protocols::{oscillating_droplet, saos, static_droplet, taylor_green};
use anyhow::{Context, Result};
use rheo_analysis::convergence::{fit_order, OrderFit};
use rheo_analysis::plot::{write_loglog, LogLogChart, Series};
use rheo_analysis::table::{write_csv_and_parquet, Row, Value};
use serde::Serialize;
use serde_json::json;
use std::path::{Path, PathBuf};

/// One run of the ladder: what it cost and how far it is from the analytic values.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    /// Series label.
    pub series: String,
    /// Resolution (particles per side, or R/L0).
    pub resolution: usize,
    /// Particles.
    pub particles: usize,
    /// Steps (summed over a sweep's frequencies).
    pub steps: usize,
    /// Wall time (s).
    pub wall_s: f64,
    /// Mean PPE iterations per step.
    pub ppe_iterations_mean: f64,
    /// The study's metric: |relative error| against the analytic value.
    pub error: Option<f64>,
    /// Every |relative error| the case measures, by metric name (`CaseKind::metrics`); NaN
    /// where the run did not reach it.
    pub errors: Vec<(String, f64)>,
    /// None on success, else the diagnostic.
    pub failure: Option<String>,
}

/// Run one experiment and reduce it to its errors against theory; `folder` takes snapshots.
pub fn measure(exp: &Experiment, folder: &Path) -> Point {
    let mut p = Point {
        series: String::new(),
        resolution: 0,
        particles: 0,
        steps: 0,
        wall_s: 0.0,
        ppe_iterations_mean: 0.0,
        error: None,
        errors: Vec::new(),
        failure: None,
    };
    let errors: Vec<f64> = match exp {
        Experiment::TaylorGreen(e) => {
            let r = taylor_green::run(e);
            (p.particles, p.steps, p.wall_s) = (r.cost.particles, r.cost.steps, r.cost.wall_s);
            p.ppe_iterations_mean = r.cost.ppe_iterations_mean;
            p.failure = r.failure;
            vec![
                r.u_max_error,
                r.l1_velocity,
                r.l1_pressure,
                r.energy_rate / r.energy_rate_exact - 1.0,
            ]
        }
        Experiment::Saos(e) => {
            let (mut loss, mut storage, mut iters) = (0.0f64, 0.0f64, 0.0);
            for w in e.saos.omega.values() {
                let run = match e.dimension {
                    3 => saos::run::<3>(e, w, &|_, _, _| {}, None),
                    _ => saos::run::<2>(e, w, &|_, _, _| {}, None),
                };
                p.particles = run.particles;
                p.steps += run.steps;
                p.wall_s += run.wall_s;
                iters += run.ppe_iterations_mean * run.steps as f64;
                let row = super::sweep::analyse(e, run);
                if let Some(f) = row.run.failure {
                    p.failure = Some(format!("omega = {w}: {f}"));
                    break;
                }
                // The worst frequency of the sweep sets the error.
                loss = loss.max(row.g_loss_rel_error.map_or(f64::NAN, f64::abs));
                storage = storage.max(row.g_storage_rel_error.map_or(f64::NAN, f64::abs));
            }
            p.ppe_iterations_mean = iters / p.steps.max(1) as f64;
            vec![loss, storage]
        }
        Experiment::StaticDroplet(e) => {
            let r = match e.dimension {
                3 => static_droplet::run::<3>(e, e.droplet.radius, folder),
                _ => static_droplet::run::<2>(e, e.droplet.radius, folder),
            };
            (p.particles, p.steps, p.wall_s) = (r.cost.particles, r.cost.steps, r.cost.wall_s);
            p.ppe_iterations_mean = r.cost.ppe_iterations_mean;
            p.failure = r.failure;
            let expected = e.surface_tension.expected_sigma().unwrap_or(f64::NAN);
            vec![r.sigma / expected - 1.0]
        }
        Experiment::OscillatingDroplet(e) => {
            let r = match e.dimension {
                3 => oscillating_droplet::run::<3>(e, folder),
                _ => oscillating_droplet::run::<2>(e, folder),
            };
            let m = super::oscillate::measure(e, &r);
            (p.particles, p.steps, p.wall_s) = (r.cost.particles, r.cost.steps, r.cost.wall_s);
            p.ppe_iterations_mean = r.cost.ppe_iterations_mean;
            p.failure = r.failure;
            let nan = |x: Option<f64>| x.unwrap_or(f64::NAN);
            vec![
                nan(m.period_error),
                nan(m.damping_error),
                nan(m.sigma_error),
            ]
        }
    };
    let failed = p.failure.is_some();
    p.errors = exp
        .kind()
        .metrics()
        .iter()
        .zip(errors)
        .map(|(k, e)| (k.to_string(), if failed { f64::NAN } else { e.abs() }))
        .collect();
    p
}

/// Pick the study's metric (the case's first when none is named).
fn select(mut p: Point, metric: Option<&str>) -> Point {
    let k = metric
        .and_then(|m| p.errors.iter().position(|e| e.0 == m))
        .unwrap_or(0);
    p.error = p.errors.get(k).map(|e| e.1).filter(|e| e.is_finite());
    p
}

/// The outcome of `rheo converge`.
pub struct ConvergeOutcome {
    /// The study.
    pub study: ConvergenceStudy,
    /// Every run, in series then resolution order.
    pub points: Vec<Point>,
    /// The fitted order of each series (label, fit).
    pub orders: Vec<(String, Option<OrderFit>)>,
    /// Output folder.
    pub dir: PathBuf,
}

fn row(p: &Point, fit: Option<&OrderFit>) -> Row {
    let f = |x: Option<f64>| Value::F64(x.unwrap_or(f64::NAN));
    let mut cols: Vec<(String, Value)> = vec![
        ("series".into(), p.series.clone().into()),
        ("resolution".into(), p.resolution.into()),
        ("particles".into(), p.particles.into()),
        ("steps".into(), p.steps.into()),
        ("wall_s".into(), p.wall_s.into()),
        (
            "us_per_particle_step".into(),
            (1e6 * p.wall_s / (p.particles * p.steps).max(1) as f64).into(),
        ),
        ("ppe_iterations_mean".into(), p.ppe_iterations_mean.into()),
        ("error".into(), f(p.error)),
    ];
    cols.extend(
        p.errors
            .iter()
            .map(|(k, v)| (format!("{k}_error"), Value::F64(*v))),
    );
    cols.extend([
        ("order".into(), f(fit.map(|o| o.order))),
        ("order_se".into(), f(fit.map(|o| o.standard_error))),
        ("order_ci95".into(), f(fit.map(|o| o.ci95))),
        (
            "status".into(),
            if p.failure.is_some() { "failed" } else { "ok" }.into(),
        ),
        (
            "diagnostic".into(),
            p.failure.clone().unwrap_or_default().into(),
        ),
    ]);
    cols
}

fn orders_of(points: &[Point], labels: &[String]) -> Vec<(String, Option<OrderFit>)> {
    labels
        .iter()
        .map(|l| {
            let (r, e): (Vec<f64>, Vec<f64>) = points
                .iter()
                .filter(|p| &p.series == l)
                .map(|p| (p.resolution as f64, p.error.unwrap_or(f64::NAN)))
                .unzip();
            (l.clone(), fit_order(&r, &e))
        })
        .collect()
}

fn write_tables(points: &[Point], orders: &[(String, Option<OrderFit>)], dir: &Path) -> Result<()> {
    let fit_of = |l: &str| orders.iter().find(|o| o.0 == l).and_then(|o| o.1.as_ref());
    let rows: Vec<Row> = points.iter().map(|p| row(p, fit_of(&p.series))).collect();
    write_csv_and_parquet(&rows, &dir.join("convergence"))?;
    let f = |x: Option<f64>| Value::F64(x.unwrap_or(f64::NAN));
    let order_rows: Vec<Row> = orders
        .iter()
        .map(|(l, o)| {
            vec![
                ("series".to_string(), l.clone().into()),
                ("order".to_string(), f(o.map(|o| o.order))),
                ("order_se".to_string(), f(o.map(|o| o.standard_error))),
                ("order_ci95".to_string(), f(o.map(|o| o.ci95))),
                ("r_squared".to_string(), f(o.map(|o| o.r_squared))),
                ("points".to_string(), o.map_or(0, |o| o.points).into()),
            ]
        })
        .collect();
    write_csv_and_parquet(&order_rows, &dir.join("orders"))?;
    Ok(())
}

fn write_plots(o: &ConvergeOutcome) -> Result<()> {
    let plot = |e: String| anyhow::anyhow!("plotting: {e}");
    let mut by_resolution = Vec::new();
    let mut by_cost = Vec::new();
    for (k, (label, fit)) in o.orders.iter().enumerate() {
        let pts: Vec<&Point> = o.points.iter().filter(|p| &p.series == label).collect();
        let ok = |p: &&&Point| p.error.is_some();
        let fitted = fit.map_or_else(
            || format!("{label}: no fit"),
            |f| format!("{label}: order {:.2} ± {:.2}", f.order, f.ci95),
        );
        by_resolution.push(Series {
            label: fitted,
            points: pts
                .iter()
                .filter(ok)
                .map(|p| (p.resolution as f64, p.error.unwrap_or(f64::NAN)))
                .collect(),
            line: false,
            colour: k,
        });
        if let Some(f) = fit {
            let (lo, hi) = pts.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
                (a.min(p.resolution as f64), b.max(p.resolution as f64))
            });
            by_resolution.push(Series {
                label: String::new(),
                points: [lo, hi]
                    .iter()
                    .map(|&r| (r, f.constant * r.powf(-f.order)))
                    .collect(),
                line: true,
                colour: k,
            });
        }
        by_cost.push(Series {
            label: label.clone(),
            points: pts
                .iter()
                .filter(ok)
                .map(|p| (p.wall_s, p.error.unwrap_or(f64::NAN)))
                .collect(),
            line: true,
            colour: k,
        });
    }
    let case = format!("{:?}", o.study.case);
    write_loglog(
        &LogLogChart {
            title: format!("{}: error against resolution ({case})", o.study.name),
            x_label: "resolution (particles per side, or R/L0)".into(),
            y_label: "|relative error|".into(),
            series: by_resolution,
        },
        &o.dir.join("error_vs_resolution"),
    )
    .map_err(plot)?;
    write_loglog(
        &LogLogChart {
            title: format!("{}: error against wall time ({case})", o.study.name),
            x_label: "wall time (s)".into(),
            y_label: "|relative error|".into(),
            series: by_cost,
        },
        &o.dir.join("error_vs_cost"),
    )
    .map_err(plot)
}

/// Run the study of the file at `path`.
pub fn run(path: &Path, out: Option<&Path>) -> Result<ConvergeOutcome> {
    let (study, exps) = study::load_convergence(path)?;
    let dir = super::results_folder(&study.name, &study.output, out);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let labels: Vec<String> = study.series().into_iter().map(|s| s.label).collect();
    let pool = super::pool(study.threads)?;
    let mut points = Vec::new();
    // One run at a time, each with every thread: the wall times are the cost a user would pay.
    for (label, row) in labels.iter().zip(&exps) {
        for (&n, exp) in study.resolutions.iter().zip(row) {
            eprintln!("converge: series `{label}`, resolution {n}");
            let mut p = select(pool.install(|| measure(exp, &dir)), study.metric.as_deref());
            p.series = label.clone();
            p.resolution = n;
            points.push(p);
            // Written after every run, so an interrupted study keeps what it finished.
            write_tables(&points, &orders_of(&points, &labels), &dir)?;
        }
    }
    let orders = orders_of(&points, &labels);
    let o = ConvergeOutcome {
        study,
        points,
        orders,
        dir,
    };
    write_plots(&o)?;
    let checks: Vec<Check> = o
        .orders
        .iter()
        .map(|(l, f)| {
            // The fact a ladder must show: the error falls as the resolution grows.
            Check::holds(
                format!("convergence: error falls with resolution (`{l}`)"),
                f.map(|f| f.order),
                f.is_some_and(|f| f.order - f.ci95 > 0.0),
                "passes when the 95% interval of the fitted order lies above 0",
            )
        })
        .collect();
    let cost = CostTotals::of(
        o.points
            .iter()
            .map(|p| (p.particles, p.steps, p.wall_s, p.failure.is_some())),
    );
    summary::write(
        &o.dir,
        "convergence",
        path,
        &o.study,
        &checks,
        cost,
        json!({ "points": o.points, "orders": o.orders }),
    )?;
    Ok(o)
}

/// Print the orders and the ladder.
pub fn print(o: &ConvergeOutcome) {
    println!(
        "| series | resolution | particles | steps | wall s | µs/particle-step | PPE it. | error |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    for p in &o.points {
        println!(
            "| {} | {} | {} | {} | {:.2} | {:.2} | {:.1} | {} |",
            p.series,
            p.resolution,
            p.particles,
            p.steps,
            p.wall_s,
            1e6 * p.wall_s / (p.particles * p.steps).max(1) as f64,
            p.ppe_iterations_mean,
            p.error.map_or_else(
                || format!("failed: {}", p.failure.clone().unwrap_or_default()),
                |e| format!("{:.3e}", e)
            )
        );
    }
    println!();
    for (l, f) in &o.orders {
        match f {
            Some(f) => println!(
                "order `{l}`: {:.3} ± {:.3} (95%), R² {:.3}, {} points",
                f.order, f.ci95, f.r_squared, f.points
            ),
            None => println!("order `{l}`: not enough successful runs to fit"),
        }
    }
    println!("results in {}", o.dir.display());
}
