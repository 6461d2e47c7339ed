//! `rheo validate`: refuse unless the results would name a clean commit (or `--allow-dirty`),
//! then every bundled experiment through the same dispatch as the commands themselves, one
//! after another, then the report. An experiment that errors is reported and the rest go on.

use super::{dispatch, report, CliError, Command, Common, Finished, Outcome, RunArgs, INTERRUPT};
use crate::studies::validate::{refusal, BUNDLED};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

/// The command line `rheo <command> <file>` of one bundled experiment, writing into `root`.
fn command(name: &str, file: &str, root: &Path, quiet: bool, threads: Option<u16>) -> Command {
    let stem = Path::new(file)
        .file_stem()
        .map_or("run".into(), |s| s.to_string_lossy().into_owned());
    let run = RunArgs {
        file: PathBuf::from(file),
        common: Common {
            // The report folder of each experiment is named after its file.
            out: Some(root.join(&stem)),
            quiet,
            report: false,
            threads,
        },
        resume: false,
        replace: true,
    };
    match name {
        "sweep" => Command::Sweep { run, check: false },
        "droplet" => Command::Droplet(run),
        "oscillate" => Command::Oscillate(run),
        "taylor-green" => Command::TaylorGreen(run),
        "film" => Command::Film(run),
        "converge" => Command::Converge(run),
        "stability" => Command::Stability(run),
        "map" => Command::Map { run, shard: None },
        "tune" => Command::Tune {
            run,
            map: Some(root.join("pif_map")),
        },
        _ => Command::Bench(super::bench::BenchArgs::into_folder(
            root.join("bench"),
            quiet,
        )),
    }
}

/// `rheo validate [--allow-dirty] [--out ROOT]`.
pub fn run(allow_dirty: bool, root: &Path, quiet: bool, threads: Option<u16>) -> Outcome {
    if let Some(why) = refusal(Path::new(".")) {
        if !allow_dirty {
            return Err(CliError::Unclean(format!(
                "{why}. Commit (or stash) the changes and rebuild, or pass --allow-dirty to write a report marked with the build's state"
            )));
        }
        esay!("warning: {why}; writing anyway (--allow-dirty): the report says so");
    }
    let mut all = true;
    for (name, file) in BUNDLED {
        if INTERRUPT.load(Ordering::SeqCst) {
            break;
        }
        let clock = std::time::Instant::now();
        say!("== rheo {name} {file}");
        if name == "bench" && threads.is_some() {
            esay!("note: bench runs its own thread counts (1 and 2), not --threads");
        }
        match dispatch(&command(name, file, root, quiet, threads)) {
            Ok(Finished { as_expected }) => all &= as_expected,
            Err(e) => {
                all = false;
                match e {
                    CliError::Refused(m) => esay!("refused: {file}: {m}"),
                    CliError::Failed(e) => esay!("error: {file}: {e:#}"),
                    CliError::Unclean(m) => esay!("error: {file}: {m}"),
                }
            }
        }
        say!("   ({:.1} s)", clock.elapsed().as_secs_f64());
    }
    report(root)?;
    Ok(Finished { as_expected: all })
}
