//! Running rheo on a bad experiment file and checking how it is refused.

use std::path::PathBuf;

/// A small 2D SAOS sweep that every sweep refusal test edits.
pub const SWEEP: &str = r#"{
  "name": "bad-input",
  "dimension": 2,
  "fluid": { "density": 1.0, "viscosity": 0.1 },
  "box": { "length": [1.0, 1.0], "particles": [16, 16] },
  "saos": { "amplitude": 0.5, "omega": [1.0, 3.0], "periods": 2, "transient_periods": 1 }
}"#;

/// A small 2D CSF drop that every droplet refusal test edits.
pub const DROP: &str = r#"{
  "name": "bad-drop",
  "dimension": 2,
  "fluid": { "density": 1.0, "viscosity": 0.05 },
  "surface_tension": { "model": "csf", "sigma": 1.0 },
  "droplet": { "radius": 0.2, "spacing": 0.01, "box": 1.0 },
  "oscillation": { "mode": 2, "perturbation": { "kind": "ellipse", "amplitude": 0.05 }, "periods": 2 }
}"#;

/// Write `text` as an experiment file in a fresh folder; returns (folder, file, output folder).
pub fn experiment(text: &str) -> (tempfile::TempDir, PathBuf, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("e.json");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out");
    (dir, file, out)
}

/// Run `rheo <command> FILE --out OUT` on `text`; returns (exit code, stderr, whether an output
/// folder appeared).
pub fn run_command(command: &str, text: &str) -> (i32, String, bool) {
    let (_dir, file, out) = experiment(text);
    let o = super::rheo(&[
        command,
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out.exists(),
    )
}

/// Assert that `rheo <command>` refuses `text` with exit 2, naming `field` and saying
/// `reason`, before any output folder exists.
pub fn refused_by(command: &str, text: &str, field: &str, reason: &str) {
    let (code, err, started) = run_command(command, text);
    assert_eq!(code, 2, "expected refusal, got exit {code}: {err}");
    assert!(
        err.contains(field),
        "message does not name `{field}`: {err}"
    );
    assert!(
        err.contains(reason),
        "message does not say `{reason}`: {err}"
    );
    assert!(!started, "an output folder was created before refusing");
}
