//! The Slurm recipe `experiments/slurm/pif_map.sbatch`, run without Slurm by setting the
//! `SLURM_*` variables a job array gives each task: every task gets the right `--shard K/N`
//! (a 1-N array, a single re-run task, a 0-based array, a sparse one), logs go under the
//! output folder, and the merge of the shards equals the unsharded map.

mod common;

use std::path::Path;
use std::process::Command;

const SCRIPT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/experiments/slurm/pif_map.sbatch"
);

/// Run the script as array task `id` of an array spanning `min..=max` with `count` tasks,
/// with `extra` variables; returns (exit code, stderr).
fn task(
    dir: &Path,
    rheo: &str,
    id: usize,
    (min, max, count): (usize, usize, usize),
    extra: &[(&str, &str)],
) -> (i32, String) {
    let mut c = Command::new("bash");
    c.arg(SCRIPT)
        .env("SLURM_SUBMIT_DIR", dir)
        .env("SLURM_ARRAY_TASK_ID", id.to_string())
        .env("SLURM_ARRAY_TASK_MIN", min.to_string())
        .env("SLURM_ARRAY_TASK_MAX", max.to_string())
        .env("SLURM_ARRAY_TASK_COUNT", count.to_string())
        .env("SLURM_JOB_ID", "77")
        .env("MAP", "map.json")
        .env("OUT", "out")
        .env("RHEO", rheo);
    for (k, v) in extra {
        c.env(k, v);
    }
    let o = c.output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// The `--shard` argument the stub was called with for shard log `k_of_n`.
fn shard_of(dir: &Path, k: usize, n: usize) -> String {
    let log = std::fs::read_to_string(dir.join(format!("out/logs/shard_{k}_of_{n}.out"))).unwrap();
    let args: Vec<&str> = log.split_whitespace().collect();
    let at = args.iter().position(|a| *a == "--shard").unwrap();
    args[at + 1].to_string()
}

#[test]
fn every_task_gets_its_shard() {
    let dir = tempfile::tempdir().unwrap();
    // A stand-in for rheo that prints the arguments it was given.
    let stub = dir.path().join("stub.sh");
    std::fs::write(&stub, "#!/usr/bin/env bash\necho \"$@\"\n").unwrap();
    Command::new("chmod")
        .args(["+x", stub.to_str().unwrap()])
        .status()
        .unwrap();
    let stub = stub.to_str().unwrap();
    // --array=1-3, SHARDS left out: N is the array's size.
    for id in 1..=3 {
        assert_eq!(task(dir.path(), stub, id, (1, 3, 3), &[]).0, 0);
        assert_eq!(shard_of(dir.path(), id, 3), format!("{id}/3"));
    }
    // A 0-based array, --array=0-2.
    for id in 0..=2 {
        assert_eq!(task(dir.path(), stub, id, (0, 2, 3), &[]).0, 0);
        assert_eq!(shard_of(dir.path(), id + 1, 3), format!("{}/3", id + 1));
    }
    // Re-running one failed task (--array=2) needs SHARDS; then it is shard 2 of 3.
    let (code, err) = task(dir.path(), stub, 2, (2, 2, 1), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("set SHARDS"), "{err}");
    std::fs::remove_file(dir.path().join("out/logs/shard_2_of_3.out")).unwrap();
    assert_eq!(
        task(dir.path(), stub, 2, (2, 2, 1), &[("SHARDS", "3")]).0,
        0
    );
    assert_eq!(shard_of(dir.path(), 2, 3), "2/3");
    // Re-running task 1 of a 0-based array is shard 2.
    std::fs::remove_file(dir.path().join("out/logs/shard_2_of_3.out")).unwrap();
    assert_eq!(
        task(
            dir.path(),
            stub,
            1,
            (1, 1, 1),
            &[("SHARDS", "3"), ("SHARD_BASE", "0")]
        )
        .0,
        0
    );
    assert_eq!(shard_of(dir.path(), 2, 3), "2/3");
    // A sparse array, --array=1,3, with SHARDS; without it, refused.
    assert_eq!(task(dir.path(), stub, 3, (1, 3, 2), &[]).0, 2);
    assert_eq!(
        task(dir.path(), stub, 3, (1, 3, 2), &[("SHARDS", "3")]).0,
        0
    );
    // A task beyond the shards is refused.
    assert_eq!(
        task(dir.path(), stub, 5, (5, 5, 1), &[("SHARDS", "3")]).0,
        2
    );
    // Nothing was written into the submit directory but the output folder and the files.
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["out", "stub.sh"]);
}

#[test]
fn the_merged_shards_equal_the_unsharded_map() {
    let dir = tempfile::tempdir().unwrap();
    let map = format!(
        r#"{{ "name": "m", "pif": {{ "strength": 0.003, "range": 0.12, "ratio": 3 }},
             "grid": [ {{ "param": "strength", "values": [0.001, 0.003] }}, {{ "param": "ratio", "values": [2, 4] }} ],
             "measure": {{ "saos": {{ "experiment": "{}",
                 "patch": {{ "box": {{ "particles": [16, 16] }},
                            "saos": {{ "omega": [10], "periods": 1, "transient_periods": 1, "max_transient_periods": 2 }} }} }} }},
             "threads": 1 }}"#,
        common::bundled("saos.json")
    );
    std::fs::write(dir.path().join("map.json"), map).unwrap();
    let rheo = env!("CARGO_BIN_EXE_rheo");
    for id in 1..=2 {
        let (code, err) = task(dir.path(), rheo, id, (1, 2, 2), &[]);
        assert_eq!(code, 0, "{err}");
    }
    let mut merge = Command::new("bash");
    let o = merge
        .arg(SCRIPT)
        .env("SLURM_SUBMIT_DIR", dir.path())
        .env("SLURM_JOB_ID", "78")
        .env("MERGE", "1")
        .env("SHARDS", "2")
        .env("MAP", "map.json")
        .env("OUT", "out")
        .env("RHEO", rheo)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let log = std::fs::read_to_string(dir.path().join("out/logs/merge-78.out")).unwrap();
    assert!(log.contains("rows (0 failed)"), "{log}");
    let whole = dir.path().join("whole");
    let w = common::rheo(&[
        "map",
        dir.path().join("map.json").to_str().unwrap(),
        "--quiet",
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert!(w.status.success());
    let strip = |p: &Path| -> Vec<String> {
        let text = std::fs::read_to_string(p).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let keep: Vec<usize> = (0..header.len())
            .filter(|&k| !matches!(header[k], "wall_s" | "us_per_particle_step"))
            .collect();
        lines
            .map(|l| {
                let c: Vec<&str> = l.split(',').collect();
                keep.iter().map(|&k| c[k]).collect::<Vec<_>>().join(",")
            })
            .collect()
    };
    assert_eq!(
        strip(&whole.join("map.csv")),
        strip(&dir.path().join("out/map.csv"))
    );
}
