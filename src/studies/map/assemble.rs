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
    /// The Maxwell fit's modulus G over the point's frequencies.
    pub modulus: Grid,
    /// Condition number of ∂ln(μ_eff, σ)/∂ln(p1, p2) at interior points.
    pub kappa_mu: Grid,
    /// Condition number of ∂ln(G, σ)/∂ln(p1, p2) at interior points.
    pub kappa_modulus: Grid,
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

/// The Jacobians at one interior point: of (μ_eff, σ) and of (G, σ) against the two plane
/// parameters, each where its three fields are positive around the point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensitivity {
    /// Point index.
    pub point: usize,
    /// The two plane parameters' values.
    pub params: [f64; 2],
    /// ∂ln σ/∂ln p1, ∂ln σ/∂ln p2.
    pub sigma: [f64; 2],
    /// ∂ln μ_eff/∂ln p1, ∂ln μ_eff/∂ln p2.
    pub mu: Option<[f64; 2]>,
    /// ∂ln G/∂ln p1, ∂ln G/∂ln p2 (the Maxwell modulus).
    pub modulus: Option<[f64; 2]>,
    /// Condition number of the (μ_eff, σ) Jacobian.
    pub kappa_mu: Option<f64>,
    /// Condition number of the (G, σ) Jacobian.
    pub kappa_modulus: Option<f64>,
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

/// A Jacobian's condition number below this: the two properties can be set independently.
pub const WELL_CONDITIONED: f64 = 10.0;

/// Which condition number of a `Sensitivity`.
type KappaOf = fn(&Sensitivity) -> Option<f64>;

/// Median of the finite values (None if there are none).
fn median(mut v: Vec<f64>) -> Option<f64> {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    (!v.is_empty()).then(|| v[v.len() / 2])
}

/// The sentences the Jacobians come to: for each rheological property (μ_eff, the Maxwell G)
/// paired with σ, its condition numbers and where they are below 10; then what each
/// parameter moves (median logarithmic sensitivities) and the ranges the grid reaches.
fn answer(map: &PifMap, jacobian: &[Sensitivity], points: &[PointLine]) -> String {
    let (px, py) = (map.grid[0].param.column(), map.grid[1].param.column());
    let mut out = Vec::new();
    let pairs: [(&str, KappaOf); 2] = [
        ("mu_eff and sigma", |s| s.kappa_mu),
        ("the Maxwell modulus G and sigma", |s| s.kappa_modulus),
    ];
    for (what, kappa) in pairs {
        let ks: Vec<(f64, &Sensitivity)> = jacobian
            .iter()
            .filter_map(|s| kappa(s).map(|k| (k, s)))
            .collect();
        if ks.is_empty() {
            continue;
        }
        let (lo, hi) = ks.iter().fold((f64::INFINITY, 0.0f64), |(a, b), (k, _)| {
            (a.min(*k), b.max(*k))
        });
        let well: Vec<String> = ks
            .iter()
            .filter(|(k, _)| *k < WELL_CONDITIONED)
            .map(|(k, s)| {
                format!(
                    "{px} = {}, {py} = {} (κ = {k:.2})",
                    s.params[0], s.params[1]
                )
            })
            .collect();
        out.push(if well.is_empty() {
            format!("{what}: κ = {lo:.3}–{hi:.3} at the {} interior points, nowhere below 10: {px} and {py} cannot set them independently over this grid.", ks.len())
        } else {
            format!("{what}: κ = {lo:.3}–{hi:.3}; well conditioned (κ < 10), so they can be set independently with {px} and {py}, at {} of {} interior points: {}.", well.len(), ks.len(), well.join("; "))
        });
    }
    let m = |f: &dyn Fn(&Sensitivity) -> Option<f64>| {
        median(jacobian.iter().filter_map(f).collect()).map_or("—".into(), |x| format!("{x:+.3}"))
    };
    out.push(format!(
        "Median ∂ln/∂ln{px}, ∂ln/∂ln{py}: mu_eff {}, {}; G {}, {}; sigma {}, {}.",
        m(&|s| s.mu.map(|j| j[0])),
        m(&|s| s.mu.map(|j| j[1])),
        m(&|s| s.modulus.map(|j| j[0])),
        m(&|s| s.modulus.map(|j| j[1])),
        m(&|s| Some(s.sigma[0])),
        m(&|s| Some(s.sigma[1]))
    ));
    let range = |f: &dyn Fn(&PointLine) -> Option<f64>| {
        let v: Vec<f64> = points
            .iter()
            .filter_map(f)
            .filter(|x| x.is_finite())
            .collect();
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        if v.is_empty() {
            "—".to_string()
        } else {
            format!("{lo:.4e}–{hi:.4e}")
        }
    };
    out.push(format!(
        "Over the grid mu_eff spans {}, G {}, sigma {}.",
        range(&|p| p.values[0]),
        range(&|p| p.maxwell[0]),
        range(&|p| p.values[2])
    ));
    out.join(" ")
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
    let (mut planes, mut points, mut jacobian) = (Vec::new(), Vec::new(), Vec::new());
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
        let mut plane = Plane {
            slice,
            mu: grid(&|r| point_values(&r.rows).mu_eff),
            g_storage: grid(&|r| point_values(&r.rows).g_storage),
            sigma: grid(&|r| point_values(&r.rows).sigma),
            modulus: grid(&|r| point_values(&r.rows).modulus),
            kappa_mu: vec![vec![None; nx]; ny],
            kappa_modulus: vec![vec![None; nx]; ny],
        };
        for iy in 0..ny {
            for ix in 0..nx {
                if let Some(r) = at(ix, iy) {
                    let v = point_values(&r.rows);
                    let saos = r.rows.iter().find(|x| x.measurement == "saos");
                    points.push(PointLine {
                        index: r.point.index,
                        params: [ax.values[ix], ay.values[iy]],
                        values: [v.mu_eff, v.g_storage, v.sigma],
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
                let s = |f: &Grid| {
                    let d = |dx| sensitivity(f, &ax.values, &ay.values, ix, iy, dx);
                    d(true).zip(d(false)).map(|(a, b)| [a, b])
                };
                let Some(sigma) = s(&plane.sigma) else {
                    continue;
                };
                let (mu, modulus) = (s(&plane.mu), s(&plane.modulus));
                if mu.is_none() && modulus.is_none() {
                    continue;
                }
                let kappa = |r: Option<[f64; 2]>| {
                    r.map(|[a, b]| condition_number(a, b, sigma[0], sigma[1]))
                };
                let (kappa_mu, kappa_modulus) = (kappa(mu), kappa(modulus));
                plane.kappa_mu[iy][ix] = kappa_mu;
                plane.kappa_modulus[iy][ix] = kappa_modulus;
                jacobian.push(Sensitivity {
                    point: at(ix, iy).map_or(0, |r| r.point.index),
                    params: [ax.values[ix], ay.values[iy]],
                    sigma,
                    mu,
                    modulus,
                    kappa_mu,
                    kappa_modulus,
                });
            }
        }
        planes.push(plane);
    }
    let finding = if interior == 0 {
        "The grid has no interior point: the Jacobian needs at least 3 values on each axis."
            .to_string()
    } else if jacobian.is_empty() {
        format!("None of the {interior} interior points has a positive σ and a positive μ_eff or Maxwell G at it and at its four neighbours (failed points, or σ ≤ 0: no surface tension measured), so no Jacobian could be formed.")
    } else {
        answer(map, &jacobian, &points)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic 3×3 map over S and φ ∈ {1, 2, 4}: μ_eff constant, G = S φ^¼, σ = S φ^−½.
    /// At the centre the central-difference log sensitivities of f = p^k on {1, 2, 4} are
    /// (2^k − 2^−k)/1.5, so J_G = [[1, s(¼)], [1, s(−½)]] with s(k) that value, and μ's row is
    /// zero: its pair with σ is singular.
    #[test]
    fn jacobians_and_condition_numbers_of_a_synthetic_map() {
        let map: PifMap = serde_json::from_value(serde_json::json!({
            "name": "m",
            "pif": {"strength": 1.0, "range": 0.06, "ratio": 1.0},
            "grid": [{"param": "strength", "values": [1.0, 2.0, 4.0]},
                     {"param": "ratio", "values": [1.0, 2.0, 4.0]}],
            "measure": {}
        }))
        .unwrap();
        let recs: Vec<PointRecord> = map
            .points()
            .into_iter()
            .map(|p| {
                let (s, phi) = (p.params[0].1, p.params[1].1);
                let saos = MapRow {
                    point: p.index,
                    measurement: "saos".into(),
                    omega: Some(1.0),
                    mu_eff: Some(0.1),
                    maxwell_modulus: Some(s * phi.powf(0.25)),
                    status: "ok".into(),
                    ..Default::default()
                };
                let film = MapRow {
                    measurement: "film".into(),
                    sigma: Some(s * phi.powf(-0.5)),
                    ..saos.clone()
                };
                PointRecord {
                    point: p,
                    rows: vec![saos, film],
                }
            })
            .collect();
        let a = assemble(&map, &recs);
        assert_eq!(a.jacobian.len(), 1);
        let j = a.jacobian[0];
        let sens = |k: f64| (2f64.powf(k) - 2f64.powf(-k)) / 1.5;
        let close = |x: f64, y: f64| (x - y).abs() < 1e-12;
        let g = j.modulus.unwrap();
        assert!(close(g[0], 1.0) && close(g[1], sens(0.25)), "{g:?}");
        assert!(close(j.sigma[0], 1.0) && close(j.sigma[1], sens(-0.5)));
        assert_eq!(j.mu.unwrap(), [0.0, 0.0]);
        assert_eq!(j.kappa_mu, Some(f64::INFINITY));
        // κ of [[a, b], [c, d]]: the ratio of the singular values, from the eigenvalues of
        // JᵀJ, computed here on its own.
        let (a1, b1, c1, d1) = (1.0, sens(0.25), 1.0, sens(-0.5));
        let (t, det) = (a1 * a1 + b1 * b1 + c1 * c1 + d1 * d1, a1 * d1 - b1 * c1);
        let root = (t * t - 4.0 * det * det).sqrt();
        let kappa = ((t + root) / (t - root)).sqrt();
        assert!((j.kappa_modulus.unwrap() / kappa - 1.0).abs() < 1e-12);
        assert!(a.finding.contains("nowhere below 10"), "{}", a.finding);
        assert!(
            a.finding.contains(&format!("(κ = {kappa:.2})")),
            "{}",
            a.finding
        );
        assert_eq!(a.planes[0].kappa_modulus[1][1], j.kappa_modulus);
        assert_eq!(a.planes[0].kappa_modulus[0][0], None);
    }
}
