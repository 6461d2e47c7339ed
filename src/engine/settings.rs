//! Numerical settings of the ISPH step, as read from the `solver` block of an experiment file.

use super::linear_solve::Preconditioner;
use serde::{Deserialize, Serialize};

/// Discrete form of the pressure gradient (physics.md, "Discrete operators").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GradientForm {
    /// Σ m_j (p_i/ρ_i² + p_j/ρ_j²) ∇W: antisymmetric, conserves momentum.
    Symmetric,
    /// Σ m_j (p_i + p_j)/(ρ_i ρ_j) ∇W: antisymmetric, conserves momentum.
    SymmetricProduct,
    /// Σ m_j (p_j − p_i)/(ρ_i ρ_j) ∇W: exact for a constant pressure, not conservative.
    Difference,
}

/// How the viscous term is advanced in the predictor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViscousIntegration {
    /// Crank–Nicolson (second order, no viscous time-step limit; one CG solve per step).
    Implicit,
    /// Heun (second order, explicit; obeys the viscous limit).
    Explicit,
    /// Explicit with the central operator, else implicit (see `SolverSettings::resolved`).
    Auto,
}

/// Discrete form of the viscous term ν∇²u.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViscousOperator {
    /// Morris et al. 1997: 2ν Σ V F_ij u_ij, renormalised; dissipates ν|∇u|² locally.
    Laplacian,
    /// Monaghan 2005 / Cleary: 2(d+2)ν Σ V F_ij (u_ij·r̂)r̂, ν(∇²u + 2∇∇·u) in the bulk. Its
    /// local dissipation is 2ν e:e, the Newtonian one, so a free surface needs no extra
    /// stress-free term (Lamb's damping of an oscillating drop). Explicit integration only.
    Central,
    /// Central in free-surface scenes (unless integration is set to implicit), Laplacian in
    /// periodic ones: on a square lattice at h = 1.5 L0 the central form's shear gain is −18%
    /// (its fourth lattice moments are not isotropic), which SAOS would see in G″.
    Auto,
}

/// Where the Laplacian's first-moment defect is removed by deferred correction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MomentCorrection {
    /// The symmetric (renormalised) Laplacian alone.
    Off,
    /// The viscous term: the consistent Laplacian of `consistent_laplacian` (exact for every
    /// quadratic field on any arrangement), its difference from the symmetric matrix taken
    /// explicitly at u^n (the matrix stays symmetric, so CG still applies).
    Viscous,
    /// `viscous` in periodic scenes with the Laplacian form and the kernel correction, `off`
    /// with a free surface (whose truncated supports it was not measured on), the central form,
    /// or raw gradients: beside raw divergence and ∇p the consistent viscous term ran away on
    /// the unshifted Taylor–Green ladder (N = 28–80, t ≈ 0.17) where the symmetric one stalls.
    Auto,
}

/// Where a step builds its operators (pairs, PPE, viscous matrix, shifting).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProjectionPositions {
    /// At x^n: u^{n+1} is divergence-free where the particles were, and the move to
    /// x^{n+1} = x^n + Δt(u^n + u^{n+1})/2 (one step of travel, O(Δt u)) leaves it divergent there.
    Start,
    /// At x* = x^n + Δt u^n (advected first, as Lind et al. 2012 do): the particles then end at
    /// x* + Δt(u^{n+1} − u^n)/2, O(Δt² a) from where u^{n+1} is divergence-free.
    Advected,
    /// As `advected`, with the pressure acceleration taken at the mid-step configuration
    /// x* − Δt u^n/2: ∇p is mapped by (I + Δt/2 ∇u^n)ᵀ. A particle turning at rate Ω loses
    /// (ΩΔt)²/4 of its speed per step when ∇p acts at x*; at mid-step the map is area-preserving.
    Midpoint,
    /// `midpoint` in periodic scenes, `start` with a free surface: a drop's errors are set by its
    /// surface, and the mid-step map moved the four validated drops' damping by about +0.5 point
    /// of rate each (two errors larger, the Adami drop's period out of its ±1%; README, Droplets).
    Auto,
}

/// Which fields the corrected gradient, divergence and velocity gradient reproduce exactly.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GradientConsistency {
    /// Linear fields: the kernel-gradient correction L_i; on a disordered arrangement a
    /// quadratic field's gradient is off by O(h |∇∇f|) (the second moments do not vanish).
    Linear,
    /// Quadratic fields: weighted least squares over each particle's neighbours
    /// (`quadratic_gradient`), the linear correction where that fit is ill-conditioned.
    Quadratic,
}

/// Which speed U sets the shifting's diffusion coefficient D = A h U Δt.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShiftSpeed {
    /// Each particle's own speed |u_i|: no shift where the fluid is at rest, so disorder that
    /// gathers at a stagnation point is left there.
    Particle,
    /// The largest particle speed, one D for every particle: the shift per unit time no longer
    /// depends on where a particle is in the flow, and stagnation points are kept ordered too
    /// (Taylor–Green at 100², t = 0.2: the error no longer grows as Δt shrinks; README).
    Max,
}

/// Where a shifted run ends: the shift follows each step, a Lie splitting of the flow and the
/// shift, whose state is half a shift ahead of the second-order Strang splitting's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShiftSplitting {
    /// As stepped (first order in time at the end of the run).
    Lie,
    /// Half the last step's shift taken back when the run ends (positions by δr/2, velocities
    /// by half their Taylor correction), so it ends on the Strang state.
    Strang,
}

impl ShiftSplitting {
    /// Whether this is the default, `lie`.
    pub fn is_lie(&self) -> bool {
        *self == Self::Lie
    }
}

/// Fickian particle shifting (Lind et al. 2012).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Shifting {
    /// Whether to shift at all.
    pub enabled: bool,
    /// A in D = A h U Δt (dimensionless; 1–6 in the literature).
    pub coefficient: f64,
    /// The speed U in D (see `ShiftSpeed`).
    pub speed: ShiftSpeed,
    /// Cap on the shift per step, as a fraction of h.
    pub max_fraction_of_h: f64,
    /// Where the run ends (see `ShiftSplitting`); left out of a written config when `lie`, so
    /// that results folders from before the setting still resume.
    #[serde(skip_serializing_if = "ShiftSplitting::is_lie")]
    pub splitting: ShiftSplitting,
}

impl Default for Shifting {
    fn default() -> Self {
        Self {
            enabled: true,
            coefficient: 2.0,
            speed: ShiftSpeed::Particle,
            max_fraction_of_h: 0.1,
            splitting: ShiftSplitting::Lie,
        }
    }
}

/// Settings of the ISPH step (all dimensionless unless stated).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverSettings {
    /// Relative residual at which the PPE solve stops.
    pub ppe_tolerance: f64,
    /// Iteration cap of the PPE solve (and of the viscous one).
    pub ppe_max_iterations: usize,
    /// Relative residual at which the implicit viscous (Crank–Nicolson) solve stops.
    pub viscous_tolerance: f64,
    /// Preconditioner of the PPE solve (the viscous one, diagonally dominant, uses Jacobi).
    pub preconditioner: Preconditioner,
    /// Rebuild the PPE preconditioner's factorisation every this many steps (1 = every step).
    pub preconditioner_refresh: usize,
    /// Pressure-gradient form.
    pub pressure_gradient: GradientForm,
    /// Renormalise the Laplacian by its discrete second moment (removes the lattice bias).
    pub laplacian_correction: bool,
    /// Kernel-gradient-corrected divergence, pressure gradient and (in shifting's Taylor step)
    /// velocity gradient, L_i Σ_j V (f_j − f_i) ∇_i W_ij, in every scene: exact for linear
    /// fields on any particle arrangement (a free surface's pressure gradient is also corrected
    /// by `free_surface.corrected_gradient`).
    pub kernel_correction: bool,
    /// Which fields the corrected operators reproduce exactly (`quadratic` needs
    /// `kernel_correction`; a polymer's stress divergence keeps the linear correction).
    pub gradient_consistency: GradientConsistency,
    /// The viscous Laplacian's deferred moment correction (the Laplacian form only).
    pub moment_correction: MomentCorrection,
    /// Where each step builds its operators: `start` (x^n) or `advected` (x^n + Δt u^n).
    pub projection_positions: ProjectionPositions,
    /// Extra PPE solves per step on the divergence the first leaves (0 = one solve): the
    /// discrete divergence of the discrete gradient is not the PPE's Laplacian, so one solve
    /// leaves u^{n+1} divergent by a fixed fraction of ∇·u*, and that residual, O(Δt), comes
    /// back as an O(1) pressure error next step, which makes the step first order in time.
    /// The first sweep cuts the residual 16-fold on a lattice, and three make the unshifted
    /// Taylor–Green step second order in time (README, "Projection sweeps").
    pub projection_sweeps: usize,
    /// Solve the PPE for the pressure's change over the step (the incremental projection,
    /// `isph/increment.rs`): the residual divergence one solve leaves is then set by the
    /// pressure's change, not the pressure, and the step second order in time, for a Shepard
    /// average, a gradient, a divergence and a matrix product a step. Refused together with
    /// `projection_sweeps` and with a free surface. Left out of a written config when off, so
    /// that results folders from before the setting still resume.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub incremental_projection: bool,
    /// Report (and, with the incremental projection, predict with) p − (νΔt/2)∇²p, the
    /// pressure whose gradient the Crank–Nicolson step applies, instead of the PPE's p
    /// (`isph/rotational.rs`; the rotational form's −μ∇·u*/2). Needs implicit viscosity and
    /// is refused with a free surface, where p = 0 on the surface. Left out of a written
    /// config when off, like `incremental_projection`.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub rotational_pressure: bool,
    /// Make the moment-corrected viscous Laplacian fourth order on smooth fields: −γh² L(L u^n)
    /// joins the deferred correction, which removes the O((kh)²) viscosity deficit a smooth
    /// mode sees (0.21% for the SAOS wave at 48², h 1.5 L0; `consistent_laplacian.rs`). Needs
    /// the moment correction (periodic boxes); Crank–Nicolson takes the matrix's part −γh² M²
    /// implicitly (`predictor.rs`), Heun adds the limit Δt ≤ 1/(ν γh² λ_max²). Left out of a
    /// written config when off.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub fourth_order_viscous: bool,
    /// η² / h² in the Laplacian denominators.
    pub eta2_over_h2: f64,
    /// Viscous time integration.
    pub viscous_integration: ViscousIntegration,
    /// Viscous operator (`central` cannot be integrated implicitly).
    pub viscous_operator: ViscousOperator,
    /// Particle shifting.
    pub shifting: Shifting,
    /// Δt_CFL = cfl · L0 / u_max.
    pub cfl: f64,
    /// Δt_visc = viscous_factor · L0² / ν (explicit viscosity only).
    pub viscous_factor: f64,
    /// Δt_body = body_factor · sqrt(h / |a|_max).
    pub body_factor: f64,
    /// Δt_cap = capillary_factor · sqrt(ρ h³ / (2π σ)); Brackbill et al. use 0.25, but the
    /// surface-pressure CSF here was measured to need less (see README, "Droplets").
    pub capillary_factor: f64,
    /// Fixed time step (time units) overriding the limits (for stability studies); null = adaptive.
    pub dt: Option<f64>,
}

impl SolverSettings {
    /// These settings with `auto` choices made for a scene with or without a free surface.
    pub fn resolved(&self, free_surface: bool) -> Self {
        use ViscousIntegration as I;
        use ViscousOperator as O;
        let mut s = self.clone();
        if s.viscous_operator == O::Auto {
            s.viscous_operator = if free_surface && s.viscous_integration != I::Implicit {
                O::Central
            } else {
                O::Laplacian
            };
        }
        if s.viscous_integration == I::Auto {
            s.viscous_integration = if s.viscous_operator == O::Central {
                I::Explicit
            } else {
                I::Implicit
            };
        }
        if s.projection_positions == ProjectionPositions::Auto {
            s.projection_positions = if free_surface {
                ProjectionPositions::Start
            } else {
                ProjectionPositions::Midpoint
            };
        }
        if s.moment_correction == MomentCorrection::Auto {
            s.moment_correction =
                if !free_surface && s.viscous_operator == O::Laplacian && s.kernel_correction {
                    MomentCorrection::Viscous
                } else {
                    MomentCorrection::Off
                };
        }
        s
    }
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            ppe_tolerance: 1e-8,
            ppe_max_iterations: 2000,
            viscous_tolerance: 1e-8,
            preconditioner: Preconditioner::Auto,
            preconditioner_refresh: 10,
            pressure_gradient: GradientForm::Difference,
            laplacian_correction: true,
            kernel_correction: true,
            gradient_consistency: GradientConsistency::Linear,
            moment_correction: MomentCorrection::Auto,
            projection_positions: ProjectionPositions::Auto,
            projection_sweeps: 0,
            incremental_projection: false,
            rotational_pressure: false,
            fourth_order_viscous: false,
            eta2_over_h2: 0.01,
            viscous_integration: ViscousIntegration::Auto,
            viscous_operator: ViscousOperator::Auto,
            shifting: Shifting::default(),
            cfl: 0.05,
            viscous_factor: 0.125,
            body_factor: 0.25,
            capillary_factor: 0.1,
            dt: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_choices_follow_the_scene() {
        let periodic = SolverSettings::default().resolved(false);
        assert_eq!(periodic.projection_positions, ProjectionPositions::Midpoint);
        assert_eq!(periodic.moment_correction, MomentCorrection::Viscous);
        assert_eq!(periodic.viscous_operator, ViscousOperator::Laplacian);
        let drop = SolverSettings::default().resolved(true);
        assert_eq!(drop.projection_positions, ProjectionPositions::Start);
        assert_eq!(drop.moment_correction, MomentCorrection::Off);
        assert_eq!(drop.viscous_operator, ViscousOperator::Central);
        let raw = SolverSettings {
            kernel_correction: false,
            ..Default::default()
        };
        assert_eq!(raw.resolved(false).moment_correction, MomentCorrection::Off);
        // An explicit choice is kept whatever the scene.
        let s = SolverSettings {
            projection_positions: ProjectionPositions::Midpoint,
            ..Default::default()
        };
        assert_eq!(
            s.resolved(true).projection_positions,
            ProjectionPositions::Midpoint
        );
    }
}
