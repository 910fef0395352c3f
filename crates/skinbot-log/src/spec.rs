//! What a log is asked to hold: where it goes, its rate, its encoding ([`LogSpec`]), and
//! whether it is a run on the plane or a walk on a fuselage.

use std::path::Path;

use skinbot_scenario::{Mission, Scenario};

use crate::encoding::Encoding;

/// Where and how a run is logged.
#[derive(Clone, Copy, Debug)]
pub struct LogSpec<'a> {
    /// The MCAP file to write; none for a live view alone (`run --live --no-log`).
    pub path: Option<&'a Path>,
    /// Every `every`-th control tick is logged.
    pub every: u64,
    /// The message encoding.
    pub encoding: Encoding,
}

/// An inspection's default log rate, Hz (or the largest divisor of the control rate below
/// it): a two-hour walk at 1 kHz would log 7 million samples, 3 GB.
pub const INSPECTION_LOG_HZ: u32 = 20;

/// The default decimation of `s`'s log: every control tick, an inspection's at
/// [`INSPECTION_LOG_HZ`].
pub fn default_every(s: &Scenario) -> u64 {
    let control = s.simulation().control_rate_hz();
    if s.mission().is_none_or(|m| m.inspection.is_none()) {
        return 1;
    }
    let rate = (1..=INSPECTION_LOG_HZ.min(control))
        .rev()
        .find(|d| control.is_multiple_of(*d))
        .unwrap_or(1);
    u64::from(control / rate)
}

/// The decimation of a log at `log_rate` Hz (none: [`default_every`]); refused, with the
/// one-line reason, unless the rate divides the control rate.
pub fn decimation(s: &Scenario, log_rate: Option<u32>) -> Result<u64, String> {
    let control = s.simulation().control_rate_hz();
    match log_rate {
        // an inspection runs for hours: its log defaults to a rate of its own
        None => Ok(default_every(s)),
        Some(r) if r > 0 && r <= control && control.is_multiple_of(r) => Ok(u64::from(control / r)),
        Some(r) => Err(format!(
            "--log-rate {r}: must be a divisor of the control rate {control} Hz (for example {control} or {})",
            (1..=control)
                .rev()
                .find(|d| control.is_multiple_of(*d) && *d <= control / 10)
                .unwrap_or(1)
        )),
    }
}

/// What a log holds: a run on the plane, or a walk on a fuselage.
#[derive(Clone, Copy)]
pub(crate) enum Subject<'a> {
    /// `pil`: with the `/pil` channel.
    Plane {
        pil: bool,
    },
    Walk(&'a Mission),
}
