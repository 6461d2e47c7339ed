//! `rheo`: run rheometry experiments on ISPH fluids.

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "rheo",
    version,
    about = "A numerical rheometer: ISPH fluids through SAOS and droplet protocols"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// What every protocol command takes.
#[derive(clap::Args)]
struct RunArgs {
    /// Experiment file (JSON).
    file: PathBuf,
    /// Output folder (default: the file's output.folder, else reports/<name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Regenerate the report (index.md, index.html) of the results folder's parent afterwards.
    #[arg(long)]
    report: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Run a SAOS frequency sweep from an experiment file.
    Sweep {
        #[command(flatten)]
        run: RunArgs,
        /// Exit with code 1 when a self-check against theory fails.
        #[arg(long)]
        check: bool,
        /// No progress bars.
        #[arg(long)]
        quiet: bool,
    },
    /// Static droplet(s): settle, measure the Laplace pressure and σ = Δp·R.
    Droplet(RunArgs),
    /// Oscillating droplet: ring mode 2, fit the period and damping, σ from Rayleigh.
    Oscillate(RunArgs),
    /// Benchmark the ISPH step of the 2D SAOS box: µs per particle-step, split by part.
    Bench {
        /// Particle counts to run (per box, square lattices).
        #[arg(long, value_delimiter = ',', default_values_t = vec![2500usize, 10000, 40000])]
        particles: Vec<usize>,
        /// Thread counts to run.
        #[arg(long, value_delimiter = ',', default_values_t = vec![1usize, 2])]
        threads: Vec<usize>,
        /// Steps timed per case (after warm-up).
        #[arg(long, default_value_t = 20)]
        steps: usize,
        /// PPE preconditioner: ic0, ict or jacobi.
        #[arg(long, default_value = "ict")]
        preconditioner: String,
        /// Rebuild the PPE factorisation every this many steps.
        #[arg(long, default_value_t = 10)]
        preconditioner_refresh: usize,
        /// Instead: one CSF drop in boxes 2× and 8× its diameter (cost must not follow the box).
        #[arg(long)]
        droplet_boxes: bool,
    },
    /// Convergence study: one case at a ladder of resolutions and solver settings.
    Converge(RunArgs),
    /// Stability study: a set of hard cases, each stable or stopped with a diagnostic.
    Stability(RunArgs),
    /// PIF-parameter map: the protocols at every grid point, heat maps, contours, Jacobian.
    Map {
        #[command(flatten)]
        run: RunArgs,
        /// Run only the K-th of N slices of the grid (points with index ≡ K−1 mod N).
        #[arg(long)]
        shard: Option<rheo::cli::map::Shard>,
        /// Keep the points already in the output folder and run only the rest.
        #[arg(long)]
        resume: bool,
    },
    /// Find PIF parameters that reach a target (μ_eff, σ) from an assembled map, and confirm.
    Tune(RunArgs),
    /// Combine `rheo map --shard` folders into one map (table, plots, summary).
    Merge {
        /// Output folder of the combined map.
        #[arg(long)]
        out: PathBuf,
        /// The shard folders.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Regenerate the report of the output folder's parent afterwards.
        #[arg(long)]
        report: bool,
    },
    /// Run every bundled experiment (sweep, droplets, Taylor–Green, convergence, stability,
    /// PIF map) into reports/ and write the validation report.
    Validate,
    /// Gather every results folder under a path into index.md and a self-contained index.html.
    Report {
        /// Folder holding results folders (default: reports).
        #[arg(default_value = "reports")]
        root: PathBuf,
    },
    /// Taylor–Green vortex: max|u| and L1 errors against the exact decaying vortex, with cost.
    TaylorGreen(RunArgs),
}

/// Write the report of `root` and say where it went.
fn report(root: &Path) -> anyhow::Result<()> {
    let w = rheo::report::write(root)?;
    println!(
        "report of {} results folders ({} failed checks): {} and {}",
        w.entries,
        w.failed_checks,
        w.markdown.display(),
        w.html.display()
    );
    Ok(())
}

/// `--report`: regenerate the report of the folder holding `dir`.
fn after(wanted: bool, dir: &Path) -> anyhow::Result<()> {
    if !wanted {
        return Ok(());
    }
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty());
    report(parent.unwrap_or(Path::new(".")))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Sweep { run, check, quiet } => {
            rheo::cli::sweep::run(&run.file, run.out.as_deref(), quiet).and_then(|o| {
                rheo::cli::sweep::print(&run.file.display().to_string(), &o);
                after(run.report, &o.dir)?;
                Ok(!check || o.rows.iter().all(|r| r.pass))
            })
        }
        Command::Droplet(run) => {
            rheo::cli::droplet::run(&run.file, run.out.as_deref()).and_then(|o| {
                rheo::cli::droplet::print(&o);
                after(run.report, &o.dir)?;
                Ok(o.runs.iter().all(|r| r.failure.is_none()))
            })
        }
        Command::Oscillate(run) => rheo::cli::oscillate::run(&run.file, run.out.as_deref())
            .and_then(|o| {
                rheo::cli::oscillate::print(&o);
                after(run.report, &o.dir)?;
                Ok(o.run.failure.is_none())
            }),
        Command::Bench {
            particles: _,
            threads,
            steps,
            preconditioner: _,
            preconditioner_refresh: _,
            droplet_boxes: true,
        } => rheo::cli::bench::droplet_boxes(threads[0], steps).map(|_| true),
        Command::Bench {
            particles,
            threads,
            steps,
            preconditioner,
            preconditioner_refresh,
            droplet_boxes: false,
        } => serde_json::from_value(serde_json::Value::String(preconditioner))
            .map_err(|e| anyhow::anyhow!("--preconditioner: {e}"))
            .and_then(|p| {
                rheo::cli::bench::run(&particles, &threads, steps, p, preconditioner_refresh)
            })
            .map(|_| true),
        Command::Converge(run) => {
            rheo::cli::converge::run(&run.file, run.out.as_deref()).and_then(|o| {
                rheo::cli::converge::print(&o);
                after(run.report, &o.dir)?;
                Ok(o.points.iter().all(|p| p.failure.is_none()))
            })
        }
        Command::Stability(run) => rheo::cli::stability::run(&run.file, run.out.as_deref())
            .and_then(|o| {
                rheo::cli::stability::print(&o);
                after(run.report, &o.dir)?;
                Ok(true)
            }),
        Command::TaylorGreen(run) => rheo::cli::taylor_green::run(&run.file, run.out.as_deref())
            .and_then(|o| {
                rheo::cli::taylor_green::print(&o);
                after(run.report, &o.dir)?;
                Ok(o.run.failure.is_none())
            }),
        Command::Map { run, shard, resume } => {
            rheo::cli::map::run(&run.file, run.out.as_deref(), shard, resume).and_then(|o| {
                rheo::cli::map::print(&o);
                if o.assembled.is_some() {
                    after(run.report, &o.dir)?;
                }
                Ok(true)
            })
        }
        Command::Tune(run) => rheo::cli::tune::run(&run.file, run.out.as_deref()).and_then(|o| {
            rheo::cli::tune::print(&o);
            after(run.report, &o.dir)?;
            Ok(o.outside.is_none() && o.steps.last().is_some_and(|s| s.diagnostic.is_none()))
        }),
        Command::Merge {
            out,
            shards,
            report,
        } => rheo::cli::map::merge(&out, &shards).and_then(|a| {
            println!(
                "merged {} shards into {}: {} rows; {}",
                shards.len(),
                out.display(),
                a.rows.len(),
                a.finding
            );
            after(report, &out)?;
            Ok(true)
        }),
        Command::Validate => rheo::cli::validate::run().and_then(|ok| {
            report(Path::new("reports"))?;
            Ok(ok)
        }),
        Command::Report { root } => report(&root).map(|_| true),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
