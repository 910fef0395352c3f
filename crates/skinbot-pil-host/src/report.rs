//! What a PIL run reports: its errors, the firmware's stop, the link's counts (the summary's
//! `pil` object) and the run.

use std::path::PathBuf;

use serde::Serialize;
use skinbot_run::Summary;
use skinbot_sim::RunResult;

use crate::inject::Counts;

/// Why a PIL run could not go on.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scenario does not fit the protocol (a period longer than 4.29 s).
    #[error("the scenario cannot be sent to the firmware: {0}")]
    Config(String),
    /// The firmware refused the configuration.
    #[error("the firmware refused the configuration: {0}")]
    Refused(String),
    /// The link failed, or the firmware did not answer in time.
    #[error("{0}")]
    Link(String),
    /// The log.
    #[error(transparent)]
    Log(#[from] skinbot_log::Error),
}

/// The firmware's stop, as the host saw it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stop {
    /// Simulation time of the period whose answer said `stopped`, s.
    pub t: f64,
    /// Its tick.
    pub tick: u64,
    /// Why: the firmware's `link_lost` (or `not_configured`), or the host's `no_answer` (no
    /// usable answer for 5 periods: the firmware's 3, one at zero torque, and one more).
    pub code: &'static str,
}

/// The link's side of a PIL run (the `pil` object of the summary).
#[derive(Clone, Debug, Default, Serialize)]
pub struct PilReport {
    /// Control periods exchanged.
    pub exchanges: u64,
    /// Host → firmware frames (samples) by fate.
    pub to_firmware: Counts,
    /// Firmware → host frames (answers) by fate.
    pub from_firmware: Counts,
    /// Non-empty segments written to the firmware (a frame, or a piece of one that a flipped
    /// bit split at a zero it made).
    pub segments_to_firmware: u64,
    /// Segments the firmware refused (its own count, from its last answer).
    pub refused_by_firmware: u64,
    /// Answers the host could not decode (corrupted on the way).
    pub refused_by_host: u64,
    /// Answers that came for an earlier period (discarded).
    pub late: u64,
    /// Periods in which the host applied the last torque it received.
    pub held: u64,
    /// Answers saying the controller faulted (its last good torque applied).
    pub firmware_faults: u64,
    /// The firmware's stop, if it stopped.
    pub stop: Option<Stop>,
    /// Answers that differ from the host's own f32 station on the same frames.
    pub mismatches: u64,
    /// The first of them.
    pub first_mismatch: Option<String>,
    /// The controller step's cost on the MCU (instructions under QEMU), smallest.
    pub cost_min: u32,
    /// Largest.
    pub cost_max: u32,
    /// Mean.
    pub cost_mean: f64,
    /// Wall time of an exchange (the sample's first byte out to the answer's last in), µs:
    /// median.
    pub round_trip_median_us: f64,
    /// 99th percentile.
    pub round_trip_p99_us: f64,
    /// Bytes written to the link.
    pub bytes_out: u64,
    /// Bytes read from it.
    pub bytes_in: u64,
    /// Wall time of the run, s.
    pub wall_s: f64,
}

/// A PIL run's outcome: the plant's result and summary (as `skinbot run`'s), the link's
/// report, and the log written.
pub struct PilRun {
    /// The run.
    pub result: RunResult,
    /// Its summary.
    pub summary: Summary,
    /// The link's report.
    pub report: PilReport,
    /// The log, if written.
    pub log: Option<PathBuf>,
}
