//! A map folder's point files turned into its table, heat maps, contours, Jacobian and summary.

use super::{point_values, read_points, MapRow, PointRecord};
use crate::config::map::Param;
use crate::output::summary::{self, CostTotals};
use anyhow::{Context, Result};
use rheo_analysis::contour::condition_number;
use rheo_analysis::heatmap::{write_contours, write_heatmap, ContourChart, Field, HeatMap};
use rheo_analysis::table::{write_csv_and_parquet, Row, Value};
use serde_json::json;
use std::path::Path;

/// What assembling produced.
pub struct Assembled {
    /// Rows of the long table.
    pub rows: Vec<MapRow>,
    /// One line per interior point: (point, parameters, J, condition number).
    pub jacobian: Vec<(usize, [f64; 2], [f64; 4], f64)>,
    /// The sentence naming the well-conditioned region.
    pub finding: String,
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
                    // A logarithmic sensitivity exists only for a positive property: a σ ≤ 0
                    // is no surface tension measured, not a small one.
                    (a > 0.0 && b > 0.0 && c > 0.0 && pc != 0.0)
                        .then(|| ((b - a) / c) / ((pb - pa) / pc.abs()))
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
    if jrows.is_empty() {
        // A Jacobian left by an earlier assembly of this folder would contradict the summary.
        for ext in ["csv", "parquet"] {
            let old = dir.join(format!("jacobian.{ext}"));
            if old.exists() {
                std::fs::remove_file(&old)
                    .with_context(|| format!("removing the stale {}", old.display()))?;
            }
        }
    } else {
        write_csv_and_parquet(&jrows, &dir.join("jacobian"))?;
    }
    let finding = if interior == 0 {
        "The grid has no interior point: the Jacobian needs at least 3 values on each axis."
            .to_string()
    } else if jacobian.is_empty() {
        format!("None of the {interior} interior points has a positive μ_eff and σ at it and at its four neighbours (failed points, or σ ≤ 0: no surface tension measured), so no Jacobian could be formed.")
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
