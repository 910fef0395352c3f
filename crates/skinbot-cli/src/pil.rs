//! `skinbot pil`: processor in the loop. The plant, RK4 and the reference run here; the
//! controller runs on the firmware (the PIL image under QEMU, or a board on a serial port),
//! one frame pair per control period (skinbot-pil-host).

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::Context;
use skinbot_files::Plan;
use skinbot_pil_host::inject::Faults;
use skinbot_pil_host::qemu::{self, Machine, Qemu};
use skinbot_pil_host::{link::Link, PilReport, PilRun, PilSpec};
use skinbot_scenario::{Override, Scenario};

use crate::logging::LogArgs;
use crate::{parse_override, CliError};

fn machine(name: &str) -> Result<Machine, String> {
    Machine::from_name(name).ok_or_else(|| {
        let names: Vec<_> = Machine::ALL.iter().map(|m| m.name()).collect();
        format!("{name:?}: must be one of {}", names.join(", "))
    })
}

/// Arguments of `skinbot pil`.
#[derive(clap::Args, Debug)]
#[command(group(clap::ArgGroup::new("target").required(true).args(["qemu", "serial"])))]
pub struct Args {
    /// The scenario file (TOML; a run on the plane, not a mission).
    pub scenario: PathBuf,
    /// Override a value of the scenario (as `run --set`).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_override)]
    pub set: Vec<Override>,
    /// Start the PIL image under qemu-system-arm and end it on every exit.
    #[arg(long)]
    pub qemu: bool,
    /// The QEMU machine for --qemu: musca-b1 (Arm Musca-B1, Cortex-M33, PL011 UART) or
    /// netduinoplus2 (STM32F405, Cortex-M4F, USART1; slower under QEMU).
    #[arg(
        long,
        value_name = "NAME",
        default_value = "musca-b1",
        value_parser = machine,
        requires = "qemu",
        conflicts_with = "serial"
    )]
    pub machine: Machine,
    /// The PIL image for --qemu [default: skinbot-pil-<machine> in $SKINBOT_PIL_IMAGES, beside
    /// skinbot, or in firmware/target/thumbv7em-none-eabihf/release/ of the repository skinbot
    /// was built from, the first that has it].
    #[arg(long, value_name = "ELF", requires = "qemu", conflicts_with = "serial")]
    pub image: Option<PathBuf>,
    /// Drive a board through this serial port (or a pseudo-terminal).
    #[arg(long, value_name = "PATH")]
    pub serial: Option<PathBuf>,
    /// The serial port's baud rate (a 1 kHz loop needs 2 Mbaud, firmware/README.md).
    #[arg(
        long,
        value_name = "N",
        default_value_t = 2_000_000,
        requires = "serial",
        conflicts_with = "qemu"
    )]
    pub baud: u32,
    /// Probability that a frame is lost, in each direction.
    #[arg(long, value_name = "P", default_value_t = 0.0)]
    pub drop: f64,
    /// Probability that a frame has one bit flipped, in each direction.
    #[arg(long, value_name = "P", default_value_t = 0.0)]
    pub corrupt: f64,
    /// Probability that a frame arrives --delay-periods late, in each direction.
    #[arg(long, value_name = "P", default_value_t = 0.0)]
    pub delay: f64,
    /// How late a delayed frame arrives, control periods.
    #[arg(long, value_name = "D", default_value_t = 2)]
    pub delay_periods: u32,
    /// Lose N host → firmware frames in a row from simulation time T s: T,N.
    #[arg(long, value_name = "T,N")]
    pub drop_burst: Option<String>,
    /// The fault injection's seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// How long to wait for an answer before the link counts as dead, s.
    #[arg(long, value_name = "S", default_value_t = 5.0)]
    pub timeout: f64,
    /// Write the summary (the run's, with a `pil` object) as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    pub summary: Option<PathBuf>,
    /// The MCAP log [default: <scenario name>-pil.mcap in the current directory].
    #[arg(
        short = 'o',
        long = "output",
        value_name = "FILE.mcap",
        conflicts_with = "no_log"
    )]
    pub output: Option<PathBuf>,
    /// The log's rate and encoding, or none (as `run`'s).
    #[command(flatten)]
    pub log: LogArgs,
}

fn probability(flag: &str, p: f64) -> Result<f64, CliError> {
    if (0.0..=1.0).contains(&p) {
        Ok(p)
    } else {
        Err(CliError::Input(format!(
            "{flag} {p}: must be a probability, from 0 to 1"
        )))
    }
}

fn faults(a: &Args, s: &Scenario) -> Result<Faults, CliError> {
    let (drop, corrupt, delay) = (
        probability("--drop", a.drop)?,
        probability("--corrupt", a.corrupt)?,
        probability("--delay", a.delay)?,
    );
    if drop + corrupt + delay > 1.0 {
        return Err(CliError::Input(format!(
            "--drop {drop} --corrupt {corrupt} --delay {delay}: their sum must be at most 1"
        )));
    }
    if !(1..=1000).contains(&a.delay_periods) {
        return Err(CliError::Input(format!(
            "--delay-periods {}: must be from 1 to 1000",
            a.delay_periods
        )));
    }
    let burst = match &a.drop_burst {
        None => None,
        Some(text) => {
            let bad = || {
                CliError::Input(format!(
                    "--drop-burst {text:?}: must be T,N (from T s, N frames; for example 5,4)"
                ))
            };
            let (t, n) = text.split_once(',').ok_or_else(bad)?;
            let t: f64 = t.trim().parse().map_err(|_| bad())?;
            let n: u32 = n.trim().parse().map_err(|_| bad())?;
            if !(0.0..=s.simulation().duration_s()).contains(&t) || n == 0 {
                return Err(CliError::Input(format!(
                    "--drop-burst {text:?}: T must be within the run (0 to {} s) and N at least 1",
                    s.simulation().duration_s()
                )));
            }
            let tick = (t * 1e9 / s.simulation().period_ns() as f64).round() as u64;
            Some((tick, n))
        }
    };
    Ok(Faults {
        drop,
        corrupt,
        delay,
        delay_periods: a.delay_periods,
        seed: a.seed,
        burst,
    })
}

fn print(r: &PilReport) {
    crate::say!(
        "  pil: {} exchanges · firmware step {}..{} instructions (mean {:.0}) · round trip {:.0} µs median, {:.0} µs p99 · {:.1} s wall",
        r.exchanges,
        r.cost_min,
        r.cost_max,
        r.cost_mean,
        r.round_trip_median_us,
        r.round_trip_p99_us,
        r.wall_s
    );
    let (o, i) = (&r.to_firmware, &r.from_firmware);
    crate::say!(
        "  frames to the firmware {} (dropped {}, corrupted {}, delayed {}) · from it {} (dropped {}, corrupted {}, delayed {})",
        o.frames, o.dropped, o.corrupted, o.delayed, i.frames, i.dropped, i.corrupted, i.delayed
    );
    crate::say!(
        "  refused by the firmware {} · by the host {} · late {} · held {} · firmware faults {} · differing from the host's f32 controller {}",
        r.refused_by_firmware, r.refused_by_host, r.late, r.held, r.firmware_faults, r.mismatches
    );
}

/// Refuses what pil cannot run: a mission, more periods than the protocol counts, a
/// timeout out of range.
fn check_args(a: &Args, s: &Scenario) -> Result<(), CliError> {
    if s.mission().is_some() {
        return Err(CliError::Input(format!(
            "{}: a mission (a walk): pil runs scenarios on the plane",
            a.scenario.display()
        )));
    }
    if s.simulation().steps() >= u64::from(u32::MAX) {
        return Err(CliError::Input(format!(
            "{}: {} control periods: the protocol's sequence numbers allow fewer than 2^32",
            a.scenario.display(),
            s.simulation().steps()
        )));
    }
    if !(0.01..=3600.0).contains(&a.timeout) {
        return Err(CliError::Input(format!(
            "--timeout {}: must be from 0.01 to 3600 s",
            a.timeout
        )));
    }
    Ok(())
}

/// The link to the firmware: a serial port, or QEMU started with the image (named, or
/// found), and the image taken.
fn connect(a: &Args) -> Result<(Option<Qemu>, Link, Option<PathBuf>), CliError> {
    if let Some(path) = &a.serial {
        return Ok((
            None,
            Link::serial(path, a.baud).map_err(CliError::Input)?,
            None,
        ));
    }
    let image = match &a.image {
        Some(path) => path.clone(),
        None => a
            .machine
            .find_image(&qemu::default_places())
            .map_err(|e| CliError::Other(anyhow::anyhow!(e)))?,
    };
    let (q, l) = Qemu::start(&image, a.machine).map_err(|e| CliError::Other(anyhow::anyhow!(e)))?;
    Ok((Some(q), l, Some(image)))
}

/// The run's first lines: what runs where.
fn say_start(a: &Args, s: &Scenario, qemu: Option<&Qemu>, image: Option<&Path>) {
    crate::say!(
        "pil {} · controller {} on {} · {} periods",
        s.name(),
        s.kind().name(),
        match (&a.serial, qemu) {
            (Some(p), _) => format!("{} at {} baud", p.display(), a.baud),
            (None, Some(q)) => format!("QEMU {} (pid {})", a.machine.name(), q.pid()),
            _ => String::new(),
        },
        s.simulation().steps()
    );
    if let Some(image) = image {
        crate::say!("  image: {}", image.display());
    }
    if qemu.is_some_and(|q| !q.dies_with_skinbot()) {
        crate::say!(
            "  note: no setpriv on the PATH: after a SIGKILL, QEMU ends by its watchdog (3.4 s)"
        );
    }
}

/// Runs `skinbot pil`.
pub fn main(a: Args) -> Result<(), CliError> {
    let s = Scenario::load_with(&a.scenario, &a.set)?;
    check_args(&a, &s)?;
    let faults = faults(&a, &s)?;
    let every = a.log.every(&s)?;
    let target = a
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}-pil.mcap", s.name())));
    let mut plan = Plan::reading(&[&a.scenario]);
    if !a.log.no_log {
        a.log.check_size(&a.scenario, &s, None, every)?;
        plan.output("-o", &target)?;
    }
    if let Some(path) = &a.summary {
        plan.output("--summary", path)?;
    }
    // SIGINT and SIGTERM end the run at its next period: QEMU is stopped, the log finished
    skinbot_files::signals::stop_gracefully();
    let (mut qemu, mut link, image) = connect(&a)?;
    say_start(&a, &s, qemu.as_ref(), image.as_deref());
    let spec = PilSpec {
        faults,
        timeout: Duration::from_secs_f64(a.timeout),
        log: a.log.spec(&target, every),
        keep_going: &|| !skinbot_files::signals::stop_requested(),
    };
    let out = skinbot_pil_host::run(&s, &mut link, spec);
    // what the image said before it went (a panic, its watchdog), for a link that died
    let said = match (&out, qemu.as_mut()) {
        (Err(skinbot_pil_host::Error::Link(_)), Some(q)) => {
            let _ = q.wait_exit(Duration::from_secs(1));
            q.stop();
            let text = q.output();
            (!text.is_empty()).then(|| format!(" (QEMU: {text})"))
        }
        _ => None,
    };
    drop(qemu);
    let run = out.map_err(|e| refusal(&a, e, said))?;
    crate::summary::print(&run.summary);
    print(&run.report);
    if let Some(p) = &run.log {
        crate::say!("  log: {} (its /pil channel: every exchange)", p.display());
    }
    if let Some(path) = &a.summary {
        write_summary(&a, path, &run)?;
    }
    outcome(&s, &run)
}

/// A PIL run's error as the command line says it (`said`: what QEMU printed, for a link that
/// died).
fn refusal(a: &Args, e: skinbot_pil_host::Error, said: Option<String>) -> CliError {
    match e {
        skinbot_pil_host::Error::Refused(m) => CliError::Input(format!(
            "{}: the firmware refused the configuration: {m}",
            a.scenario.display()
        )),
        skinbot_pil_host::Error::Config(m) => CliError::Input(format!(
            "{}: the scenario cannot be sent to the firmware: {m}",
            a.scenario.display()
        )),
        other => CliError::Other(anyhow::anyhow!("{other}{}", said.unwrap_or_default())),
    }
}

/// `--summary`: the run's summary with a `pil` object, the link's report and the board.
fn write_summary(a: &Args, path: &Path, run: &PilRun) -> Result<(), CliError> {
    let mut v = serde_json::to_value(&run.summary).context("cannot encode the summary")?;
    if let Some(m) = v.as_object_mut() {
        let mut pil = serde_json::to_value(&run.report).context("cannot encode the summary")?;
        // which board: the QEMU machine, or null for a board on --serial
        if let Some(p) = pil.as_object_mut() {
            let machine = a.serial.is_none().then(|| a.machine.name());
            p.insert("machine".into(), serde_json::json!(machine));
        }
        m.insert("pil".into(), pil);
    }
    let text = serde_json::to_string_pretty(&v).context("cannot encode the summary")?;
    skinbot_files::write_file(path, text.as_bytes())?;
    crate::say!("  summary: {}", path.display());
    Ok(())
}

/// The exit code: the firmware's stop or mismatched answers (3), a signal (130, 143), a
/// fault (3), or done.
fn outcome(s: &Scenario, run: &PilRun) -> Result<(), CliError> {
    if let Some(stop) = &run.report.stop {
        return Err(CliError::Faulted(if stop.code == "no_answer" {
            format!(
                "no answer from the firmware for {} periods at t = {} s: the run ended there",
                skinbot_pil_host::MAX_HOLD + 2,
                stop.t
            )
        } else {
            format!(
                "the firmware stopped at t = {} s ({}): the run ended there",
                stop.t, stop.code
            )
        }));
    }
    if let Some(m) = &run.report.first_mismatch {
        return Err(CliError::Faulted(format!(
            "{} answers differ from the host's f32 controller on the same frames; the first: {m}",
            run.report.mismatches
        )));
    }
    if run.result.interrupted {
        return Err(CliError::Interrupted(format!(
            "stopped by a signal after {} s of simulation",
            run.summary.periods as f64 * s.simulation().period_ns() as f64 * 1e-9
        )));
    }
    if !run.summary.completed {
        let f = run
            .summary
            .faults
            .first()
            .map(|f| format!("{} at t = {:.3} s", f.message, f.time_s))
            .unwrap_or_default();
        return Err(CliError::Faulted(format!("the run ended in a fault: {f}")));
    }
    Ok(())
}
