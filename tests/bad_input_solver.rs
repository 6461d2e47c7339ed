//! Solver settings refused before any simulation (exit code 2), naming the field: unknown
//! choices, and the second-order options (projection sweeps, incremental projection, rotational
//! pressure, fourth-order viscosity, quadratic gradients) where they were not measured or do
//! not hold.

mod common;

use common::refusal::{refused_by, DROP};

/// The drop file `DROP` with a `solver` object of the JSON entries `entries` added.
fn drop_with_solver(entries: &str) -> String {
    let end = r#""kind": "ellipse", "amplitude": 0.05 }, "periods": 2 }"#;
    assert!(
        DROP.contains(end),
        "DROP no longer ends its perturbation with {end}"
    );
    DROP.replace(end, &format!("{end},\n  \"solver\": {{ {entries} }}"))
}

/// Where a step builds its operators is one of three names; another is refused by its path.
#[test]
fn an_unknown_projection_position_is_refused() {
    refused_by(
        "taylor-green",
        r#"{ "name": "t", "reynolds": 100, "particles": 16, "t_end": 0.1,
             "solver": { "projection_positions": "end" } }"#,
        "solver.projection_positions",
        "unknown variant",
    );
}

/// The shifting's speed is one of two names; another is refused by its path.
#[test]
fn an_unknown_shifting_speed_is_refused() {
    refused_by(
        "taylor-green",
        r#"{ "name": "t", "reynolds": 100, "particles": 16, "t_end": 0.1,
             "solver": { "shifting": { "speed": "fast" } } }"#,
        "solver.shifting.speed",
        "unknown variant",
    );
}

/// Projection sweeps are whole PPE solves: more than ten is refused, as is a negative count.
#[test]
fn too_many_projection_sweeps_are_refused() {
    refused_by(
        "taylor-green",
        r#"{ "name": "t", "reynolds": 100, "particles": 16, "t_end": 0.1,
             "solver": { "projection_sweeps": 11 } }"#,
        "solver.projection_sweeps",
        "at most 10",
    );
    refused_by(
        "taylor-green",
        r#"{ "name": "t", "reynolds": 100, "particles": 16, "t_end": 0.1,
             "solver": { "projection_sweeps": -1 } }"#,
        "solver.projection_sweeps",
        "invalid value",
    );
}

/// Step halving compares the run with one at exactly half its step: with CFL-chosen steps
/// (no `solver.dt`) there is no such run, so it is refused by name.
#[test]
fn step_halving_without_a_fixed_step_is_refused() {
    refused_by(
        "taylor-green",
        r#"{ "name": "t", "reynolds": 100, "particles": 16, "t_end": 0.1, "step_halving": true }"#,
        "step_halving",
        "fixed `solver.dt`",
    );
}

/// The incremental projection was measured in periodic boxes only and without projection
/// sweeps: a drop or a film asking for it, or a file asking for both, is refused by name.
#[test]
fn the_incremental_projection_is_refused_where_it_was_not_measured() {
    refused_by(
        "oscillate",
        &drop_with_solver(r#""incremental_projection": true"#),
        "solver.incremental_projection",
        "without a free surface",
    );
    refused_by(
        "film",
        r#"{ "name": "f", "dimension": 2, "fluid": { "density": 1.0, "viscosity": 0.05,
  "pif": { "strength": 0.03, "range": 0.06, "ratio": 3 } },
  "film": { "spacing": 0.03125, "thickness": [0.5], "width": [0.25] },
  "settle": { "duration": 1.0, "average_fraction": 0.5, "samples": 64 },
  "solver": { "incremental_projection": true } }"#,
        "solver.incremental_projection",
        "without a free surface",
    );
    refused_by(
        "taylor-green",
        r#"{ "name": "t", "reynolds": 100, "particles": 16, "t_end": 0.1,
  "solver": { "incremental_projection": true, "projection_sweeps": 2 } }"#,
        "solver.incremental_projection",
        "alternative to solver.projection_sweeps",
    );
}

/// The rotational pressure corrects for the Crank–Nicolson viscous solve and moves the
/// surface's p = 0: with an explicit viscosity or a free surface it is refused by name.
#[test]
fn the_rotational_pressure_is_refused_where_it_does_not_hold() {
    refused_by(
        "oscillate",
        &drop_with_solver(r#""rotational_pressure": true, "viscous_integration": "implicit""#),
        "solver.rotational_pressure",
        "without a free surface",
    );
    for solver in [
        r#""viscous_integration": "explicit""#,
        r#""viscous_operator": "central""#,
    ] {
        refused_by(
            "taylor-green",
            &format!(
                r#"{{ "name": "t", "reynolds": 100, "particles": 16, "t_end": 0.1,
  "solver": {{ "rotational_pressure": true, {solver} }} }}"#
            ),
            "solver.rotational_pressure",
            "Crank–Nicolson",
        );
    }
}

/// The fourth-order viscous correction corrects the moment-corrected Laplacian of a Newtonian
/// fluid in a periodic box: with a free surface, without the moment correction or the kernel
/// correction, with the central operator or with a polymer it is refused by name.
#[test]
fn the_fourth_order_viscous_correction_is_refused_where_it_does_not_hold() {
    refused_by(
        "oscillate",
        &drop_with_solver(r#""fourth_order_viscous": true"#),
        "solver.fourth_order_viscous",
        "without a free surface",
    );
    for solver in [
        r#""moment_correction": "off""#,
        r#""kernel_correction": false"#,
        r#""viscous_operator": "central", "viscous_integration": "explicit""#,
    ] {
        refused_by(
            "taylor-green",
            &format!(
                r#"{{ "name": "t", "reynolds": 100, "particles": 16, "t_end": 0.1,
  "solver": {{ "fourth_order_viscous": true, {solver} }} }}"#
            ),
            "solver.fourth_order_viscous",
            "moment-corrected",
        );
    }
    let polymer = std::fs::read_to_string(common::bundled("saos_oldroyd_b.json"))
        .unwrap()
        .replacen('{', r#"{ "solver": { "fourth_order_viscous": true },"#, 1);
    refused_by(
        "sweep",
        &polymer,
        "solver.fourth_order_viscous",
        "Newtonian",
    );
}

/// The quadratic fit replaces the corrected operators, so it is refused without them.
#[test]
fn a_quadratic_gradient_without_the_kernel_correction_is_refused() {
    refused_by(
        "taylor-green",
        r#"{ "name": "t", "reynolds": 100, "particles": 16, "t_end": 0.1,
             "solver": { "gradient_consistency": "quadratic", "kernel_correction": false } }"#,
        "solver.gradient_consistency",
        "kernel_correction",
    );
}

/// The central viscous operator has no implicit form: asking for both is refused by name.
#[test]
fn central_viscosity_with_implicit_integration_is_refused() {
    refused_by(
        "oscillate",
        &drop_with_solver(r#""viscous_operator": "central", "viscous_integration": "implicit""#),
        "solver.viscous_operator",
        "explicitly only",
    );
    // The consistent Laplacian corrects the Laplacian form only.
    refused_by(
        "oscillate",
        &drop_with_solver(r#""moment_correction": "viscous""#),
        "solver.moment_correction",
        "operator is central",
    );
}
