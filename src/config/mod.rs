//! Experiment files: serde types (unknown fields refused) and validation into runnable settings.

pub mod droplet;
pub mod film;
pub mod map;
pub mod memory;
pub mod patch;
mod strict_json;
pub mod study;
pub mod taylor_green;
pub mod tune;
pub mod validate;

use crate::engine::settings::SolverSettings;
use serde::{Deserialize, Deserializer, Serialize};
use std::path::{Path, PathBuf};

/// The folder paths inside the file at `path` resolve against (its parent; `.` for a bare name).
pub fn base_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// `p` if absolute, else `base`/`p`: a path written inside a file means the file's folder.
pub fn resolve(base: &Path, p: &str) -> PathBuf {
    let q = Path::new(p);
    if q.is_absolute() {
        q.to_path_buf()
    } else {
        base.join(q)
    }
}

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
    /// An Oldroyd-B polymer in the solvent of viscosity `viscosity`, when the fluid has one.
    #[serde(default)]
    pub polymer: Option<PolymerConfig>,
}

impl FluidConfig {
    /// The engine's material constants.
    pub fn fluid(&self) -> crate::engine::isph::Fluid {
        crate::engine::isph::Fluid {
            density: self.density,
            viscosity: self.viscosity,
        }
    }

    /// The engine's polymer model, if the fluid has one.
    pub fn oldroyd_b(&self) -> Option<crate::engine::polymer::OldroydB> {
        self.polymer.map(|p| crate::engine::polymer::OldroydB {
            viscosity: p.viscosity,
            relaxation_time: p.relaxation_time,
        })
    }
}

/// An Oldroyd-B polymer: τ_p + λ τ_p^∇ = η_p (L + Lᵀ) (physics.md, "Maxwell / Oldroyd-B").
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolymerConfig {
    /// Polymer viscosity η_p ≥ 0 (pressure·time).
    pub viscosity: f64,
    /// Relaxation time λ > 0 (time).
    pub relaxation_time: f64,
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
    /// h = 1.5 L0 (28 neighbours in 2D): at 1.3 L0 the Taylor–Green vortex (64², Re 100)
    /// decays 4.3% too fast against 0.6% here, and the bundled sweep's G″ at ω = 1 is −0.75%
    /// against −0.58% (README); it costs about 10% more per step.
    fn default() -> Self {
        Self { h_over_dx: 1.5 }
    }
}

/// `points` log-spaced frequencies from `from` to `to` inclusive (1/time).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OmegaRange {
    /// First frequency.
    pub from: f64,
    /// Last frequency.
    pub to: f64,
    /// Number of points.
    pub points: usize,
}

/// Frequencies of a sweep: a list, or log-spaced points between two values (1/time).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum OmegaSpec {
    /// Explicit list.
    List(Vec<f64>),
    /// Log-spaced points.
    Range(OmegaRange),
}

impl<'de> Deserialize<'de> for OmegaSpec {
    /// A list or an object, each parsed by its own rules, so that an unknown field of the
    /// range form is refused with its name instead of "did not match any variant".
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = OmegaSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a list of frequencies or {\"from\", \"to\", \"points\"}")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, a: A) -> Result<OmegaSpec, A::Error> {
                Vec::<f64>::deserialize(serde::de::value::SeqAccessDeserializer::new(a))
                    .map(OmegaSpec::List)
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, a: A) -> Result<OmegaSpec, A::Error> {
                OmegaRange::deserialize(serde::de::value::MapAccessDeserializer::new(a))
                    .map(OmegaSpec::Range)
            }
        }
        d.deserialize_any(Visit)
    }
}

impl OmegaSpec {
    /// The frequencies (1/time).
    pub fn values(&self) -> Vec<f64> {
        match self {
            OmegaSpec::List(v) => v.clone(),
            OmegaSpec::Range(OmegaRange { from, to, points }) => {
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

/// The forcing amplitude of a sweep: one for every frequency, or one per frequency (force per
/// unit volume).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum AmplitudeSpec {
    /// The same A at every ω.
    One(f64),
    /// A per ω, in the order of `saos.omega`.
    PerOmega(Vec<f64>),
}

impl AmplitudeSpec {
    /// A at the k-th frequency.
    pub fn at(&self, k: usize) -> f64 {
        match self {
            Self::One(a) => *a,
            Self::PerOmega(v) => v.get(k).copied().unwrap_or(f64::NAN),
        }
    }
}

/// The SAOS protocol.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SaosConfig {
    /// A in F_x = A sin(l y) sin(ωt), force per unit volume: one value, or a list with one per
    /// frequency (a smaller A at low ω keeps the strain small).
    pub amplitude: AmplitudeSpec,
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
    /// |G′/G′_ref − 1| and |G″/G″_ref − 1| allowed for an Oldroyd-B fluid (tan δ: their sum),
    /// where 0.1 ≤ λω ≤ 10 and the inertia ratio is at most 1; reported beyond.
    pub viscoelastic_relative: f64,
}

impl Default for ChecksConfig {
    /// What the method achieves with margin: the bundled and test sweeps measure |G″/(μω) − 1|
    /// ≤ 0.58% and |G′|/|G*| ≤ 0.08% (README).
    fn default() -> Self {
        Self {
            g_loss_relative: 0.01,
            g_storage_relative: 0.005,
            viscoelastic_relative: 0.01,
        }
    }
}

/// Where results go.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct OutputConfig {
    /// Results folder, relative to the experiment file's folder; default `reports/<name>`
    /// under the current directory.
    #[serde(deserialize_with = "results_folder")]
    pub folder: Option<String>,
    /// Write a VTK particle snapshot every this many steps (none when absent).
    pub snapshot_every: Option<usize>,
}

/// A results folder that is a folder of its own: an empty path or `.` would be the experiment
/// file's own folder, whose `runs/` and tables a run rewrites.
fn results_folder<'de, D: Deserializer<'de>>(d: D) -> Result<Option<String>, D::Error> {
    let f = Option::<String>::deserialize(d)?;
    if let Some(f) = &f {
        let plain = f.trim().trim_end_matches(['/', '\\']);
        if plain.is_empty() || plain == "." {
            return Err(serde::de::Error::custom(format!(
                "{f:?} is the experiment file's own folder; name a results folder of its own"
            )));
        }
    }
    Ok(f)
}

impl OutputConfig {
    /// Make a relative `folder` relative to `base` (the experiment file's folder).
    pub fn resolve(&mut self, base: &Path) {
        if let Some(f) = &self.folder {
            self.folder = Some(resolve(base, f).display().to_string());
        }
    }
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

impl ConfigError {
    /// A refusal of `field` in the file at `path`.
    pub fn invalid(path: &Path, field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Invalid {
            path: path.display().to_string(),
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// A file that `field` of the file at `path` names and that cannot be read becomes a
    /// refusal of that field; other errors pass through.
    pub fn named_by(self, path: &Path, field: &str) -> Self {
        match self {
            Self::Read { path: p, source } => {
                Self::invalid(path, field, format!("cannot read {p}: {source}"))
            }
            e => e,
        }
    }

    /// The dotted path of the field at fault, or None when the file could not be read.
    pub fn field(&self) -> Option<&str> {
        match self {
            Self::Read { .. } => None,
            Self::Parse { field, .. } | Self::Invalid { field, .. } => Some(field),
        }
    }
}

/// Read and parse the JSON file at `path` into `T`, naming the file and the field on error.
pub fn read<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, ConfigError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: p.clone(),
        source,
    })?;
    // A byte-order mark (some editors write one) is not part of the JSON (RFC 8259, 8.1).
    parse(text.strip_prefix('\u{feff}').unwrap_or(&text), &p)
}

/// Parse JSON text into `T`, naming the offending field on error: the text must be one JSON
/// object with each key once and nothing after it (`strict_json`).
pub fn parse<T: for<'de> Deserialize<'de>>(text: &str, path: &str) -> Result<T, ConfigError> {
    if let Some((field, reason)) = strict_json::fault(text) {
        return Err(ConfigError::Invalid {
            path: path.to_string(),
            field,
            reason,
        });
    }
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| parse_error(e, path))
}

/// Parse a JSON value built in memory (a file with patches merged) into `T`, naming the
/// offending field; its messages carry no line and column, which would point into text the
/// user never wrote.
pub fn parse_value<T: for<'de> Deserialize<'de>>(
    value: &serde_json::Value,
    path: &str,
) -> Result<T, ConfigError> {
    serde_path_to_error::deserialize(value).map_err(|e| parse_error(e, path))
}

fn parse_error(e: serde_path_to_error::Error<serde_json::Error>, path: &str) -> ConfigError {
    // serde_path_to_error writes `?` where a syntax error leaves no field: name the document.
    let field = match e.path().to_string() {
        f if f == "?" => ".".to_string(),
        f => f,
    };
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
}
