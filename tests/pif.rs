//! The PIF pair law (physics.md, "Particle interaction force").

mod common;

use rheo::engine::domain::Vect;
use rheo::physics::pif::Pif;
use rheo::physics::ForceModel;

const LAW: Pif = Pif {
    strength: 0.7,
    range: 0.03,
    ratio: 2.5,
    mass: 1e-4,
};

#[test]
fn pair_law_has_its_peaks_crossing_and_range() {
    let (s, x2, phi) = (LAW.strength, LAW.range, LAW.ratio);
    let q = LAW.q();
    assert!(
        (LAW.pair_force(0.0) - phi * s).abs() < 1e-12 * s,
        "f(0) = φS"
    );
    assert!((LAW.pair_force(q) + s).abs() < 1e-12 * s, "f(q) = −S");
    assert!(
        LAW.pair_force(LAW.zero_crossing()).abs() < 1e-12 * s,
        "f(x1) = 0"
    );
    // Continuous at x2 and zero beyond; −S is the minimum and φS the maximum on [0, x2].
    assert!(LAW.pair_force(x2 * (1.0 - 1e-9)).abs() < 1e-6 * s);
    assert_eq!(LAW.pair_force(x2 * (1.0 + 1e-9)), 0.0);
    let scan: Vec<f64> = (0..=10_000)
        .map(|k| LAW.pair_force(x2 * k as f64 / 1e4))
        .collect();
    let min = scan.iter().cloned().fold(f64::INFINITY, f64::min);
    let max = scan.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!((min + s).abs() < 1e-6 * s && (max - phi * s).abs() < 1e-12 * s);
    // The slope at x2 is the stiffness used by the time-step limit.
    let e = 1e-9 * x2;
    let slope = (LAW.pair_force(x2) - LAW.pair_force(x2 - e)) / e;
    assert!((slope / LAW.stiffness() - 1.0).abs() < 1e-5, "{slope}");
}

#[test]
fn pair_forces_conserve_momentum() {
    let c = common::cloud::<2>(40, 1.5, 0.01, 0.05);
    let law = Pif {
        range: 2.0 * c.kernel.h * 0.9,
        mass: c.volume,
        ..LAW
    };
    let vel = vec![Vect::<2>::zeros(); c.pos.len()];
    let ctx = rheo::physics::ForceContext {
        pos: &c.pos,
        vel: &vel,
        pairs: &c.pairs,
        volume: c.volume,
        density: 1.0,
        t: 0.0,
        kernel: &c.kernel,
        l0: c.l0,
        surface: None,
        shepard_gradient: None,
    };
    let mut acc = vec![Vect::<2>::zeros(); c.pos.len()];
    ForceModel::<2>::add_acceleration(&law, &ctx, &mut acc);
    let total: Vect<2> = acc.iter().sum();
    let scale: f64 = acc.iter().map(|a| a.norm()).sum();
    assert!(scale > 0.0);
    assert!(
        total.norm() < 1e-12 * scale,
        "Σ F = {total:?} of Σ|F| = {scale}"
    );
}

/// Φ(r) = ∫_r^x2 f(s) ds, the pair potential of the law (energy).
fn potential(law: &Pif, r: f64) -> f64 {
    if r >= law.range {
        return 0.0;
    }
    let q = law.q();
    let p = (law.range - q).powi(2);
    law.strength * (((law.range - q).powi(3) - (r - q).powi(3)) / (3.0 * p) - (law.range - r))
}

/// A PIF fluid released at rest from a 1%-jittered square lattice (24², S = 1e-3, x2 ≈ 2h,
/// φ = 3, μ = 0.1) for 1000 steps. The square lattice is not an equilibrium of the pair force,
/// so the fluid does not stay still: it slides toward a lower PIF energy. What must hold is
/// the mechanics of a viscous fluid with a conservative pair force: the mechanical energy
/// E_k + U_PIF never rises (viscosity only removes it, pressure does no work on a
/// divergence-free flow), so E_k stays below the potential energy released, U0 − U; and the
/// momentum-conserving pressure gradient keeps the total momentum at round-off.
#[test]
fn pif_fluid_released_at_rest_only_loses_mechanical_energy() {
    use rheo::engine::isph::{Fluid, Simulation, SimulationBuilder};
    use rheo::engine::settings::{
        GradientForm, MomentCorrection, ProjectionPositions, SolverSettings,
    };
    let c = common::cloud::<2>(24, 1.5, 0.01, 0.01);
    let mut s = SolverSettings {
        pressure_gradient: GradientForm::SymmetricProduct,
        ..Default::default()
    };
    // Shifting moves particles without a force, which would change U outside the mechanics.
    s.shifting.enabled = false;
    // The raw difference-form projection gradient: the kernel-corrected one is not
    // antisymmetric pair by pair, and its momentum error (|P| = 2.5e-3 M u_rms after 50 steps
    // here, ARCHITECTURE.md) would hide the pair force's own conservation, which this tests.
    s.kernel_correction = false;
    // Likewise the consistent viscous Laplacian's deferred defect (measured |P| = 3.4e-7
    // against M u_rms = 1.1e-4 after 50 steps): the symmetric matrix conserves momentum.
    // (Said here so the test keeps its meaning whatever the default.)
    s.moment_correction = MomentCorrection::Off;
    // And the mid-step pressure (the default): each particle's ∇p is mapped by its own
    // (I + Δt/2 ∇u)ᵀ, so the pair terms no longer cancel (measured |P| = 8.7e-11 against
    // M u_rms = 6.4e-5 after 250 steps); at x* the projection gradient is antisymmetric.
    s.projection_positions = ProjectionPositions::Advected;
    let law = Pif {
        strength: 1e-3,
        range: 2.0 * c.kernel.h * 0.999,
        ratio: 3.0,
        mass: c.volume,
    };
    let forces: Vec<Box<dyn ForceModel<2>>> = vec![Box::new(law)];
    let fluid = Fluid {
        density: 1.0,
        viscosity: 0.1,
    };
    let mut sim = SimulationBuilder::new(c.domain, c.pos.clone(), c.l0, c.kernel.h, fluid)
        .settings(s)
        .forces(forces)
        .build();
    let energy = |sim: &mut Simulation<2>| -> f64 {
        sim.update_pairs();
        let p = sim.pairs();
        let u: f64 = (0..sim.len())
            .flat_map(|i| p.range(i))
            .map(|k| 0.5 * potential(&law, p.rij[k].norm()))
            .sum();
        u
    };
    let u0 = energy(&mut sim);
    let mut previous = 0.0f64;
    let mut released = 0.0;
    for step in 1..=1000 {
        let dt = sim.limits(0.0).min().min(0.01);
        sim.step(dt).expect("the PIF fluid stays stable");
        if step % 50 == 0 {
            let ek = sim.kinetic_energy();
            released = u0 - energy(&mut sim);
            let mechanical = ek - released;
            // Round-off allowance: 1e-9 of the potential energy scale |U0|.
            assert!(
                mechanical <= previous + 1e-9 * u0.abs(),
                "step {step}: E_k + U − U0 rose from {previous:.4e} to {mechanical:.4e}"
            );
            assert!(
                ek <= released,
                "step {step}: E_k {ek:.3e} exceeds the released {released:.3e}"
            );
            previous = mechanical;
            let momentum: Vect<2> = sim.vel().iter().sum::<Vect<2>>() * law.mass;
            let scale =
                law.mass * sim.len() as f64 * (2.0 * ek / (law.mass * sim.len() as f64)).sqrt();
            assert!(
                momentum.norm() <= 1e-6 * scale,
                "step {step}: |P| = {:.3e} against M u_rms = {scale:.3e}",
                momentum.norm()
            );
        }
    }
    assert!(
        released > 0.0,
        "the fluid relaxed: U fell by {released:.3e}"
    );
}

/// The mechanical pressure the static drop adds to the PPE pressure: inside a drop cut from
/// the lattice, the measured pair virial equals the lattice sum Σ_j r_j f(r_j) / (2 d V) over
/// one particle's lattice partners, the exact virial of an infinite lattice.
#[test]
fn drop_virial_pressure_is_the_lattice_sum() {
    let text = r#"{"name": "t", "dimension": 2,
        "fluid": {"density": 1.2, "viscosity": 0.05,
                  "pif": {"strength": 0.002, "range": 0.027, "ratio": 2.0}},
        "surface_tension": {"model": "none"},
        "droplet": {"radius": 0.2, "spacing": 0.01, "box": 1.0},
        "kernel": {"h_over_dx": 1.5}}"#;
    let exp = common::droplet(text);
    let mut sim = rheo::protocols::droplet::build::<2>(&exp, 0.2, false);
    sim.update_pairs();
    let c = rheo::protocols::droplet::centre(&sim);
    let measured = sim.virial_pressure(|i| (sim.pos()[i] - c).norm() < 0.1);
    let l0 = 0.01;
    let law = Pif {
        strength: 0.002,
        range: 0.027,
        ratio: 2.0,
        mass: 1.2 * l0 * l0,
    };
    let mut sum = 0.0;
    for a in -5i32..=5 {
        for b in -5i32..=5 {
            let r = l0 * ((a * a + b * b) as f64).sqrt();
            if r > 0.0 {
                sum += r * law.pair_force(r);
            }
        }
    }
    let lattice = sum / (2.0 * 2.0 * l0 * l0);
    println!(
        "virial pressure {measured:.6e}, lattice sum {lattice:.6e}, continuum guess {:.6e}",
        law.virial_pressure(2, 1.0 / (l0 * l0))
    );
    assert!(lattice < 0.0, "this law is cohesive at the lattice spacing");
    assert!(
        (measured / lattice - 1.0).abs() < 1e-9,
        "measured {measured} against {lattice}"
    );
}
