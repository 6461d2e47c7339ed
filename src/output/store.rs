//! The record store of a results folder: one MessagePack file per finished unit (exact for
//! every f64, NaN and infinities included), and `run.json`, which says what experiment the
//! records belong to so that `--resume` continues only the experiment that wrote them.

use crate::runner::RecordStore;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// Records kept as `<folder>/<key>.msgpack`.
pub struct FolderStore {
    folder: PathBuf,
}

impl FolderStore {
    /// A store in `folder` (created).
    pub fn new(folder: &Path) -> Result<Self> {
        std::fs::create_dir_all(folder)
            .with_context(|| format!("creating {}", folder.display()))?;
        Ok(Self {
            folder: folder.to_path_buf(),
        })
    }

    fn file(&self, key: &str) -> PathBuf {
        self.folder.join(format!("{key}.msgpack"))
    }

    /// Every record kept, with its file, as raw bytes, in file-name order.
    pub fn all(&self) -> Result<Vec<(PathBuf, Vec<u8>)>> {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&self.folder)
            .with_context(|| format!("listing {}", self.folder.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "msgpack"))
            .collect();
        files.sort();
        files
            .iter()
            .map(|p| {
                let bytes = std::fs::read(p).with_context(|| format!("reading {}", p.display()))?;
                Ok((p.clone(), bytes))
            })
            .collect()
    }

    /// Forget every record (a fresh run owns its records); files of other names in the folder
    /// are not rheo's, so they stay.
    pub fn clear(&self) -> Result<()> {
        let listing = std::fs::read_dir(&self.folder)
            .with_context(|| format!("listing {}", self.folder.display()))?;
        for entry in listing.filter_map(|e| e.ok()) {
            let path = entry.path();
            let name = entry.file_name();
            let name = name.to_string_lossy();
            let record = name.ends_with(".msgpack") || name.ends_with(".msgpack.partial");
            if record && entry.file_type().is_ok_and(|t| t.is_file()) {
                std::fs::remove_file(&path)
                    .with_context(|| format!("clearing {}", path.display()))?;
            }
        }
        Ok(())
    }
}

impl RecordStore for FolderStore {
    fn load(&self, key: &str) -> Option<Vec<u8>> {
        std::fs::read(self.file(key)).ok()
    }

    fn save(&self, key: &str, bytes: &[u8]) -> Result<(), String> {
        super::write_file(&self.file(key), bytes).map_err(|e| format!("{e:#}"))
    }
}

/// What a results folder's records belong to: the command and the configuration as parsed.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunIdentity {
    /// The command (`sweep`, `droplet`, …).
    pub command: String,
    /// The configuration as parsed (defaults filled in), without the fields that do not change
    /// results (`threads`, `output`), so a resume may use other threads or folders.
    pub config: serde_json::Value,
}

impl RunIdentity {
    /// The identity of `config` run by `command`.
    pub fn new(command: &str, mut config: serde_json::Value) -> Self {
        if let Some(m) = config.as_object_mut() {
            m.remove("threads");
            m.remove("output");
        }
        Self {
            command: command.into(),
            config,
        }
    }
}

/// What the experiment files at `files` say (each parsed, without the fields that do not change
/// results), for the identity of a study or map: their text, not only the study's, decides
/// whether kept records are still this run's. A file that cannot be read is recorded as null
/// (the study's own loading has already refused it).
pub fn sources(files: &[PathBuf]) -> serde_json::Value {
    files
        .iter()
        .map(|f| {
            let mut v = crate::config::patch::read(f).unwrap_or(serde_json::Value::Null);
            if let Some(m) = v.as_object_mut() {
                m.remove("threads");
                m.remove("output");
            }
            v
        })
        .collect()
}

/// What a run may do with the records already in its results folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reuse {
    /// Clear them, unless another command or experiment name wrote them (then refused).
    Fresh,
    /// Clear them whoever wrote them: the folder is the caller's own (`rheo validate` names each
    /// experiment's folder after its file, so a file whose `name` was edited replaces its report).
    Replace,
    /// Keep them, when they are this experiment's (else refused).
    Resume,
}

/// Make `dir` the results folder of `identity`: resumed, an existing folder must belong to the
/// same experiment (else refused, nothing touched); otherwise its old records are cleared so
/// they cannot mix with the new ones. Returns the record store.
pub fn open(dir: &Path, identity: &RunIdentity, reuse: Reuse) -> Result<FolderStore> {
    let marker = dir.join("run.json");
    let runs = dir.join("runs");
    let resume = reuse == Reuse::Resume;
    refuse_input_folder(dir)?;
    refuse_other_kind(dir, "map.json", "a PIF map's")?;
    if reuse == Reuse::Fresh {
        refuse_another_experiments(&marker, identity)?;
    }
    if resume {
        if marker.exists() {
            let old: RunIdentity = read_identity(&marker)?;
            if &old != identity {
                bail!(ResumeMismatch(dir.display().to_string()));
            }
        } else {
            refuse_unowned(dir, &runs)?;
        }
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let store = FolderStore::new(&runs)?;
    if !resume {
        store.clear()?;
    }
    super::write_file(&marker, serde_json::to_string_pretty(identity)?.as_bytes())?;
    Ok(store)
}

/// Refuse `dir` as a results folder when it is a file, or holds JSON files rheo does not write
/// (experiment or study files): a run would write its tables and records among them (`output.folder`
/// naming the experiment's own folder, `--out .` in `experiments/`).
pub fn refuse_input_folder(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        bail!(OutRefused(format!(
            "{} is a file, not a folder",
            dir.display()
        )));
    }
    // A file on the way there would fail the folder's creation (exit 3) after the run began.
    if let Some(file) = dir.ancestors().skip(1).find(|a| a.is_file()) {
        bail!(OutRefused(format!(
            "{} is a file, so {} cannot be made inside it",
            file.display(),
            dir.display()
        )));
    }
    let Ok(listing) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    let mut inputs: Vec<String> = listing
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| {
            n.ends_with(".json") && !["run.json", "summary.json", "map.json"].contains(&n.as_str())
        })
        .collect();
    if inputs.is_empty() {
        return Ok(());
    }
    inputs.sort();
    bail!(OutRefused(format!(
        "{} holds input files ({}), so it is not a results folder: a run would write its tables among them; choose another folder",
        dir.display(),
        inputs.join(", ")
    )));
}

/// The identity in `marker`; one that cannot be read or parsed cannot be resumed.
pub fn read_identity<T: for<'de> serde::Deserialize<'de>>(marker: &Path) -> Result<T> {
    let text = std::fs::read_to_string(marker).map_err(|e| {
        anyhow::anyhow!(ResumeRefused(format!(
            "cannot read {}: {e}",
            marker.display()
        )))
    })?;
    serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(ResumeRefused(format!(
            "{} is not a record of what wrote the folder ({e}); rerun without --resume or choose another --out",
            marker.display()
        )))
    })
}

/// `--resume` into `dir` when records lie in `records` but nothing says what wrote them: they
/// may be another experiment's, so they are not taken.
pub fn refuse_unowned(dir: &Path, records: &Path) -> Result<()> {
    let held = std::fs::read_dir(records).is_ok_and(|d| {
        d.filter_map(|e| e.ok())
            .any(|e| e.path().extension().is_some_and(|x| x == "msgpack"))
    });
    if held {
        bail!(ResumeRefused(format!(
            "{} holds records but no file saying which experiment wrote them, so they could be another's; rerun without --resume or choose another --out",
            dir.display()
        )));
    }
    Ok(())
}

/// A fresh run into a folder whose `marker` says another command or another experiment name
/// wrote it: replacing its results is what a rerun of that experiment does, not this one.
/// (An edited file of the same name reruns into its folder; an unreadable marker is no one's.)
fn refuse_another_experiments(marker: &Path, identity: &RunIdentity) -> Result<()> {
    let Some(old) = std::fs::read_to_string(marker)
        .ok()
        .and_then(|t| serde_json::from_str::<RunIdentity>(&t).ok())
    else {
        return Ok(());
    };
    let name = |i: &RunIdentity| i.config.get("name").cloned().unwrap_or_default();
    if old.command != identity.command || name(&old) != name(identity) {
        bail!(OutRefused(format!(
            "{} holds the results of `rheo {}` on {}, which this run of `rheo {}` on {} would replace; choose another --out, or delete the folder",
            marker.parent().unwrap_or(marker).display(),
            old.command,
            name(&old),
            identity.command,
            name(identity)
        )));
    }
    Ok(())
}

/// A run into `dir` when it holds `marker`, the marker of another kind of results folder.
pub fn refuse_other_kind(dir: &Path, marker: &str, kind: &str) -> Result<()> {
    if dir.join(marker).exists() {
        bail!(OutRefused(format!(
            "{} is {kind} results folder ({marker}), not this command's; choose another --out",
            dir.display()
        )));
    }
    Ok(())
}

/// `--resume` pointed at a folder another experiment wrote.
#[derive(Debug, thiserror::Error)]
#[error("--resume: {0} holds the records of a different experiment (or another version of this one); resume only the experiment that wrote them, or choose another --out")]
pub struct ResumeMismatch(pub String);

/// `--resume` pointed at a folder whose records cannot be attributed to this experiment.
#[derive(Debug, thiserror::Error)]
#[error("--resume: {0}")]
pub struct ResumeRefused(pub String);

/// A results folder (`--out`, `output.folder`) that must not be written into.
#[derive(Debug, thiserror::Error)]
#[error("--out: {0}")]
pub struct OutRefused(pub String);

#[cfg(test)]
mod tests {
    use super::{open, Reuse, RunIdentity};

    fn named(name: &str) -> RunIdentity {
        RunIdentity::new("sweep", serde_json::json!({ "name": name }))
    }

    /// A fresh run refuses the folder another experiment name wrote; validate's own folder
    /// (`Replace`) takes the renamed experiment; a resume still wants the same experiment.
    #[test]
    fn only_the_callers_own_folder_takes_a_renamed_experiment() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("saos");
        open(&out, &named("saos"), Reuse::Fresh).unwrap();
        let Err(err) = open(&out, &named("renamed"), Reuse::Fresh) else {
            panic!("a fresh run replaced another experiment's results");
        };
        assert!(err.to_string().contains("holds the results of"), "{err}");
        assert!(open(&out, &named("renamed"), Reuse::Resume).is_err());
        open(&out, &named("renamed"), Reuse::Replace).unwrap();
        let marker = std::fs::read_to_string(out.join("run.json")).unwrap();
        assert!(marker.contains("renamed"), "{marker}");
        open(&out, &named("renamed"), Reuse::Resume).unwrap();
    }
}
