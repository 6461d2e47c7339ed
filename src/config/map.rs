//! PIF-parameter map files: a grid over two or three of {S, x2, φ, γ}, and the protocols to
//! run at every point (SAOS, static drop, oscillating drop), each from a bundled experiment
//! file with the point's parameters patched in.

use super::study::{CaseKind, Experiment};
use super::{ConfigError, OutputConfig, PifConfig};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::path::Path;

/// A parameter a map axis can vary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Param {
    /// PIF strength S (force).
    Strength,
    /// PIF range x2 (length).
    Range,
    /// PIF repulsive/attractive ratio φ.
    Ratio,
    /// PISMF coefficient γ (droplets only; 1/time²).
    Gamma,
}

impl Param {
    /// Column name.
    pub fn column(self) -> &'static str {
        match self {
            Self::Strength => "S",
            Self::Range => "x2",
            Self::Ratio => "phi",
            Self::Gamma => "gamma",
        }
    }
}

/// One axis of the grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// The parameter.
    pub param: Param,
    /// Its values.
    pub values: Vec<f64>,
}

/// A protocol run at every point: the experiment file and a patch applied before the point's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Measurement {
    /// The experiment file.
    pub experiment: String,
    /// Merge patch applied to it first.
    #[serde(default)]
    pub patch: Option<Value>,
}

/// What is measured at every point.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Measure {
    /// SAOS at the file's frequencies: μ_eff = G″/ω, G′, tan δ, I3/I1.
    #[serde(default)]
    pub saos: Option<Measurement>,
    /// Static drop: σ from the Laplace jump.
    #[serde(default)]
    pub static_droplet: Option<Measurement>,
    /// Oscillating drop: σ from the Rayleigh frequency.
    #[serde(default)]
    pub oscillating_droplet: Option<Measurement>,
}

/// A map file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PifMap {
    /// Map name (also the default output folder name).
    pub name: String,
    /// PIF parameters at every point before the grid's own are set.
    pub pif: PifConfig,
    /// PISMF γ at every point when γ is not an axis (droplets get PISMF only if either is set).
    #[serde(default)]
    pub gamma: Option<f64>,
    /// The grid: two or three axes.
    pub grid: Vec<Axis>,
    /// What to measure.
    pub measure: Measure,
    /// Output settings.
    #[serde(default)]
    pub output: OutputConfig,
    /// Worker threads (points run in parallel, default: all cores).
    #[serde(default)]
    pub threads: Option<usize>,
}

/// One grid point: its index and its parameter values, in axis order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Flat index (last axis fastest).
    pub index: usize,
    /// (parameter, value) per axis.
    pub params: Vec<(Param, f64)>,
}

impl PifMap {
    /// Every point of the grid, last axis fastest.
    pub fn points(&self) -> Vec<Point> {
        let sizes: Vec<usize> = self.grid.iter().map(|a| a.values.len()).collect();
        let total: usize = sizes.iter().product();
        (0..total)
            .map(|index| {
                let mut rem = index;
                let mut params = vec![(Param::Strength, 0.0); sizes.len()];
                for (k, axis) in self.grid.iter().enumerate().rev() {
                    params[k] = (axis.param, axis.values[rem % sizes[k]]);
                    rem /= sizes[k];
                }
                Point { index, params }
            })
            .collect()
    }

    /// The PIF parameters and γ at a point.
    pub fn at(&self, p: &Point) -> (PifConfig, Option<f64>) {
        let (mut pif, mut gamma) = (self.pif, self.gamma);
        for &(param, v) in &p.params {
            match param {
                Param::Strength => pif.strength = v,
                Param::Range => pif.range = v,
                Param::Ratio => pif.ratio = v,
                Param::Gamma => gamma = Some(v),
            }
        }
        (pif, gamma)
    }
}

fn invalid(path: &Path, field: impl Into<String>, reason: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        path: path.display().to_string(),
        field: field.into(),
        reason: reason.into(),
    }
}

/// The measurements of a map as (protocol, measurement), in a fixed order.
pub fn measurements(m: &Measure) -> Vec<(CaseKind, &Measurement)> {
    [
        (CaseKind::Saos, m.saos.as_ref()),
        (CaseKind::StaticDroplet, m.static_droplet.as_ref()),
        (CaseKind::OscillatingDroplet, m.oscillating_droplet.as_ref()),
    ]
    .into_iter()
    .filter_map(|(k, m)| m.map(|m| (k, m)))
    .collect()
}

/// The experiment of `kind` at point `p`.
pub fn experiment_at(
    map: &PifMap,
    kind: CaseKind,
    m: &Measurement,
    p: &Point,
) -> Result<Experiment, ConfigError> {
    let (pif, gamma) = map.at(p);
    let mut point = json!({ "fluid": { "pif": pif } });
    if let (Some(g), false) = (gamma, kind == CaseKind::Saos) {
        // A merge patch merges objects: null out the other models' fields so the result is
        // PISMF alone whatever the file's model was.
        point["surface_tension"] =
            json!({ "model": "pismf", "gamma": g, "sigma": null, "curvature": null });
    }
    let own = m.patch.clone().unwrap_or(Value::Null);
    let label = format!(
        "map point {}: {}",
        p.index,
        p.params
            .iter()
            .map(|(k, v)| format!("{} = {v}", k.column()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    kind.load(Path::new(&m.experiment), &[&own, &point], &label)
}

/// Read and validate a map; every point's experiments are built and validated before
/// anything runs. Returns the map and, per point, its experiments in `measurements` order.
pub fn load_map(path: &Path) -> Result<(PifMap, Vec<Vec<Experiment>>), ConfigError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: p.clone(),
        source,
    })?;
    let map: PifMap = super::parse(&text, &p)?;
    if map.name.trim().is_empty() || map.name.contains(['/', '\\']) || map.name.contains("..") {
        return Err(invalid(
            path,
            "name",
            "must be a non-empty folder name without '/', '\\' or '..'",
        ));
    }
    if map.threads == Some(0) {
        return Err(invalid(path, "threads", "must be at least 1"));
    }
    if map.grid.is_empty() {
        return Err(invalid(
            path,
            "grid",
            "is empty: a map needs two or three axes",
        ));
    }
    if !(2..=3).contains(&map.grid.len()) {
        return Err(invalid(
            path,
            "grid",
            format!("has {} axes; a map takes two or three", map.grid.len()),
        ));
    }
    for (k, a) in map.grid.iter().enumerate() {
        if a.values.is_empty() {
            return Err(invalid(path, format!("grid[{k}].values"), "is empty"));
        }
        if let Some(v) = a.values.iter().find(|v| !v.is_finite()) {
            return Err(invalid(
                path,
                format!("grid[{k}].values"),
                format!("holds {v}"),
            ));
        }
        if map.grid[..k].iter().any(|b| b.param == a.param) {
            return Err(invalid(
                path,
                format!("grid[{k}].param"),
                format!("{:?} is already an axis", a.param),
            ));
        }
    }
    let ms = measurements(&map.measure);
    if ms.is_empty() {
        return Err(invalid(
            path,
            "measure",
            "names nothing to measure: give saos, static_droplet or oscillating_droplet",
        ));
    }
    let has_drop = ms.iter().any(|(k, _)| *k != CaseKind::Saos);
    if let Some(k) = map.grid.iter().position(|a| a.param == Param::Gamma) {
        if !has_drop {
            return Err(invalid(
                path,
                format!("grid[{k}].param"),
                "gamma is the PISMF coefficient: it needs a droplet measurement",
            ));
        }
    }
    let mut all = Vec::new();
    for point in map.points() {
        let mut row = Vec::new();
        for (kind, m) in &ms {
            row.push(experiment_at(&map, *kind, m, &point)?);
        }
        all.push(row);
    }
    Ok((map, all))
}
