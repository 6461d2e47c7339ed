//! Bad input is refused before any simulation, naming the field; a run that blows up is marked
//! failed while the rest of the sweep is computed.

use std::path::{Path, PathBuf};
use std::process::Command;

const GOOD: &str = r#"{
  "name": "bad-input",
  "dimension": 2,
  "fluid": { "density": 1.0, "viscosity": 0.1 },
  "box": { "length": [1.0, 1.0], "particles": [16, 16] },
  "saos": { "amplitude": 0.5, "omega": [1.0, 3.0], "periods": 2, "transient_periods": 1 }
}"#;

/// Write `text` as an experiment file in a fresh folder; returns (folder, file, output folder).
fn experiment(text: &str) -> (tempfile::TempDir, PathBuf, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("e.json");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out");
    (dir, file, out)
}

/// `rheo sweep FILE --quiet --out OUT [extra]`.
fn rheo_sweep(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rheo"))
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .args(extra)
        .output()
        .unwrap()
}

/// Run `rheo <command> FILE --out OUT` on `text`; returns (exit code, stderr, whether an output
/// folder appeared).
fn run_command(command: &str, text: &str) -> (i32, String, bool) {
    let (_dir, file, out) = experiment(text);
    let o = Command::new(env!("CARGO_BIN_EXE_rheo"))
        .args([
            command,
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out.exists(),
    )
}

fn refused(text: &str, field: &str, reason: &str) {
    refused_by("sweep", text, field, reason);
}

fn refused_by(command: &str, text: &str, field: &str, reason: &str) {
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

#[test]
fn negative_viscosity_is_refused() {
    refused(
        &GOOD.replace("\"viscosity\": 0.1", "\"viscosity\": -0.1"),
        "fluid.viscosity",
        "negative",
    );
}

#[test]
fn zero_and_negative_frequencies_are_refused() {
    refused(
        &GOOD.replace("[1.0, 3.0]", "[1.0, 0.0]"),
        "saos.omega[1]",
        "positive",
    );
    refused(
        &GOOD.replace("[1.0, 3.0]", "[-2.0]"),
        "saos.omega[0]",
        "negative",
    );
    refused(
        &GOOD.replace("[1.0, 3.0]", r#"{"from": 0, "to": 10, "points": 3}"#),
        "saos.omega.from",
        "positive",
    );
}

#[test]
fn zero_particles_are_refused() {
    refused(
        &GOOD.replace("[16, 16]", "[16, 0]"),
        "box.particles[1]",
        "at least 1",
    );
}

#[test]
fn a_box_too_small_for_the_kernel_is_refused() {
    refused(
        &GOOD
            .replace("[16, 16]", "[5, 5]")
            .replace("[1.0, 1.0]", "[0.2, 0.2]"),
        "box.length[0]",
        "half the box",
    );
}

#[test]
fn unknown_fields_are_refused_with_their_path() {
    refused(
        &GOOD.replace("\"density\": 1.0", "\"density\": 1.0, \"viscosty\": 2"),
        "fluid",
        "unknown field `viscosty`",
    );
    refused(
        &GOOD.replace("\"name\"", "\"colour\": 1, \"name\""),
        "colour",
        "unknown field",
    );
}

#[test]
fn malformed_json_is_refused() {
    refused(
        &GOOD.replace("\"periods\": 2,", "\"periods\": 2"),
        "saos",
        "malformed JSON",
    );
}

#[test]
fn a_run_that_blows_up_is_marked_failed_and_the_sweep_goes_on() {
    // Explicit viscosity with Δt = 0.05, far above the viscous limit (≈ 5e-3 here) at ω = 1;
    // at ω = 500 the 64 steps per period make Δt = 2e-4, inside the limit.
    let text = GOOD
        .replace("[1.0, 3.0]", "[1.0, 500.0]")
        .replace(
            "\"transient_periods\": 1",
            "\"transient_periods\": 1, \"max_transient_periods\": 3, \"min_steps_per_period\": 64",
        )
        .replace(
            "\"name\"",
            "\"solver\": {\"viscous_integration\": \"explicit\", \"dt\": 0.05}, \"name\"",
        );
    let (_dir, file, out) = experiment(&text);
    let o = rheo::cli::sweep::run(&file, Some(&out), true).unwrap();
    let failed = &o.rows[0];
    let ok = &o.rows[1];
    let diag = failed.run.failure.clone().expect("ω = 1 must blow up");
    println!("diagnostic: {diag}");
    assert!(
        diag.contains("runaway") || diag.contains("non-finite"),
        "{diag}"
    );
    assert!(!failed.pass && failed.moduli.is_none());
    assert!(
        ok.run.failure.is_none() && ok.moduli.is_some(),
        "{:?}",
        ok.run.failure
    );
    let csv = std::fs::read_to_string(out.join("saos.csv")).unwrap();
    assert!(csv.contains("failed") && csv.contains(",ok,"), "{csv}");
    assert!(
        !csv.to_lowercase().contains("nan"),
        "NaN written into the table: {csv}"
    );
    // --check turns the failed row into exit code 1.
    let status = rheo_sweep(&file, &out, &["--check"]).status;
    assert_eq!(status.code(), Some(1));
}

const DROP: &str = r#"{
  "name": "bad-drop",
  "dimension": 2,
  "fluid": { "density": 1.0, "viscosity": 0.05 },
  "surface_tension": { "model": "csf", "sigma": 1.0 },
  "droplet": { "radius": 0.2, "spacing": 0.01, "box": 1.0 },
  "oscillation": { "mode": 2, "perturbation": { "kind": "ellipse", "amplitude": 0.05 }, "periods": 2 }
}"#;

#[test]
fn a_drop_too_large_for_its_box_is_refused() {
    refused_by(
        "droplet",
        &DROP.replace("\"box\": 1.0", "\"box\": 0.42"),
        "droplet.radius",
        "too large for the box",
    );
    refused_by(
        "droplet",
        &DROP.replace("\"box\": 1.0", "\"box\": 1.0, \"radii\": [0.1, 0.6]"),
        "droplet.radii[1]",
        "too large for the box",
    );
}

#[test]
fn a_drop_with_too_few_particles_across_is_refused() {
    refused_by(
        "droplet",
        &DROP.replace("\"spacing\": 0.01", "\"spacing\": 0.05"),
        "droplet.radius",
        "particles across the drop",
    );
}

#[test]
fn negative_surface_tension_and_gamma_are_refused() {
    refused_by(
        "droplet",
        &DROP.replace("\"sigma\": 1.0", "\"sigma\": -1.0"),
        "surface_tension.sigma",
        "≥ 0",
    );
    refused_by(
        "oscillate",
        &DROP.replace(
            r#""model": "csf", "sigma": 1.0"#,
            r#""model": "pismf", "gamma": -3.0"#,
        ),
        "surface_tension.gamma",
        "≥ 0",
    );
}

#[test]
fn only_mode_two_is_supported() {
    refused_by(
        "oscillate",
        &DROP.replace("\"mode\": 2", "\"mode\": 3"),
        "oscillation.mode",
        "only mode 2",
    );
}

#[test]
fn droplet_unknown_fields_and_models_are_refused() {
    refused_by(
        "droplet",
        &DROP.replace("\"spacing\": 0.01", "\"spacing\": 0.01, \"colour\": 2"),
        "droplet",
        "unknown field `colour`",
    );
    refused_by(
        "droplet",
        &DROP.replace("\"csf\"", "\"marangoni\""),
        "surface_tension",
        "unknown variant",
    );
}

/// The hard case: high σ, nearly inviscid. Each radius either runs or stops with a diagnostic,
/// and every row is in the table.
#[test]
fn a_violent_drop_is_marked_failed_with_a_diagnostic() {
    let text = DROP
        .replace("\"viscosity\": 0.05", "\"viscosity\": 0.0001")
        .replace("\"sigma\": 1.0", "\"sigma\": 50.0")
        .replace("\"box\": 1.0", "\"box\": 0.8, \"radii\": [0.15, 0.2]")
        .replace("\"spacing\": 0.01", "\"spacing\": 0.0125")
        .replace(
            "\"name\"",
            "\"equilibrium\": {\"duration\": 0.05}, \"name\"",
        );
    let (_dir, file, out) = experiment(&text);
    let o = rheo::cli::droplet::run(&file, Some(&out)).unwrap();
    assert_eq!(o.runs.len(), 2);
    for r in &o.runs {
        if let Some(d) = &r.failure {
            assert!(
                d.contains("runaway") || d.contains("non-finite") || d.contains("solve"),
                "{d}"
            );
        }
    }
    let csv = std::fs::read_to_string(out.join("static.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(!csv.to_lowercase().contains("nan"), "{csv}");
}

/// The central viscous operator has no implicit form: asking for both is refused by name.
#[test]
fn central_viscosity_with_implicit_integration_is_refused() {
    refused_by(
        "oscillate",
        &DROP.replace(
            r#""kind": "ellipse", "amplitude": 0.05 }, "periods": 2 }"#,
            r#""kind": "ellipse", "amplitude": 0.05 }, "periods": 2 },
  "solver": { "viscous_operator": "central", "viscous_integration": "implicit" }"#,
        ),
        "solver.viscous_operator",
        "explicitly only",
    );
}
