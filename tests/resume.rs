//! Interrupted work loses nothing and resumes: a sweep killed with SIGKILL mid-run leaves whole
//! tables and its finished rows, `--resume` completes it without recomputing them (their rows
//! unchanged to the last digit), Ctrl-C (SIGINT) stops cleanly with exit code 130 after writing
//! what finished, and `--resume` into another experiment's folder is refused.

mod common;

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const SWEEP: &str = r#"{
  "name": "resume",
  "dimension": 2,
  "fluid": { "density": 1.0, "viscosity": 0.1 },
  "box": { "length": [1.0, 1.0], "particles": [32, 32] },
  "saos": { "amplitude": 0.5, "omega": [8.0, 9.0, 10.0, 11.0, 12.0], "periods": 3, "transient_periods": 2, "max_transient_periods": 4 },
  "threads": 1
}"#;

fn start(file: &Path, out: &Path, extra: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_rheo"))
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// `rheo sweep FILE --quiet --resume --out OUT [extra]`.
fn resume(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "sweep",
        file.to_str().unwrap(),
        "--quiet",
        "--resume",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    common::rheo(&args)
}

/// Rows in the table so far (0 before it exists).
fn table_rows(out: &Path) -> usize {
    std::fs::read_to_string(out.join("saos.csv")).map_or(0, |t| t.lines().count().saturating_sub(1))
}

/// Wait until `n` units have finished and are in the table, then return.
fn wait_for(out: &Path, n: usize) {
    let t0 = Instant::now();
    while table_rows(out) < n {
        assert!(t0.elapsed() < Duration::from_secs(120), "no unit finished");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Table lines by their first cell (ω).
fn rows(out: &Path) -> Vec<(String, String)> {
    let csv = std::fs::read_to_string(out.join("saos.csv")).unwrap();
    csv.lines()
        .skip(1)
        .map(|l| (l.split(',').next().unwrap().to_string(), l.to_string()))
        .collect()
}

#[test]
fn a_killed_sweep_resumes_without_recomputing_or_changing_its_finished_rows() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sweep.json");
    std::fs::write(&file, SWEEP).unwrap();
    let out = dir.path().join("out");
    let mut child = start(&file, &out, &[]);
    wait_for(&out, 2);
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    // The table written so far is whole (written atomically) and holds the finished rows.
    let before = rows(&out);
    assert!(before.len() >= 2 && before.len() < 5, "{before:?}");
    let o = resume(&file, &out, &[]);
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let after = rows(&out);
    assert_eq!(after.len(), 5, "{after:?}");
    for (w, line) in &before {
        let again = after.iter().find(|(x, _)| x == w).unwrap();
        assert_eq!(&again.1, line, "the kept row at omega = {w} changed");
    }
    let s = common::summary(&out);
    assert_eq!(s.cost.runs, 5);
}

#[test]
fn ctrl_c_stops_cleanly_and_the_sweep_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sweep.json");
    std::fs::write(&file, SWEEP).unwrap();
    let out = dir.path().join("out");
    let mut child = start(&file, &out, &[]);
    wait_for(&out, 1);
    let pid = child.id().to_string();
    let sent = Command::new("kill").args(["-INT", &pid]).status().unwrap();
    assert!(sent.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "Ctrl-C exits with 130");
    let finished = rows(&out);
    assert!(!finished.is_empty() && finished.len() < 5, "{finished:?}");
    assert!(finished.iter().all(|(_, l)| !l.contains("interrupted")));
    // What finished is summarised, but not as a pass of the sweep: the frequencies that did
    // not run fail one check (it had read PASS with 2 of 5 rows).
    let missing = |s: &rheo::results::Summary| {
        s.checks
            .iter()
            .filter(|c| c.check == "every run of the file finished")
            .map(|c| c.verdict)
            .collect::<Vec<_>>()
    };
    let s = common::summary(&out);
    assert_eq!(
        missing(&s),
        [rheo::results::Verdict::Fail],
        "{:?}",
        s.checks
    );
    assert_eq!(s.verdict, rheo::results::Verdict::Fail);
    let o = resume(&file, &out, &[]);
    assert!(matches!(o.status.code(), Some(0 | 1)));
    assert_eq!(rows(&out).len(), 5);
    assert!(missing(&common::summary(&out)).is_empty());
}

#[test]
fn resume_into_another_experiments_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sweep.json");
    let small = SWEEP.replace("[8.0, 9.0, 10.0, 11.0, 12.0]", "[30.0]");
    std::fs::write(&file, &small).unwrap();
    let out = dir.path().join("out");
    let o = common::run("sweep", &file, &out, &[]);
    assert!(matches!(o.status.code(), Some(0 | 1)));
    std::fs::write(
        &file,
        small.replace("\"viscosity\": 0.1", "\"viscosity\": 0.2"),
    )
    .unwrap();
    let r = resume(&file, &out, &[]);
    assert_eq!(
        r.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(String::from_utf8_lossy(&r.stderr).contains("different experiment"));
    // Another thread count is the same experiment.
    std::fs::write(&file, &small).unwrap();
    let t = resume(&file, &out, &["--threads", "2"]);
    assert!(
        matches!(t.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&t.stderr)
    );
}

/// What `--resume` cannot attribute to this experiment is refused (exit 2) and left as it was:
/// records with no `run.json`, a `run.json` that does not parse, a map's folder. A fresh run
/// clears only its own records, not other files in `runs/`.
#[test]
fn resume_refuses_records_it_cannot_attribute_and_a_fresh_run_keeps_other_files() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sweep.json");
    let small = SWEEP
        .replace("[8.0, 9.0, 10.0, 11.0, 12.0]", "[30.0]")
        .replace("[32, 32]", "[16, 16]");
    std::fs::write(&file, &small).unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir_all(out.join("runs")).unwrap();
    std::fs::write(out.join("runs/notes.txt"), "mine").unwrap();
    let o = common::run("sweep", &file, &out, &[]);
    assert!(matches!(o.status.code(), Some(0 | 1)));
    assert_eq!(
        std::fs::read_to_string(out.join("runs/notes.txt")).unwrap(),
        "mine",
        "a fresh run removed a file that was not its record"
    );
    let refused = |why: &str| {
        let r = resume(&file, &out, &[]);
        let err = String::from_utf8_lossy(&r.stderr).into_owned();
        assert_eq!(r.status.code(), Some(2), "{why}: {err}");
        err
    };
    let identity = std::fs::read_to_string(out.join("run.json")).unwrap();
    std::fs::remove_file(out.join("run.json")).unwrap();
    let err = refused("records without run.json");
    assert!(err.contains("no file saying which experiment"), "{err}");
    assert!(
        !out.join("run.json").exists(),
        "the refusal wrote an identity"
    );
    std::fs::write(out.join("run.json"), &identity[..identity.len() / 2]).unwrap();
    let err = refused("a truncated run.json");
    assert!(err.contains("run.json"), "{err}");
    std::fs::write(out.join("run.json"), &identity).unwrap();
    std::fs::write(out.join("map.json"), "{}").unwrap();
    let err = refused("a map's folder");
    assert!(err.contains("map.json"), "{err}");
    std::fs::remove_file(out.join("map.json")).unwrap();
    let r = resume(&file, &out, &[]);
    assert!(
        matches!(r.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
}
