//! Study files: a convergence ladder or a set of stability cases, each run on an experiment
//! file with a JSON merge patch (see `patch`). The `experiment` paths resolve against the
//! study file's folder.

use super::{ConfigError, OutputConfig};
use crate::experiment::{Experiment, Protocol};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::Path;

/// What a convergence series is expected to show.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "outcome", rename_all = "snake_case", deny_unknown_fields)]
pub enum SeriesExpectation {
    /// The error falls with resolution: the 95% interval of the fitted order lies above 0
    /// (the default).
    Converges,
    /// The error does not fall: the 95% interval of the order does not lie above 0 (a series
    /// kept to show that a setting is needed).
    NoConvergence {
        /// Why it is expected not to converge.
        reason: String,
    },
    /// The error has reached a floor that this refinement does not lower: the finest two
    /// finished errors differ by at most `within` of the finest (e.g. 100²'s spatial error in
    /// a Δt ladder, where a power law in Δt fits a plateau by chance either way).
    Plateau {
        /// Largest relative change between the finest two errors (0 < within < 1).
        within: f64,
        /// Why the floor is expected.
        reason: String,
    },
    /// The fitted order lies in [min, max].
    Order {
        /// Lowest order expected.
        min: f64,
        /// Highest order expected.
        max: f64,
        /// Why.
        reason: String,
    },
}

/// One solver setting of a convergence study: a label and the patch that makes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeriesSpec {
    /// Legend label.
    pub label: String,
    /// Merge patch on the experiment (e.g. `{"solver": {"ppe_tolerance": 1e-4}}`).
    #[serde(default, deserialize_with = "super::patch::object")]
    pub patch: Option<Value>,
    /// What the series should show; it should converge when absent.
    #[serde(default)]
    pub expect: Option<SeriesExpectation>,
    /// This series' own ladder (e.g. lattices of the other parity); the study's when absent.
    #[serde(default)]
    pub resolutions: Option<Vec<usize>>,
    /// A further check: this series' errors lie within a fraction of another series' at the
    /// same resolution (e.g. lattices of the two parities).
    #[serde(default)]
    pub agrees_with: Option<Agreement>,
}

/// Two series of one study that should give the same error at the same resolution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Agreement {
    /// The other series' label.
    pub series: String,
    /// Largest |e / e_other − 1| allowed, e_other interpolated as a power law between the
    /// other series' neighbouring resolutions (0 < within < 1).
    pub within: f64,
    /// Why they should agree.
    pub reason: String,
}

/// What a convergence study refines.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Refine {
    /// The particle spacing: a resolution is particles per side or R/L0.
    #[default]
    Space,
    /// The time step at a fixed spacing: a resolution n runs the experiment's fixed
    /// `solver.dt` divided by n, so the fitted order is the scheme's order in time.
    Time,
}

/// A convergence study file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConvergenceStudy {
    /// Study name (also the default output folder name).
    pub name: String,
    /// The protocol.
    pub case: Protocol,
    /// The experiment file it runs (relative to the study file's folder).
    pub experiment: String,
    /// Merge patch applied to every run (e.g. a shorter t_end or a single frequency).
    #[serde(default, deserialize_with = "super::patch::object")]
    pub patch: Option<Value>,
    /// The error the order is fitted to (one of the case's metrics); the case's first if absent.
    #[serde(default)]
    pub metric: Option<String>,
    /// Resolutions: particles per side (Taylor–Green, SAOS along the wave axis) or R/L0 (drops);
    /// with `refine: "time"`, the divisors of the experiment's `solver.dt`.
    pub resolutions: Vec<usize>,
    /// What the ladder refines: the spacing (default) or the time step.
    #[serde(default)]
    pub refine: Refine,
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
                expect: None,
                resolutions: None,
                agrees_with: None,
            }]
        })
    }

    /// The ladder `series` runs: its own or the study's.
    pub fn resolutions_of<'a>(&'a self, series: &'a SeriesSpec) -> &'a [usize] {
        series.resolutions.as_deref().unwrap_or(&self.resolutions)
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

/// What a hard case is expected to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseExpectation {
    /// Run to its duration without a breakdown.
    Stable,
    /// Stop with a diagnostic before its duration.
    Stops,
}

/// One hard case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityCase {
    /// Case name (table row).
    pub name: String,
    /// The protocol whose scene is run.
    pub case: Protocol,
    /// The experiment file (relative to the study file's folder).
    pub experiment: String,
    /// Merge patch on it.
    #[serde(default, deserialize_with = "super::patch::object")]
    pub patch: Option<Value>,
    /// Simulated time (time).
    pub duration: f64,
    /// Push the step past one limit; the adaptive step otherwise.
    #[serde(default)]
    pub dt: Option<DtOverride>,
    /// What the case should do; either outcome passes when absent, as long as a stop comes
    /// with a diagnostic.
    #[serde(default)]
    pub expect: Option<CaseExpectation>,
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

/// Refuse a name that is not a plain folder name.
pub fn study_name(path: &Path, name: &str) -> Result<(), ConfigError> {
    super::validate::name(name).map_err(|(f, r)| ConfigError::invalid(path, f, r))
}

/// The analytic reference the convergence error is measured against must exist.
fn has_reference(path: &Path, e: &Experiment) -> Result<(), ConfigError> {
    match e {
        Experiment::Saos(s) if s.fluid.pif.is_some() => Err(ConfigError::invalid(
            path,
            "experiment",
            "a SAOS convergence study needs a Newtonian fluid (no fluid.pif): G'' = mu*omega is its reference",
        )),
        Experiment::StaticDroplet(d) | Experiment::OscillatingDroplet(d)
            if !d.surface_tension.expected_sigma().is_some_and(|s| s > 0.0) =>
        {
            Err(ConfigError::invalid(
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
    let mut s: ConvergenceStudy = super::read(path)?;
    s.output.resolve(&super::base_dir(path));
    study_name(path, &s.name)?;
    super::validate::threads_field("threads", s.threads)
        .map_err(|(f, r)| ConfigError::invalid(path, f, r))?;
    if let Some(m) = &s.metric {
        let known = s.case.metrics();
        if !known.contains(&m.as_str()) {
            return Err(ConfigError::invalid(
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
    ladder(path, "resolutions", &s.resolutions)?;
    let series = s.series();
    for (k, a) in series.iter().enumerate() {
        if let Some(r) = &a.resolutions {
            ladder(path, &format!("series[{k}].resolutions"), r)?;
        }
    }
    if series.is_empty() {
        return Err(ConfigError::invalid(
            path,
            "series",
            "needs at least one series (or leave it out)",
        ));
    }
    for (k, a) in series.iter().enumerate() {
        if let Some(SeriesExpectation::Order { min, max, .. }) = a.expect {
            if !(min.is_finite() && max.is_finite() && min <= max) {
                return Err(ConfigError::invalid(
                    path,
                    format!("series[{k}].expect"),
                    format!("needs finite min ≤ max (got {min}, {max})"),
                ));
            }
        }
        if let Some(SeriesExpectation::Plateau { within, .. }) = a.expect {
            if !(within > 0.0 && within < 1.0) {
                return Err(ConfigError::invalid(
                    path,
                    format!("series[{k}].expect.within"),
                    format!("must lie in (0, 1): the finest pair's relative change (got {within})"),
                ));
            }
        }
        if let Some(g) = &a.agrees_with {
            if !(g.within > 0.0 && g.within < 1.0) {
                return Err(ConfigError::invalid(
                    path,
                    format!("series[{k}].agrees_with.within"),
                    format!(
                        "must lie in (0, 1): the largest relative gap between the errors (got {})",
                        g.within
                    ),
                ));
            }
            if g.series == a.label || !series.iter().any(|b| b.label == g.series) {
                return Err(ConfigError::invalid(
                    path,
                    format!("series[{k}].agrees_with.series"),
                    format!("`{}` is not another series of this study", g.series),
                ));
            }
            // The gap is read between the other series' neighbouring resolutions, so a ladder
            // wholly outside the other's range would only fail after every run has finished.
            let other = s.resolutions_of(series.iter().find(|b| b.label == g.series).unwrap());
            let (lo, hi) = (
                other.iter().min().copied().unwrap_or(0),
                other.iter().max().copied().unwrap_or(0),
            );
            if !s.resolutions_of(a).iter().any(|&n| lo <= n && n <= hi) {
                return Err(ConfigError::invalid(
                    path,
                    format!("series[{k}].agrees_with.series"),
                    format!(
                        "no resolution of this series lies in `{}`'s range {lo}…{hi}, so no error could be compared",
                        g.series
                    ),
                ));
            }
        }
        if a.label.trim().is_empty() {
            return Err(ConfigError::invalid(
                path,
                format!("series[{k}].label"),
                "must not be empty",
            ));
        }
        if series[..k].iter().any(|b| b.label == a.label) {
            return Err(ConfigError::invalid(
                path,
                format!("series[{k}].label"),
                format!("`{}` is used twice", a.label),
            ));
        }
    }
    let exp_path = super::resolve(&super::base_dir(path), &s.experiment);
    let exp_path = exp_path.as_path();
    let common = s.patch.clone().unwrap_or(Value::Null);
    let base = s
        .case
        .load_patched(exp_path, &[&common], "study patch")
        .map_err(|e| e.named_by(path, "experiment"))?;
    has_reference(path, &base)?;
    let mut all = Vec::new();
    for a in &series {
        let own = a.patch.clone().unwrap_or(Value::Null);
        // A time ladder divides the step each series runs at: its own patch may set it.
        let dt = match s.refine {
            Refine::Space => None,
            Refine::Time => {
                let label = format!("series `{}`", a.label);
                let own_base = s.case.load_patched(exp_path, &[&common, &own], &label)?;
                Some(fixed_dt(path, &own_base)?)
            }
        };
        let mut row = Vec::new();
        for &n in s.resolutions_of(a) {
            let res = match dt {
                None => s.case.resolution_patch(&base, n),
                Some(dt) => serde_json::json!({ "solver": { "dt": dt / n as f64 } }),
            };
            let label = format!("series `{}`, resolution {n}", a.label);
            row.push(
                s.case
                    .load_patched(exp_path, &[&common, &own, &res], &label)?,
            );
        }
        all.push(row);
    }
    // The step-halving metric exists only where the runs have their companions.
    if let Some(m) = s.metric.as_deref().filter(|m| m.ends_with("_dt_halving")) {
        for (a, row) in series.iter().zip(&all) {
            if !row.iter().all(Experiment::halves_step) {
                return Err(ConfigError::invalid(
                    path,
                    "metric",
                    format!("`{m}` needs `step_halving: true` in the experiment or a patch (series `{}` runs without it)", a.label),
                ));
            }
        }
    }
    Ok((s, all))
}

/// A ladder fits an order with a confidence interval: at least 4 rungs, each 1.3–2× the last.
fn ladder(path: &Path, field: &str, r: &[usize]) -> Result<(), ConfigError> {
    if r.len() < 4 {
        return Err(ConfigError::invalid(
            path,
            field,
            format!(
                "needs at least 4 resolutions to fit an order with a confidence interval (got {})",
                r.len()
            ),
        ));
    }
    for k in 1..r.len() {
        let ratio = r[k] as f64 / r[k - 1].max(1) as f64;
        // Integer resolutions cannot hit 1.3 exactly (the 2D drop ladder 12, 16, 24, 32, 48 steps by 4/3): allow the rounding of one unit.
        let slack = 1.0 / r[k - 1].max(1) as f64;
        if !(1.3 - slack..=2.0 + slack).contains(&ratio) {
            return Err(ConfigError::invalid(
                path,
                format!("{field}[{k}]"),
                format!(
                    "must be 1.3–2× the previous resolution (got {} after {}, ratio {ratio:.3})",
                    r[k],
                    r[k - 1]
                ),
            ));
        }
    }
    Ok(())
}

/// The fixed step (time) a time-refinement ladder divides: the experiment's `solver.dt`.
fn fixed_dt(path: &Path, base: &Experiment) -> Result<f64, ConfigError> {
    base.config()["solver"]["dt"]
        .as_f64()
        .filter(|dt| *dt > 0.0)
        .ok_or_else(|| {
            ConfigError::invalid(
                path,
                "refine",
                "`time` refines a fixed step: set `solver.dt` in the experiment or the study's patch",
            )
        })
}

/// Read and validate a stability study; every case's experiment is built and validated before
/// anything runs.
pub fn load_stability(path: &Path) -> Result<(StabilityStudy, Vec<Experiment>), ConfigError> {
    let mut s: StabilityStudy = super::read(path)?;
    s.output.resolve(&super::base_dir(path));
    study_name(path, &s.name)?;
    super::validate::threads_field("threads", s.threads)
        .map_err(|(f, r)| ConfigError::invalid(path, f, r))?;
    if s.cases.is_empty() {
        return Err(ConfigError::invalid(
            path,
            "cases",
            "needs at least one case",
        ));
    }
    let mut exps = Vec::new();
    for (k, c) in s.cases.iter().enumerate() {
        if c.name.trim().is_empty() || s.cases[..k].iter().any(|b| b.name == c.name) {
            return Err(ConfigError::invalid(
                path,
                format!("cases[{k}].name"),
                "must be non-empty and unique",
            ));
        }
        // It names the case's series file (`series/energy_<name>.csv`).
        if c.name.contains(['/', '\\']) || c.name.contains("..") {
            return Err(ConfigError::invalid(
                path,
                format!("cases[{k}].name"),
                "must not hold '/', '\\' or '..': it names the case's series file",
            ));
        }
        super::validate::file_name_part(&format!("cases[{k}].name"), &c.name)
            .map_err(|(f, r)| ConfigError::invalid(path, f, r))?;
        let duration = format!("cases[{k}].duration");
        super::validate::positive(&duration, c.duration)
            .map_err(|(f, r)| ConfigError::invalid(path, f, r))?;
        if let Some(d) = c.dt {
            // As the solver's own factors: below 10⁻⁴ a case is not a test of a limit but a
            // run of 10⁴ times its steps.
            if !(d.factor.is_finite() && d.factor >= 1e-4) {
                return Err(ConfigError::invalid(
                    path,
                    format!("cases[{k}].dt.factor"),
                    format!(
                        "must be a finite number ≥ 10⁻⁴ (got {})",
                        super::validate::shown(d.factor)
                    ),
                ));
            }
        }
        let own = c.patch.clone().unwrap_or(Value::Null);
        let file = super::resolve(&super::base_dir(path), &c.experiment);
        let exp = c
            .case
            .load_patched(&file, &[&own], &format!("case `{}`", c.name))
            .map_err(|e| e.named_by(path, &format!("cases[{k}].experiment")))?;
        // A multiple of a limit and a fixed step are two different steps: which one the case
        // tests would otherwise be a silent choice.
        let fixed = match &exp {
            Experiment::TaylorGreen(t) => t.solver.dt,
            Experiment::Saos(e) => e.solver.dt,
            Experiment::StaticDroplet(e) | Experiment::OscillatingDroplet(e) => e.solver.dt,
            Experiment::Film(e) => e.solver.dt,
        };
        if let (Some(_), Some(f)) = (c.dt, fixed) {
            return Err(ConfigError::invalid(
                path,
                format!("cases[{k}].dt"),
                format!("the case's experiment fixes its step (solver.dt = {f}); a case steps either at that fixed step or at a multiple of a limit, not both: drop one"),
            ));
        }
        // The vortex's own t_end is bounded by its decay; a case stepping it longer must be too.
        if let Experiment::TaylorGreen(t) = &exp {
            let longest = super::validate::taylor_green_lifetime(t.reynolds);
            if c.duration > longest {
                return Err(ConfigError::invalid(
                    path,
                    duration,
                    format!("{} is past the time at which the vortex has decayed to 10⁻¹² of its start (t = {longest:.4e} at Re = {}): its energy would be round-off", c.duration, t.reynolds),
                ));
            }
        }
        exps.push(exp);
    }
    Ok((s, exps))
}
