//! `summary.json`: the one typed record every results folder carries, written by `output/`
//! and read back by `report/`: what ran, from which build, each check and what it cost.

use super::check::{Check, Verdict};
use super::cost::CostTotals;
use crate::provenance::Provenance;
use serde::{Deserialize, Serialize};

/// The fitted order of one convergence series, as the report shows it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeriesOrder {
    /// Series label.
    pub series: String,
    /// Fitted order p of error ≈ C N^(−p), where at least two runs succeeded.
    pub order: Option<f64>,
    /// Half-width of its 95% interval.
    pub ci95: Option<f64>,
    /// R² of the log–log line.
    pub r_squared: Option<f64>,
    /// Runs used in the fit.
    pub points: usize,
}

/// One stability case, as the report shows it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseOutcome {
    /// Case name.
    pub name: String,
    /// Reached its duration without a breakdown.
    pub stable: bool,
    /// The diagnostic that stopped it.
    pub diagnostic: Option<String>,
    /// Steps taken.
    pub steps: usize,
    /// Time reached (time).
    pub t_end: f64,
    /// Largest single-step particle displacement over h.
    pub max_step_displacement_over_h: f64,
    /// First step over the smallest limit, where a limit applied.
    pub dt_over_smallest_limit: Option<f64>,
    /// The limit that bound the first step.
    pub binding_limit: String,
}

/// The σ and offset of the static fit p_in = p_offset + σ/R (2D) or 2σ/R (3D).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InverseRadiusFit {
    /// Intercept (pressure).
    pub p_offset: f64,
    /// Surface tension from the slope.
    pub sigma: f64,
}

/// What is particular to each kind of results folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Details {
    /// A SAOS frequency sweep.
    Saos {
        /// The single-mode Maxwell fit to its moduli.
        #[serde(default)]
        maxwell: Option<rheo_analysis::maxwell::MaxwellFit>,
    },
    /// Static drops at one or several radii.
    StaticDroplet {
        /// The 1/R fit over the radii that ran.
        fit: Option<InverseRadiusFit>,
        /// σ of the film run beside the drops (the pair forces' σ), where there is one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        film_sigma: Option<f64>,
    },
    /// An oscillating drop.
    OscillatingDroplet,
    /// The Taylor–Green vortex.
    TaylorGreen,
    /// Planar films.
    Film {
        /// The pair law's references.
        references: crate::protocols::film::FilmReferences,
    },
    /// A convergence ladder.
    Convergence {
        /// The protocol.
        case: String,
        /// The error the orders are fitted to.
        metric: String,
        /// One fitted order per series.
        orders: Vec<SeriesOrder>,
    },
    /// A set of stability cases.
    Stability {
        /// The cases, in file order.
        cases: Vec<CaseOutcome>,
    },
    /// A PIF-parameter map.
    Map {
        /// Grid points.
        points: usize,
        /// Rows whose run failed.
        failed_rows: usize,
    },
    /// A tuning run.
    Tune,
    /// `rheo bench`.
    Bench,
}

impl Details {
    /// The kind's name (`saos`, `static_droplet`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Saos { .. } => "saos",
            Self::StaticDroplet { .. } => "static_droplet",
            Self::OscillatingDroplet => "oscillating_droplet",
            Self::TaylorGreen => "taylor_green",
            Self::Film { .. } => "film",
            Self::Convergence { .. } => "convergence",
            Self::Stability { .. } => "stability",
            Self::Map { .. } => "map",
            Self::Tune => "tune",
            Self::Bench => "bench",
        }
    }
}

/// The record of one results folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Experiment (or study) name.
    pub name: String,
    /// The build that produced it.
    pub provenance: Provenance,
    /// The experiment file, as given.
    pub experiment_file: String,
    /// The configuration as parsed, every default filled in.
    pub config: serde_json::Value,
    /// Every check, in the order the protocol made them.
    pub checks: Vec<Check>,
    /// The checks combined (`Verdict::combine`).
    pub verdict: Verdict,
    /// What the runs cost.
    pub cost: CostTotals,
    /// The sentence the results come to, where there is one.
    #[serde(default)]
    pub finding: Option<String>,
    /// What is particular to the kind.
    pub details: Details,
}

impl Summary {
    /// A summary of `checks` made by this build; the verdict is combined from the checks.
    pub fn new(
        name: impl Into<String>,
        experiment_file: impl Into<String>,
        config: serde_json::Value,
        checks: Vec<Check>,
        cost: CostTotals,
        details: Details,
    ) -> Self {
        Self {
            name: name.into(),
            provenance: Provenance::build(),
            experiment_file: experiment_file.into(),
            config,
            verdict: Verdict::combine(checks.iter().map(|c| c.verdict)),
            checks,
            cost,
            finding: None,
            details,
        }
    }

    /// The same summary with its finding.
    pub fn with_finding(mut self, finding: impl Into<String>) -> Self {
        self.finding = Some(finding.into());
        self
    }

    /// The kind's name.
    pub fn kind(&self) -> &'static str {
        self.details.kind()
    }
}
