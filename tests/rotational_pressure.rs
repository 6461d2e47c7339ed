//! The rotational pressure (`solver.rotational_pressure`): p − (νΔt/2)∇²p, the pressure whose
//! gradient the Crank–Nicolson step applies.

use rheo::engine::domain::{PeriodicBox, Vect};
use rheo::engine::isph::{Fluid, SimulationBuilder};
use rheo::engine::settings::{Shifting, SolverSettings};
use rheo::protocols::taylor_green::exact;
use rheo::scenes::lattice::lattice;
use rheo::scenes::taylor_green::velocity;
use std::f64::consts::PI;

/// Density (mass/length²) and viscosity (mass/time) of the vortex: ν = μ/ρ = 0.01 (Re 100), with
/// ρ ≠ 1 so that the correction's ν is told from μ.
const DENSITY: f64 = 2.0;
const VISCOSITY: f64 = 0.02;

/// One Taylor–Green step (64², h = 1.5 L0, U = 1 in the unit box, Δt = 4e-3, unshifted) with
/// the rotational pressure on or off: the pressures (less their means) and the end positions.
fn one_step(rotational_pressure: bool) -> (Vec<f64>, Vec<[f64; 2]>) {
    let settings = SolverSettings {
        rotational_pressure,
        shifting: Shifting {
            enabled: false,
            ..Shifting::default()
        },
        ..SolverSettings::default()
    };
    let domain = PeriodicBox::new(Vect::<2>::new(1.0, 1.0));
    let (pos, l0) = lattice(&domain, [64, 64]);
    let vel = pos.iter().map(|r| velocity(r, 1.0, 1.0)).collect();
    let fluid = Fluid {
        density: DENSITY,
        viscosity: VISCOSITY,
    };
    let mut sim = SimulationBuilder::new(domain, pos, l0, 1.5 * l0, fluid)
        .settings(settings)
        .velocities(vel)
        .build();
    sim.step(4e-3).expect("a step");
    let mean = sim.pressure().iter().sum::<f64>() / sim.len() as f64;
    (
        sim.pressure().iter().map(|p| p - mean).collect(),
        sim.pos().iter().map(|r| [r[0], r[1]]).collect(),
    )
}

/// Both runs solve the same PPE from the same start (the first step's guess is p = 0), so
/// their difference is the correction −(νΔt/2) L p alone. Exact reference: the vortex's
/// pressure p = −ρ(cos 4πx + cos 4πy)/4 · e^{2bt} has ∇²p = −(4π)² p, so the correction is
/// +(νΔt/2)(4π)² p_exact (0.32% of p here; μ in place of ν would double it). The tolerance is what the SPH Laplacian of the
/// computed pressure achieves on this lattice, the computed p's error and the operator's
/// together: measured 2.1% in L1 (a wrong sign gives 200%, a missing ½ 100%).
#[test]
fn the_rotational_pressure_adds_the_viscous_laplacian_of_the_pressure() {
    let ((plain, pos), (rotated, _)) = (one_step(false), one_step(true));
    let (nu, dt) = (VISCOSITY / DENSITY, 4e-3);
    let factor = 0.5 * nu * dt * (4.0 * PI).powi(2);
    let (mut err, mut norm) = (0.0, 0.0);
    for i in 0..plain.len() {
        let expected = factor * DENSITY * exact(pos[i], nu, dt).2;
        err += (rotated[i] - plain[i] - expected).abs();
        norm += expected.abs();
    }
    let relative = err / norm;
    println!("L1 error of the correction against (νΔt/2)(4π)² p_exact: {relative:.4}");
    assert!(relative < 0.03, "{relative}");
}
