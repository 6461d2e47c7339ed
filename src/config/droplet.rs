//! Droplet experiment files: the static (Young–Laplace) and oscillating (Rayleigh) protocols
//! share one description of the drop; each command reads its own block.

use super::{FluidConfig, KernelConfig, OutputConfig};
use crate::engine::free_surface::FreeSurface;
use crate::engine::settings::SolverSettings;
use crate::physics::surface::CurvatureMethod;
use serde::{Deserialize, Serialize};

/// Which surface-tension model acts on the drop.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum SurfaceTensionConfig {
    /// No surface force: the drop should stay as it is and measure σ ≈ 0.
    None,
    /// Continuum surface force with a prescribed σ (force in 2D, force/length in 3D).
    Csf {
        /// Surface tension σ.
        sigma: f64,
        /// Curvature estimator: `surface_fit` (default) or `surface_divergence`.
        #[serde(default)]
        curvature: CurvatureMethod,
    },
    /// Particle interaction surface minimisation force with coefficient γ (1/time²):
    /// Akinci's −γ m (n_i − n_j), not the gradient of an energy (it can ring).
    Pismf {
        /// Coefficient γ; the σ it yields is measured.
        gamma: f64,
    },
    /// Energy-based PISMF: the force −∂E/∂x of E = (γ/2) Σ_k |n_k|² (γ in energy units).
    PismfEnergy {
        /// Coefficient γ (energy); the σ it yields is measured.
        gamma: f64,
    },
}

impl SurfaceTensionConfig {
    /// The σ the model should produce, where it is prescribed (`None` for PISMF).
    pub fn expected_sigma(&self) -> Option<f64> {
        match *self {
            Self::None => Some(0.0),
            Self::Csf { sigma, .. } => Some(sigma),
            Self::Pismf { .. } | Self::PismfEnergy { .. } => None,
        }
    }

    /// Short name for tables.
    pub fn name(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Csf { .. } => "csf",
            Self::Pismf { .. } => "pismf",
            Self::PismfEnergy { .. } => "pismf_energy",
        }
    }
}

/// The lattice a drop is cut from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Packing {
    /// The square (cubic) lattice of spacing L0.
    #[default]
    Square,
    /// The triangular (hexagonal) lattice with one particle per area L0², 2D only: its second
    /// and fourth lattice moments are isotropic, so an operator's square-lattice anisotropy
    /// (the central viscous form's shear gain) drops out.
    Hexagonal,
}

/// The drop and its box.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropConfig {
    /// Radius R of the circular (spherical) drop (length).
    pub radius: f64,
    /// Lattice spacing L0 (length): the particle volume is L0^d in either packing.
    pub spacing: f64,
    /// The lattice the drop is cut from: `square` (default) or `hexagonal` (2D).
    #[serde(default)]
    pub packing: Packing,
    /// Edge length of the cubic periodic box (length).
    #[serde(rename = "box")]
    pub box_length: f64,
    /// Several radii for the static protocol's fit p_in = p_offset + σ/R (length); `radius`
    /// is used alone when absent.
    #[serde(default)]
    pub radii: Option<Vec<f64>>,
}

impl DropConfig {
    /// The radii the static protocol runs (length).
    pub fn static_radii(&self) -> Vec<f64> {
        self.radii.clone().unwrap_or_else(|| vec![self.radius])
    }
}

/// When the static drop counts as settled, and how its pressure is averaged.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EquilibriumConfig {
    /// Longest simulated time (time).
    pub duration: f64,
    /// Stop once the kinetic energy falls below this fraction of its peak (dimensionless).
    pub kinetic_energy_ratio: f64,
    /// Fraction of the run, at its end, over which the inner pressure is averaged.
    pub average_fraction: f64,
    /// Release the drop at rest from the mode-2 ellipse (ellipsoid) of this amplitude ε
    /// instead of the circle: it must relax to the circle of equal area (dimensionless).
    pub initial_ellipse: Option<f64>,
}

impl Default for EquilibriumConfig {
    fn default() -> Self {
        Self {
            duration: 1.0,
            kinetic_energy_ratio: 1e-3,
            average_fraction: 0.25,
            initial_ellipse: None,
        }
    }
}

/// How the oscillating drop is set ringing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Perturbation {
    /// Divergence-free mode-2 velocity of Adami et al. (2010): u = V0 x (1 − y²/(r0 r)) e^(−r/r0)/r0,
    /// v = −V0 y (1 − x²/(r0 r)) e^(−r/r0)/r0.
    Velocity {
        /// V0 (length/time).
        v0: f64,
        /// r0 (length).
        r0: f64,
    },
    /// An ellipse of semi-axes R(1 + ε) and R/(1 + ε) (area kept), released at rest, its long
    /// axis turned by `angle` from the lattice's x axis (a 45° drop oscillates along the
    /// lattice's diagonals: the test of the operators' lattice anisotropy).
    Ellipse {
        /// ε (dimensionless).
        amplitude: f64,
        /// Angle of the long axis from x, in the x–y plane (degrees).
        #[serde(default)]
        angle: f64,
        /// How the ellipse is made from the lattice: `cut` or `stretched`.
        #[serde(default)]
        start: EllipseStart,
    },
}

/// How a released ellipse is made from the lattice.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EllipseStart {
    /// The lattice sites inside the ellipse: its staircase edge differs with the angle (on the
    /// hexagonal lattice, 0° and 30° gave decay rates 15% apart).
    #[default]
    Cut,
    /// The circular drop's sites mapped affinely onto the ellipse (area kept): the same particles
    /// at every angle, so the start carries no lattice content of its own (0° and 30° on the
    /// hexagonal lattice agree to 0.05%).
    Stretched,
}

/// The oscillating-drop protocol.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OscillationConfig {
    /// Mode number n; only 2 is supported.
    pub mode: u32,
    /// The initial perturbation.
    pub perturbation: Perturbation,
    /// Run length in Rayleigh periods of the prescribed σ (CSF only).
    pub periods: Option<f64>,
    /// Run length (time); overrides `periods`, required when σ is not prescribed.
    pub duration: Option<f64>,
}

impl Default for OscillationConfig {
    fn default() -> Self {
        Self {
            mode: 2,
            perturbation: Perturbation::Ellipse {
                amplitude: 0.05,
                angle: 0.0,
                start: EllipseStart::Cut,
            },
            periods: Some(3.0),
            duration: None,
        }
    }
}

/// A droplet experiment file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropletExperiment {
    /// Experiment name (also the default output folder name).
    pub name: String,
    /// Spatial dimension: 2 or 3.
    pub dimension: usize,
    /// The fluid.
    pub fluid: FluidConfig,
    /// The surface-tension model.
    pub surface_tension: SurfaceTensionConfig,
    /// The drop and its box.
    pub droplet: DropConfig,
    /// Static protocol settings.
    #[serde(default)]
    pub equilibrium: EquilibriumConfig,
    /// Oscillating protocol settings.
    #[serde(default)]
    pub oscillation: OscillationConfig,
    /// A planar film of the same fluid run beside the static drops, for the σ of its pair
    /// forces (read by `rheo droplet`; absent: no film).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub film: Option<super::film::FilmBeside>,
    /// Kernel settings.
    #[serde(default)]
    pub kernel: KernelConfig,
    /// Free-surface detection.
    #[serde(default)]
    pub free_surface: FreeSurface,
    /// Numerical settings.
    #[serde(default)]
    pub solver: SolverSettings,
    /// Self-check tolerances.
    #[serde(default)]
    pub checks: DropletChecks,
    /// Output settings.
    #[serde(default)]
    pub output: OutputConfig,
    /// Worker threads (default: all cores).
    #[serde(default)]
    pub threads: Option<usize>,
}

/// Tolerances of the droplet self-checks (relative errors against theory).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DropletChecks {
    /// σ from the Laplace jump (static) or from the damped period (oscillating) against the
    /// prescribed σ.
    pub sigma_relative: f64,
    /// Damped period against the exact viscous theory; None: 1% in 2D, 2% in 3D.
    pub period_relative: Option<f64>,
    /// Decay rate against the exact viscous theory; None: 3% in 2D, 5% in 3D.
    pub damping_relative: Option<f64>,
    /// A drop released from an ellipse: |D_end − D_0 Z(t_end)| / |D_0| allowed, the final
    /// deformation against the exact linear response's, relative to the initial one.
    pub relaxation_relative: f64,
}

impl Default for DropletChecks {
    fn default() -> Self {
        Self {
            sigma_relative: 0.05,
            period_relative: None,
            damping_relative: None,
            relaxation_relative: 0.02,
        }
    }
}

/// The droplet tolerances with the dimension's defaults filled in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DropletTolerances {
    /// See `DropletChecks::sigma_relative`.
    pub sigma_relative: f64,
    /// See `DropletChecks::period_relative`.
    pub period_relative: f64,
    /// See `DropletChecks::damping_relative`.
    pub damping_relative: f64,
}

impl DropletChecks {
    /// The tolerances in dimension `dim`: the defaults are the accuracy the oscillating drop
    /// is required to reach against the exact theory (2D at R/L0 = 24: 1% and 3%; 3D at
    /// R/L0 = 10: 2% and 5%).
    pub fn resolved(&self, dim: usize) -> DropletTolerances {
        let (p, d) = if dim == 2 { (0.01, 0.03) } else { (0.02, 0.05) };
        DropletTolerances {
            sigma_relative: self.sigma_relative,
            period_relative: self.period_relative.unwrap_or(p),
            damping_relative: self.damping_relative.unwrap_or(d),
        }
    }
}
