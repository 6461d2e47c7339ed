//! `rheo map`: PIF-parameter maps. Every grid point runs the map's protocols with its PIF
//! parameters; each point is written to `points/<index>.json` as it finishes, so an
//! interrupted map resumes (`--resume`) and a map split over machines (`--shard K/N`) is put
//! back together by `rheo merge`. The table, heat maps, contours and Jacobian are assembled
//! from the point files alone, so a merged map and an unsharded one are built the same way.

use crate::config::map::{load_map, PifMap};
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

mod assemble;
mod point;

pub use assemble::{assemble, Assembled};
pub use point::{point_values, run_point, MapRow, PointRecord};

/// `K/N` of `--shard`: run the points whose index is K−1 modulo N.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K, from 1.
    pub k: usize,
    /// N.
    pub n: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("--shard `{s}`: expected K/N, e.g. 2/8"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| format!("--shard `{s}`: K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("--shard `{s}`: N is not a whole number"))?;
        if n == 0 || k == 0 || k > n {
            return Err(format!("--shard `{s}`: needs 1 ≤ K ≤ N"));
        }
        Ok(Self { k, n })
    }
}

/// The map file as recorded in a results folder: where it came from and what it said.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapRecord {
    /// The map file's path.
    pub file: String,
    /// The map as parsed.
    pub map: PifMap,
}

/// Read a JSON file into `T`, naming the file on error.
pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

fn write_json(path: &Path, v: &impl Serialize) -> Result<()> {
    // Write then rename, so an interrupted write never leaves a half point file to resume from.
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, serde_json::to_string_pretty(v)?)
        .with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))
}

fn point_file(dir: &Path, index: usize) -> PathBuf {
    dir.join("points").join(format!("{index:05}.json"))
}

/// The outcome of `rheo map`.
pub struct MapOutcome {
    /// Output folder.
    pub dir: PathBuf,
    /// Points run now.
    pub ran: usize,
    /// Points found done and kept (`--resume`).
    pub kept: usize,
    /// Whether the table and plots were assembled (every point present).
    pub assembled: Option<Assembled>,
}

/// Run the map of the file at `path`.
pub fn run(
    path: &Path,
    out: Option<&Path>,
    shard: Option<Shard>,
    resume: bool,
) -> Result<MapOutcome> {
    let (map, exps) = load_map(path)?;
    let dir = match (out, shard) {
        (Some(o), _) => o.to_path_buf(),
        (None, Some(s)) => super::results_folder(&map.name, &map.output, None)
            .join(format!("shard_{}_of_{}", s.k, s.n)),
        (None, None) => super::results_folder(&map.name, &map.output, None),
    };
    std::fs::create_dir_all(dir.join("points"))
        .with_context(|| format!("creating {}", dir.display()))?;
    let record = MapRecord {
        file: path.display().to_string(),
        map: map.clone(),
    };
    let record_file = dir.join("map.json");
    if resume && record_file.exists() {
        let old: MapRecord = read_json(&record_file)?;
        if old.map != map {
            bail!(
                "--resume: {} holds a different map; resume only the map that wrote it, or choose another --out",
                dir.display()
            );
        }
    }
    write_json(&record_file, &record)?;
    if !resume {
        // A fresh run owns its folder: no point file of an earlier map may be merged later.
        let pts = dir.join("points");
        std::fs::remove_dir_all(&pts).with_context(|| format!("clearing {}", pts.display()))?;
        std::fs::create_dir_all(&pts).with_context(|| format!("creating {}", pts.display()))?;
    }
    let points = map.points();
    let mine: Vec<usize> = points
        .iter()
        .map(|p| p.index)
        .filter(|i| shard.is_none_or(|s| i % s.n == s.k - 1))
        .collect();
    let mut todo = Vec::new();
    let mut kept = 0;
    for &i in &mine {
        let f = point_file(&dir, i);
        let done = resume && read_json::<PointRecord>(&f).is_ok_and(|r| r.point == points[i]);
        if done {
            kept += 1;
        } else {
            let _ = std::fs::remove_file(&f);
            todo.push(i);
        }
    }
    let mut write_error = None;
    super::run_parallel(
        map.threads,
        &todo,
        |&i| run_point(&map, &points[i], &exps[i], &dir),
        |rec| {
            eprintln!(
                "map point {} done ({} rows, {} failed)",
                rec.point.index,
                rec.rows.len(),
                rec.rows.iter().filter(|r| r.status != "ok").count()
            );
            if let Err(e) = write_json(&point_file(&dir, rec.point.index), &rec) {
                write_error.get_or_insert(e);
            }
        },
    )?;
    if let Some(e) = write_error {
        return Err(e);
    }
    let assembled = if shard.is_some_and(|s| s.n > 1) {
        None
    } else {
        Some(assemble(&dir)?)
    };
    Ok(MapOutcome {
        dir,
        ran: todo.len(),
        kept,
        assembled,
    })
}

/// Combine shard folders into `out` and assemble it; refuses shards of different maps or a
/// set that misses points.
pub fn merge(out: &Path, shards: &[PathBuf]) -> Result<Assembled> {
    if shards.is_empty() {
        bail!("rheo merge: name at least one shard folder");
    }
    let first: MapRecord = read_json(&shards[0].join("map.json"))?;
    std::fs::create_dir_all(out.join("points"))
        .with_context(|| format!("creating {}", out.display()))?;
    for s in shards {
        let r: MapRecord = read_json(&s.join("map.json"))?;
        if r.map != first.map {
            bail!(
                "{} holds a different map from {}",
                s.display(),
                shards[0].display()
            );
        }
        for e in std::fs::read_dir(s.join("points"))
            .with_context(|| format!("listing {}/points", s.display()))?
        {
            let p = e?.path();
            if p.extension().is_some_and(|x| x == "json") {
                let name = p.file_name().expect("a file");
                std::fs::copy(&p, out.join("points").join(name))
                    .with_context(|| format!("copying {}", p.display()))?;
            }
        }
    }
    write_json(&out.join("map.json"), &first)?;
    assemble(out)
}

/// The map record of a folder and its point files, every point present.
pub fn read_points(dir: &Path) -> Result<(MapRecord, Vec<PointRecord>)> {
    let record: MapRecord = read_json(&dir.join("map.json"))?;
    let points = record.map.points();
    let mut recs = Vec::new();
    let mut missing = Vec::new();
    for p in &points {
        match read_json::<PointRecord>(&point_file(dir, p.index)) {
            Ok(r) if r.point == *p => recs.push(r),
            _ => missing.push(p.index),
        }
    }
    if !missing.is_empty() {
        bail!(
            "{}: {} of {} points are missing (first: {:?}); run the missing shards or `rheo map --resume`",
            dir.display(),
            missing.len(),
            points.len(),
            &missing[..missing.len().min(8)]
        );
    }
    Ok((record, recs))
}

/// Print what a map did.
pub fn print(o: &MapOutcome) {
    println!(
        "{} points run, {} kept from an earlier run; folder {}",
        o.ran,
        o.kept,
        o.dir.display()
    );
    match &o.assembled {
        Some(a) => {
            let failed = a.rows.iter().filter(|r| r.status != "ok").count();
            println!("{} rows ({failed} failed); {}", a.rows.len(), a.finding);
        }
        None => println!("shard done: combine the shard folders with `rheo merge OUT SHARD...`"),
    }
}
