//! `skinbot check` and `skinbot run`.

use skinbot_sim::inspection::InspectionPlan;
use std::path::{Path, PathBuf};

use anyhow::Context;
use skinbot_files::Plan;
use skinbot_log::{
    LogSpec, Sink, INSPECTION_BYTES_PER_SAMPLE, MAX_LOG_SAMPLES, PLANE_BYTES_PER_SAMPLE,
    WALK_BYTES_PER_SAMPLE,
};
use skinbot_scenario::{Override, Scenario};

use crate::CliError;

/// The log's message encoding, as the command line names it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Encoding {
    /// Protobuf, with the schemas as protobuf FileDescriptorSets (compact; the default).
    #[default]
    Protobuf,
    /// JSON, with JSON schemas (readable by eye; the paper's log is 1.2 times larger and
    /// 3 times slower to write).
    Json,
}

impl From<Encoding> for skinbot_log::Encoding {
    fn from(e: Encoding) -> Self {
        match e {
            Encoding::Protobuf => skinbot_log::Encoding::Protobuf,
            Encoding::Json => skinbot_log::Encoding::Json,
        }
    }
}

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
    // planned here: reading a scenario plans nothing
    let mission = s.mission().map(skinbot_run::plan::mission).transpose()?;
    if let Some(m) = &mission {
        let every = decimation(&s, None)?;
        let samples = m.log_samples(every);
        let rate = u64::from(m.walk.rate_hz) / every;
        crate::say!(
            "{}: ok (mission {:?}: {} path points, {} phases planned, every foothold within reach; \
             {} control steps at {} Hz; the default log at {rate} Hz holds {samples} samples, about {:.1} MB)",
            a.scenario.display(),
            s.name(),
            m.path.len(),
            m.phases.len(),
            m.log_samples(1),
            m.walk.rate_hz,
            (samples
                * if m.inspection.is_some() {
                    INSPECTION_BYTES_PER_SAMPLE
                } else {
                    WALK_BYTES_PER_SAMPLE
                }) as f64
                / 1e6
        );
        print_margin_map(m);
        if let Some(plan) = &m.inspection {
            print_inspection_plan(plan, m.phases.len(), m.phase_ns());
        }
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
        (sim.steps() * PLANE_BYTES_PER_SAMPLE) as f64 / 1e6
    );
    Ok(())
}

/// An inspection's plan: its stripes and phases, the target's areas by kind, and the
/// coverage the route would give with the foot exactly on it.
fn print_inspection_plan(plan: &InspectionPlan, phases: usize, phase_ns: u64) {
    let r = &plan.route;
    let p = plan.planned();
    let hours = phases as f64 * phase_ns as f64 * 1e-9 / 3600.0;
    crate::say!(
        "inspection plan: {} stripes planned ({:.4} m apart), {} intervals walked, a path of {:.1} m in {phases} phases (about {hours:.2} h of robot time)",
        r.stripes_planned,
        r.spacing,
        r.stripes.len(),
        r.length
    );
    let reachable = p.target_area_m2 - p.unreachable_area_m2 - p.owed_area_m2;
    crate::say!(
        "  target {:.3} m² (keep-outs {:.3} m² excluded): reachable {reachable:.3} m², unreachable {:.3} m², owed to a person {:.3} m² (too near a keep-out for any foothold to see)",
        p.target_area_m2,
        p.keep_out_area_m2,
        p.unreachable_area_m2,
        p.owed_area_m2
    );
    crate::say!(
        "  planned coverage {:.2} % of the target, {:.2} % of the reachable skin, overlap {:.1} %",
        100.0 * p.coverage,
        100.0 * p.reachable_coverage,
        100.0 * p.overlap
    );
}

/// The mission's static margin map (MODEL.md section 12) every 15°, and its minimum.
fn print_margin_map(m: &skinbot_sim::Mission) {
    let rows = skinbot_run::margin::static_margin(&m.walk, 15.0);
    if rows.is_empty() {
        return;
    }
    crate::say!(
        "static margin m_s(φ) at rest, the worst stance of either frame holding (±φ alike):"
    );
    crate::say!("  {:>6}  {:>9}  limit", "φ (°)", "m_s");
    for r in &rows {
        crate::say!("  {:>6.0}  {:>9.6}  {}", r.phi_deg, r.margin, r.limit);
    }
    if let Some(min) = skinbot_run::margin::static_margin_min(&m.walk) {
        crate::say!(
            "  minimum {:.6} ({}) at φ = {:.1}°",
            min.margin,
            min.limit,
            min.phi_deg
        );
    }
}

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

/// The log decimation for `--log-rate` (the default: every sample, an inspection's at
/// [`skinbot_run::INSPECTION_LOG_HZ`]), or a one-line input error.
pub fn decimation(s: &Scenario, log_rate: Option<u32>) -> Result<u64, CliError> {
    skinbot_run::decimation(s, log_rate).map_err(CliError::Input)
}

/// Runs `skinbot run`.
pub fn main(a: RunArgs) -> Result<(), CliError> {
    let s = Scenario::load_with(&a.scenario, &a.set)?;
    let every = decimation(&s, a.log_rate)?;
    let mission = s.mission().map(skinbot_run::plan::mission).transpose()?;
    let target = a
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.mcap", s.name())));
    // every output checked against the input and the others before anything runs
    let mut plan = Plan::reading(&[&a.scenario]);
    if !a.no_log {
        match &mission {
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
        encoding: a.encoding.into(),
    });
    if let Some(m) = &mission {
        let spec = crate::mission::RunSpec {
            summary: a.summary.as_deref(),
            log,
            live,
        };
        return crate::mission::run(&s, m, spec);
    }
    let (result, summary, written) = skinbot_run::record::run(&s, s.kind(), log, live, |_| {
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
        let text = serde_json::to_string_pretty(&summary).context("cannot encode the summary")?;
        skinbot_files::write_file(path, text.as_bytes())?;
        crate::say!("  summary: {}", path.display());
    }
    if result.interrupted {
        Err(CliError::Interrupted(format!(
            "stopped by a signal after {} s of simulation{}",
            summary.periods as f64 * s.simulation().period_ns() as f64 * 1e-9,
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
