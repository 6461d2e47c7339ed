//! Will a run fit in memory? An estimate of the bytes a run needs, from its particle count and
//! its kernel's neighbour count, against what this machine has available now, so that a run
//! that cannot fit is refused by name before anything is allocated.

use std::f64::consts::PI;

/// Bytes per particle besides its neighbours (2D, 3D): positions, velocities, pressure, the
/// predictor's and projection's work vectors, gradients.
const BYTES_PER_PARTICLE: [f64; 2] = [900.0, 2000.0];

/// Bytes per neighbour pair (2D, 3D): the pair record (index, r_ij, W, ∇W, Laplacian weight),
/// the matrix entry and its share of the incomplete-Cholesky factor (up to 5× the pattern).
/// With the per-particle bytes this estimates 5.1 kB per particle in 2D at h = 1.5 L0 and
/// 22 kB in 3D; the peak resident memory measured was 3.9 kB per particle in 2D (the SAOS
/// bench box at 40 000 and 160 000 particles, h = 1.5 L0) and 17.4 kB in 3D (a 14 328-particle
/// drop): the estimate stays about 30% above what a run takes.
const BYTES_PER_PAIR: [f64; 2] = [150.0, 180.0];

/// Neighbours within the support 2h of a lattice particle: the volume of a d-ball of radius
/// 2h/L0.
pub fn neighbours(dim: usize, h_over_dx: f64) -> f64 {
    let r = 2.0 * h_over_dx;
    if dim == 2 {
        PI * r * r
    } else {
        4.0 / 3.0 * PI * r * r * r
    }
}

/// Estimated bytes of one run of `particles` particles.
pub fn bytes_needed(dim: usize, particles: f64, h_over_dx: f64) -> f64 {
    let k = usize::from(dim == 3);
    particles * (BYTES_PER_PARTICLE[k] + BYTES_PER_PAIR[k] * neighbours(dim, h_over_dx))
}

/// Memory available now (bytes): MemAvailable, and below a cgroup limit if there is one;
/// None where neither can be read.
pub fn available_bytes() -> Option<f64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| {
        t.lines()
            .find(|l| l.starts_with("MemAvailable:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kb| kb.parse::<f64>().ok())
            .map(|kb| kb * 1024.0)
    });
    let read = |p: &str| {
        std::fs::read_to_string(p)
            .ok()
            .and_then(|t| t.trim().parse::<f64>().ok())
    };
    let cgroup = read("/sys/fs/cgroup/memory.max")
        .map(|max| max - read("/sys/fs/cgroup/memory.current").unwrap_or(0.0));
    match (meminfo, cgroup) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// Human-readable bytes.
pub fn show(bytes: f64) -> String {
    const UNITS: [&str; 6] = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut x = bytes;
    let mut k = 0;
    while x >= 1000.0 && k + 1 < UNITS.len() {
        x /= 1000.0;
        k += 1;
    }
    if bytes >= 1e18 {
        format!("{bytes:.2e} B")
    } else {
        format!("{x:.1} {}", UNITS[k])
    }
}

/// Refuse `particles` (the count `field` gives, as a float so no product overflows) when
/// `concurrent` such runs at once would not fit in the memory available.
pub fn check(
    field: &str,
    dim: usize,
    particles: f64,
    h_over_dx: f64,
    concurrent: usize,
) -> Result<(), (String, String)> {
    let need = bytes_needed(dim, particles, h_over_dx) * concurrent.max(1) as f64;
    match available_bytes() {
        // A NaN or infinite need (an absurd count) is refused too.
        Some(have) if need.partial_cmp(&have) != Some(std::cmp::Ordering::Less) => Err((
            field.to_string(),
            format!(
                "gives {particles:.3e} particles{}, which need about {} ({} per particle with {:.0} neighbours); this machine has {} available",
                if concurrent > 1 {
                    format!(" in each of {concurrent} runs at once")
                } else {
                    String::new()
                },
                show(need),
                show(bytes_needed(dim, 1.0, h_over_dx)),
                neighbours(dim, h_over_dx),
                show(have)
            ),
        )),
        _ => Ok(()),
    }
}
