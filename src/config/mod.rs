//! Experiment files: serde types (unknown fields refused) and validation into runnable settings.

pub mod droplet;
pub mod map;
pub mod patch;
pub mod study;
pub mod taylor_green;
pub mod tune;
pub mod validate;

use crate::engine::settings::SolverSettings;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A fluid's material constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidConfig {
    /// Rest density ρ0 (mass/length^d).
    pub density: f64,
    /// Dynamic viscosity μ (pressure·time).
    pub viscosity: f64,
    /// Particle interaction force, when the fluid has one.
    #[serde(default)]
    pub pif: Option<PifConfig>,
}

impl FluidConfig {
    /// The engine's material constants.
    pub fn fluid(&self) -> crate::engine::isph::Fluid {
        crate::engine::isph::Fluid {
            density: self.density,
            viscosity: self.viscosity,
        }
    }
}

/// The PIF pair law's parameters (physics.md, "Particle interaction force").
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PifConfig {
    /// S, the attractive peak (force).
    pub strength: f64,
    /// x2, the range (length); at most the kernel support 2h.
    pub range: f64,
    /// φ > 0, the repulsive/attractive peak ratio.
    pub ratio: f64,
}

/// The periodic box and its lattice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxConfig {
    /// Edge lengths (length), one per dimension.
    pub length: Vec<f64>,
    /// Particles along each edge.
    pub particles: Vec<usize>,
}

/// Kernel settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KernelConfig {
    /// h / L0 (dimensionless).
    pub h_over_dx: f64,
}

impl Default for KernelConfig {
    fn default() -> Self {
        Self { h_over_dx: 1.3 }
    }
}

/// Frequencies of a sweep: a list, or log-spaced points between two values (1/time).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum OmegaSpec {
    /// Explicit list.
    List(Vec<f64>),
    /// `points` log-spaced values from `from` to `to` inclusive.
    Range {
        /// First frequency.
        from: f64,
        /// Last frequency.
        to: f64,
        /// Number of points.
        points: usize,
    },
}

impl OmegaSpec {
    /// The frequencies (1/time).
    pub fn values(&self) -> Vec<f64> {
        match self {
            OmegaSpec::List(v) => v.clone(),
            OmegaSpec::Range { from, to, points } => {
                if *points == 1 {
                    return vec![*from];
                }
                let (a, b) = (from.ln(), to.ln());
                (0..*points)
                    .map(|k| (a + (b - a) * k as f64 / (*points - 1) as f64).exp())
                    .collect()
            }
        }
    }
}

/// The SAOS protocol.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SaosConfig {
    /// A in F_x = A sin(l y) sin(ωt), force per unit volume.
    pub amplitude: f64,
    /// Angular frequencies ω (1/time).
    pub omega: OmegaSpec,
    /// Periods measured once the response is steady.
    pub periods: usize,
    /// Minimum periods discarded as transient.
    pub transient_periods: usize,
    /// Steady when successive periods' complex amplitudes differ by less than this (relative).
    #[serde(default = "default_steady_tolerance")]
    pub steady_tolerance: f64,
    /// Give up waiting for steady state after this many transient periods (then flagged).
    #[serde(default = "default_max_transient_periods")]
    pub max_transient_periods: usize,
    /// Fewest time steps per period (accuracy at the inertia-dominated end).
    #[serde(default = "default_steps_per_period")]
    pub min_steps_per_period: usize,
}

fn default_steady_tolerance() -> f64 {
    2e-4
}
fn default_max_transient_periods() -> usize {
    200
}
fn default_steps_per_period() -> usize {
    128
}

/// Tolerances of the self-checks against theory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChecksConfig {
    /// |G″/(μω) − 1| allowed for a Newtonian fluid.
    pub g_loss_relative: f64,
    /// |G′| / |G*| allowed for a Newtonian fluid.
    pub g_storage_relative: f64,
}

impl Default for ChecksConfig {
    fn default() -> Self {
        Self {
            g_loss_relative: 0.02,
            g_storage_relative: 0.02,
        }
    }
}

/// Where results go.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Results folder; default `reports/<name>`.
    pub folder: Option<String>,
    /// Write a VTK particle snapshot every this many steps (none when absent).
    pub snapshot_every: Option<usize>,
}

/// A SAOS experiment file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SaosExperiment {
    /// Experiment name (also the default output folder name).
    pub name: String,
    /// Spatial dimension: 2 or 3.
    pub dimension: usize,
    /// The fluid.
    pub fluid: FluidConfig,
    /// The box.
    #[serde(rename = "box")]
    pub domain: BoxConfig,
    /// The protocol.
    pub saos: SaosConfig,
    /// Kernel settings.
    #[serde(default)]
    pub kernel: KernelConfig,
    /// Numerical settings.
    #[serde(default)]
    pub solver: SolverSettings,
    /// Self-check tolerances.
    #[serde(default)]
    pub checks: ChecksConfig,
    /// Output settings.
    #[serde(default)]
    pub output: OutputConfig,
    /// Worker threads (default: all cores).
    #[serde(default)]
    pub threads: Option<usize>,
}

/// A config that cannot be run, with the field at fault.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// File path.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// Not valid JSON, a wrong type, a missing or an unknown field.
    #[error("{path}: field `{field}`: {message}")]
    Parse {
        /// File path.
        path: String,
        /// Dotted path of the field (`.` for the document).
        field: String,
        /// serde's message.
        message: String,
    },
    /// A value that parses but cannot be run.
    #[error("{path}: field `{field}`: {reason}")]
    Invalid {
        /// File path.
        path: String,
        /// Dotted path of the field.
        field: String,
        /// Why it is refused.
        reason: String,
    },
}

/// Parse JSON text into `T`, naming the offending field on error.
pub fn parse<T: for<'de> Deserialize<'de>>(text: &str, path: &str) -> Result<T, ConfigError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.into_inner();
        let message = if inner.is_syntax() || inner.is_eof() {
            format!("malformed JSON: {inner}")
        } else {
            inner.to_string()
        };
        ConfigError::Parse {
            path: path.to_string(),
            field,
            message,
        }
    })
}

/// Read, parse and validate an experiment file with `check`.
fn load<T: for<'de> Deserialize<'de>>(
    path: &Path,
    check: impl Fn(&T) -> Result<(), validate::Refusal>,
) -> Result<T, ConfigError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: p.clone(),
        source,
    })?;
    let exp: T = parse(&text, &p)?;
    check(&exp).map_err(|(field, reason)| ConfigError::Invalid {
        path: p,
        field,
        reason,
    })?;
    Ok(exp)
}

/// Read and validate a SAOS experiment file.
pub fn load_saos(path: &Path) -> Result<SaosExperiment, ConfigError> {
    load(path, validate::saos)
}

/// Read and validate a Taylor–Green experiment file.
pub fn load_taylor_green(path: &Path) -> Result<taylor_green::TaylorGreenExperiment, ConfigError> {
    load(path, validate::taylor_green)
}

/// Read and validate a droplet experiment file for the static (`oscillating = false`) or the
/// oscillating protocol.
pub fn load_droplet(
    path: &Path,
    oscillating: bool,
) -> Result<droplet::DropletExperiment, ConfigError> {
    load(path, |e| validate::droplet(e, oscillating))
}
