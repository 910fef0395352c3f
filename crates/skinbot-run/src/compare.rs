//! `compare`: a scenario run once with each built-in controller, the same robot, reference,
//! disturbance and initial state for both, on the plane or its mission walked. The command
//! line's Table 1 and its walk table, and the Python package's `compare`, are made of it.

use std::path::PathBuf;

use skinbot_log::{LogSpec, Result};
use skinbot_scenario::Scenario;
use skinbot_sim::gait::WalkSample;
use skinbot_sim::{ControllerKind, Mission, Sample};

use crate::record::{run, walk, Walked};
use crate::Summary;

/// What a comparison's observer sees: a sample on the plane, or one of a walk.
#[derive(Clone, Copy)]
pub enum Seen<'a, 'b> {
    /// A control sample of a run on the plane.
    Plane(&'a Sample<'b>),
    /// A control sample of a walk.
    Walk(&'a WalkSample<'b>),
}

/// One controller's run of a comparison.
pub enum Part {
    /// On the plane: its summary and its log.
    Plane {
        /// The summary.
        summary: Box<Summary>,
        /// The log, if written.
        log: Option<PathBuf>,
    },
    /// A walk.
    Walk(Box<Walked>),
}

/// The name `compare` gives the log of `s`'s run with `kind`: `<scenario>-<controller>.mcap`.
pub fn log_name(s: &Scenario, kind: ControllerKind) -> String {
    format!("{}-{}.mcap", s.name(), kind.name())
}

/// Runs `s` (its mission `m` walked, when it has one) with each built-in controller in turn,
/// in [`ControllerKind::ALL`]'s order, each logged as `log` says; `observe` sees every sample
/// of each run (false stops that run there).
pub fn compare<'a>(
    s: &Scenario,
    m: Option<&Mission>,
    log: &dyn Fn(ControllerKind) -> Option<LogSpec<'a>>,
    observe: &mut dyn FnMut(ControllerKind, Seen<'_, '_>) -> bool,
) -> Result<Vec<(ControllerKind, Part)>> {
    let mut parts = Vec::with_capacity(ControllerKind::ALL.len());
    for kind in ControllerKind::ALL {
        let part = match m {
            Some(m) => {
                let mut on = |w: &WalkSample<'_>| observe(kind, Seen::Walk(w));
                Part::Walk(Box::new(walk(s, m, kind, log(kind), None, &mut on)?))
            }
            None => {
                let on = |smp: &Sample<'_>| observe(kind, Seen::Plane(smp));
                let (_, summary, log) = run(s, kind, log(kind), None, on)?;
                Part::Plane {
                    summary: Box::new(summary),
                    log,
                }
            }
        };
        parts.push((kind, part));
    }
    Ok(parts)
}
