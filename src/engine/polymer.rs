//! An Oldroyd-B polymer stress τ carried by the particles (physics.md, "Maxwell / Oldroyd-B"):
//! τ + λ τ^∇ = η_p (L + Lᵀ), τ^∇ = Dτ/Dt − L·τ − τ·Lᵀ, L_ab = ∂u_a/∂x_b.
//!
//! Time integration is the trapezoidal rule on the coupled (u, τ) system, which needs no
//! elastic-wave time-step limit: with a = (2λ − Δt)/(2λ + Δt), b = Δt/(2λ + Δt),
//! c = 2λΔt/(2λ + Δt),
//!   τ^{n+1} = a τ^n + b η_p (D^n + D^{n+1}) + c UC^{n+½},   D = L + Lᵀ, UC = L·τ + τ·Lᵀ,
//! so τ^{n+½} = (2λ/(2λ+Δt))(τ^n + ½Δt UC) + ½ b η_p (D^n + D^{n+1}). In the momentum
//! equation its last part is ½ b η_p ∇²(u^n + u^{n+1}) (∇·D = ∇²u for a divergence-free
//! flow): it joins the Crank–Nicolson viscous solve as the extra viscosity b η_p, and the
//! rest is an explicit force. The upper-convected term is explicit in the force (UC^n) and
//! second order in τ (UC at the averaged L and a predicted τ). Scenes without a polymer carry
//! none of this.

use super::domain::Vect;
use super::neighbours::Pairs;
use super::operators::{corrected_velocity_gradient, tensor_divergence};
use nalgebra::SMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Oldroyd-B parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OldroydB {
    /// Polymer viscosity η_p (pressure·time).
    pub viscosity: f64,
    /// Relaxation time λ (time).
    pub relaxation_time: f64,
}

impl OldroydB {
    /// The part of the polymer that joins the implicit viscous solve at step Δt:
    /// η_p Δt/(2λ + Δt) (pressure·time).
    pub fn implicit_viscosity(&self, dt: f64) -> f64 {
        self.viscosity * dt / (2.0 * self.relaxation_time + dt)
    }
}

type Tensor<const D: usize> = SMatrix<f64, D, D>;

/// The polymer stress of every particle and the work arrays of its update.
#[derive(Debug)]
pub(super) struct PolymerState<const D: usize> {
    pub(super) model: OldroydB,
    /// τ (pressure), one per particle.
    pub(super) tau: Vec<Tensor<D>>,
    /// L at the start of the step.
    grad_n: Vec<Tensor<D>>,
    /// L at the end of the step.
    grad_next: Vec<Tensor<D>>,
    /// The explicit stress whose divergence is the force, then scratch.
    work: Vec<Tensor<D>>,
    /// Its divergence.
    div: Vec<Vect<D>>,
}

fn upper_convected<const D: usize>(l: &Tensor<D>, tau: &Tensor<D>) -> Tensor<D> {
    l * tau + tau * l.transpose()
}

impl<const D: usize> PolymerState<D> {
    /// A polymer at rest (τ = 0) for `n` particles.
    pub(super) fn new(model: OldroydB, n: usize) -> Self {
        Self {
            model,
            tau: vec![Tensor::<D>::zeros(); n],
            grad_n: Vec::new(),
            grad_next: Vec::new(),
            work: Vec::new(),
            div: Vec::new(),
        }
    }

    /// Start of a step of size `dt`: L^n from `vel`, and the explicit polymer acceleration
    /// ∇·[(2λ/(2λ+Δt))(τ^n + ½Δt UC^n)]/ρ added to `acc`. `correction` holds the kernel-gradient
    /// corrections L_i.
    pub(super) fn begin(
        &mut self,
        pairs: &Pairs<D>,
        volume: f64,
        correction: &[Tensor<D>],
        vel: &[Vect<D>],
        (dt, density): (f64, f64),
        acc: &mut [Vect<D>],
    ) {
        let n = vel.len();
        let lam = self.model.relaxation_time;
        self.grad_n.resize(n, Tensor::<D>::zeros());
        corrected_velocity_gradient(pairs, volume, correction, vel, &mut self.grad_n);
        let k = 2.0 * lam / (2.0 * lam + dt);
        self.work.clear();
        self.work.extend(
            self.tau
                .iter()
                .zip(&self.grad_n)
                .map(|(t, l)| (t + upper_convected(l, t) * (0.5 * dt)) * k),
        );
        self.div.resize(n, Vect::<D>::zeros());
        tensor_divergence(pairs, volume, correction, &self.work, &mut self.div);
        acc.par_iter_mut()
            .zip(&self.div)
            .for_each(|(a, d)| *a += d / density);
    }

    /// End of the step: τ^{n+1} from L^{n+1} of the new velocities `vel`.
    pub(super) fn end(
        &mut self,
        pairs: &Pairs<D>,
        volume: f64,
        correction: &[Tensor<D>],
        vel: &[Vect<D>],
        dt: f64,
    ) {
        let n = vel.len();
        self.grad_next.resize(n, Tensor::<D>::zeros());
        corrected_velocity_gradient(pairs, volume, correction, vel, &mut self.grad_next);
        let (lam, eta) = (self.model.relaxation_time, self.model.viscosity);
        let a = (2.0 * lam - dt) / (2.0 * lam + dt);
        let b = dt / (2.0 * lam + dt);
        let c = 2.0 * lam * dt / (2.0 * lam + dt);
        let (gn, gm) = (&self.grad_n, &self.grad_next);
        self.tau.par_iter_mut().enumerate().for_each(|(i, t)| {
            let d = gn[i] + gn[i].transpose() + gm[i] + gm[i].transpose();
            let linear = *t * a + d * (b * eta);
            // Predict τ^{n+1} with UC^n, then take UC at the step's mid-point.
            let predicted = linear + upper_convected(&gn[i], t) * c;
            let l_mid = (gn[i] + gm[i]) * 0.5;
            let t_mid = (*t + predicted) * 0.5;
            *t = linear + upper_convected(&l_mid, &t_mid) * c;
        });
    }
}
