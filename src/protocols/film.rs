//! The planar film (`rheo film`): a slab periodic along x (and z), free surfaces above and
//! below, settled at rest. Its surface tension is the mechanical (Irving–Kirkwood /
//! Kirkwood–Buff) one, the anisotropy of the pressure tensor integrated across the film,
//! 2σA = Σ_i m (v_n² − v_t²) + Σ_pairs (r_n F_n − r_t F_t), over the pair forces (PIF, PISMF).
//! The PPE pressure is an isotropic stress p δ: it adds equally to P_N and P_T and drops out
//! (ARCHITECTURE.md, "Film"). The references: the continuum step-profile estimate from the pair
//! law, the cleaving energy of the settled particles, and mechanical equilibrium P_N = 0 in
//! the bulk.

use super::{droplet, RunContext};
use crate::config::droplet::SurfaceTensionConfig;
use crate::config::film::{FilmCase, FilmExperiment, FilmPart};
use crate::engine::domain::{PeriodicBox, Vect};
use crate::engine::driver::{Adaptive, Flow};
use crate::engine::free_surface;
use crate::engine::isph::{Simulation, SimulationBuilder, StepReport};
use crate::physics::pif::Pif;
use crate::results::{Check, Cost};
use crate::scenes::film::{displaced, lattice_film};
use rheo_analysis::film::{block_mean, square_lattice_cleave, square_lattice_surface_stress};
use serde::{Deserialize, Serialize};
use std::time::Instant;

mod additivity;
pub use additivity::additivity;

/// Blocks of the standard error of σ.
const BLOCKS: usize = 8;

/// Profile bins per lattice spacing.
const BINS_PER_SPACING: usize = 2;

/// A film whose particles moved less than this RMS distance (in L0) from their lattice sites
/// is still the lattice: its reference is the lattice's surface stress, not a liquid's σ.
/// Measured on the bundled law (x2 = 1.92 L0, just inside the 2 L0 shell): a film settled
/// 0.01 L0 RMS off its lattice has a σ 16% above the lattice's, so the lattice holds only
/// for a film that never left it.
pub const LATTICE_RMS_DISPLACEMENT: f64 = 1e-3;

/// One sample of the pressure tensor of the film.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FilmSample {
    /// Time (time).
    pub t: f64,
    /// σ from the whole film's pressure-tensor anisotropy (force in 2D, force/length in 3D).
    pub sigma: f64,
    /// Its kinetic part Σ m (v_n² − v_t²)/(2A).
    pub sigma_kinetic: f64,
    /// The PIF's part (0 without PIF): with a surface force, the rest is that force's.
    #[serde(default)]
    pub sigma_pif: f64,
    /// Normal stress P_N = p + P_pair,nn + ρ v_n² in the film's middle half (pressure).
    pub normal_stress: f64,
    /// The pair forces' virial pressure tr(P_pair)/d there (pressure).
    pub pair_pressure: f64,
    /// Kinetic energy (energy).
    pub kinetic_energy: f64,
}

/// One bin of the time-averaged profile across the film.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProfileBin {
    /// Height of the bin's centre above the film's mid-plane (length).
    pub y: f64,
    /// Number density (1/length^d).
    pub number_density: f64,
    /// P_N − P_T, the pair forces' and kinetic part (pressure); its integral across the film is 2σ.
    pub pn_minus_pt: f64,
    /// Normal stress P_N including the PPE pressure (pressure).
    pub normal_stress: f64,
}

/// Everything one film produced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FilmRun {
    /// Lattice rows across the film.
    pub rows: usize,
    /// Lattice columns along x (and z).
    pub columns: usize,
    /// Thickness H = rows · L0 (length).
    pub thickness: f64,
    /// Width L_x = columns · L0 (length).
    pub width: f64,
    /// Which forces acted (all, or one part of a film with two σ sources).
    #[serde(default)]
    pub part: FilmPart,
    /// Area of one surface A: L_x in 2D, L_x L_z in 3D (length^(d−1)).
    pub area: f64,
    /// None on success, else the diagnostic that stopped the run.
    pub failure: Option<String>,
    /// Time reached (time).
    pub t_end: f64,
    /// σ averaged over the window (force/length^(d−2)).
    pub sigma: f64,
    /// Its standard error from block means.
    pub sigma_se: f64,
    /// The kinetic part of σ, averaged.
    pub sigma_kinetic: f64,
    /// The PIF's part of σ, averaged (the rest, less the kinetic part, is the surface force's).
    #[serde(default)]
    pub sigma_pif: f64,
    /// P_N in the middle half, averaged (pressure): 0 at mechanical equilibrium.
    pub normal_stress_bulk: f64,
    /// The pair virial pressure there, averaged (pressure).
    pub pair_pressure_bulk: f64,
    /// Cleaving energy per area of the settled particles across the mid-plane, for the PIF
    /// pair potential (None without PIF).
    pub cleaving_sigma: Option<f64>,
    /// RMS displacement from the initial lattice sites at the end, the film's mean drift
    /// removed, over L0 (dimensionless).
    pub lattice_displacement_rms: f64,
    /// Largest speed at the end (length/time).
    pub u_max_end: f64,
    /// Free-surface particles at the end.
    pub surface_particles: usize,
    /// Particles with no neighbour at the end (they left the film).
    pub isolated_particles: usize,
    /// The cost.
    pub cost: Cost,
    /// The samples of the averaging window.
    pub samples: Vec<FilmSample>,
    /// The time-averaged profile across the film.
    pub profile: Vec<ProfileBin>,
}

impl FilmRun {
    /// The record of a film that never ran.
    pub fn not_run(case: FilmCase, exp: &FilmExperiment) -> Self {
        let l0 = exp.film.spacing;
        Self {
            rows: case.rows,
            columns: case.columns,
            thickness: case.rows as f64 * l0,
            width: case.columns as f64 * l0,
            part: FilmPart::All,
            area: (case.columns as f64 * l0).powi(exp.dimension as i32 - 1),
            failure: Some("not run".into()),
            t_end: 0.0,
            sigma: f64::NAN,
            sigma_se: f64::NAN,
            sigma_kinetic: f64::NAN,
            sigma_pif: f64::NAN,
            normal_stress_bulk: f64::NAN,
            pair_pressure_bulk: f64::NAN,
            cleaving_sigma: None,
            lattice_displacement_rms: f64::NAN,
            u_max_end: f64::NAN,
            surface_particles: 0,
            isolated_particles: 0,
            cost: Cost::new(0, 0, 0.0),
            samples: Vec::new(),
            profile: Vec::new(),
        }
    }
}

/// The fluid's PIF law, if it has one.
pub fn pif_law(exp: &FilmExperiment, dim: usize) -> Option<Pif> {
    exp.fluid.pif.map(|p| Pif {
        strength: p.strength,
        range: p.range,
        ratio: p.ratio,
        mass: exp.fluid.density * exp.film.spacing.powi(dim as i32),
    })
}

/// The time-averaged profile being accumulated.
struct ProfileSum {
    bottom: f64,
    width: f64,
    count: Vec<f64>,
    aniso: Vec<f64>,
    normal: Vec<f64>,
    samples: usize,
}

/// One sample of the film's pressure tensor; adds the sample's profile to `profile`.
fn sample<const D: usize>(sim: &Simulation<D>, area: f64, profile: &mut ProfileSum) -> FilmSample {
    let w = sim.virials();
    let n = sim.len();
    let tangential =
        |t: &crate::engine::domain::Tensor<D>| (t.trace() - t[(1, 1)]) / (D - 1) as f64;
    let pif_aniso: f64 = sim
        .virials_of(|name| name == "pif")
        .iter()
        .map(|t| t[(1, 1)] - tangential(t))
        .sum();
    let m = sim.fluid().density * sim.volume();
    let yc = sim.pos().iter().map(|r| r[1]).sum::<f64>() / n as f64;
    let thickness = n as f64 * sim.volume() / area;
    let (mut aniso, mut kin) = (0.0, 0.0);
    let (mut normal, mut pair, mut inner) = (0.0, 0.0, 0usize);
    for i in 0..n {
        let v = sim.vel()[i];
        let k = v * v.transpose() * m;
        let s = w.get(i).map_or(k, |wi| wi + k);
        // Tangential: the mean over the axes along the film (x, and z in 3D).
        let an = s[(1, 1)] - tangential(&s);
        aniso += an;
        kin += k[(1, 1)] - tangential(&k);
        let pn = sim.pressure()[i] * sim.volume() + s[(1, 1)];
        let y = sim.pos()[i][1] - yc;
        if y.abs() < 0.25 * thickness {
            normal += pn;
            pair += w.get(i).map_or(0.0, |wi| wi.trace()) / D as f64;
            inner += 1;
        }
        let b = ((y - profile.bottom) / profile.width).floor();
        if b >= 0.0 && (b as usize) < profile.count.len() {
            let b = b as usize;
            profile.count[b] += 1.0;
            profile.aniso[b] += an;
            profile.normal[b] += pn;
        }
    }
    profile.samples += 1;
    let bulk = inner.max(1) as f64 * sim.volume();
    FilmSample {
        t: sim.t(),
        sigma: aniso / (2.0 * area),
        sigma_kinetic: kin / (2.0 * area),
        sigma_pif: pif_aniso / (2.0 * area),
        normal_stress: normal / bulk,
        pair_pressure: pair / bulk,
        kinetic_energy: sim.kinetic_energy(),
    }
}

/// RMS distance of the particles from `sites` (length), the mean drift removed.
fn rms_displacement<const D: usize>(sim: &Simulation<D>, sites: &[Vect<D>]) -> f64 {
    let d: Vec<Vect<D>> = sim
        .pos()
        .iter()
        .zip(sites)
        .map(|(r, s)| sim.domain().separation(r, s))
        .collect();
    let n = d.len().max(1) as f64;
    let drift = d.iter().sum::<Vect<D>>() / n;
    (d.iter().map(|x| (x - drift).norm_squared()).sum::<f64>() / n).sqrt()
}

/// Cleaving energy per area of the particles across the plane y = y_c (energy/length^(d−1)):
/// −Σ_{pairs crossing} u(r)/(2A), each pair weighted by the fraction of the cut positions
/// within ±L0/2 of the mid-plane it straddles, so that a cut never has to pass between two
/// chosen particles (on a perfect lattice every such cut gives the lattice sum).
pub fn cleaving_sigma<const D: usize>(sim: &Simulation<D>, law: &Pif, area: f64) -> Option<f64> {
    let pairs = sim.pairs();
    if pairs.len() != sim.len() {
        return None;
    }
    let n = sim.len();
    let yc = sim.pos().iter().map(|r| r[1]).sum::<f64>() / n as f64;
    let l0 = sim.l0();
    let (a, b) = (yc - 0.5 * l0, yc + 0.5 * l0);
    let mut crossing = 0.0;
    for i in 0..n {
        let yi = sim.pos()[i][1];
        for k in pairs.range(i) {
            let rij = pairs.rij[k];
            let r = rij.norm();
            if r >= law.range {
                continue;
            }
            // The vacuum keeps the film away from its periodic image along y: y_j = y_i − r_ij,y.
            let yj = yi - rij[1];
            let (lo, hi) = (yi.min(yj), yi.max(yj));
            let straddled = (hi.min(b) - lo.max(a)).max(0.0) / l0;
            crossing += straddled * law.potential(r);
        }
    }
    // Each pair appears twice in the pair list.
    Some(-0.5 * crossing / (2.0 * area))
}

/// The box height: the film and its vacuum above and below (length).
fn box_height(exp: &FilmExperiment, case: FilmCase) -> f64 {
    let thickness = case.rows as f64 * exp.film.spacing;
    thickness + 2.0 * exp.vacuum(thickness)
}

/// The lattice sites of film `case`, mid-box (length).
fn sites<const D: usize>(exp: &FilmExperiment, case: FilmCase) -> Vec<Vect<D>> {
    let centre = 0.5 * box_height(exp, case);
    lattice_film::<D>(case.columns, case.rows, exp.film.spacing, centre)
}

/// The film `case` at rest on its lattice, mid-box, with its speed limit set; and its speed
/// scale (length/time), that of the strongest force acting over the film's thickness.
pub fn build<const D: usize>(exp: &FilmExperiment, case: FilmCase) -> (Simulation<D>, f64) {
    let l0 = exp.film.spacing;
    let (thickness, width) = (case.rows as f64 * l0, case.columns as f64 * l0);
    let height = box_height(exp, case);
    let domain = PeriodicBox::new(Vect::<D>::from_fn(
        |c, _| if c == 1 { height } else { width },
    ));
    let pos = displaced(sites::<D>(exp, case), exp.film.disorder * l0, exp.film.seed);
    let mut forces = droplet::surface_forces::<D>(
        &exp.surface_tension,
        exp.kernel.h_over_dx,
        l0,
        exp.fluid.density,
        exp.solver.capillary_factor,
    );
    forces.extend(super::pif_force::<D>(&exp.fluid, l0));
    let mut sim = SimulationBuilder::new(
        domain,
        pos,
        l0,
        exp.kernel.h_over_dx * l0,
        exp.fluid.fluid(),
    )
    .settings(exp.solver.clone())
    .forces(forces)
    .free_surface(exp.free_surface)
    .build();
    // The speed a force bound reaches over the film's thickness bounds any settling flow.
    let a = sim
        .forces()
        .iter()
        .map(|f| f.acceleration_bound(exp.fluid.density))
        .fold(0.0, f64::max);
    let scale = (a * thickness).sqrt();
    sim.set_speed_limit(if scale > 0.0 {
        100.0 * scale
    } else {
        100.0 * l0 / exp.settle.duration
    });
    (sim, scale)
}

/// Run the film `case` with the forces of `part`.
pub fn run<const D: usize>(
    exp: &FilmExperiment,
    case: FilmCase,
    part: FilmPart,
    ctx: &RunContext<'_>,
) -> FilmRun {
    let exp = &exp.part(part);
    let clock = Instant::now();
    let l0 = exp.film.spacing;
    let mut record = FilmRun::not_run(case, exp);
    record.part = part;
    let (mut sim, _) = build::<D>(exp, case);
    let sites = sites::<D>(exp, case);
    let s = &exp.settle;
    let reach = 0.5 * record.thickness + exp.support();
    let bins = (2.0 * reach / l0).ceil() as usize * BINS_PER_SPACING;
    let mut profile = ProfileSum {
        bottom: -reach,
        width: l0 / BINS_PER_SPACING as f64,
        count: vec![0.0; bins],
        aniso: vec![0.0; bins],
        normal: vec![0.0; bins],
        samples: 0,
    };
    let start = s.duration * (1.0 - s.average_fraction);
    let every = s.duration * s.average_fraction / s.samples as f64;
    let mut next = start + every;
    let mut samples = Vec::new();
    let suffix = match part {
        FilmPart::All => String::new(),
        p => format!("_{}", p.name()),
    };
    let unit = format!("H = {}, L_x = {}{suffix}", record.thickness, record.width);
    let area = record.area;
    let mut observe = |sim: &Simulation<D>, _: &StepReport| {
        if sim.t() >= next - 1e-12 * s.duration {
            samples.push(sample(sim, area, &mut profile));
            next += every;
        }
        ctx.report(&unit, sim.t(), s.duration, "settling");
        Flow::Continue
    };
    let mut rule = Adaptive {
        t_end: s.duration,
        u_floor: 0.0,
        cap: s.duration / 200.0,
    };
    let stem = format!("film_H{}_W{}{suffix}", record.thickness, record.width);
    let failure = super::drive_run(&mut sim, &mut rule, &mut [&mut observe], &stem, ctx);
    let series: Vec<f64> = samples.iter().map(|x| x.sigma).collect();
    let mean = |f: &dyn Fn(&FilmSample) -> f64| {
        samples.iter().map(f).sum::<f64>() / samples.len().max(1) as f64
    };
    let (sigma, sigma_se) = block_mean(&series, BLOCKS).unwrap_or((f64::NAN, f64::NAN));
    record.sigma = sigma;
    record.sigma_se = sigma_se;
    record.sigma_kinetic = mean(&|x| x.sigma_kinetic);
    record.sigma_pif = mean(&|x| x.sigma_pif);
    record.normal_stress_bulk = mean(&|x| x.normal_stress);
    record.pair_pressure_bulk = mean(&|x| x.pair_pressure);
    record.cleaving_sigma = pif_law(exp, D).and_then(|law| cleaving_sigma(&sim, &law, area));
    record.lattice_displacement_rms = rms_displacement(&sim, &sites) / l0;
    record.t_end = sim.t();
    record.u_max_end = sim.u_max();
    record.surface_particles = sim.surface().iter().filter(|&&s| s).count();
    record.isolated_particles = free_surface::isolated(sim.pairs());
    record.cost = Cost::of(&sim, clock.elapsed().as_secs_f64());
    let norm = profile.samples.max(1) as f64 * area * profile.width;
    record.profile = (0..bins)
        .map(|b| ProfileBin {
            y: profile.bottom + (b as f64 + 0.5) * profile.width,
            number_density: profile.count[b] / norm,
            pn_minus_pt: profile.aniso[b] / norm,
            normal_stress: profile.normal[b] / norm,
        })
        .collect();
    let too_few = samples.len() < BLOCKS || !sigma.is_finite();
    record.samples = samples;
    record.failure = failure.or_else(|| too_few.then(|| "too few pressure-tensor samples".into()));
    record
}

/// The film's figures beside its references.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FilmReferences {
    /// Continuum step-profile estimate from the pair law at n = 1/L0^d (None without PIF).
    pub continuum: Option<f64>,
    /// Cleaving energy of the perfect square (cubic) lattice (None without PIF).
    pub lattice_cleave: Option<f64>,
    /// Surface stress of the perfect square (cubic) lattice (None without PIF).
    #[serde(default)]
    pub lattice_stress: Option<f64>,
    /// Whether the references hold: the PIF is the only pair force (PISMF adds its own σ).
    pub pif_only: bool,
}

/// The references of the experiment's pair law.
pub fn references(exp: &FilmExperiment) -> FilmReferences {
    let d = exp.dimension;
    let l0 = exp.film.spacing;
    let law = pif_law(exp, d);
    FilmReferences {
        continuum: law.map(|p| p.virial_sigma(d, l0.powi(-(d as i32)))),
        lattice_cleave: law.map(|p| square_lattice_cleave(d, l0, p.range, |r| p.potential(r))),
        lattice_stress: law
            .map(|p| square_lattice_surface_stress(d, l0, p.range, |r| p.pair_force(r))),
        pif_only: law.is_some() && matches!(exp.surface_tension, SurfaceTensionConfig::None),
    }
}

/// The base film's σ against the references that hold for it. A film still on its lattice
/// is a solid: its surface stress is the lattice's, which is not its surface energy
/// (Shuttleworth), so the cleaving energy and the continuum σ, a liquid's, are shown, not
/// judged. A film that left its lattice is judged against them and the lattice is shown.
fn pif_references(exp: &FilmExperiment, base: &FilmRun, refs: &FilmReferences) -> Vec<Check> {
    let c = &exp.checks;
    let measured = base.failure.is_none().then_some(base.sigma);
    let lattice = base.lattice_displacement_rms < LATTICE_RMS_DISPLACEMENT;
    let rel = |r: f64| measured.map(|m| m / r - 1.0);
    let order = format!(
        "RMS displacement from the lattice {:.3} L0 ({} {LATTICE_RMS_DISPLACEMENT} L0)",
        base.lattice_displacement_rms,
        if lattice { "below" } else { "not below" }
    );
    let judged_if = |holds: bool, what: &str, r: Option<f64>, tol: f64, range: &str| {
        let r = r.unwrap_or(f64::NAN);
        if holds {
            Check::relative(what, measured, r, tol).with_note(format!("{range}; {order}"))
        } else {
            Check::reported(
                what,
                measured,
                r,
                rel(r),
                format!("not judged: {range}, and {order}"),
            )
        }
    };
    vec![
        judged_if(
            lattice,
            "sigma against the exact surface stress of the square lattice",
            refs.lattice_stress,
            c.lattice_relative,
            "holds while the film stays on its lattice",
        ),
        judged_if(
            !lattice,
            "sigma against the cleaving energy of the settled particles",
            base.cleaving_sigma,
            c.cleaving_relative,
            "a liquid's σ (surface energy = surface stress); a lattice's surface stress differs from its surface energy",
        ),
        judged_if(
            !lattice,
            "sigma against the continuum estimate from the pair law",
            refs.continuum,
            c.continuum_relative,
            "step profile at n = 1/L0^d: a liquid's σ, where the pair distribution is uniform beyond the core",
        ),
    ]
}

/// The checks: σ independent of H and of L_x, mechanical equilibrium in each film, and the
/// base film's σ against the continuum estimate and the settled particles' cleaving energy.
pub fn checks(exp: &FilmExperiment, runs: &[FilmRun], refs: &FilmReferences) -> Vec<Check> {
    let c = &exp.checks;
    let mut checks = Vec::new();
    let ok = |r: &FilmRun| r.failure.is_none().then_some(r.sigma);
    for r in runs {
        if let Some(f) = &r.failure {
            checks.push(Check::stopped(
                format!("film H = {}, L_x = {}", r.thickness, r.width),
                f,
            ));
        }
    }
    let Some(base) = runs.first() else {
        return checks;
    };
    for r in &runs[1..] {
        let what = if r.rows != base.rows {
            format!(
                "sigma independent of H: H = {} against H = {}",
                r.thickness, base.thickness
            )
        } else {
            format!(
                "sigma independent of L_x: L_x = {} against L_x = {}",
                r.width, base.width
            )
        };
        checks.push(Check::relative(
            what,
            ok(r),
            base.sigma,
            c.independence_relative,
        ));
    }
    for r in runs.iter().filter(|r| r.failure.is_none()) {
        checks.push(
            Check::from_error(
                format!(
                    "mechanical equilibrium: bulk normal stress at H = {}, L_x = {}",
                    r.thickness, r.width
                ),
                Some(r.normal_stress_bulk),
                Some(0.0),
                Some(r.normal_stress_bulk / r.pair_pressure_bulk.abs()),
                c.normal_stress_relative,
            )
            .with_note("error = P_N / |P_pair| in the film's middle half"),
        );
    }
    if refs.pif_only {
        checks.extend(pif_references(exp, base, refs));
    } else {
        checks.push(Check::unreferenced(
            "film sigma",
            ok(base),
            "PISMF adds a σ of its own, which no pair-law estimate covers: it is what is measured",
        ));
    }
    checks
}
