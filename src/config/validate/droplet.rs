//! Refusals of the droplet protocols (static and oscillating): the drop, its box, its surface
//! tension and its perturbation.

use super::*;

/// Fewest particles across a drop's diameter that still resolve a curvature.
const MIN_PARTICLES_ACROSS: f64 = 10.0;

/// Validate a droplet experiment for the static or the oscillating protocol.
pub fn droplet(e: &DropletExperiment, oscillating: bool) -> Result<(), Refusal> {
    name(&e.name)?;
    dimension(e.dimension)?;
    positive("fluid.density", e.fluid.density)?;
    positive("fluid.viscosity", e.fluid.viscosity).map_err(|(f, r)| {
        (
            f,
            format!("{r}: a drop without viscosity runs away (its particle-scale capillary modes are undamped)"),
        )
    })?;
    if e.fluid.polymer.is_some() {
        return refuse(
            "fluid.polymer",
            "is not supported in droplet scenes: a free surface needs the polymer stress to vanish on it (zero traction), which the Dirichlet pressure condition does not impose",
        );
    }
    match e.surface_tension {
        SurfaceTensionConfig::None => {}
        SurfaceTensionConfig::Csf { sigma, .. } => non_negative("surface_tension.sigma", sigma)?,
        SurfaceTensionConfig::Pismf { gamma } | SurfaceTensionConfig::PismfEnergy { gamma } => {
            non_negative("surface_tension.gamma", gamma)?
        }
    }
    kernel(&e.kernel)?;
    let dr = &e.droplet;
    positive("droplet.spacing", dr.spacing)?;
    positive("droplet.box", dr.box_length)?;
    if dr.packing == Packing::Hexagonal && e.dimension != 2 {
        return refuse(
            "droplet.packing",
            "hexagonal is a 2D lattice; a 3D drop is cut from the cubic lattice (\"square\")",
        );
    }
    let support = 2.0 * e.kernel.h_over_dx * dr.spacing;
    // The cell list keys each cell of side 2h in 64 bits; the empty box costs nothing else.
    let cells = (dr.box_length / support).powi(e.dimension as i32);
    if cells > 4e18 {
        return refuse(
            "droplet.box",
            format!("{} spans (box / 2h)^{} = {cells:.3e} cells of the kernel's support, more than the cell list's 64-bit keys hold", dr.box_length, e.dimension),
        );
    }
    pif(&e.fluid.pif, support, dr.box_length)?;
    if let (true, Perturbation::Ellipse { amplitude, .. }) =
        (oscillating, e.oscillation.perturbation)
    {
        // Before the box test below, which 1 + ε enters: an ε of 1e300 is the amplitude's
        // fault, not the radius's.
        in_range("oscillation.perturbation.amplitude", amplitude, 0.0, 0.5)?;
    }
    // The drop's widest extent: an ellipse reaches R(1 + ε) along x.
    let stretch = match (oscillating, e.oscillation.perturbation) {
        (true, Perturbation::Ellipse { amplitude, .. }) => 1.0 + amplitude.abs(),
        _ => 1.0,
    };
    // The radius sets the resolution of a study's ladder (R/L0) even when `radii` lists the runs.
    positive("droplet.radius", dr.radius)?;
    let mut radii = vec![("droplet.radius".to_string(), dr.radius)];
    if oscillating && dr.radii.is_some() {
        return refuse(
            "droplet.radii",
            "lists a static study's radii; an oscillating drop has the one radius droplet.radius (leave radii out)",
        );
    }
    if !oscillating {
        if let Some(list) = &dr.radii {
            if list.is_empty() {
                return refuse(
                    "droplet.radii",
                    "needs at least one radius (or leave it out)",
                );
            }
            distinct("droplet.radii", list, |r| r)?;
            radii = list
                .iter()
                .enumerate()
                .map(|(k, &r)| (format!("droplet.radii[{k}]"), r))
                .collect();
        }
    }
    for (field, r) in &radii {
        positive(field, *r)?;
        let across = 2.0 * r / dr.spacing;
        if across < MIN_PARTICLES_ACROSS {
            return refuse(
                field.clone(),
                format!("gives {across:.1} particles across the drop (diameter / droplet.spacing); at least {MIN_PARTICLES_ACROSS} are needed to resolve its curvature"),
            );
        }
        let extent = 2.0 * r * stretch + 2.0 * support;
        if extent >= dr.box_length {
            return refuse(
                field.clone(),
                format!("is too large for the box: the drop and a kernel support on each side span {extent:.4e}, not less than droplet.box = {:.4e}, so the drop would touch its periodic image", dr.box_length),
            );
        }
    }
    free_surface(&e.free_surface)?;
    if oscillating {
        let o = &e.oscillation;
        if o.mode != 2 {
            return refuse(
                "oscillation.mode",
                format!("only mode 2 is supported (got {})", o.mode),
            );
        }
        match o.perturbation {
            Perturbation::Velocity { v0, r0 } => {
                positive("oscillation.perturbation.v0", v0)?;
                positive("oscillation.perturbation.r0", r0)?;
            }
            Perturbation::Ellipse {
                amplitude, angle, ..
            } => {
                in_range("oscillation.perturbation.amplitude", amplitude, 0.0, 0.5)?;
                if !(angle.is_finite() && angle.abs() <= 90.0) {
                    return refuse(
                        "oscillation.perturbation.angle",
                        format!("must lie in [-90, 90] degrees (got {angle})"),
                    );
                }
            }
        }
        match (o.duration, o.periods) {
            (Some(t), _) => positive("oscillation.duration", t)?,
            (None, Some(p)) => {
                positive("oscillation.periods", p)?;
                if !matches!(e.surface_tension, SurfaceTensionConfig::Csf { sigma, .. } if sigma > 0.0)
                {
                    return refuse(
                        "oscillation.duration",
                        "is required: without a prescribed σ > 0 there is no Rayleigh period to count `periods` in",
                    );
                }
            }
            (None, None) => {
                return refuse("oscillation.duration", "give `duration` or `periods`");
            }
        }
    } else {
        let q = &e.equilibrium;
        positive("equilibrium.duration", q.duration)?;
        in_range(
            "equilibrium.kinetic_energy_ratio",
            q.kinetic_energy_ratio,
            0.0,
            1.0,
        )?;
        in_range("equilibrium.average_fraction", q.average_fraction, 0.0, 1.0)?;
        if let Some(eps) = q.initial_ellipse {
            // Beyond 0.3 the axis ratio passes 1.7: no longer a small linear deformation.
            in_range("equilibrium.initial_ellipse", eps, 0.0, 0.3)?;
        }
        crate::config::film::validate_beside(e)?;
    }
    positive("checks.sigma_relative", e.checks.sigma_relative)?;
    positive("checks.relaxation_relative", e.checks.relaxation_relative)?;
    if let Some(p) = e.checks.period_relative {
        positive("checks.period_relative", p)?;
    }
    if let Some(d) = e.checks.damping_relative {
        positive("checks.damping_relative", d)?;
    }
    solver(&e.solver)?;
    moment_correction(&e.solver, true)?;
    periodic_only(&e.solver, true)?;
    output(&e.output)?;
    threads(e.threads)?;
    // The largest drop: a d-ball of its widest radius over the lattice cell.
    let d = e.dimension;
    let r_max = radii.iter().map(|r| r.1).fold(0.0, f64::max) * stretch;
    let ball = if d == 2 {
        std::f64::consts::PI * r_max * r_max
    } else {
        4.0 / 3.0 * std::f64::consts::PI * r_max.powi(3)
    };
    let n = ball / dr.spacing.powi(d as i32);
    let field = if oscillating || dr.radii.is_none() {
        "droplet.radius"
    } else {
        "droplet.radii"
    };
    memory::check(
        field,
        d,
        n,
        e.kernel.h_over_dx,
        concurrent(radii.len(), e.threads),
    )
}
