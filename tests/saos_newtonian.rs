//! Newtonian SAOS on a file unlike the bundled one: G″ = μω within 2% and |G′| ≤ 2% |G*| over a
//! decade of frequency, with every output written.

use std::path::Path;

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn newtonian_sweep_matches_g_loss_mu_omega_over_a_decade() {
    let dir = tempfile::tempdir().unwrap();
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
    let o = rheo::cli::sweep::run(&file, Some(&out), true).unwrap();
    assert_eq!(o.rows.len(), 3);
    for r in &o.rows {
        let (gl, gs) = (r.g_loss_rel_error.unwrap(), r.g_storage_rel_error.unwrap());
        println!(
            "omega {}: G'' error {:+.3}%, G'/|G*| {:+.3}%",
            r.run.omega,
            100.0 * gl,
            100.0 * gs
        );
        assert!(r.run.failure.is_none(), "{:?}", r.run.failure);
        assert!(gl.abs() <= 0.02, "omega {}: G'' error {gl}", r.run.omega);
        assert!(gs.abs() <= 0.02, "omega {}: G' error {gs}", r.run.omega);
        assert!(r.pass);
    }
    let csv = std::fs::read_to_string(out.join("saos.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4);
    for col in [
        "omega",
        "G_storage",
        "G_loss",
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
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["all_pass"], true);
    // Defaults are filled in: the parsed config records the kernel and solver actually used.
    assert_eq!(summary["config"]["kernel"]["h_over_dx"], 1.3);
}
