//! Projection sweeps (`solver.projection_sweeps`): the residual divergence one PPE solve leaves
//! and what the sweeps take off it.

use rheo::engine::operators::{corrected_divergence, gradient_correction};
use rheo::engine::settings::{ProjectionPositions, Shifting, SolverSettings};
use rheo::scenes::taylor_green;

/// ‖D u^{n+1}‖₂ / ‖u^{n+1}‖₂·L0 after one unshifted Taylor–Green step (32², Δt = 4e-3, Re 100,
/// operators at x* without the mid-step map, so u^{n+1} = u* − Δt G p exactly), measured with
/// the corrected divergence on the step's own pairs.
fn divergence_left_by(sweeps: usize) -> f64 {
    divergence_left(
        SolverSettings {
            projection_sweeps: sweeps,
            ..unshifted_at_x_star()
        },
        1,
        4e-3,
    )
}

/// The settings of `divergence_left_by`: operators at x*, no mid-step map, no shifting.
fn unshifted_at_x_star() -> SolverSettings {
    SolverSettings {
        projection_positions: ProjectionPositions::Advected,
        shifting: Shifting {
            enabled: false,
            ..Shifting::default()
        },
        ..SolverSettings::default()
    }
}

/// The relative divergence of `divergence_left_by` after `steps` steps of `dt` with `settings`.
fn divergence_left(settings: SolverSettings, steps: usize, dt: f64) -> f64 {
    let mut sim = taylor_green::simulation(32, 100.0, 1.5, settings);
    for _ in 0..steps {
        sim.step(dt).expect("a step");
    }
    let (pairs, volume) = (sim.pairs(), sim.volume());
    let mut corr = Vec::new();
    gradient_correction(pairs, volume, &mut corr);
    let mut div = vec![0.0; sim.len()];
    corrected_divergence(pairs, volume, &corr, sim.vel(), &mut div);
    let norm = |x: &mut dyn Iterator<Item = f64>| x.map(|v| v * v).sum::<f64>().sqrt();
    let u = norm(&mut sim.vel().iter().map(|v| v.norm()));
    norm(&mut div.iter().copied()) * sim.l0() / u
}

/// One PPE solve leaves u^{n+1} divergent (its matrix is the SPH Laplacian, not the divergence
/// of the gradient); the first projection sweep solves for that residual and cuts it 16-fold
/// on this lattice (3.7e-4 → 2.2e-5), after which it stays at 2.5% of the single solve's
/// (9.0e-6 after three): the part of D u* that D·G does not reach, which the sweeps leave.
#[test]
fn projection_sweeps_make_the_velocity_discretely_divergence_free() {
    let left: Vec<f64> = (0..4).map(divergence_left_by).collect();
    println!("relative divergence after 0..3 sweeps: {left:?}");
    assert!(left[1] < 0.1 * left[0], "first sweep: {left:?}");
    assert!(left[3] < 0.04 * left[0], "three sweeps: {left:?}");
    assert!(left[3] <= left[1] * 1.0001, "later sweeps: {left:?}");
}

/// The incremental projection's one solve predicts with the (Shepard-averaged) pressure of the
/// step before, so it leaves (L − D·G)(p^{n+1} − p̃) Δt/ρ, set by the pressure's change over a
/// step rather than the pressure. Measured at t = 0.048 (12, 24, 48, 96 steps of 4e-3 … 5e-4):
/// the plain solve leaves 3.77e-4, 1.90e-4, 9.88e-5, 5.60e-5 (first order), the incremental one
/// 4.74e-5, 3.22e-5, 3.07e-5, 3.05e-5: 13% of the plain at 4e-3, then a floor that does not
/// fall with Δt (with p̃ = p^n, unaveraged, the same: 5.04e-5 … 3.04e-5). The floor is a
/// divergence that neither the increment nor the sweeps reach: three sweeps leave 3.03e-5,
/// 3.04e-5, 3.04e-5 at 4e-3, 1e-3, 5e-4. It is the same at Δt and Δt/2, so it cancels from the
/// time error, which step halving measures second order (tests/taylor_green.rs). The first step has no old pressure
/// (p^0 = 0) and is the plain solve.
#[test]
fn the_incremental_projection_leaves_the_pressure_change_undivergent() {
    let at = |incremental_projection: bool, steps: usize, dt: f64| {
        divergence_left(
            SolverSettings {
                incremental_projection,
                ..unshifted_at_x_star()
            },
            steps,
            dt,
        )
    };
    assert_eq!(at(false, 1, 4e-3), at(true, 1, 4e-3), "the first step");
    let coarse = (at(false, 12, 4e-3), at(true, 12, 4e-3));
    let fine = (at(false, 48, 1e-3), at(true, 48, 1e-3));
    println!("relative divergence at t = 0.048, (plain, incremental): Δt = 4e-3 {coarse:?}, 1e-3 {fine:?}");
    let plain_order = (coarse.0 / fine.0).log2() / 2.0;
    assert!(
        (0.9..1.1).contains(&plain_order),
        "plain: order {plain_order}"
    );
    assert!(coarse.1 < 0.2 * coarse.0, "Δt = 4e-3: {coarse:?}");
    assert!(fine.1 < 0.5 * fine.0, "Δt = 1e-3: {fine:?}");
}
