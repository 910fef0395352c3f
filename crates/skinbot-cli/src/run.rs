//! `skinbot run`: a scenario run on the plane, or its mission walked, with its log, its
//! summary in the terminal and as JSON, and a live view.

use std::path::{Path, PathBuf};

use anyhow::Context;
use skinbot_files::Plan;
use skinbot_log::{LogSpec, Sink};
use skinbot_run::Summary;
use skinbot_scenario::{Override, Scenario};
use skinbot_sim::{Mission, RunResult};

use crate::logging::LogArgs;
use crate::CliError;

/// Arguments of `skinbot run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The scenario file (TOML; see docs/scenario.md).
    pub scenario: PathBuf,
    /// Override a value of the scenario: KEY=VALUE with KEY a TOML path (robot.m1=7.5,
    /// controller.blf.k1=[8,8,8], controller.kind=smc); repeatable, applied in order.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = crate::parse_override)]
    pub set: Vec<Override>,
    /// Write the summary as JSON to FILE (also when the run ends in a fault).
    #[arg(long, value_name = "FILE")]
    pub summary: Option<PathBuf>,
    /// The MCAP log to write [default: <scenario name>.mcap in the current directory].
    #[arg(
        short = 'o',
        long = "output",
        value_name = "FILE.mcap",
        conflicts_with = "no_log"
    )]
    pub output: Option<PathBuf>,
    /// The log's rate and encoding, or none.
    #[command(flatten)]
    pub log: LogArgs,
    /// Also stream the run to the Foxglove app (Open connection → Foxglove WebSocket) while
    /// simulating, paced to wall-clock time; it waits for the app to connect first.
    #[arg(long)]
    pub live: bool,
    /// Simulated seconds per wall-clock second of the live view.
    #[arg(long, value_name = "X", default_value_t = 1.0, requires = "live")]
    pub realtime_factor: f64,
    /// Where the live view listens (port 0: one the system chooses; the URL is printed).
    #[arg(
        long,
        value_name = "HOST:PORT",
        default_value = "127.0.0.1:8765",
        requires = "live"
    )]
    pub live_addr: std::net::SocketAddr,
    /// How long the live view waits for the app to connect, s (it then runs anyway).
    #[arg(long, value_name = "S", default_value_t = 60.0, requires = "live")]
    pub live_wait: f64,
}

/// Runs `skinbot run`.
pub fn main(a: RunArgs) -> Result<(), CliError> {
    let s = Scenario::load_with(&a.scenario, &a.set)?;
    let every = a.log.every(&s)?;
    let mission = s.mission().map(skinbot_run::plan::mission).transpose()?;
    let target = a
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.mcap", s.name())));
    // every output checked against the input and the others before anything runs
    let mut plan = Plan::reading(&[&a.scenario]);
    if !a.log.no_log {
        a.log.check_size(&a.scenario, &s, mission.as_ref(), every)?;
        plan.output("-o", &target)?;
    }
    if let Some(path) = &a.summary {
        plan.output("--summary", path)?;
    }
    let live = if a.live {
        Some(live_view(&a, &target)?)
    } else {
        None
    };
    let log = (!a.log.no_log || live.is_some()).then_some(LogSpec {
        path: (!a.log.no_log).then_some(target.as_path()),
        every,
        encoding: a.log.encoding.into(),
    });
    match &mission {
        Some(m) => walk(&a, &s, m, log, live),
        None => plane(&a, &s, log, live),
    }
}

/// The mission `m` walked (its phase table, its log, its summary).
fn walk(
    a: &RunArgs,
    s: &Scenario,
    m: &Mission,
    log: Option<LogSpec<'_>>,
    live: Option<Box<dyn Sink>>,
) -> Result<(), CliError> {
    let spec = crate::mission::RunSpec {
        summary: a.summary.as_deref(),
        log,
        live,
    };
    crate::mission::run(s, m, spec)
}

/// The run on the plane: its summary in the terminal, its log, its JSON summary, and the
/// exit code.
fn plane(
    a: &RunArgs,
    s: &Scenario,
    log: Option<LogSpec<'_>>,
    live: Option<Box<dyn Sink>>,
) -> Result<(), CliError> {
    let (result, summary, written) = skinbot_run::record::run(s, s.kind(), log, live, |_| {
        !skinbot_files::signals::stop_requested()
    })?;
    crate::summary::print(&summary);
    if let Some(p) = written {
        crate::say!(
            "  log: {} (open it in Foxglove with foxglove/skinbot-layout.json)",
            p.display()
        );
    }
    if let Some(path) = &a.summary {
        write_summary(path, &summary)?;
    }
    outcome(a, s, &result, &summary)
}

/// `--summary`'s JSON file.
fn write_summary(path: &Path, summary: &Summary) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(summary).context("cannot encode the summary")?;
    skinbot_files::write_file(path, text.as_bytes())?;
    crate::say!("  summary: {}", path.display());
    Ok(())
}

/// The exit code of a run on the plane: interrupted (130, 143), faulted (3) or done.
fn outcome(a: &RunArgs, s: &Scenario, r: &RunResult, summary: &Summary) -> Result<(), CliError> {
    if r.interrupted {
        return Err(CliError::Interrupted(format!(
            "stopped by a signal after {} s of simulation{}",
            summary.periods as f64 * s.simulation().period_ns() as f64 * 1e-9,
            if a.log.no_log {
                ""
            } else {
                "; the log is complete up to there"
            }
        )));
    }
    if summary.completed {
        return Ok(());
    }
    let f = summary
        .faults
        .first()
        .map(|f| format!("{} at t = {:.3} s", f.message, f.time_s))
        .unwrap_or_default();
    Err(CliError::Faulted(format!("the run ended in a fault: {f}")))
}

/// The live view, its options checked first (and the log's folder, which is said before the
/// wait for the app, not after).
fn live_view(a: &RunArgs, target: &Path) -> Result<Box<dyn Sink>, CliError> {
    if !(1e-3..=1e6).contains(&a.realtime_factor) {
        return Err(CliError::Input(format!(
            "--realtime-factor {:?}: must be from 0.001 to 1000000",
            a.realtime_factor
        )));
    }
    if !(0.0..=86_400.0).contains(&a.live_wait) {
        return Err(CliError::Input(format!(
            "--live-wait {:?}: must be from 0 to 86400 s",
            a.live_wait
        )));
    }
    if let Some(dir) = target
        .parent()
        .filter(|d| !a.log.no_log && !d.as_os_str().is_empty())
    {
        if !dir.is_dir() {
            return Err(CliError::Other(anyhow::anyhow!(
                "cannot create {}: No such file or directory",
                target.display()
            )));
        }
    }
    start_live(a)
}

/// Starts the live view, prints where it listens, and waits for the app (Ctrl-C stops the
/// waiting, and then the run, cleanly).
#[cfg(feature = "live")]
fn start_live(a: &RunArgs) -> Result<Box<dyn Sink>, CliError> {
    use skinbot_files::signals::{stop_gracefully, stop_requested};
    stop_gracefully();
    let spec = skinbot_live::LiveSpec {
        addr: a.live_addr,
        realtime_factor: a.realtime_factor,
    };
    let live = skinbot_live::Live::start(spec, stop_requested).map_err(|e| {
        CliError::Other(anyhow::anyhow!(
            "--live-addr {}: cannot listen: {e}",
            a.live_addr
        ))
    })?;
    crate::say!(
        "live: ws://{}:{} (Foxglove: Open connection → Foxglove WebSocket); waiting up to {} s for it to connect",
        a.live_addr.ip(),
        live.port(),
        a.live_wait
    );
    let connected = live.wait_for_client(
        std::time::Duration::from_secs_f64(a.live_wait),
        stop_requested,
    );
    crate::say!(
        "live: {}",
        if connected {
            "a client connected; running"
        } else if stop_requested() {
            "stopped while waiting for a client"
        } else {
            "no client yet; running anyway"
        }
    );
    Ok(Box::new(live))
}

/// Without the `live` feature, `--live` is refused.
#[cfg(not(feature = "live"))]
fn start_live(_: &RunArgs) -> Result<Box<dyn Sink>, CliError> {
    Err(CliError::Other(anyhow::anyhow!(
        "--live: this skinbot was built without the `live` feature"
    )))
}
