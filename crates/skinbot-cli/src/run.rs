//! `skinbot check` and `skinbot run`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use skinbot_scenario::Override;
use skinbot_scenario::Scenario;
use skinbot_sim::{ControllerKind, RunResult, Sample};

use crate::live::{Live, LiveSpec};
use crate::log::{Encoding, Level, LogSpec, Logger};
use crate::CliError;
use skinbot_files::Plan;
use skinbot_scenario::Summary;

/// Arguments of `skinbot check`.
#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// The scenario file (TOML; see docs/scenario.md).
    scenario: PathBuf,
    /// Override a value of the scenario: KEY=VALUE with KEY a TOML path (robot.m1=7.5,
    /// controller.blf.k1=[8,8,8], controller.kind=smc); repeatable, applied in order.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override)]
    set: Vec<Override>,
}

/// `--set KEY=VALUE` for clap.
pub fn parse_override(text: &str) -> Result<Override, String> {
    Override::parse(text)
}

/// Arguments of `skinbot run`.
#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The scenario file (TOML; see docs/scenario.md).
    pub scenario: PathBuf,
    /// Override a value of the scenario: KEY=VALUE with KEY a TOML path (robot.m1=7.5,
    /// controller.blf.k1=[8,8,8], controller.kind=smc); repeatable, applied in order.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override)]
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
    /// Log rate in Hz; must divide the control rate [default: the control rate]. A lower rate
    /// decimates the log without changing the simulation.
    #[arg(long, value_name = "HZ", conflicts_with = "no_log")]
    pub log_rate: Option<u32>,
    /// The log's message encoding: protobuf (compact, the default) or json (readable by eye).
    #[arg(long, value_enum, default_value_t, conflicts_with = "no_log")]
    pub encoding: Encoding,
    /// Write no log.
    #[arg(long)]
    pub no_log: bool,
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

/// Runs `skinbot check`.
pub fn check(a: CheckArgs) -> Result<(), CliError> {
    let s = Scenario::load_with(&a.scenario, &a.set)?;
    if let Some(m) = s.mission() {
        let samples = m.log_samples(1);
        crate::say!(
            "{}: ok (mission {:?}: {} path points, {} phases planned, every foothold within reach; \
             {} control steps at {} Hz; a full-rate log holds {samples} samples, about {:.1} MB)",
            a.scenario.display(),
            s.name(),
            m.path.len(),
            m.phases.len(),
            samples,
            m.walk.rate_hz,
            (samples * crate::mission::LOG_BYTES_PER_SAMPLE) as f64 / 1e6
        );
        return Ok(());
    }
    let sim = &s.simulation();
    crate::say!(
        "{}: ok (scenario {:?}, controller {}, {} s at {} Hz: {} control steps, {} RK4 steps; \
         a full-rate log holds {} samples, about {:.1} MB)",
        a.scenario.display(),
        s.name(),
        s.kind().name(),
        sim.duration_s(),
        sim.control_rate_hz(),
        sim.steps(),
        sim.steps() * u64::from(sim.substeps()),
        sim.steps(),
        (sim.steps() * LOG_BYTES_PER_SAMPLE) as f64 / 1e6
    );
    Ok(())
}

/// Most samples one log may hold: about 0.6 GB on disk at the measured ~300 B per sample
/// after zstd (0.7 GB with `--encoding json`). A longer run needs `--log-rate` or `--no-log`.
pub const MAX_LOG_SAMPLES: u64 = 2_000_000;

/// Bytes per logged sample on disk, measured on the paper's protobuf log (5.94 MB for
/// 20 000 samples; its JSON log is 7.0 MB).
pub const LOG_BYTES_PER_SAMPLE: u64 = 300;

/// Refuses a log of `n` samples, more than [`MAX_LOG_SAMPLES`] (`what` says of what).
pub fn check_samples(file: &Path, n: u64, what: impl Fn() -> String) -> Result<(), CliError> {
    if n > MAX_LOG_SAMPLES {
        return Err(CliError::Input(format!(
            "{}: the log would hold {n} samples ({}): at most {MAX_LOG_SAMPLES}; \
             use --log-rate to decimate it or --no-log",
            file.display(),
            what()
        )));
    }
    Ok(())
}

/// Refuses a log that would hold more than [`MAX_LOG_SAMPLES`] samples.
pub fn check_log_size(file: &Path, s: &Scenario, every: u64) -> Result<(), CliError> {
    let n = s.simulation().steps().div_ceil(every.max(1));
    let rate = u64::from(s.simulation().control_rate_hz()) / every.max(1);
    check_samples(file, n, || {
        format!("{} s at {rate} Hz", s.simulation().duration_s())
    })
}

/// The log decimation for `--log-rate`, or a one-line input error.
pub fn decimation(s: &Scenario, log_rate: Option<u32>) -> Result<u64, CliError> {
    let control = s.simulation().control_rate_hz();
    match log_rate {
        None => Ok(1),
        Some(r) if r > 0 && r <= control && control.is_multiple_of(r) => Ok(u64::from(control / r)),
        Some(r) => Err(CliError::Input(format!(
            "--log-rate {r}: must be a divisor of the control rate {control} Hz (for example {control} or {})",
            (1..=control).rev().find(|d| control.is_multiple_of(*d) && *d <= control / 10).unwrap_or(1)
        ))),
    }
}

/// Runs one scenario with one controller, logging to `log` when given. Returns the result
/// and the summary; the log is finished (renamed) before returning.
pub fn run_logged(
    s: &Scenario,
    kind: ControllerKind,
    log: Option<LogSpec<'_>>,
    live: Option<Live>,
    mut also: impl FnMut(&Sample<'_>),
) -> Result<(RunResult, Summary, Option<PathBuf>), CliError> {
    let mut logger = match log {
        Some(spec) => Some(Logger::create(spec, s, kind.name(), live)?),
        None => None,
    };
    if let Some(lg) = logger.as_mut() {
        lg.log(
            0,
            Level::Info,
            &format!(
                "run start: scenario {} ({}), controller {}, {} s at {} Hz",
                s.name(),
                s.description(),
                kind.name(),
                s.simulation().duration_s(),
                s.simulation().control_rate_hz()
            ),
        )?;
    }
    let result = s.to_simulation(kind).run_while(|sample| {
        if let Some(lg) = logger.as_mut() {
            lg.sample(sample);
        }
        also(sample);
        !skinbot_files::signals::stop_requested()
    });
    let summary = Summary::new(s, &result);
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
                    ("controller", kind.name()),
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

/// Runs `skinbot run`.
pub fn main(a: RunArgs) -> Result<(), CliError> {
    let s = Scenario::load_with(&a.scenario, &a.set)?;
    let every = decimation(&s, a.log_rate)?;
    let target = a
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.mcap", s.name())));
    // every output checked against the input and the others before anything runs
    let mut plan = Plan::reading(&[&a.scenario]);
    if !a.no_log {
        match s.mission() {
            Some(m) => check_samples(&a.scenario, m.log_samples(every), || {
                format!("a walk of {} phases", m.phases.len())
            })?,
            None => check_log_size(&a.scenario, &s, every)?,
        }
        plan.output("-o", &target)?;
    }
    if let Some(path) = &a.summary {
        plan.output("--summary", path)?;
    }
    let live = if a.live {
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
        // a log that cannot be created is said before the wait for the app, not after
        if let Some(dir) = target
            .parent()
            .filter(|d| !a.no_log && !d.as_os_str().is_empty())
        {
            if !dir.is_dir() {
                return Err(CliError::Other(anyhow::anyhow!(
                    "cannot create {}: No such file or directory",
                    target.display()
                )));
            }
        }
        Some(start_live(&a)?)
    } else {
        None
    };
    let log = (!a.no_log || live.is_some()).then_some(LogSpec {
        path: (!a.no_log).then_some(target.as_path()),
        every,
        encoding: a.encoding,
    });
    if let Some(m) = s.mission() {
        let spec = crate::mission::RunSpec {
            summary: a.summary.as_deref(),
            log,
            live,
        };
        return crate::mission::run(&s, m, spec);
    }
    let (result, summary, written) = run_logged(&s, s.kind(), log, live, |_| {})?;
    crate::summary::print(&summary);
    if let Some(p) = written {
        crate::say!(
            "  log: {} (open it in Foxglove with foxglove/skinbot-layout.json)",
            p.display()
        );
    }
    if let Some(path) = &a.summary {
        let text = serde_json::to_string_pretty(&summary).context("cannot encode the summary")?;
        skinbot_files::write_file(path, text.as_bytes())?;
        crate::say!("  summary: {}", path.display());
    }
    if result.interrupted {
        Err(CliError::Interrupted(format!(
            "stopped by a signal after {} s of simulation{}",
            summary.steps as f64 * s.simulation().period_ns() as f64 * 1e-9,
            if a.no_log {
                ""
            } else {
                "; the log is complete up to there"
            }
        )))
    } else if summary.completed {
        Ok(())
    } else {
        let f = summary
            .faults
            .first()
            .map(|f| format!("{} at t = {:.3} s", f.message, f.time_s))
            .unwrap_or_default();
        Err(CliError::Faulted(format!("the run ended in a fault: {f}")))
    }
}

/// Starts the live view, prints where it listens, and waits for the app (Ctrl-C stops the
/// waiting, and then the run, cleanly).
fn start_live(a: &RunArgs) -> Result<Live, CliError> {
    skinbot_files::signals::stop_gracefully();
    let live = Live::start(LiveSpec {
        addr: a.live_addr,
        realtime_factor: a.realtime_factor,
    })?;
    crate::say!(
        "live: ws://{}:{} (Foxglove: Open connection → Foxglove WebSocket); waiting up to {} s for it to connect",
        a.live_addr.ip(),
        live.port(),
        a.live_wait
    );
    let connected = live.wait_for_client(
        std::time::Duration::from_secs_f64(a.live_wait),
        skinbot_files::signals::stop_requested,
    );
    crate::say!(
        "live: {}",
        if connected {
            "a client connected; running"
        } else if skinbot_files::signals::stop_requested() {
            "stopped while waiting for a client"
        } else {
            "no client yet; running anyway"
        }
    );
    Ok(live)
}
