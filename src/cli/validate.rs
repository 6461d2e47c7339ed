//! `rheo validate`: every bundled experiment (sweep, droplets, Taylor–Green, convergence,
//! stability, PIF map and tuning), one after another, into `reports/`; the report
//! is written afterwards by the caller. A protocol that errors is reported and the rest go on.

use anyhow::Result;
use std::path::Path;

/// The bundled validation set: (command, experiment file).
pub const BUNDLED: [(&str, &str); 8] = [
    ("sweep", "experiments/saos.json"),
    ("droplet", "experiments/droplet_static.json"),
    ("oscillate", "experiments/droplet_oscillating.json"),
    ("taylor-green", "experiments/taylor_green.json"),
    ("converge", "experiments/convergence.json"),
    ("stability", "experiments/stability.json"),
    ("map", "experiments/pif_map.json"),
    // Reads the map just written.
    ("tune", "experiments/pif_tune.json"),
];

/// Run one bundled experiment with the named command; Ok(false) when it ran but a run failed.
pub fn run_one(command: &str, file: &Path) -> Result<bool> {
    Ok(match command {
        "sweep" => {
            let o = super::sweep::run(file, None, true)?;
            super::sweep::print(&file.display().to_string(), &o);
            o.rows.iter().all(|r| r.run.failure.is_none())
        }
        "droplet" => {
            let o = super::droplet::run(file, None)?;
            super::droplet::print(&o);
            o.runs.iter().all(|r| r.failure.is_none())
        }
        "oscillate" => {
            let o = super::oscillate::run(file, None)?;
            super::oscillate::print(&o);
            o.run.failure.is_none()
        }
        "taylor-green" => {
            let o = super::taylor_green::run(file, None)?;
            super::taylor_green::print(&o);
            o.run.failure.is_none()
        }
        "converge" => {
            let o = super::converge::run(file, None)?;
            super::converge::print(&o);
            o.points.iter().all(|p| p.failure.is_none())
        }
        "stability" => {
            let o = super::stability::run(file, None)?;
            super::stability::print(&o);
            true
        }
        "map" => {
            let o = super::map::run(file, None, None, false)?;
            super::map::print(&o);
            true
        }
        "tune" => {
            let o = super::tune::run(file, None)?;
            super::tune::print(&o);
            o.outside.is_none()
        }
        other => anyhow::bail!("unknown bundled command `{other}`"),
    })
}

/// Run the bundled set; true when every run of every experiment finished.
pub fn run() -> Result<bool> {
    let mut all = true;
    for (command, file) in BUNDLED {
        let clock = std::time::Instant::now();
        println!("== rheo {command} {file}");
        match run_one(command, Path::new(file)) {
            Ok(ok) => all &= ok,
            Err(e) => {
                eprintln!("error: {file}: {e:#}");
                all = false;
            }
        }
        println!("   ({:.1} s)", clock.elapsed().as_secs_f64());
    }
    Ok(all)
}
