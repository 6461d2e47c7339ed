//! Stamp the binary with the commit it was built from and whether the sources that change
//! results (src/, analysis/, Cargo.toml, Cargo.lock, build.rs, experiments/) differ from it.

#[path = "src/provenance/git_state.rs"]
mod git_state;

fn main() {
    // Re-stamp when a result path changes, or when the commit or the index moves.
    for p in git_state::RESULT_PATHS {
        println!("cargo:rerun-if-changed={p}");
    }
    for p in [
        ".git/HEAD",
        ".git/index",
        ".git/refs/heads",
        ".git/packed-refs",
    ] {
        if std::path::Path::new(p).exists() {
            println!("cargo:rerun-if-changed={p}");
        }
    }
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let (hash, dirty, diff) = match git_state::git_state(std::path::Path::new(&dir)) {
        Some(s) => (
            s.commit,
            s.dirty.to_string(),
            s.diff_hash.unwrap_or_default(),
        ),
        None => ("unknown".into(), "unknown".into(), String::new()),
    };
    println!("cargo:rustc-env=RHEO_GIT_HASH={hash}");
    println!("cargo:rustc-env=RHEO_GIT_DIRTY={dirty}");
    println!("cargo:rustc-env=RHEO_GIT_DIFF={diff}");
}
