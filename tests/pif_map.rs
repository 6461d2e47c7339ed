//! PIF maps: a sharded map merged back equals the unsharded map, an interrupted map resumes,
//! a point that blows up is a failed row while the map goes on (and, declared expected, does
//! not fail the map), bad maps are refused, and tuning reaches an interior target.

mod common;

use rheo::output::map::read_points;
use rheo::studies::map::MapRow;
use std::path::Path;

fn map_text() -> String {
    format!(
        r#"{{
  "name": "tiny-map",
  "pif": {{ "strength": 0.01, "range": 0.12, "ratio": 3 }},
  "grid": [
    {{ "param": "strength", "values": [0.001, 0.01, 50.0] }},
    {{ "param": "ratio", "values": [1, 2, 4] }}
  ],
  "measure": {{
    "saos": {{
      "experiment": "{}",
      "patch": {{ "box": {{ "particles": [16, 16] }}, "kernel": {{ "h_over_dx": 1.5 }},
                 "saos": {{ "omega": [10], "periods": 2, "transient_periods": 1, "max_transient_periods": 3 }} }}
    }},
    "static_droplet": {{
      "experiment": "{}",
      "patch": {{ "surface_tension": {{ "model": "none" }}, "droplet": {{ "radius": 0.3, "spacing": 0.05, "radii": null }},
                 "equilibrium": {{ "duration": 0.05 }} }}
    }},
    "film": {{
      "experiment": "{}",
      "patch": {{ "film": {{ "spacing": 0.05, "thickness": [0.6], "width": [0.3] }},
                 "settle": {{ "duration": 0.05, "samples": 8 }} }}
    }}
  }},
  "expect_failures": [ {{ "strength": 50.0, "reason": "S = 50 is far past any stable pair force" }} ],
  "threads": 1
}}"#,
        common::bundled("saos.json"),
        common::bundled("droplet_static.json"),
        common::bundled("film.json")
    )
}

/// Columns that hold wall times differ between any two runs; everything else must not.
fn without_timing(csv: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(csv).unwrap_or_else(|e| panic!("{}: {e}", csv.display()));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&k| !matches!(header[k], "wall_s" | "us_per_particle_step"))
        .collect();
    std::iter::once(header.join(","))
        .chain(lines.map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            keep.iter()
                .map(|&k| cells.get(k).copied().unwrap_or(""))
                .collect::<Vec<_>>()
                .join(",")
        }))
        .collect()
}

fn run(args: &[&str]) -> std::process::Output {
    let o = common::rheo(args);
    println!("{}", String::from_utf8_lossy(&o.stdout));
    o
}

/// `rheo <command> FILE --quiet --out OUT`.
fn run_into(command: &str, file: &Path, out: &Path) -> std::process::Output {
    run(&[
        command,
        file.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ])
}

fn rows(dir: &Path) -> Vec<MapRow> {
    read_points(dir)
        .unwrap()
        .into_iter()
        .flat_map(|r| r.rows)
        .collect()
}

#[test]
fn shards_merge_to_the_unsharded_map_and_resume_keeps_points() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("map.json");
    std::fs::write(&file, map_text()).unwrap();
    let f = file.to_str().unwrap();
    let whole = tmp.path().join("whole");
    // Two points at a time here, one in each shard below: the merged shards must equal it
    // all the same, since no result depends on the thread count.
    let o = run(&[
        "map",
        f,
        "--quiet",
        "--threads",
        "2",
        "--out",
        whole.to_str().unwrap(),
    ]);
    // The failures at S = 50 are declared: the map is as expected.
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let all = rows(&whole);
    // Nine points, each a SAOS row, a static row and a film row.
    assert_eq!(all.len(), 27);
    assert!(all
        .iter()
        .filter(|r| r.measurement == "film" && r.status == "ok")
        .all(|r| r.sigma.is_some_and(|s| s > 0.0)));
    let failed: Vec<_> = all.iter().filter(|r| r.status == "failed").collect();
    assert!(!failed.is_empty(), "S = 50 was expected to break down");
    assert!(failed
        .iter()
        .all(|r| r.strength == 50.0 && !r.diagnostic.is_empty()));
    assert!(all
        .iter()
        .filter(|r| r.strength < 50.0)
        .all(|r| r.status == "ok"));
    let summary = common::summary(&whole);
    assert!(summary
        .checks
        .iter()
        .any(|c| c.verdict == rheo::results::Verdict::ExpectedMet));

    // The two shards run side by side, as they would on two machines.
    let shards: Vec<_> = std::thread::scope(|s| {
        let runs: Vec<_> = (1..=2)
            .map(|k| {
                let d = tmp.path().join(format!("shard{k}"));
                s.spawn(move || {
                    let o = run(&[
                        "map",
                        f,
                        "--quiet",
                        "--shard",
                        &format!("{k}/2"),
                        "--out",
                        d.to_str().unwrap(),
                    ]);
                    (k, d, o)
                })
            })
            .collect();
        runs.into_iter()
            .map(|r| r.join().expect("shard thread"))
            .collect()
    });
    for (k, d, o) in &shards {
        assert!(o.status.success());
        assert_eq!(read_points(d).unwrap().len(), if *k == 1 { 5 } else { 4 });
        assert!(!d.join("map.csv").exists(), "a shard is not assembled");
    }
    let shards: Vec<_> = shards.into_iter().map(|(_, d, _)| d).collect();
    let merged = tmp.path().join("merged");
    // One shard alone is not the whole map: refused, nothing written.
    let one = run(&[
        "merge",
        "--out",
        merged.to_str().unwrap(),
        shards[0].to_str().unwrap(),
    ]);
    assert_eq!(one.status.code(), Some(2));
    assert!(!merged.exists());
    // Nor into an experiment's folder: its run.json beside a map.json would leave a folder
    // that neither `rheo sweep` nor `rheo map` takes.
    let foreign = tmp.path().join("foreign");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("run.json"), "{}").unwrap();
    let into = run(&[
        "merge",
        "--out",
        foreign.to_str().unwrap(),
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
    ]);
    assert_eq!(into.status.code(), Some(2));
    assert!(!foreign.join("map.json").exists() && !foreign.join("points").exists());
    // Nor into one of its own shards (it had cleared the shard's points and written all).
    let own = run(&[
        "merge",
        "--out",
        shards[0].to_str().unwrap(),
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
    ]);
    assert_eq!(own.status.code(), Some(2));
    assert_eq!(read_points(&shards[0]).unwrap().len(), 5);
    let both = run(&[
        "merge",
        "--out",
        merged.to_str().unwrap(),
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
    ]);
    assert_eq!(both.status.code(), Some(0));
    for t in ["map.csv", "points.csv"] {
        assert_eq!(
            without_timing(&whole.join(t)),
            without_timing(&merged.join(t)),
            "{t} differs"
        );
    }
    // The one interior point has failed neighbours (S = 50): no Jacobian in either.
    assert!(!whole.join("jacobian.csv").exists() && !merged.join("jacobian.csv").exists());
    let finding = |d: &Path| common::summary(d).finding.unwrap();
    assert_eq!(finding(&whole), finding(&merged));
    assert!(
        finding(&whole).contains("failed points"),
        "{}",
        finding(&whole)
    );
    for svg in ["heat_sigma.svg", "heat_mu_eff.svg", "independence.svg"] {
        let (x, y) = (
            std::fs::read(whole.join(svg)).unwrap(),
            std::fs::read(merged.join(svg)).unwrap(),
        );
        assert!(x == y, "{svg} differs");
    }

    // An interrupted map: drop two point records and resume; only those two run again.
    std::fs::remove_file(whole.join("points/point_00002.msgpack")).unwrap();
    std::fs::remove_file(whole.join("points/point_00007.msgpack")).unwrap();
    let r = run(&[
        "map",
        f,
        "--quiet",
        "--resume",
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert!(r.status.success());
    assert!(
        String::from_utf8_lossy(&r.stdout).contains("2 points run, 7 kept"),
        "{}",
        String::from_utf8_lossy(&r.stdout)
    );
    assert_eq!(
        without_timing(&whole.join("points.csv")),
        without_timing(&merged.join("points.csv"))
    );
}

fn refused(patch: impl Fn(&mut serde_json::Value), field: &str, reason: &str) {
    let mut v: serde_json::Value = serde_json::from_str(&map_text()).unwrap();
    patch(&mut v);
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("map.json");
    std::fs::write(&file, v.to_string()).unwrap();
    let out = tmp.path().join("out");
    let o = common::rheo(&[
        "map",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.contains(field) && msg.contains(reason), "{msg}");
    assert!(!out.exists(), "a refused map must not start");
}

#[test]
fn bad_maps_are_refused_with_the_field() {
    refused(
        |v| v["grid"][1]["values"] = serde_json::json!([1, 0]),
        "fluid.pif.ratio",
        "must be positive",
    );
    refused(
        |v| v["grid"][0] = serde_json::json!({ "param": "range", "values": [0.05, 0.3] }),
        "fluid.pif.range",
        "beyond the kernel support",
    );
    refused(|v| v["grid"] = serde_json::json!([]), "grid", "empty");
    refused(
        |v| v["grid"][1]["values"] = serde_json::json!([2, 3, 2]),
        "grid[1].values[2]",
        "repeats grid[1].values[0]",
    );
    refused(
        |v| v["grid"][0]["param"] = "viscosity".into(),
        "grid[0].param",
        "unknown variant",
    );
    refused(
        |v| v["grid"][1]["values"] = serde_json::json!([]),
        "grid[1].values",
        "empty",
    );
    refused(
        |v| {
            v["measure"]["static_droplet"] = serde_json::Value::Null;
            v["measure"]["film"] = serde_json::Value::Null;
            v["grid"][1] = serde_json::json!({ "param": "gamma", "values": [1, 2] });
        },
        "grid[1].param",
        "needs a droplet or film measurement",
    );
    refused(
        |v| v["measure"] = serde_json::json!({}),
        "measure",
        "nothing to measure",
    );
    refused(
        |v| v["expect_failures"][0]["colour"] = 1.into(),
        "expect_failures[0]",
        "unknown field",
    );
    // S = 5 is not on the strength axis: the expectation would excuse nothing.
    refused(
        |v| v["expect_failures"][0]["strength"] = 5.0.into(),
        "expect_failures[0]",
        "matches no point",
    );
}

/// Tuning on a small map: a (Maxwell G, σ) target inside the map is reached within 5%
/// (confirmed by real runs; μ_eff would be a weak test, it moves by under 3% over the map); a
/// target beyond the map's range is the answer "outside the map", with no run.
#[test]
fn tune_reaches_an_interior_target_and_refuses_to_extrapolate() {
    let mut v: serde_json::Value = serde_json::from_str(&map_text()).unwrap();
    v["grid"][0]["values"] = serde_json::json!([0.003, 0.01, 0.03]);
    v["expect_failures"] = serde_json::json!([]);
    // σ from the static drops here: the tuning loop is what is tested, on the drop's σ.
    v["measure"]["film"] = serde_json::Value::Null;
    // A Maxwell fit needs a sweep: three frequencies.
    v["measure"]["saos"]["patch"]["saos"]["omega"] = serde_json::json!([5, 15, 45]);
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("map.json");
    std::fs::write(&file, v.to_string()).unwrap();
    let dir = tmp.path().join("map");
    let o = run_into("map", &file, &dir);
    assert!(o.status.success());
    let all = rows(&dir);
    assert!(all.iter().all(|r| r.status == "ok"));
    // Aim between grid points: the geometric mean of two neighbouring points' values.
    let at = |s: f64, phi: f64| {
        let find = |m: &str| {
            all.iter()
                .find(|r| r.strength == s && r.ratio == phi && r.measurement == m)
                .unwrap()
        };
        (
            find("saos").maxwell_modulus.unwrap(),
            find("static_droplet").sigma.unwrap(),
        )
    };
    let (p, q) = (at(0.01, 2.0), at(0.03, 2.0));
    let target = ((p.0 * q.0).sqrt(), (p.1 * q.1).sqrt());
    let tune = |t: (f64, f64), name: &str| {
        let f = tmp.path().join(format!("{name}.json"));
        std::fs::write(
            &f,
            format!(
                r#"{{ "name": "{name}", "map": "map", "target": {{ "modulus": {}, "sigma": {} }}, "refine_runs": 3, "threads": 1 }}"#,
                t.0, t.1
            ),
        )
        .unwrap();
        let out = tmp.path().join(name);
        let o = run_into("tune", &f, &out);
        (o, common::summary(&out), out)
    };
    let (o, s, out) = tune(target, "inside");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let csv = std::fs::read_to_string(out.join("tune.csv")).unwrap();
    let last = csv.lines().last().unwrap();
    assert!(last.starts_with("run"), "the answer is a real run: {last}");
    for c in &s.checks {
        let e = c.error.unwrap();
        assert!(e.abs() <= 0.05, "{}: {e}", c.check);
    }
    let (o, s, out) = tune((target.0, 1e3 * target.1), "outside");
    assert_eq!(
        o.status.code(),
        Some(0),
        "outside the map is an answer, not a failure"
    );
    assert_eq!(s.checks.len(), 1);
    assert_eq!(s.checks[0].verdict, rheo::results::Verdict::Answer);
    assert!(s.finding.unwrap().contains("outside the mapped region"));
    assert!(!out.join("tune.csv").exists(), "no run was made");
    // A map that measured no σ cannot confirm a σ target: refused before any folder is made.
    let mut record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("map.json")).unwrap()).unwrap();
    record["map"]["measure"]["static_droplet"] = serde_json::Value::Null;
    let saos_only = tmp.path().join("map_saos_only");
    std::fs::create_dir_all(&saos_only).unwrap();
    std::fs::write(saos_only.join("map.json"), record.to_string()).unwrap();
    let f = tmp.path().join("no_sigma.json");
    std::fs::write(
        &f,
        r#"{ "name": "no_sigma", "map": "map_saos_only", "target": { "modulus": 1, "sigma": 1 } }"#,
    )
    .unwrap();
    let out = tmp.path().join("no_sigma");
    let o = run_into("tune", &f, &out);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(
        msg.contains("`map`") && msg.contains("measures sweep"),
        "{msg}"
    );
    assert!(!out.exists(), "a refused tuning must not make its folder");
    // It keeps no runs to resume, so --resume is refused rather than ignored.
    let o = run(&[
        "tune",
        f.to_str().unwrap(),
        "--quiet",
        "--resume",
        "--out",
        out.to_str().unwrap(),
    ]);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(msg.contains("keeps no runs to resume"), "{msg}");
    assert!(!out.exists());
}
