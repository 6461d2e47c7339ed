//! Study files: a convergence ladder or a set of stability cases, each run on a bundled
//! experiment file with a JSON merge patch (see `patch`).

use super::droplet::DropletExperiment;
use super::taylor_green::TaylorGreenExperiment;
use super::{patch, ConfigError, OutputConfig, SaosExperiment};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::path::Path;

/// Which protocol a study runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseKind {
    /// Taylor–Green vortex (error: max|u| against U e^{bt}).
    TaylorGreen,
    /// Newtonian SAOS (error: largest |G″/(μω) − 1| over the file's frequencies).
    Saos,
    /// Static drop (error: |σ/σ_prescribed − 1| from the Laplace jump).
    StaticDroplet,
    /// Oscillating drop (error: |T/T_Rayleigh − 1|).
    OscillatingDroplet,
}

/// An experiment of any protocol, parsed and validated.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum Experiment {
    /// Taylor–Green.
    TaylorGreen(TaylorGreenExperiment),
    /// SAOS.
    Saos(SaosExperiment),
    /// A static drop.
    StaticDroplet(DropletExperiment),
    /// An oscillating drop.
    OscillatingDroplet(DropletExperiment),
}

impl Experiment {
    /// Its protocol.
    pub fn kind(&self) -> CaseKind {
        match self {
            Self::TaylorGreen(_) => CaseKind::TaylorGreen,
            Self::Saos(_) => CaseKind::Saos,
            Self::StaticDroplet(_) => CaseKind::StaticDroplet,
            Self::OscillatingDroplet(_) => CaseKind::OscillatingDroplet,
        }
    }
}

impl CaseKind {
    /// The errors against theory this protocol measures; the first is a study's default.
    pub fn metrics(self) -> &'static [&'static str] {
        match self {
            Self::TaylorGreen => &["u_max", "l1_velocity", "l1_pressure", "energy_rate"],
            Self::Saos => &["g_loss", "g_storage"],
            Self::StaticDroplet => &["sigma"],
            Self::OscillatingDroplet => &["period", "damping", "sigma"],
        }
    }

    /// Load the experiment file at `path` as this protocol with `patches` applied.
    pub fn load(
        self,
        path: &Path,
        patches: &[&Value],
        label: &str,
    ) -> Result<Experiment, ConfigError> {
        use super::validate as v;
        Ok(match self {
            Self::TaylorGreen => {
                Experiment::TaylorGreen(patch::load(path, patches, label, v::taylor_green)?)
            }
            Self::Saos => Experiment::Saos(patch::load(path, patches, label, v::saos)?),
            Self::StaticDroplet => {
                Experiment::StaticDroplet(patch::load(path, patches, label, |e| {
                    v::droplet(e, false)
                })?)
            }
            Self::OscillatingDroplet => {
                Experiment::OscillatingDroplet(patch::load(path, patches, label, |e| {
                    v::droplet(e, true)
                })?)
            }
        })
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
        }
    }
}

/// One solver setting of a convergence study: a label and the patch that makes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeriesSpec {
    /// Legend label.
    pub label: String,
    /// Merge patch on the experiment (e.g. `{"solver": {"ppe_tolerance": 1e-4}}`).
    #[serde(default)]
    pub patch: Option<Value>,
}

/// A convergence study file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConvergenceStudy {
    /// Study name (also the default output folder name).
    pub name: String,
    /// The protocol.
    pub case: CaseKind,
    /// The experiment file it runs (path relative to the working directory).
    pub experiment: String,
    /// Merge patch applied to every run (e.g. a shorter t_end or a single frequency).
    #[serde(default)]
    pub patch: Option<Value>,
    /// The error the order is fitted to (one of the case's metrics); the case's first if absent.
    #[serde(default)]
    pub metric: Option<String>,
    /// Resolutions: particles per side (Taylor–Green, SAOS along the wave axis) or R/L0 (drops).
    pub resolutions: Vec<usize>,
    /// Solver settings, one series each; one default series when absent.
    #[serde(default)]
    pub series: Option<Vec<SeriesSpec>>,
    /// Output settings.
    #[serde(default)]
    pub output: OutputConfig,
    /// Worker threads per run (default: all cores).
    #[serde(default)]
    pub threads: Option<usize>,
}

impl ConvergenceStudy {
    /// The series, with the default one filled in.
    pub fn series(&self) -> Vec<SeriesSpec> {
        self.series.clone().unwrap_or_else(|| {
            vec![SeriesSpec {
                label: "default".into(),
                patch: None,
            }]
        })
    }
}

/// Which time-step limit a stability case overrides.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// cfl · L0 / u_max.
    Cfl,
    /// Explicit viscosity: factor · L0² / ν.
    Viscous,
    /// Body force: factor · sqrt(h / |a|).
    Body,
    /// The force models' own limits (capillary, PIF stiffness).
    Force,
}

/// A time step set to `factor` times one limit, the others ignored.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DtOverride {
    /// The limit.
    pub limit: LimitKind,
    /// Multiple of that limit (2 = twice the allowed step).
    pub factor: f64,
}

/// One hard case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityCase {
    /// Case name (table row).
    pub name: String,
    /// The protocol whose scene is run.
    pub case: CaseKind,
    /// The experiment file.
    pub experiment: String,
    /// Merge patch on it.
    #[serde(default)]
    pub patch: Option<Value>,
    /// Simulated time (time).
    pub duration: f64,
    /// Push the step past one limit; the adaptive step otherwise.
    #[serde(default)]
    pub dt: Option<DtOverride>,
}

/// A stability study file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityStudy {
    /// Study name (also the default output folder name).
    pub name: String,
    /// The cases.
    pub cases: Vec<StabilityCase>,
    /// Output settings.
    #[serde(default)]
    pub output: OutputConfig,
    /// Worker threads (cases run in parallel, default: all cores).
    #[serde(default)]
    pub threads: Option<usize>,
}

fn invalid(path: &Path, field: impl Into<String>, reason: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        path: path.display().to_string(),
        field: field.into(),
        reason: reason.into(),
    }
}

fn study_name(path: &Path, name: &str) -> Result<(), ConfigError> {
    if name.trim().is_empty() || name.contains(['/', '\\']) || name.contains("..") {
        return Err(invalid(
            path,
            "name",
            "must be a non-empty folder name without '/', '\\' or '..'",
        ));
    }
    Ok(())
}

/// The analytic reference the convergence error is measured against must exist.
fn has_reference(path: &Path, e: &Experiment) -> Result<(), ConfigError> {
    match e {
        Experiment::Saos(s) if s.fluid.pif.is_some() => Err(invalid(
            path,
            "experiment",
            "a SAOS convergence study needs a Newtonian fluid (no fluid.pif): G'' = mu*omega is its reference",
        )),
        Experiment::StaticDroplet(d) | Experiment::OscillatingDroplet(d)
            if !d.surface_tension.expected_sigma().is_some_and(|s| s > 0.0) =>
        {
            Err(invalid(
                path,
                "experiment",
                "a droplet convergence study needs a prescribed sigma > 0 (csf) as its reference",
            ))
        }
        _ => Ok(()),
    }
}

/// Read and validate a convergence study; every run's experiment is built and validated
/// before anything runs. Returns the study and the experiments, `[series][resolution]`.
pub fn load_convergence(
    path: &Path,
) -> Result<(ConvergenceStudy, Vec<Vec<Experiment>>), ConfigError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: p.clone(),
        source,
    })?;
    let s: ConvergenceStudy = super::parse(&text, &p)?;
    study_name(path, &s.name)?;
    if s.threads == Some(0) {
        return Err(invalid(path, "threads", "must be at least 1"));
    }
    if let Some(m) = &s.metric {
        let known = s.case.metrics();
        if !known.contains(&m.as_str()) {
            return Err(invalid(
                path,
                "metric",
                format!(
                    "`{m}` is not measured by {:?}; it measures {}",
                    s.case,
                    known.join(", ")
                ),
            ));
        }
    }
    let r = &s.resolutions;
    if r.len() < 4 {
        return Err(invalid(
            path,
            "resolutions",
            format!(
                "needs at least 4 resolutions to fit an order with a confidence interval (got {})",
                r.len()
            ),
        ));
    }
    for k in 1..r.len() {
        let ratio = r[k] as f64 / r[k - 1].max(1) as f64;
        // Integer resolutions cannot hit 1.4 exactly: allow the rounding of one unit.
        let slack = 1.0 / r[k - 1].max(1) as f64;
        if !(1.4 - slack..=2.0 + slack).contains(&ratio) {
            return Err(invalid(
                path,
                format!("resolutions[{k}]"),
                format!(
                    "must be 1.4–2× the previous resolution (got {} after {}, ratio {ratio:.3})",
                    r[k],
                    r[k - 1]
                ),
            ));
        }
    }
    let series = s.series();
    if series.is_empty() {
        return Err(invalid(
            path,
            "series",
            "needs at least one series (or leave it out)",
        ));
    }
    for (k, a) in series.iter().enumerate() {
        if a.label.trim().is_empty() {
            return Err(invalid(
                path,
                format!("series[{k}].label"),
                "must not be empty",
            ));
        }
        if series[..k].iter().any(|b| b.label == a.label) {
            return Err(invalid(
                path,
                format!("series[{k}].label"),
                format!("`{}` is used twice", a.label),
            ));
        }
    }
    let exp_path = Path::new(&s.experiment);
    let common = s.patch.clone().unwrap_or(Value::Null);
    let base = s.case.load(exp_path, &[&common], "study patch")?;
    has_reference(path, &base)?;
    let mut all = Vec::new();
    for a in &series {
        let own = a.patch.clone().unwrap_or(Value::Null);
        let mut row = Vec::new();
        for &n in r {
            let res = s.case.resolution_patch(&base, n);
            let label = format!("series `{}`, resolution {n}", a.label);
            row.push(s.case.load(exp_path, &[&common, &own, &res], &label)?);
        }
        all.push(row);
    }
    Ok((s, all))
}

/// Read and validate a stability study; every case's experiment is built and validated before
/// anything runs.
pub fn load_stability(path: &Path) -> Result<(StabilityStudy, Vec<Experiment>), ConfigError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: p.clone(),
        source,
    })?;
    let s: StabilityStudy = super::parse(&text, &p)?;
    study_name(path, &s.name)?;
    if s.threads == Some(0) {
        return Err(invalid(path, "threads", "must be at least 1"));
    }
    if s.cases.is_empty() {
        return Err(invalid(path, "cases", "needs at least one case"));
    }
    let mut exps = Vec::new();
    for (k, c) in s.cases.iter().enumerate() {
        if c.name.trim().is_empty() || s.cases[..k].iter().any(|b| b.name == c.name) {
            return Err(invalid(
                path,
                format!("cases[{k}].name"),
                "must be non-empty and unique",
            ));
        }
        if !(c.duration.is_finite() && c.duration > 0.0) {
            return Err(invalid(
                path,
                format!("cases[{k}].duration"),
                format!("must be a positive time (got {})", c.duration),
            ));
        }
        if let Some(d) = c.dt {
            if !(d.factor.is_finite() && d.factor > 0.0) {
                return Err(invalid(
                    path,
                    format!("cases[{k}].dt.factor"),
                    format!("must be positive (got {})", d.factor),
                ));
            }
        }
        let own = c.patch.clone().unwrap_or(Value::Null);
        exps.push(c.case.load(
            Path::new(&c.experiment),
            &[&own],
            &format!("case `{}`", c.name),
        )?);
    }
    Ok((s, exps))
}
