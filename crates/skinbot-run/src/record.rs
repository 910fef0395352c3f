//! A run on the plane with its log: the scenario's simulation driven through the loop
//! ([`crate::drive`]) with the [`Logger`] taking every sample, the start and the end on `/log`
//! and `/events`, and the log finished; a walk with its log ([`walk()`]). What `skinbot run`,
//! `compare` and `pil` and the Python package do, for any caller.

mod walk;

use std::path::PathBuf;

use skinbot_log::{Level, LogSpec, Logger, Result, Sink};
use skinbot_scenario::Scenario;
use skinbot_sim::{ControllerKind, RunResult, Sample};

use crate::drive::{drive, Own, Source};
use crate::header::{about, plane};
use crate::Summary;

pub use crate::recorder::Recorder;
pub use walk::{walk, Walked};

/// A run to make: the scenario, the controller its simulation builds, the name its log and
/// summary give the controller (the built-in one's, `python`, ...), and its log.
pub struct Run<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// The controller of the scenario's simulation (whose errors and faults a run reports,
    /// whatever drives it).
    pub kind: ControllerKind,
    /// The controller's name in the log and the summary.
    pub name: &'static str,
    /// The log, if any.
    pub log: Option<LogSpec<'a>>,
    /// A live view of it, if any.
    pub live: Option<Box<dyn Sink>>,
    /// The log has the `/pil` channel (`skinbot pil`).
    pub pil: bool,
}

/// Runs `s` with its controller `kind`, logging to `log` (and to `live`) when given.
/// `observe` sees every control sample and returns false to stop the run there (it is then
/// `interrupted`, and its log ends with it). Returns the result, its summary and the log's
/// path; the log is finished (renamed into place) before this returns.
pub fn run(
    s: &Scenario,
    kind: ControllerKind,
    log: Option<LogSpec<'_>>,
    live: Option<Box<dyn Sink>>,
    mut observe: impl FnMut(&Sample<'_>) -> bool,
) -> Result<(RunResult, Summary, Option<PathBuf>)> {
    let how = Run {
        scenario: s,
        kind,
        name: kind.name(),
        log,
        live,
        pil: false,
    };
    run_source(how, &mut Own, &mut observe)
}

/// The run `how` driven by `source` (a caller's controller, the firmware), its samples also
/// to `observe` (false stops it): its result, its summary and its log.
pub fn run_source(
    how: Run<'_>,
    source: &mut dyn Source,
    observe: &mut dyn FnMut(&Sample<'_>) -> bool,
) -> Result<(RunResult, Summary, Option<PathBuf>)> {
    let s = how.scenario;
    let logger = match how.log {
        Some(spec) if how.pil => Some(Logger::create_pil(spec, &about(s), plane(s), how.name)?),
        Some(spec) => Some(Logger::create(
            spec,
            &about(s),
            plane(s),
            how.name,
            how.live,
        )?),
        None => None,
    };
    finish_driven(s, how.name, logger, |rec| {
        drive(s.to_simulation(how.kind), source, rec, observe)
    })
}

fn finish_driven(
    s: &Scenario,
    controller: &'static str,
    mut logger: Option<Logger>,
    drive: impl FnOnce(&mut Recorder<'_>) -> RunResult,
) -> Result<(RunResult, Summary, Option<PathBuf>)> {
    if let Some(lg) = logger.as_mut() {
        lg.log(
            0,
            Level::Info,
            &format!(
                "run start: scenario {} ({}), controller {}, {} s at {} Hz",
                s.name(),
                s.description(),
                controller,
                s.simulation().duration_s(),
                s.simulation().control_rate_hz()
            ),
        )?;
    }
    let result = drive(&mut Recorder::of(logger.as_mut()));
    let mut summary = Summary::new(s, &result);
    summary.controller = controller;
    let written = match logger {
        Some(mut lg) => {
            let end_ns = result.periods * s.simulation().period_ns();
            for f in &result.faults {
                let text = format!("fault ({} guard): {}", f.fault.guard(), f.fault);
                lg.log(f.time_ns, Level::Error, &text)?;
                lg.event(
                    f.time_ns,
                    f.time_ns,
                    &[
                        ("kind", "fault"),
                        ("guard", f.fault.guard()),
                        ("message", &text),
                    ],
                )?;
            }
            let level = if result.completed {
                Level::Info
            } else {
                Level::Warning
            };
            let end = summary.one_line();
            lg.log(end_ns, level, &format!("run end: {end}"))?;
            lg.event(
                0,
                end_ns,
                &[
                    ("kind", "run"),
                    ("scenario", s.name()),
                    ("controller", controller),
                    ("completed", if result.completed { "true" } else { "false" }),
                    ("summary", &end),
                ],
            )?;
            lg.finish()?
        }
        None => None,
    };
    Ok((result, summary, written))
}
