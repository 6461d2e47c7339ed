//! Input that a parser reads otherwise than it is written, values that would run twice,
//! results folders that are not folders of their own, and runs that could never end: each
//! refused before anything runs (exit code 2, the field named, no folder made), or, where it
//! shows only once the scene steps, a failed row.

mod common;

use common::refusal::{experiment, refused_by, SWEEP as GOOD};
use std::path::Path;

/// `rheo sweep FILE --quiet --out OUT [extra]`.
fn rheo_sweep(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    common::run("sweep", file, out, extra)
}

/// `rheo sweep` refuses `text`, naming `field` and saying `reason`.
fn refused(text: &str, field: &str, reason: &str) {
    refused_by("sweep", text, field, reason);
}

#[test]
fn malformed_json_is_refused() {
    refused(
        &GOOD.replace("\"periods\": 2,", "\"periods\": 2"),
        "saos",
        "malformed JSON",
    );
    // serde alone would run each of these: it ignores what follows the object, keeps the last
    // of two equal keys, and reads an array's values as the fields in order.
    refused(&format!("{GOOD} garbage ]]"), "`.`", "trailing characters");
    refused(
        &GOOD.replace(
            "\"viscosity\": 0.1",
            "\"viscosity\": 0.1, \"viscosity\": 0.2",
        ),
        "fluid.viscosity",
        "given twice",
    );
    refused(
        r#"["bad-input", 2, { "density": 1.0, "viscosity": 0.1 }]"#,
        "`.`",
        "not an array",
    );
}

#[test]
fn a_type_error_names_the_field_and_no_position_in_text_never_written() {
    let (code, err, started) = common::refusal::run_command(
        "sweep",
        &GOOD.replace("\"periods\": 2,", "\"periods\": \"two\","),
    );
    assert_eq!(code, 2, "{err}");
    assert!(!started);
    assert!(
        err.contains("saos.periods") && err.contains("invalid type"),
        "{err}"
    );
    // The file is parsed into a value before its type is read, so a line and column would
    // point into that value's text, not the file.
    assert!(!err.contains("line 1 column"), "{err}");
}

#[test]
fn repeated_frequencies_are_refused() {
    refused(
        &GOOD.replace("[1.0, 3.0]", "[1.0, 3.0, 1.0]"),
        "saos.omega[2]",
        "repeats saos.omega[0]",
    );
    refused(
        &GOOD.replace("[1.0, 3.0]", "[10, 1e1]"),
        "saos.omega[1]",
        "repeats saos.omega[0]",
    );
    refused(
        &GOOD.replace("[1.0, 3.0]", r#"{"from": 10, "to": 10, "points": 3}"#),
        "saos.omega.points",
        "one frequency run 3 times",
    );
}

#[test]
fn runs_that_could_not_end_are_refused() {
    refused(
        &GOOD.replace("\"periods\": 2,", "\"periods\": 18446744073709551615,"),
        "saos.periods",
        "more than 10⁹",
    );
    refused(
        &GOOD.replace(
            "\"transient_periods\": 1 }",
            "\"transient_periods\": 1 }, \"solver\": { \"cfl\": 1e-20 }",
        ),
        "solver.cfl",
        "below 10⁻⁴",
    );
    // The period at ω = 1 is 2π: 6.3·10⁷ steps of 10⁻⁷ (the step the file fixed, not a
    // collapsed limit).
    refused(
        &GOOD.replace(
            "\"transient_periods\": 1 }",
            "\"transient_periods\": 1 }, \"solver\": { \"dt\": 1e-7 }",
        ),
        "solver.dt",
        "6.283e7 steps, more than 1e7",
    );
}

/// A pair force far past what the box can step collapses its time-step limit: each frequency
/// is a failed row with that diagnostic, not a step count that overflows (a panic) or a run
/// that never ends.
#[test]
fn collapsed_time_step_limits_fail_the_row_instead_of_running_for_ever() {
    let text = GOOD.replace(
        "\"viscosity\": 0.1 }",
        "\"viscosity\": 0.1, \"pif\": { \"strength\": 1e40, \"range\": 0.1, \"ratio\": 3 } }",
    );
    let notes = failed_notes("sweep", &text);
    assert!(
        notes
            .iter()
            .filter(|n| n.contains("the time-step limits collapsed"))
            .count()
            >= 2,
        "{notes:?}"
    );
}

/// The notes of the checks of `rheo <command>` on `text`, a run that must end not as expected.
fn failed_notes(command: &str, text: &str) -> Vec<String> {
    let (dir, file, out) = experiment(text);
    let o = common::run(command, &file, &out, &[]);
    assert_eq!(o.status.code(), Some(1));
    let s = common::summary(&out);
    drop(dir);
    s.checks.iter().filter_map(|c| c.note.clone()).collect()
}

/// A settle the scene's step cannot reach in 10⁹ steps is a failed row naming the steps it
/// would take, not a run that never ends.
#[test]
fn an_end_out_of_reach_fails_the_row_instead_of_running_for_ever() {
    let notes = failed_notes(
        "film",
        r#"{ "name": "f", "dimension": 2, "fluid": { "density": 1.0, "viscosity": 0.05,
  "pif": { "strength": 0.03, "range": 0.06, "ratio": 3 } },
  "film": { "spacing": 0.03125, "thickness": [0.5], "width": [0.25] },
  "settle": { "duration": 1e40, "average_fraction": 0.5, "samples": 8 } }"#,
    );
    assert!(
        notes
            .iter()
            .any(|n| n.contains("more steps of") && n.contains("at most 1e9")),
        "{notes:?}"
    );
}

/// Magnitudes no unit system needs, whose products leave the floating-point range: refused
/// by field (a box of 10⁻³⁰⁰ had panicked in the cell list; ω = 10³⁰⁰ failed writing a
/// 309-digit file name after its folder was made).
#[test]
fn magnitudes_beyond_any_unit_system_are_refused() {
    let why = "between 10⁻⁵⁰ and 10⁵⁰";
    refused(
        &GOOD.replace("[1.0, 1.0]", "[1e-300, 1e-300]"),
        "box.length[0]",
        why,
    );
    refused(
        &GOOD.replace("[1.0, 3.0]", "[1.0, 1e300]"),
        "saos.omega[1]",
        why,
    );
    refused(
        &GOOD.replace("\"density\": 1.0", "\"density\": 1e-51"),
        "fluid.density",
        why,
    );
    refused(
        &GOOD.replace(
            "\"periods\": 2,",
            "\"periods\": 1, \"min_steps_per_period\": 1000000000000,",
        ),
        "saos.min_steps_per_period",
        "at most 10⁹",
    );
}

/// Whoever reads stdout may stop early (`| head`): the results are written all the same and
/// the exit code is the run's.
#[test]
fn a_closed_stdout_ends_the_printing_not_the_run() {
    let (dir, file, out) = experiment(GOOD);
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_rheo"))
        .args(["sweep", file.to_str().unwrap(), "--quiet", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    let s = common::summary(&out);
    assert_eq!(s.checks.len(), 4);
    // The exit code follows the checks (at 16² they miss their tolerance), not the pipe.
    use rheo::results::Verdict;
    let failed = s
        .checks
        .iter()
        .any(|c| matches!(c.verdict, Verdict::Fail | Verdict::ExpectedNotMet));
    assert_eq!(o.status.code(), Some(i32::from(failed)), "{err}");
    drop(dir);
}

#[test]
fn a_folder_of_input_files_is_not_a_results_folder() {
    let (dir, file, _) = experiment(GOOD);
    // `--out` at the experiment file's own folder, which holds e.json.
    let o = rheo_sweep(&file, dir.path(), &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("holds input files (e.json)"), "{err}");
    assert!(
        !dir.path().join("runs").exists(),
        "the refusal wrote into the folder"
    );
}

/// A fresh run replaces the results of its own experiment (an edited file reruns into its
/// folder), never another's: another command or another name is refused and leaves the
/// folder as it was.
#[test]
fn a_fresh_run_does_not_replace_another_experiments_results() {
    let (dir, file, out) = experiment(GOOD);
    assert_ne!(rheo_sweep(&file, &out, &[]).status.code(), Some(2));
    let before = std::fs::read(out.join("summary.json")).unwrap();
    let other = dir.path().join("other.json");
    std::fs::write(&other, GOOD.replace("\"bad-input\"", "\"another\"")).unwrap();
    let drop = dir.path().join("drop.json");
    std::fs::write(&drop, common::refusal::DROP).unwrap();
    for (command, f) in [("sweep", &other), ("oscillate", &drop)] {
        let o = common::run(command, f, &out, &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{command}: {err}");
        assert!(err.contains("holds the results of `rheo sweep`"), "{err}");
        assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
    }
    // The same experiment, edited, reruns into its folder.
    std::fs::write(&file, GOOD.replace("[1.0, 3.0]", "[1.0, 2.0]")).unwrap();
    let o = rheo_sweep(&file, &out, &[]);
    assert_ne!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_ne!(std::fs::read(out.join("summary.json")).unwrap(), before);
}

/// `--out` naming a file is refused by every command that writes a folder (exit 2; a sweep
/// had failed with exit 3 creating it, a bench with an unnamed 'File exists').
#[test]
fn an_out_that_is_a_file_is_refused() {
    let (dir, file, _) = experiment(GOOD);
    let o = rheo_sweep(&file, &file, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("is a file, not a folder"), "{err}");
    let o = common::rheo(&["bench", "--steps", "1", "--out", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("is a file, not a folder"), "{err}");
    // A folder inside a file (exit 3 before: 'Not a directory' on making it).
    let inside = file.join("sub");
    let o = rheo_sweep(&file, &inside, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("cannot be made inside it"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), GOOD);
    drop(dir);
}

#[test]
fn a_results_folder_must_be_a_folder_of_its_own() {
    refused(&GOOD.replace("\"bad-input\"", "\".\""), "name", "not '.'");
    // Names no file system takes: without --out they had failed making reports/<name>.
    refused(
        &GOOD.replace("\"bad-input\"", "\"bad\\u0000input\""),
        "name",
        "control characters",
    );
    let long = format!("\"{}\"", "n".repeat(300));
    refused(
        &GOOD.replace("\"bad-input\"", &long),
        "name",
        "at most 100 bytes",
    );
    refused(
        &GOOD.replace(
            "\"name\": \"bad-input\",",
            "\"name\": \"bad-input\", \"output\": { \"folder\": \"\" },",
        ),
        "output.folder",
        "the experiment file's own folder",
    );
}
