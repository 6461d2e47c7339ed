//! The command-line front end: each subcommand is one file.

pub mod bench;
pub mod converge;
pub mod droplet;
pub mod map;
pub mod oscillate;
pub mod stability;
pub mod sweep;
pub mod taylor_green;
pub mod tune;
pub mod validate;

use crate::config::OutputConfig;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::mpsc;

/// Where results go: `--out`, else the file's `output.folder`, else `reports/<name>`.
pub fn results_folder(name: &str, output: &OutputConfig, out: Option<&Path>) -> PathBuf {
    match (out, &output.folder) {
        (Some(o), _) => o.to_path_buf(),
        (None, Some(f)) => PathBuf::from(f),
        (None, None) => PathBuf::from("reports").join(name),
    }
}

/// A rayon pool of `threads` workers (None: all cores).
pub fn pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| anyhow::anyhow!("starting the thread pool: {e}"))
}

/// Run `work` on every item on a pool of `threads` workers (0 = all cores) and hand each result
/// to `done` on the calling thread as it finishes. All file writing belongs in `done`, off the
/// pool, so that a library's own parallelism never waits on work queued behind a lock.
pub fn run_parallel<T: Sync, R: Send>(
    threads: Option<usize>,
    items: &[T],
    work: impl Fn(&T) -> R + Sync,
    mut done: impl FnMut(R),
) -> anyhow::Result<()> {
    let pool = pool(threads)?;
    let (tx, rx) = mpsc::channel::<R>();
    std::thread::scope(|scope| {
        let (pool, work) = (&pool, &work);
        scope.spawn(move || {
            pool.install(|| {
                items.par_iter().for_each_with(tx, |tx, item| {
                    let _ = tx.send(work(item));
                });
            })
        });
        for r in rx {
            done(r);
        }
    });
    Ok(())
}
