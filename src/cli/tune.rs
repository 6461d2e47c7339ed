//! `rheo tune`: find PIF parameters that give a target (μ_eff, σ). The assembled map is
//! interpolated (bilinear per cell, in log parameter where the axis is positive) for the best
//! guess; each real run then measures how far the interpolant is off there, and the next guess
//! searches the interpolant corrected by that ratio. The last run is the confirmation: the
//! map's SAOS and droplet protocols at the parameters found. A target outside the range the
//! map covers is reported as such, never extrapolated.

use super::map::{point_values, read_points, run_point, MapRecord, PointRecord};
use crate::config::map::{experiment_at, measurements, Param, Point};
use crate::config::study::CaseKind;
use crate::config::tune::{load_tune, PifTune};
use crate::output::summary::{self, Check, CostTotals};
use anyhow::{bail, Context, Result};
use rheo_analysis::table::{write_csv_and_parquet, Row, Value};
use serde::Serialize;
use serde_json::json;
use std::path::{Path, PathBuf};

/// One guess or run of the search.
#[derive(Clone, Debug, Serialize)]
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
    /// Wall time (s), runs only.
    pub wall_s: f64,
    /// Particles of the largest run and steps of all runs at this step.
    pub particles_steps: (usize, usize),
}

/// The map's two fields on its grid, for interpolation.
struct Surface {
    axes: [(Param, Vec<f64>); 2],
    log: [bool; 2],
    mu: Vec<Vec<Option<f64>>>,
    sigma: Vec<Vec<Option<f64>>>,
}

impl Surface {
    fn new(record: &MapRecord, recs: &[PointRecord]) -> Result<Self> {
        let g = &record.map.grid;
        if g.len() != 2 {
            bail!(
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

/// The outcome of `rheo tune`.
pub struct TuneOutcome {
    /// The tuning file.
    pub tune: PifTune,
    /// Axis names.
    pub axes: [Param; 2],
    /// The guesses and runs.
    pub steps: Vec<Step>,
    /// Why no run was made (a target outside the mapped range), if so.
    pub outside: Option<String>,
    /// Output folder.
    pub dir: PathBuf,
}

fn within(s: &Step, t: &PifTune) -> bool {
    s.diagnostic.is_none()
        && s.mu_eff
            .is_some_and(|m| (m / t.target.mu_eff - 1.0).abs() <= t.tolerance)
        && s.sigma
            .is_some_and(|x| (x / t.target.sigma - 1.0).abs() <= t.tolerance)
}

/// Run the tuning file at `path`.
pub fn run(path: &Path, out: Option<&Path>) -> Result<TuneOutcome> {
    let tune = load_tune(path)?;
    let (record, recs) = read_points(Path::new(&tune.map))?;
    let ms = measurements(&record.map.measure);
    let has = |k: CaseKind| ms.iter().any(|m| m.0 == k);
    if !has(CaseKind::Saos) || !(has(CaseKind::StaticDroplet) || has(CaseKind::OscillatingDroplet))
    {
        bail!(
            "{}: the map must measure saos and a droplet for rheo tune to confirm both μ_eff and σ",
            tune.map
        );
    }
    let surface = Surface::new(&record, &recs)?;
    let dir = super::results_folder(&tune.name, &tune.output, out);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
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
            wall_s: 0.0,
            particles_steps: (0, 0),
        });
        let pool = super::pool(tune.threads)?;
        let mut guess = (p, mu, sg);
        for k in 0..tune.refine_runs {
            let point = Point {
                index: 1_000_000 + k,
                params: vec![(axes[0], guess.0[0]), (axes[1], guess.0[1])],
            };
            let exps = ms
                .iter()
                .map(|(kind, m)| experiment_at(&record.map, *kind, m, &point))
                .collect::<Result<Vec<_>, _>>()?;
            let rec = pool.install(|| run_point(&record.map, &point, &exps, &dir));
            let (m, _, s) = point_values(&rec.rows);
            let failure = rec
                .rows
                .iter()
                .find(|r| r.status != "ok")
                .map(|r| r.diagnostic.clone());
            let step = Step {
                kind: format!("run {}", k + 1),
                params: guess.0,
                mu_eff: m,
                sigma: s,
                diagnostic: failure,
                wall_s: rec.rows.iter().map(|r| r.wall_s).sum(),
                particles_steps: (
                    rec.rows.iter().map(|r| r.particles).max().unwrap_or(0),
                    rec.rows.iter().map(|r| r.steps).sum(),
                ),
            };
            let done = within(&step, &tune);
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
    let o = TuneOutcome {
        tune,
        axes,
        steps,
        outside,
        dir,
    };
    write(&o, path)?;
    Ok(o)
}

fn write(o: &TuneOutcome, path: &Path) -> Result<()> {
    let t = &o.tune.target;
    let rows: Vec<Row> = o
        .steps
        .iter()
        .map(|s| {
            let f = |x: Option<f64>| Value::F64(x.unwrap_or(f64::NAN));
            vec![
                ("step".to_string(), s.kind.clone().into()),
                (o.axes[0].column().to_string(), s.params[0].into()),
                (o.axes[1].column().to_string(), s.params[1].into()),
                ("mu_eff".to_string(), f(s.mu_eff)),
                ("mu_eff_target".to_string(), t.mu_eff.into()),
                (
                    "mu_eff_error".to_string(),
                    f(s.mu_eff.map(|m| m / t.mu_eff - 1.0)),
                ),
                ("sigma".to_string(), f(s.sigma)),
                ("sigma_target".to_string(), t.sigma.into()),
                (
                    "sigma_error".to_string(),
                    f(s.sigma.map(|x| x / t.sigma - 1.0)),
                ),
                ("wall_s".to_string(), s.wall_s.into()),
                (
                    "diagnostic".to_string(),
                    s.diagnostic.clone().unwrap_or_default().into(),
                ),
            ]
        })
        .collect();
    if !rows.is_empty() {
        write_csv_and_parquet(&rows, &o.dir.join("tune"))?;
    }
    let last = o.steps.iter().rev().find(|s| s.kind.starts_with("run"));
    let mut checks = vec![
        Check::relative(
            "tune: confirmed mu_eff against the target",
            last.and_then(|s| s.mu_eff),
            t.mu_eff,
            o.tune.tolerance,
        ),
        Check::relative(
            "tune: confirmed sigma against the target",
            last.and_then(|s| s.sigma),
            t.sigma,
            o.tune.tolerance,
        ),
    ];
    if let Some(why) = &o.outside {
        checks = checks
            .into_iter()
            .map(|c| c.with_note(why.clone()))
            .collect();
    }
    let cost = CostTotals::of(
        o.steps
            .iter()
            .filter(|s| s.kind.starts_with("run"))
            .map(|s| {
                (
                    s.particles_steps.0,
                    s.particles_steps.1,
                    s.wall_s,
                    s.diagnostic.is_some(),
                )
            }),
    );
    let finding =
        match (&o.outside, last) {
            (Some(w), _) => w.clone(),
            (None, Some(s)) => {
                format!(
            "{} = {:.4e}, {} = {:.4e} gave mu_eff {} and sigma {} against the target ({}, {})",
            o.axes[0].column(), s.params[0], o.axes[1].column(), s.params[1],
            s.mu_eff.map_or("failed".into(), |m| format!("{m:.4e}")),
            s.sigma.map_or("failed".into(), |m| format!("{m:.4e}")),
            t.mu_eff, t.sigma
        )
            }
            (None, None) => "no run was made".into(),
        };
    summary::write(
        &o.dir,
        "tune",
        path,
        &o.tune,
        &checks,
        cost,
        json!({ "steps": o.steps, "finding": finding }),
    )
}

/// Print the search and the verdict.
pub fn print(o: &TuneOutcome) {
    let t = &o.tune.target;
    if let Some(w) = &o.outside {
        println!("{w}");
        return;
    }
    println!(
        "| step | {} | {} | mu_eff | error | sigma | error |",
        o.axes[0].column(),
        o.axes[1].column()
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for s in &o.steps {
        let e = |x: Option<f64>, r: f64| {
            x.map_or("—".into(), |x| format!("{:+.2}%", 100.0 * (x / r - 1.0)))
        };
        println!(
            "| {} | {:.4e} | {:.4e} | {} | {} | {} | {} |",
            s.kind,
            s.params[0],
            s.params[1],
            s.mu_eff.map_or("—".into(), |m| format!("{m:.4e}")),
            e(s.mu_eff, t.mu_eff),
            s.sigma.map_or("—".into(), |m| format!("{m:.4e}")),
            e(s.sigma, t.sigma),
        );
    }
    let ok = o.steps.last().is_some_and(|s| within(s, &o.tune));
    println!(
        "target (mu_eff {}, sigma {}) {} within {}%; results in {}",
        t.mu_eff,
        t.sigma,
        if ok { "REACHED" } else { "NOT reached" },
        100.0 * o.tune.tolerance,
        o.dir.display()
    );
}
