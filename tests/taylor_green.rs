//! Taylor–Green vortex: kinetic-energy decay rate against the exact 2b = −16π²ν (1×1 periodic box).

use rheo::engine::settings::SolverSettings;
use rheo::scenes::taylor_green;

/// Least-squares slope of ln E(t): the measured energy decay rate (1/time).
fn decay_rate(samples: &[(f64, f64)]) -> f64 {
    let n = samples.len() as f64;
    let (st, sy) = samples
        .iter()
        .fold((0.0, 0.0), |(a, b), &(t, e)| (a + t, b + e.ln()));
    let (mt, my) = (st / n, sy / n);
    let (num, den) = samples.iter().fold((0.0, 0.0), |(a, b), &(t, e)| {
        (a + (t - mt) * (e.ln() - my), b + (t - mt) * (t - mt))
    });
    num / den
}

fn run(re: f64, n: usize) -> (f64, f64) {
    // h = 1.5 L0 (28 neighbours). Measured with this code at 64², Re = 100: h = 1.3 L0 decays
    // 4.3% too fast, 1.5 L0 0.6%, 2.0 L0 9.8% too slow (particle noise energy); see README.
    let mut sim = taylor_green::simulation(n, re, 1.5, SolverSettings::default());
    let nu = 1.0 / re;
    let e0 = sim.kinetic_energy();
    let mut samples = vec![(0.0, e0)];
    while sim.kinetic_energy() > 0.5 * e0 {
        let dt = sim.limits(1.0).min();
        sim.step(dt).expect("Taylor–Green run stays stable");
        samples.push((sim.t, sim.kinetic_energy()));
    }
    let exact = 2.0 * taylor_green::decay_rate(nu, 1.0);
    (decay_rate(&samples), exact)
}

#[test]
fn energy_decay_rate_re100_within_2_percent() {
    let (measured, exact) = run(100.0, 64);
    let err = measured / exact - 1.0;
    println!(
        "Re=100: measured {measured:.5}, exact {exact:.5}, error {:.3}%",
        100.0 * err
    );
    assert!(err.abs() < 0.02, "decay-rate error {:.3}%", 100.0 * err);
}

#[test]
fn energy_decay_rate_re10_within_2_percent() {
    let (measured, exact) = run(10.0, 64);
    let err = measured / exact - 1.0;
    println!(
        "Re=10: measured {measured:.5}, exact {exact:.5}, error {:.3}%",
        100.0 * err
    );
    assert!(err.abs() < 0.02, "decay-rate error {:.3}%", 100.0 * err);
}
