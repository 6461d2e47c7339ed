//! Force models: each adds an acceleration field for the whole fluid in one call per step.

pub mod body_force;

use crate::engine::domain::Vect;
use crate::engine::neighbours::Pairs;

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
}

/// An explicit force term of the predictor.
pub trait ForceModel<const D: usize>: Send + Sync + std::fmt::Debug {
    /// Short name for logs and summaries.
    fn name(&self) -> &'static str;
    /// Add this model's acceleration (length/time²) to `acc`.
    fn add_acceleration(&self, ctx: &ForceContext<'_, D>, acc: &mut [Vect<D>]);
    /// An upper bound of |acceleration| (length/time²) in a fluid of density ρ0 (mass/length^d).
    fn acceleration_bound(&self, density: f64) -> f64;
}
