//! Study files written to a temporary folder and their refusals read back as (field, reason).

use rheo::config::ConfigError;

/// The study text `text` written as `study.json` in a new temporary folder.
pub fn write(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("study.json");
    std::fs::write(&f, text).unwrap();
    (dir, f)
}

/// The refused field and its reason (the path and "unreadable" for a file not read).
pub fn field_of(e: ConfigError) -> (String, String) {
    match e {
        ConfigError::Invalid { field, reason, .. } => (field, reason),
        ConfigError::Parse { field, message, .. } => (field, message),
        ConfigError::Read { path, .. } => (path, "unreadable".into()),
    }
}

/// The bundled Taylor–Green experiment as a study entry's case and file.
pub const TG: &str = concat!(
    r#""case": "taylor_green", "experiment": ""#,
    env!("CARGO_MANIFEST_DIR"),
    r#"/experiments/taylor_green.json""#
);
