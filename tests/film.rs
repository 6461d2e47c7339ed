//! The planar film: σ of a PIF fluid from the pressure-tensor anisotropy, against sums of the
//! same bonds computed independently (a brute-force Python sum over a 12-row film, recorded
//! here), on the bundled file and on films in other units and in 3D; and its refusals.

mod common;

use rheo::config::film::FilmPart;
use rheo::experiment::{Experiment, Outcome, Protocol};
use rheo::protocols::RunContext;
use rheo::results::check::Verdict;

/// `rheo <command>` on the file `text` (written into `dir`) exits 2 naming `field` and `reason`,
/// and makes no output folder.
fn assert_refused(command: &str, dir: &std::path::Path, text: &str, field: &str, reason: &str) {
    let file = dir.join("refused.json");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("refused");
    let o = common::run(command, &file, &out, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{field}: {err}");
    assert!(
        err.contains(field) && err.contains(reason),
        "{field}: {err}"
    );
    assert!(!out.exists());
}

/// Run a film experiment given as JSON text.
fn run_film(text: &str) -> Outcome {
    let exp = common::experiment(Protocol::Film, text);
    assert!(matches!(exp, Experiment::Film(_)));
    exp.run(&RunContext::default())
}

/// The runs of a film outcome.
fn runs(o: &Outcome) -> &[rheo::protocols::film::FilmRun] {
    match o {
        Outcome::Film { runs, .. } => runs,
        _ => unreachable!(),
    }
}

/// A film on its lattice: its σ is the lattice's surface stress. Independent sum (Python,
/// every ordered pair of a 12-row film of the law S 0.03, x2 0.06, φ 3 at L0 1/32):
/// 0.012128906; and its cleaving energy 0.019164648 (the row-cut sum of
/// shared/reference/pif_sigma.py's construction): the film's mechanical σ is 37% below its
/// surface energy, because it is a lattice, not a liquid.
#[test]
fn bundled_film_has_the_surface_stress_of_its_lattice() {
    let text = std::fs::read_to_string(common::bundled("film.json")).unwrap();
    let o = run_film(&text);
    for c in o.checks() {
        println!("{:?} {} error {:?}", c.verdict, c.check, c.error);
    }
    assert!(o.checks().iter().all(|c| c.verdict.is_ok()));
    for r in runs(&o) {
        assert!(r.failure.is_none(), "{:?}", r.failure);
        assert!((r.sigma / 0.012128906 - 1.0).abs() < 1e-6, "σ {}", r.sigma);
        let cleave = r.cleaving_sigma.unwrap();
        assert!((cleave / 0.019164648 - 1.0).abs() < 1e-6, "cleave {cleave}");
        // Mechanical equilibrium: P_N ≈ 0 where the pair pressure is −2.07.
        assert!(r.normal_stress_bulk.abs() < 1e-6 * r.pair_pressure_bulk.abs());
        assert!(r.pair_pressure_bulk < -2.0);
    }
    // The profile integrates to 2σ (its bins hold every particle).
    let r = &runs(&o)[0];
    let integral: f64 =
        r.profile.iter().map(|b| b.pn_minus_pt).sum::<f64>() * (r.profile[1].y - r.profile[0].y);
    assert!(
        (integral / (2.0 * r.sigma) - 1.0).abs() < 1e-9,
        "{integral}"
    );
}

/// Other units: ρ 1000, μ 5, L0 0.01, S 0.5, x2 = 1.8 L0, φ 2. Independent sum (Python, as
/// above): 0.23852479. (A law reaching the 2 L0 shell, x2 = 2.5 L0, restructures the film:
/// 0.13 L0 RMS off its lattice and P_N at −27% of the pair pressure after 0.5 time units.)
#[test]
fn film_in_other_units() {
    let o = run_film(
        r#"{"name": "t", "dimension": 2,
            "fluid": {"density": 1000.0, "viscosity": 5.0,
                      "pif": {"strength": 0.5, "range": 0.018, "ratio": 2}},
            "film": {"spacing": 0.01, "thickness": [0.12, 0.16], "width": [0.06, 0.08]},
            "settle": {"duration": 0.5, "samples": 16}}"#,
    );
    assert!(
        o.checks().iter().all(|c| c.verdict.is_ok()),
        "{:?}",
        o.checks()
    );
    for r in runs(&o) {
        assert!((r.sigma / 0.23852479 - 1.0).abs() < 1e-6, "σ {}", r.sigma);
    }
}

/// 3D: the tangential pressure is the mean over x and z. Independent sum (Python, as above,
/// with r_t² the mean over the two tangential axes) for S 0.005, x2 0.12 = 1.92 L0, φ 3 at
/// L0 1/16: 0.086424536. (With x2 = 2.88 L0 and S 0.02 the film ran away by t = 0.14.)
#[test]
fn film_in_three_dimensions() {
    let o = run_film(
        r#"{"name": "t", "dimension": 3,
            "fluid": {"density": 1.0, "viscosity": 0.1,
                      "pif": {"strength": 0.005, "range": 0.12, "ratio": 3}},
            "film": {"spacing": 0.0625, "thickness": [0.75], "width": [0.375]},
            "settle": {"duration": 0.2, "samples": 8}}"#,
    );
    assert!(
        o.checks().iter().all(|c| c.verdict.is_ok()),
        "{:?}",
        o.checks()
    );
    let r = &runs(&o)[0];
    assert!((r.sigma / 0.086424536 - 1.0).abs() < 1e-6, "σ {}", r.sigma);
}

/// A film started off its lattice is no longer judged by the lattice: its σ is set by the
/// arrangement it settles in, and the liquid references (cleaving, continuum) judge it.
#[test]
fn a_disordered_film_is_judged_as_a_liquid() {
    let o = run_film(
        r#"{"name": "t", "dimension": 2,
            "fluid": {"density": 1.0, "viscosity": 0.05,
                      "pif": {"strength": 0.03, "range": 0.06, "ratio": 3}},
            "film": {"spacing": 0.03125, "thickness": [0.5], "width": [0.25],
                     "disorder": 0.1},
            "settle": {"duration": 1.0}}"#,
    );
    let r = &runs(&o)[0];
    assert!(r.failure.is_none(), "{:?}", r.failure);
    assert!(r.lattice_displacement_rms > 1e-3);
    let verdict = |what: &str| {
        o.checks()
            .iter()
            .find(|c| c.check.contains(what))
            .unwrap()
            .verdict
    };
    assert_eq!(verdict("square lattice"), Verdict::NoReference);
    assert_ne!(verdict("cleaving"), Verdict::NoReference);
    assert_ne!(verdict("continuum"), Verdict::NoReference);
}

/// Each refusal names its field, exits 2 and makes no folder.
#[test]
fn bad_films_are_refused_by_name() {
    let good = r#"{"name": "t", "dimension": 2,
        "fluid": {"density": 1.0, "viscosity": 0.05,
                  "pif": {"strength": 0.03, "range": 0.06, "ratio": 3}},
        "film": {"spacing": 0.03125, "thickness": [0.5], "width": [0.25]}"#;
    let cases = [
        (
            r#""thickness": [0.3]"#,
            "film.thickness[0]",
            "thinner than 4 kernel supports",
        ),
        (
            r#""width": [0.15625]"#,
            "film.width[0]",
            "narrower than 2 kernel supports",
        ),
        (
            r#""width": [0.26]"#,
            "film.width[0]",
            "whole number of spacings",
        ),
        // 0.51 rounds to the same 16 rows as 0.5: one film run twice.
        (
            r#""thickness": [0.5, 0.51]"#,
            "film.thickness[1]",
            "repeats film.thickness[0]",
        ),
        (
            r#""width": [0.25, 0.2500001]"#,
            "film.width[1]",
            "repeats film.width[0]",
        ),
        (r#""disorder": 0.5"#, "film.disorder", "[0, 0.3]"),
        (r#""vacuum": 0.05"#, "film.vacuum", "kernel support"),
        (r#""vacuum": 1e15"#, "film.vacuum", "10⁹ film spacings"),
    ];
    let dir = tempfile::tempdir().unwrap();
    let check = |text: String, field: &str, reason: &str| {
        assert_refused("film", dir.path(), &text, field, reason)
    };
    for (patch, field, reason) in cases {
        let key = patch.split(':').next().unwrap();
        let text = if good.contains(key) {
            let start = good.find(key).unwrap();
            let end = start + good[start..].find(']').unwrap() + 1;
            format!("{}{}{}}}", &good[..start], patch, &good[end..])
        } else {
            good.replacen(
                "\"width\": [0.25]",
                &format!("\"width\": [0.25], {patch}"),
                1,
            ) + "}"
        };
        check(text, field, reason);
    }
    check(
        good.replace(
            r#""pif": {"strength": 0.03, "range": 0.06, "ratio": 3}"#,
            r#""polymer": null"#,
        ) + "}",
        "fluid.pif",
        "has none",
    );
    check(
        format!(r#"{good}, "surface_tension": {{"model": "csf", "sigma": 1.0}}}}"#),
        "surface_tension.model",
        "flat surface",
    );
    for model in ["pismf", "pismf_energy"] {
        check(
            format!(r#"{good}, "surface_tension": {{"model": "{model}", "gamma": -1.0}}}}"#),
            "surface_tension.gamma",
            "≥ 0",
        );
    }
    // Pair forces of zero size make σ = 0 by construction, which no relative check can judge.
    let no_pif =
        |strength: &str| good.replace(r#""strength": 0.03"#, &format!(r#""strength": {strength}"#));
    check(no_pif("0") + "}", "fluid.pif.strength", "is 0");
    // Beside a surface force as well: its "PIF alone" part would have no forces at all.
    check(
        no_pif("0") + r#", "surface_tension": {"model": "pismf", "gamma": 1.0}}"#,
        "fluid.pif.strength",
        "is 0",
    );
    check(no_pif("-0.03") + "}", "fluid.pif.strength", "≥ 0");
    check(
        good.replace(
            r#""pif": {"strength": 0.03, "range": 0.06, "ratio": 3}"#,
            r#""polymer": null"#,
        ) + r#", "surface_tension": {"model": "pismf", "gamma": 0}}"#,
        "surface_tension.gamma",
        "is 0",
    );
}

/// A static-drop file with `"film": {}` runs a film of its own fluid beside the drops: the
/// default film (4 supports thick, 2 wide, on the drop's spacing) has the same lattice surface
/// stress as the bundled film (independent sum above: 0.012128906), is in the summary and the
/// tables, and the drops' 1/R fit is shown beside it, not judged.
#[test]
fn a_static_drop_reports_the_film_sigma_of_its_pair_forces() {
    let text = r#"{"name": "d", "dimension": 2,
        "fluid": {"density": 1.0, "viscosity": 0.1,
                  "pif": {"strength": 0.03, "range": 0.06, "ratio": 3}},
        "surface_tension": {"model": "none"},
        "droplet": {"radius": 0.25, "spacing": 0.03125, "box": 1.2, "radii": [0.2, 0.3]},
        "equilibrium": {"duration": 0.1},
        "kernel": {"h_over_dx": 1.5},
        "film": {"settle": {"duration": 0.3, "samples": 8}}}"#;
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("d.json");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out");
    let o = common::run("droplet", &file, &out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = common::summary(&out);
    let rheo::results::summary::Details::StaticDroplet {
        film_sigma: Some(sigma),
        ..
    } = s.details
    else {
        panic!("no film σ in {:?}", s.details)
    };
    assert!((sigma / 0.012128906 - 1.0).abs() < 1e-6, "film σ {sigma}");
    let find = |name: &str| s.checks.iter().find(|c| c.check.contains(name)).unwrap();
    assert_eq!(
        find("film: sigma against the exact surface stress").verdict,
        Verdict::Pass
    );
    let beside = find("sigma from the 1/R fit against the film's sigma");
    assert_eq!(beside.verdict, Verdict::NoReference);
    assert_eq!(beside.reference, Some(sigma));
    let csv = std::fs::read_to_string(out.join("film.csv")).unwrap();
    let rows = common::columns(&csv, &["thickness", "width", "sigma"]);
    assert_eq!(rows[0][0], 0.375, "4 supports of 2h = 0.09375");
    assert_eq!(rows[0][1], 0.1875, "2 supports");
    // Refusals name the drop file's field, exit 2, make no folder.
    let cases = [
        (
            text.replace(
                r#""pif": {"strength": 0.03, "range": 0.06, "ratio": 3}"#,
                r#""polymer": null"#,
            ),
            "film",
            "needs pair forces",
        ),
        (
            text.replace(r#""film": {"#, r#""film": {"thickness": 0.25, "#),
            "film.thickness",
            "thinner than 4 kernel supports",
        ),
        (
            text.replace(r#""film": {"#, r#""film": {"width": 0.2, "#),
            "film.width",
            "whole number of spacings",
        ),
        (
            text.replace(r#""samples": 8"#, r#""samples": 4"#),
            "film.settle.samples",
            "at least 8",
        ),
        (
            text.replace(r#""film": {"#, r#""film": {"depth": 1, "#),
            "film",
            "unknown field",
        ),
    ];
    for (bad, field, reason) in cases {
        assert_refused("droplet", dir.path(), &bad, field, reason);
    }
}

/// PIF and PISMF together: the film also runs each alone at the base case. The PIF-alone part
/// is the bundled PIF film, so its σ is the lattice's exact surface stress (independent sum:
/// 0.012128906); the additivity row is an answer (whether σ adds up), its reference the sum of
/// the two parts' σ as written in film.csv.
#[test]
fn pif_and_pismf_films_measure_whether_sigma_adds_up() {
    let text = std::fs::read_to_string(common::bundled("film_pif_pismf.json")).unwrap();
    let o = run_film(&text);
    let Outcome::Film { runs, parts, .. } = &o else {
        unreachable!()
    };
    assert_eq!(runs.len(), 3);
    assert!(runs.iter().chain(parts).all(|r| r.failure.is_none()));
    let part = |p: FilmPart| parts.iter().find(|r| r.part == p).unwrap();
    let pif = part(FilmPart::PifAlone);
    assert!(
        (pif.sigma / 0.012128906 - 1.0).abs() < 1e-6,
        "σ_PIF {}",
        pif.sigma
    );
    let pismf = part(FilmPart::SurfaceForceAlone);
    assert!(
        pismf.sigma > 0.0 && pismf.cleaving_sigma.is_none(),
        "no PIF: no cleave"
    );
    let add = o
        .checks()
        .iter()
        .find(|c| c.check.starts_with("sigma adds up"))
        .unwrap();
    assert_eq!(add.verdict, Verdict::Answer);
    let sum = pif.sigma + pismf.sigma;
    assert!((add.reference.unwrap() / sum - 1.0).abs() < 1e-12);
    assert!((add.error.unwrap() - (runs[0].sigma / sum - 1.0)).abs() < 1e-12);
    // Every other check of the film holds: independence of H and L_x, mechanical equilibrium.
    assert!(o.checks().iter().all(|c| c.verdict.is_ok()));
}
