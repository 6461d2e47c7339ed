//! The files of any protocol experiment, dispatched on its protocol: each unit's own files as
//! it finishes, the tables (rewritten as units finish, so an interrupted run keeps what it
//! has), the plots, and the summary.

use crate::config::film::FilmExperiment;
use crate::experiment::{Experiment, Outcome, UnitRun};
use crate::results::summary::Details;
use crate::results::{CostTotals, Summary};
use anyhow::Result;
use std::path::Path;

/// The files of one finished unit: a frequency's series, a static drop's history and plots.
pub fn write_unit(exp: &Experiment, run: &UnitRun, dir: &Path) -> Result<()> {
    match (exp, run) {
        (Experiment::Saos(_), UnitRun::Saos(r)) => super::saos::write_run(r, dir),
        (Experiment::StaticDroplet(e), UnitRun::StaticDroplet(r)) => {
            super::droplet::write_static_run(e, r, dir)
        }
        _ => Ok(()),
    }
}

/// The tables of an outcome.
pub fn write_tables(exp: &Experiment, outcome: &Outcome, dir: &Path) -> Result<()> {
    match (exp, outcome) {
        (
            Experiment::Saos(e),
            Outcome::Saos {
                runs, run_checks, ..
            },
        ) => super::saos::write_table(e, runs, run_checks, dir),
        (Experiment::StaticDroplet(e), Outcome::StaticDroplet { runs, film, .. }) => {
            super::droplet::write_static_table(e, runs, dir)?;
            match (FilmExperiment::beside(e), film) {
                (Some(fe), Some(f)) => super::film::write(
                    &fe,
                    std::slice::from_ref(f.as_ref()),
                    &crate::protocols::film::references(&fe),
                    dir,
                ),
                _ => Ok(()),
            }
        }
        (Experiment::OscillatingDroplet(e), Outcome::OscillatingDroplet { run, measured, .. }) => {
            super::droplet::write_oscillation(e, run, measured, dir)
        }
        (Experiment::TaylorGreen(e), Outcome::TaylorGreen { run, .. }) => {
            super::taylor_green::write(e, run, dir)
        }
        (
            Experiment::Film(e),
            Outcome::Film {
                runs,
                parts,
                references,
                ..
            },
        ) => {
            let all: Vec<_> = runs.iter().chain(parts).cloned().collect();
            super::film::write(e, &all, references, dir)
        }
        _ => Ok(()),
    }
}

/// The plots of an outcome that span its units (a sweep's moduli).
pub fn write_plots(exp: &Experiment, outcome: &Outcome, dir: &Path) -> Result<()> {
    match (exp, outcome) {
        (Experiment::Saos(e), Outcome::Saos { runs, .. }) => super::saos::write_plot(e, runs, dir),
        _ => Ok(()),
    }
}

/// The summary of an outcome of the experiment read from `file`.
pub fn summary(exp: &Experiment, file: &str, outcome: &Outcome) -> Summary {
    let details = match outcome {
        Outcome::Saos { maxwell, .. } => Details::Saos { maxwell: *maxwell },
        Outcome::StaticDroplet { fit, film, .. } => Details::StaticDroplet {
            fit: *fit,
            film_sigma: film
                .as_ref()
                .filter(|f| f.failure.is_none())
                .map(|f| f.sigma),
        },
        Outcome::OscillatingDroplet { .. } => Details::OscillatingDroplet,
        Outcome::TaylorGreen { .. } => Details::TaylorGreen,
        Outcome::Film { references, .. } => Details::Film {
            references: *references,
        },
    };
    Summary::new(
        exp.name(),
        file,
        exp.config(),
        outcome.checks().to_vec(),
        CostTotals::of(outcome.costs()),
        details,
    )
}
