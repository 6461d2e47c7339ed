//! What each command prints: the figures beside their references, the verdicts, the cost.

use crate::config::droplet::DropletExperiment;
use crate::experiment::{Experiment, Outcome};
use crate::protocols::static_droplet::sigma_error;
use crate::results::{Check, Verdict};
use std::path::Path;

fn pct(x: Option<f64>) -> String {
    x.map_or("-".to_string(), |x| format!("{:+.3}%", 100.0 * x))
}

fn sci(x: Option<f64>, p: usize) -> String {
    x.map_or("-".to_string(), |x| format!("{x:.p$e}"))
}

/// The verdict line of a list of checks.
pub fn verdict_line(name: &str, checks: &[Check], dir: &Path) {
    let v = Verdict::combine(checks.iter().map(|c| c.verdict));
    let not_ok: Vec<&Check> = checks.iter().filter(|c| !c.verdict.is_ok()).collect();
    say!(
        "{name}: {} ({} checks, {} not as expected); results in {}",
        v.word(),
        checks.len(),
        not_ok.len(),
        dir.display()
    );
    for c in not_ok {
        say!(
            "  {} {}: {}",
            c.verdict.word(),
            c.check,
            c.note.clone().unwrap_or_default()
        );
    }
}

/// Print an experiment's outcome.
pub fn experiment(exp: &Experiment, outcome: &Outcome, dir: &Path) {
    match (exp, outcome) {
        (
            Experiment::Saos(_),
            Outcome::Saos {
                runs,
                run_checks,
                maxwell,
                ..
            },
        ) => {
            say!(
                "{:>9} {:>11} {:>11} {:>11} {:>10} {:>10} {:>7} {:>8} {:>7}  check",
                "omega",
                "G'",
                "G''",
                "G''_ref",
                "G'' err",
                "G' err",
                "steps",
                "wall s",
                "us/p-s"
            );
            for ((r, m), c) in runs.iter().zip(run_checks) {
                let md = m.moduli;
                say!(
                    "{:>9.4} {:>11} {:>11} {:>11} {:>10} {:>10} {:>7} {:>8.1} {:>7.2}  {}{}",
                    r.omega,
                    sci(md.map(|m| m.g_storage), 3),
                    sci(md.map(|m| m.g_loss), 4),
                    sci(m.reference.map(|r| r.g_loss), 4),
                    pct(m.g_loss_rel_error),
                    pct(m.g_storage_rel_error),
                    r.cost.steps,
                    r.cost.wall_s,
                    r.cost.us_per_particle_step,
                    Verdict::combine(c.iter().map(|c| c.verdict)).word(),
                    r.failure
                        .as_ref()
                        .map_or(String::new(), |f| format!(": {f}"))
                );
            }
            if let Some(m) = maxwell {
                let se = |x: Option<f64>| x.map_or(String::new(), |v| format!(" ± {v:.2e}"));
                say!(
                    "single-mode Maxwell fit: G = {:.4e}{}, lambda = {:.4e}{}, eta_s = {:.4e}{} (rms relative residual {:.2e})",
                    m.modulus,
                    se(m.modulus_se),
                    m.relaxation_time,
                    se(m.relaxation_time_se),
                    m.solvent_viscosity,
                    se(m.solvent_viscosity_se),
                    m.rms_relative_residual
                );
            }
        }
        (
            Experiment::StaticDroplet(e),
            Outcome::StaticDroplet {
                runs, fit, film, ..
            },
        ) => {
            static_drops(e, runs, *fit);
            if let Some(f) = film {
                match &f.failure {
                    Some(d) => say!("film beside the drops FAILED: {d}"),
                    None => say!(
                        "film beside the drops (H {:.4}, L_x {:.4}, {} particles, {:.1} s): sigma = {:.6e} ± {:.1e} (the pair forces' sigma; trust it over the 1/R fit for pair forces)",
                        f.thickness, f.width, f.cost.particles, f.cost.wall_s, f.sigma, f.sigma_se
                    ),
                }
            }
        }
        (
            Experiment::OscillatingDroplet(_),
            Outcome::OscillatingDroplet {
                run, measured: m, ..
            },
        ) => {
            let f = |x: Option<f64>| sci(x, 5);
            say!(
                "{:<26} {:>13} {:>13} {:>9}",
                "",
                "measured",
                "theory",
                "error"
            );
            say!(
                "{:<26} {:>13} {:>13} {:>9}",
                "period (damped) Td",
                f(m.period_damped),
                f(m.period_exact),
                pct(m.period_exact_error)
            );
            say!(
                "{:<26} {:>13} {:>13} {:>9}",
                "damping rate",
                f(m.damping_rate),
                f(m.damping_rate_exact),
                pct(m.damping_exact_error)
            );
            say!(
                "{:<26} {:>13} {:>13} {:>9}",
                "  small-Oh limits",
                "",
                "Rayleigh, Lamb",
                ""
            );
            say!(
                "{:<26} {:>13} {:>13} {:>9}",
                "period (natural) T0",
                f(m.period_natural),
                f(m.period_rayleigh),
                pct(m.period_rayleigh_error)
            );
            say!(
                "{:<26} {:>13} {:>13} {:>9}",
                "damping rate",
                f(m.damping_rate),
                f(Some(m.damping_rate_lamb)),
                pct(m.damping_lamb_error)
            );
            say!("{:<26} {:>13}", "period (FFT)", f(m.period_fft));
            say!("{:<26} {:>13}", "Ohnesorge number", f(m.ohnesorge));
            say!(
                "{:<26} {:>13} {:>13} {:>9}",
                "sigma",
                f(m.sigma),
                f(m.sigma_expected),
                pct(m.sigma_error)
            );
            cost_line(&run.cost, run.failure.as_deref());
        }
        (Experiment::TaylorGreen(e), Outcome::TaylorGreen { run: r, .. }) => {
            say!("| Re | particles | h/L0 | t | steps | wall s | µs/particle-step | PPE iterations | max|u| | exact | error | L1 u | L1 p | energy rate error |");
            say!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
            say!(
                "| {} | {} | {} | {:.4} | {} | {:.1} | {:.2} | {:.1} | {:.5} | {:.5} | {:+.3}% | {:.3}% | {:.2}% | {:+.3}% |",
                e.reynolds,
                r.cost.particles,
                e.kernel.h_over_dx,
                r.t_end,
                r.cost.steps,
                r.cost.wall_s,
                r.cost.us_per_particle_step,
                r.cost.ppe_iterations_mean,
                r.u_max,
                r.u_exact,
                100.0 * r.u_max_error,
                100.0 * r.l1_velocity,
                100.0 * r.l1_pressure,
                100.0 * r.energy_rate_error()
            );
            if let Some(h) = &r.step_halving {
                say!(
                    "against the run at half the step ({} steps, {:.1} s): L1 u {:.3e}%, L1 of the error fields {:.3e}%, max |Δx| {:.3e}",
                    h.cost.steps,
                    h.cost.wall_s,
                    100.0 * h.l1_velocity,
                    100.0 * h.l1_velocity_error,
                    h.max_position
                );
            }
            if let Some(f) = &r.failure {
                say!("FAILED: {f}");
            }
        }
        (
            Experiment::Film(_),
            Outcome::Film {
                runs,
                parts,
                references,
                ..
            },
        ) => {
            let all: Vec<_> = runs.iter().chain(parts).cloned().collect();
            films(&all, references)
        }
        _ => {}
    }
    verdict_line(exp.name(), outcome.checks(), dir);
}

/// The film table: σ of each film beside its references, and what each cost.
fn films(
    runs: &[crate::protocols::film::FilmRun],
    references: &crate::protocols::film::FilmReferences,
) {
    say!("| forces | H | L_x | sigma | se | cleaving (settled) | P_N bulk | P_pair bulk | particles | steps | wall s | µs/particle-step |");
    say!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in runs {
        say!(
            "| {} | {:.4} | {:.4} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {:.2} |",
            r.part.name(),
            r.thickness,
            r.width,
            // A failed film has no σ: "-" as in the CSV's empty cell, not NaN.
            sci(Some(r.sigma).filter(|x| x.is_finite()), 5),
            sci(Some(r.sigma_se).filter(|x| x.is_finite()), 1),
            sci(r.cleaving_sigma, 4),
            sci(Some(r.normal_stress_bulk).filter(|x| x.is_finite()), 3),
            sci(Some(r.pair_pressure_bulk).filter(|x| x.is_finite()), 3),
            r.cost.particles,
            r.cost.steps,
            r.cost.wall_s,
            r.cost.us_per_particle_step
        );
        if let Some(f) = &r.failure {
            say!("FAILED: {f}");
        }
    }
    say!(
        "continuum estimate {}, perfect-lattice cleave {}",
        sci(references.continuum, 4),
        sci(references.lattice_cleave, 4)
    );
}

/// "particles N, steps S, wall W s, U us/particle-step[; FAILED: …]".
pub fn cost_line(c: &crate::results::Cost, failure: Option<&str>) {
    say!(
        "particles {}, steps {}, wall {:.1} s, {:.2} us/particle-step{}",
        c.particles,
        c.steps,
        c.wall_s,
        c.us_per_particle_step,
        failure.map_or(String::new(), |e| format!("; FAILED: {e}"))
    );
}

fn static_drops(
    exp: &DropletExperiment,
    runs: &[crate::protocols::static_droplet::StaticRun],
    fit: Option<crate::results::summary::InverseRadiusFit>,
) {
    let expected = exp.surface_tension.expected_sigma();
    let err = |x: Option<f64>| match (x, expected) {
        (Some(e), Some(s)) if s > 0.0 => format!("{:+.2}%", 100.0 * e),
        (Some(e), _) => format!("{e:+.2e}"),
        _ => "-".into(),
    };
    say!(
        "{:>8} {:>8} {:>11} {:>11} {:>11} {:>11} {:>9} {:>10} {:>6} {:>7} {:>8} {:>7}  status",
        "R",
        "R_eq",
        "dp",
        "p_virial",
        "sigma",
        "expected",
        "error",
        "u_parasit",
        "N",
        "steps",
        "wall s",
        "us/p-s"
    );
    for r in runs {
        say!(
            "{:>8.4} {:>8.4} {:>11.4e} {:>11.4e} {:>11.4e} {:>11} {:>9} {:>10.3e} {:>6} {:>7} {:>8.1} {:>7.2}  {}",
            r.radius_nominal,
            r.radius,
            r.p_inner,
            r.p_virial,
            r.sigma,
            sci(expected, 4),
            err(sigma_error(r.sigma, expected).filter(|_| r.failure.is_none())),
            r.u_max_end,
            r.cost.particles,
            r.cost.steps,
            r.cost.wall_s,
            r.cost.us_per_particle_step,
            match &r.failure {
                Some(f) => format!("FAILED: {f}"),
                None if r.settled => "settled".into(),
                None => "ran to duration".into(),
            }
        );
    }
    if let Some(f) = fit {
        say!(
            "fit p_in = p_offset + sigma/R over {} radii: sigma = {:.4e} (expected {}, error {}), p_offset = {:.3e}",
            runs.iter().filter(|r| r.failure.is_none()).count(),
            f.sigma,
            sci(expected, 4),
            err(sigma_error(f.sigma, expected)),
            f.p_offset
        );
    }
}
