//! PIF maps: a sharded map merged back equals the unsharded map, an interrupted map resumes,
//! a point that blows up is a failed row while the map goes on, and bad maps are refused.

use rheo::cli::map::{self, Shard};
use std::path::Path;

const MAP: &str = r#"{
  "name": "tiny-map",
  "pif": { "strength": 0.01, "range": 0.12, "ratio": 3 },
  "grid": [
    { "param": "strength", "values": [0.001, 0.01, 50.0] },
    { "param": "ratio", "values": [1, 2, 4] }
  ],
  "measure": {
    "saos": {
      "experiment": "experiments/saos.json",
      "patch": { "box": { "particles": [16, 16] }, "kernel": { "h_over_dx": 1.5 },
                 "saos": { "omega": [10], "periods": 2, "transient_periods": 1, "max_transient_periods": 3 } }
    },
    "static_droplet": {
      "experiment": "experiments/droplet_static.json",
      "patch": { "surface_tension": { "model": "none" }, "droplet": { "radius": 0.3, "spacing": 0.05, "radii": null },
                 "equilibrium": { "duration": 0.05 } }
    }
  },
  "threads": 1
}"#;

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

#[test]
fn shards_merge_to_the_unsharded_map_and_resume_keeps_points() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("map.json");
    std::fs::write(&file, MAP).unwrap();
    let whole = tmp.path().join("whole");
    let a = map::run(&file, Some(&whole), None, false).unwrap();
    assert_eq!((a.ran, a.kept), (9, 0));
    let rows = &a.assembled.as_ref().unwrap().rows;
    assert_eq!(rows.len(), 18);
    // The strongest PIF blows up: failed rows with a diagnostic, and the others still ran.
    let failed: Vec<_> = rows.iter().filter(|r| r.status == "failed").collect();
    assert!(!failed.is_empty(), "S = 50 was expected to break down");
    assert!(failed
        .iter()
        .all(|r| r.strength == 50.0 && !r.diagnostic.is_empty()));
    assert!(rows
        .iter()
        .filter(|r| r.strength < 50.0)
        .all(|r| r.status == "ok"));

    let mut shards = Vec::new();
    for k in 1..=2 {
        let d = tmp.path().join(format!("shard{k}"));
        let o = map::run(&file, Some(&d), Some(Shard { k, n: 2 }), false).unwrap();
        assert!(o.assembled.is_none());
        assert_eq!(o.ran, if k == 1 { 5 } else { 4 });
        shards.push(d);
    }
    let merged = tmp.path().join("merged");
    // One shard alone is not the whole map.
    assert!(map::merge(&merged, &shards[..1]).is_err());
    map::merge(&merged, &shards).unwrap();
    for t in ["map.csv", "points.csv"] {
        assert_eq!(
            without_timing(&whole.join(t)),
            without_timing(&merged.join(t)),
            "{t} differs"
        );
    }
    // The one interior point has failed neighbours (S = 50): no Jacobian in either.
    assert!(!whole.join("jacobian.csv").exists() && !merged.join("jacobian.csv").exists());
    let finding = |d: &Path| {
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        s["finding"].as_str().unwrap().to_string()
    };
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

    // An interrupted map: drop two point files and resume; only those two run again.
    std::fs::remove_file(whole.join("points/00002.json")).unwrap();
    std::fs::remove_file(whole.join("points/00007.json")).unwrap();
    let r = map::run(&file, Some(&whole), None, true).unwrap();
    assert_eq!((r.ran, r.kept), (2, 7));
    assert_eq!(
        without_timing(&whole.join("points.csv")),
        without_timing(&merged.join("points.csv"))
    );
}

fn refused(patch: impl Fn(&mut serde_json::Value), field: &str, reason: &str) {
    let mut v: serde_json::Value = serde_json::from_str(MAP).unwrap();
    patch(&mut v);
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("map.json");
    std::fs::write(&file, v.to_string()).unwrap();
    let out = tmp.path().join("out");
    let e = map::run(&file, Some(&out), None, false)
        .err()
        .expect("refused");
    let msg = format!("{e:#}");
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
            v["grid"][1] = serde_json::json!({ "param": "gamma", "values": [1, 2] });
        },
        "grid[1].param",
        "needs a droplet measurement",
    );
    refused(
        |v| v["measure"] = serde_json::json!({}),
        "measure",
        "nothing to measure",
    );
}

/// Tuning on a small map: a target inside the map is reached within 5% (confirmed by real
/// runs); a target beyond the map's range is reported as outside, with no run.
#[test]
fn tune_reaches_an_interior_target_and_refuses_to_extrapolate() {
    let mut v: serde_json::Value = serde_json::from_str(MAP).unwrap();
    v["grid"][0]["values"] = serde_json::json!([0.003, 0.01, 0.03]);
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("map.json");
    std::fs::write(&file, v.to_string()).unwrap();
    let dir = tmp.path().join("map");
    let a = map::run(&file, Some(&dir), None, false).unwrap();
    let rows = a.assembled.unwrap().rows;
    assert!(rows.iter().all(|r| r.status == "ok"));
    // Aim between grid points: the geometric mean of two neighbouring points' values.
    let at = |s: f64, phi: f64| {
        let saos = rows
            .iter()
            .find(|r| r.strength == s && r.ratio == phi && r.measurement == "saos")
            .unwrap();
        let drop = rows
            .iter()
            .find(|r| r.strength == s && r.ratio == phi && r.measurement == "static_droplet")
            .unwrap();
        (saos.mu_eff.unwrap(), drop.sigma.unwrap())
    };
    let (p, q) = (at(0.01, 2.0), at(0.03, 2.0));
    let target = ((p.0 * q.0).sqrt(), (p.1 * q.1).sqrt());
    let tune = |t: (f64, f64), name: &str| {
        let f = tmp.path().join(format!("{name}.json"));
        std::fs::write(
            &f,
            format!(
                r#"{{ "name": "{name}", "map": "{}", "target": {{ "mu_eff": {}, "sigma": {} }}, "refine_runs": 3, "threads": 1 }}"#,
                dir.display(), t.0, t.1
            ),
        )
        .unwrap();
        rheo::cli::tune::run(&f, Some(&tmp.path().join(name))).unwrap()
    };
    let o = tune(target, "inside");
    assert!(o.outside.is_none());
    let last = o.steps.last().unwrap();
    assert!(last.kind.starts_with("run"), "the answer is a real run");
    let (m, s) = (last.mu_eff.unwrap(), last.sigma.unwrap());
    assert!(
        (m / target.0 - 1.0).abs() <= 0.05,
        "mu_eff {m} against {}",
        target.0
    );
    assert!(
        (s / target.1 - 1.0).abs() <= 0.05,
        "sigma {s} against {}",
        target.1
    );
    let far = tune((target.0, 1e3 * target.1), "outside");
    assert!(far
        .outside
        .as_deref()
        .is_some_and(|w| w.contains("outside the mapped region")));
    assert!(far.steps.is_empty());
}
