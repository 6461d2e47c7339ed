//! One map point: its rows of the long table and the runs that fill them.

use crate::config::map::{PifMap, Point};
use crate::config::tune::Property;
use crate::config::PifConfig;
use crate::engine::driver::INTERRUPTED;
use crate::experiment::{Experiment, Outcome};
use crate::physics::pif::Pif;
use crate::protocols::RunContext;
use crate::results::Cost;
use crate::runner::Record;
use serde::{Deserialize, Serialize};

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
    /// `saos`, `static_droplet`, `oscillating_droplet` or `film`.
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
    /// The point's single-mode Maxwell fit over its SAOS frequencies (SAOS rows): G (pressure).
    #[serde(default)]
    pub maxwell_modulus: Option<f64>,
    /// Its relaxation time λ (time).
    #[serde(default)]
    pub maxwell_relaxation_time: Option<f64>,
    /// Its solvent viscosity η_s (pressure·time).
    #[serde(default)]
    pub maxwell_solvent_viscosity: Option<f64>,
    /// σ measured. Static: the slope of the inner mechanical pressure (PPE + pair virial)
    /// against 1/R over the radii, or Δp·R with one radius; oscillating: from the Rayleigh
    /// frequency.
    pub sigma: Option<f64>,
    /// Static: the intercept p_offset of that fit (pressure), where there are two radii or more.
    pub p_offset: Option<f64>,
    /// Static: the measured inner pair-virial pressure, mean over the radii; film: the bulk
    /// pair pressure of the base film (pressure).
    pub p_virial: Option<f64>,
    /// Virial first guess of σ (physics.md).
    pub sigma_virial: f64,
    /// Virial PIF bulk pressure P_PIF (pressure).
    pub p_pif_virial: f64,
    /// `ok` or `failed`.
    pub status: String,
    /// The diagnostic of a failed run.
    pub diagnostic: String,
    /// What the run cost (several static radii: summed, particles step-weighted).
    pub cost: Cost,
}

/// What one point produced (the content of its record in `points/`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointRecord {
    /// The point.
    pub point: Point,
    /// Its rows.
    pub rows: Vec<MapRow>,
}

impl Record for PointRecord {
    fn failure(&self) -> Option<&str> {
        self.rows
            .iter()
            .find(|r| r.status != "ok")
            .map(|r| r.diagnostic.as_str())
    }

    fn interrupted(&self) -> bool {
        self.rows.iter().any(|r| r.diagnostic == INTERRUPTED)
    }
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

fn status(failure: &Option<String>) -> (String, String) {
    match failure {
        Some(f) => ("failed".into(), f.clone()),
        None => ("ok".into(), String::new()),
    }
}

/// Run every measurement of one point.
pub fn run_point(
    map: &PifMap,
    point: &Point,
    exps: &[Experiment],
    ctx: &RunContext<'_>,
) -> PointRecord {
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
        let (l0, density) = match exp {
            Experiment::Saos(e) => (
                e.domain.length[0] / e.domain.particles[0] as f64,
                e.fluid.density,
            ),
            Experiment::StaticDroplet(e) | Experiment::OscillatingDroplet(e) => {
                (e.droplet.spacing, e.fluid.density)
            }
            Experiment::Film(e) => (e.film.spacing, e.fluid.density),
            Experiment::TaylorGreen(_) => continue,
        };
        let d = exp.dimension();
        let (law, n) = pif_law(&pif, l0, d, density);
        let virial = MapRow {
            sigma_virial: law.virial_sigma(d, n),
            p_pif_virial: law.virial_pressure(d, n),
            ..base.clone()
        };
        match exp.run(ctx) {
            Outcome::Saos { runs, maxwell, .. } => {
                for (r, m) in runs {
                    let (status, diagnostic) = status(&r.failure);
                    let md = m.moduli;
                    rows.push(MapRow {
                        measurement: "saos".into(),
                        omega: Some(r.omega),
                        g_storage: md.map(|m| m.g_storage),
                        g_loss: md.map(|m| m.g_loss),
                        tan_delta: md.map(|m| m.tan_delta),
                        mu_eff: md.map(|m| m.g_loss / r.omega),
                        i3_over_i1: m.i3_over_i1,
                        maxwell_modulus: maxwell.map(|f| f.modulus),
                        maxwell_relaxation_time: maxwell.map(|f| f.relaxation_time),
                        maxwell_solvent_viscosity: maxwell.map(|f| f.solvent_viscosity),
                        status,
                        diagnostic,
                        cost: r.cost,
                        ..virial.clone()
                    });
                }
            }
            Outcome::StaticDroplet { runs, fit, .. } => {
                let failed = runs.iter().find_map(|r| r.failure.clone());
                let ok: Vec<_> = runs.iter().filter(|r| r.failure.is_none()).collect();
                // With pair forces the inner pressure carries an offset that does not scale as
                // 1/R (measured: about −P_PIF in the PPE pressure), so only the slope over
                // several radii is a surface tension; one radius gives Δp·R as a last resort.
                let sigma = match (fit, ok.as_slice()) {
                    (Some(f), _) => Some(f.sigma),
                    (None, [one]) if runs.len() == 1 => Some(one.sigma),
                    _ => None,
                };
                let p_virial = (!ok.is_empty())
                    .then(|| ok.iter().map(|r| r.p_virial).sum::<f64>() / ok.len() as f64);
                let (status, diagnostic) = status(&failed);
                rows.push(MapRow {
                    measurement: "static_droplet".into(),
                    sigma: sigma.filter(|_| failed.is_none()),
                    p_offset: fit.map(|f| f.p_offset).filter(|_| failed.is_none()),
                    p_virial,
                    status,
                    diagnostic,
                    cost: Cost::sum(runs.iter().map(|r| r.cost)),
                    ..virial.clone()
                });
            }
            Outcome::OscillatingDroplet { run, measured, .. } => {
                let (status, diagnostic) = status(&run.failure);
                rows.push(MapRow {
                    measurement: "oscillating_droplet".into(),
                    sigma: measured.sigma,
                    status,
                    diagnostic,
                    cost: run.cost,
                    ..virial.clone()
                });
            }
            Outcome::Film { runs, .. } => {
                // The base film's σ: the other thicknesses and widths are the film's own checks.
                let failed = runs.iter().find_map(|r| r.failure.clone());
                let (status, diagnostic) = status(&failed);
                rows.push(MapRow {
                    measurement: "film".into(),
                    sigma: runs.first().filter(|_| failed.is_none()).map(|r| r.sigma),
                    p_virial: runs.first().map(|r| r.pair_pressure_bulk),
                    status,
                    diagnostic,
                    cost: Cost::sum(runs.iter().map(|r| r.cost)),
                    ..virial.clone()
                });
            }
            Outcome::TaylorGreen { .. } => {}
        }
    }
    PointRecord {
        point: point.clone(),
        rows,
    }
}

/// A point's summary values; `None` where the point does not measure it or its run failed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointValues {
    /// μ_eff = G″/ω at the lowest ω (pressure·time).
    pub mu_eff: Option<f64>,
    /// G′ at the lowest ω (pressure).
    pub g_storage: Option<f64>,
    /// The single-mode Maxwell fit's modulus G over the SAOS sweep (pressure).
    pub modulus: Option<f64>,
    /// Its relaxation time λ (time).
    pub relaxation_time: Option<f64>,
    /// σ: the film's where the map measures one (it resolves a pair force's σ), else the static
    /// drops', else the oscillating drop's (force in 2D, force/length in 3D).
    pub sigma: Option<f64>,
}

impl PointValues {
    /// Set property `p` to `v`.
    pub fn set(&mut self, p: Property, v: f64) {
        let slot = match p {
            Property::MuEff => &mut self.mu_eff,
            Property::Modulus => &mut self.modulus,
            Property::RelaxationTime => &mut self.relaxation_time,
            Property::Sigma => &mut self.sigma,
        };
        *slot = Some(v);
    }

    /// The value of property `p`.
    pub fn get(&self, p: Property) -> Option<f64> {
        match p {
            Property::MuEff => self.mu_eff,
            Property::Modulus => self.modulus,
            Property::RelaxationTime => self.relaxation_time,
            Property::Sigma => self.sigma,
        }
    }
}

/// The summary values of a point's rows (failed rows give none).
pub fn point_values(rows: &[MapRow]) -> PointValues {
    let ok = |r: &MapRow| r.status == "ok";
    let saos: Vec<&MapRow> = rows
        .iter()
        .filter(|r| r.measurement == "saos" && r.omega.is_some())
        .collect();
    let lowest = saos
        .iter()
        .min_by(|a, b| a.omega.unwrap_or(0.0).total_cmp(&b.omega.unwrap_or(0.0)))
        .filter(|r| ok(r));
    // The Maxwell fit spans the whole sweep: one failed frequency voids it.
    let fit = saos.first().filter(|_| saos.iter().all(|r| ok(r)));
    let sigma = ["film", "static_droplet", "oscillating_droplet"]
        .iter()
        .find_map(|m| rows.iter().find(|r| r.measurement == *m))
        .filter(|r| ok(r))
        .and_then(|r| r.sigma);
    PointValues {
        mu_eff: lowest.and_then(|r| r.mu_eff),
        g_storage: lowest.and_then(|r| r.g_storage),
        modulus: fit.and_then(|r| r.maxwell_modulus),
        relaxation_time: fit.and_then(|r| r.maxwell_relaxation_time),
        sigma,
    }
}
