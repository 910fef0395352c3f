//! Processor in the loop, the host's side: the scenario's plant, RK4 and reference run here;
//! the controller runs on the firmware, one frame pair per control period in lockstep over a
//! [`link::Link`] (QEMU's UART through [`qemu::Qemu`], or a board's serial port). The host
//! applies the torque of the period's answer, or the last one it received when there is none
//! (and says so on `/log`); faults are injected in both directions by [`inject`]. The loop
//! is skinbot-run's (`drive`), with the firmware as its source of torques (`firmware.rs`).
//!
//! Every segment sent is also handed to a [`skinbot_pil::Station`] built for the host, the
//! same f32 controller on the same frames: each of the firmware's answers is compared with
//! its answer bit for bit ([`PilReport::mismatches`]).

#![deny(missing_docs)]

mod firmware;
pub mod inject;
pub mod link;
mod pieces;
pub mod qemu;
mod report;

pub use report::{Error, PilReport, PilRun, Stop};
/// Periods the firmware holds the last good torque before it stops (the protocol's).
pub use skinbot_pil::MAX_HOLD;

use std::time::{Duration, Instant};

use skinbot_log::LogSpec;
use skinbot_pil::{decode, Config, ControllerCode, Frame, NoMeter, Station, MAX_WIRE};
use skinbot_run::record::Run;
use skinbot_scenario::Scenario;
use skinbot_sim::ControllerKind;

use firmware::Firmware;
use inject::Faults;
use link::Link;
use pieces::{framed, segments};

/// What a PIL run asks for.
pub struct PilSpec<'a> {
    /// The injected faults.
    pub faults: Faults,
    /// How long the host waits for an answer before it gives up on the link.
    pub timeout: Duration,
    /// The log (with its `/pil` channel).
    pub log: Option<LogSpec<'a>>,
    /// Asked every period: false ends the run there (interrupted).
    pub keep_going: &'a dyn Fn() -> bool,
}

/// Configures the firmware (and the host's station) for `s` with `kind`.
fn configure(
    link: &mut Link,
    mirror: &mut Station,
    s: &Scenario,
    kind: ControllerKind,
) -> Result<(), Error> {
    let code = match kind {
        ControllerKind::BlfFuzzy => ControllerCode::BlfFuzzy,
        ControllerKind::Smc => ControllerCode::Smc,
    };
    let cfg = Config::of(code, s.blf(), s.smc()).map_err(|e| Error::Config(e.to_string()))?;
    let mut out = [0u8; MAX_WIRE];
    // sent again every 100 ms until answered (a UART drops what comes before it is enabled),
    // each time with the next seq; only the answer to the latest counts
    let start = std::time::Instant::now();
    let within = Duration::from_secs(20);
    let unanswered = |why: &str| {
        Error::Link(format!(
            "the firmware did not answer the configuration within 20 s{why}"
        ))
    };
    let mut attempt = 0u32;
    loop {
        if start.elapsed() > within {
            return Err(unanswered(""));
        }
        let w = framed(&Frame::Config(Config {
            seq: attempt,
            ..cfg
        }));
        for seg in segments(&w) {
            mirror.handle(seg, &mut NoMeter, &mut out);
        }
        // a firmware that stops reading fills the link: the writes end at the 20 s too
        link.send_by(&w, start + within)
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::TimedOut => unanswered(&format!(" ({e})")),
                _ => Error::Link(format!("cannot write to the link: {e}")),
            })?;
        let deadline = std::time::Instant::now() + Duration::from_millis(100);
        while let Some(left) = deadline.checked_duration_since(std::time::Instant::now()) {
            let Some(seg) = link
                .segment(left)
                .map_err(|e| Error::Link(format!("the link, at the configuration: {e}")))?
            else {
                break;
            };
            match decode(&seg) {
                Ok(Frame::ConfigReply(r)) if r.seq == attempt && r.ok => return Ok(()),
                Ok(Frame::ConfigReply(r)) if r.seq == attempt => {
                    return Err(Error::Refused(format!(
                        "{}{} = {}",
                        r.param_name(),
                        if r.index == 0xFF {
                            String::new()
                        } else {
                            format!("[{}]", r.index)
                        },
                        r.value
                    )))
                }
                // an answer to an earlier attempt, or to its part that came in
                _ => {}
            }
        }
        attempt += 1;
    }
}

/// Runs `s` with its controller on the firmware at the other end of `link`: configured, then
/// driven period by period through skinbot-run's loop, the firmware its [`Source`](skinbot_run::drive::Source).
pub fn run(s: &Scenario, link: &mut Link, spec: PilSpec<'_>) -> Result<PilRun, Error> {
    let kind = s.kind();
    let mut mirror = Station::new();
    configure(link, &mut mirror, s, kind)?;
    let started = Instant::now();
    let mut fw = Firmware::new(link, mirror, spec.faults, spec.timeout, spec.keep_going);
    let how = Run {
        scenario: s,
        kind,
        name: kind.name(),
        log: spec.log,
        live: None,
        pil: true,
    };
    let (result, summary, log) = skinbot_run::record::run_source(how, &mut fw, &mut |_| true)?;
    if let Some(e) = fw.link_error.take() {
        return Err(e);
    }
    let report = fw.finish(started.elapsed().as_secs_f64());
    Ok(PilRun {
        result,
        summary,
        report,
        log,
    })
}
