//! Bad droplet experiments are refused before any simulation (exit code 2), naming the field;
//! a drop that blows up is marked failed with a diagnostic.

mod common;

use common::refusal::{experiment, refused_by, DROP};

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
fn radii_must_be_distinct_positive_and_belong_to_a_static_study() {
    refused_by(
        "droplet",
        &DROP.replace("\"box\": 1.0", "\"box\": 1.0, \"radii\": [0.15, 0.2, 0.15]"),
        "droplet.radii[2]",
        "repeats droplet.radii[0]",
    );
    // The radius sets a study's resolution (R/L0) even when radii lists the runs.
    refused_by(
        "droplet",
        &DROP.replace(
            "\"radius\": 0.2, \"spacing\": 0.01, \"box\": 1.0",
            "\"radius\": -5, \"spacing\": 0.01, \"box\": 1.0, \"radii\": [0.15]",
        ),
        "droplet.radius",
        "must not be negative",
    );
    refused_by(
        "oscillate",
        &DROP.replace("\"box\": 1.0", "\"box\": 1.0, \"radii\": [0.2, -1]"),
        "droplet.radii",
        "one radius",
    );
}

#[test]
fn a_drop_without_viscosity_is_refused() {
    refused_by(
        "oscillate",
        &DROP.replace("\"viscosity\": 0.05", "\"viscosity\": 0"),
        "fluid.viscosity",
        "runs away",
    );
}

#[test]
fn an_ellipse_turned_beyond_a_quarter_turn_is_refused() {
    refused_by(
        "oscillate",
        &DROP.replace("\"amplitude\": 0.05", "\"amplitude\": 0.05, \"angle\": 135"),
        "oscillation.perturbation.angle",
        "[-90, 90] degrees",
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
fn bad_relaxation_and_exact_theory_tolerances_are_refused() {
    let with =
        |extra: &str| DROP.replace("\"periods\": 2 }", &format!("\"periods\": 2 }}, {extra}"));
    refused_by(
        "droplet",
        &with(r#""equilibrium": { "initial_ellipse": 0.5 }"#),
        "equilibrium.initial_ellipse",
        "(0, 0.3]",
    );
    refused_by(
        "droplet",
        &with(r#""equilibrium": { "initial_ellipse": -0.1 }"#),
        "equilibrium.initial_ellipse",
        "(0, 0.3]",
    );
    refused_by(
        "droplet",
        &with(r#""checks": { "relaxation_relative": 0 }"#),
        "checks.relaxation_relative",
        "positive",
    );
    refused_by(
        "oscillate",
        &with(r#""checks": { "damping_relative": -0.03 }"#),
        "checks.damping_relative",
        "not be negative",
    );
    refused_by(
        "oscillate",
        &with(r#""free_surface": { "pressure_at": "middle" }"#),
        "free_surface.pressure_at",
        "unknown variant",
    );
    refused_by(
        "oscillate",
        &with(r#""free_surface": { "threshold": 0.9, "hysteresis": 0.2 }"#),
        "free_surface.hysteresis",
        "must lie in [0, 1 − threshold]",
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
    refused_by(
        "droplet",
        &DROP.replace("\"box\": 1.0", "\"box\": 1.0, \"packing\": \"honeycomb\""),
        "droplet.packing",
        "unknown variant",
    );
    refused_by(
        "oscillate",
        &DROP.replace(
            "\"amplitude\": 0.05",
            "\"amplitude\": 0.05, \"start\": \"carved\"",
        ),
        "oscillation.perturbation",
        "unknown variant",
    );
}

#[test]
fn a_hexagonal_packing_in_3d_is_refused() {
    refused_by(
        "oscillate",
        &DROP
            .replace("\"dimension\": 2", "\"dimension\": 3")
            .replace("\"box\": 1.0", "\"box\": 1.0, \"packing\": \"hexagonal\""),
        "droplet.packing",
        "2D lattice",
    );
}

/// The hard case: high σ, nearly inviscid (σ = 50, μ = 1e-4). Both radii break down, each stops
/// with the runaway diagnostic, and both rows are in the table.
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
    let o = common::run("droplet", &file, &out, &[]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let summary = common::summary(&out);
    assert_eq!(summary.cost.runs, 2);
    assert_eq!(summary.cost.failed, 2, "both radii must break down");
    let csv = std::fs::read_to_string(out.join("static.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert_eq!(csv.matches(",failed,").count(), 2, "{csv}");
    assert!(csv.matches("runaway").count() >= 2, "{csv}");
    assert!(!csv.to_lowercase().contains("nan"), "{csv}");
}
