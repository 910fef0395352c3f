//! A run, or a walk, with its log: the scenario run (or its mission walked) with the
//! [`Logger`] taking every sample, the start and the end on `/log` and `/events`, and the
//! log finished. What `skinbot run` and `compare` do, for any caller.
//! (An example is in the crate's documentation.)

use std::path::PathBuf;

use skinbot_log::{Level, LogSpec, Logger, Result, Sink};
use skinbot_scenario::Scenario;
use skinbot_sim::gait::{GaitError, PhaseReport, WalkSample};
use skinbot_sim::inspection::{Coverage, Grid};
use skinbot_sim::{ControllerKind, Mission, RunResult, Sample};

use crate::header::{about, plane};
use crate::{MissionObserver, Summary, WalkOutcome, WalkSummary};

/// Runs `s` with controller `kind`, logging to `log` (and to `live`) when given. `observe`
/// sees every control sample and returns false to stop the run there (it is then
/// `interrupted`, and its log ends with it). Returns the result, its summary and the log's
/// path; the log is finished (renamed into place) before this returns.
pub fn run(
    s: &Scenario,
    kind: ControllerKind,
    log: Option<LogSpec<'_>>,
    live: Option<Box<dyn Sink>>,
    mut observe: impl FnMut(&Sample<'_>) -> bool,
) -> Result<(RunResult, Summary, Option<PathBuf>)> {
    run_driven(s, kind.name(), log, live, |rec| {
        s.to_simulation(kind).run_while(|sample| {
            rec.sample(sample);
            observe(sample)
        })
    })
}

/// What a driven run ([`run_driven`]) hands its samples, its notes and its PIL exchanges to:
/// its log, when it has one (an error is kept and returned when the log is finished).
pub struct Recorder<'a> {
    logger: Option<&'a mut Logger>,
}

impl Recorder<'_> {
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

/// [`run`] with the simulation driven by `drive`, which steps it as it will (a controller of
/// its own through [`skinbot_sim::Simulation::step_with`], for example), hands every control
/// sample to the [`Recorder`] it is given and returns the result. The log and the summary
/// name the controller `controller`.
pub fn run_driven(
    s: &Scenario,
    controller: &'static str,
    log: Option<LogSpec<'_>>,
    live: Option<Box<dyn Sink>>,
    drive: impl FnOnce(&mut Recorder<'_>) -> RunResult,
) -> Result<(RunResult, Summary, Option<PathBuf>)> {
    let logger = match log {
        Some(spec) => Some(Logger::create(spec, &about(s), plane(s), controller, live)?),
        None => None,
    };
    finish_driven(s, controller, logger, drive)
}

/// [`run_driven`] for `skinbot pil`: the log (if any) has the `/pil` channel.
pub fn run_pil(
    s: &Scenario,
    controller: &'static str,
    log: Option<LogSpec<'_>>,
    drive: impl FnOnce(&mut Recorder<'_>) -> RunResult,
) -> Result<(RunResult, Summary, Option<PathBuf>)> {
    let logger = match log {
        Some(spec) => Some(Logger::create_pil(spec, &about(s), plane(s), controller)?),
        None => None,
    };
    finish_driven(s, controller, logger, drive)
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
    let result = drive(&mut Recorder {
        logger: logger.as_mut(),
    });
    let mut summary = Summary::new(s, &result);
    summary.controller = controller;
    let written = match logger {
        Some(mut lg) => {
            let end_ns = result.steps * s.simulation().period_ns();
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
        Some(mut lg) => {
            let end_ns = (summary.duration_s * 1e9).round() as u64;
            lg.walk_end()?;
            if let (Some(plan), Some(cov)) = (&m.inspection, &coverage) {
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
            lg.finish()?
        }
        None => None,
    };
    Ok(Walked {
        summary,
        failure,
        log,
    })
}
