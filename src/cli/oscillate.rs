//! `rheo oscillate`: a drop ringing in mode 2; period, damping and σ against Rayleigh/Lamb.

use crate::config::{self, droplet::DropletExperiment};
use crate::output::summary::{self, Check, CostTotals};
use crate::protocols::oscillating_droplet::{self, OscillatingRun};
use anyhow::{Context, Result};
use rheo_analysis::droplet::{rayleigh_omega, sigma_from_omega, viscous_damping_rate};
use rheo_analysis::plot::{write_linear, LinearChart, Series};
use rheo_analysis::table::{write_csv_and_parquet, Row, Value};
use serde::Serialize;
use serde_json::json;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Measured and expected figures of an oscillating drop.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Measured {
    /// Period of the damped oscillation 2π/ω_d (time).
    pub period_damped: Option<f64>,
    /// Period of the undamped oscillator 2π/sqrt(ω_d² + λ²) (time), comparable with Rayleigh.
    pub period_natural: Option<f64>,
    /// Period from the FFT peak (time).
    pub period_fft: Option<f64>,
    /// Rayleigh (2D) / Lamb (3D) period of the prescribed σ (time).
    pub period_rayleigh: Option<f64>,
    /// period_natural / period_rayleigh − 1.
    pub period_error: Option<f64>,
    /// Fitted amplitude decay rate (1/time).
    pub damping_rate: Option<f64>,
    /// Lamb's viscous decay rate of mode 2 (1/time).
    pub damping_rate_theory: f64,
    /// damping_rate / damping_rate_theory − 1.
    pub damping_error: Option<f64>,
    /// σ from the natural frequency.
    pub sigma: Option<f64>,
    /// σ prescribed (None for PISMF).
    pub sigma_expected: Option<f64>,
    /// Relative σ error (absolute where σ_expected = 0).
    pub sigma_error: Option<f64>,
}

/// Reduce a run to the published figures.
pub fn measure(exp: &DropletExperiment, r: &OscillatingRun) -> Measured {
    let d = exp.dimension;
    let rho = exp.fluid.density;
    let expected = exp.surface_tension.expected_sigma();
    let natural = r.fit.map(|f| f.natural_omega());
    let period_rayleigh = expected
        .filter(|&s| s > 0.0)
        .map(|s| 2.0 * PI / rayleigh_omega(d, s, rho, r.radius));
    let period_natural = natural.map(|w| 2.0 * PI / w);
    let theory = viscous_damping_rate(d, exp.fluid.viscosity / rho, r.radius);
    let damping_rate = r.fit.map(|f| f.rate);
    let sigma = natural.map(|w| sigma_from_omega(d, w, rho, r.radius));
    Measured {
        period_damped: r.fit.map(|f| 2.0 * PI / f.omega),
        period_natural,
        period_fft: r.omega_fft.map(|w| 2.0 * PI / w),
        period_rayleigh,
        period_error: period_natural
            .zip(period_rayleigh)
            .map(|(a, b)| a / b - 1.0),
        damping_rate,
        damping_rate_theory: theory,
        damping_error: damping_rate
            .filter(|_| theory > 0.0)
            .map(|l| l / theory - 1.0),
        sigma,
        sigma_expected: expected,
        sigma_error: sigma.and_then(|s| super::droplet::sigma_error(s, expected)),
    }
}

/// The outcome of `rheo oscillate`.
pub struct OscillateOutcome {
    /// The experiment.
    pub exp: DropletExperiment,
    /// The run.
    pub run: OscillatingRun,
    /// Its figures.
    pub measured: Measured,
    /// Output folder.
    pub dir: PathBuf,
}

fn table_row(exp: &DropletExperiment, r: &OscillatingRun, m: &Measured) -> Row {
    let o = |x: Option<f64>| Value::F64(x.unwrap_or(f64::NAN));
    let cols: Vec<(&str, Value)> = vec![
        ("model", exp.surface_tension.name().into()),
        ("radius", r.radius.into()),
        ("period_natural", o(m.period_natural)),
        ("period_damped", o(m.period_damped)),
        ("period_fft", o(m.period_fft)),
        ("period_rayleigh", o(m.period_rayleigh)),
        ("period_error", o(m.period_error)),
        ("damping_rate", o(m.damping_rate)),
        ("damping_rate_theory", m.damping_rate_theory.into()),
        ("damping_error", o(m.damping_error)),
        ("amplitude", o(r.fit.map(|f| f.amplitude))),
        ("sigma", o(m.sigma)),
        ("sigma_expected", o(m.sigma_expected)),
        ("sigma_error", o(m.sigma_error)),
        ("t_end", r.t_end.into()),
        ("surface_particles", r.surface_particles.into()),
        ("isolated_particles", r.isolated_particles.into()),
    ];
    let mut row: Row = cols.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
    row.extend(super::droplet::cost_and_status(&r.cost, &r.failure));
    row
}

fn write_files(o: &OscillateOutcome) -> Result<()> {
    let (exp, r, dir) = (&o.exp, &o.run, &o.dir);
    write_csv_and_parquet(&[table_row(exp, r, &o.measured)], &dir.join("oscillation"))?;
    let samples: Vec<Row> = r
        .deformation
        .iter()
        .map(|&(t, d)| {
            vec![
                ("t".to_string(), t.into()),
                ("deformation".to_string(), d.into()),
            ]
        })
        .collect();
    write_csv_and_parquet(&samples, &dir.join("series").join("deformation"))?;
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
    let plot = |e: String| anyhow::anyhow!("plotting: {e}");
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
    .map_err(plot)?;
    super::droplet::write_views(
        &r.views,
        &format!("{}: particles at the {{when}}", exp.name),
        &dir.join("particles_{when}"),
    )
}

/// Run the oscillating-drop experiment of the file at `path`.
pub fn run(path: &Path, out: Option<&Path>) -> Result<OscillateOutcome> {
    let exp = config::load_droplet(path, true)?;
    let dir = super::results_folder(&exp.name, &exp.output, out);
    std::fs::create_dir_all(dir.join("series"))
        .with_context(|| format!("creating {}", dir.display()))?;
    let pool = super::pool(exp.threads)?;
    let run = pool.install(|| match exp.dimension {
        3 => oscillating_droplet::run::<3>(&exp, &dir),
        _ => oscillating_droplet::run::<2>(&exp, &dir),
    });
    let measured = measure(&exp, &run);
    let outcome = OscillateOutcome {
        exp,
        run,
        measured,
        dir,
    };
    write_files(&outcome)?;
    let (m, checks_cfg) = (&outcome.measured, &outcome.exp.checks);
    let mut checks = Vec::new();
    if let Some(t) = m.period_rayleigh {
        checks.push(Check::relative(
            "Rayleigh: natural period of mode 2",
            m.period_natural,
            t,
            checks_cfg.period_relative,
        ));
    }
    if let Some(s) = m.sigma_expected.filter(|&s| s > 0.0) {
        checks.push(Check::relative(
            "Rayleigh: sigma from the natural frequency",
            m.sigma,
            s,
            checks_cfg.sigma_relative,
        ));
    }
    if m.damping_rate_theory > 0.0 {
        checks.push(Check::relative(
            "Lamb: damping rate 4 nu / R^2 of mode 2",
            m.damping_rate,
            m.damping_rate_theory,
            checks_cfg.damping_relative,
        ));
    }
    if let Some(f) = &outcome.run.failure {
        checks = checks.into_iter().map(|c| c.with_note(f.clone())).collect();
    }
    let c = &outcome.run.cost;
    let cost = CostTotals::of([(
        c.particles,
        c.steps,
        c.wall_s,
        outcome.run.failure.is_some(),
    )]);
    summary::write(
        &outcome.dir,
        "oscillating_droplet",
        path,
        &outcome.exp,
        &checks,
        cost,
        json!({ "run": outcome.run, "measured": outcome.measured }),
    )?;
    Ok(outcome)
}

/// Print the measured period, damping and σ beside theory.
pub fn print(o: &OscillateOutcome) {
    let m = &o.measured;
    let f = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.5e}"));
    let pct = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{:+.2}%", 100.0 * x));
    println!(
        "{:<26} {:>13} {:>13} {:>9}",
        "", "measured", "theory", "error"
    );
    println!(
        "{:<26} {:>13} {:>13} {:>9}",
        "period (natural) T0",
        f(m.period_natural),
        f(m.period_rayleigh),
        pct(m.period_error)
    );
    println!("{:<26} {:>13}", "period (damped) Td", f(m.period_damped));
    println!("{:<26} {:>13}", "period (FFT)", f(m.period_fft));
    println!(
        "{:<26} {:>13} {:>13} {:>9}",
        "damping rate",
        f(m.damping_rate),
        f(Some(m.damping_rate_theory)),
        pct(m.damping_error)
    );
    println!(
        "{:<26} {:>13} {:>13} {:>9}",
        "sigma",
        f(m.sigma),
        f(m.sigma_expected),
        pct(m.sigma_error)
    );
    let c = &o.run.cost;
    println!(
        "particles {}, steps {}, wall {:.1} s, {:.2} us/particle-step{}",
        c.particles,
        c.steps,
        c.wall_s,
        c.us_per_particle_step,
        o.run
            .failure
            .as_ref()
            .map_or(String::new(), |e| format!("; FAILED: {e}"))
    );
    println!("{}: results in {}", o.exp.name, o.dir.display());
}
