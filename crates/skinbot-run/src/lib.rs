//! Running skinbot: a scenario on the plane ([`record::run`]), a walk or an inspection on a
//! fuselage ([`mission::walk`], [`record::walk`]), phase by phase ([`phase::run_phase`],
//! [`walk::run_walk`]), and what a run reports ([`Summary`], [`WalkSummary`],
//! [`InspectionSummary`]).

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
pub use inspection_summary::{InspectionSummary, MarginAt, MissedRow, StripeRow};
pub use margin::MarginRow;
pub use mission::{walk, MissionObserver, WalkOutcome, WalkSample};
pub use summary::{FaultEntry, Summary};
pub use walk::WalkReport;
pub use walk_summary::{PhaseRow, SkinContact, WalkSummary};

#[cfg(test)]
mod tests;
#[cfg(test)]
mod walk_tests;
