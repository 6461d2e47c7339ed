//! `rheo stability`: run a named set of hard cases and report, for each, whether it ran stably
//! or stopped with a diagnostic, where it stopped, its largest step displacement and its energy.

use crate::config::study::{
    self, DtOverride, Experiment, LimitKind, StabilityCase, StabilityStudy,
};
use crate::engine::isph::Simulation;
use crate::engine::timestep::TimestepLimits;
use crate::output::summary::{self, Check, CostTotals};
use crate::protocols::{droplet, saos};
use crate::scenes::taylor_green;
use anyhow::{Context, Result};
use rheo_analysis::plot::{write_linear, LinearChart, Series};
use rheo_analysis::table::{write_csv_and_parquet, Row, Value};
use serde::Serialize;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What one hard case did.
#[derive(Clone, Debug, Serialize)]
pub struct CaseResult {
    /// Case name.
    pub name: String,
    /// Reached its duration without a breakdown.
    pub stable: bool,
    /// The diagnostic that stopped it.
    pub diagnostic: Option<String>,
    /// Step it stopped at (or the last step).
    pub steps: usize,
    /// Time it stopped at (or reached) (time).
    pub t_end: f64,
    /// Its duration (time).
    pub duration: f64,
    /// Largest single-step particle displacement, in units of h.
    pub max_step_displacement_over_h: f64,
    /// Mean step (time).
    pub dt_mean: f64,
    /// The limits at the first step (time).
    pub limits_at_start: Option<TimestepLimits>,
    /// Which limit was the smallest at the first step.
    pub binding_limit: String,
    /// First step over the smallest limit (> 1 means the step exceeded every safe bound).
    pub dt_over_smallest_limit: f64,
    /// Kinetic energy at the start, its peak, and at the end (energy).
    pub energy: [f64; 3],
    /// Particles.
    pub particles: usize,
    /// Wall time (s).
    pub wall_s: f64,
    /// (t, kinetic energy) every step.
    #[serde(skip)]
    pub history: Vec<(f64, f64)>,
}

fn pick(l: &TimestepLimits, k: LimitKind) -> f64 {
    match k {
        LimitKind::Cfl => l.cfl,
        LimitKind::Viscous => l.viscous,
        LimitKind::Body => l.body,
        LimitKind::Force => l.force,
    }
}

/// Step `sim` to the case's duration, never panicking: a breakdown becomes the diagnostic.
fn drive<const D: usize>(
    mut sim: Simulation<D>,
    case: &StabilityCase,
    u_floor: f64,
    max_dt: f64,
) -> CaseResult {
    let clock = Instant::now();
    let h = sim.kernel.h;
    let e0 = sim.kinetic_energy();
    let mut r = CaseResult {
        name: case.name.clone(),
        stable: false,
        diagnostic: None,
        steps: 0,
        t_end: 0.0,
        duration: case.duration,
        max_step_displacement_over_h: 0.0,
        dt_mean: 0.0,
        limits_at_start: Some(sim.limits(u_floor)),
        binding_limit: String::new(),
        dt_over_smallest_limit: f64::NAN,
        energy: [e0, e0, e0],
        particles: sim.len(),
        wall_s: 0.0,
        history: vec![(0.0, e0)],
    };
    // A scene with no motion and no force sets no limit: never step more coarsely than 1/100
    // of the run (or than the protocol's own resolution, `max_dt`).
    let cap = max_dt.min(case.duration / 100.0);
    while sim.t < case.duration * (1.0 - 1e-12) {
        let limits = sim.limits(u_floor);
        let dt = match case.dt {
            Some(DtOverride { limit, factor }) => {
                let l = pick(&limits, limit);
                if !l.is_finite() {
                    r.diagnostic = Some(format!(
                        "the {limit:?} limit does not apply in this scene (it is infinite), so it cannot be exceeded"
                    ));
                    break;
                }
                factor * l
            }
            None => limits.min().min(cap),
        };
        if sim.steps == 0 {
            let named = [
                (LimitKind::Cfl, limits.cfl),
                (LimitKind::Viscous, limits.viscous),
                (LimitKind::Body, limits.body),
                (LimitKind::Force, limits.force),
            ];
            let (k, smallest) = named
                .into_iter()
                .fold((LimitKind::Cfl, f64::INFINITY), |a, b| {
                    if b.1 < a.1 {
                        b
                    } else {
                        a
                    }
                });
            r.binding_limit = format!("{k:?}").to_lowercase();
            r.dt_over_smallest_limit = dt / smallest;
        }
        match sim.step(dt.min(case.duration - sim.t)) {
            Ok(s) => {
                r.max_step_displacement_over_h =
                    r.max_step_displacement_over_h.max(s.max_displacement / h)
            }
            Err(e) => {
                r.diagnostic = Some(e.to_string());
                break;
            }
        }
        let e = sim.kinetic_energy();
        r.energy[1] = r.energy[1].max(e);
        r.energy[2] = e;
        r.history.push((sim.t, e));
    }
    r.stable = r.diagnostic.is_none();
    r.steps = sim.steps;
    r.t_end = sim.t;
    r.dt_mean = sim.t / sim.steps.max(1) as f64;
    r.wall_s = clock.elapsed().as_secs_f64();
    r
}

/// Build the case's scene and run it.
pub fn run_case(case: &StabilityCase, exp: &Experiment) -> CaseResult {
    match exp {
        Experiment::TaylorGreen(e) => {
            let sim = taylor_green::simulation(
                e.particles,
                e.reynolds,
                e.kernel.h_over_dx,
                e.solver.clone(),
            );
            drive(sim, case, 1.0, f64::INFINITY)
        }
        Experiment::Saos(e) => {
            let w = e.saos.omega.values()[0];
            // Before the flow exists, bound its speed by the inertial response A/(ρω).
            let u = e.saos.amplitude / (e.fluid.density * w);
            // The protocol's fewest steps per period still hold.
            let per_period = 2.0 * std::f64::consts::PI / w / e.saos.min_steps_per_period as f64;
            match e.dimension {
                3 => drive(saos::build::<3>(e, w), case, u, per_period),
                _ => drive(saos::build::<2>(e, w), case, u, per_period),
            }
        }
        Experiment::StaticDroplet(e) | Experiment::OscillatingDroplet(e) => {
            let perturbed = matches!(exp, Experiment::OscillatingDroplet(_));
            fn go<const D: usize>(
                e: &crate::config::droplet::DropletExperiment,
                perturbed: bool,
                case: &StabilityCase,
            ) -> CaseResult {
                let mut sim = droplet::build::<D>(e, e.droplet.radius, perturbed);
                let u = droplet::speed_scale(e, &sim, e.droplet.radius);
                sim.speed_limit = 100.0 * u.max(sim.l0 / case.duration);
                drive(sim, case, u, f64::INFINITY)
            }
            match e.dimension {
                3 => go::<3>(e, perturbed, case),
                _ => go::<2>(e, perturbed, case),
            }
        }
    }
}

/// The outcome of `rheo stability`.
pub struct StabilityOutcome {
    /// The study.
    pub study: StabilityStudy,
    /// One result per case, in file order.
    pub results: Vec<CaseResult>,
    /// Output folder.
    pub dir: PathBuf,
}

fn table_row(c: &StabilityCase, r: &CaseResult) -> Row {
    let f = |x: f64| Value::F64(x);
    let dt = c.dt.map_or("adaptive".to_string(), |d| {
        format!("{}x {:?}", d.factor, d.limit)
    });
    let cols: Vec<(&str, Value)> = vec![
        ("case", r.name.clone().into()),
        ("protocol", format!("{:?}", c.case).into()),
        ("time_step", dt.into()),
        ("binding_limit", r.binding_limit.clone().into()),
        ("dt_over_smallest_limit", f(r.dt_over_smallest_limit)),
        ("status", if r.stable { "stable" } else { "stopped" }.into()),
        ("steps", r.steps.into()),
        ("t_end", f(r.t_end)),
        ("duration", f(r.duration)),
        (
            "max_step_displacement_over_h",
            f(r.max_step_displacement_over_h),
        ),
        ("dt_mean", f(r.dt_mean)),
        ("energy_start", f(r.energy[0])),
        ("energy_peak", f(r.energy[1])),
        ("energy_end", f(r.energy[2])),
        ("particles", r.particles.into()),
        ("wall_s", f(r.wall_s)),
        (
            "us_per_particle_step",
            f(1e6 * r.wall_s / (r.particles * r.steps).max(1) as f64),
        ),
        (
            "diagnostic",
            r.diagnostic.clone().unwrap_or_default().into(),
        ),
    ];
    cols.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

fn write_files(o: &StabilityOutcome) -> Result<()> {
    let rows: Vec<Row> = o
        .study
        .cases
        .iter()
        .zip(&o.results)
        .map(|(c, r)| table_row(c, r))
        .collect();
    write_csv_and_parquet(&rows, &o.dir.join("stability"))?;
    let mut series = Vec::new();
    for (k, r) in o.results.iter().enumerate() {
        let stem = o.dir.join("series").join(format!("energy_{}", r.name));
        let samples: Vec<Row> = r
            .history
            .iter()
            .map(|&(t, e)| {
                vec![
                    ("t".to_string(), t.into()),
                    ("kinetic_energy".to_string(), e.into()),
                ]
            })
            .collect();
        write_csv_and_parquet(&samples, &stem)?;
        // Each case on its own clock and scale: t/duration against E/E_peak.
        let peak = r.energy[1].max(f64::MIN_POSITIVE);
        series.push(Series {
            label: format!(
                "{} ({})",
                r.name,
                if r.stable { "stable" } else { "stopped" }
            ),
            points: r
                .history
                .iter()
                .map(|&(t, e)| (t / r.duration, e / peak))
                .collect(),
            line: true,
            colour: k,
        });
    }
    write_linear(
        &LinearChart {
            title: format!("{}: kinetic energy of each case", o.study.name),
            x_label: "t / duration".into(),
            y_label: "E_k / peak E_k".into(),
            log_y: true,
            series,
        },
        &o.dir.join("energy"),
    )
    .map_err(|e| anyhow::anyhow!("plotting: {e}"))
}

/// Run the study of the file at `path`.
pub fn run(path: &Path, out: Option<&Path>) -> Result<StabilityOutcome> {
    let (study, exps) = study::load_stability(path)?;
    let dir = super::results_folder(&study.name, &study.output, out);
    std::fs::create_dir_all(dir.join("series"))
        .with_context(|| format!("creating {}", dir.display()))?;
    let items: Vec<usize> = (0..study.cases.len()).collect();
    let mut results: Vec<Option<CaseResult>> = vec![None; items.len()];
    super::run_parallel(
        study.threads,
        &items,
        |&k| (k, run_case(&study.cases[k], &exps[k])),
        |(k, r)| {
            eprintln!(
                "stability: {} {}",
                r.name,
                if r.stable { "stable" } else { "stopped" }
            );
            results[k] = Some(r);
        },
    )?;
    let results: Vec<CaseResult> = results.into_iter().flatten().collect();
    let o = StabilityOutcome {
        study,
        results,
        dir,
    };
    write_files(&o)?;
    // The requirement on a hard case: it runs, or it stops with a diagnostic; a NaN that got
    // through without one is the failure.
    let checks: Vec<Check> = o
        .results
        .iter()
        .map(|r| {
            let clean = r.stable && r.energy.iter().all(|e| e.is_finite());
            Check::holds(
                format!(
                    "stability: `{}` runs stably or stops with a diagnostic",
                    r.name
                ),
                Some(r.max_step_displacement_over_h),
                clean || r.diagnostic.is_some(),
                match &r.diagnostic {
                    Some(d) => format!("stopped: {d}"),
                    None => "ran to its duration".into(),
                },
            )
        })
        .collect();
    let cost = CostTotals::of(
        o.results
            .iter()
            .map(|r| (r.particles, r.steps, r.wall_s, !r.stable)),
    );
    summary::write(
        &o.dir,
        "stability",
        path,
        &o.study,
        &checks,
        cost,
        json!({ "cases": o.results }),
    )?;
    Ok(o)
}

/// Print one line per case.
pub fn print(o: &StabilityOutcome) {
    println!("| case | dt / smallest limit | status | steps | t reached | max step displacement / h | E end / E peak | wall s | diagnostic |");
    println!("|---|---:|---|---:|---:|---:|---:|---:|---|");
    for r in &o.results {
        println!(
            "| {} | {:.2} ({}) | {} | {} | {:.4e} | {:.3} | {:.3e} | {:.1} | {} |",
            r.name,
            r.dt_over_smallest_limit,
            r.binding_limit,
            if r.stable { "stable" } else { "stopped" },
            r.steps,
            r.t_end,
            r.max_step_displacement_over_h,
            r.energy[2] / r.energy[1].max(f64::MIN_POSITIVE),
            r.wall_s,
            r.diagnostic.clone().unwrap_or_default()
        );
    }
    println!("results in {}", o.dir.display());
}
