//! Processor in the loop, the host's side: the scenario's plant, RK4 and reference run here;
//! the controller runs on the firmware, one frame pair per control period in lockstep over a
//! [`link::Link`] (QEMU's UART through [`qemu::Qemu`], or a board's serial port). The host
//! applies the torque of the period's answer, or the last one it received when there is none
//! (and says so on `/log`); faults are injected in both directions by [`inject`].
//!
//! Every segment sent is also handed to a [`skinbot_pil::Station`] built for the host, the
//! same f32 controller on the same frames: each of the firmware's answers is compared with
//! its answer bit for bit ([`PilReport::mismatches`]).

#![deny(missing_docs)]

pub mod inject;
pub mod link;
mod pieces;
pub mod qemu;
mod report;

pub use report::{Error, PilReport, PilRun, Stop};
/// Periods the firmware holds the last good torque before it stops (the protocol's).
pub use skinbot_pil::MAX_HOLD;

use std::time::{Duration, Instant};

use nalgebra::Vector3;
use skinbot_log::messages::Pil;
use skinbot_log::{Level, LogSpec};
use skinbot_pil::{
    decode, Command, Config, ControllerCode, Frame, NoMeter, Refusal, Sample, Station, Status,
    MAX_WIRE,
};
use skinbot_run::record::Recorder;
use skinbot_scenario::Scenario;
use skinbot_sim::{Actuation, ControllerKind, Metrics, RunResult, TimedFault};

use inject::{Counts, Fate, Faults, Injector};
use link::Link;
use pieces::{code_name, f3, framed, same, segments, status_name, torque};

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

/// Runs `s` with its controller on the firmware at the other end of `link`.
pub fn run(s: &Scenario, link: &mut Link, spec: PilSpec<'_>) -> Result<PilRun, Error> {
    let kind = s.kind();
    let mut mirror = Station::new();
    configure(link, &mut mirror, s, kind)?;
    let mut report = PilReport::default();
    let mut link_error: Option<Error> = None;
    let faults = spec.faults;
    let timeout = spec.timeout;
    let keep_going = spec.keep_going;
    let started = Instant::now();
    let mut rtts: Vec<f32> = Vec::new();
    let mut costs = (u32::MAX, 0u32, 0f64, 0u64);
    let drive = |rec: &mut Recorder<'_>| {
        let mut sim = s.to_simulation(kind);
        let mut metrics = Metrics::new(sim.bounds());
        let mut timed_faults = Vec::new();
        let mut to_fw = Injector::new(faults, 0);
        let mut from_fw = Injector::new(faults, 1);
        let mut out_queue: Vec<(u64, Vec<u8>)> = Vec::new();
        let mut in_queue: Vec<(u64, Vec<u8>)> = Vec::new();
        let mut last_tau = Vector3::zeros();
        // the sequence number of the answer whose torque the host applies (0: none yet)
        let mut last_seq = 0u32;
        let mut interrupted = false;
        let period_ns = sim.period_ns();
        let mut held_run = 0u64;
        loop {
            let c = sim.current();
            if c.tick >= sim.steps() {
                break;
            }
            if !keep_going() {
                interrupted = true;
                break;
            }
            let seq = u32::try_from(c.tick + 1).unwrap_or(u32::MAX);
            let ns = c.tick * period_ns;
            let r = &c.reference;
            let sample = Sample {
                seq,
                tick: u32::try_from(c.tick).unwrap_or(u32::MAX),
                q: f3(&c.q),
                qd: f3(&c.qd),
                x_d: f3(&r.pos),
                xdot_d: f3(&r.vel),
                xddot_d: f3(&r.acc),
            };
            let wire = framed(&Frame::Sample(sample));
            // what goes on the wire this period: the delayed frames now due, then this one
            let mut bytes = Vec::new();
            out_queue.retain(|(due, w)| {
                if *due <= c.tick {
                    bytes.extend_from_slice(w);
                    false
                } else {
                    true
                }
            });
            let in_burst = faults
                .burst
                .is_some_and(|(t0, n)| c.tick >= t0 && c.tick < t0 + u64::from(n));
            match to_fw.fate(wire.len() - 2, in_burst) {
                Fate::Deliver => bytes.extend_from_slice(&wire),
                Fate::Drop => {}
                Fate::Corrupt(i, bit) => bytes.extend(inject::corrupt(&wire, i, bit)),
                Fate::Delay(d) => out_queue.push((c.tick + u64::from(d), wire)),
            }
            let segs = segments(&bytes);
            report.segments_to_firmware += segs.len() as u64;
            let mut expected = Vec::with_capacity(segs.len());
            let mut buf = [0u8; MAX_WIRE];
            for seg in &segs {
                let n = mirror.handle(seg, &mut NoMeter, &mut buf);
                expected.push(buf.get(..n).map(|w| decode(w.get(1..n - 1).unwrap_or(&[]))));
            }
            let t0 = Instant::now();
            let mut answers = Vec::with_capacity(segs.len());
            if !bytes.is_empty() {
                if let Err(e) = link.send_by(&bytes, Instant::now() + timeout) {
                    link_error = Some(Error::Link(format!("cannot write to the link: {e}")));
                    break;
                }
            }
            for _ in 0..segs.len() {
                match link.segment(timeout) {
                    Ok(Some(a)) => answers.push(a),
                    Ok(None) => {
                        link_error = Some(Error::Link(format!(
                            "the firmware did not answer within {timeout:?} at t = {} s",
                            c.t
                        )));
                        break;
                    }
                    Err(e) => {
                        link_error = Some(Error::Link(format!("the link at t = {} s: {e}", c.t)));
                        break;
                    }
                }
            }
            if link_error.is_some() {
                break;
            }
            if !segs.is_empty() {
                rtts.push(t0.elapsed().as_secs_f32() * 1e6);
            }
            report.exchanges += 1;
            // the firmware's answers against the host's own station's, before the way back
            for (got, want) in answers.iter().zip(&expected) {
                let ok = matches!((decode(got), want), (Ok(Frame::Command(a)), Some(Ok(Frame::Command(b)))) if same(&a, b));
                if !ok {
                    report.mismatches += 1;
                    if report.first_mismatch.is_none() {
                        report.first_mismatch = Some(format!(
                            "tick {}: the firmware answered {:?}, the host's station {:?}",
                            c.tick,
                            decode(got),
                            want
                        ));
                    }
                }
            }
            // the way back: each answer's fate, then the delayed ones now due
            let mut arrived: Vec<Vec<u8>> = Vec::new();
            for a in answers {
                match from_fw.fate(a.len(), false) {
                    Fate::Deliver => arrived.push(a),
                    Fate::Drop => {}
                    Fate::Corrupt(i, bit) => {
                        let mut w = a.clone();
                        if let Some(b) = w.get_mut(i) {
                            *b ^= 1 << bit;
                        }
                        arrived.push(w);
                    }
                    Fate::Delay(d) => in_queue.push((c.tick + u64::from(d), a)),
                }
            }
            in_queue.retain(|(due, a)| {
                if *due <= c.tick {
                    arrived.push(a.clone());
                    false
                } else {
                    true
                }
            });
            let mut usable: Option<Command> = None;
            let mut stopped: Option<Command> = None;
            let mut last_seen: Option<Command> = None;
            // the newest torque among the answers that came (a late one, or a holding one,
            // carries the firmware's last good torque)
            let mut newest: Option<Command> = None;
            for a in arrived {
                // a corrupted answer may split in two at a zero it gained
                for part in segments(&a) {
                    match decode(part) {
                        Ok(Frame::Command(cmd)) => {
                            // (a late answer carries an older, smaller count)
                            report.refused_by_firmware =
                                report.refused_by_firmware.max(u64::from(cmd.refused));
                            last_seen = Some(cmd);
                            if cmd.status != Status::Stopped
                                && newest.is_none_or(|n: Command| cmd.seq > n.seq)
                            {
                                newest = Some(cmd);
                            }
                            match cmd.status {
                                Status::Stopped => stopped = Some(cmd),
                                Status::Ok | Status::Fault if cmd.seq == seq => usable = Some(cmd),
                                Status::Ok | Status::Fault => report.late += 1,
                                Status::Holding => {}
                            }
                        }
                        _ => report.refused_by_host += 1,
                    }
                }
            }
            if let Some(cmd) = stopped {
                let code = Refusal::of(cmd.code).map_or("?", Refusal::name);
                report.stop = Some(Stop {
                    t: c.t,
                    tick: c.tick,
                    code,
                });
                rec.note(
                    ns,
                    Level::Error,
                    &format!(
                        "the firmware stopped at t = {} s ({code}): zero torque, the run ends",
                        c.t
                    ),
                );
                break;
            }
            let tau = match usable {
                Some(cmd) => {
                    if held_run > 0 {
                        rec.note(
                            ns,
                            Level::Info,
                            &format!(
                                "answers again at t = {} s after {held_run} held period(s)",
                                c.t
                            ),
                        );
                    }
                    held_run = 0;
                    if cmd.status == Status::Fault {
                        report.firmware_faults += 1;
                    }
                    costs = (
                        costs.0.min(cmd.cost),
                        costs.1.max(cmd.cost),
                        costs.2 + f64::from(cmd.cost),
                        costs.3 + 1,
                    );
                    last_seq = cmd.seq;
                    last_tau = torque(&cmd);
                    last_tau
                }
                None => {
                    if let Some(n) = newest.filter(|n| n.seq > last_seq) {
                        last_seq = n.seq;
                        last_tau = torque(&n);
                    }
                    report.held += 1;
                    held_run += 1;
                    if held_run == 1 {
                        rec.note(
                            ns,
                            Level::Warning,
                            &format!("no answer for t = {} s: the host applies the last torque it received", c.t),
                        );
                    }
                    if held_run > u64::from(MAX_HOLD) + 1 {
                        // the firmware would have stopped, had it heard: the host stops too
                        report.stop = Some(Stop {
                            t: c.t,
                            tick: c.tick,
                            code: "no_answer",
                        });
                        rec.note(
                            ns,
                            Level::Error,
                            &format!("no answer for {held_run} periods at t = {} s: the host stops, the run ends", c.t),
                        );
                        break;
                    }
                    if held_run > u64::from(MAX_HOLD) {
                        // held as long as the firmware holds: zero torque, as it stops
                        if held_run == u64::from(MAX_HOLD) + 1 {
                            rec.note(
                                ns,
                                Level::Warning,
                                &format!("held {MAX_HOLD} periods at t = {} s: the host applies zero torque", c.t),
                            );
                        }
                        Vector3::zeros()
                    } else {
                        last_tau
                    }
                }
            };
            let cmd = usable.or(last_seen);
            let counts = |f: fn(&Counts) -> u64| {
                u32::try_from(f(&to_fw.counts) + f(&from_fw.counts)).unwrap_or(u32::MAX)
            };
            rec.pil(
                c.tick,
                ns,
                &Pil {
                    timestamp: skinbot_log::messages::time(ns),
                    seq,
                    status: usable.map_or("none", |u| status_name(u.status)).to_string(),
                    code: cmd.map_or("", |u| code_name(&u)).to_string(),
                    held: usable.is_none(),
                    round_trip_us: if segs.is_empty() {
                        0.0
                    } else {
                        rtts.last().copied().unwrap_or(0.0)
                    },
                    instructions: usable.map_or(0, |u| u.cost),
                    refused: u32::try_from(report.refused_by_firmware).unwrap_or(u32::MAX),
                    dropped: counts(|k| k.dropped),
                    corrupted: counts(|k| k.corrupted),
                    delayed: counts(|k| k.delayed),
                    late: u32::try_from(report.late).unwrap_or(u32::MAX),
                },
            );
            let step = sim.step_with(Actuation::Torque(tau), &mut metrics, &mut |smp| {
                rec.sample(smp)
            });
            if let Err(fault) = step {
                timed_faults.push(TimedFault { time_ns: ns, fault });
                break;
            }
        }
        report.to_firmware = to_fw.counts;
        report.from_firmware = from_fw.counts;
        let c = sim.current();
        let completed = timed_faults.is_empty()
            && !interrupted
            && report.stop.is_none()
            && link_error.is_none()
            && c.tick >= sim.steps();
        RunResult {
            controller: kind,
            steps: c.tick,
            completed,
            interrupted,
            faults: timed_faults,
            metrics,
            final_state: skinbot_sim::plant::join(&c.q, &c.qd),
        }
    };
    let (result, summary, log) = skinbot_run::record::run_pil(s, kind.name(), spec.log, drive)?;
    if let Some(e) = link_error {
        return Err(e);
    }
    report.wall_s = started.elapsed().as_secs_f64();
    report.bytes_out = link.bytes_out;
    report.bytes_in = link.bytes_in;
    if costs.3 > 0 {
        (report.cost_min, report.cost_max) = (costs.0, costs.1);
        report.cost_mean = costs.2 / costs.3 as f64;
    }
    rtts.sort_by(f32::total_cmp);
    let pct = |p: f64| {
        rtts.get(((rtts.len() as f64 - 1.0) * p).round() as usize)
            .map_or(0.0, |v| f64::from(*v))
    };
    report.round_trip_median_us = pct(0.5);
    report.round_trip_p99_us = pct(0.99);
    Ok(PilRun {
        result,
        summary,
        report,
        log,
    })
}
