//! Stability study files: a bad case is refused before anything runs, naming the field, and a
//! case steps at its experiment's fixed step.

mod common;

use common::study_files::{field_of, write, TG};
use rheo::config::study::load_stability;

fn stability(cases: &str) -> Result<(), (String, String)> {
    let (_d, f) = write(&format!(r#"{{ "name": "s", "cases": {cases} }}"#));
    load_stability(&f).map(|_| ()).map_err(field_of)
}

#[test]
fn bad_stability_cases_are_refused_with_the_field() {
    let one = |extra: &str| format!(r#"[{{ "name": "a", {TG}, "duration": 0.1 {extra} }}]"#);
    let cases = [
        ("[]".to_string(), "cases", "at least one"),
        (
            one(r#", "dt": { "limit": "cfl", "factor": 0 }"#),
            "cases[0].dt.factor",
            "≥ 10⁻⁴",
        ),
        // Not a test of a limit: 10³⁰⁰ times its steps (it had stopped at step 0 as 'not
        // positive definite' and passed).
        (
            one(r#", "dt": { "limit": "cfl", "factor": 1e-300 }"#),
            "cases[0].dt.factor",
            "1e-300",
        ),
        // The bundled vortex (Re 100) is 10⁻¹² of its start at t = 35.0, as its own t_end.
        (
            format!(r#"[{{ "name": "a", {TG}, "duration": 36 }}]"#),
            "cases[0].duration",
            "decayed to 10⁻¹²",
        ),
        (
            format!(r#"[{{ "name": "a", {TG}, "duration": 1e300 }}]"#),
            "cases[0].duration",
            "10⁵⁰",
        ),
        (
            one(r#", "dt": { "limit": "sound", "factor": 2 }"#),
            "cases[0].dt.limit",
            "unknown variant",
        ),
        (
            one(r#", "patch": { "particles": 4 }"#),
            "particles",
            "at least 8",
        ),
        // Two steps for one case: the experiment's fixed one and a multiple of a limit.
        (
            one(
                r#", "patch": { "solver": { "dt": 0.001 } }, "dt": { "limit": "cfl", "factor": 2 }"#,
            ),
            "cases[0].dt",
            "fixes its step",
        ),
    ];
    for (text, field, reason) in cases {
        let (f, r) = stability(&text).expect_err(&text);
        assert!(
            f.contains(field) && r.contains(reason),
            "{text}\n→ field `{f}`: {r}"
        );
    }
    let twice = format!(
        r#"[{{ "name": "a", {TG}, "duration": 0.1 }}, {{ "name": "a", {TG}, "duration": 0.1 }}]"#
    );
    assert_eq!(stability(&twice).unwrap_err().0, "cases[1].name");
    let zero = format!(r#"[{{ "name": "a", {TG}, "duration": -1 }}]"#);
    assert_eq!(stability(&zero).unwrap_err().0, "cases[0].duration");
}

#[test]
fn a_stability_case_steps_at_its_experiments_fixed_step() {
    // `solver.dt` had been ignored: a step 60 times the CFL limit ran adaptively and was
    // reported stable, while `rheo taylor-green` on the same file stops at its first step.
    let dir = tempfile::tempdir().unwrap();
    let cases = dir.path().join("cases.json");
    std::fs::write(
        &cases,
        format!(
            r#"{{ "name": "s", "cases": [
                {{ "name": "fine", {TG}, "patch": {{ "particles": 16, "solver": {{ "dt": 0.002 }} }}, "duration": 0.02, "expect": "stable" }},
                {{ "name": "coarse", {TG}, "patch": {{ "particles": 16, "solver": {{ "dt": 0.2 }} }}, "duration": 0.6, "expect": "stops" }}
            ] }}"#
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = common::rheo(&[
        "stability",
        cases.to_str().unwrap(),
        "--quiet",
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let csv = std::fs::read_to_string(out.join("stability.csv")).unwrap();
    let row = |name: &str| {
        csv.lines()
            .find(|l| l.starts_with(&format!("{name},")))
            .unwrap_or_else(|| panic!("no row {name} in\n{csv}"))
            .to_string()
    };
    // 0.02 / 0.002 = 10 steps of exactly the fixed step, labelled as such.
    let fine = row("fine");
    assert!(
        fine.contains("fixed 0.002") && fine.contains(",stable,10,"),
        "{fine}"
    );
    let coarse = row("coarse");
    assert!(
        coarse.contains("fixed 0.2") && coarse.contains(",stopped,"),
        "{coarse}"
    );
}
