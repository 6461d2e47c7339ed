//! The state of a git checkout over the paths that change results: the commit, whether those
//! paths differ from it, and a short hash of the difference. Plain std, so that build.rs can
//! include this file and stamp the binary with the same answer `rheo validate` computes at run
//! time.

use std::path::Path;
use std::process::Command;

/// The files and folders whose content changes what rheo computes; `reports/` is not among them.
pub const RESULT_PATHS: [&str; 6] = [
    "src",
    "analysis",
    "Cargo.toml",
    "Cargo.lock",
    "build.rs",
    "experiments",
];

/// A checkout's commit and how far the result paths are from it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GitState {
    /// HEAD, 12 hex digits.
    pub commit: String,
    /// Some result path differs from HEAD (modified, staged, deleted or untracked).
    pub dirty: bool,
    /// FNV-1a (64 bit, 16 hex digits) of the difference, when dirty.
    pub diff_hash: Option<String>,
}

fn git(repo: &Path, args: &[&str]) -> Option<Vec<u8>> {
    let out = Command::new("git")
        .arg("-C")
        .arg(repo)
        .args(args)
        .output()
        .ok()?;
    out.status.success().then_some(out.stdout)
}

/// FNV-1a over `bytes`, continuing from `h`.
pub fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The state of the checkout at `repo` over `RESULT_PATHS`; None outside a git checkout.
pub fn git_state(repo: &Path) -> Option<GitState> {
    let head = git(repo, &["rev-parse", "--short=12", "HEAD"])?;
    let commit = String::from_utf8_lossy(&head).trim().to_string();
    let mut paths = vec!["--"];
    paths.extend(RESULT_PATHS);
    let mut status_args = vec!["status", "--porcelain", "--untracked-files=all"];
    status_args.extend(&paths);
    let status = git(repo, &status_args)?;
    if status.is_empty() {
        return Some(GitState {
            commit,
            dirty: false,
            diff_hash: None,
        });
    }
    let mut diff_args = vec!["diff", "HEAD", "--binary"];
    diff_args.extend(&paths);
    let diff = git(repo, &diff_args).unwrap_or_default();
    let mut h = fnv1a(0xcbf2_9ce4_8422_2325, &diff);
    // Untracked files are not in the diff: their names and contents join the hash.
    for line in String::from_utf8_lossy(&status).lines() {
        if let Some(name) = line.strip_prefix("?? ") {
            h = fnv1a(h, name.as_bytes());
            h = fnv1a(h, &std::fs::read(repo.join(name)).unwrap_or_default());
        }
    }
    Some(GitState {
        commit,
        dirty: true,
        diff_hash: Some(format!("{h:016x}")),
    })
}
