//! Whether σ adds up: a film with PIF and a surface force (PISMF) against the same film with
//! each force alone, the literature study's proposal of a surface force tuning σ on top of PIF.

use super::FilmRun;
use crate::config::film::{FilmExperiment, FilmPart};
use crate::results::{Check, Verdict};

/// Whether σ adds up: the base film's σ against the sum of its parts' (the PIF alone and the
/// surface force alone, each at the base case). An answer, not a pass or fail: the question is
/// whether PISMF tunes σ on top of PIF additively, and the settled arrangement of each film
/// may differ, so either outcome is a finding; `checks.additivity_relative` says what counts
/// as adding up.
pub fn additivity(exp: &FilmExperiment, base: &FilmRun, parts: &[FilmRun]) -> Vec<Check> {
    let what = "sigma adds up: all forces against the PIF alone plus the surface force alone";
    let failed = std::iter::once(base)
        .chain(parts)
        .find_map(|r| r.failure.as_ref().map(|f| (r.part, f)));
    if let Some((part, f)) = failed {
        return vec![Check::stopped(format!("{what} ({} film)", part.name()), f)];
    }
    let sigma = |p: FilmPart| parts.iter().find(|r| r.part == p).map(|r| r.sigma);
    let (Some(a), Some(b)) = (
        sigma(FilmPart::PifAlone),
        sigma(FilmPart::SurfaceForceAlone),
    ) else {
        return Vec::new();
    };
    let tol = exp.checks.additivity_relative;
    let error = base.sigma / (a + b) - 1.0;
    let adds = error.abs() <= tol;
    let disp = |p: FilmPart| {
        std::iter::once(base)
            .chain(parts)
            .find(|r| r.part == p)
            .map_or(f64::NAN, |r| r.lattice_displacement_rms)
    };
    vec![Check {
        reference: Some(a + b),
        error: Some(error),
        tolerance: Some(tol),
        ..Check::judged(
            what,
            Some(base.sigma),
            Verdict::Answer,
            format!(
                "{}: sigma {:.4e} against {a:.4e} (PIF alone) + {b:.4e} (surface force alone); in the film with both, the PIF's part is {:.4e} and the surface force's {:.4e}; RMS displacement from the lattice {:.3}, {:.3}, {:.3} L0 (all, PIF alone, surface force alone)",
                if adds { "adds up within the tolerance" } else { "does not add up" },
                base.sigma,
                base.sigma_pif,
                base.sigma - base.sigma_pif - base.sigma_kinetic,
                disp(FilmPart::All),
                disp(FilmPart::PifAlone),
                disp(FilmPart::SurfaceForceAlone),
            ),
        )
    }]
}
