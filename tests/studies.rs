//! Study files (convergence ladders, tuning) and Taylor–Green files: a bad one is
//! refused before anything runs, naming the field; a good one builds every run it names.

mod common;

use common::study_files::{field_of, write, TG};
use rheo::config::study::load_convergence;
use rheo::experiment::Experiment;

fn convergence(body: &str) -> Result<(), (String, String)> {
    let (_d, f) = write(body);
    load_convergence(&f).map(|_| ()).map_err(field_of)
}

#[test]
fn a_good_ladder_builds_every_run() {
    let (_d, f) = write(&format!(
        r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52],
             "series": [{{ "label": "a" }}, {{ "label": "b", "patch": {{ "solver": {{ "ppe_tolerance": 1e-4 }} }} }}] }}"#
    ));
    let (_, runs) = load_convergence(&f).unwrap();
    assert_eq!(runs.len(), 2);
    match (&runs[1][3], &runs[0][0]) {
        (Experiment::TaylorGreen(b), Experiment::TaylorGreen(a)) => {
            assert_eq!(b.particles, 52);
            assert_eq!(b.solver.ppe_tolerance, 1e-4);
            assert_eq!(a.particles, 16);
            assert_eq!(a.solver.ppe_tolerance, 1e-8);
        }
        _ => panic!("wrong protocol"),
    }
}

#[test]
fn a_series_runs_its_own_ladder_and_a_time_ladder_divides_the_fixed_step() {
    let (_d, f) = write(&format!(
        r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52],
             "series": [{{ "label": "a" }}, {{ "label": "b", "resolutions": [18, 26, 38, 54, 76] }}] }}"#
    ));
    let (_, runs) = load_convergence(&f).unwrap();
    assert_eq!((runs[0].len(), runs[1].len()), (4, 5));
    match (&runs[1][4], &runs[0][3]) {
        (Experiment::TaylorGreen(b), Experiment::TaylorGreen(a)) => {
            assert_eq!((b.particles, a.particles), (76, 52));
        }
        _ => panic!("wrong protocol"),
    }
    let (_d, f) = write(&format!(
        r#"{{ "name": "c", {TG}, "refine": "time", "resolutions": [1, 2, 4, 8],
             "patch": {{ "solver": {{ "dt": 0.001 }} }},
             "series": [{{ "label": "a" }}, {{ "label": "b", "patch": {{ "solver": {{ "dt": 0.008 }} }} }}] }}"#
    ));
    let (_, runs) = load_convergence(&f).unwrap();
    let steps = |row: &[Experiment]| -> Vec<(usize, f64)> {
        row.iter()
            .map(|e| match e {
                Experiment::TaylorGreen(t) => (t.particles, t.solver.dt.unwrap()),
                _ => panic!("wrong protocol"),
            })
            .collect()
    };
    assert_eq!(
        steps(&runs[0]),
        vec![(100, 0.001), (100, 0.0005), (100, 0.00025), (100, 0.000125)]
    );
    // A series that sets its own step is refined from that step, not the study's.
    assert_eq!(
        steps(&runs[1]),
        vec![(100, 0.008), (100, 0.004), (100, 0.002), (100, 0.001)]
    );
}

#[test]
fn bad_ladders_are_refused_with_the_field() {
    let cases = [
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "series": [{{ "label": "a", "resolutions": [16, 24, 36] }}] }}"#
            ),
            "series[0].resolutions",
            "at least 4",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "series": [{{ "label": "a" }}, {{ "label": "b", "resolutions": [16, 24, 60, 80] }}] }}"#
            ),
            "series[1].resolutions[2]",
            "1.3–2×",
        ),
        (
            format!(r#"{{ "name": "c", {TG}, "refine": "time", "resolutions": [1, 2, 4, 8] }}"#),
            "refine",
            "solver.dt",
        ),
        (
            format!(r#"{{ "name": "c", {TG}, "refine": "both", "resolutions": [1, 2, 4, 8] }}"#),
            "refine",
            "unknown variant",
        ),
        (
            format!(r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36] }}"#),
            "resolutions",
            "at least 4",
        ),
        (
            format!(r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 100] }}"#),
            "resolutions[3]",
            "1.3–2×",
        ),
        (
            format!(r#"{{ "name": "c", {TG}, "resolutions": [16, 18, 36, 52] }}"#),
            "resolutions[1]",
            "1.3–2×",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "metric": "sigma", "resolutions": [16, 24, 36, 52] }}"#
            ),
            "metric",
            "not measured",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "refine": "time", "patch": {{ "solver": {{ "dt": 0.004 }} }}, "metric": "l1_velocity_dt_halving", "resolutions": [1, 2, 4, 8] }}"#
            ),
            "metric",
            "step_halving",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "series": [{{ "label": "a" }}, {{ "label": "a" }}] }}"#
            ),
            "series[1].label",
            "twice",
        ),
        (
            format!(r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "colour": 1 }}"#),
            "colour",
            "unknown field",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "patch": {{ "reynolds": -5 }} }}"#
            ),
            "reynolds",
            "negative",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "patch": {{ "solver": {{ "tolerance": 1 }} }} }}"#
            ),
            "solver",
            "unknown field",
        ),
        (
            format!(r#"{{ "name": "c", {TG}, "resolutions": [2, 3, 5, 8] }}"#),
            "particles",
            "at least 8",
        ),
        (
            format!(
                r#"{{ "name": "c", "case": "saos", "experiment": "{}", "resolutions": [16, 24, 36, 52],
             "patch": {{ "fluid": {{ "pif": {{ "strength": 0.001, "range": 0.05, "ratio": 3 }} }} }} }}"#,
                common::bundled("saos.json")
            ),
            "experiment",
            "Newtonian",
        ),
        (
            format!(
                r#"{{ "name": "c", "case": "static_droplet", "experiment": "{}", "resolutions": [10, 14, 20, 28],
             "patch": {{ "surface_tension": {{ "model": "none" }} }} }}"#,
                common::bundled("droplet_static.json")
            ),
            "experiment",
            "prescribed sigma",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "series": [{{ "label": "a", "expect": {{ "outcome": "order", "min": 2, "max": 1, "reason": "r" }} }}] }}"#
            ),
            "series[0].expect",
            "min ≤ max",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "series": [{{ "label": "a", "patch": [1] }}] }}"#
            ),
            "series[0].patch",
            "a merge patch is a JSON object",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "series": [{{ "label": "a", "expect": {{ "outcome": "diverges" }} }}] }}"#
            ),
            "series[0].expect",
            "unknown variant",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "series": [{{ "label": "a", "expect": {{ "outcome": "plateau", "within": 1.5, "reason": "r" }} }}] }}"#
            ),
            "series[0].expect.within",
            "(0, 1)",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "series": [{{ "label": "a" }}, {{ "label": "b", "agrees_with": {{ "series": "a", "within": 0, "reason": "r" }} }}] }}"#
            ),
            "series[1].agrees_with.within",
            "(0, 1)",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "series": [{{ "label": "a" }}, {{ "label": "b", "agrees_with": {{ "series": "c", "within": 0.2, "reason": "r" }} }}] }}"#
            ),
            "series[1].agrees_with.series",
            "not another series",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "series": [{{ "label": "a", "agrees_with": {{ "series": "a", "within": 0.2, "reason": "r" }} }}] }}"#
            ),
            "series[0].agrees_with.series",
            "not another series",
        ),
        (
            format!(
                r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52], "series": [{{ "label": "a" }}, {{ "label": "b", "resolutions": [54, 72, 96, 128], "agrees_with": {{ "series": "a", "within": 0.2, "reason": "r" }} }}] }}"#
            ),
            "series[1].agrees_with.series",
            "range 16…52",
        ),
    ];
    for (text, field, reason) in cases {
        let (f, r) = convergence(&text).expect_err(&text);
        assert!(
            f.contains(field) && r.contains(reason),
            "{text}\n→ field `{f}`: {r}"
        );
    }
}

#[test]
fn a_byte_order_mark_before_the_json_is_not_an_error() {
    let text = format!(r#"{{ "name": "c", {TG}, "resolutions": [16, 24, 36, 52] }}"#);
    assert_eq!(convergence(&format!("\u{feff}{text}")), Ok(()));
}

#[test]
fn bad_taylor_green_files_are_refused_with_the_field() {
    let cases = [
        (
            r#"{ "name": "t", "reynolds": 0, "particles": 32, "t_end": 0.1 }"#,
            "reynolds",
        ),
        (
            r#"{ "name": "t", "reynolds": 100, "particles": 32, "t_end": -0.1 }"#,
            "t_end",
        ),
        (
            r#"{ "name": "t", "reynolds": 100, "particles": 32, "t_end": 0.1, "kernel": { "h_over_dx": 5 } }"#,
            "kernel.h_over_dx",
        ),
        (
            r#"{ "name": "t", "reynolds": 100, "particles": 9, "t_end": 0.1, "kernel": { "h_over_dx": 2.5 } }"#,
            "particles",
        ),
        (
            r#"{ "name": "t", "reynolds": 100, "particles": 32, "t_end": 0.1, "viscosity": 1 }"#,
            "viscosity",
        ),
        (
            r#"{ "name": "t", "reynolds": 100, "particles": 32, "t_end": 0.1, "lattice_offset": 1 }"#,
            "lattice_offset",
        ),
        (
            r#"{ "name": "t", "reynolds": 100, "particles": 32, "t_end": 0.1, "lattice_offset": -0.25 }"#,
            "lattice_offset",
        ),
        // At Re 100 the vortex is 10⁻¹² of its start by t = 35.0; at Re 10⁻⁴⁰ at once.
        (
            r#"{ "name": "t", "reynolds": 100, "particles": 32, "t_end": 36 }"#,
            "t_end",
        ),
        (
            r#"{ "name": "t", "reynolds": 1e-40, "particles": 32, "t_end": 0.1 }"#,
            "t_end",
        ),
        (
            r#"{ "name": "t", "reynolds": 100, "particles": 32, "t_end": 0.1, "solver": { "dt": 1e-300 } }"#,
            "solver.dt",
        ),
    ];
    for (text, field) in cases {
        let (_d, f) = write(text);
        let (got, reason) = field_of(
            rheo::experiment::Protocol::TaylorGreen
                .load(&f)
                .expect_err(text),
        );
        assert_eq!(got, field, "{text}: {reason}");
    }
}

#[test]
fn bad_tuning_files_are_refused_with_the_field() {
    let cases = [
        (
            r#"{ "name": "t", "map": "no/such/folder", "target": { "mu_eff": 0.1, "sigma": 0.3 } }"#,
            "map",
        ),
        (
            r#"{ "name": "t", "map": ".", "target": { "mu_eff": -0.1, "sigma": 0.3 } }"#,
            "target.mu_eff",
        ),
        (
            r#"{ "name": "t", "map": ".", "target": { "mu_eff": 0.1, "sigma": 0 } }"#,
            "target.sigma",
        ),
        (
            r#"{ "name": "t", "map": ".", "target": { "mu_eff": 0.1, "sigma": 0.3 }, "tolerance": 2 }"#,
            "tolerance",
        ),
        (
            r#"{ "name": "t", "map": ".", "target": { "mu_eff": 0.1, "sigma": 0.3 }, "refine_runs": 0 }"#,
            "refine_runs",
        ),
        (
            r#"{ "name": "t", "map": ".", "target": { "mu_eff": 0.1, "sigma": 0.3, "g": 1 } }"#,
            "target.g",
        ),
        (
            r#"{ "name": "t", "map": ".", "target": { "mu_eff": 0.1, "modulus": 1, "sigma": 0.3 } }"#,
            "target",
        ),
        (
            r#"{ "name": "t", "map": ".", "target": { "sigma": 0.3 } }"#,
            "target",
        ),
        (
            r#"{ "name": "t", "map": ".", "target": { "modulus": -1, "sigma": 0.3 } }"#,
            "target.modulus",
        ),
        (
            r#"{ "name": "t", "map": ".", "target": { "relaxation_time": 0, "sigma": 0.3 } }"#,
            "target.relaxation_time",
        ),
        // No map folder at all, in the file or by `--map`.
        (
            r#"{ "name": "t", "target": { "mu_eff": 0.1, "sigma": 0.3 } }"#,
            "map",
        ),
    ];
    for (text, field) in cases {
        let (_d, f) = write(text);
        let (got, reason) = field_of(rheo::config::tune::load_tune(&f, None).expect_err(text));
        assert_eq!(got, field, "{text}: {reason}");
    }
    // `--map` stands in for the file's `map`: it had been refused as "missing field `map`"
    // although the flag named the folder (here one without a map, refused for that).
    let (_d, f) = write(r#"{ "name": "t", "target": { "mu_eff": 0.1, "sigma": 0.3 } }"#);
    let elsewhere = tempfile::tempdir().unwrap();
    let (got, reason) = field_of(
        rheo::config::tune::load_tune(&f, Some(elsewhere.path())).expect_err("no map.json"),
    );
    assert!(
        got == "map" && reason.contains("no map.json"),
        "{got}: {reason}"
    );
}

/// Paths inside a study file mean the study file's folder, not the current directory: a study
/// and its experiment in one folder load from anywhere.
#[test]
fn a_study_resolves_its_experiment_against_its_own_folder() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("vortex.json"),
        r#"{ "name": "v", "reynolds": 100, "particles": 16, "t_end": 0.01 }"#,
    )
    .unwrap();
    let study = dir.path().join("study.json");
    std::fs::write(
        &study,
        r#"{ "name": "c", "case": "taylor_green", "experiment": "vortex.json", "resolutions": [16, 24, 36, 52] }"#,
    )
    .unwrap();
    // The current directory of the test process is the package root, not `dir`.
    let (_, runs) = load_convergence(&study).unwrap();
    assert_eq!(runs[0].len(), 4);
    // From yet another folder, through the binary, a stability study finds its file too.
    let cases = dir.path().join("cases.json");
    std::fs::write(
        &cases,
        r#"{ "name": "s", "cases": [ { "name": "a", "case": "taylor_green", "experiment": "vortex.json", "duration": 0.002 } ] }"#,
    )
    .unwrap();
    let elsewhere = tempfile::tempdir().unwrap();
    let out = elsewhere.path().join("out");
    let o = common::rheo_in(
        Some(elsewhere.path()),
        &[
            "stability",
            cases.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // A resume after the experiment file changed is refused: the kept case ran the old vortex.
    let vortex = dir.path().join("vortex.json");
    let text = std::fs::read_to_string(&vortex).unwrap();
    std::fs::write(
        &vortex,
        text.replace("\"reynolds\": 100", "\"reynolds\": 10"),
    )
    .unwrap();
    let resume = |expected: i32| {
        let o = common::rheo(&[
            "stability",
            cases.to_str().unwrap(),
            "--quiet",
            "--resume",
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(expected), "{err}");
        err
    };
    assert!(resume(2).contains("different experiment"));
    std::fs::write(&vortex, &text).unwrap();
    resume(0);
    // The note of the one case in `body`, which must fail the study (exit 1).
    let failed_note = |body: &str, folder: &str| {
        std::fs::write(&cases, body).unwrap();
        let out = elsewhere.path().join(folder);
        let o = common::rheo(&[
            "stability",
            cases.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1));
        let s = common::summary(&out);
        assert_eq!(s.checks.len(), 1);
        assert_eq!(s.checks[0].verdict, rheo::results::Verdict::Fail);
        s.checks[0].note.clone().unwrap_or_default()
    };
    // A multiple of a limit the scene does not have (the vortex has no body force) runs
    // nothing, and that is the file's fault, not a case that "stopped with a diagnostic".
    let note = failed_note(
        r#"{ "name": "s", "cases": [ { "name": "a", "case": "taylor_green", "experiment": "vortex.json", "duration": 0.002, "dt": { "limit": "body", "factor": 2 } } ] }"#,
        "out-body",
    );
    assert!(note.contains("did not run"), "{note}");
    // A duration its steps cannot reach (a film settling for 10⁴⁰) is not a run either: it
    // had stepped for ever.
    std::fs::write(
        dir.path().join("film.json"),
        r#"{ "name": "f", "dimension": 2, "fluid": { "density": 1.0, "viscosity": 0.05,
  "pif": { "strength": 0.03, "range": 0.06, "ratio": 3 } },
  "film": { "spacing": 0.03125, "thickness": [0.5], "width": [0.25] } }"#,
    )
    .unwrap();
    let note = failed_note(
        r#"{ "name": "s", "cases": [ { "name": "a", "case": "film", "experiment": "film.json", "duration": 1e40, "expect": "stops" } ] }"#,
        "out-far",
    );
    assert!(
        note.contains("did not run") && note.contains("at most 1e9"),
        "{note}"
    );
}
