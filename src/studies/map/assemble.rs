//! A map's point records reduced to its long table, its per-point fields on each plane of the
//! grid, the Jacobian of (μ_eff, σ) against the two plane parameters, the sentence they come
//! to, and the checks of its runs.

use super::point::{point_values, MapRow, PointRecord};
use crate::config::map::{Param, PifMap};
use crate::results::Check;
use rheo_analysis::contour::condition_number;

/// A field on a plane of the grid, `z[iy][ix]`; None where the point failed or has no value.
pub type Grid = Vec<Vec<Option<f64>>>;

/// One plane of the grid (the first two axes; a third axis gives one plane per value).
#[derive(Clone, Debug, PartialEq)]
pub struct Plane {
    /// The third axis and its value on this plane, if the map has one.
    pub slice: Option<(Param, f64)>,
    /// μ_eff at the lowest ω.
    pub mu: Grid,
    /// G′ at the lowest ω.
    pub g_storage: Grid,
    /// σ.
    pub sigma: Grid,
}

/// A point's values on its plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLine {
    /// Point index.
    pub index: usize,
    /// The two plane parameters' values.
    pub params: [f64; 2],
    /// μ_eff and G′ at the lowest ω, and σ.
    pub values: [Option<f64>; 3],
    /// The Maxwell fit over the point's frequencies: G, λ, η_s.
    pub maxwell: [Option<f64>; 3],
}

/// The Jacobian at one interior point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensitivity {
    /// Point index.
    pub point: usize,
    /// The two plane parameters' values.
    pub params: [f64; 2],
    /// ∂ln μ/∂ln p1, ∂ln μ/∂ln p2, ∂ln σ/∂ln p1, ∂ln σ/∂ln p2.
    pub jacobian: [f64; 4],
    /// Its condition number.
    pub condition_number: f64,
}

/// What a map comes to.
#[derive(Clone, Debug, PartialEq)]
pub struct Assembled {
    /// Rows of the long table.
    pub rows: Vec<MapRow>,
    /// One per plane.
    pub planes: Vec<Plane>,
    /// One line per point.
    pub points: Vec<PointLine>,
    /// Interior points with a Jacobian.
    pub jacobian: Vec<Sensitivity>,
    /// The sentence naming where μ_eff and σ can be set independently.
    pub finding: String,
    /// A check per point whose runs stopped (expected or not), and one for the rest.
    pub checks: Vec<Check>,
}

/// Relative sensitivity ∂ln f/∂ln p at (ix, iy) by central differences along x (`dx`) or y.
fn sensitivity(f: &Grid, x: &[f64], y: &[f64], ix: usize, iy: usize, dx: bool) -> Option<f64> {
    let (a, b, c) = if dx {
        (f[iy][ix - 1]?, f[iy][ix + 1]?, f[iy][ix]?)
    } else {
        (f[iy - 1][ix]?, f[iy + 1][ix]?, f[iy][ix]?)
    };
    let (pa, pb, pc) = if dx {
        (x[ix - 1], x[ix + 1], x[ix])
    } else {
        (y[iy - 1], y[iy + 1], y[iy])
    };
    // A logarithmic sensitivity exists only for a positive property: a σ ≤ 0 is no surface
    // tension measured, not a small one.
    (a > 0.0 && b > 0.0 && c > 0.0 && pc != 0.0).then(|| ((b - a) / c) / ((pb - pa) / pc.abs()))
}

/// The checks of a map's runs: each point whose runs stopped is a failure unless the file
/// expects it (then its expectation is met), each expected failure that ran is not met, and
/// one check says how many of the others completed.
pub fn checks(map: &PifMap, recs: &[PointRecord]) -> Vec<Check> {
    let mut out = Vec::new();
    let mut completed = 0;
    for r in recs {
        let failed: Vec<&MapRow> = r.rows.iter().filter(|x| x.status != "ok").collect();
        let name = format!(
            "map point {} ({})",
            r.point.index,
            r.point
                .params
                .iter()
                .map(|(k, v)| format!("{} = {v}", k.column()))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let what = failed
            .iter()
            .map(|x| format!("{}: {}", x.measurement, x.diagnostic))
            .collect::<Vec<_>>()
            .join("; ");
        match (map.expected_failure(&r.point), failed.is_empty()) {
            (Some(reason), stopped) => out.push(
                Check::holds(format!("{name}: its runs stop"), None, true, "").expected(
                    !stopped,
                    &if stopped {
                        format!("{reason}; every run completed")
                    } else {
                        format!("{reason}; {what}")
                    },
                ),
            ),
            (None, false) => out.push(Check::stopped(name, &what)),
            (None, true) => completed += 1,
        }
    }
    let others = recs
        .iter()
        .filter(|r| map.expected_failure(&r.point).is_none())
        .count();
    out.push(Check::holds(
        "map: the runs at every point not expected to stop completed",
        Some(completed as f64),
        completed == others,
        format!("{completed} of {others} points"),
    ));
    out
}

/// Assemble the map from its point records (every point present).
pub fn assemble(map: &PifMap, recs: &[PointRecord]) -> Assembled {
    let rows: Vec<MapRow> = recs.iter().flat_map(|r| r.rows.clone()).collect();
    let (ax, ay) = (&map.grid[0], &map.grid[1]);
    let slices: Vec<Option<(Param, f64)>> = match map.grid.get(2) {
        Some(a) => a.values.iter().map(|&v| Some((a.param, v))).collect(),
        None => vec![None],
    };
    let (nx, ny) = (ax.values.len(), ay.values.len());
    let (mut planes, mut points, mut jacobian, mut well) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut interior = 0;
    for slice in slices {
        let at = |ix: usize, iy: usize| {
            recs.iter().find(|r| {
                let p = &r.point.params;
                p[0].1 == ax.values[ix]
                    && p[1].1 == ay.values[iy]
                    && slice.is_none_or(|s| p[2].1 == s.1)
            })
        };
        let grid = |f: &dyn Fn(&PointRecord) -> Option<f64>| -> Grid {
            (0..ny)
                .map(|iy| (0..nx).map(|ix| at(ix, iy).and_then(f)).collect())
                .collect()
        };
        let plane = Plane {
            slice,
            mu: grid(&|r| point_values(&r.rows).0),
            g_storage: grid(&|r| point_values(&r.rows).1),
            sigma: grid(&|r| point_values(&r.rows).2),
        };
        for iy in 0..ny {
            for ix in 0..nx {
                if let Some(r) = at(ix, iy) {
                    let (m, g, s) = point_values(&r.rows);
                    let saos = r.rows.iter().find(|x| x.measurement == "saos");
                    points.push(PointLine {
                        index: r.point.index,
                        params: [ax.values[ix], ay.values[iy]],
                        values: [m, g, s],
                        maxwell: [
                            saos.and_then(|x| x.maxwell_modulus),
                            saos.and_then(|x| x.maxwell_relaxation_time),
                            saos.and_then(|x| x.maxwell_solvent_viscosity),
                        ],
                    });
                }
            }
        }
        for iy in 1..ny.saturating_sub(1) {
            for ix in 1..nx.saturating_sub(1) {
                interior += 1;
                let s = |f: &Grid, dx| sensitivity(f, &ax.values, &ay.values, ix, iy, dx);
                let j = [
                    s(&plane.mu, true),
                    s(&plane.mu, false),
                    s(&plane.sigma, true),
                    s(&plane.sigma, false),
                ];
                if let [Some(a), Some(b), Some(c), Some(d)] = j {
                    let k = condition_number(a, b, c, d);
                    if k < 10.0 {
                        well.push(format!(
                            "{} = {}, {} = {}",
                            ax.param.column(),
                            ax.values[ix],
                            ay.param.column(),
                            ay.values[iy]
                        ));
                    }
                    jacobian.push(Sensitivity {
                        point: at(ix, iy).map_or(0, |r| r.point.index),
                        params: [ax.values[ix], ay.values[iy]],
                        jacobian: [a, b, c, d],
                        condition_number: k,
                    });
                }
            }
        }
        planes.push(plane);
    }
    let (px, py) = (ax.param.column(), ay.param.column());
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
    Assembled {
        checks: checks(map, recs),
        rows,
        planes,
        points,
        jacobian,
        finding,
    }
}
