//! The report generator: every check, table and plot of the results folders appears, failing
//! checks are shown failing, and the HTML needs nothing beyond itself.

mod common;

use rheo::results::{Check, Verdict};
use std::path::Path;

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let dest = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &dest);
        } else {
            std::fs::copy(&p, &dest).unwrap();
        }
    }
}

fn fixture_report() -> (tempfile::TempDir, String, String) {
    let tmp = tempfile::tempdir().unwrap();
    copy_dir(Path::new("tests/fixtures/report"), tmp.path());
    let w = rheo::report::write(tmp.path()).unwrap();
    assert_eq!(w.entries, 2);
    assert_eq!(w.failed_checks, 2);
    let md = std::fs::read_to_string(&w.markdown).unwrap();
    let html = std::fs::read_to_string(&w.html).unwrap();
    (tmp, md, html)
}

#[test]
fn every_check_table_and_plot_appears() {
    let (_tmp, md, html) = fixture_report();
    for check in [
        "G'' = mu*omega at omega = 10",
        "G' = 0 at omega = 10",
        "Laplace: sigma = dp*R at R = 0.2",
        "Laplace: sigma = dp*R at R = 0.1",
    ] {
        assert!(md.contains(check), "markdown lacks check {check}");
        let escaped = rheo::report::html::esc(check);
        assert!(html.contains(&escaped), "html lacks check {check}");
    }
    // Tables: their files are named and their cells rendered.
    for t in ["saos.csv", "static.csv", "G_loss_rel_error", "sigma_error"] {
        assert!(md.contains(t) && html.contains(t), "table text {t} missing");
    }
    assert!(md.contains("runaway velocity at step 12"));
    // Plots: linked from the Markdown, inline in the HTML (the XML declaration stripped).
    assert!(md.contains("(saos_ok/moduli.svg)") && md.contains("(drop_failing/pressure.svg)"));
    assert!(html.contains("fixture-moduli-plot") && html.contains("fixture-pressure-plot"));
    assert!(!html.contains("<?xml"));
    // Provenance: the report's own build, and the one clean build every result names.
    assert!(md.contains("experiments/fixture_drop.json") && md.contains("0.1.0 (git fixture)"));
    assert!(md.contains(rheo::provenance::GIT_HASH));
    assert!(
        md.contains("produced by the clean build 0.1.0 (git fixture)"),
        "{md}"
    );
    assert!(!md.contains("PROVENANCE WARNING"));
    assert!(md.contains("## Run cost"));
}

#[test]
fn a_failing_check_is_shown_failing() {
    let (_tmp, md, html) = fixture_report();
    let line = md
        .lines()
        .find(|l| l.contains("Laplace: sigma = dp*R at R = 0.2"))
        .unwrap();
    assert!(line.contains("FAIL") && line.contains("+30.000%") && line.contains("±5%"));
    let passing = md
        .lines()
        .find(|l| l.starts_with("| G'' = mu*omega at omega = 10"))
        .unwrap();
    assert!(passing.contains("PASS"));
    // The overview marks the failing experiment, and the HTML colours the row.
    let overview = md
        .lines()
        .find(|l| l.starts_with("| fixture-drop |"))
        .unwrap();
    assert!(overview.contains("FAIL"), "{overview}");
    // The overview says what failed and by how much.
    assert!(
        overview.contains("+30.000%") && overview.contains("runaway velocity"),
        "{overview}"
    );
    let row = html
        .split("<tr")
        .find(|r| r.contains("Laplace: sigma = dp*R at R = 0.2"))
        .unwrap();
    assert!(row.starts_with(" class=\"fail\""), "{row}");
}

/// A folder whose summary another version wrote is left out, named, instead of stopping the
/// report.
#[test]
fn an_unreadable_summary_is_left_out_and_named() {
    let tmp = tempfile::tempdir().unwrap();
    copy_dir(Path::new("tests/fixtures/report"), tmp.path());
    std::fs::create_dir_all(tmp.path().join("old")).unwrap();
    std::fs::write(
        tmp.path().join("old/summary.json"),
        r#"{ "kind": "saos", "all_pass": true }"#,
    )
    .unwrap();
    let w = rheo::report::write(tmp.path()).unwrap();
    assert_eq!((w.entries, w.skipped.len()), (2, 1));
    let md = std::fs::read_to_string(&w.markdown).unwrap();
    assert!(md.contains("Left out") && md.contains("old"), "{md}");
}

/// Results from a dirty tree, or from two builds, are flagged at the top of the report.
#[test]
fn mixed_or_dirty_provenance_is_flagged() {
    let tmp = tempfile::tempdir().unwrap();
    copy_dir(Path::new("tests/fixtures/report"), tmp.path());
    let f = tmp.path().join("saos_ok/summary.json");
    let text = std::fs::read_to_string(&f).unwrap().replace(
        r#""commit": "fixture", "dirty": false, "diff_hash": null"#,
        r#""commit": "fixture", "dirty": true, "diff_hash": "00ff00ff00ff00ff""#,
    );
    std::fs::write(&f, text).unwrap();
    let w = rheo::report::write(tmp.path()).unwrap();
    let md = std::fs::read_to_string(&w.markdown).unwrap();
    let warning = md
        .lines()
        .find(|l| l.starts_with("PROVENANCE WARNING"))
        .unwrap();
    assert!(
        warning.contains("saos_ok") && warning.contains("DIRTY"),
        "{warning}"
    );
}

#[test]
fn html_is_self_contained() {
    let (_tmp, _md, html) = fixture_report();
    for remote in ["http://", "https://", "<script", "<link", "src=\""] {
        // SVG's own namespace URI is not a fetch.
        let count = html.matches(remote).count();
        let namespaces = if remote == "http://" {
            html.matches("xmlns=\"http://www.w3.org/2000/svg\"").count()
        } else {
            0
        };
        assert_eq!(count, namespaces, "html refers to {remote}");
    }
}

#[test]
fn check_constructors_apply_their_tolerance() {
    let c = Check::relative("x", Some(1.04), 1.0, 0.05);
    assert!(c.verdict == Verdict::Pass && (c.error.unwrap() - 0.04).abs() < 1e-12);
    assert_eq!(
        Check::relative("x", Some(1.06), 1.0, 0.05).verdict,
        Verdict::Fail
    );
    // A failed run has no measured value and does not pass.
    let f = Check::relative("x", None, 1.0, 0.05);
    assert!(f.verdict == Verdict::Fail && f.error.is_none());
    assert_eq!(
        Check::relative("x", Some(f64::NAN), 1.0, 0.05).verdict,
        Verdict::Fail
    );
}

/// Two tiny experiments end to end: run them, report them, find their tables and plots.
#[test]
fn tiny_experiments_end_to_end() {
    let tmp = tempfile::tempdir().unwrap();
    let tg = tmp.path().join("tg.json");
    std::fs::write(
        &tg,
        r#"{ "name": "tiny-tg", "reynolds": 100, "particles": 16, "t_end": 0.02 }"#,
    )
    .unwrap();
    let saos = tmp.path().join("saos.json");
    std::fs::write(
        &saos,
        r#"{ "name": "tiny-saos", "dimension": 2, "fluid": { "density": 1.0, "viscosity": 0.1 },
             "box": { "length": [1.0, 1.0], "particles": [16, 16] },
             "saos": { "amplitude": 0.5, "omega": [10.0], "periods": 2, "transient_periods": 1 } }"#,
    )
    .unwrap();
    let root = tmp.path().join("reports");
    for (cmd, file, out) in [
        ("taylor-green", &tg, "tiny-tg"),
        ("sweep", &saos, "tiny-saos"),
    ] {
        let o = common::rheo(&[
            cmd,
            file.to_str().unwrap(),
            "--quiet",
            "--out",
            root.join(out).to_str().unwrap(),
        ]);
        // Coarse on purpose: the checks may fail (exit 1), the runs must finish.
        assert!(
            matches!(o.status.code(), Some(0 | 1)),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(common::summary(&root.join(out)).cost.failed, 0);
    }
    let w = rheo::report::write(&root).unwrap();
    assert_eq!(w.entries, 2);
    let html = std::fs::read_to_string(&w.html).unwrap();
    for needle in [
        "tiny-tg (taylor_green)",
        "tiny-saos (saos)",
        "taylor_green.csv",
        "saos.csv",
        "tiny-tg/decay.svg",
        "tiny-saos/moduli.svg",
        "Taylor-Green: max|u|",
        "G'' = mu*omega at omega = 10",
    ] {
        let found = html.contains(needle) || html.contains(&rheo::report::html::esc(needle));
        assert!(found, "report lacks {needle}");
    }
    assert_eq!(html.matches("<svg").count(), 2);
}
