//! Running skinbot: the one closed loop every run goes through, and what a run reports.
//!
//! - [`drive`]: the loop. A [`drive::Stepper`] steps a simulation one control period at a
//!   time; each period's actuation comes from a [`drive::Source`] (the simulation's own
//!   controller, [`drive::Own`]; a Python callable; the firmware over a link, in
//!   skinbot-pil-host) and each sample goes to the sinks (the log through a
//!   [`record::Recorder`], the metrics, the caller's observer).
//! - [`record`]: a scenario run with its log: on the plane ([`record::run`], or
//!   [`record::run_source`] with a source of the caller's), or a walk or an inspection on a
//!   fuselage ([`record::walk`]).
//! - [`plan`]: a scenario's mission planned from its spec (the footholds, an inspection's
//!   route), which `check` and a run do and reading a file does not.
//! - [`mission`], [`phase`], [`walk`](mod@walk): a walk phase by phase, each phase a [`drive`](mod@drive) of its own
//!   simulation on the holder's tangent plane, and its report.
//! - [`compare`]: a scenario under both controllers, the one loop of `skinbot compare` and of
//!   Python's `compare`.
//! - What a run reports: [`Summary`] on the plane, [`WalkSummary`] for a walk, with an
//!   [`InspectionSummary`] for an inspection; [`header`] says what a log is told about its
//!   scenario, [`margin`] the static margin map.
//!
//! Depends on skinbot-core and -sim (the robot), skinbot-scenario (what to run) and
//! skinbot-log (the log); writes nothing to stdout or stderr.

#![deny(missing_docs)]

pub mod compare;
pub mod drive;
pub mod header;
mod inspection_summary;
pub mod margin;
pub mod mission;
pub mod phase;
pub mod plan;
pub mod record;
mod recorder;
mod summary;
pub mod walk;
mod walk_summary;

pub use header::{decimation, default_every, INSPECTION_LOG_HZ};
pub use inspection_summary::{InspectionSummary, MarginAt, StripeRow};
pub use margin::MarginRow;
pub use mission::{walk, MissionObserver, WalkOutcome, WalkSample};
/// What the sensor saw, the first part of an [`InspectionSummary`].
pub use skinbot_sim::inspection::{CoverageReport, MissedRegion};
pub use summary::{FaultEntry, Summary};
pub use walk::WalkReport;
pub use walk_summary::{PhaseRow, SkinContact, WalkSummary};

#[cfg(test)]
mod tests;
#[cfg(test)]
mod walk_tests;
