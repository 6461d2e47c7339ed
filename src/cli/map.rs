//! `rheo map`: PIF-parameter maps. Every grid point runs the map's protocols with its PIF
//! parameters; each point is written to `points/<index>.json` as it finishes, so an
//! interrupted map resumes (`--resume`) and a map split over machines (`--shard K/N`) is put
//! back together by `rheo merge`. The table, heat maps, contours and Jacobian are assembled
//! from the point files alone, so a merged map and an unsharded one are built the same way.

use crate::config::map::{load_map, Param, PifMap, Point};
use crate::config::study::Experiment;
use crate::config::PifConfig;
use crate::output::summary::{self, CostTotals};
use crate::physics::pif::Pif;
use anyhow::{bail, Context, Result};
use rheo_analysis::contour::condition_number;
use rheo_analysis::heatmap::{write_contours, write_heatmap, ContourChart, Field, HeatMap};
use rheo_analysis::table::{write_csv_and_parquet, Row, Value};
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::path::{Path, PathBuf};

/// One row of the long-form table: one measurement at one point.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapRow {
    /// Point index.
    pub point: usize,
    /// PIF strength S (force).
    pub strength: f64,
    /// PIF range x2 (length).
    pub range: f64,
    /// PIF ratio φ.
    pub ratio: f64,
    /// PISMF γ, where set.
    pub gamma: Option<f64>,
    /// `saos`, `static_droplet` or `oscillating_droplet`.
    pub measurement: String,
    /// ω of a SAOS row (1/time).
    pub omega: Option<f64>,
    /// G′ (pressure).
    pub g_storage: Option<f64>,
    /// G″ (pressure).
    pub g_loss: Option<f64>,
    /// tan δ.
    pub tan_delta: Option<f64>,
    /// μ_eff = G″/ω (pressure·time).
    pub mu_eff: Option<f64>,
    /// I3/I1.
    pub i3_over_i1: Option<f64>,
    /// σ measured: Δp·R from the PPE pressure (static) or from the Rayleigh frequency.
    pub sigma: Option<f64>,
    /// Static σ with the analytic PIF bulk pressure added to the inner pressure.
    pub sigma_plus_pif_pressure: Option<f64>,
    /// Virial first guess of σ (physics.md).
    pub sigma_virial: f64,
    /// Virial PIF bulk pressure P_PIF (pressure).
    pub p_pif_virial: f64,
    /// `ok` or `failed`.
    pub status: String,
    /// The diagnostic of a failed run.
    pub diagnostic: String,
    /// Particles.
    pub particles: usize,
    /// Steps.
    pub steps: usize,
    /// Wall time (s).
    pub wall_s: f64,
}

impl MapRow {
    fn to_row(&self) -> Row {
        let o = |x: Option<f64>| Value::F64(x.unwrap_or(f64::NAN));
        let cols: Vec<(&str, Value)> = vec![
            ("point", self.point.into()),
            ("S", self.strength.into()),
            ("x2", self.range.into()),
            ("phi", self.ratio.into()),
            ("gamma", o(self.gamma)),
            ("measurement", self.measurement.clone().into()),
            ("omega", o(self.omega)),
            ("G_storage", o(self.g_storage)),
            ("G_loss", o(self.g_loss)),
            ("tan_delta", o(self.tan_delta)),
            ("mu_eff", o(self.mu_eff)),
            ("i3_over_i1", o(self.i3_over_i1)),
            ("sigma", o(self.sigma)),
            ("sigma_plus_pif_pressure", o(self.sigma_plus_pif_pressure)),
            ("sigma_virial", self.sigma_virial.into()),
            ("p_pif_virial", self.p_pif_virial.into()),
            ("status", self.status.clone().into()),
            ("diagnostic", self.diagnostic.clone().into()),
            ("particles", self.particles.into()),
            ("steps", self.steps.into()),
            ("wall_s", self.wall_s.into()),
            (
                "us_per_particle_step",
                (1e6 * self.wall_s / (self.particles * self.steps).max(1) as f64).into(),
            ),
        ];
        cols.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
    }
}

/// What one point produced (the content of `points/<index>.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointRecord {
    /// The point.
    pub point: Point,
    /// Its rows.
    pub rows: Vec<MapRow>,
}

fn pif_law(p: &PifConfig, l0: f64, d: usize, density: f64) -> (Pif, f64) {
    let law = Pif {
        strength: p.strength,
        range: p.range,
        ratio: p.ratio,
        mass: density * l0.powi(d as i32),
    };
    (law, 1.0 / l0.powi(d as i32))
}

/// Run every measurement of one point.
pub fn run_point(map: &PifMap, point: &Point, exps: &[Experiment], folder: &Path) -> PointRecord {
    let (pif, gamma) = map.at(point);
    let base = MapRow {
        point: point.index,
        strength: pif.strength,
        range: pif.range,
        ratio: pif.ratio,
        gamma,
        ..Default::default()
    };
    let mut rows = Vec::new();
    for exp in exps {
        match exp {
            Experiment::Saos(e) => {
                let l0 = e.domain.length[0] / e.domain.particles[0] as f64;
                let (law, n) = pif_law(&pif, l0, e.dimension, e.fluid.density);
                for w in e.saos.omega.values() {
                    let run = match e.dimension {
                        3 => crate::protocols::saos::run::<3>(e, w, &|_, _, _| {}, None),
                        _ => crate::protocols::saos::run::<2>(e, w, &|_, _, _| {}, None),
                    };
                    let r = super::sweep::analyse(e, run);
                    let m = r.moduli;
                    rows.push(MapRow {
                        measurement: "saos".into(),
                        omega: Some(w),
                        g_storage: m.map(|m| m.g_storage),
                        g_loss: m.map(|m| m.g_loss),
                        tan_delta: m.map(|m| m.tan_delta),
                        mu_eff: m.map(|m| m.g_loss / w),
                        i3_over_i1: r.i3_over_i1,
                        sigma_virial: law.virial_sigma(e.dimension, n),
                        p_pif_virial: law.virial_pressure(e.dimension, n),
                        status: if r.run.failure.is_some() {
                            "failed"
                        } else {
                            "ok"
                        }
                        .into(),
                        diagnostic: r.run.failure.clone().unwrap_or_default(),
                        particles: r.run.particles,
                        steps: r.run.steps,
                        wall_s: r.run.wall_s,
                        ..base.clone()
                    });
                }
            }
            Experiment::StaticDroplet(e) => {
                let (law, n) = pif_law(&pif, e.droplet.spacing, e.dimension, e.fluid.density);
                let r = match e.dimension {
                    3 => crate::protocols::static_droplet::run::<3>(e, e.droplet.radius, folder),
                    _ => crate::protocols::static_droplet::run::<2>(e, e.droplet.radius, folder),
                };
                let ok = r.failure.is_none();
                // σ = Δp R in 2D, Δp R/2 in 3D.
                let geometry = if e.dimension == 2 {
                    r.radius
                } else {
                    r.radius / 2.0
                };
                let p_pif = law.virial_pressure(e.dimension, n);
                rows.push(MapRow {
                    measurement: "static_droplet".into(),
                    sigma: ok.then_some(r.sigma),
                    sigma_plus_pif_pressure: ok.then_some(r.sigma + p_pif * geometry),
                    sigma_virial: law.virial_sigma(e.dimension, n),
                    p_pif_virial: p_pif,
                    status: if ok { "ok" } else { "failed" }.into(),
                    diagnostic: r.failure.clone().unwrap_or_default(),
                    particles: r.cost.particles,
                    steps: r.cost.steps,
                    wall_s: r.cost.wall_s,
                    ..base.clone()
                });
            }
            Experiment::OscillatingDroplet(e) => {
                let (law, n) = pif_law(&pif, e.droplet.spacing, e.dimension, e.fluid.density);
                let r = match e.dimension {
                    3 => crate::protocols::oscillating_droplet::run::<3>(e, folder),
                    _ => crate::protocols::oscillating_droplet::run::<2>(e, folder),
                };
                let m = super::oscillate::measure(e, &r);
                let ok = r.failure.is_none();
                rows.push(MapRow {
                    measurement: "oscillating_droplet".into(),
                    sigma: m.sigma.filter(|_| ok),
                    sigma_virial: law.virial_sigma(e.dimension, n),
                    p_pif_virial: law.virial_pressure(e.dimension, n),
                    status: if ok { "ok" } else { "failed" }.into(),
                    diagnostic: r.failure.clone().unwrap_or_default(),
                    particles: r.cost.particles,
                    steps: r.cost.steps,
                    wall_s: r.cost.wall_s,
                    ..base.clone()
                });
            }
            Experiment::TaylorGreen(_) => {}
        }
    }
    PointRecord {
        point: point.clone(),
        rows,
    }
}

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

/// What assembling produced.
pub struct Assembled {
    /// Rows of the long table.
    pub rows: Vec<MapRow>,
    /// One line per interior point: (point, parameters, J, condition number).
    pub jacobian: Vec<(usize, [f64; 2], [f64; 4], f64)>,
    /// The sentence naming the well-conditioned region.
    pub finding: String,
}

/// Per-point summary used by the maps: μ_eff and G′ at the lowest ω, σ (static, else oscillating).
pub fn point_values(rows: &[MapRow]) -> (Option<f64>, Option<f64>, Option<f64>) {
    let saos = rows
        .iter()
        .filter(|r| r.measurement == "saos" && r.omega.is_some())
        .min_by(|a, b| a.omega.unwrap_or(0.0).total_cmp(&b.omega.unwrap_or(0.0)));
    let sigma = rows
        .iter()
        .find(|r| r.measurement == "static_droplet")
        .or_else(|| rows.iter().find(|r| r.measurement == "oscillating_droplet"))
        .and_then(|r| r.sigma);
    (
        saos.and_then(|r| r.mu_eff),
        saos.and_then(|r| r.g_storage),
        sigma,
    )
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

/// Build the table, heat maps, contours, Jacobian and summary of a folder from its point files.
pub fn assemble(dir: &Path) -> Result<Assembled> {
    let (record, recs) = read_points(dir)?;
    let map = &record.map;
    let points = map.points();
    let rows: Vec<MapRow> = recs.iter().flat_map(|r| r.rows.clone()).collect();
    write_csv_and_parquet(
        &rows.iter().map(MapRow::to_row).collect::<Vec<_>>(),
        &dir.join("map"),
    )?;
    // The plane of the first two axes; a third axis gives one plane per value.
    let (ax, ay) = (&map.grid[0], &map.grid[1]);
    let slices: Vec<Option<(Param, f64)>> = match map.grid.get(2) {
        Some(a) => a.values.iter().map(|&v| Some((a.param, v))).collect(),
        None => vec![None],
    };
    let (nx, ny) = (ax.values.len(), ay.values.len());
    let mut jacobian = Vec::new();
    let mut well = Vec::new();
    let mut interior = 0;
    let mut point_rows = Vec::new();
    for slice in &slices {
        let at = |ix: usize, iy: usize| {
            recs.iter().find(|r| {
                let p = &r.point.params;
                p[0].1 == ax.values[ix]
                    && p[1].1 == ay.values[iy]
                    && slice.is_none_or(|s| p[2].1 == s.1)
            })
        };
        let grid = |f: &dyn Fn(&PointRecord) -> Option<f64>| -> Vec<Vec<Option<f64>>> {
            (0..ny)
                .map(|iy| (0..nx).map(|ix| at(ix, iy).and_then(f)).collect())
                .collect()
        };
        let mu = grid(&|r| point_values(&r.rows).0);
        let g1 = grid(&|r| point_values(&r.rows).1);
        let sigma = grid(&|r| point_values(&r.rows).2);
        for iy in 0..ny {
            for ix in 0..nx {
                if let Some(r) = at(ix, iy) {
                    let (m, g, s) = point_values(&r.rows);
                    point_rows.push(vec![
                        ("point".to_string(), Value::from(r.point.index)),
                        (ax.param.column().to_string(), ax.values[ix].into()),
                        (ay.param.column().to_string(), ay.values[iy].into()),
                        ("mu_eff".to_string(), Value::F64(m.unwrap_or(f64::NAN))),
                        (
                            "G_storage_lowest_omega".to_string(),
                            Value::F64(g.unwrap_or(f64::NAN)),
                        ),
                        ("sigma".to_string(), Value::F64(s.unwrap_or(f64::NAN))),
                    ]);
                }
            }
        }
        // Relative sensitivities ∂ln(property)/∂ln(parameter) by central differences.
        for iy in 1..ny.saturating_sub(1) {
            for ix in 1..nx.saturating_sub(1) {
                interior += 1;
                let rel = |f: &Vec<Vec<Option<f64>>>, dx: bool| -> Option<f64> {
                    let (a, b, c) = if dx {
                        (f[iy][ix - 1]?, f[iy][ix + 1]?, f[iy][ix]?)
                    } else {
                        (f[iy - 1][ix]?, f[iy + 1][ix]?, f[iy][ix]?)
                    };
                    let (pa, pb, pc) = if dx {
                        (ax.values[ix - 1], ax.values[ix + 1], ax.values[ix])
                    } else {
                        (ay.values[iy - 1], ay.values[iy + 1], ay.values[iy])
                    };
                    (c != 0.0 && pc != 0.0).then(|| ((b - a) / c.abs()) / ((pb - pa) / pc.abs()))
                };
                let j = [
                    rel(&mu, true),
                    rel(&mu, false),
                    rel(&sigma, true),
                    rel(&sigma, false),
                ];
                if let [Some(a), Some(b), Some(c), Some(d)] = j {
                    let k = condition_number(a, b, c, d);
                    let idx = at(ix, iy).map_or(0, |r| r.point.index);
                    if k < 10.0 {
                        well.push(format!(
                            "{} = {}, {} = {}",
                            ax.param.column(),
                            ax.values[ix],
                            ay.param.column(),
                            ay.values[iy]
                        ));
                    }
                    jacobian.push((idx, [ax.values[ix], ay.values[iy]], [a, b, c, d], k));
                }
            }
        }
        let suffix = slice.map_or(String::new(), |(p, v)| format!("_{}_{v}", p.column()));
        let title_suffix = slice.map_or(String::new(), |(p, v)| format!(" ({} = {v})", p.column()));
        let heat = |name: &str, label: &str, z: Vec<Vec<Option<f64>>>| -> Result<()> {
            write_heatmap(
                &HeatMap {
                    title: format!("{}: {label}{title_suffix}", map.name),
                    x_label: ax.param.column().into(),
                    x: ax.values.clone(),
                    y_label: ay.param.column().into(),
                    y: ay.values.clone(),
                    field: Field {
                        label: label.into(),
                        z,
                    },
                },
                &dir.join(format!("{name}{suffix}")),
            )
            .map_err(|e| anyhow::anyhow!("plotting: {e}"))
        };
        heat(
            "heat_mu_eff",
            "mu_eff = G''/omega at the lowest omega",
            mu.clone(),
        )?;
        heat("heat_g_storage", "G' at the lowest omega", g1)?;
        heat("heat_sigma", "sigma", sigma.clone())?;
        write_contours(
            &ContourChart {
                title: format!("{}: contours of mu_eff and sigma{title_suffix}", map.name),
                x_label: ax.param.column().into(),
                x: ax.values.clone(),
                y_label: ay.param.column().into(),
                y: ay.values.clone(),
                fields: vec![
                    Field {
                        label: "mu_eff".into(),
                        z: mu,
                    },
                    Field {
                        label: "sigma".into(),
                        z: sigma,
                    },
                ],
                levels: 4,
            },
            &dir.join(format!("independence{suffix}")),
        )
        .map_err(|e| anyhow::anyhow!("plotting: {e}"))?;
    }
    write_csv_and_parquet(&point_rows, &dir.join("points"))?;
    let (px, py) = (ax.param.column(), ay.param.column());
    let jrows: Vec<Row> = jacobian
        .iter()
        .map(|(i, p, j, k)| {
            vec![
                ("point".to_string(), Value::from(*i)),
                (px.to_string(), p[0].into()),
                (py.to_string(), p[1].into()),
                (format!("dln_mu_dln_{px}"), j[0].into()),
                (format!("dln_mu_dln_{py}"), j[1].into()),
                (format!("dln_sigma_dln_{px}"), j[2].into()),
                (format!("dln_sigma_dln_{py}"), j[3].into()),
                ("condition_number".to_string(), (*k).into()),
            ]
        })
        .collect();
    if !jrows.is_empty() {
        write_csv_and_parquet(&jrows, &dir.join("jacobian"))?;
    }
    let finding = if interior == 0 {
        "The grid has no interior point: the Jacobian needs at least 3 values on each axis."
            .to_string()
    } else if jacobian.is_empty() {
        format!("None of the {interior} interior points has μ_eff and σ at it and its four neighbours (failed points), so no Jacobian could be formed.")
    } else if well.is_empty() {
        format!("At none of the {} interior points with a Jacobian is it well conditioned (κ < 10): over this grid μ_eff and σ cannot be set independently with {px} and {py}.", jacobian.len())
    } else {
        format!("Well conditioned (κ < 10), so μ_eff and σ can be set independently, at {} of {} interior points: {}.", well.len(), jacobian.len(), well.join("; "))
    };
    let cost = CostTotals::of(
        rows.iter()
            .map(|r| (r.particles, r.steps, r.wall_s, r.status != "ok")),
    );
    summary::write(
        dir,
        "map",
        Path::new(&record.file),
        map,
        &[],
        cost,
        json!({ "finding": finding, "points": points.len(), "failed_rows": rows.iter().filter(|r| r.status != "ok").count() }),
    )?;
    Ok(Assembled {
        rows,
        jacobian,
        finding,
    })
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
