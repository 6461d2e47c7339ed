//! A particle frame: what a snapshot writer needs of the system at one moment, in three
//! components whatever the dimension, so writers need not know D.

use super::isph::Simulation;
use super::operators;

/// The particles at one moment.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Time (time).
    pub t: f64,
    /// Steps taken.
    pub step: usize,
    /// Positions (length), third component 0 in 2D.
    pub pos: Vec<[f64; 3]>,
    /// Velocities (length/time).
    pub vel: Vec<[f64; 3]>,
    /// Pressure (pressure units).
    pub pressure: Vec<f64>,
    /// Free-surface flags (all false without a free surface).
    pub surface: Vec<bool>,
    /// Kernel-estimated density ρ0 Σ_j V W_ij (mass/length^d).
    pub density: Vec<f64>,
}

/// Something that takes frames: a snapshot writer.
pub trait FrameSink: Send {
    /// Take one frame.
    fn write(&mut self, frame: &Frame) -> Result<(), String>;
}

impl<const D: usize> Simulation<D> {
    /// The frame of the system now.
    pub fn frame(&self) -> Frame {
        let n = self.len();
        let mut shepard = vec![1.0; n];
        if !self.pairs().is_empty() {
            operators::shepard(self.pairs(), self.volume, self.kernel.w(0.0), &mut shepard);
        }
        let three =
            |v: &super::domain::Vect<D>| std::array::from_fn(|k| if k < D { v[k] } else { 0.0 });
        Frame {
            t: self.t,
            step: self.steps,
            pos: self.pos.iter().map(three).collect(),
            vel: self.vel.iter().map(three).collect(),
            pressure: self.pressure.clone(),
            surface: (0..n)
                .map(|i| self.surface.get(i).copied().unwrap_or(false))
                .collect(),
            density: shepard.iter().map(|s| s * self.fluid.density).collect(),
        }
    }
}
