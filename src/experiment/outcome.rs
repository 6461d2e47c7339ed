//! What an experiment's unit records reduce to: the protocol's figures, checks and errors
//! against theory.

use super::{Experiment, UnitRun};
use crate::config::film::{FilmExperiment, FilmPart};
use crate::protocols::{film, oscillating_droplet, saos, static_droplet, taylor_green};
use crate::results::summary::InverseRadiusFit;
use crate::results::{Check, Cost};
use rheo_analysis::maxwell::MaxwellFit;

/// An experiment's units reduced to its figures and checks.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// A sweep: each frequency with its figures.
    Saos {
        /// Runs in ω order.
        runs: Vec<(saos::SaosRun, saos::Measured)>,
        /// Each run's checks, in the same order.
        run_checks: Vec<Vec<Check>>,
        /// All checks.
        checks: Vec<Check>,
        /// The single-mode Maxwell fit to the frequencies that ran (two at least).
        maxwell: Option<MaxwellFit>,
    },
    /// Static drops.
    StaticDroplet {
        /// Runs in radius order.
        runs: Vec<static_droplet::StaticRun>,
        /// The 1/R fit.
        fit: Option<InverseRadiusFit>,
        /// The film of the same fluid run beside the drops, where the file asks for one.
        film: Option<Box<film::FilmRun>>,
        /// Checks.
        checks: Vec<Check>,
    },
    /// An oscillating drop.
    OscillatingDroplet {
        /// The run.
        run: Box<oscillating_droplet::OscillatingRun>,
        /// Its figures.
        measured: oscillating_droplet::Measured,
        /// Checks.
        checks: Vec<Check>,
    },
    /// A vortex.
    TaylorGreen {
        /// The run.
        run: Box<taylor_green::TaylorGreenRun>,
        /// Checks.
        checks: Vec<Check>,
    },
    /// Planar films.
    Film {
        /// Runs in case order (the base case first).
        runs: Vec<film::FilmRun>,
        /// The parts of a film with two σ sources, each alone at the base case.
        parts: Vec<film::FilmRun>,
        /// The pair law's references.
        references: film::FilmReferences,
        /// Checks.
        checks: Vec<Check>,
    },
}

impl Outcome {
    /// Its checks.
    pub fn checks(&self) -> &[Check] {
        match self {
            Self::Saos { checks, .. }
            | Self::StaticDroplet { checks, .. }
            | Self::OscillatingDroplet { checks, .. }
            | Self::TaylorGreen { checks, .. }
            | Self::Film { checks, .. } => checks,
        }
    }

    fn checks_mut(&mut self) -> &mut Vec<Check> {
        match self {
            Self::Saos { checks, .. }
            | Self::StaticDroplet { checks, .. }
            | Self::OscillatingDroplet { checks, .. }
            | Self::TaylorGreen { checks, .. }
            | Self::Film { checks, .. } => checks,
        }
    }

    /// Each run's cost and whether it stopped early.
    pub fn costs(&self) -> Vec<(&Cost, bool)> {
        match self {
            Self::Saos { runs, .. } => runs
                .iter()
                .map(|(r, _)| (&r.cost, r.failure.is_some()))
                .collect(),
            Self::StaticDroplet { runs, film, .. } => runs
                .iter()
                .map(|r| (&r.cost, r.failure.is_some()))
                .chain(film.iter().map(|f| (&f.cost, f.failure.is_some())))
                .collect(),
            Self::Film { runs, parts, .. } => runs
                .iter()
                .chain(parts)
                .map(|r| (&r.cost, r.failure.is_some()))
                .collect(),
            Self::OscillatingDroplet { run, .. } => vec![(&run.cost, run.failure.is_some())],
            // The companion at half the step is part of what the run cost.
            Self::TaylorGreen { run, .. } => std::iter::once((&run.cost, run.failure.is_some()))
                .chain(run.step_halving.iter().map(|h| (&h.cost, false)))
                .collect(),
        }
    }

    /// The first diagnostic of a run that stopped early.
    pub fn failure(&self) -> Option<String> {
        match self {
            Self::Saos { runs, .. } => runs.iter().find_map(|(r, _)| {
                r.failure
                    .clone()
                    .map(|f| format!("omega = {}: {f}", r.omega))
            }),
            Self::StaticDroplet { runs, film, .. } => runs
                .iter()
                .find_map(|r| {
                    r.failure
                        .clone()
                        .map(|f| format!("R = {}: {f}", r.radius_nominal))
                })
                .or_else(|| {
                    film.as_ref()
                        .and_then(|f| f.failure.clone().map(|d| format!("film: {d}")))
                }),
            Self::OscillatingDroplet { run, .. } => run.failure.clone(),
            Self::TaylorGreen { run, .. } => run.failure.clone(),
            Self::Film { runs, parts, .. } => runs.iter().chain(parts).find_map(|r| {
                r.failure.clone().map(|f| {
                    format!(
                        "H = {}, L_x = {} ({}): {f}",
                        r.thickness,
                        r.width,
                        r.part.name()
                    )
                })
            }),
        }
    }
}

impl Experiment {
    /// Reduce the records of its units (any order) to its figures and checks; units without a
    /// record (an interrupted run) are left out of the figures and fail one check, so that
    /// what finished is never summarised as a pass of the whole.
    pub fn conclude(&self, runs: Vec<UnitRun>) -> Outcome {
        let asked = self.units().len();
        let have = runs.len();
        let mut outcome = self.conclude_records(runs);
        if have < asked {
            outcome.checks_mut().push(Check::holds(
                "every run of the file finished",
                Some(have as f64),
                false,
                format!(
                    "{have} of {asked} runs have a record (interrupted): `--resume` runs the rest"
                ),
            ));
        }
        outcome
    }

    fn conclude_records(&self, runs: Vec<UnitRun>) -> Outcome {
        match self {
            Self::Saos(e) => {
                let mut rs: Vec<saos::SaosRun> = runs
                    .into_iter()
                    .filter_map(|r| match r {
                        UnitRun::Saos(r) => Some(r),
                        _ => None,
                    })
                    .collect();
                rs.sort_by(|a, b| a.omega.total_cmp(&b.omega));
                let runs: Vec<_> = rs
                    .into_iter()
                    .map(|r| {
                        let m = saos::measure(e, &r);
                        (r, m)
                    })
                    .collect();
                let run_checks = saos::checks(e, &runs);
                let checks = run_checks.concat();
                let maxwell = saos::maxwell_fit(&runs);
                Outcome::Saos {
                    runs,
                    run_checks,
                    checks,
                    maxwell,
                }
            }
            Self::StaticDroplet(e) => {
                let mut rs = Vec::new();
                let mut film_run = None;
                for r in runs {
                    match r {
                        UnitRun::StaticDroplet(r) => rs.push(r),
                        UnitRun::Film(f) => film_run = Some(Box::new(f)),
                        _ => {}
                    }
                }
                rs.sort_by(|a, b| a.radius_nominal.total_cmp(&b.radius_nominal));
                let fit = static_droplet::fit(e, &rs);
                let mut checks = static_droplet::checks(e, &rs, fit);
                // A film asked for but without a record (interrupted) is a failed row.
                let film_run = FilmExperiment::beside(e).map(|fe| {
                    film_run.unwrap_or_else(|| Box::new(film::FilmRun::not_run(fe.cases()[0], &fe)))
                });
                if let (Some(fe), Some(f)) = (FilmExperiment::beside(e), &film_run) {
                    checks.extend(static_droplet::film_checks(e, &fe, fit, f));
                }
                Outcome::StaticDroplet {
                    runs: rs,
                    fit,
                    film: film_run,
                    checks,
                }
            }
            Self::OscillatingDroplet(e) => {
                let run = runs
                    .into_iter()
                    .find_map(|r| match r {
                        UnitRun::OscillatingDroplet(r) => Some(r),
                        _ => None,
                    })
                    .unwrap_or_else(oscillating_droplet::OscillatingRun::not_run);
                let measured = oscillating_droplet::measure(e, &run);
                let checks = oscillating_droplet::checks(e, &run, &measured);
                Outcome::OscillatingDroplet {
                    run: Box::new(run),
                    measured,
                    checks,
                }
            }
            Self::TaylorGreen(e) => {
                let run = runs
                    .into_iter()
                    .find_map(|r| match r {
                        UnitRun::TaylorGreen(r) => Some(r),
                        _ => None,
                    })
                    .unwrap_or_else(taylor_green::TaylorGreenRun::not_run);
                let checks = taylor_green::checks(e, &run);
                Outcome::TaylorGreen {
                    run: Box::new(run),
                    checks,
                }
            }
            Self::Film(e) => {
                // Each case in its place; a case without a record is a failed row.
                let mut by_case: Vec<Option<film::FilmRun>> = vec![None; e.cases().len()];
                let mut parts: Vec<film::FilmRun> = Vec::new();
                for r in runs {
                    if let UnitRun::Film(r) = r {
                        if r.part != FilmPart::All {
                            if !parts.iter().any(|p| p.part == r.part) {
                                parts.push(r);
                            }
                        } else if let Some(k) = e
                            .cases()
                            .iter()
                            .position(|c| c.rows == r.rows && c.columns == r.columns)
                        {
                            by_case[k].get_or_insert(r);
                        }
                    }
                }
                let runs: Vec<film::FilmRun> = by_case
                    .into_iter()
                    .zip(e.cases())
                    .map(|(r, c)| r.unwrap_or_else(|| film::FilmRun::not_run(c, e)))
                    .collect();
                // A part asked for but without a record (interrupted) is a failed row.
                if e.has_parts() {
                    for p in [FilmPart::PifAlone, FilmPart::SurfaceForceAlone] {
                        if !parts.iter().any(|r| r.part == p) {
                            let mut r = film::FilmRun::not_run(e.cases()[0], e);
                            r.part = p;
                            parts.push(r);
                        }
                    }
                    parts.sort_by_key(|r| r.part.name());
                }
                let references = film::references(e);
                let mut checks = film::checks(e, &runs, &references);
                if let Some(base) = runs.first().filter(|_| e.has_parts()) {
                    checks.extend(film::additivity(e, base, &parts));
                }
                Outcome::Film {
                    runs,
                    parts,
                    references,
                    checks,
                }
            }
        }
    }

    /// |error| against theory of every metric the protocol measures (`Protocol::metrics`
    /// order) in `outcome`; NaN where a run stopped or there is no reference. A sweep's error
    /// is its worst frequency's, a static study's its first radius's.
    pub fn errors(&self, outcome: &Outcome) -> Vec<f64> {
        let abs = |x: Option<f64>| x.map_or(f64::NAN, f64::abs);
        let e: Vec<f64> = match (self, outcome) {
            (_, Outcome::Saos { runs, .. }) => {
                let worst = |f: &dyn Fn(&saos::Measured) -> Option<f64>| {
                    runs.iter().map(|(_, m)| abs(f(m))).fold(0.0f64, |a, b| {
                        if a.is_nan() || b.is_nan() {
                            f64::NAN
                        } else {
                            a.max(b)
                        }
                    })
                };
                vec![
                    worst(&|m| m.g_loss_rel_error),
                    worst(&|m| m.g_storage_rel_error),
                ]
            }
            (Self::StaticDroplet(e), Outcome::StaticDroplet { runs, .. }) => {
                let expected = e.surface_tension.expected_sigma();
                vec![abs(runs.first().and_then(|r| {
                    static_droplet::sigma_error(r.sigma, expected)
                }))]
            }
            (_, Outcome::OscillatingDroplet { measured: m, .. }) => vec![
                abs(m.period_exact_error),
                abs(m.damping_exact_error),
                abs(m.sigma_error),
            ],
            (_, Outcome::TaylorGreen { run: r, .. }) => vec![
                r.u_max_error.abs(),
                r.l1_velocity.abs(),
                r.l1_pressure.abs(),
                r.energy_rate_error().abs(),
                // Against the run at half the step, not the exact vortex (NaN without it).
                r.step_halving.as_ref().map_or(f64::NAN, |h| h.l1_velocity),
                r.step_halving
                    .as_ref()
                    .map_or(f64::NAN, |h| h.l1_velocity_error),
            ],
            (
                _,
                Outcome::Film {
                    runs, references, ..
                },
            ) => {
                let base = runs.first();
                let rel = |reference: Option<f64>| {
                    abs(base.zip(reference).map(|(b, r)| b.sigma / r - 1.0))
                };
                vec![
                    rel(base.and_then(|b| b.cleaving_sigma)),
                    rel(references.continuum),
                ]
            }
            _ => vec![f64::NAN; self.protocol().metrics().len()],
        };
        if outcome.failure().is_some() {
            vec![f64::NAN; e.len()]
        } else {
            e
        }
    }
}
