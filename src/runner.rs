//! Runs the units of a piece of work (an experiment's frequencies or radii, a study's runs, a
//! map's points) on a thread pool, hands each record to the caller as it finishes, keeps
//! finished records in a store so an interrupted run resumes, and stops starting new units
//! once the interrupt flag is raised.

use crate::engine::driver::INTERRUPTED;
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

/// A record the runner can keep: serialisable, and able to say whether an interrupt stopped it
/// (such a record is not kept, so a resumed run does it again).
pub trait Record: Serialize + DeserializeOwned + Send {
    /// The diagnostic of a run that stopped early, if it did.
    fn failure(&self) -> Option<&str>;

    /// Whether the interrupt flag stopped it.
    fn interrupted(&self) -> bool {
        self.failure() == Some(INTERRUPTED)
    }
}

impl Record for crate::experiment::UnitRun {
    fn failure(&self) -> Option<&str> {
        crate::experiment::UnitRun::failure(self)
    }
}

/// Where finished records are kept, by key (a folder of files, in `output::store`).
pub trait RecordStore: Sync {
    /// The bytes kept under `key`, if any.
    fn load(&self, key: &str) -> Option<Vec<u8>>;
    /// Keep `bytes` under `key`, replacing what was there in one step.
    fn save(&self, key: &str, bytes: &[u8]) -> Result<(), String>;
}

/// How to run a set of units.
#[derive(Clone, Copy, Default)]
pub struct Plan<'a> {
    /// Worker threads (None: all cores).
    pub threads: Option<usize>,
    /// Run units side by side (true), or one after another with every thread each (false, so
    /// that each unit's wall time is what a user would pay for it alone).
    pub concurrent: bool,
    /// Where finished records are kept.
    pub store: Option<&'a dyn RecordStore>,
    /// Take the records already in the store instead of running their units again.
    pub resume: bool,
    /// Raised to stop: units not yet started are skipped, running ones stop between steps.
    pub interrupt: Option<&'a AtomicBool>,
}

/// A rayon pool of `threads` workers (None: all cores).
pub fn pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| anyhow::anyhow!("starting the thread pool: {e}"))
}

/// Run `work` on every item; `done(index, record, kept)` sees each record on the calling
/// thread as it finishes (kept: taken from the store). Returns the records in item order;
/// None for items an interrupt skipped or cut short. Errors only when the store cannot keep
/// a record.
pub fn run_units<T: Sync, R: Record>(
    plan: &Plan<'_>,
    items: &[T],
    key: impl Fn(&T) -> String + Sync,
    work: impl Fn(&T) -> R + Sync,
    mut done: impl FnMut(usize, &R, bool),
) -> anyhow::Result<Vec<Option<R>>> {
    let mut out: Vec<Option<R>> = items.iter().map(|_| None).collect();
    let mut todo = Vec::new();
    for (k, item) in items.iter().enumerate() {
        let kept = plan
            .resume
            .then(|| plan.store.and_then(|s| s.load(&key(item))))
            .flatten()
            .and_then(|bytes| rmp_serde::from_slice::<R>(&bytes).ok());
        match kept {
            Some(r) => {
                done(k, &r, true);
                out[k] = Some(r);
            }
            None => todo.push(k),
        }
    }
    let pool = pool(plan.threads)?;
    let stopped = || plan.interrupt.is_some_and(|f| f.load(Ordering::Relaxed));
    let (tx, rx) = mpsc::channel::<(usize, R)>();
    let mut save_error = None;
    std::thread::scope(|scope| {
        let (pool, work, todo, stopped) = (&pool, &work, &todo, &stopped);
        scope.spawn(move || {
            pool.install(|| {
                let one = |tx: &mpsc::Sender<(usize, R)>, &k: &usize| {
                    if !stopped() {
                        let _ = tx.send((k, work(&items[k])));
                    }
                };
                if plan.concurrent {
                    todo.par_iter().for_each_with(tx, |tx, k| one(tx, k));
                } else {
                    todo.iter().for_each(|k| one(&tx, k));
                }
            })
        });
        for (k, r) in rx {
            // A unit an interrupt cut short is neither kept nor reported: it runs again.
            if r.interrupted() {
                continue;
            }
            if let Some(store) = plan.store {
                let saved = rmp_serde::to_vec_named(&r)
                    .map_err(|e| e.to_string())
                    .and_then(|b| store.save(&key(&items[k]), &b));
                if let Err(e) = saved {
                    save_error.get_or_insert(e);
                }
            }
            done(k, &r, false);
            out[k] = Some(r);
        }
    });
    match save_error {
        Some(e) => Err(anyhow::anyhow!("keeping a finished run: {e}")),
        None => Ok(out),
    }
}
