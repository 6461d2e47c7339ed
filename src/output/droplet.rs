//! The files of the droplet protocols. Static: `static.csv/.parquet` (one row per radius),
//! `pressure_profile_R*`, `kinetic_energy_R*`, `particles_{start,end}_R*` and
//! `series/history_R*`. Oscillating: `oscillation.csv/.parquet`, `deformation`,
//! `particles_{start,end}` and `series/deformation`.

use super::{cost_and_status, opt, plot_error, row};
use crate::config::droplet::DropletExperiment;
use crate::protocols::oscillating_droplet::{
    exact_deformation, ExactReference, Measured, OscillatingRun,
};
use crate::protocols::static_droplet::{
    capillary_number, relaxed_deformation, sigma_error, StaticRun,
};
use anyhow::{Context, Result};
use rheo_analysis::droplet::laplace_jump;
use rheo_analysis::plot::{write_linear, write_particles, LinearChart, ParticlePlot, Series};
use rheo_analysis::table::{write_csv_and_parquet, Row};
use std::path::{Path, PathBuf};

/// The table row of one static drop.
pub fn static_row(exp: &DropletExperiment, r: &StaticRun) -> Row {
    let expected = exp.surface_tension.expected_sigma();
    let mut cols = row(vec![
        ("model", exp.surface_tension.name().into()),
        ("radius_nominal", r.radius_nominal.into()),
        ("radius", r.radius.into()),
        ("p_inner", r.p_inner.into()),
        ("p_virial", r.p_virial.into()),
        ("p_inner_std", r.p_inner_std.into()),
        (
            "laplace_jump_expected",
            opt(expected.map(|s| laplace_jump(exp.dimension, s, r.radius))),
        ),
        // A run that broke down measured nothing: its σ (the state at the breakdown, 3.6·10⁵
        // once) and its error are empty cells; the pressures stay, as the diagnostic's state.
        ("sigma", opt(Some(r.sigma).filter(|_| r.failure.is_none()))),
        ("sigma_expected", opt(expected)),
        (
            "sigma_error",
            opt(sigma_error(r.sigma, expected).filter(|_| r.failure.is_none())),
        ),
        ("u_max_parasitic", r.u_max_end.into()),
        ("capillary_number", opt(capillary_number(exp, r))),
        ("deformation_start", r.deformation_start.into()),
        ("deformation_end", r.deformation_end.into()),
        ("deformation_exact_end", opt(relaxed_deformation(exp, r))),
        ("settled", r.settled.into()),
        ("t_end", r.t_end.into()),
        ("surface_particles", r.surface_particles.into()),
        ("isolated_particles", r.isolated_particles.into()),
    ]);
    cols.extend(cost_and_status(&r.cost, r.failure.as_deref()));
    cols
}

/// `static.csv` and `static.parquet`.
pub fn write_static_table(exp: &DropletExperiment, runs: &[StaticRun], dir: &Path) -> Result<()> {
    let rows: Vec<Row> = runs.iter().map(|r| static_row(exp, r)).collect();
    write_csv_and_parquet(&rows, &dir.join("static"))?;
    Ok(())
}

fn series_dir(dir: &Path) -> Result<PathBuf> {
    let s = dir.join("series");
    std::fs::create_dir_all(&s).with_context(|| format!("creating {}", s.display()))?;
    Ok(s)
}

/// The files of one static drop: its history, pressure profile, energy and particle plots.
pub fn write_static_run(exp: &DropletExperiment, r: &StaticRun, dir: &Path) -> Result<()> {
    let tag = format!("R{}", r.radius_nominal);
    let hist: Vec<Row> = r
        .samples
        .iter()
        .map(|s| {
            row(vec![
                ("t", s.t.into()),
                ("kinetic_energy", s.kinetic_energy.into()),
                ("u_max", s.u_max.into()),
                ("p_inner", s.p_inner.into()),
                ("p_virial", s.p_virial.into()),
                ("deformation", s.deformation.into()),
            ])
        })
        .collect();
    if !hist.is_empty() {
        write_csv_and_parquet(&hist, &series_dir(dir)?.join(format!("history_{tag}")))?;
    }
    let mut profile = vec![Series {
        label: "particles".into(),
        points: r.profile.clone(),
        line: false,
        colour: 0,
    }];
    if let Some(s) = exp.surface_tension.expected_sigma() {
        let jump = laplace_jump(exp.dimension, s, r.radius);
        profile.push(Series {
            label: format!("Laplace jump σ/R = {jump:.4e}"),
            points: vec![
                (0.0, jump),
                (r.radius, jump),
                (r.radius, 0.0),
                (1.3 * r.radius, 0.0),
            ],
            line: true,
            colour: 1,
        });
    }
    write_linear(
        &LinearChart {
            title: format!(
                "{}: pressure against distance from the centre, R = {:.4}",
                exp.name, r.radius
            ),
            x_label: "r (m)".into(),
            y_label: "pressure p (Pa)".into(),
            log_y: false,
            series: profile,
        },
        &dir.join(format!("pressure_profile_{tag}")),
    )
    .map_err(plot_error)?;
    write_linear(
        &LinearChart {
            title: format!(
                "{}: kinetic energy while settling, R = {:.4}",
                exp.name, r.radius
            ),
            x_label: "t (s)".into(),
            y_label: "kinetic energy (J)".into(),
            log_y: true,
            series: vec![Series {
                label: "E_k".into(),
                points: r.samples.iter().map(|s| (s.t, s.kinetic_energy)).collect(),
                line: true,
                colour: 0,
            }],
        },
        &dir.join(format!("kinetic_energy_{tag}")),
    )
    .map_err(plot_error)?;
    write_views(
        &r.views,
        &format!(
            "{}: particles at the {{when}}, R = {:.4}",
            exp.name, r.radius
        ),
        &dir.join(format!("particles_{{when}}_{tag}")),
    )
}

/// The particle plots at the start and the end of a run; `{when}` in `title` and `stem` becomes
/// "start" or "end".
pub fn write_views(views: &[Vec<(f64, f64, f64)>; 2], title: &str, stem: &Path) -> Result<()> {
    for (view, when) in views.iter().zip(["start", "end"]) {
        let stem = PathBuf::from(stem.to_string_lossy().replace("{when}", when));
        write_particles(
            &ParticlePlot {
                title: title.replace("{when}", when),
                field: "p (Pa)".into(),
                particles: view.clone(),
                marker: 2,
            },
            &stem,
        )
        .map_err(plot_error)?;
    }
    Ok(())
}

/// The table row of an oscillating drop.
pub fn oscillation_row(exp: &DropletExperiment, r: &OscillatingRun, m: &Measured) -> Row {
    let mut cols = row(vec![
        ("model", exp.surface_tension.name().into()),
        ("radius", r.radius.into()),
        ("ohnesorge", opt(m.ohnesorge)),
        ("period_damped", opt(m.period_damped)),
        ("period_exact", opt(m.period_exact)),
        ("period_exact_error", opt(m.period_exact_error)),
        ("damping_rate", opt(m.damping_rate)),
        ("damping_rate_exact", opt(m.damping_rate_exact)),
        ("damping_exact_error", opt(m.damping_exact_error)),
        (
            "exact_reference",
            m.reference
                .map_or("", |r| match r {
                    ExactReference::ReleasedShape => "released_shape",
                    ExactReference::NormalMode => "normal_mode",
                })
                .into(),
        ),
        ("mode_period", opt(m.mode_period)),
        ("mode_rate", opt(m.mode_rate)),
        ("period_natural", opt(m.period_natural)),
        ("period_fft", opt(m.period_fft)),
        ("period_rayleigh", opt(m.period_rayleigh)),
        ("period_rayleigh_error", opt(m.period_rayleigh_error)),
        ("damping_rate_lamb", m.damping_rate_lamb.into()),
        ("damping_lamb_error", opt(m.damping_lamb_error)),
        ("amplitude", opt(r.fit.map(|f| f.amplitude))),
        ("sigma", opt(m.sigma)),
        ("sigma_rayleigh", opt(m.sigma_rayleigh)),
        ("sigma_expected", opt(m.sigma_expected)),
        ("sigma_error", opt(m.sigma_error)),
        ("t_end", r.t_end.into()),
        ("surface_particles", r.surface_particles.into()),
        ("isolated_particles", r.isolated_particles.into()),
    ]);
    cols.extend(cost_and_status(&r.cost, r.failure.as_deref()));
    cols
}

/// The files of an oscillating drop: table, deformation series and plot, particle plots.
pub fn write_oscillation(
    exp: &DropletExperiment,
    r: &OscillatingRun,
    m: &Measured,
    dir: &Path,
) -> Result<()> {
    write_csv_and_parquet(&[oscillation_row(exp, r, m)], &dir.join("oscillation"))?;
    let samples: Vec<Row> = r
        .deformation
        .iter()
        .map(|&(t, d)| row(vec![("t", t.into()), ("deformation", d.into())]))
        .collect();
    if !samples.is_empty() {
        write_csv_and_parquet(&samples, &series_dir(dir)?.join("deformation"))?;
    }
    let mut series = vec![Series {
        label: "(Ixx − Iyy)/(Ixx + Iyy)".into(),
        points: r.deformation.clone(),
        line: true,
        colour: 0,
    }];
    if let Some(f) = r.fit {
        let t1 = r.deformation.last().map_or(0.0, |s| s.0);
        series.push(Series {
            label: format!("fit: ω = {:.4}, λ = {:.4}", f.omega, f.rate),
            points: (0..=400)
                .map(|k| {
                    let t = t1 * k as f64 / 400.0;
                    (t, f.eval(t))
                })
                .collect(),
            line: true,
            colour: 1,
        });
    }
    if let Some(points) = exact_deformation(exp, r, m) {
        series.push(Series {
            label: "exact viscous theory, released at rest".into(),
            points,
            line: true,
            colour: 2,
        });
    }
    write_linear(
        &LinearChart {
            title: format!("{}: mode-2 deformation", exp.name),
            x_label: "t (s)".into(),
            y_label: "deformation (–)".into(),
            log_y: false,
            series,
        },
        &dir.join("deformation"),
    )
    .map_err(plot_error)?;
    write_views(
        &r.views,
        &format!("{}: particles at the {{when}}", exp.name),
        &dir.join("particles_{when}"),
    )
}
