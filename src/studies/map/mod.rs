//! PIF-parameter maps: every grid point runs the map's protocols with its PIF parameters. Each
//! point's record is kept as it finishes, so an interrupted map resumes and a map split over
//! machines (`--shard K/N`) is put back together from its shards' records; the table, fields,
//! Jacobian and checks are assembled from the records alone, so a merged map and an unsharded
//! one come out the same.

mod assemble;
mod point;

pub use assemble::{assemble, checks, Assembled, Grid, Plane, PointLine, Sensitivity};
pub use point::{point_values, run_point, MapRow, PointRecord, PointValues};

use crate::config::map::{PifMap, Point};
use crate::experiment::Experiment;
use crate::protocols::RunContext;
use crate::runner::{run_units, Plan};
use serde::{Deserialize, Serialize};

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
            .ok_or_else(|| format!("`{s}`: expected K/N, e.g. 2/8"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| format!("`{s}`: K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("`{s}`: N is not a whole number"))?;
        if n == 0 || k == 0 || k > n {
            return Err(format!("`{s}`: needs 1 ≤ K ≤ N"));
        }
        Ok(Self { k, n })
    }
}

impl Shard {
    /// Whether point `index` belongs to this shard.
    pub fn owns(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

/// The map file as recorded in a results folder: where it came from, the folder its paths
/// resolve against, and what it and its experiment files said. Two records are the same map
/// when their `map`s and `sources` are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapRecord {
    /// The map file's path, as given.
    pub file: String,
    /// The folder the map's experiment paths resolve against (absolute).
    pub base: String,
    /// The map as parsed.
    pub map: PifMap,
    /// The measurements' experiment files as parsed (`output::store::sources`), in the order
    /// of `measurements`: a point kept from a map whose experiment file changed is not this
    /// map's.
    #[serde(default)]
    pub sources: serde_json::Value,
}

/// The record key of point `index`.
pub fn point_key(index: usize) -> String {
    format!("point_{index:05}")
}

/// Run `points` of the map (their experiments, in `measurements` order, in `exps[index]`);
/// `done` sees each record as it finishes (and whether it was kept from the store).
pub fn run(
    map: &PifMap,
    points: &[Point],
    exps: &[Vec<Experiment>],
    plan: &Plan<'_>,
    ctx: &RunContext<'_>,
    mut done: impl FnMut(&PointRecord, bool),
) -> anyhow::Result<Vec<Option<PointRecord>>> {
    run_units(
        &Plan {
            concurrent: true,
            ..*plan
        },
        points,
        |p| point_key(p.index),
        |p| run_point(map, p, &exps[p.index], ctx),
        |_, r, kept| done(r, kept),
    )
}

/// The records of every point of `map` among `recs`, in point order; Err lists the indices
/// that are missing.
pub fn complete(map: &PifMap, recs: Vec<PointRecord>) -> Result<Vec<PointRecord>, Vec<usize>> {
    let mut out = Vec::new();
    let mut missing = Vec::new();
    for p in map.points() {
        match recs.iter().find(|r| r.point == p) {
            Some(r) => out.push(r.clone()),
            None => missing.push(p.index),
        }
    }
    if missing.is_empty() {
        Ok(out)
    } else {
        Err(missing)
    }
}
