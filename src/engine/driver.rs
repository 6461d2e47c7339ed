//! The one time loop: a time-step rule chooses each Δt (and says when the run is over),
//! observers see every step (series, energies, snapshots, stop conditions), and an interrupt
//! flag ends the run cleanly between steps.

use super::frame::FrameSink;
use super::isph::{Simulation, StepReport};
use std::sync::atomic::{AtomicBool, Ordering};

/// What an observer asks of the loop after a step.
#[derive(Clone, Debug, PartialEq)]
pub enum Flow {
    /// Go on.
    Continue,
    /// The run is done (a stop condition such as a settled drop).
    Stop,
    /// The run must stop with this diagnostic (e.g. it left the regime its theory covers).
    Fail(String),
}

/// Sees the system before the first step and after every step.
pub trait Observer<const D: usize> {
    /// Before the first step; `Flow::Fail` stops the run before it starts.
    fn start(&mut self, _sim: &Simulation<D>) -> Flow {
        Flow::Continue
    }
    /// After a step.
    fn observe(&mut self, sim: &Simulation<D>, step: &StepReport) -> Flow;
}

impl<const D: usize, F: FnMut(&Simulation<D>, &StepReport) -> Flow> Observer<D> for F {
    fn observe(&mut self, sim: &Simulation<D>, step: &StepReport) -> Flow {
        self(sim, step)
    }
}

/// Chooses each step (time), or None when the run is over.
pub trait TimeStep<const D: usize> {
    /// The next step, or None when the run has reached its end.
    fn next(&mut self, sim: &Simulation<D>) -> Option<f64>;
}

/// The adaptive step to an end time: the smallest limit (speeds at least `u_floor`), at most
/// `cap`, the fixed `solver.dt` where one is set, the last step cut to land on `t_end`.
#[derive(Clone, Copy, Debug)]
pub struct Adaptive {
    /// End time (time).
    pub t_end: f64,
    /// Speed assumed before the flow reaches it (length/time).
    pub u_floor: f64,
    /// Largest step (time).
    pub cap: f64,
}

impl<const D: usize> TimeStep<D> for Adaptive {
    fn next(&mut self, sim: &Simulation<D>) -> Option<f64> {
        if sim.t() >= self.t_end * (1.0 - 1e-12) {
            return None;
        }
        let dt = sim
            .settings()
            .dt
            .unwrap_or_else(|| sim.limits(self.u_floor).min().min(self.cap));
        Some(dt.min(self.t_end - sim.t()))
    }
}

/// `steps` steps of a fixed size (a benchmark).
#[derive(Clone, Copy, Debug)]
pub struct FixedSteps {
    /// The step (time).
    pub dt: f64,
    /// Steps left.
    pub steps: usize,
}

impl<const D: usize> TimeStep<D> for FixedSteps {
    fn next(&mut self, _sim: &Simulation<D>) -> Option<f64> {
        (self.steps > 0).then(|| {
            self.steps -= 1;
            self.dt
        })
    }
}

/// Why a run ended early.
#[derive(Clone, Debug, PartialEq)]
pub enum Halt {
    /// The engine broke down, or an observer failed the run: the diagnostic.
    Failed(String),
    /// The interrupt flag was raised (Ctrl-C).
    Interrupted,
}

impl std::fmt::Display for Halt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Halt::Failed(d) => f.write_str(d),
            Halt::Interrupted => f.write_str("interrupted"),
        }
    }
}

/// The diagnostic of a run that stopped because of an interrupt.
pub const INTERRUPTED: &str = "interrupted";

/// Writes a frame before the first step and every `every` steps.
pub struct Snapshots {
    sink: Box<dyn FrameSink>,
    every: usize,
    started: bool,
}

impl Snapshots {
    /// Frames to `sink` every `every` (≥ 1) steps.
    pub fn new(sink: Box<dyn FrameSink>, every: usize) -> Self {
        Self {
            sink,
            every: every.max(1),
            started: false,
        }
    }

    fn write<const D: usize>(&mut self, sim: &Simulation<D>) -> Flow {
        match self.sink.write(&sim.frame()) {
            Ok(()) => Flow::Continue,
            Err(e) => Flow::Fail(format!("writing a snapshot: {e}")),
        }
    }
}

impl<const D: usize> Observer<D> for Snapshots {
    /// The initial frame, once, however many legs the run is driven in.
    fn start(&mut self, sim: &Simulation<D>) -> Flow {
        if std::mem::replace(&mut self.started, true) {
            return Flow::Continue;
        }
        self.write(sim)
    }

    fn observe(&mut self, sim: &Simulation<D>, _step: &StepReport) -> Flow {
        if sim.steps().is_multiple_of(self.every) {
            self.write(sim)
        } else {
            Flow::Continue
        }
    }
}

/// How a run that was not halted ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ended {
    /// The time-step rule said the run was over.
    Finished,
    /// An observer stopped it.
    Stopped,
}

/// Step `sim` with `rule` until it is over, an observer stops or fails the run, the engine
/// breaks down, or `interrupt` is raised.
pub fn drive<const D: usize>(
    sim: &mut Simulation<D>,
    rule: &mut dyn TimeStep<D>,
    observers: &mut [&mut dyn Observer<D>],
    interrupt: Option<&AtomicBool>,
) -> Result<Ended, Halt> {
    let verdict = |flows: Vec<Flow>| -> Option<Result<Ended, Halt>> {
        let mut stop = false;
        for f in flows {
            match f {
                Flow::Fail(d) => return Some(Err(Halt::Failed(d))),
                Flow::Stop => stop = true,
                Flow::Continue => {}
            }
        }
        stop.then_some(Ok(Ended::Stopped))
    };
    if let Some(end) = verdict(observers.iter_mut().map(|o| o.start(sim)).collect()) {
        return end;
    }
    while let Some(dt) = rule.next(sim) {
        if interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
            return Err(Halt::Interrupted);
        }
        let report = sim.step(dt).map_err(|e| Halt::Failed(e.to_string()))?;
        let flows = observers
            .iter_mut()
            .map(|o| o.observe(sim, &report))
            .collect();
        if let Some(end) = verdict(flows) {
            return end;
        }
    }
    Ok(Ended::Finished)
}
