//! `rheo`: run rheometry experiments on ISPH fluids.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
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

#[derive(Subcommand)]
enum Command {
    /// Run a SAOS frequency sweep from an experiment file.
    Sweep {
        /// Experiment file (JSON).
        file: PathBuf,
        /// Output folder (default: the file's output.folder, else reports/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Exit with code 1 when a self-check against theory fails.
        #[arg(long)]
        check: bool,
        /// No progress bars.
        #[arg(long)]
        quiet: bool,
    },
    /// Static droplet(s): settle, measure the Laplace pressure and σ = Δp·R.
    Droplet {
        /// Experiment file (JSON).
        file: PathBuf,
        /// Output folder (default: the file's output.folder, else reports/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Oscillating droplet: ring mode 2, fit the period and damping, σ from Rayleigh.
    Oscillate {
        /// Experiment file (JSON).
        file: PathBuf,
        /// Output folder (default: the file's output.folder, else reports/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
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
    Converge {
        /// Study file (JSON), e.g. experiments/convergence.json.
        file: PathBuf,
        /// Output folder (default: the file's output.folder, else reports/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Stability study: a set of hard cases, each stable or stopped with a diagnostic.
    Stability {
        /// Study file (JSON), e.g. experiments/stability.json.
        file: PathBuf,
        /// Output folder (default: the file's output.folder, else reports/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Gather every results folder under a path into index.md and a self-contained index.html.
    Report {
        /// Folder holding results folders (default: reports).
        #[arg(default_value = "reports")]
        root: PathBuf,
    },
    /// Taylor–Green vortex: max|u| and L1 errors against the exact decaying vortex, with cost.
    TaylorGreen {
        /// Experiment file (JSON), e.g. experiments/taylor_green.json.
        file: PathBuf,
        /// Output folder (default: the file's output.folder, else reports/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Sweep {
            file,
            out,
            check,
            quiet,
        } => rheo::cli::sweep::run(&file, out.as_deref(), quiet).map(|o| {
            rheo::cli::sweep::print(&file.display().to_string(), &o);
            !check || o.rows.iter().all(|r| r.pass)
        }),
        Command::Droplet { file, out } => rheo::cli::droplet::run(&file, out.as_deref()).map(|o| {
            rheo::cli::droplet::print(&o);
            o.runs.iter().all(|r| r.failure.is_none())
        }),
        Command::Oscillate { file, out } => {
            rheo::cli::oscillate::run(&file, out.as_deref()).map(|o| {
                rheo::cli::oscillate::print(&o);
                o.run.failure.is_none()
            })
        }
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
        Command::Converge { file, out } => {
            rheo::cli::converge::run(&file, out.as_deref()).map(|o| {
                rheo::cli::converge::print(&o);
                o.points.iter().all(|p| p.failure.is_none())
            })
        }
        Command::Stability { file, out } => {
            rheo::cli::stability::run(&file, out.as_deref()).map(|o| {
                rheo::cli::stability::print(&o);
                true
            })
        }
        Command::Report { root } => rheo::report::write(&root).map(|w| {
            println!(
                "report of {} results folders ({} failed checks): {} and {}",
                w.entries,
                w.failed_checks,
                w.markdown.display(),
                w.html.display()
            );
            true
        }),
        Command::TaylorGreen { file, out } => rheo::cli::taylor_green::run(&file, out.as_deref())
            .map(|o| {
                rheo::cli::taylor_green::print(&o);
                o.run.failure.is_none()
            }),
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
