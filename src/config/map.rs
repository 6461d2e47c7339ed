//! PIF-parameter map files: a grid over two or three of {S, x2, φ, γ}, and the protocols to
//! run at every point (SAOS, static drop, oscillating drop), each from an experiment file
//! (relative to the map file's folder) with the point's parameters patched in.

use super::{ConfigError, OutputConfig, PifConfig};
use crate::experiment::{Experiment, Protocol};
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
    #[serde(default, deserialize_with = "super::patch::object")]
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
    /// Planar film: σ of the pair forces from the pressure-tensor anisotropy (the base film).
    #[serde(default)]
    pub film: Option<Measurement>,
}

/// Points where the map's runs are expected to stop (a regime the method does not hold in),
/// named by the values they have; a value left out matches any.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpectedFailure {
    /// S.
    #[serde(default)]
    pub strength: Option<f64>,
    /// x2.
    #[serde(default)]
    pub range: Option<f64>,
    /// φ.
    #[serde(default)]
    pub ratio: Option<f64>,
    /// γ.
    #[serde(default)]
    pub gamma: Option<f64>,
    /// Why runs stop there.
    pub reason: String,
}

impl ExpectedFailure {
    /// Whether the point with these PIF parameters and γ is one it names.
    pub fn matches(&self, pif: &PifConfig, gamma: Option<f64>) -> bool {
        let eq = |want: Option<f64>, have: f64| want.is_none_or(|w| w == have);
        eq(self.strength, pif.strength)
            && eq(self.range, pif.range)
            && eq(self.ratio, pif.ratio)
            && self.gamma.is_none_or(|g| Some(g) == gamma)
    }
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
    /// Points whose runs are expected to stop, and why.
    #[serde(default)]
    pub expect_failures: Vec<ExpectedFailure>,
    /// Output settings.
    #[serde(default)]
    pub output: OutputConfig,
    /// Worker threads (points run in parallel, default: all cores).
    #[serde(default)]
    pub threads: Option<usize>,
}

/// The most points one map may have.
const MAX_POINTS: f64 = 10_000.0;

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

    /// Why the runs at point `p` are expected to stop, if they are.
    pub fn expected_failure(&self, p: &Point) -> Option<&str> {
        let (pif, gamma) = self.at(p);
        self.expect_failures
            .iter()
            .find(|e| e.matches(&pif, gamma))
            .map(|e| e.reason.as_str())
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

/// The measurements of a map as (protocol, measurement), in a fixed order.
pub fn measurements(m: &Measure) -> Vec<(Protocol, &Measurement)> {
    [
        (Protocol::Saos, m.saos.as_ref()),
        (Protocol::StaticDroplet, m.static_droplet.as_ref()),
        (Protocol::OscillatingDroplet, m.oscillating_droplet.as_ref()),
        (Protocol::Film, m.film.as_ref()),
    ]
    .into_iter()
    .filter_map(|(k, m)| m.map(|m| (k, m)))
    .collect()
}

/// The experiment of `kind` at point `p`; the measurement's file resolves against `base`
/// (the map file's folder).
pub fn experiment_at(
    map: &PifMap,
    base: &Path,
    kind: Protocol,
    m: &Measurement,
    p: &Point,
) -> Result<Experiment, ConfigError> {
    let (pif, gamma) = map.at(p);
    let mut point = json!({ "fluid": { "pif": pif } });
    if let (Some(g), false) = (gamma, kind == Protocol::Saos) {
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
            .map(|(k, v)| format!("{} = {}", k.column(), super::validate::shown(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    kind.load_patched(
        &super::resolve(base, &m.experiment),
        &[&own, &point],
        &label,
    )
}

/// Read and validate a map; every point's experiments are built and validated before
/// anything runs. Returns the map and, per point, its experiments in `measurements` order.
pub fn load_map(path: &Path) -> Result<(PifMap, Vec<Vec<Experiment>>), ConfigError> {
    let mut map: PifMap = super::read(path)?;
    map.output.resolve(&super::base_dir(path));
    super::study::study_name(path, &map.name)?;
    super::validate::threads_field("threads", map.threads)
        .map_err(|(f, r)| ConfigError::invalid(path, f, r))?;
    if map.grid.is_empty() {
        return Err(ConfigError::invalid(
            path,
            "grid",
            "is empty: a map needs two or three axes",
        ));
    }
    if !(2..=3).contains(&map.grid.len()) {
        return Err(ConfigError::invalid(
            path,
            "grid",
            format!("has {} axes; a map takes two or three", map.grid.len()),
        ));
    }
    for (k, a) in map.grid.iter().enumerate() {
        if a.values.is_empty() {
            return Err(ConfigError::invalid(
                path,
                format!("grid[{k}].values"),
                "is empty",
            ));
        }
        if let Some(v) = a.values.iter().find(|v| !v.is_finite()) {
            return Err(ConfigError::invalid(
                path,
                format!("grid[{k}].values"),
                format!("holds {v}"),
            ));
        }
        super::validate::distinct(&format!("grid[{k}].values"), &a.values, |x| x)
            .map_err(|(f, r)| ConfigError::invalid(path, f, r))?;
        if map.grid[..k].iter().any(|b| b.param == a.param) {
            return Err(ConfigError::invalid(
                path,
                format!("grid[{k}].param"),
                format!("{:?} is already an axis", a.param),
            ));
        }
    }
    let total: f64 = map.grid.iter().map(|a| a.values.len() as f64).product();
    if total > MAX_POINTS {
        return Err(ConfigError::invalid(
            path,
            "grid",
            format!("has {total:.0} points; a map takes at most {MAX_POINTS} (split it into several maps)"),
        ));
    }
    let ms = measurements(&map.measure);
    if ms.is_empty() {
        return Err(ConfigError::invalid(
            path,
            "measure",
            "names nothing to measure: give saos, static_droplet, oscillating_droplet or film",
        ));
    }
    let has_drop = ms.iter().any(|(k, _)| *k != Protocol::Saos);
    if let Some(k) = map.grid.iter().position(|a| a.param == Param::Gamma) {
        if !has_drop {
            return Err(ConfigError::invalid(
                path,
                format!("grid[{k}].param"),
                "gamma is the PISMF coefficient: it needs a droplet or film measurement",
            ));
        }
    }
    let base = super::base_dir(path);
    let mut all = Vec::new();
    for point in map.points() {
        let mut row = Vec::new();
        for (kind, m) in &ms {
            let field = format!(
                "measure.{}.experiment",
                serde_json::to_value(kind)
                    .unwrap_or_default()
                    .as_str()
                    .unwrap_or("")
            );
            row.push(
                experiment_at(&map, &base, *kind, m, &point)
                    .map_err(|e| e.named_by(path, &field))?,
            );
        }
        all.push(row);
    }
    // After the points' own refusals. An expectation that names no point is a typo (a value
    // off the grid, or a γ in a map without one): it would excuse nothing.
    let points = map.points();
    for (k, e) in map.expect_failures.iter().enumerate() {
        if !points.iter().any(|p| {
            let (pif, gamma) = map.at(p);
            e.matches(&pif, gamma)
        }) {
            return Err(ConfigError::invalid(
                path,
                format!("expect_failures[{k}]"),
                "matches no point of the grid: each value it gives must be one the point has (an axis value, or the file's pif and gamma)",
            ));
        }
    }
    Ok((map, all))
}
