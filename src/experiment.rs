//! One experiment runner: an experiment of any protocol, loaded from its file, split into the
//! units that run independently (a sweep's frequencies, a static study's radii, one drop, one
//! vortex), each unit run with the spatial dimension chosen here and only here, and the units'
//! records reduced to the protocol's figures and checks.

use crate::config::droplet::DropletExperiment;
use crate::config::film::{FilmExperiment, FilmPart};
use crate::config::taylor_green::TaylorGreenExperiment;
use crate::config::{patch, validate as v, ConfigError, OutputConfig, SaosExperiment};
use crate::protocols::{film, oscillating_droplet, saos, static_droplet, taylor_green, RunContext};
use crate::results::Cost;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::path::Path;

mod outcome;
pub use outcome::Outcome;

/// Which protocol an experiment file is run with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Protocol {
    /// Taylor–Green vortex (errors: max|u| against U e^{bt}, L1 velocity and pressure, energy
    /// rate; and, with `step_halving`, the L1 velocity against the run at half the step).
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
            Self::TaylorGreen => &[
                "u_max",
                "l1_velocity",
                "l1_pressure",
                "energy_rate",
                "l1_velocity_dt_halving",
                "l1_velocity_error_dt_halving",
            ],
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
        let invalid = |(field, reason)| ConfigError::Invalid {
            path: source.to_string(),
            field,
            reason,
        };
        Ok(match self {
            Self::TaylorGreen => {
                let mut e: TaylorGreenExperiment = crate::config::parse_value(value, source)?;
                e.output.resolve(base);
                v::taylor_green(&e).map_err(invalid)?;
                Experiment::TaylorGreen(e)
            }
            Self::Saos => {
                let mut e: SaosExperiment = crate::config::parse_value(value, source)?;
                e.output.resolve(base);
                v::saos(&e).map_err(invalid)?;
                Experiment::Saos(e)
            }
            Self::StaticDroplet | Self::OscillatingDroplet => {
                let mut e: DropletExperiment = crate::config::parse_value(value, source)?;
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
                let mut e: FilmExperiment = crate::config::parse_value(value, source)?;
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

/// The key of the film unit a static-drop experiment runs beside its radii.
const FILM_BESIDE: &str = "film";

/// The parts a film with two σ sources also runs alone.
const FILM_PARTS: [FilmPart; 2] = [FilmPart::PifAlone, FilmPart::SurfaceForceAlone];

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

    /// Whether each run has a companion at half the step (Taylor–Green's `step_halving`).
    pub fn halves_step(&self) -> bool {
        matches!(self, Self::TaylorGreen(e) if e.step_halving)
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
            Self::StaticDroplet(e) => {
                let mut units: Vec<Unit> = e
                    .droplet
                    .static_radii()
                    .into_iter()
                    .map(|r| Unit {
                        key: format!("R_{r}"),
                        label: format!("R = {r}"),
                        value: r,
                    })
                    .collect();
                if FilmExperiment::beside(e).is_some() {
                    units.push(Unit {
                        key: FILM_BESIDE.into(),
                        label: "film".into(),
                        value: 0.0,
                    });
                }
                units
            }
            // The value is the case's index in `FilmExperiment::cases`; the parts of a film
            // with two σ sources run at the base case, keyed by their name.
            Self::Film(e) => {
                let mut units: Vec<Unit> = e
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
                    .collect();
                if e.has_parts() {
                    for p in FILM_PARTS {
                        units.push(Unit {
                            key: format!("film_{}", p.name()),
                            label: p.name().replace('_', " "),
                            value: 0.0,
                        });
                    }
                }
                units
            }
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
                match FilmExperiment::beside(e).filter(|_| unit.key == FILM_BESIDE) {
                    Some(f) => UnitRun::Film(film::run::<D>(&f, f.cases()[0], FilmPart::All, ctx)),
                    None => UnitRun::StaticDroplet(static_droplet::run::<D>(e, unit.value, ctx)),
                }
            }
            Self::OscillatingDroplet(e) => {
                UnitRun::OscillatingDroplet(oscillating_droplet::run::<D>(e, ctx))
            }
            Self::Film(e) => {
                let case = e.cases()[unit.value as usize];
                let part = FILM_PARTS
                    .into_iter()
                    .find(|p| unit.key == format!("film_{}", p.name()))
                    .unwrap_or(FilmPart::All);
                UnitRun::Film(film::run::<D>(e, case, part, ctx))
            }
            // Validation gives Taylor–Green two dimensions.
            Self::TaylorGreen(e) => UnitRun::TaylorGreen(taylor_green::run(e, ctx)),
        }
    }

    /// Run every unit, one after another on the calling thread pool, and conclude.
    pub fn run(&self, ctx: &RunContext<'_>) -> Outcome {
        let runs = self.units().iter().map(|u| self.run_unit(u, ctx)).collect();
        self.conclude(runs)
    }
}
