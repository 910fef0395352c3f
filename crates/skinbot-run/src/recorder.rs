//! The [`Recorder`]: where a run's samples, notes and PIL exchanges go (its log, when it has
//! one).

use skinbot_log::{Level, Logger};
use skinbot_sim::Sample;

/// What a run hands its samples, its notes and its PIL exchanges to: its log, when it has one
/// (an error is kept and returned when the log is finished).
pub struct Recorder<'a> {
    logger: Option<&'a mut Logger>,
}

impl Recorder<'_> {
    /// A recorder that records nothing (a run without a log).
    pub fn none() -> Recorder<'static> {
        Recorder { logger: None }
    }

    /// A recorder into `logger`, when there is one.
    pub fn of(logger: Option<&mut Logger>) -> Recorder<'_> {
        Recorder { logger }
    }

    /// Whether anything is recorded (a log is written).
    pub fn logging(&self) -> bool {
        self.logger.is_some()
    }

    /// A control sample.
    pub fn sample(&mut self, s: &Sample<'_>) {
        if let Some(lg) = self.logger.as_deref_mut() {
            lg.sample(s);
        }
    }

    /// A line on `/log` at `ns`.
    pub fn note(&mut self, ns: u64, level: Level, text: &str) {
        if let Some(lg) = self.logger.as_deref_mut() {
            let r = lg.log(ns, level, text);
            lg.keep(r);
        }
    }

    /// A PIL exchange on `/pil` (at the log's rate).
    pub fn pil(&mut self, tick: u64, ns: u64, m: &skinbot_log::messages::Pil) {
        if let Some(lg) = self.logger.as_deref_mut() {
            let r = lg.pil(tick, ns, m);
            lg.keep(r);
        }
    }
}
