//! One experiment runner: an experiment of any protocol, loaded from its file, split into the
//! units that run independently (a sweep's frequencies, a static study's radii, one drop, one
//! vortex), each unit run with the spatial dimension chosen here and only here, and the units'
//! records reduced to the protocol's figures and checks.

use crate::config::droplet::DropletExperiment;
use crate::config::film::FilmExperiment;
use crate::config::taylor_green::TaylorGreenExperiment;
use crate::config::{patch, validate as v, ConfigError, OutputConfig, SaosExperiment};
use crate::protocols::{film, oscillating_droplet, saos, static_droplet, taylor_green, RunContext};
use crate::results::summary::InverseRadiusFit;
use crate::results::{Check, Cost};
use rheo_analysis::maxwell::MaxwellFit;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::path::Path;

/// Which protocol an experiment file is run with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Protocol {
    /// Taylor–Green vortex (errors: max|u| against U e^{bt}, L1 velocity and pressure, energy rate).
    TaylorGreen,
    /// SAOS (errors: largest |G″/G″_ref − 1| and |G′ − G′_ref|/|G*_ref| over the frequencies).
    Saos,
    /// Static drop (error: |σ/σ_prescribed − 1| from the Laplace jump).
    StaticDroplet,
    /// Oscillating drop (errors: period, damping, σ against the exact viscous theory).
    OscillatingDroplet,
    /// Planar film (errors: σ against the settled particles' cleaving energy and against the
    /// continuum estimate).
    Film,
}

impl Protocol {
    /// The errors against theory this protocol measures; the first is a study's default.
    pub fn metrics(self) -> &'static [&'static str] {
        match self {
            Self::TaylorGreen => &["u_max", "l1_velocity", "l1_pressure", "energy_rate"],
            Self::Saos => &["g_loss", "g_storage"],
            Self::StaticDroplet => &["sigma"],
            Self::OscillatingDroplet => &["period", "damping", "sigma"],
            Self::Film => &["cleaving", "continuum"],
        }
    }

    /// The `rheo` command that runs it.
    pub fn command(self) -> &'static str {
        match self {
            Self::TaylorGreen => "taylor-green",
            Self::Saos => "sweep",
            Self::StaticDroplet => "droplet",
            Self::OscillatingDroplet => "oscillate",
            Self::Film => "film",
        }
    }

    /// Parse and validate `value` (read from `source`) as this protocol's experiment; paths
    /// inside it resolve against `base`.
    pub fn parse(
        self,
        value: &Value,
        source: &str,
        base: &Path,
    ) -> Result<Experiment, ConfigError> {
        let text = value.to_string();
        let invalid = |(field, reason)| ConfigError::Invalid {
            path: source.to_string(),
            field,
            reason,
        };
        Ok(match self {
            Self::TaylorGreen => {
                let mut e: TaylorGreenExperiment = crate::config::parse(&text, source)?;
                e.output.resolve(base);
                v::taylor_green(&e).map_err(invalid)?;
                Experiment::TaylorGreen(e)
            }
            Self::Saos => {
                let mut e: SaosExperiment = crate::config::parse(&text, source)?;
                e.output.resolve(base);
                v::saos(&e).map_err(invalid)?;
                Experiment::Saos(e)
            }
            Self::StaticDroplet | Self::OscillatingDroplet => {
                let mut e: DropletExperiment = crate::config::parse(&text, source)?;
                e.output.resolve(base);
                let oscillating = self == Self::OscillatingDroplet;
                v::droplet(&e, oscillating).map_err(invalid)?;
                if oscillating {
                    Experiment::OscillatingDroplet(e)
                } else {
                    Experiment::StaticDroplet(e)
                }
            }
            Self::Film => {
                let mut e: FilmExperiment = crate::config::parse(&text, source)?;
                e.output.resolve(base);
                crate::config::film::validate(&e).map_err(invalid)?;
                Experiment::Film(e)
            }
        })
    }

    /// Load the experiment file at `path` as this protocol, with `patches` (JSON merge patches,
    /// RFC 7386) applied in order; errors name `label` (where the patches came from).
    pub fn load_patched(
        self,
        path: &Path,
        patches: &[&Value],
        label: &str,
    ) -> Result<Experiment, ConfigError> {
        let mut value = patch::read(path)?;
        for p in patches.iter().filter(|p| !p.is_null()) {
            patch::merge(&mut value, p);
        }
        let source = if patches.iter().all(|p| p.is_null()) {
            path.display().to_string()
        } else {
            format!("{} ({label})", path.display())
        };
        self.parse(&value, &source, &crate::config::base_dir(path))
    }

    /// Load the experiment file at `path` as this protocol.
    pub fn load(self, path: &Path) -> Result<Experiment, ConfigError> {
        self.load_patched(path, &[], "")
    }

    /// The patch that sets resolution `n` on `base`: particles per side (Taylor–Green), along
    /// the wave axis with the other axes scaled alike (SAOS), or R/L0 (drops, at `radius`).
    pub fn resolution_patch(self, base: &Experiment, n: usize) -> Value {
        match base {
            Experiment::TaylorGreen(_) => json!({ "particles": n }),
            Experiment::Saos(e) => {
                let b = &e.domain.particles;
                let scaled: Vec<usize> = b
                    .iter()
                    .map(|&p| ((p * n) as f64 / b[1] as f64).round().max(1.0) as usize)
                    .collect();
                json!({ "box": { "particles": scaled } })
            }
            Experiment::StaticDroplet(e) | Experiment::OscillatingDroplet(e) => {
                json!({ "droplet": { "spacing": e.droplet.radius / n as f64, "radii": null } })
            }
            // n rows across the first thickness.
            Experiment::Film(e) => json!({ "film": { "spacing": e.film.thickness[0] / n as f64 } }),
        }
    }
}

/// An experiment of any protocol, parsed and validated.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Experiment {
    /// Taylor–Green.
    TaylorGreen(TaylorGreenExperiment),
    /// SAOS.
    Saos(SaosExperiment),
    /// A static drop (one or several radii).
    StaticDroplet(DropletExperiment),
    /// An oscillating drop.
    OscillatingDroplet(DropletExperiment),
    /// Planar films.
    Film(FilmExperiment),
}

/// A part of an experiment that runs on its own: a frequency, a radius, or the whole run.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    /// File-name-safe key of its record (`omega_10`, `R_0.2`, `run`).
    pub key: String,
    /// Label for progress and logs.
    pub label: String,
    /// ω (SAOS), R (static drops) or 0.
    pub value: f64,
}

/// The record of one unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "protocol", rename_all = "snake_case")]
pub enum UnitRun {
    /// One SAOS frequency.
    Saos(saos::SaosRun),
    /// One static drop.
    StaticDroplet(static_droplet::StaticRun),
    /// The oscillating drop.
    OscillatingDroplet(oscillating_droplet::OscillatingRun),
    /// The vortex.
    TaylorGreen(taylor_green::TaylorGreenRun),
    /// One film.
    Film(film::FilmRun),
}

impl UnitRun {
    /// The diagnostic of a run that stopped early.
    pub fn failure(&self) -> Option<&str> {
        match self {
            Self::Saos(r) => r.failure.as_deref(),
            Self::StaticDroplet(r) => r.failure.as_deref(),
            Self::OscillatingDroplet(r) => r.failure.as_deref(),
            Self::TaylorGreen(r) => r.failure.as_deref(),
            Self::Film(r) => r.failure.as_deref(),
        }
    }

    /// What it cost.
    pub fn cost(&self) -> &Cost {
        match self {
            Self::Saos(r) => &r.cost,
            Self::StaticDroplet(r) => &r.cost,
            Self::OscillatingDroplet(r) => &r.cost,
            Self::TaylorGreen(r) => &r.cost,
            Self::Film(r) => &r.cost,
        }
    }
}

/// An experiment's units reduced to its figures and checks.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// A sweep: each frequency with its figures.
    Saos {
        /// Runs in ω order.
        runs: Vec<(saos::SaosRun, saos::Measured)>,
        /// Each run's checks, in the same order.
        run_checks: Vec<Vec<Check>>,
        /// All checks.
        checks: Vec<Check>,
        /// The single-mode Maxwell fit to the frequencies that ran (two at least).
        maxwell: Option<MaxwellFit>,
    },
    /// Static drops.
    StaticDroplet {
        /// Runs in radius order.
        runs: Vec<static_droplet::StaticRun>,
        /// The 1/R fit.
        fit: Option<InverseRadiusFit>,
        /// Checks.
        checks: Vec<Check>,
    },
    /// An oscillating drop.
    OscillatingDroplet {
        /// The run.
        run: Box<oscillating_droplet::OscillatingRun>,
        /// Its figures.
        measured: oscillating_droplet::Measured,
        /// Checks.
        checks: Vec<Check>,
    },
    /// A vortex.
    TaylorGreen {
        /// The run.
        run: Box<taylor_green::TaylorGreenRun>,
        /// Checks.
        checks: Vec<Check>,
    },
    /// Planar films.
    Film {
        /// Runs in case order (the base case first).
        runs: Vec<film::FilmRun>,
        /// The pair law's references.
        references: film::FilmReferences,
        /// Checks.
        checks: Vec<Check>,
    },
}

impl Outcome {
    /// Its checks.
    pub fn checks(&self) -> &[Check] {
        match self {
            Self::Saos { checks, .. }
            | Self::StaticDroplet { checks, .. }
            | Self::OscillatingDroplet { checks, .. }
            | Self::TaylorGreen { checks, .. }
            | Self::Film { checks, .. } => checks,
        }
    }

    /// Each run's cost and whether it stopped early.
    pub fn costs(&self) -> Vec<(&Cost, bool)> {
        match self {
            Self::Saos { runs, .. } => runs
                .iter()
                .map(|(r, _)| (&r.cost, r.failure.is_some()))
                .collect(),
            Self::StaticDroplet { runs, .. } => runs
                .iter()
                .map(|r| (&r.cost, r.failure.is_some()))
                .collect(),
            Self::Film { runs, .. } => runs
                .iter()
                .map(|r| (&r.cost, r.failure.is_some()))
                .collect(),
            Self::OscillatingDroplet { run, .. } => vec![(&run.cost, run.failure.is_some())],
            Self::TaylorGreen { run, .. } => vec![(&run.cost, run.failure.is_some())],
        }
    }

    /// The first diagnostic of a run that stopped early.
    pub fn failure(&self) -> Option<String> {
        match self {
            Self::Saos { runs, .. } => runs.iter().find_map(|(r, _)| {
                r.failure
                    .clone()
                    .map(|f| format!("omega = {}: {f}", r.omega))
            }),
            Self::StaticDroplet { runs, .. } => runs.iter().find_map(|r| {
                r.failure
                    .clone()
                    .map(|f| format!("R = {}: {f}", r.radius_nominal))
            }),
            Self::OscillatingDroplet { run, .. } => run.failure.clone(),
            Self::TaylorGreen { run, .. } => run.failure.clone(),
            Self::Film { runs, .. } => runs.iter().find_map(|r| {
                r.failure
                    .clone()
                    .map(|f| format!("H = {}, L_x = {}: {f}", r.thickness, r.width))
            }),
        }
    }
}

impl Experiment {
    /// Its protocol.
    pub fn protocol(&self) -> Protocol {
        match self {
            Self::TaylorGreen(_) => Protocol::TaylorGreen,
            Self::Saos(_) => Protocol::Saos,
            Self::StaticDroplet(_) => Protocol::StaticDroplet,
            Self::OscillatingDroplet(_) => Protocol::OscillatingDroplet,
            Self::Film(_) => Protocol::Film,
        }
    }

    /// Its name.
    pub fn name(&self) -> &str {
        match self {
            Self::TaylorGreen(e) => &e.name,
            Self::Saos(e) => &e.name,
            Self::StaticDroplet(e) | Self::OscillatingDroplet(e) => &e.name,
            Self::Film(e) => &e.name,
        }
    }

    /// Its spatial dimension.
    pub fn dimension(&self) -> usize {
        match self {
            Self::TaylorGreen(_) => 2,
            Self::Saos(e) => e.dimension,
            Self::StaticDroplet(e) | Self::OscillatingDroplet(e) => e.dimension,
            Self::Film(e) => e.dimension,
        }
    }

    /// Its output settings.
    pub fn output(&self) -> &OutputConfig {
        match self {
            Self::TaylorGreen(e) => &e.output,
            Self::Saos(e) => &e.output,
            Self::StaticDroplet(e) | Self::OscillatingDroplet(e) => &e.output,
            Self::Film(e) => &e.output,
        }
    }

    /// Worker threads it asks for (None: all cores).
    pub fn threads(&self) -> Option<usize> {
        match self {
            Self::TaylorGreen(e) => e.threads,
            Self::Saos(e) => e.threads,
            Self::StaticDroplet(e) | Self::OscillatingDroplet(e) => e.threads,
            Self::Film(e) => e.threads,
        }
    }

    /// The same experiment on `threads` threads (a command-line override).
    pub fn with_threads(mut self, threads: Option<usize>) -> Self {
        if threads.is_some() {
            match &mut self {
                Self::TaylorGreen(e) => e.threads = threads,
                Self::Saos(e) => e.threads = threads,
                Self::StaticDroplet(e) | Self::OscillatingDroplet(e) => e.threads = threads,
                Self::Film(e) => e.threads = threads,
            }
        }
        self
    }

    /// The configuration as parsed, every default filled in.
    pub fn config(&self) -> Value {
        serde_json::to_value(self).unwrap_or(Value::Null)
    }

    /// The units that run on their own, in table order.
    pub fn units(&self) -> Vec<Unit> {
        match self {
            Self::Saos(e) => e
                .saos
                .omega
                .values()
                .into_iter()
                .map(|w| Unit {
                    key: format!("omega_{w}"),
                    label: format!("omega = {w}"),
                    value: w,
                })
                .collect(),
            Self::StaticDroplet(e) => e
                .droplet
                .static_radii()
                .into_iter()
                .map(|r| Unit {
                    key: format!("R_{r}"),
                    label: format!("R = {r}"),
                    value: r,
                })
                .collect(),
            // The value is the case's index in `FilmExperiment::cases`.
            Self::Film(e) => e
                .cases()
                .into_iter()
                .enumerate()
                .map(|(k, c)| {
                    let (h, w) = (
                        c.rows as f64 * e.film.spacing,
                        c.columns as f64 * e.film.spacing,
                    );
                    Unit {
                        key: format!("film_{k}"),
                        label: format!("H = {h:.4}, L_x = {w:.4}"),
                        value: k as f64,
                    }
                })
                .collect(),
            Self::OscillatingDroplet(_) | Self::TaylorGreen(_) => vec![Unit {
                key: "run".into(),
                label: "run".into(),
                value: 0.0,
            }],
        }
    }

    /// Run one unit. The spatial dimension is chosen here, once for every protocol.
    pub fn run_unit(&self, unit: &Unit, ctx: &RunContext<'_>) -> UnitRun {
        match self.dimension() {
            3 => self.run_in::<3>(unit, ctx),
            _ => self.run_in::<2>(unit, ctx),
        }
    }

    fn run_in<const D: usize>(&self, unit: &Unit, ctx: &RunContext<'_>) -> UnitRun {
        match self {
            Self::Saos(e) => UnitRun::Saos(saos::run::<D>(e, unit.value, ctx)),
            Self::StaticDroplet(e) => {
                UnitRun::StaticDroplet(static_droplet::run::<D>(e, unit.value, ctx))
            }
            Self::OscillatingDroplet(e) => {
                UnitRun::OscillatingDroplet(oscillating_droplet::run::<D>(e, ctx))
            }
            Self::Film(e) => {
                let case = e.cases()[unit.value as usize];
                UnitRun::Film(film::run::<D>(e, case, ctx))
            }
            // Validation gives Taylor–Green two dimensions.
            Self::TaylorGreen(e) => UnitRun::TaylorGreen(taylor_green::run(e, ctx)),
        }
    }

    /// Reduce the records of its units (any order; units without a record are left out) to
    /// its figures and checks.
    pub fn conclude(&self, runs: Vec<UnitRun>) -> Outcome {
        match self {
            Self::Saos(e) => {
                let mut rs: Vec<saos::SaosRun> = runs
                    .into_iter()
                    .filter_map(|r| match r {
                        UnitRun::Saos(r) => Some(r),
                        _ => None,
                    })
                    .collect();
                rs.sort_by(|a, b| a.omega.total_cmp(&b.omega));
                let runs: Vec<_> = rs
                    .into_iter()
                    .map(|r| {
                        let m = saos::measure(e, &r);
                        (r, m)
                    })
                    .collect();
                let run_checks = saos::checks(e, &runs);
                let checks = run_checks.concat();
                let maxwell = saos::maxwell_fit(&runs);
                Outcome::Saos {
                    runs,
                    run_checks,
                    checks,
                    maxwell,
                }
            }
            Self::StaticDroplet(e) => {
                let mut rs: Vec<static_droplet::StaticRun> = runs
                    .into_iter()
                    .filter_map(|r| match r {
                        UnitRun::StaticDroplet(r) => Some(r),
                        _ => None,
                    })
                    .collect();
                rs.sort_by(|a, b| a.radius_nominal.total_cmp(&b.radius_nominal));
                let fit = static_droplet::fit(e, &rs);
                let checks = static_droplet::checks(e, &rs, fit);
                Outcome::StaticDroplet {
                    runs: rs,
                    fit,
                    checks,
                }
            }
            Self::OscillatingDroplet(e) => {
                let run = runs
                    .into_iter()
                    .find_map(|r| match r {
                        UnitRun::OscillatingDroplet(r) => Some(r),
                        _ => None,
                    })
                    .unwrap_or_else(oscillating_droplet::OscillatingRun::not_run);
                let measured = oscillating_droplet::measure(e, &run);
                let checks = oscillating_droplet::checks(e, &run, &measured);
                Outcome::OscillatingDroplet {
                    run: Box::new(run),
                    measured,
                    checks,
                }
            }
            Self::TaylorGreen(e) => {
                let run = runs
                    .into_iter()
                    .find_map(|r| match r {
                        UnitRun::TaylorGreen(r) => Some(r),
                        _ => None,
                    })
                    .unwrap_or_else(taylor_green::TaylorGreenRun::not_run);
                let checks = taylor_green::checks(e, &run);
                Outcome::TaylorGreen {
                    run: Box::new(run),
                    checks,
                }
            }
            Self::Film(e) => {
                // Each case in its place; a case without a record is a failed row.
                let mut by_case: Vec<Option<film::FilmRun>> = vec![None; e.cases().len()];
                for r in runs {
                    if let UnitRun::Film(r) = r {
                        if let Some(k) = e
                            .cases()
                            .iter()
                            .position(|c| c.rows == r.rows && c.columns == r.columns)
                        {
                            by_case[k].get_or_insert(r);
                        }
                    }
                }
                let runs: Vec<film::FilmRun> = by_case
                    .into_iter()
                    .zip(e.cases())
                    .map(|(r, c)| r.unwrap_or_else(|| film::FilmRun::not_run(c, e)))
                    .collect();
                let references = film::references(e);
                let checks = film::checks(e, &runs, &references);
                Outcome::Film {
                    runs,
                    references,
                    checks,
                }
            }
        }
    }

    /// |error| against theory of every metric the protocol measures (`Protocol::metrics`
    /// order) in `outcome`; NaN where a run stopped or there is no reference. A sweep's error
    /// is its worst frequency's, a static study's its first radius's.
    pub fn errors(&self, outcome: &Outcome) -> Vec<f64> {
        let abs = |x: Option<f64>| x.map_or(f64::NAN, f64::abs);
        let e: Vec<f64> = match (self, outcome) {
            (_, Outcome::Saos { runs, .. }) => {
                let worst = |f: &dyn Fn(&saos::Measured) -> Option<f64>| {
                    runs.iter().map(|(_, m)| abs(f(m))).fold(0.0f64, |a, b| {
                        if a.is_nan() || b.is_nan() {
                            f64::NAN
                        } else {
                            a.max(b)
                        }
                    })
                };
                vec![
                    worst(&|m| m.g_loss_rel_error),
                    worst(&|m| m.g_storage_rel_error),
                ]
            }
            (Self::StaticDroplet(e), Outcome::StaticDroplet { runs, .. }) => {
                let expected = e.surface_tension.expected_sigma();
                vec![abs(runs.first().and_then(|r| {
                    static_droplet::sigma_error(r.sigma, expected)
                }))]
            }
            (_, Outcome::OscillatingDroplet { measured: m, .. }) => vec![
                abs(m.period_exact_error),
                abs(m.damping_exact_error),
                abs(m.sigma_error),
            ],
            (_, Outcome::TaylorGreen { run: r, .. }) => vec![
                r.u_max_error.abs(),
                r.l1_velocity.abs(),
                r.l1_pressure.abs(),
                r.energy_rate_error().abs(),
            ],
            (
                _,
                Outcome::Film {
                    runs, references, ..
                },
            ) => {
                let base = runs.first();
                let rel = |reference: Option<f64>| {
                    abs(base.zip(reference).map(|(b, r)| b.sigma / r - 1.0))
                };
                vec![
                    rel(base.and_then(|b| b.cleaving_sigma)),
                    rel(references.continuum),
                ]
            }
            _ => vec![f64::NAN; self.protocol().metrics().len()],
        };
        if outcome.failure().is_some() {
            vec![f64::NAN; e.len()]
        } else {
            e
        }
    }

    /// Run every unit, one after another on the calling thread pool, and conclude.
    pub fn run(&self, ctx: &RunContext<'_>) -> Outcome {
        let runs = self.units().iter().map(|u| self.run_unit(u, ctx)).collect();
        self.conclude(runs)
    }
}
