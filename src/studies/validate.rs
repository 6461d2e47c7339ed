//! The validation set: every bundled experiment, the command that runs it, and the condition
//! for writing the committed report (a clean build at the checkout's commit).

use std::path::Path;

/// The bundled validation set: (command, experiment file), in the order they run; the tuning
/// reads the map written before it, and `bench` (no file) times the step last.
pub const BUNDLED: [(&str, &str); 34] = [
    ("sweep", "experiments/saos.json"),
    // The bundled sweep under the scheme before issue 16 (operators at x^n, the symmetric
    // viscous matrix alone), beside the default's, whose G″ the bundled file holds to 0.3%.
    ("sweep", "experiments/saos_previous_scheme.json"),
    ("sweep", "experiments/saos_3d.json"),
    ("sweep", "experiments/saos_oldroyd_b.json"),
    ("droplet", "experiments/droplet_static.json"),
    ("droplet", "experiments/droplet_static_3d.json"),
    ("droplet", "experiments/droplet_relaxation.json"),
    ("oscillate", "experiments/droplet_oscillating.json"),
    // The same drop released along the lattice's diagonal: the viscous operator's anisotropy.
    ("oscillate", "experiments/droplet_oscillating_45.json"),
    // The drop on the hexagonal lattice (isotropic fourth moments), stretched from the circle,
    // along x and at 30°: what of the error is left without the square lattice's anisotropy.
    ("oscillate", "experiments/droplet_oscillating_hex.json"),
    ("oscillate", "experiments/droplet_oscillating_hex_30.json"),
    ("oscillate", "experiments/droplet_adami.json"),
    ("oscillate", "experiments/droplet_oscillating_3d.json"),
    ("film", "experiments/film.json"),
    // Does PISMF add its σ to the PIF's? The film with both and each alone.
    ("film", "experiments/film_pif_pismf.json"),
    ("taylor-green", "experiments/taylor_green.json"),
    // The same vortex with each step's operators built at x^n + Δt u^n (issue 16, item 3).
    ("taylor-green", "experiments/taylor_green_advected.json"),
    ("converge", "experiments/convergence.json"),
    // Issue 16's ladder: N = 32…128, both lattice parities, h = 1.3 and 1.5 L0, the operators
    // at x^n and at x^n + Δt u^n (≈ 7 min), and the time-step ladder at 100² (≈ 6 min).
    ("converge", "experiments/convergence_taylor_green.json"),
    ("converge", "experiments/convergence_taylor_green_dt.json"),
    // The projection sweeps' Δt ladder: unshifted, one PPE solve against three (≈ 3 min).
    (
        "converge",
        "experiments/convergence_taylor_green_sweeps.json",
    ),
    (
        "converge",
        "experiments/convergence_taylor_green_time_order.json",
    ),
    (
        "converge",
        "experiments/convergence_taylor_green_time_order_errors.json",
    ),
    ("converge", "experiments/convergence_oldroyd_b.json"),
    // The 2D drop ladder R/L0 = 12–48 against the exact viscous theory, on the square lattice
    // and on the hexagonal one (≈ 40 min).
    ("converge", "experiments/convergence_droplet.json"),
    ("stability", "experiments/stability.json"),
    ("map", "experiments/pif_map.json"),
    // Is PIF's G′ a material property? The map's S and x2 at three resolutions and three
    // shifting coefficients.
    ("sweep", "experiments/pif_elasticity_L32.json"),
    ("sweep", "experiments/pif_elasticity_L48.json"),
    ("sweep", "experiments/pif_elasticity_L64.json"),
    ("sweep", "experiments/pif_elasticity_L48_shift1.json"),
    ("sweep", "experiments/pif_elasticity_L48_shift4.json"),
    ("tune", "experiments/pif_tune.json"),
    ("bench", ""),
];

/// Why `rheo validate` may not write a report from the checkout at `repo` (unless told to
/// anyway): its results would not name a clean commit.
pub fn refusal(repo: &Path) -> Option<String> {
    crate::provenance::unclean_reason(repo)
}
