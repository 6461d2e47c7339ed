//! One map point: its rows of the long table and the runs that fill them.

use crate::config::map::{PifMap, Point};
use crate::config::study::Experiment;
use crate::config::PifConfig;
use crate::physics::pif::Pif;
use rheo_analysis::table::{Row, Value};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One row of the long-form table: one measurement at one point.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapRow {
    /// Point index.
    pub point: usize,
    /// PIF strength S (force).
    pub strength: f64,
    /// PIF range x2 (length).
    pub range: f64,
    /// PIF ratio φ.
    pub ratio: f64,
    /// PISMF γ, where set.
    pub gamma: Option<f64>,
    /// `saos`, `static_droplet` or `oscillating_droplet`.
    pub measurement: String,
    /// ω of a SAOS row (1/time).
    pub omega: Option<f64>,
    /// G′ (pressure).
    pub g_storage: Option<f64>,
    /// G″ (pressure).
    pub g_loss: Option<f64>,
    /// tan δ.
    pub tan_delta: Option<f64>,
    /// μ_eff = G″/ω (pressure·time).
    pub mu_eff: Option<f64>,
    /// I3/I1.
    pub i3_over_i1: Option<f64>,
    /// σ measured. Static: the slope of the inner mechanical pressure (PPE + pair virial)
    /// against 1/R over the radii, or Δp·R with one radius; oscillating: from the Rayleigh
    /// frequency.
    pub sigma: Option<f64>,
    /// Static: the intercept p_offset of that fit (pressure), where there are two radii or more.
    pub p_offset: Option<f64>,
    /// Static: the measured inner pair-virial pressure, mean over the radii (pressure).
    pub p_virial: Option<f64>,
    /// Virial first guess of σ (physics.md).
    pub sigma_virial: f64,
    /// Virial PIF bulk pressure P_PIF (pressure).
    pub p_pif_virial: f64,
    /// `ok` or `failed`.
    pub status: String,
    /// The diagnostic of a failed run.
    pub diagnostic: String,
    /// Particles (several static radii: their step-weighted mean).
    pub particles: usize,
    /// Steps.
    pub steps: usize,
    /// Wall time (s).
    pub wall_s: f64,
}

impl MapRow {
    /// The table row, columns in README order.
    pub fn to_row(&self) -> Row {
        let o = |x: Option<f64>| Value::F64(x.unwrap_or(f64::NAN));
        let cols: Vec<(&str, Value)> = vec![
            ("point", self.point.into()),
            ("S", self.strength.into()),
            ("x2", self.range.into()),
            ("phi", self.ratio.into()),
            ("gamma", o(self.gamma)),
            ("measurement", self.measurement.clone().into()),
            ("omega", o(self.omega)),
            ("G_storage", o(self.g_storage)),
            ("G_loss", o(self.g_loss)),
            ("tan_delta", o(self.tan_delta)),
            ("mu_eff", o(self.mu_eff)),
            ("i3_over_i1", o(self.i3_over_i1)),
            ("sigma", o(self.sigma)),
            ("p_offset", o(self.p_offset)),
            ("p_virial", o(self.p_virial)),
            ("sigma_virial", self.sigma_virial.into()),
            ("p_pif_virial", self.p_pif_virial.into()),
            ("status", self.status.clone().into()),
            ("diagnostic", self.diagnostic.clone().into()),
            ("particles", self.particles.into()),
            ("steps", self.steps.into()),
            ("wall_s", self.wall_s.into()),
            (
                "us_per_particle_step",
                (1e6 * self.wall_s / (self.particles * self.steps).max(1) as f64).into(),
            ),
        ];
        cols.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
    }
}

/// What one point produced (the content of `points/<index>.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointRecord {
    /// The point.
    pub point: Point,
    /// Its rows.
    pub rows: Vec<MapRow>,
}

fn pif_law(p: &PifConfig, l0: f64, d: usize, density: f64) -> (Pif, f64) {
    let law = Pif {
        strength: p.strength,
        range: p.range,
        ratio: p.ratio,
        mass: density * l0.powi(d as i32),
    };
    (law, 1.0 / l0.powi(d as i32))
}

/// Run every measurement of one point.
pub fn run_point(map: &PifMap, point: &Point, exps: &[Experiment], folder: &Path) -> PointRecord {
    let (pif, gamma) = map.at(point);
    let base = MapRow {
        point: point.index,
        strength: pif.strength,
        range: pif.range,
        ratio: pif.ratio,
        gamma,
        ..Default::default()
    };
    let mut rows = Vec::new();
    for exp in exps {
        match exp {
            Experiment::Saos(e) => {
                let l0 = e.domain.length[0] / e.domain.particles[0] as f64;
                let (law, n) = pif_law(&pif, l0, e.dimension, e.fluid.density);
                for w in e.saos.omega.values() {
                    let run = match e.dimension {
                        3 => crate::protocols::saos::run::<3>(e, w, &|_, _, _| {}, None),
                        _ => crate::protocols::saos::run::<2>(e, w, &|_, _, _| {}, None),
                    };
                    let r = crate::cli::sweep::analyse(e, run);
                    let m = r.moduli;
                    rows.push(MapRow {
                        measurement: "saos".into(),
                        omega: Some(w),
                        g_storage: m.map(|m| m.g_storage),
                        g_loss: m.map(|m| m.g_loss),
                        tan_delta: m.map(|m| m.tan_delta),
                        mu_eff: m.map(|m| m.g_loss / w),
                        i3_over_i1: r.i3_over_i1,
                        sigma_virial: law.virial_sigma(e.dimension, n),
                        p_pif_virial: law.virial_pressure(e.dimension, n),
                        status: if r.run.failure.is_some() {
                            "failed"
                        } else {
                            "ok"
                        }
                        .into(),
                        diagnostic: r.run.failure.clone().unwrap_or_default(),
                        particles: r.run.particles,
                        steps: r.run.steps,
                        wall_s: r.run.wall_s,
                        ..base.clone()
                    });
                }
            }
            Experiment::StaticDroplet(e) => {
                let (law, n) = pif_law(&pif, e.droplet.spacing, e.dimension, e.fluid.density);
                let runs: Vec<_> = e
                    .droplet
                    .static_radii()
                    .into_iter()
                    .map(|radius| match e.dimension {
                        3 => crate::protocols::static_droplet::run::<3>(e, radius, folder),
                        _ => crate::protocols::static_droplet::run::<2>(e, radius, folder),
                    })
                    .collect();
                let ok: Vec<_> = runs.iter().filter(|r| r.failure.is_none()).collect();
                let failed = runs.iter().find_map(|r| r.failure.clone());
                // With pair forces the inner pressure carries an offset that does not scale as
                // 1/R (measured: about −P_PIF in the PPE pressure), so only the slope over
                // several radii is a surface tension; one radius gives Δp·R as a last resort.
                let fit = rheo_analysis::droplet::fit_inverse_radius(
                    e.dimension,
                    &ok.iter().map(|r| r.radius).collect::<Vec<_>>(),
                    &ok.iter().map(|r| r.p_inner).collect::<Vec<_>>(),
                );
                let sigma = match (fit, ok.as_slice()) {
                    (Some((_, s)), _) => Some(s),
                    (None, [one]) if runs.len() == 1 => Some(one.sigma),
                    _ => None,
                };
                let p_virial = (!ok.is_empty())
                    .then(|| ok.iter().map(|r| r.p_virial).sum::<f64>() / ok.len() as f64);
                // Particles as the step-weighted mean, so that particles × steps stays the
                // particle-steps the radii cost together.
                let (ps, steps, wall) = runs.iter().fold((0, 0, 0.0), |(p, s, w), r| {
                    (
                        p + r.cost.particles * r.cost.steps,
                        s + r.cost.steps,
                        w + r.cost.wall_s,
                    )
                });
                let cost = (ps / steps.max(1), steps, wall);
                rows.push(MapRow {
                    measurement: "static_droplet".into(),
                    sigma: sigma.filter(|_| failed.is_none()),
                    p_offset: fit.map(|(o, _)| o).filter(|_| failed.is_none()),
                    p_virial,
                    sigma_virial: law.virial_sigma(e.dimension, n),
                    p_pif_virial: law.virial_pressure(e.dimension, n),
                    status: if failed.is_none() { "ok" } else { "failed" }.into(),
                    diagnostic: failed.unwrap_or_default(),
                    particles: cost.0,
                    steps: cost.1,
                    wall_s: cost.2,
                    ..base.clone()
                });
            }
            Experiment::OscillatingDroplet(e) => {
                let (law, n) = pif_law(&pif, e.droplet.spacing, e.dimension, e.fluid.density);
                let r = match e.dimension {
                    3 => crate::protocols::oscillating_droplet::run::<3>(e, folder),
                    _ => crate::protocols::oscillating_droplet::run::<2>(e, folder),
                };
                let m = crate::cli::oscillate::measure(e, &r);
                let ok = r.failure.is_none();
                rows.push(MapRow {
                    measurement: "oscillating_droplet".into(),
                    sigma: m.sigma.filter(|_| ok),
                    sigma_virial: law.virial_sigma(e.dimension, n),
                    p_pif_virial: law.virial_pressure(e.dimension, n),
                    status: if ok { "ok" } else { "failed" }.into(),
                    diagnostic: r.failure.clone().unwrap_or_default(),
                    particles: r.cost.particles,
                    steps: r.cost.steps,
                    wall_s: r.cost.wall_s,
                    ..base.clone()
                });
            }
            Experiment::TaylorGreen(_) => {}
        }
    }
    PointRecord {
        point: point.clone(),
        rows,
    }
}

/// Per-point summary used by the maps: μ_eff and G′ at the lowest ω, σ (static, else oscillating).
pub fn point_values(rows: &[MapRow]) -> (Option<f64>, Option<f64>, Option<f64>) {
    let saos = rows
        .iter()
        .filter(|r| r.measurement == "saos" && r.omega.is_some())
        .min_by(|a, b| a.omega.unwrap_or(0.0).total_cmp(&b.omega.unwrap_or(0.0)));
    let sigma = rows
        .iter()
        .find(|r| r.measurement == "static_droplet")
        .or_else(|| rows.iter().find(|r| r.measurement == "oscillating_droplet"))
        .and_then(|r| r.sigma);
    (
        saos.and_then(|r| r.mu_eff),
        saos.and_then(|r| r.g_storage),
        sigma,
    )
}
