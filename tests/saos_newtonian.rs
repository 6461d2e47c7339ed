//! Newtonian SAOS on a file unlike the bundled one: G″ = μω within 1% and |G′| ≤ 0.5% |G*| (the
//! default check tolerances: what the method achieves with margin) over a decade of frequency,
//! with every output written. The errors are computed here from the table's moduli and this
//! file's μ and ω, not taken from the code's own verdict.

mod common;

use common::columns;

use std::path::Path;

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn newtonian_sweep_matches_g_loss_mu_omega_over_a_decade() {
    let dir = tempfile::tempdir().unwrap();
    let (mu, rho) = (0.2, 1.5);
    let file = write(
        dir.path(),
        "newt.json",
        r#"{
          "name": "newtonian-check",
          "dimension": 2,
          "fluid": { "density": 1.5, "viscosity": 0.2 },
          "box": { "length": [0.8, 0.8], "particles": [32, 32] },
          "saos": { "amplitude": 0.3, "omega": [2.0, 6.0, 20.0], "periods": 4, "transient_periods": 2 }
        }"#,
    );
    let out = dir.path().join("out");
    let o = common::run("sweep", &file, &out, &[]);
    println!("{}", String::from_utf8_lossy(&o.stdout));
    let csv = std::fs::read_to_string(out.join("saos.csv")).unwrap();
    let rows = columns(&csv, &["omega", "G_loss", "G_storage"]);
    assert_eq!(rows.len(), 3);
    let l = 2.0 * std::f64::consts::PI / 0.8;
    for r in &rows {
        let (w, g_loss, g_storage) = (r[0], r[1], r[2]);
        let loss_error = g_loss / (mu * w) - 1.0;
        let storage_error = g_storage / (mu * w);
        println!(
            "omega {w}: G'' error {:+.3}%, G'/|G*| {:+.3}% (inertia rho w^2/l^2 = {:.3e})",
            100.0 * loss_error,
            100.0 * storage_error,
            rho * w * w / (l * l)
        );
        assert!(
            loss_error.abs() <= 0.01,
            "omega {w}: G'' error {loss_error}"
        );
        assert!(
            storage_error.abs() <= 0.005,
            "omega {w}: G' error {storage_error}"
        );
    }
    // The same held for the code: every check passed, and the exit code says so.
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = common::summary(&out);
    assert_eq!(summary.checks.len(), 6);
    for c in &summary.checks {
        let (e, t) = (c.error.unwrap(), c.tolerance.unwrap());
        assert!(e.abs() <= t, "{}: {e} > {t}", c.check);
        // Each frequency settled, so no check carries the drifting-response note.
        assert!(
            !c.note.as_deref().unwrap_or("").contains("not steady"),
            "{c:?}"
        );
    }
    // Defaults are filled in: the parsed config records the kernel and solver actually used.
    assert_eq!(summary.config["kernel"]["h_over_dx"], 1.5);
    assert_eq!(summary.config["checks"]["g_loss_relative"], 0.01);
    assert_eq!(summary.config["checks"]["g_storage_relative"], 0.005);
    for col in [
        "tan_delta",
        "i3_over_i1",
        "us_per_particle_step",
        "ppe_iterations_mean",
    ] {
        assert!(
            csv.lines().next().unwrap().split(',').any(|c| c == col),
            "missing column {col}"
        );
    }
    for f in [
        "saos.parquet",
        "moduli.svg",
        "moduli.png",
        "summary.json",
        "series/omega_6.csv",
    ] {
        assert!(out.join(f).exists(), "missing {f}");
    }
}

/// A PIF sweep has no analytic reference: its summary lists no check that can fail, its rows
/// say "no reference", and the exit code (with or without `--check`) agrees with the summary.
#[test]
fn a_pif_sweep_is_judged_by_the_same_checks_as_its_summary() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(
        dir.path(),
        "pif.json",
        r#"{
          "name": "pif-sweep",
          "dimension": 2,
          "fluid": { "density": 1.0, "viscosity": 0.1, "pif": { "strength": 0.003, "range": 0.06, "ratio": 3 } },
          "box": { "length": [1.0, 1.0], "particles": [24, 24] },
          "saos": { "amplitude": 0.5, "omega": [10.0], "periods": 2, "transient_periods": 1, "max_transient_periods": 3 }
        }"#,
    );
    let out = dir.path().join("out");
    let o = common::run("sweep", &file, &out, &["--check"]);
    let summary = common::summary(&out);
    assert!(!summary.checks.is_empty());
    assert!(summary
        .checks
        .iter()
        .all(|c| c.verdict == rheo::results::Verdict::NoReference));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let csv = std::fs::read_to_string(out.join("saos.csv")).unwrap();
    assert!(csv.contains("no reference"), "{csv}");
}

/// A run whose periods never agree within the tolerance is measured after
/// `max_transient_periods` all the same; its table row and every one of its checks say that
/// the moduli are of a drifting response (a tolerance of 1e-12 cannot be met by the period
/// fits of a 16² sweep, whose noise is far above it).
#[test]
fn an_unsettled_run_is_flagged_in_its_checks() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(
        dir.path(),
        "drift.json",
        r#"{
          "name": "drift",
          "dimension": 2,
          "fluid": { "density": 1.0, "viscosity": 0.1 },
          "box": { "length": [1.0, 1.0], "particles": [16, 16] },
          "saos": { "amplitude": 0.3, "omega": [10.0], "periods": 2, "transient_periods": 1,
                    "max_transient_periods": 2, "steady_tolerance": 1e-12 }
        }"#,
    );
    let out = dir.path().join("out");
    common::run("sweep", &file, &out, &[]);
    let csv = std::fs::read_to_string(out.join("saos.csv")).unwrap();
    let rows = columns(&csv, &["transient_periods"]);
    assert_eq!(rows, vec![vec![2.0]], "{csv}");
    assert!(csv.contains(",false,"), "{csv}");
    let summary = common::summary(&out);
    assert!(!summary.checks.is_empty());
    for c in &summary.checks {
        let note = c.note.as_deref().unwrap_or("");
        assert!(note.contains("not steady"), "{c:?}");
        assert!(note.contains("saos.steady_tolerance = "), "{note}");
    }
}

/// The fourth-order viscous Laplacian (`solver.fourth_order_viscous`, Crank–Nicolson on
/// −M − γh² M²): a 32² sweep, whose shear wave the quadratic-exact operator sees with a
/// viscosity deficit of about 0.46% (the lattice symbol's γ(kh)², kh = 0.29), must give
/// G″ = μω within 0.06% at ω = 2 and 20 (measured −0.036% at both: the symbol's next term and
/// the sheared lattice), with G′/(μω) as large as the default's (the term centred in time adds
/// no phase), and its error at most 0.15 of the default's on the same file (measured −0.495%).
#[test]
fn the_fourth_order_viscous_laplacian_removes_the_g_loss_deficit() {
    let dir = tempfile::tempdir().unwrap();
    let (mu, omegas) = (0.2, [2.0, 20.0]);
    let sweep = |fourth: bool| -> Vec<(f64, f64)> {
        let file = write(
            dir.path(),
            &format!("fourth_{fourth}.json"),
            &format!(
                r#"{{
          "name": "fourth-{fourth}",
          "dimension": 2,
          "fluid": {{ "density": 1.5, "viscosity": 0.2 }},
          "box": {{ "length": [0.8, 0.8], "particles": [32, 32] }},
          "saos": {{ "amplitude": 0.3, "omega": [2.0, 20.0], "periods": 4, "transient_periods": 2 }},
          "solver": {{ "fourth_order_viscous": {fourth} }}
        }}"#
            ),
        );
        let out = dir.path().join(format!("out_{fourth}"));
        let o = common::run("sweep", &file, &out, &[]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let csv = std::fs::read_to_string(out.join("saos.csv")).unwrap();
        let rows = columns(&csv, &["omega", "G_loss", "G_storage"]);
        assert_eq!(rows.len(), omegas.len());
        rows.iter()
            .map(|r| (r[1] / (mu * r[0]) - 1.0, r[2] / (mu * r[0])))
            .collect()
    };
    let (plain, fourth) = (sweep(false), sweep(true));
    for (k, w) in omegas.iter().enumerate() {
        let ((e0, s0), (e4, s4)) = (plain[k], fourth[k]);
        println!(
            "omega {w}: G'' error {:+.4}% (default {:+.4}%), G'/|G*| {:+.4}% (default {:+.4}%)",
            100.0 * e4,
            100.0 * e0,
            100.0 * s4,
            100.0 * s0
        );
        assert!(e4.abs() <= 6e-4, "omega {w}: G'' error {e4}");
        assert!(e4.abs() <= 0.15 * e0.abs(), "omega {w}: {e4} against {e0}");
        assert!(
            (s4 - s0).abs() <= 0.1 * s0.abs().max(1e-5),
            "omega {w}: G' {s4} against {s0}"
        );
    }
}
