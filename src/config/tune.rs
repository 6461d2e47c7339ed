//! Tuning files: a target (one rheological property and σ) and an assembled PIF map to search.

use super::{ConfigError, OutputConfig};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The properties to reach: σ and exactly one rheological property, because a map searched
/// over two parameters can meet two targets (a third would make the answer a compromise).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// Effective viscosity G″/ω at the map's lowest frequency (pressure·time).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu_eff: Option<f64>,
    /// Modulus G of the single-mode Maxwell fit over the map's SAOS sweep (pressure).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modulus: Option<f64>,
    /// Relaxation time λ of that fit (time).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relaxation_time: Option<f64>,
    /// Surface tension (force in 2D, force/length in 3D).
    pub sigma: f64,
}

/// A property a tuning can aim at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Property {
    /// μ_eff = G″/ω at the lowest ω (pressure·time).
    MuEff,
    /// Maxwell G (pressure).
    Modulus,
    /// Maxwell λ (time).
    RelaxationTime,
    /// σ (force in 2D, force/length in 3D).
    Sigma,
}

impl Property {
    /// Its name in files and tables.
    pub fn name(self) -> &'static str {
        match self {
            Property::MuEff => "mu_eff",
            Property::Modulus => "modulus",
            Property::RelaxationTime => "relaxation_time",
            Property::Sigma => "sigma",
        }
    }
}

impl Target {
    /// The two (property, value) pairs aimed at, rheology first (valid after `load_tune`).
    pub fn pairs(&self) -> [(Property, f64); 2] {
        let rheology = [
            (Property::MuEff, self.mu_eff),
            (Property::Modulus, self.modulus),
            (Property::RelaxationTime, self.relaxation_time),
        ]
        .into_iter()
        .find_map(|(p, v)| v.map(|v| (p, v)))
        .unwrap_or((Property::MuEff, f64::NAN));
        [rheology, (Property::Sigma, self.sigma)]
    }
}

/// A tuning file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PifTune {
    /// Name (also the default output folder name).
    pub name: String,
    /// Results folder of an assembled map (`rheo map` or `rheo merge` output), relative to
    /// the tuning file's folder; may be left out when `rheo tune --map DIR` names it.
    #[serde(default)]
    pub map: String,
    /// The target.
    pub target: Target,
    /// Real runs after the interpolated guess, the last of which is the confirmation.
    #[serde(default = "default_runs")]
    pub refine_runs: usize,
    /// Relative error on both properties that counts as reached.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Output settings.
    #[serde(default)]
    pub output: OutputConfig,
    /// Worker threads (default: all cores).
    #[serde(default)]
    pub threads: Option<usize>,
}

fn default_runs() -> usize {
    3
}
fn default_tolerance() -> f64 {
    0.05
}

/// Read and validate a tuning file; `map` (when given) replaces the file's map folder. The
/// map folder is resolved against the file's folder and must hold an assembled map.
pub fn load_tune(path: &Path, map: Option<&Path>) -> Result<PifTune, ConfigError> {
    let mut t: PifTune = super::read(path)?;
    t.output.resolve(&super::base_dir(path));
    t.map = match map {
        Some(m) => m.display().to_string(),
        None if t.map.is_empty() => {
            return Err(ConfigError::invalid(
                path,
                "map",
                "is required: name the assembled map's folder here or give `--map DIR`",
            ))
        }
        None => super::resolve(&super::base_dir(path), &t.map)
            .display()
            .to_string(),
    };
    super::study::study_name(path, &t.name)?;
    let g = &t.target;
    let given: Vec<&str> = [
        ("mu_eff", g.mu_eff),
        ("modulus", g.modulus),
        ("relaxation_time", g.relaxation_time),
    ]
    .iter()
    .filter(|(_, v)| v.is_some())
    .map(|(n, _)| *n)
    .collect();
    if given.len() != 1 {
        return Err(ConfigError::invalid(
            path,
            "target",
            format!(
                "give sigma and exactly one of mu_eff, modulus, relaxation_time (got {}): a two-parameter map can meet two targets",
                if given.is_empty() { "none".to_string() } else { given.join(", ") }
            ),
        ));
    }
    for (p, v) in g.pairs() {
        super::validate::positive(&format!("target.{}", p.name()), v)
            .map_err(|(f, r)| ConfigError::invalid(path, f, r))?;
    }
    if !(1..=20).contains(&t.refine_runs) {
        return Err(ConfigError::invalid(
            path,
            "refine_runs",
            format!("must lie in 1..=20 (got {})", t.refine_runs),
        ));
    }
    if !(t.tolerance.is_finite() && t.tolerance > 0.0 && t.tolerance < 1.0) {
        return Err(ConfigError::invalid(
            path,
            "tolerance",
            format!("must lie in (0, 1) (got {})", t.tolerance),
        ));
    }
    super::validate::threads_field("threads", t.threads)
        .map_err(|(f, r)| ConfigError::invalid(path, f, r))?;
    let record = Path::new(&t.map).join("map.json");
    if !record.is_file() {
        return Err(ConfigError::invalid(
            path,
            "map",
            format!(
                "{} holds no map.json: run `rheo map` (or `rheo merge`) into it first",
                t.map
            ),
        ));
    }
    // The map's own record says what it measured; tuning needs the rheology and σ.
    #[derive(Deserialize)]
    struct Held {
        map: super::map::PifMap,
    }
    let held: Held = std::fs::read_to_string(&record)
        .map_err(|e| e.to_string())
        .and_then(|text| serde_json::from_str(&text).map_err(|e| e.to_string()))
        .map_err(|e| {
            ConfigError::invalid(
                path,
                "map",
                format!("{} cannot be read as a map record: {e}", record.display()),
            )
        })?;
    let m = &held.map.measure;
    let sigma = m.film.is_some() || m.static_droplet.is_some() || m.oscillating_droplet.is_some();
    if m.saos.is_none() || !sigma {
        return Err(ConfigError::invalid(
            path,
            "map",
            format!(
                "{} measures {}: rheo tune confirms both the rheology and σ, so the map must measure saos and a film or a droplet",
                t.map,
                super::map::measurements(m)
                    .iter()
                    .map(|(k, _)| k.command())
                    .collect::<Vec<_>>()
                    .join(" and ")
            ),
        ));
    }
    Ok(t)
}
