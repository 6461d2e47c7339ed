//! The rotational pressure: the pressure the Crank–Nicolson step is consistent with.
//!
//! The predictor solves (I − Δt ν L/2) u* = u^n + Δt ν L u^n/2 + Δt a without the pressure, and
//! the projection sets u^{n+1} = u* − Δt G p/ρ, so the viscous term acts on u* = u^{n+1} +
//! Δt G p/ρ. Written for u^{n+1}, the step is
//! (u^{n+1} − u^n)/Δt = ν L (u^{n+1} + u^n)/2 + a − G [p − (ν Δt/2) L p]/ρ,
//! with L G = G L (exact for the continuous operators, to the discretisation error for the
//! SPH ones). The pressure gradient the scheme applies is therefore that of
//! p − (ν Δt/2) L p, not of the PPE's p: an O(ν Δt ∇²p) error that makes the pressure first
//! order in time however accurate the velocity (Brown, Cortez & Minion 2001, J. Comput. Phys.
//! 168; the −ν∇·ũ/2 of the rotational incremental scheme, Timmermans, Minev & van de Vosse
//! 1996). Measured here it is not the only first-order term: with the correction the pressure
//! stays first order in time (README, "Rotational pressure"). With the one-solve projection L p = ρ D u*/Δt, so the correction is
//! −(μ/2) D u*, the rotational form's term; with the incremental projection L p also holds
//! the defect (L − D G) p̃, and after projection sweeps their corrections, which the matrix
//! product below includes either way. The velocity is not
//! touched: the projection has used p, and the corrected pressure is what the step's
//! observables (and the incremental projection's next prediction) see.

use super::Simulation;
use crate::engine::sparse::SymOp;
use rayon::prelude::*;

impl<const D: usize> Simulation<D> {
    /// Replace the projection's pressure p by p − (ν Δt/2) L p (pressure), with the step's
    /// matrix L (built at the step's positions) and `nu` the kinematic viscosity the
    /// Crank–Nicolson solve treated implicitly (length²/time).
    pub(super) fn rotate_pressure(&mut self, dt: f64, nu: f64) {
        let n = self.len();
        let w = &mut self.work;
        let op = SymOp {
            pattern: &w.pattern,
            val: &w.neg_lap,
        };
        // col is free after the projection (the defect and the sweeps are done with it).
        w.col.resize(n, 0.0);
        op.mul(&self.pressure, &mut w.col);
        // neg_lap holds −L, so p − (νΔt/2) L p = p + (νΔt/2) (−L p).
        let theta = 0.5 * nu * dt;
        self.pressure
            .par_iter_mut()
            .zip(&w.col)
            .for_each(|(p, neg_lap_p)| *p += theta * neg_lap_p);
    }
}
