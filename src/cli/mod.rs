//! The command line: parse arguments, run, print, write files, and turn what happened into the
//! exit code. Nothing here measures anything; protocols and studies do.

mod bench;
mod experiment;
mod maps;
mod print;
mod progress;
mod studies;
mod validate;

use crate::config::ConfigError;
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

pub use crate::studies::map::Shard;

/// The exit codes (README, "Exit codes").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exit {
    /// Every result is what its file says it should be.
    Ok = 0,
    /// A check failed, a run stopped unexpectedly, or an expected outcome was not met.
    NotAsExpected = 1,
    /// The input was refused (experiment file, flags, resume folder); nothing ran.
    Refused = 2,
    /// A run could not be carried out or its results written (files, the report).
    Failed = 3,
    /// `rheo validate` refused to write results that would not name a clean commit.
    Unclean = 4,
    /// Interrupted (Ctrl-C) after writing what had finished.
    Interrupted = 130,
}

/// Why a command did not finish.
#[derive(Debug)]
pub enum CliError {
    /// The input was refused.
    Refused(String),
    /// Running or writing failed.
    Failed(anyhow::Error),
    /// The provenance of the results could not be clean.
    Unclean(String),
}

impl From<ConfigError> for CliError {
    fn from(e: ConfigError) -> Self {
        Self::Refused(e.to_string())
    }
}

impl From<anyhow::Error> for CliError {
    fn from(e: anyhow::Error) -> Self {
        // A resume into another experiment's folder is a refusal of the input, like a bad file.
        if e.downcast_ref::<crate::output::store::ResumeMismatch>()
            .is_some()
            || e.downcast_ref::<crate::output::store::ResumeRefused>()
                .is_some()
            || e.downcast_ref::<crate::output::store::OutRefused>()
                .is_some()
            || e.downcast_ref::<ConfigError>().is_some()
        {
            Self::Refused(format!("{e:#}"))
        } else {
            Self::Failed(e)
        }
    }
}

/// What a command that finished came to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Finished {
    /// Every result is what its file says it should be.
    pub as_expected: bool,
}

type Outcome = Result<Finished, CliError>;

#[derive(Parser)]
#[command(
    name = "rheo",
    version = crate::provenance::VERSION,
    long_version = LONG_VERSION.as_str(),
    about = "A numerical rheometer: ISPH fluids through SAOS and droplet protocols"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

static LONG_VERSION: std::sync::LazyLock<String> =
    std::sync::LazyLock::new(|| crate::provenance::Provenance::build().describe());

/// What every long-running command takes.
#[derive(clap::Args, Clone, Debug, Default)]
struct Common {
    /// Output folder (default: the file's output.folder, else reports/<name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
    /// Regenerate the report (index.md, index.html) of the results folder's parent afterwards.
    #[arg(long)]
    report: bool,
    /// Worker threads (default: the file's `threads`, else all cores).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1024))]
    threads: Option<u16>,
}

/// A command that runs an experiment or study file.
#[derive(clap::Args, Clone, Debug)]
struct RunArgs {
    /// Experiment file (JSON).
    file: PathBuf,
    #[command(flatten)]
    common: Common,
    /// Keep the runs already finished in the output folder and run only the rest.
    #[arg(long)]
    resume: bool,
    /// Set by `rheo validate`, not a flag: the folder is validate's own, named after the file.
    #[arg(skip)]
    replace: bool,
}

#[derive(Subcommand, Clone, Debug)]
enum Command {
    /// Run a SAOS frequency sweep from an experiment file.
    Sweep {
        #[command(flatten)]
        run: RunArgs,
        /// Kept for scripts: the exit code always follows the checks (1 when one fails).
        #[arg(long)]
        check: bool,
    },
    /// Static droplet(s): settle, measure the Laplace pressure and σ = Δp·R.
    Droplet(RunArgs),
    /// Oscillating droplet: ring mode 2, fit the period and damping, σ from Rayleigh.
    Oscillate(RunArgs),
    /// Taylor–Green vortex: max|u| and L1 errors against the exact decaying vortex, with cost.
    TaylorGreen(RunArgs),
    /// Planar film: σ of pair forces from the pressure-tensor anisotropy across a settled slab.
    Film(RunArgs),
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
        shard: Option<Shard>,
    },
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
        /// Nothing to hide: merging prints one line (kept so every command takes it).
        #[arg(long)]
        quiet: bool,
    },
    /// Find PIF parameters that reach a target (μ_eff, σ) from an assembled map, and confirm.
    Tune {
        #[command(flatten)]
        run: RunArgs,
        /// The assembled map folder (default: the tuning file's `map`, relative to the file).
        #[arg(long)]
        map: Option<PathBuf>,
    },
    /// Benchmark the ISPH step: µs per particle-step of the 2D SAOS box, split by part.
    Bench(bench::BenchArgs),
    /// Run every bundled experiment into reports/ and write the validation report.
    Validate {
        /// Write even when the build or the checkout is not a clean commit (the report says so).
        #[arg(long)]
        allow_dirty: bool,
        /// Folder of the report (default: reports).
        #[arg(long, default_value = "reports")]
        out: PathBuf,
        /// No progress bars.
        #[arg(long)]
        quiet: bool,
        /// Worker threads of every run (default: all cores).
        #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1024))]
        threads: Option<u16>,
    },
    /// Gather every results folder under a path into index.md and a self-contained index.html.
    Report {
        /// Folder holding results folders (default: reports).
        #[arg(default_value = "reports")]
        root: PathBuf,
    },
}

/// Raised by Ctrl-C: runs stop between steps, what finished is written.
pub static INTERRUPT: AtomicBool = AtomicBool::new(false);

fn install_interrupt() {
    // A second Ctrl-C ends the process at once.
    let _ = ctrlc::set_handler(|| {
        if INTERRUPT.swap(true, Ordering::SeqCst) {
            std::process::exit(Exit::Interrupted as i32);
        }
        esay!("interrupted: stopping the runs and writing what has finished (Ctrl-C again to quit at once)");
    });
}

/// Write the report of `root` and say where it went.
fn report(root: &Path) -> Result<(), CliError> {
    if !root.is_dir() {
        return Err(CliError::Refused(format!(
            "rheo report: {} is not a folder (name the folder that holds the results folders)",
            root.display()
        )));
    }
    let w = crate::report::write(root).map_err(|e| {
        if e.downcast_ref::<crate::report::NothingToReport>().is_some() {
            CliError::Refused(format!("rheo report: {e}"))
        } else {
            CliError::Failed(e)
        }
    })?;
    for s in &w.skipped {
        esay!("warning: left out of the report: {s}");
    }
    say!(
        "report of {} results folders ({} checks not as expected): {} and {}",
        w.entries,
        w.failed_checks,
        w.markdown.display(),
        w.html.display()
    );
    Ok(())
}

/// `--report`: regenerate the report of the folder holding `dir`.
fn report_parent(wanted: bool, dir: &Path) -> Result<(), CliError> {
    if !wanted {
        return Ok(());
    }
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty());
    report(parent.unwrap_or(Path::new(".")))
}

fn threads(t: Option<u16>) -> Option<usize> {
    t.map(usize::from)
}

/// Run one command.
fn dispatch(command: &Command) -> Outcome {
    match command {
        Command::Sweep { run, .. } => experiment::run(crate::experiment::Protocol::Saos, run),
        Command::Droplet(run) => experiment::run(crate::experiment::Protocol::StaticDroplet, run),
        Command::Oscillate(run) => {
            experiment::run(crate::experiment::Protocol::OscillatingDroplet, run)
        }
        Command::TaylorGreen(run) => experiment::run(crate::experiment::Protocol::TaylorGreen, run),
        Command::Film(run) => experiment::run(crate::experiment::Protocol::Film, run),
        Command::Converge(run) => studies::converge(run),
        Command::Stability(run) => studies::stability(run),
        Command::Map { run, shard } => maps::map(run, *shard),
        Command::Merge {
            out,
            shards,
            report,
            ..
        } => maps::merge(out, shards, *report),
        Command::Tune { run, map } => maps::tune(run, map.as_deref()),
        Command::Bench(b) => bench::run(b),
        Command::Validate {
            allow_dirty,
            out,
            quiet,
            threads,
        } => validate::run(*allow_dirty, out, *quiet, *threads),
        Command::Report { root } => report(root).map(|_| Finished { as_expected: true }),
    }
}

/// The exit code of a command's outcome.
fn exit_of(o: &Outcome) -> Exit {
    if INTERRUPT.load(Ordering::SeqCst) {
        return Exit::Interrupted;
    }
    match o {
        Ok(Finished { as_expected: true }) => Exit::Ok,
        Ok(Finished { as_expected: false }) => Exit::NotAsExpected,
        Err(CliError::Refused(_)) => Exit::Refused,
        Err(CliError::Failed(_)) => Exit::Failed,
        Err(CliError::Unclean(_)) => Exit::Unclean,
    }
}

/// Parse the command line, run it, and return its exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    install_interrupt();
    let outcome = dispatch(&cli.command);
    match &outcome {
        Err(CliError::Refused(m)) => esay!("refused: {m}"),
        Err(CliError::Failed(e)) => esay!("error: {e:#}"),
        Err(CliError::Unclean(m)) => esay!("refused to write the validation report: {m}"),
        Ok(_) => {}
    }
    let code = exit_of(&outcome);
    if code == Exit::Interrupted {
        esay!("interrupted: what finished is on disk; rerun with --resume to complete it");
    }
    ExitCode::from(code as u8)
}
