//! PISMF (Akinci et al. 2013; seed eqs. 58–61) on a drop of its own: it must hold the drop
//! together and produce a surface tension that grows with its coefficient γ.

mod common;

use rheo::config::droplet::DropletExperiment;
use rheo::protocols::static_droplet;
use rheo::protocols::RunContext;
use rheo_analysis::droplet::fit_inverse_radius;

fn experiment(gamma: f64) -> DropletExperiment {
    let text = format!(
        r#"{{"name": "t", "dimension": 2,
            "fluid": {{"density": 1.0, "viscosity": 0.02,
                       "pif": {{"strength": 0.0023, "range": 0.031, "ratio": 3.0}}}},
            "surface_tension": {{"model": "pismf", "gamma": {gamma}}},
            "droplet": {{"radius": 0.2, "spacing": 0.0125, "box": 1.0,
                         "radii": [0.15, 0.2, 0.25]}},
            "equilibrium": {{"duration": 0.3}},
            "kernel": {{"h_over_dx": 1.5}}}}"#
    );
    common::droplet(&text)
}

/// Three γ a factor 3 apart: every drop holds (no breakdown, no particle leaves), and σ, the
/// slope of the inner mechanical pressure against 1/R over three radii, is positive and grows
/// with γ. (With the outward normal, the sign physics.md does not use, the same drops broke up
/// by t ≈ 0.2 at γ = 10.)
#[test]
fn pismf_sigma_grows_with_gamma_and_the_drop_holds() {
    let mut sigmas = Vec::new();
    for gamma in [10.0, 20.0, 40.0] {
        let exp = experiment(gamma);
        let runs: Vec<_> = exp
            .droplet
            .static_radii()
            .into_iter()
            .map(|r| static_droplet::run::<2>(&exp, r, &RunContext::default()))
            .collect();
        for r in &runs {
            assert!(r.failure.is_none(), "γ = {gamma}: {:?}", r.failure);
            assert_eq!(r.isolated_particles, 0, "γ = {gamma}, R = {}", r.radius);
        }
        let (offset, sigma) = fit_inverse_radius(
            2,
            &runs.iter().map(|r| r.radius).collect::<Vec<_>>(),
            &runs.iter().map(|r| r.p_inner).collect::<Vec<_>>(),
        )
        .unwrap();
        println!(
            "γ = {gamma}: σ = {sigma:.4e}, p_offset = {offset:.3e}, parasitic max|u| {:?}",
            runs.iter().map(|r| r.u_max_end).collect::<Vec<_>>()
        );
        sigmas.push(sigma);
    }
    assert!(sigmas[0] > 0.0, "σ {sigmas:?}");
    assert!(
        sigmas.windows(2).all(|w| w[1] > w[0]),
        "σ not monotone in γ: {sigmas:?}"
    );
}
