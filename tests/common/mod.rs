//! Shared helpers for the integration tests: lattices with their pair lists.
#![allow(dead_code)]

pub mod refusal;
pub mod study_files;

use rheo::engine::domain::{PeriodicBox, Vect};
use rheo::engine::kernel::WendlandC4;
use rheo::engine::neighbours::{build_pairs, Pairs};
use rheo::scenes::lattice::lattice;

/// A periodic unit box with n^D lattice particles, optionally perturbed by `jitter`·L0
/// (deterministic pseudo-random), and its pairs for h = h_over_dx·L0, η² = eta2_over_h2·h².
pub struct Cloud<const D: usize> {
    pub domain: PeriodicBox<D>,
    pub pos: Vec<Vect<D>>,
    pub l0: f64,
    pub volume: f64,
    pub kernel: WendlandC4<D>,
    pub pairs: Pairs<D>,
}

pub fn cloud<const D: usize>(n: usize, h_over_dx: f64, eta2_over_h2: f64, jitter: f64) -> Cloud<D> {
    let domain = PeriodicBox::new(Vect::<D>::repeat(1.0));
    let (mut pos, l0) = lattice(&domain, [n; D]);
    let mut state = 0x9E3779B97F4A7C15u64;
    for r in pos.iter_mut() {
        for k in 0..D {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            r[k] += 2.0 * jitter * l0 * u;
        }
        *r = domain.wrap(r);
    }
    let kernel = WendlandC4::<D>::new(h_over_dx * l0);
    let mut pairs = Pairs::default();
    build_pairs(
        &domain,
        &kernel,
        eta2_over_h2 * kernel.h * kernel.h,
        &pos,
        &mut pairs,
    );
    let volume = domain.volume() / pos.len() as f64;
    Cloud {
        domain,
        pos,
        l0,
        volume,
        kernel,
        pairs,
    }
}

/// Relative L2 error ‖a − b‖ / ‖b‖.
pub fn rel_l2(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

/// Least-squares scale s minimising ‖a − s b‖: the operator's mean gain against the exact value.
pub fn gain(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    num / den
}

/// Parse and validate an experiment given as JSON text, as the files are (paths relative to
/// the current directory).
pub fn experiment(
    protocol: rheo::experiment::Protocol,
    text: &str,
) -> rheo::experiment::Experiment {
    let v: serde_json::Value = serde_json::from_str(text).expect("test JSON");
    protocol
        .parse(&v, "<test>", std::path::Path::new("."))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A droplet experiment from JSON text (static or oscillating by whether it has an
/// `oscillation` block).
pub fn droplet(text: &str) -> rheo::config::droplet::DropletExperiment {
    use rheo::experiment::{Experiment, Protocol};
    let p = if text.contains("\"oscillation\"") {
        Protocol::OscillatingDroplet
    } else {
        Protocol::StaticDroplet
    };
    match experiment(p, text) {
        Experiment::StaticDroplet(e) | Experiment::OscillatingDroplet(e) => e,
        _ => unreachable!(),
    }
}

/// Run `rheo ARGS` (the binary under test) from `dir` (or here).
pub fn rheo_in(dir: Option<&std::path::Path>, args: &[&str]) -> std::process::Output {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_rheo"));
    c.args(args);
    if let Some(d) = dir {
        c.current_dir(d);
    }
    c.output().expect("rheo runs")
}

/// Run `rheo ARGS`.
pub fn rheo(args: &[&str]) -> std::process::Output {
    rheo_in(None, args)
}

/// The typed summary of a results folder.
pub fn summary(dir: &std::path::Path) -> rheo::results::Summary {
    rheo::output::summary::read(dir).unwrap_or_else(|e| panic!("{e:#}"))
}

/// Absolute path of a bundled experiment file.
pub fn bundled(name: &str) -> String {
    format!("{}/experiments/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `rheo COMMAND FILE --quiet --out OUT [extra]`.
pub fn run(
    command: &str,
    file: &std::path::Path,
    out: &std::path::Path,
    extra: &[&str],
) -> std::process::Output {
    let mut args = vec![
        command,
        file.to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    rheo(&args)
}

/// The named columns of a CSV table, as numbers (NaN for empty cells).
pub fn columns(csv: &str, names: &[&str]) -> Vec<Vec<f64>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| {
            header
                .iter()
                .position(|h| h == n)
                .unwrap_or_else(|| panic!("no column {n}"))
        })
        .collect();
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            idx.iter()
                .map(|&k| cells[k].parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}
