//! `rheo bench`: validate the bench scenes like any experiment, time them, print the table and
//! write it (`reports/bench` by default).

use super::{report_parent, CliError, Finished, Outcome};
use crate::engine::linear_solve::Preconditioner;
use crate::output::bench::{case_row, us};
use crate::studies::bench::{self, BenchCase};
use std::path::PathBuf;

/// The flags of `rheo bench`.
#[derive(clap::Parser, Clone, Debug)]
pub struct BenchArgs {
    /// Particle counts of the SAOS box (square lattices of about this many particles).
    #[arg(long, value_delimiter = ',', default_values_t = vec![2500usize, 10000, 40000], conflicts_with = "droplet_boxes")]
    particles: Vec<usize>,
    /// Thread counts to run each case on.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1usize, 2])]
    threads: Vec<usize>,
    /// Steps timed per case (after 10 warm-up steps, or 2 refresh periods + 1 if more).
    #[arg(long, default_value_t = 20)]
    steps: usize,
    /// PPE preconditioner: auto (ICT, and AMG once a refresh window of ICT solves averages
    /// more than 12 iterations), amg, ict, ic0 or jacobi.
    #[arg(long, default_value = "auto", conflicts_with = "droplet_boxes")]
    preconditioner: String,
    /// Rebuild the PPE factorisation every this many steps.
    #[arg(long, default_value_t = 10, conflicts_with = "droplet_boxes")]
    preconditioner_refresh: usize,
    /// Spatial dimension of the SAOS box: 2 or 3 (a cube of about this many particles).
    #[arg(long, default_value_t = 2, conflicts_with = "droplet_boxes")]
    dimension: usize,
    /// The Newtonian SAOS box without and with `solver.fourth_order_viscous`, instead of
    /// the Newtonian and Oldroyd-B boxes (the option is refused with a polymer).
    #[arg(long, conflicts_with = "droplet_boxes")]
    fourth_order_viscous: bool,
    /// Instead: one CSF drop in boxes 2× and 8× its diameter (cost must not follow the box).
    #[arg(long)]
    droplet_boxes: bool,
    /// Output folder (default: reports/bench).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Regenerate the report of the output folder's parent afterwards.
    #[arg(long)]
    report: bool,
    /// No progress lines.
    #[arg(long)]
    quiet: bool,
}

impl BenchArgs {
    /// The default bench (every flag at its default), writing into `out`.
    pub fn into_folder(out: PathBuf, quiet: bool) -> Self {
        let mut b = <Self as clap::Parser>::parse_from(["bench"]);
        b.out = Some(out);
        b.quiet = quiet;
        b
    }
}

fn refuse(flag: &str, reason: impl std::fmt::Display) -> CliError {
    CliError::Refused(format!("{flag}: {reason}"))
}

/// `rheo bench`.
pub fn run(a: &BenchArgs) -> Outcome {
    // Beyond these a bench would run for hours: 10⁶ timed steps, or a warm-up of two refresh
    // periods of more than 10³ steps each.
    for (flag, n, most) in [
        ("--steps", a.steps, 1_000_000),
        ("--preconditioner-refresh", a.preconditioner_refresh, 1_000),
    ] {
        if !(1..=most).contains(&n) {
            return Err(refuse(flag, format!("must lie in 1..={most} (got {n})")));
        }
    }
    if let Some(&t) = a.threads.iter().find(|&&t| t == 0 || t > 1024) {
        return Err(refuse(
            "--threads",
            format!("each count must lie in 1..=1024 (got {t})"),
        ));
    }
    if a.threads.is_empty() {
        return Err(refuse("--threads", "needs at least one count"));
    }
    let precond: Preconditioner =
        serde_json::from_value(serde_json::Value::String(a.preconditioner.clone()))
            .map_err(|e| refuse("--preconditioner", e))?;
    // Every scene is built and validated before anything is timed or written.
    let scenes: Vec<(String, Option<crate::config::SaosExperiment>, f64)> = if a.droplet_boxes {
        for scale in [2.0, 8.0] {
            bench::droplet_experiment(scale).map_err(|e| refuse("--droplet-boxes", e))?;
        }
        vec![("drop".into(), None, 2.0), ("drop".into(), None, 8.0)]
    } else {
        let mut v = Vec::new();
        if !(2..=3).contains(&a.dimension) {
            return Err(refuse(
                "--dimension",
                format!("must be 2 or 3 (got {})", a.dimension),
            ));
        }
        for &p in &a.particles {
            let n = (p as f64).powf(1.0 / a.dimension as f64).round() as usize;
            // The Newtonian box, and the same box with the Oldroyd-B polymer beside it.
            // (polymer, fourth-order viscous) of each box.
            let boxes: &[(bool, bool)] = if a.fourth_order_viscous {
                &[(false, false), (false, true)]
            } else {
                &[(false, false), (true, false)]
            };
            for &(polymer, fourth) in boxes {
                let shape = vec![n.to_string(); a.dimension].join("×");
                let source = format!("--particles {p} (a {shape} box)");
                let e = bench::saos_experiment(
                    n,
                    a.dimension,
                    (precond, a.preconditioner_refresh),
                    polymer,
                    fourth,
                    &source,
                )
                .map_err(|e| refuse("--particles", e))?;
                v.push((source, Some(e), 0.0));
            }
        }
        v
    };
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("reports").join("bench"));
    crate::output::store::refuse_input_folder(&dir)?;
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::Failed(anyhow::anyhow!("creating {}: {e}", dir.display())))?;
    if !a.droplet_boxes {
        say!(
            "PPE preconditioner: {precond:?} rebuilt every {} steps, tolerance 1e-8\n",
            a.preconditioner_refresh
        );
    }
    say!("| scene | particles | threads | µs/particle-step | neighbours | PPE assembly | PPE solve | viscous predictor | rest | PPE iterations | viscous iterations | preconditioner | speed-up |");
    say!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|");
    let mut cases: Vec<(BenchCase, f64)> = Vec::new();
    for (label, exp, scale) in &scenes {
        let mut base = None;
        for &t in &a.threads {
            if !a.quiet {
                esay!("bench: {label} on {t} threads");
            }
            let c = match exp {
                Some(e) => bench::measure_saos(e, t, a.steps),
                None => bench::measure_droplet(*scale, t, a.steps),
            }
            .map_err(CliError::Failed)?;
            let b = *base.get_or_insert(us(&c, c.wall_s));
            let row = case_row(&c, b);
            let cell = |k: &str| {
                row.iter()
                    .find(|(n, _)| n == k)
                    .map_or(String::new(), |(_, v)| match v {
                        rheo_analysis::table::Value::F64(x) => format!("{x:.3}"),
                        other => format!("{other:?}"),
                    })
            };
            say!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}× |",
                c.scene,
                c.particles,
                t,
                cell("us_per_particle_step"),
                cell("neighbours_us"),
                cell("ppe_assembly_us"),
                cell("ppe_solve_us"),
                cell("predictor_us"),
                cell("rest_us"),
                cell("ppe_iterations"),
                cell("viscous_iterations"),
                c.preconditioner,
                cell("speed_up")
            );
            cases.push((c, b));
        }
    }
    let config = serde_json::json!({
        "particles": a.particles, "threads": a.threads, "steps": a.steps,
        "preconditioner": a.preconditioner, "preconditioner_refresh": a.preconditioner_refresh,
        "droplet_boxes": a.droplet_boxes, "fourth_order_viscous": a.fourth_order_viscous,
        "warm_up_steps_at_least": bench::WARM_UP
    });
    crate::output::bench::write(&dir, config, &cases)?;
    say!("results in {}", dir.display());
    report_parent(a.report, &dir)?;
    Ok(Finished { as_expected: true })
}
