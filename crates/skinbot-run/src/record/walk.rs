//! A walk with its log: the mission walked ([`crate::mission::walk`]) with the [`Logger`]
//! taking every sample and phase end, the start and the end on `/log` and `/events`, and the
//! log finished. What `skinbot run` and `compare` do with a mission, for any caller.

use std::path::PathBuf;

use skinbot_log::{Level, LogSpec, Logger, Result, Sink};
use skinbot_scenario::Scenario;
use skinbot_sim::gait::{GaitError, PhaseReport, WalkSample};
use skinbot_sim::inspection::{Coverage, Grid};
use skinbot_sim::{ControllerKind, Mission};

use crate::header::about;
use crate::{MissionObserver, WalkOutcome, WalkSummary};

/// The outcome of one walk.
pub struct Walked {
    /// Its summary (the phases that ran, the failed one up to where it stopped).
    pub summary: WalkSummary,
    /// Why it stopped before its end, if it did.
    pub failure: Option<GaitError>,
    /// The log's path, when it was logged.
    pub log: Option<PathBuf>,
}

/// Sees the walk: logs it, shows each sample to `on_sample`, and stops it when that says so.
struct Observer<'a> {
    logger: Option<&'a mut Logger>,
    on_sample: &'a mut dyn FnMut(&WalkSample<'_>) -> bool,
}

impl MissionObserver for Observer<'_> {
    fn sample(&mut self, s: &WalkSample<'_>) -> bool {
        if let Some(lg) = self.logger.as_deref_mut() {
            lg.walk_sample(s);
        }
        (self.on_sample)(s)
    }

    fn phase_end(
        &mut self,
        index: usize,
        start_ns: u64,
        r: std::result::Result<&PhaseReport, &GaitError>,
        coverage: Option<(&Grid, &Coverage)>,
    ) {
        if let Some(lg) = self.logger.as_deref_mut() {
            lg.walk_phase_end(index, start_ns, r, coverage);
        }
    }
}

/// Walks the mission `m` of `s` with controller `kind`, logging to `log` (and `live`) when
/// given; `on_sample` sees every control sample (false stops the walk, `Interrupted`).
pub fn walk(
    s: &Scenario,
    m: &Mission,
    kind: ControllerKind,
    log: Option<LogSpec<'_>>,
    live: Option<Box<dyn Sink>>,
    on_sample: &mut dyn FnMut(&WalkSample<'_>) -> bool,
) -> Result<Walked> {
    let mut logger = match log {
        Some(spec) => Some(Logger::create_walk(spec, &about(s), m, kind.name(), live)?),
        None => None,
    };
    if let Some(lg) = logger.as_mut() {
        lg.log(
            0,
            Level::Info,
            &format!(
                "mission start: scenario {} ({}), controller {}, {} phases on a fuselage of R = {} m",
                s.name(),
                s.description(),
                kind.name(),
                m.phases.len(),
                m.walk.fuselage.radius()
            ),
        )?;
    }
    let mut obs = Observer {
        logger: logger.as_mut(),
        on_sample,
    };
    let WalkOutcome {
        summary,
        failure,
        coverage,
    } = crate::mission::walk(s, m, kind, &mut obs);
    let log = match logger {
        Some(lg) => finish(lg, s, m, kind, &summary, coverage.as_ref())?,
        None => None,
    };
    Ok(Walked {
        summary,
        failure,
        log,
    })
}

/// The end of the log of the walk of `m` (`summary`, and an inspection's `coverage`): the
/// last `/scene/path` and coverage, the end on `/log` and the whole run on `/events`; the
/// log finished, its path.
fn finish(
    mut lg: Logger,
    s: &Scenario,
    m: &Mission,
    kind: ControllerKind,
    summary: &WalkSummary,
    coverage: Option<&Coverage>,
) -> Result<Option<PathBuf>> {
    let end_ns = (summary.elapsed_s * 1e9).round() as u64;
    lg.walk_end()?;
    if let (Some(plan), Some(cov)) = (&m.inspection, coverage) {
        lg.walk_coverage_end(end_ns, &plan.grid, cov)?;
    }
    let end = format!(
        "walked {:.3} m in {} of {} phases{}",
        summary.distance_m,
        summary.steps,
        summary.phases_planned,
        summary
            .fault
            .as_ref()
            .map(|f| format!("; stopped: {f}"))
            .unwrap_or_default()
    );
    let level = if summary.completed {
        Level::Info
    } else {
        Level::Warning
    };
    lg.log(end_ns, level, &format!("mission end: {end}"))?;
    lg.event(
        0,
        end_ns,
        &[
            ("kind", "run"),
            ("scenario", s.name()),
            ("controller", kind.name()),
            (
                "completed",
                if summary.completed { "true" } else { "false" },
            ),
            ("summary", &end),
        ],
    )?;
    lg.finish()
}
