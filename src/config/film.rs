//! Planar-film experiment files (`rheo film`): a slab of fluid periodic along x (and z in 3D),
//! free surfaces above and below, settled at rest; σ of its pair forces from the anisotropy of
//! the pressure tensor across it (physics.md, "Why drops cannot resolve a PIF σ").

use super::droplet::{DropletExperiment, SurfaceTensionConfig};
use super::validate::{self as v, Refusal};
use super::{FluidConfig, KernelConfig, OutputConfig};
use crate::engine::free_surface::FreeSurface;
use crate::engine::settings::SolverSettings;
use serde::{Deserialize, Serialize};

/// The slab and its box.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilmConfig {
    /// Lattice spacing L0 (length).
    pub spacing: f64,
    /// Film thicknesses H (length), each rounded to whole lattice rows; the first is the base
    /// case, the others run at the first width (σ must not depend on H).
    pub thickness: Vec<f64>,
    /// Periodic widths L_x (length), each a whole number of spacings; the others run at the
    /// first thickness (σ must not depend on L_x). In 3D the box is as deep (L_z = L_x).
    pub width: Vec<f64>,
    /// Vacuum above and below the film (length); default: two kernel supports plus H/4.
    #[serde(default)]
    pub vacuum: Option<f64>,
    /// Each particle displaced from its site by up to ± this fraction of L0 along every axis
    /// (uniform, from `seed`), to start the film off its lattice (dimensionless, [0, 0.3]).
    #[serde(default)]
    pub disorder: f64,
    /// Seed of the displacements.
    #[serde(default = "default_seed")]
    pub seed: u64,
}

fn default_seed() -> u64 {
    1
}

/// How long the film settles and how σ is averaged.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SettleConfig {
    /// Simulated time (time).
    pub duration: f64,
    /// Fraction of the run, at its end, over which σ and the profiles are averaged.
    pub average_fraction: f64,
    /// Samples of the pressure tensor taken in that window, evenly in time.
    pub samples: usize,
}

impl Default for SettleConfig {
    fn default() -> Self {
        Self {
            duration: 1.0,
            average_fraction: 0.5,
            samples: 64,
        }
    }
}

/// Tolerances of the film checks (relative errors).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FilmChecks {
    /// σ at another thickness or width against the base case's.
    pub independence_relative: f64,
    /// σ against the continuum step-profile estimate from the pair law.
    pub continuum_relative: f64,
    /// σ against the exact cleaving energy of the settled particle set.
    pub cleaving_relative: f64,
    /// Bulk normal stress |P_N| in the film's middle half against the bulk pair pressure |P_pair|.
    pub normal_stress_relative: f64,
    /// σ of a film still on its lattice against the lattice's exact surface stress.
    pub lattice_relative: f64,
    /// A film with PIF and PISMF: σ against the sum of the parts' σ, within which it counts
    /// as adding up (an answer, not a pass or fail).
    pub additivity_relative: f64,
}

impl Default for FilmChecks {
    /// Independence 3%, continuum 15%, cleaving 5%, additivity 5% (issue 13); mechanical
    /// equilibrium to 2% of the pair pressure; the lattice's surface stress to 1%.
    fn default() -> Self {
        Self {
            independence_relative: 0.03,
            continuum_relative: 0.15,
            cleaving_relative: 0.05,
            normal_stress_relative: 0.02,
            lattice_relative: 0.01,
            additivity_relative: 0.05,
        }
    }
}

/// A film experiment file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilmExperiment {
    /// Experiment name (also the default output folder name).
    pub name: String,
    /// Spatial dimension: 2 or 3.
    pub dimension: usize,
    /// The fluid; its PIF is the pair force measured.
    pub fluid: FluidConfig,
    /// A surface force on top of the PIF: `none`, `pismf` or `pismf_energy` (pair forces); CSF
    /// is refused.
    #[serde(default = "no_surface_force")]
    pub surface_tension: SurfaceTensionConfig,
    /// The slab.
    pub film: FilmConfig,
    /// Settling and averaging.
    #[serde(default)]
    pub settle: SettleConfig,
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
    pub checks: FilmChecks,
    /// Output settings.
    #[serde(default)]
    pub output: OutputConfig,
    /// Worker threads (default: all cores).
    #[serde(default)]
    pub threads: Option<usize>,
}

fn no_surface_force() -> SurfaceTensionConfig {
    SurfaceTensionConfig::None
}

/// A film run beside a static drop: the drop's fluid, forces, spacing and numerics in a slab,
/// so the drop's pair forces get a σ where it is the leading term.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilmBeside {
    /// Thickness H (length); default: 4 kernel supports rounded up to whole spacings.
    #[serde(default)]
    pub thickness: Option<f64>,
    /// Periodic width L_x (length), a whole number of spacings; default: 2 kernel supports
    /// rounded up to whole spacings.
    #[serde(default)]
    pub width: Option<f64>,
    /// Settling and averaging.
    #[serde(default)]
    pub settle: SettleConfig,
}

impl FilmExperiment {
    /// The film a static-drop experiment asks for beside its drops, if it asks for one. CSF
    /// is left out: on a flat surface its force is σκ = 0, so the film measures the pair
    /// forces alone and the drop's σ should be theirs plus the prescribed σ.
    pub fn beside(drop: &DropletExperiment) -> Option<Self> {
        let b = drop.film.as_ref()?;
        let l0 = drop.droplet.spacing;
        let support = 2.0 * drop.kernel.h_over_dx * l0;
        let whole = |supports: f64| (supports * support / l0 - 1e-9).ceil() * l0;
        Some(Self {
            name: format!("{}_film", drop.name),
            dimension: drop.dimension,
            fluid: drop.fluid.clone(),
            surface_tension: match drop.surface_tension {
                SurfaceTensionConfig::Csf { .. } => SurfaceTensionConfig::None,
                s => s,
            },
            film: FilmConfig {
                spacing: l0,
                thickness: vec![b.thickness.unwrap_or_else(|| whole(4.0))],
                width: vec![b.width.unwrap_or_else(|| whole(2.0))],
                vacuum: None,
                disorder: 0.0,
                seed: default_seed(),
            },
            settle: b.settle.clone(),
            kernel: drop.kernel.clone(),
            free_surface: drop.free_surface,
            solver: drop.solver.clone(),
            checks: FilmChecks::default(),
            output: OutputConfig::default(),
            threads: drop.threads,
        })
    }
}

/// The pair-force surface model's γ, if the surface tension is one.
fn pismf_gamma(st: &SurfaceTensionConfig) -> Option<f64> {
    match *st {
        SurfaceTensionConfig::Pismf { gamma } | SurfaceTensionConfig::PismfEnergy { gamma } => {
            Some(gamma)
        }
        _ => None,
    }
}

/// Whether the fluid has a pair force that makes a surface tension: a PIF of positive strength
/// or a pair-force surface model of positive γ (with both zero a film's σ is zero by
/// construction, and its relative checks have nothing to divide by).
fn has_pair_forces(fluid: &FluidConfig, st: &SurfaceTensionConfig) -> bool {
    fluid.pif.as_ref().is_some_and(|p| p.strength > 0.0) || pismf_gamma(st).is_some_and(|g| g > 0.0)
}

/// Refuse a film beside a static drop that cannot be run, naming the drop file's field.
pub fn validate_beside(drop: &DropletExperiment) -> Result<(), Refusal> {
    let Some(e) = FilmExperiment::beside(drop) else {
        return Ok(());
    };
    if !has_pair_forces(&drop.fluid, &drop.surface_tension) {
        return v::refuse(
            "film",
            "needs pair forces to measure (fluid.pif with a positive strength, or surface_tension pismf or pismf_energy with a positive gamma): this drop's σ is prescribed or zero",
        );
    }
    // The film's own refusals, renamed to where the drop file sets the value.
    validate(&e).map_err(|(field, reason)| {
        let field = if field.starts_with("film.thickness") {
            "film.thickness".to_string()
        } else if field.starts_with("film.width") {
            "film.width".to_string()
        } else if let Some(rest) = field.strip_prefix("settle.") {
            format!("film.settle.{rest}")
        } else {
            field
        };
        (field, reason)
    })
}

/// Which of a film's forces act: all of them, or one of the two parts whose σ should add up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FilmPart {
    /// Every force of the experiment.
    #[default]
    All,
    /// The PIF without the surface force.
    PifAlone,
    /// The surface force (PISMF) without the PIF.
    SurfaceForceAlone,
}

impl FilmPart {
    /// Its name in tables and unit keys.
    pub fn name(self) -> &'static str {
        match self {
            FilmPart::All => "all",
            FilmPart::PifAlone => "pif_alone",
            FilmPart::SurfaceForceAlone => "surface_force_alone",
        }
    }
}

/// One film of the experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmCase {
    /// Lattice rows across the film.
    pub rows: usize,
    /// Lattice columns along x (and z).
    pub columns: usize,
}

impl FilmExperiment {
    /// The films it runs: the base case (first thickness, first width), each other thickness at
    /// the first width, each other width at the first thickness.
    pub fn cases(&self) -> Vec<FilmCase> {
        let f = &self.film;
        let rows = |h: f64| (h / f.spacing).round() as usize;
        let cols = |w: f64| (w / f.spacing).round() as usize;
        let (h0, w0) = (f.thickness[0], f.width[0]);
        let mut cases = vec![FilmCase {
            rows: rows(h0),
            columns: cols(w0),
        }];
        cases.extend(f.thickness[1..].iter().map(|&h| FilmCase {
            rows: rows(h),
            columns: cols(w0),
        }));
        cases.extend(f.width[1..].iter().map(|&w| FilmCase {
            rows: rows(h0),
            columns: cols(w),
        }));
        cases
    }

    /// Whether the film has two sources of σ, a PIF and a pair surface force with γ > 0: then
    /// each is also run alone at the base case, to measure whether their σ add up.
    pub fn has_parts(&self) -> bool {
        let surface = match self.surface_tension {
            SurfaceTensionConfig::Pismf { gamma } | SurfaceTensionConfig::PismfEnergy { gamma } => {
                gamma > 0.0
            }
            _ => false,
        };
        self.fluid.pif.is_some() && surface
    }

    /// The same experiment with only `part`'s forces.
    pub fn part(&self, part: FilmPart) -> Self {
        let mut e = self.clone();
        match part {
            FilmPart::All => {}
            FilmPart::PifAlone => e.surface_tension = SurfaceTensionConfig::None,
            FilmPart::SurfaceForceAlone => e.fluid.pif = None,
        }
        e
    }

    /// The kernel support 2h (length).
    pub fn support(&self) -> f64 {
        2.0 * self.kernel.h_over_dx * self.film.spacing
    }

    /// The vacuum above and below (length).
    pub fn vacuum(&self, thickness: f64) -> f64 {
        self.film
            .vacuum
            .unwrap_or(2.0 * self.support() + 0.25 * thickness)
    }
}

/// Refuse a film experiment that cannot be run, naming the field.
pub fn validate(e: &FilmExperiment) -> Result<(), Refusal> {
    v::name(&e.name)?;
    v::dimension(e.dimension)?;
    v::positive("fluid.density", e.fluid.density)?;
    v::non_negative("fluid.viscosity", e.fluid.viscosity)?;
    if e.fluid.polymer.is_some() {
        return v::refuse(
            "fluid.polymer",
            "is not supported in a film: a film at rest measures σ, to which a polymer adds no stress, and its free surfaces need the polymer stress to vanish on them, which the Dirichlet pressure condition does not impose",
        );
    }
    match e.surface_tension {
        SurfaceTensionConfig::None => {}
        SurfaceTensionConfig::Pismf { gamma } | SurfaceTensionConfig::PismfEnergy { gamma } => {
            v::non_negative("surface_tension.gamma", gamma)?
        }
        SurfaceTensionConfig::Csf { .. } => {
            return v::refuse(
                "surface_tension.model",
                "\"csf\" is not measured by a film: its force is σκ on a flat surface, zero, and its σ is prescribed, not produced by pair forces (use `none` or `pismf`)",
            )
        }
    }
    if let Some(p) = &e.fluid.pif {
        // Before the zero test, so that a negative strength is refused as one.
        v::non_negative("fluid.pif.strength", p.strength)?;
        // Beside a surface force too: its "PIF alone" part would be a film of no forces, whose
        // σ = 0 makes the additivity answer hold by construction.
        if p.strength == 0.0 {
            return v::refuse(
                "fluid.pif.strength",
                "is 0: a film measures the surface tension of pair forces, and a PIF of no strength has none (give it a positive strength, or leave fluid.pif out)",
            );
        }
    }
    if !has_pair_forces(&e.fluid, &e.surface_tension) {
        // Name the zero that leaves the film without pair forces, if one does.
        let (field, what) = if pismf_gamma(&e.surface_tension).is_some() {
            ("surface_tension.gamma", "is 0")
        } else {
            ("fluid.pif", "is required")
        };
        return v::refuse(
            field,
            format!("{what}: a film measures the surface tension of pair forces, and this fluid has none (give fluid.pif a positive strength, or surface_tension {{\"model\": \"pismf\"}} or \"pismf_energy\" a positive gamma)"),
        );
    }
    v::kernel(&e.kernel)?;
    let f = &e.film;
    v::positive("film.spacing", f.spacing)?;
    let support = e.support();
    if f.thickness.is_empty() {
        return v::refuse("film.thickness", "needs at least one thickness");
    }
    if f.width.is_empty() {
        return v::refuse("film.width", "needs at least one width");
    }
    for (k, &h) in f.thickness.iter().enumerate() {
        let field = format!("film.thickness[{k}]");
        v::positive(&field, h)?;
        // A thickness of exactly 4 supports passes despite the round-off in 2h.
        if h < 4.0 * support * (1.0 - 1e-9) {
            return v::refuse(
                field,
                format!("H = {h} is thinner than 4 kernel supports (4 · 2h = {:.4e}): the film would have no bulk between its two surface layers", 4.0 * support),
            );
        }
    }
    // Thicknesses are rounded to whole rows and widths to whole columns, so two that round
    // alike are one film.
    v::distinct("film.thickness", &f.thickness, |h| (h / f.spacing).round())?;
    v::distinct("film.width", &f.width, |w| (w / f.spacing).round())?;
    for (k, &w) in f.width.iter().enumerate() {
        let field = format!("film.width[{k}]");
        v::positive(&field, w)?;
        if w < 2.0 * support * (1.0 - 1e-9) {
            return v::refuse(
                field,
                format!("L_x = {w} is narrower than 2 kernel supports (2 · 2h = {:.4e}): a particle would meet its own periodic image", 2.0 * support),
            );
        }
        let n = w / f.spacing;
        if (n - n.round()).abs() > 1e-6 * n {
            return v::refuse(
                field,
                format!("L_x = {w} is not a whole number of spacings ({n:.4} × film.spacing): the periodic lattice would not close"),
            );
        }
    }
    if let Some(gap) = f.vacuum {
        v::positive("film.vacuum", gap)?;
        if gap <= support {
            return v::refuse(
                "film.vacuum",
                format!("{gap} is not wider than the kernel support 2h = {support:.4e}: the film's two surfaces would meet through the periodic box"),
            );
        }
        // Coordinates across a box of 10⁹ spacings keep about 10⁻⁷ of a spacing in double
        // precision; a vacuum of 10¹⁵ gave σ 56 times too large, with P_N = 0.
        if gap > 1e9 * f.spacing {
            return v::refuse(
                "film.vacuum",
                format!("{gap} is more than 10⁹ film spacings: across such a box double precision cannot place the particles, and a vacuum far beyond the kernel support changes nothing"),
            );
        }
    }
    if !(f.disorder.is_finite() && (0.0..=0.3).contains(&f.disorder)) {
        return v::refuse(
            "film.disorder",
            format!("must lie in [0, 0.3] (got {}): beyond, neighbours start closer than the PIF's repulsive core", f.disorder),
        );
    }
    let narrowest = f.width.iter().copied().fold(f64::INFINITY, f64::min);
    v::pif(&e.fluid.pif, support, narrowest)?;
    v::free_surface(&e.free_surface)?;
    let s = &e.settle;
    v::positive("settle.duration", s.duration)?;
    v::in_range("settle.average_fraction", s.average_fraction, 0.0, 1.0)?;
    if s.samples < 8 {
        return v::refuse(
            "settle.samples",
            format!(
                "must be at least 8: the standard error comes from 8 block averages (got {})",
                s.samples
            ),
        );
    }
    let c = &e.checks;
    v::positive("checks.independence_relative", c.independence_relative)?;
    v::positive("checks.continuum_relative", c.continuum_relative)?;
    v::positive("checks.cleaving_relative", c.cleaving_relative)?;
    v::positive("checks.normal_stress_relative", c.normal_stress_relative)?;
    v::positive("checks.lattice_relative", c.lattice_relative)?;
    v::positive("checks.additivity_relative", c.additivity_relative)?;
    v::solver(&e.solver)?;
    v::moment_correction(&e.solver, true)?;
    v::periodic_only(&e.solver, true)?;
    v::output(&e.output)?;
    v::threads_field("threads", e.threads)?;
    let d = e.dimension;
    let largest = e
        .cases()
        .iter()
        .map(|c| c.rows as f64 * (c.columns as f64).powi(d as i32 - 1))
        .fold(0.0, f64::max);
    let field = if f.thickness.len() > 1 {
        "film.thickness"
    } else {
        "film.width"
    };
    crate::config::memory::check(
        field,
        d,
        largest,
        e.kernel.h_over_dx,
        v::concurrent(e.cases().len(), e.threads),
    )
}
