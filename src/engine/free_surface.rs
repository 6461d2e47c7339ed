//! Free-surface detection by Shepard deficiency (physics.md, "ISPH step"), the outward surface
//! normal, and the near-surface band in which shifting must stay tangential.

use super::domain::Vect;
use super::neighbours::Pairs;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Free-surface treatment of a scene that has one (a droplet); periodic boxes have none.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FreeSurface {
    /// A particle whose Shepard sum Σ_j V W_ij falls below this is on the surface (dimensionless).
    pub threshold: f64,
    /// A surface particle stays on the surface until its Shepard sum exceeds `threshold` plus
    /// this band (dimensionless): without it a particle hovering at the threshold flips its
    /// PPE row between Dirichlet and interior every few steps, and each flip kicks its pressure.
    pub hysteresis: f64,
    /// Use the renormalised gradient L_i Σ V (p_j − p_i) ∇W for the pressure (exact for linear
    /// fields on a truncated support).
    pub corrected_gradient: bool,
    /// Where the surface pressure condition holds: at the surface particles' centres, or at
    /// the fluid's edge half a spacing beyond them.
    pub pressure_at: PressureAt,
}

/// The position of the free-surface pressure condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PressureAt {
    /// p_s = p_edge on the surface particles: the condition sits half a spacing inside the
    /// fluid, a first-order radius error of L0/2.
    #[default]
    Centres,
    /// p_s = p_edge + (L0/2) n̂_in·∇p: the edge value carried to the particle by a first-order
    /// Taylor step along the inward normal, with the previous step's corrected ∇p (exact for
    /// a linear pressure; a static drop has ∇p = 0 and is unchanged).
    Edge,
}

/// The default hysteresis band of the surface flag (dimensionless Shepard sum): it stays below
/// the second lattice layer's Shepard sum (≥ 0.946 at h = 1.5 L0), so a settled drop flags no
/// extra layer. Measured on the Adami drop under 10⁻⁹ changes of V0: the damping error spreads
/// over −3…−30% without it and −4.7…−7.9% with it; bands of 0.05 and 0.1 reach the second
/// layer and shorten the period by a further 0.3–0.9%.
pub const HYSTERESIS: f64 = 0.03;

impl Default for FreeSurface {
    fn default() -> Self {
        Self {
            threshold: 0.9,
            hysteresis: HYSTERESIS,
            corrected_gradient: true,
            pressure_at: PressureAt::Centres,
        }
    }
}

/// Carry the edge value of the surface pressure to the surface particles' centres half a
/// spacing inside (`PressureAt::Edge`): p_s += δ ρ n̂_in·(∇p/ρ), `grad_p` being the previous
/// step's ∇p/ρ and `normal` the Shepard gradients (pointing into the fluid).
pub fn pressure_to_centres<const D: usize>(
    p_surface: &mut [f64],
    surface: &[bool],
    normal: &[Vect<D>],
    grad_p: &[Vect<D>],
    half_spacing: f64,
    density: f64,
) {
    p_surface
        .par_iter_mut()
        .zip(surface)
        .zip(normal)
        .zip(grad_p)
        .for_each(|(((p, &s), g), gp)| {
            let gn = g.norm();
            if s && gn > 0.0 {
                *p += half_spacing * density * (g / gn).dot(gp);
            }
        });
}

/// Surface flags from Shepard sums: below `threshold` a particle is on the surface; one that
/// was on the surface at the previous call (`surface` holds its flags) stays there until its sum
/// reaches `threshold + hysteresis`. The first call (flags of another length) has no history.
pub fn detect(shepard: &[f64], threshold: f64, hysteresis: f64, surface: &mut Vec<bool>) {
    if surface.len() == shepard.len() {
        surface
            .iter_mut()
            .zip(shepard)
            .for_each(|(f, &s)| *f = s < threshold || (*f && s < threshold + hysteresis));
        return;
    }
    surface.clear();
    surface.extend(shepard.iter().map(|&s| s < threshold));
}

/// Particles that are on the surface or have a surface neighbour: the band where a Fickian shift
/// would push particles out of the fluid.
pub fn near_surface<const D: usize>(pairs: &Pairs<D>, surface: &[bool], band: &mut Vec<bool>) {
    band.clear();
    band.resize(surface.len(), false);
    band.par_iter_mut().enumerate().for_each(|(i, b)| {
        *b = surface[i] || pairs.range(i).any(|a| surface[pairs.j[a] as usize]);
    });
}

/// Gradient of the Shepard sum, Σ_j V ∇_i W_ij (1/length): zero inside, pointing into the fluid
/// near the surface. The outward unit normal is its negative, normalised.
pub fn shepard_gradient<const D: usize>(pairs: &Pairs<D>, volume: f64, out: &mut Vec<Vect<D>>) {
    out.clear();
    out.resize(pairs.len(), Vect::<D>::zeros());
    out.par_iter_mut().enumerate().for_each(|(i, g)| {
        *g = pairs.grad[pairs.range(i)].iter().sum::<Vect<D>>() * volume;
    });
}

/// Count of particles with no neighbour at all (they have left the fluid).
pub fn isolated<const D: usize>(pairs: &Pairs<D>) -> usize {
    (0..pairs.len())
        .filter(|&i| pairs.range(i).is_empty())
        .count()
}

/// Carry the normal part of the body-force acceleration of surface particles as a pressure.
///
/// A surface particle's PPE row is a Dirichlet condition, so nothing balances a body force
/// pushing it along the normal: measured, such forces throw the outer layer into the drop. The
/// normal part goes instead into `p_surface` as the traction it exerts on the particle's face,
/// ρ V (−a·n̂)/L0^(d−1) (`mass_per_face` = ρ V / L0^(d−1)); only the tangential part stays.
/// `normal` holds the Shepard gradients, which point into the fluid.
pub fn carry_normal_forces<const D: usize>(
    acc: &mut [Vect<D>],
    p_surface: &mut [f64],
    surface: &[bool],
    normal: &[Vect<D>],
    mass_per_face: f64,
) {
    acc.par_iter_mut()
        .zip(p_surface)
        .zip(surface)
        .zip(normal)
        .for_each(|(((a, p), &s), g)| {
            let gn = g.norm();
            if s && gn > 0.0 {
                let inward = g / gn;
                let an = a.dot(&inward);
                *p += mass_per_face * an;
                *a -= inward * an;
            }
        });
}

#[cfg(test)]
mod tests {
    use super::detect;

    #[test]
    fn a_surface_flag_is_released_only_above_the_band() {
        let mut flags = Vec::new();
        // No history: the threshold alone decides.
        detect(&[0.89, 0.91, 0.95], 0.9, 0.03, &mut flags);
        assert_eq!(flags, [true, false, false]);
        // The first particle rises into the band: it stays on the surface; the second,
        // interior, is not pulled onto it by the band.
        detect(&[0.92, 0.92, 0.95], 0.9, 0.03, &mut flags);
        assert_eq!(flags, [true, false, false]);
        // Above threshold + band it is released.
        detect(&[0.931, 0.92, 0.89], 0.9, 0.03, &mut flags);
        assert_eq!(flags, [false, false, true]);
        // Without a band the threshold alone decides at every call.
        detect(&[0.92, 0.92, 0.899], 0.9, 0.0, &mut flags);
        assert_eq!(flags, [false, false, true]);
    }
}
