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

    /// Every record kept, as raw bytes, in file-name order.
    pub fn all(&self) -> Result<Vec<Vec<u8>>> {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&self.folder)
            .with_context(|| format!("listing {}", self.folder.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "msgpack"))
            .collect();
        files.sort();
        files
            .iter()
            .map(|p| std::fs::read(p).with_context(|| format!("reading {}", p.display())))
            .collect()
    }

    /// Forget every record (a fresh run owns its folder).
    pub fn clear(&self) -> Result<()> {
        std::fs::remove_dir_all(&self.folder)
            .with_context(|| format!("clearing {}", self.folder.display()))?;
        std::fs::create_dir_all(&self.folder)
            .with_context(|| format!("creating {}", self.folder.display()))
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

/// Make `dir` the results folder of `identity`: with `resume`, an existing folder must belong
/// to the same experiment (else refused, nothing touched); without it, its old records are
/// cleared so they cannot mix with the new ones. Returns the record store.
pub fn open(dir: &Path, identity: &RunIdentity, resume: bool) -> Result<FolderStore> {
    let marker = dir.join("run.json");
    if resume && marker.exists() {
        let text = std::fs::read_to_string(&marker)
            .with_context(|| format!("reading {}", marker.display()))?;
        let old: RunIdentity =
            serde_json::from_str(&text).with_context(|| format!("parsing {}", marker.display()))?;
        if &old != identity {
            bail!(ResumeMismatch(dir.display().to_string()));
        }
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let store = FolderStore::new(&dir.join("runs"))?;
    if !resume {
        store.clear()?;
    }
    super::write_file(&marker, serde_json::to_string_pretty(identity)?.as_bytes())?;
    Ok(store)
}

/// `--resume` pointed at a folder another experiment wrote.
#[derive(Debug, thiserror::Error)]
#[error("--resume: {0} holds the records of a different experiment (or another version of this one); resume only the experiment that wrote them, or choose another --out")]
pub struct ResumeMismatch(pub String);
