//! The closed loop, the one every run goes through: a simulation stepped period by period
//! ([`Stepper`]), each period's actuation asked of a [`Source`] (the simulation's own
//! controller, a caller's, the firmware over a link), each sample handed to the sinks (the
//! log through the [`Recorder`], the metrics, the caller's observer: coverage, a live view, a
//! Python column). A plane run, each phase of a walk, `pil` and the Python package all reach
//! the plant here.

use skinbot_core::Fault;
use skinbot_sim::{Actuation, Metrics, RunResult, Sample, Simulation, TimedFault};

use crate::recorder::Recorder;

/// What drives the next period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Next {
    /// This actuation.
    Drive(Actuation),
    /// Nothing more: the source ended the run (the firmware stopped, the link died); it keeps
    /// why.
    End,
    /// The run was asked to stop (a signal, an exception of the caller's): `interrupted`.
    Interrupt,
}

/// What drives the plant, period by period.
pub trait Source {
    /// The next period's actuation, the simulation at the period's start (its
    /// [`Simulation::current`] is what a controller measures); `rec` takes what the source
    /// logs (notes, a PIL exchange).
    fn next(&mut self, sim: &Simulation, rec: &mut Recorder<'_>) -> Next;

    /// Whether the source is the simulation's own controller, every period ([`Own`]): the
    /// loop then asks nothing of it (a call and a branch a period fewer in the hot loop).
    fn own(&self) -> bool {
        false
    }
}

/// The simulation's own controller (BLF-fuzzy or sliding mode), every period.
pub struct Own;

impl Source for Own {
    fn next(&mut self, _: &Simulation, _: &mut Recorder<'_>) -> Next {
        Next::Drive(Actuation::Controller)
    }

    fn own(&self) -> bool {
        true
    }
}

/// A simulation stepped one period at a time, with its metrics and its faults: what
/// [`drive`] loops over, and what an environment stepped from outside (the Gymnasium one)
/// holds.
pub struct Stepper {
    sim: Simulation,
    metrics: Metrics,
    faults: Vec<TimedFault>,
    interrupted: bool,
    ended: bool,
}

impl Stepper {
    /// `sim` at its start.
    pub fn new(sim: Simulation) -> Self {
        Stepper {
            metrics: Metrics::new(sim.bounds()),
            sim,
            faults: Vec::new(),
            interrupted: false,
            ended: false,
        }
    }

    /// The simulation.
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// The metrics so far.
    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }

    /// Whether the run is over: every period run, or a fault, an end or an interruption.
    pub fn done(&self) -> bool {
        self.sim.at_end() || !self.faults.is_empty() || self.interrupted || self.ended
    }

    /// One period driven by `act`, its sample recorded in the metrics and handed to `observe`.
    /// A fault ends the run there (kept, with its time, for [`Stepper::finish`]) and is
    /// returned; after the last period nothing runs.
    pub fn step(
        &mut self,
        act: Actuation,
        observe: &mut dyn FnMut(&Sample<'_>),
    ) -> Result<(), Fault> {
        if self.done() {
            return Ok(());
        }
        self.period(act, observe)
    }

    /// [`Stepper::step`] of a run not over yet.
    #[inline]
    fn period(
        &mut self,
        act: Actuation,
        observe: &mut dyn FnMut(&Sample<'_>),
    ) -> Result<(), Fault> {
        let tick = self.sim.tick();
        // the simulation's own controller has an entry of its own, compiled without the other
        // actuations' tests
        let stepped = match act {
            Actuation::Controller => self.sim.step_own(&mut self.metrics, observe),
            _ => self.sim.step_with(act, &mut self.metrics, observe),
        };
        stepped.map(|_| ()).inspect_err(|&fault| {
            let time_ns = tick * self.sim.period_ns();
            self.faults.push(TimedFault { time_ns, fault });
        })
    }

    /// Ends the run as `next` says (an [`Next::End`] or an [`Next::Interrupt`]).
    fn end(&mut self, next: Next) {
        match next {
            Next::Interrupt => self.interrupted = true,
            _ => self.ended = true,
        }
    }

    /// The run's result.
    pub fn finish(self) -> RunResult {
        let completed = self.sim.at_end() && self.faults.is_empty() && !self.interrupted;
        RunResult {
            controller: self.sim.kind(),
            periods: self.sim.tick(),
            completed: completed && !self.ended,
            interrupted: self.interrupted,
            faults: self.faults,
            metrics: self.metrics,
            final_state: self.sim.state(),
        }
    }
}

/// Runs `sim` to its end, its first fault, the source's end, or the first sample after
/// which `observe` returns false (the run is then `interrupted`): each period's actuation
/// from `source`, each sample to the log of `rec` and to `observe`. Not generic, so that the
/// loop is compiled here, at this crate's optimisation, whoever calls it.
pub fn drive(
    sim: Simulation,
    source: &mut dyn Source,
    rec: &mut Recorder<'_>,
    observe: &mut dyn FnMut(&Sample<'_>) -> bool,
) -> RunResult {
    let own = source.own();
    let mut stepper = Stepper::new(sim);
    while !stepper.sim.at_end() {
        let act = if own {
            Actuation::Controller
        } else {
            match source.next(&stepper.sim, rec) {
                Next::Drive(act) => act,
                other => {
                    stepper.end(other);
                    break;
                }
            }
        };
        let mut go = true;
        let step = stepper.period(act, &mut |s| {
            rec.sample(s);
            go = observe(s);
        });
        if step.is_err() {
            break;
        }
        if !go {
            stepper.end(Next::Interrupt);
            break;
        }
    }
    stepper.finish()
}

/// `sim` run with its own controller, without a log: [`drive`] with [`Own`].
pub fn run(sim: Simulation, mut observe: impl FnMut(&Sample<'_>) -> bool) -> RunResult {
    drive(sim, &mut Own, &mut Recorder::none(), &mut observe)
}
