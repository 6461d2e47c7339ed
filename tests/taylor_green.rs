//! Taylor–Green vortex: kinetic-energy decay rate against the exact 2b = −16π²ν (1×1 periodic box).

use rheo::config::KernelConfig;
use rheo::engine::settings::SolverSettings;
use rheo::scenes::taylor_green;
use rheo_analysis::fit::exponential_rate;

fn run(re: f64, n: usize) -> (f64, f64) {
    // The default settings, kernel included (h = 1.5 L0, chosen because 1.3 L0 decays 4.3% too
    // fast here; README).
    let h = KernelConfig::default().h_over_dx;
    let mut sim = taylor_green::simulation(n, re, h, SolverSettings::default());
    let nu = 1.0 / re;
    let e0 = sim.kinetic_energy();
    let (mut t, mut e) = (vec![0.0], vec![e0]);
    while sim.kinetic_energy() > 0.5 * e0 {
        let dt = sim.limits(1.0).min();
        sim.step(dt).expect("Taylor–Green run stays stable");
        t.push(sim.t());
        e.push(sim.kinetic_energy());
    }
    let exact = 2.0 * taylor_green::decay_rate(nu, 1.0);
    (exponential_rate(&t, &e).unwrap(), exact)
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
