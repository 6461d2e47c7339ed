//! Taylor–Green experiment files: the decaying vortex in the unit periodic square, the
//! benchmark other SPH codes publish (Re = 100, 100×100, t = 0.5).

use super::{KernelConfig, OutputConfig};
use crate::engine::settings::SolverSettings;
use serde::{Deserialize, Serialize};

/// Tolerances of the Taylor–Green self-check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaylorGreenChecks {
    /// |max|u| / (U e^{bt}) − 1| allowed at the end.
    pub u_max_relative: f64,
    /// L1 velocity error Σ|u − u_exact| / Σ|u_exact| allowed at the end (null: reported only).
    pub l1_velocity: Option<f64>,
    /// L1 pressure error Σ|p − p̄ − p_exact| / Σ|p_exact| allowed at the end (null: reported only).
    pub l1_pressure: Option<f64>,
    /// |rate / 2b − 1| allowed for the kinetic-energy rate over the run (null: reported only).
    pub energy_rate_relative: Option<f64>,
}

impl Default for TaylorGreenChecks {
    fn default() -> Self {
        Self {
            u_max_relative: 0.02,
            l1_velocity: None,
            l1_pressure: None,
            energy_rate_relative: None,
        }
    }
}

/// A Taylor–Green experiment file (U = 1, L = 1, ρ = 1, ν = 1/Re).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaylorGreenExperiment {
    /// Experiment name (also the default output folder name).
    pub name: String,
    /// Reynolds number U L / ν.
    pub reynolds: f64,
    /// Particles per side of the square lattice.
    pub particles: usize,
    /// The lattice moved by this fraction of its spacing along both axes, in [0, 1): ½ takes
    /// an n ≡ 2 (mod 4) lattice's rows off the vortex's separatrices (and puts n ≡ 0's on them).
    /// Left out of a written config when 0, so that folders from before it still resume.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub lattice_offset: f64,
    /// End time (time).
    pub t_end: f64,
    /// Kernel settings.
    #[serde(default)]
    pub kernel: KernelConfig,
    /// Numerical settings.
    #[serde(default)]
    pub solver: SolverSettings,
    /// Also run the vortex at half the step and record how far its particles' velocities are
    /// from this run's (the time error's step-halving estimate); needs a fixed `solver.dt`.
    /// Left out of a written config when false, so that folders from before it still resume.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub step_halving: bool,
    /// Self-check tolerances.
    #[serde(default)]
    pub checks: TaylorGreenChecks,
    /// Output settings.
    #[serde(default)]
    pub output: OutputConfig,
    /// Worker threads (default: all cores).
    #[serde(default)]
    pub threads: Option<usize>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}
