//! What a scenario's log is told of it: [`About`] its scenario, the [`Plane`] a run on the
//! plane draws, and the log's default rate.

use skinbot_log::{About, Plane};
use skinbot_scenario::Scenario;

/// An inspection's default log rate, Hz (or the largest divisor of the control rate below
/// it): a two-hour walk at 1 kHz would log 7 million samples, 3 GB.
pub const INSPECTION_LOG_HZ: u32 = 20;

/// What `s`'s log says of it.
pub fn about(s: &Scenario) -> About<'_> {
    About {
        name: s.name(),
        description: s.description(),
        source: s.source(),
        own_controller: s.kind().name(),
    }
}

/// The run on the plane of `s`, as its log draws it.
pub fn plane(s: &Scenario) -> Plane<'_> {
    Plane {
        timing: s.simulation(),
        reference: s.reference(),
        bounds: s.blf().bounds(),
    }
}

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
