//! The files of the film protocol: `film.csv/.parquet` (one row per film), `profile.csv/.parquet`
//! (every film's time-averaged profile), `profile.svg/png` (the base film's P_N − P_T and
//! number density across it) and `series/film_*` (the pressure-tensor samples).

use super::{cost_and_status, opt, plot_error, row};
use crate::config::film::{FilmExperiment, FilmPart};
use crate::protocols::film::{FilmReferences, FilmRun};
use anyhow::{Context, Result};
use rheo_analysis::plot::{write_linear, LinearChart, Series};
use rheo_analysis::table::{write_csv_and_parquet, Row};
use std::path::Path;

/// The table row of one film.
pub fn film_row(exp: &FilmExperiment, r: &FilmRun, refs: &FilmReferences) -> Row {
    let ok = r.failure.is_none();
    let rel = |x: Option<f64>| opt(x.filter(|_| ok).map(|x| r.sigma / x - 1.0));
    let exp = &exp.part(r.part);
    let mut cols = row(vec![
        ("dimension", exp.dimension.into()),
        ("forces", r.part.name().into()),
        ("pif", exp.fluid.pif.is_some().into()),
        ("surface_force", exp.surface_tension.name().into()),
        ("thickness", r.thickness.into()),
        ("width", r.width.into()),
        ("rows", r.rows.into()),
        ("columns", r.columns.into()),
        ("spacing", exp.film.spacing.into()),
        ("sigma", r.sigma.into()),
        ("sigma_se", r.sigma_se.into()),
        ("sigma_kinetic", r.sigma_kinetic.into()),
        ("sigma_pif", r.sigma_pif.into()),
        ("sigma_cleaving", opt(r.cleaving_sigma)),
        ("sigma_cleaving_error", rel(r.cleaving_sigma)),
        ("sigma_continuum", opt(refs.continuum)),
        ("sigma_continuum_error", rel(refs.continuum)),
        ("sigma_lattice_cleave", opt(refs.lattice_cleave)),
        ("sigma_lattice_stress", opt(refs.lattice_stress)),
        ("sigma_lattice_stress_error", rel(refs.lattice_stress)),
        (
            "lattice_displacement_rms",
            r.lattice_displacement_rms.into(),
        ),
        ("normal_stress_bulk", r.normal_stress_bulk.into()),
        ("pair_pressure_bulk", r.pair_pressure_bulk.into()),
        ("u_max_end", r.u_max_end.into()),
        ("t_end", r.t_end.into()),
        ("surface_particles", r.surface_particles.into()),
        ("isolated_particles", r.isolated_particles.into()),
    ]);
    cols.extend(cost_and_status(&r.cost, r.failure.as_deref()));
    cols
}

/// The tables, the series and the base film's profile plot.
pub fn write(
    exp: &FilmExperiment,
    runs: &[FilmRun],
    refs: &FilmReferences,
    dir: &Path,
) -> Result<()> {
    let rows: Vec<Row> = runs.iter().map(|r| film_row(exp, r, refs)).collect();
    write_csv_and_parquet(&rows, &dir.join("film"))?;
    let profile: Vec<Row> = runs
        .iter()
        .flat_map(|r| {
            r.profile.iter().map(|b| {
                row(vec![
                    ("forces", r.part.name().into()),
                    ("thickness", r.thickness.into()),
                    ("width", r.width.into()),
                    ("y", b.y.into()),
                    ("number_density", b.number_density.into()),
                    ("pn_minus_pt", b.pn_minus_pt.into()),
                    ("normal_stress", b.normal_stress.into()),
                ])
            })
        })
        .collect();
    write_csv_and_parquet(&profile, &dir.join("profile"))?;
    let series_dir = dir.join("series");
    std::fs::create_dir_all(&series_dir)
        .with_context(|| format!("creating {}", series_dir.display()))?;
    for r in runs {
        let samples: Vec<Row> = r
            .samples
            .iter()
            .map(|s| {
                row(vec![
                    ("t", s.t.into()),
                    ("sigma", s.sigma.into()),
                    ("sigma_kinetic", s.sigma_kinetic.into()),
                    ("sigma_pif", s.sigma_pif.into()),
                    ("normal_stress", s.normal_stress.into()),
                    ("pair_pressure", s.pair_pressure.into()),
                    ("kinetic_energy", s.kinetic_energy.into()),
                ])
            })
            .collect();
        let stem = match r.part {
            FilmPart::All => format!("film_H{}_W{}", r.thickness, r.width),
            p => format!("film_H{}_W{}_{}", r.thickness, r.width, p.name()),
        };
        write_csv_and_parquet(&samples, &series_dir.join(stem))?;
    }
    let Some(base) = runs.first().filter(|r| !r.profile.is_empty()) else {
        return Ok(());
    };
    // Both curves on one axis, each scaled by its bulk value: n by 1/L0^d, P_N − P_T by the
    // bulk pair pressure, so the surface layers' tension shows against the bulk cohesion.
    let n0 = exp.film.spacing.powi(-(exp.dimension as i32));
    let p0 = base.pair_pressure_bulk.abs().max(f64::MIN_POSITIVE);
    let series = vec![
        Series {
            label: "number density n L0^d".into(),
            points: base
                .profile
                .iter()
                .map(|b| (b.y, b.number_density / n0))
                .collect(),
            line: true,
            colour: 0,
        },
        Series {
            label: format!("(P_N − P_T) / |P_pair,bulk| (|P_pair| = {p0:.3e})"),
            points: base
                .profile
                .iter()
                .map(|b| (b.y, b.pn_minus_pt / p0))
                .collect(),
            line: true,
            colour: 1,
        },
        Series {
            label: "P_N / |P_pair,bulk|".into(),
            points: base
                .profile
                .iter()
                .map(|b| (b.y, b.normal_stress / p0))
                .collect(),
            line: true,
            colour: 2,
        },
    ];
    write_linear(
        &LinearChart {
            title: format!(
                "{}: H = {:.4}, L_x = {:.4}, sigma = {:.4e} ± {:.1e}",
                exp.name, base.thickness, base.width, base.sigma, base.sigma_se
            ),
            x_label: "y − y_mid".into(),
            y_label: "scaled by the bulk".into(),
            log_y: false,
            series,
        },
        &dir.join("profile"),
    )
    .map_err(plot_error)
}
