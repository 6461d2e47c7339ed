//! Bad input is refused before any simulation (exit code 2), naming the field, and no output
//! folder is made; other failures have their own exit code; a run that blows up is marked
//! failed while the rest of the sweep is computed.

mod common;

use common::refusal::{experiment, refused_by, DROP, SWEEP as GOOD};
use std::path::Path;
use std::process::Command;

/// `rheo sweep FILE --quiet --out OUT [extra]`.
fn rheo_sweep(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    common::run("sweep", file, out, extra)
}

/// `rheo sweep` refuses `text`, naming `field` and saying `reason`.
fn refused(text: &str, field: &str, reason: &str) {
    refused_by("sweep", text, field, reason);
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
    let o = rheo_sweep(&file, &out, &[]);
    // A failed run is a result not as expected: exit code 1, not the refusal code 2.
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let summary = common::summary(&out);
    let failed: Vec<_> = summary
        .checks
        .iter()
        .filter(|c| c.check.contains("omega = 1") && !c.check.contains("omega = 10"))
        .collect();
    assert!(!failed.is_empty());
    for c in &failed {
        let note = c.note.clone().unwrap_or_default();
        assert!(
            note.contains("runaway") || note.contains("non-finite"),
            "{note}"
        );
        assert!(c.measured.is_none());
    }
    let csv = std::fs::read_to_string(out.join("saos.csv")).unwrap();
    assert!(csv.contains("failed") && csv.contains(",ok,"), "{csv}");
    assert!(
        !csv.to_lowercase().contains("nan"),
        "NaN written into the table: {csv}"
    );
    assert_eq!(summary.cost.failed, 1);
    // --check changes nothing: the exit code always follows the checks.
    let again = rheo_sweep(&file, &out, &["--check"]);
    assert_eq!(again.status.code(), Some(1));
}

#[test]
fn a_taylor_green_tolerance_must_be_positive() {
    refused_by(
        "taylor-green",
        r#"{ "name": "t", "reynolds": 100, "particles": 16, "t_end": 0.1,
             "checks": { "l1_pressure": -0.02 } }"#,
        "checks.l1_pressure",
        "must not be negative",
    );
}

/// A particle count that cannot fit in memory is refused with the field named and the memory
/// it needs against what the machine has, before any allocation (it used to abort with
/// "memory allocation of 16000000000000 bytes failed", exit 134, leaving an empty folder).
#[test]
fn a_particle_count_beyond_memory_is_refused() {
    refused(
        &GOOD.replace("[16, 16]", "[4000000, 4000000]"),
        "box.particles",
        "available",
    );
    // A product of counts that overflows a machine word is refused the same way.
    refused(
        &GOOD.replace("[16, 16]", "[9000000000000, 9000000000000]"),
        "box.particles",
        "available",
    );
    refused_by(
        "taylor-green",
        r#"{ "name": "t", "reynolds": 100, "particles": 10000000, "t_end": 0.1 }"#,
        "particles",
        "available",
    );
    refused_by(
        "droplet",
        &DROP.replace("\"spacing\": 0.01", "\"spacing\": 1e-7"),
        "droplet.radius",
        "available",
    );
}

/// The range form of `saos.omega` refuses unknown fields like every other block.
#[test]
fn the_omega_range_refuses_unknown_fields() {
    refused(
        &GOOD.replace(
            "[1.0, 3.0]",
            r#"{"from": 1, "to": 10, "points": 3, "step": 2}"#,
        ),
        "saos.omega",
        "unknown field `step`",
    );
}

/// No value is silently changed: 0 transient periods and a refresh period of 0 are refused.
#[test]
fn values_that_used_to_be_clamped_are_refused() {
    refused(
        &GOOD.replace("\"transient_periods\": 1", "\"transient_periods\": 0"),
        "saos.transient_periods",
        "at least 1",
    );
    refused(
        &GOOD.replace(
            "\"name\"",
            "\"solver\": {\"preconditioner_refresh\": 0}, \"name\"",
        ),
        "solver.preconditioner_refresh",
        "at least 1",
    );
    refused(
        &GOOD.replace(
            "\"name\"",
            "\"solver\": {\"viscous_tolerance\": 0}, \"name\"",
        ),
        "solver.viscous_tolerance",
        "must lie in",
    );
    refused(
        &GOOD.replace("\"name\"", "\"threads\": 100000, \"name\""),
        "threads",
        "at most",
    );
}

fn bench(args: &[&str]) -> (i32, String, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let o = Command::new(env!("CARGO_BIN_EXE_rheo"))
        .arg("bench")
        .args(args)
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    (o.status.code().unwrap_or(-1), err, dir)
}

/// `rheo bench` validates its scenes like any experiment file and refuses conflicting flags:
/// `--particles 0` used to panic, `--particles 4` ran with 2h beyond half the box, `--steps 0`
/// divided by zero, `--droplet-boxes` ignored the other flags.
#[test]
fn bench_refuses_bad_and_conflicting_flags() {
    for (args, needle) in [
        (vec!["--particles", "0"], "--particles"),
        (vec!["--particles", "4"], "half the box"),
        (vec!["--steps", "0"], "--steps"),
        // Counts that would time steps for days, or overflow the warm-up count (a panic).
        (vec!["--steps", "2000000"], "--steps"),
        (
            vec!["--preconditioner-refresh", "18446744073709551615"],
            "--preconditioner-refresh",
        ),
        (vec!["--threads", "0"], "--threads"),
        (vec!["--preconditioner", "lu"], "--preconditioner"),
        (
            vec!["--preconditioner-refresh", "0"],
            "--preconditioner-refresh",
        ),
        (
            vec!["--droplet-boxes", "--particles", "900"],
            "cannot be used with",
        ),
        (
            vec!["--droplet-boxes", "--preconditioner", "ic0"],
            "cannot be used with",
        ),
        (
            vec!["--droplet-boxes", "--fourth-order-viscous"],
            "cannot be used with",
        ),
    ] {
        let (code, err, dir) = bench(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!dir.path().join("bench").exists(), "{args:?} wrote output");
    }
    // A small valid bench runs and writes its table: its rows after the header.
    let small = |extra: &[&str]| -> Vec<String> {
        let mut args = vec![
            "--particles",
            "400",
            "--threads",
            "1",
            "--steps",
            "2",
            "--quiet",
        ];
        args.extend(extra);
        let (code, err, dir) = bench(&args);
        assert_eq!(code, 0, "{err}");
        let csv = std::fs::read_to_string(dir.path().join("bench/bench.csv")).unwrap();
        csv.lines().skip(1).map(String::from).collect()
    };
    // The Newtonian box and the same box with the Oldroyd-B polymer.
    let rows = small(&[]);
    assert_eq!(rows.len(), 2, "{rows:?}");
    // With the fourth-order option: the Newtonian box without and with it.
    let rows = small(&["--fourth-order-viscous"]);
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert!(rows[0].starts_with("saos,"), "{rows:?}");
    assert!(
        rows[1].starts_with("\"saos, fourth-order viscous\","),
        "{rows:?}"
    );
}

/// Exit code 2 is a refused input and nothing else: a run that cannot write its results
/// (a folder where its table goes) exits 3; an output folder inside a file is known before
/// anything runs and refused (it had exited 3 after the run began); `rheo report` on a folder
/// that is not there is a refused argument.
#[test]
fn failures_that_are_not_refusals_have_their_own_exit_code() {
    let (dir, file, _) = experiment(GOOD);
    let blocker = dir.path().join("blocker");
    std::fs::write(&blocker, "a file where the output folder should be").unwrap();
    let o = rheo_sweep(&file, &blocker.join("out"), &[]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let out = dir.path().join("out");
    std::fs::create_dir_all(out.join("saos.csv/in_the_way")).unwrap();
    let o = rheo_sweep(&file, &out, &[]);
    assert_eq!(
        o.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // Naming a folder that is not there is a bad argument, refused like a bad file.
    let r = common::rheo(&["report", dir.path().join("missing").to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    // A link back to a parent folder is not followed (it was walked for ever), and a tree
    // with no results in it has nothing to report: refused, no index written into it.
    let tree = dir.path().join("tree");
    std::fs::create_dir_all(tree.join("a")).unwrap();
    std::os::unix::fs::symlink(&tree, tree.join("a/loop")).unwrap();
    let r = common::rheo(&["report", tree.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(err.contains("nothing to report"), "{err}");
    assert!(!tree.join("index.md").exists());
}

/// Every long-running command takes the same flags.
#[test]
fn long_running_commands_share_their_flags() {
    for cmd in [
        "sweep",
        "droplet",
        "oscillate",
        "taylor-green",
        "converge",
        "stability",
        "map",
        "tune",
        "bench",
        "validate",
    ] {
        let o = common::rheo(&[cmd, "--help"]);
        let help = String::from_utf8_lossy(&o.stdout);
        for flag in ["--out", "--quiet", "--threads"] {
            assert!(help.contains(flag), "`rheo {cmd}` lacks {flag}: {help}");
        }
        if cmd != "validate" {
            assert!(help.contains("--report"), "`rheo {cmd}` lacks --report");
        }
    }
}

/// A polymer is refused by name where it cannot run: λ ≤ 0, η_p < 0, a solver that would not
/// integrate it, a droplet scene; a per-frequency amplitude list must match the frequencies.
#[test]
fn polymer_and_amplitude_refusals_name_their_field() {
    let with = |polymer: &str| {
        GOOD.replace(
            "\"viscosity\": 0.1 }",
            &format!("\"viscosity\": 0.1, \"polymer\": {polymer} }}"),
        )
    };
    refused(
        &with(r#"{"viscosity": 0.4, "relaxation_time": 0}"#),
        "fluid.polymer.relaxation_time",
        "positive",
    );
    refused(
        &with(r#"{"viscosity": 0.4, "relaxation_time": -1}"#),
        "fluid.polymer.relaxation_time",
        "negative",
    );
    refused(
        &with(r#"{"viscosity": -0.4, "relaxation_time": 0.25}"#),
        "fluid.polymer.viscosity",
        "≥ 0",
    );
    refused(
        &with(r#"{"viscosity": 0.4, "relaxation_time": 0.25}"#).replace(
            "\"name\"",
            "\"solver\": {\"viscous_integration\": \"explicit\"}, \"name\"",
        ),
        "solver.viscous_integration",
        "implicit",
    );
    refused(
        &with(r#"{"viscosity": 0.4, "relaxation_time": 0.25, "modulus": 1}"#),
        "fluid.polymer",
        "unknown field",
    );
    refused_by(
        "droplet",
        &DROP.replace(
            "\"viscosity\": 0.05 }",
            "\"viscosity\": 0.05, \"polymer\": {\"viscosity\": 0.1, \"relaxation_time\": 0.1} }",
        ),
        "fluid.polymer",
        "not supported in droplet scenes",
    );
    refused(
        &GOOD.replace("\"amplitude\": 0.5", "\"amplitude\": [0.5]"),
        "saos.amplitude",
        "one per saos.omega",
    );
    refused(
        &GOOD.replace("\"amplitude\": 0.5", "\"amplitude\": [0.5, -1]"),
        "saos.amplitude[1]",
        "negative",
    );
}

/// A tolerance that no check of the fluid reads is refused, not ignored: the Newtonian ones
/// for an Oldroyd-B fluid, the Oldroyd-B one for a Newtonian fluid.
#[test]
fn a_tolerance_for_another_fluid_is_refused() {
    let polymer = GOOD.replace(
        r#""viscosity": 0.1 }"#,
        r#""viscosity": 0.1, "polymer": { "viscosity": 0.4, "relaxation_time": 0.25 } }"#,
    );
    assert_ne!(polymer, GOOD, "GOOD no longer has a viscosity of 0.1");
    let with_checks = |text: &str, checks: &str| {
        text.replacen(
            r#""transient_periods": 1 }"#,
            &format!(r#""transient_periods": 1 }}, "checks": {{ {checks} }}"#),
            1,
        )
    };
    for field in ["g_loss_relative", "g_storage_relative"] {
        refused(
            &with_checks(&polymer, &format!(r#""{field}": 0.02"#)),
            &format!("checks.{field}"),
            "checks.viscoelastic_relative instead",
        );
    }
    refused(
        &with_checks(GOOD, r#""viscoelastic_relative": 0.02"#),
        "checks.viscoelastic_relative",
        "no polymer",
    );
}

/// An ellipse amplitude far out of range is refused as the amplitude, not as a drop too large
/// for its box (the box test takes the stretched radius R(1 + ε)).
#[test]
fn a_huge_ellipse_amplitude_is_refused_as_the_amplitude() {
    let text = DROP.replace(r#""amplitude": 0.05"#, r#""amplitude": 1e300"#);
    assert_ne!(text, DROP, "DROP no longer has an amplitude of 0.05");
    refused_by(
        "oscillate",
        &text,
        "oscillation.perturbation.amplitude",
        "must lie in (0, 0.5]",
    );
}
