//! `rheo sweep | droplet | oscillate | taylor-green`: load the experiment, run its units in
//! parallel (kept as they finish, so `--resume` continues an interrupted run), write each
//! unit's files and the tables as they finish, then the plots and the summary.

use super::progress::Bars;
use super::{print, report_parent, threads, CliError, Finished, RunArgs, INTERRUPT};
use crate::experiment::{Experiment, Protocol, UnitRun};
use crate::output::store::{FolderStore, Reuse, RunIdentity};
use crate::output::{self, vtk::VtkSnapshots};
use crate::protocols::SnapshotFactory;
use crate::runner::{run_units, Plan};
use std::path::{Path, PathBuf};

/// Where results go: `--out`, else the file's `output.folder`, else `reports/<name>`.
pub fn results_folder(name: &str, folder: Option<&str>, out: Option<&Path>) -> PathBuf {
    let dir = match (out, folder) {
        (Some(o), _) => o.to_path_buf(),
        (None, Some(f)) => PathBuf::from(f),
        (None, None) => PathBuf::from("reports").join(name),
    };
    // `a/./` names `a`, but creating it literally fails on the trailing `.` (exit 3 had
    // followed for a folder that could be made).
    let tidy: PathBuf = dir
        .components()
        .filter(|c| !matches!(c, std::path::Component::CurDir))
        .collect();
    if tidy.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        tidy
    }
}

/// A command's results folder, made ready: its record store (`--resume` checked against what
/// wrote the folder) and its progress bars.
pub struct Setup {
    /// The results folder.
    pub dir: PathBuf,
    /// Its record store.
    pub store: FolderStore,
    /// Progress bars.
    pub bars: Bars,
    resume: bool,
}

impl Setup {
    /// Prepare `dir` for `command` on `config` with the flags of `args`.
    pub fn new(
        dir: PathBuf,
        command: &str,
        config: serde_json::Value,
        args: &RunArgs,
    ) -> Result<Self, CliError> {
        let reuse = match (args.resume, args.replace) {
            (true, _) => Reuse::Resume,
            (false, true) => Reuse::Replace,
            (false, false) => Reuse::Fresh,
        };
        let store = output::store::open(&dir, &RunIdentity::new(command, config), reuse)?;
        Ok(Self {
            dir,
            store,
            bars: Bars::new(args.common.quiet),
            resume: args.resume,
        })
    }

    /// The run plan on `threads` threads, keeping records in this folder.
    pub fn plan(&self, threads: Option<usize>) -> Plan<'_> {
        Plan {
            threads,
            concurrent: true,
            store: Some(&self.store),
            resume: self.resume,
            interrupt: Some(&INTERRUPT),
        }
    }
}

/// Run `exp` (read from `file`) into `dir` and write everything; returns the outcome.
pub fn execute(
    exp: &Experiment,
    file: &Path,
    dir: &Path,
    args: &RunArgs,
) -> Result<crate::experiment::Outcome, CliError> {
    let setup = Setup::new(
        dir.to_path_buf(),
        exp.protocol().command(),
        exp.config(),
        args,
    )?;
    let snapshots = exp.output().snapshot_every.map(|every| VtkSnapshots {
        folder: dir.join("snapshots"),
        every,
    });
    let bars = &setup.bars;
    let ctx = bars.context(snapshots.as_ref().map(|s| s as &dyn SnapshotFactory));
    let plan = setup.plan(exp.threads());
    let units = exp.units();
    let mut finished: Vec<UnitRun> = Vec::new();
    let mut write_error: Option<anyhow::Error> = None;
    run_units(
        &plan,
        &units,
        |u| u.key.clone(),
        |u| exp.run_unit(u, &ctx),
        |k, run, kept| {
            bars.finish(
                &units[k].label,
                match (kept, run.failure()) {
                    (true, _) => "kept",
                    (false, None) => "done",
                    (false, Some(_)) => "FAILED",
                },
            );
            finished.push(run.clone());
            // The unit's files, and the tables rewritten, so a kill keeps what has finished.
            let written = output::experiment::write_unit(exp, run, dir).and_then(|_| {
                output::experiment::write_tables(exp, &exp.conclude(finished.clone()), dir)
            });
            if let Err(e) = written {
                write_error.get_or_insert(e);
            }
        },
    )?;
    if let Some(e) = write_error {
        return Err(CliError::Failed(e.context("writing results")));
    }
    let outcome = exp.conclude(finished);
    if finished_nothing(&outcome) {
        return Ok(outcome);
    }
    output::experiment::write_tables(exp, &outcome, dir)?;
    output::experiment::write_plots(exp, &outcome, dir)?;
    let summary = output::experiment::summary(exp, &file.display().to_string(), &outcome);
    output::summary::write(dir, &summary)?;
    Ok(outcome)
}

/// An interrupt before any unit finished leaves nothing to summarise.
fn finished_nothing(o: &crate::experiment::Outcome) -> bool {
    o.costs().is_empty() || o.failure().as_deref() == Some(crate::engine::driver::INTERRUPTED)
}

/// Load and run the experiment file of `args` with `protocol`, then print it.
pub fn run(protocol: Protocol, args: &RunArgs) -> super::Outcome {
    let exp = protocol
        .load(&args.file)?
        .with_threads(threads(args.common.threads));
    let dir = results_folder(
        exp.name(),
        exp.output().folder.as_deref(),
        args.common.out.as_deref(),
    );
    let outcome = execute(&exp, &args.file, &dir, args)?;
    print::experiment(&exp, &outcome, &dir);
    report_parent(args.common.report, &dir)?;
    Ok(Finished {
        as_expected: outcome.checks().iter().all(|c| c.verdict.is_ok()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_results_folder_is_named_without_its_dot_components() {
        let out = |p: &str| results_folder("n", None, Some(Path::new(p)));
        assert_eq!(out("/tmp/a/./"), PathBuf::from("/tmp/a"));
        assert_eq!(out("./a/./b/."), PathBuf::from("a/b"));
        assert_eq!(out("."), PathBuf::from("."));
        assert_eq!(results_folder("n", Some("x/."), None), PathBuf::from("x"));
        assert_eq!(results_folder("n", None, None), PathBuf::from("reports/n"));
    }
}
