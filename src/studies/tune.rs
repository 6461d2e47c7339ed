//! Tuning: find PIF parameters that give a target (μ_eff, σ). The assembled map is
//! interpolated (bilinear per cell, in log parameter where the axis is positive) for the best
//! guess; each real run then measures how far the interpolant is off there, and the next guess
//! searches the interpolant corrected by that ratio. The last run is the confirmation: the
//! map's SAOS and droplet protocols at the parameters found. A target outside the range the
//! map covers is an answer ("outside the map"), never extrapolated.

use super::map::{point_values, run_point, MapRecord, PointRecord};
use crate::config::map::{experiment_at, measurements, Param, Point};
use crate::config::tune::PifTune;
use crate::experiment::Protocol;
use crate::protocols::RunContext;
use crate::results::{Check, Cost, Verdict};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One guess or run of the search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// `interpolated` (from the map) or `run k` (a real run); the last run is the confirmation.
    pub kind: String,
    /// Values of the two axes.
    pub params: [f64; 2],
    /// μ_eff (pressure·time).
    pub mu_eff: Option<f64>,
    /// σ.
    pub sigma: Option<f64>,
    /// Failure diagnostic of a run.
    pub diagnostic: Option<String>,
    /// What the run cost (none for an interpolated guess).
    pub cost: Cost,
}

/// The map's two fields on its grid, for interpolation.
struct Surface {
    axes: [(Param, Vec<f64>); 2],
    log: [bool; 2],
    mu: Vec<Vec<Option<f64>>>,
    sigma: Vec<Vec<Option<f64>>>,
}

impl Surface {
    fn new(record: &MapRecord, recs: &[PointRecord]) -> anyhow::Result<Self> {
        let g = &record.map.grid;
        if g.len() != 2 {
            anyhow::bail!(
                "rheo tune searches two-parameter maps; this map has {} axes",
                g.len()
            );
        }
        let axes = [
            (g[0].param, g[0].values.clone()),
            (g[1].param, g[1].values.clone()),
        ];
        let log = [0, 1].map(|k| axes[k].1.iter().all(|v| *v > 0.0));
        let at = |ix: usize, iy: usize, f: usize| {
            recs.iter()
                .find(|r| {
                    r.point.params[0].1 == axes[0].1[ix] && r.point.params[1].1 == axes[1].1[iy]
                })
                .and_then(|r| {
                    let (m, _, s) = point_values(&r.rows);
                    if f == 0 {
                        m
                    } else {
                        s
                    }
                })
        };
        let grid = |f| {
            (0..axes[1].1.len())
                .map(|iy| (0..axes[0].1.len()).map(|ix| at(ix, iy, f)).collect())
                .collect()
        };
        Ok(Self {
            mu: grid(0),
            sigma: grid(1),
            axes,
            log,
        })
    }

    fn coord(&self, k: usize, v: f64) -> f64 {
        if self.log[k] {
            v.ln()
        } else {
            v
        }
    }

    fn value(&self, k: usize, c: f64) -> f64 {
        if self.log[k] {
            c.exp()
        } else {
            c
        }
    }

    fn range(z: &[Vec<Option<f64>>]) -> Option<(f64, f64)> {
        let v: Vec<f64> = z
            .iter()
            .flatten()
            .flatten()
            .copied()
            .filter(|x| x.is_finite())
            .collect();
        (!v.is_empty()).then(|| {
            v.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                })
        })
    }

    /// The parameters minimising the relative misfit to `target` of the interpolant times
    /// `bias` (achieved/interpolated from the last run), with the interpolated values.
    fn search(&self, target: (f64, f64), bias: (f64, f64)) -> Option<([f64; 2], f64, f64, f64)> {
        let (xs, ys) = (&self.axes[0].1, &self.axes[1].1);
        let mut best: Option<([f64; 2], f64, f64, f64)> = None;
        let n = 40;
        for iy in 0..ys.len().saturating_sub(1) {
            for ix in 0..xs.len().saturating_sub(1) {
                let corners = |z: &Vec<Vec<Option<f64>>>| -> Option<[f64; 4]> {
                    Some([
                        z[iy][ix]?,
                        z[iy][ix + 1]?,
                        z[iy + 1][ix]?,
                        z[iy + 1][ix + 1]?,
                    ])
                };
                let (Some(m), Some(s)) = (corners(&self.mu), corners(&self.sigma)) else {
                    continue;
                };
                let (cx0, cx1) = (self.coord(0, xs[ix]), self.coord(0, xs[ix + 1]));
                let (cy0, cy1) = (self.coord(1, ys[iy]), self.coord(1, ys[iy + 1]));
                for a in 0..=n {
                    for b in 0..=n {
                        let (u, v) = (a as f64 / n as f64, b as f64 / n as f64);
                        let bil = |c: [f64; 4]| {
                            c[0] * (1.0 - u) * (1.0 - v)
                                + c[1] * u * (1.0 - v)
                                + c[2] * (1.0 - u) * v
                                + c[3] * u * v
                        };
                        let (mu, sg) = (bil(m) * bias.0, bil(s) * bias.1);
                        let miss = (mu / target.0 - 1.0).powi(2) + (sg / target.1 - 1.0).powi(2);
                        if best.is_none_or(|b| miss < b.3) {
                            let p = [
                                self.value(0, cx0 + u * (cx1 - cx0)),
                                self.value(1, cy0 + v * (cy1 - cy0)),
                            ];
                            best = Some((p, mu, sg, miss));
                        }
                    }
                }
            }
        }
        best
    }
}

/// What a tuning produced.
pub struct Tuned {
    /// Axis names.
    pub axes: [Param; 2],
    /// The guesses and runs.
    pub steps: Vec<Step>,
    /// Why no run was made (a target outside the mapped range), if so.
    pub outside: Option<String>,
    /// The checks: both properties of the confirmation run against the target.
    pub checks: Vec<Check>,
    /// The sentence the search comes to.
    pub finding: String,
}

fn within(s: &Step, t: &PifTune) -> bool {
    s.diagnostic.is_none()
        && s.mu_eff
            .is_some_and(|m| (m / t.target.mu_eff - 1.0).abs() <= t.tolerance)
        && s.sigma
            .is_some_and(|x| (x / t.target.sigma - 1.0).abs() <= t.tolerance)
}

/// Whether the search's last step reached the target within the tolerance.
pub fn reached(t: &PifTune, steps: &[Step]) -> bool {
    steps.last().is_some_and(|s| within(s, t))
}

/// Search the assembled map `record`/`recs` for `tune`'s target and confirm it by real runs
/// (their experiments resolve against the map's folder `record.base`).
pub fn run(
    tune: &PifTune,
    record: &MapRecord,
    recs: &[PointRecord],
    ctx: &RunContext<'_>,
) -> anyhow::Result<Tuned> {
    let ms = measurements(&record.map.measure);
    let has = |k: Protocol| ms.iter().any(|m| m.0 == k);
    if !has(Protocol::Saos) || !(has(Protocol::StaticDroplet) || has(Protocol::OscillatingDroplet))
    {
        anyhow::bail!(
            "{}: the map must measure saos and a droplet for rheo tune to confirm both μ_eff and σ",
            tune.map
        );
    }
    let surface = Surface::new(record, recs)?;
    let axes = [surface.axes[0].0, surface.axes[1].0];
    let target = (tune.target.mu_eff, tune.target.sigma);
    let mut steps = Vec::new();
    let mut outside = None;
    let ranges = (Surface::range(&surface.mu), Surface::range(&surface.sigma));
    let inside = |r: Option<(f64, f64)>, v: f64| r.is_some_and(|(a, b)| a <= v && v <= b);
    if !inside(ranges.0, target.0) || !inside(ranges.1, target.1) {
        let show = |r: Option<(f64, f64)>| {
            r.map_or("none".to_string(), |(a, b)| format!("[{a:.4e}, {b:.4e}]"))
        };
        outside = Some(format!(
            "the target (mu_eff {}, sigma {}) is outside the mapped region: mu_eff spans {}, sigma spans {}; map a wider grid instead of extrapolating",
            target.0, target.1, show(ranges.0), show(ranges.1)
        ));
    } else if let Some((p, mu, sg, _)) = surface.search(target, (1.0, 1.0)) {
        steps.push(Step {
            kind: "interpolated".into(),
            params: p,
            mu_eff: Some(mu),
            sigma: Some(sg),
            diagnostic: None,
            cost: Cost::default(),
        });
        let base = Path::new(&record.base);
        let mut guess = (p, mu, sg);
        for k in 0..tune.refine_runs {
            let point = Point {
                index: 1_000_000 + k,
                params: vec![(axes[0], guess.0[0]), (axes[1], guess.0[1])],
            };
            let exps = ms
                .iter()
                .map(|(kind, m)| experiment_at(&record.map, base, *kind, m, &point))
                .collect::<Result<Vec<_>, _>>()?;
            let rec = run_point(&record.map, &point, &exps, ctx);
            let (m, _, s) = point_values(&rec.rows);
            let step = Step {
                kind: format!("run {}", k + 1),
                params: guess.0,
                mu_eff: m,
                sigma: s,
                diagnostic: rec
                    .rows
                    .iter()
                    .find(|r| r.status != "ok")
                    .map(|r| r.diagnostic.clone()),
                cost: Cost::sum(rec.rows.iter().map(|r| r.cost)),
            };
            let done = within(&step, tune);
            steps.push(step);
            eprintln!("tune: run {} at {:?}", k + 1, guess.0);
            if done || k + 1 == tune.refine_runs {
                break;
            }
            // The interpolant was off by achieved/interpolated here: search it corrected.
            let (Some(m), Some(s)) = (m, s) else { break };
            let bias = (m / guess.1, s / guess.2);
            match surface.search(target, bias) {
                Some((p, mu, sg, _)) => guess = (p, mu / bias.0, sg / bias.1),
                None => break,
            }
        }
    }
    let t = &tune.target;
    let last = steps.iter().rev().find(|s| s.kind.starts_with("run"));
    let checks = match &outside {
        Some(why) => vec![Check::judged(
            "tune: the target against the mapped range",
            None,
            Verdict::Answer,
            format!("outside the map: {why}"),
        )],
        None => vec![
            Check::relative(
                "tune: confirmed mu_eff against the target",
                last.and_then(|s| s.mu_eff),
                t.mu_eff,
                tune.tolerance,
            ),
            Check::relative(
                "tune: confirmed sigma against the target",
                last.and_then(|s| s.sigma),
                t.sigma,
                tune.tolerance,
            ),
        ],
    };
    let finding = match (&outside, last) {
        (Some(w), _) => format!("Outside the map: {w}"),
        (None, Some(s)) => format!(
            "{} = {:.4e}, {} = {:.4e} gave mu_eff {} and sigma {} against the target ({}, {})",
            axes[0].column(),
            s.params[0],
            axes[1].column(),
            s.params[1],
            s.mu_eff.map_or("failed".into(), |m| format!("{m:.4e}")),
            s.sigma.map_or("failed".into(), |m| format!("{m:.4e}")),
            t.mu_eff,
            t.sigma
        ),
        (None, None) => "no run was made".into(),
    };
    Ok(Tuned {
        axes,
        steps,
        outside,
        checks,
        finding,
    })
}
