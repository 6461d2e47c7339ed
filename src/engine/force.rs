//! The explicit force terms of the predictor, behind one trait the engine calls once per step
//! for the whole fluid. Models live in `physics/`; the engine knows only this interface.

use super::domain::{Tensor, Vect};
use super::kernel::WendlandC4;
use super::neighbours::Pairs;

/// What a force model may read at the start of a step.
pub struct ForceContext<'a, const D: usize> {
    /// Positions (length).
    pub pos: &'a [Vect<D>],
    /// Velocities (length/time).
    pub vel: &'a [Vect<D>],
    /// Neighbour pairs with kernel geometry.
    pub pairs: &'a Pairs<D>,
    /// Particle volume V = m/ρ0 (length^d).
    pub volume: f64,
    /// Rest density ρ0 (mass/length^d).
    pub density: f64,
    /// Time at which the force is evaluated (time).
    pub t: f64,
    /// The kernel (carries h).
    pub kernel: &'a WendlandC4<D>,
    /// Initial particle spacing L0 (length).
    pub l0: f64,
    /// Free-surface flags, in scenes that have a free surface.
    pub surface: Option<&'a [bool]>,
    /// Shepard gradients Σ_j V ∇_i W_ij (1/length), where the engine has computed them
    /// (free-surface scenes); models compute their own otherwise.
    pub shepard_gradient: Option<&'a [Vect<D>]>,
}

impl<const D: usize> ForceContext<'_, D> {
    /// The Shepard gradients: the engine's when it has them, else computed here.
    pub fn shepard_gradient(&self) -> std::borrow::Cow<'_, [Vect<D>]> {
        match self.shepard_gradient {
            Some(g) => std::borrow::Cow::Borrowed(g),
            None => {
                let mut g = Vec::new();
                super::free_surface::shepard_gradient(self.pairs, self.volume, &mut g);
                std::borrow::Cow::Owned(g)
            }
        }
    }
}

/// An explicit force term of the predictor.
pub trait ForceModel<const D: usize>: Send + Sync + std::fmt::Debug {
    /// Short name for logs and summaries.
    fn name(&self) -> &'static str;
    /// Add this model's acceleration (length/time²) to `acc`.
    fn add_acceleration(&self, ctx: &ForceContext<'_, D>, acc: &mut [Vect<D>]);
    /// An upper bound of |acceleration| (length/time²) in a fluid of density ρ0 (mass/length^d).
    fn acceleration_bound(&self, density: f64) -> f64;
    /// Add the pressure (pressure units) this model imposes on free-surface particles, whose
    /// PPE rows are Dirichlet conditions (`ctx.surface` flags them); none by default.
    fn add_surface_pressure(&self, _ctx: &ForceContext<'_, D>, _p: &mut [f64]) {}
    /// Add each particle's share of the pair virial tensor, ½ Σ_j r_ij ⊗ F_ij (energy), for
    /// models that are pair forces (F_ij the force on i from j, r_ij = r_i − r_j): the
    /// mechanical pressure of a region is p + tr Σ w_i/(d N V), and the anisotropy of the
    /// sum across a film is its surface tension.
    fn add_virial(&self, _ctx: &ForceContext<'_, D>, _w: &mut [Tensor<D>]) {}
    /// Whether its force on free-surface particles stays as it is (a force derived from an
    /// energy, whose balance the pressure condition must not alter) rather than having its
    /// normal part carried into the surface pressure like a body force; false by default.
    fn keeps_surface_normal(&self) -> bool {
        false
    }
    /// A time-step limit of the model's own (time), e.g. the capillary limit; none by default.
    fn timestep_limit(&self, _density: f64, _h: f64) -> f64 {
        f64::INFINITY
    }
}
