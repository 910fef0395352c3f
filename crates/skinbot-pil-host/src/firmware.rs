//! The firmware as the run's controller: a [`Source`] whose every period is one exchange
//! over the link. The period's sample goes out (with the injected faults of the way there),
//! one answer comes back per segment written (with those of the way back), every answer is
//! checked against the host's own station on the same frames, and the torque to apply is
//! chosen by the fault contract (firmware/PROTOCOL.md).

use std::time::{Duration, Instant};

use nalgebra::Vector3;
use skinbot_log::messages::Pil;
use skinbot_log::Level;
use skinbot_pil::{decode, Command, Frame, NoMeter, Refusal, Sample, Station, Status, MAX_WIRE};
use skinbot_run::drive::{Next, Source};
use skinbot_run::record::Recorder;
use skinbot_sim::{Actuation, Current, Simulation};

use crate::inject::{self, Fate, Faults, Injector};
use crate::link::Link;
use crate::pieces::{code_name, f3, framed, same, segments, status_name, torque};
use crate::report::{Error, PilReport, Stop};
use crate::MAX_HOLD;

/// The controller step's cost over the answers used: smallest, largest, sum, count.
#[derive(Clone, Copy, Debug)]
struct Costs {
    min: u32,
    max: u32,
    sum: f64,
    n: u64,
}

impl Costs {
    fn add(&mut self, cost: u32) {
        (self.min, self.max) = (self.min.min(cost), self.max.max(cost));
        self.sum += f64::from(cost);
        self.n += 1;
    }
}

/// What the answers of a period say, once sorted.
#[derive(Default)]
struct Answers {
    /// The answer to this period's sample (ok or fault).
    usable: Option<Command>,
    /// An answer `stopped`.
    stopped: Option<Command>,
    /// The last answer seen.
    last: Option<Command>,
    /// The newest torque among them (a late or a holding answer carries the last good one).
    newest: Option<Command>,
}

/// The firmware at the other end of the link, driving the run.
pub(crate) struct Firmware<'a> {
    link: &'a mut Link,
    /// The host's own station, given every segment the firmware is given.
    mirror: Station,
    timeout: Duration,
    keep_going: &'a dyn Fn() -> bool,
    faults: Faults,
    to_fw: Injector,
    from_fw: Injector,
    /// Frames delayed by injection, with the tick they are due at, each way.
    out_queue: Vec<(u64, Vec<u8>)>,
    in_queue: Vec<(u64, Vec<u8>)>,
    /// The torque the host applies while it has no usable answer, and that answer's seq.
    last_tau: Vector3<f64>,
    last_seq: u32,
    /// Periods held in a row.
    held_run: u64,
    costs: Costs,
    rtts: Vec<f32>,
    pub(crate) report: PilReport,
    pub(crate) link_error: Option<Error>,
}

impl<'a> Firmware<'a> {
    /// The firmware, configured, with the host's station `mirror` configured alike.
    pub(crate) fn new(
        link: &'a mut Link,
        mirror: Station,
        faults: Faults,
        timeout: Duration,
        keep_going: &'a dyn Fn() -> bool,
    ) -> Self {
        Firmware {
            link,
            mirror,
            timeout,
            keep_going,
            faults,
            to_fw: Injector::new(faults, 0),
            from_fw: Injector::new(faults, 1),
            out_queue: Vec::new(),
            in_queue: Vec::new(),
            last_tau: Vector3::zeros(),
            last_seq: 0,
            held_run: 0,
            costs: Costs {
                min: u32::MAX,
                max: 0,
                sum: 0.0,
                n: 0,
            },
            rtts: Vec::new(),
            report: PilReport::default(),
            link_error: None,
        }
    }

    /// The bytes this period writes: the delayed frames now due, then its sample with its
    /// fate.
    fn outgoing(&mut self, c: &Current) -> Vec<u8> {
        let r = &c.reference;
        let sample = Sample {
            seq: seq_of(c.tick),
            tick: u32::try_from(c.tick).unwrap_or(u32::MAX),
            q: f3(&c.q),
            qd: f3(&c.qd),
            x_d: f3(&r.pos),
            xdot_d: f3(&r.vel),
            xddot_d: f3(&r.acc),
        };
        let wire = framed(&Frame::Sample(sample));
        let mut bytes = Vec::new();
        self.out_queue.retain(|(due, w)| {
            let now = *due <= c.tick;
            if now {
                bytes.extend_from_slice(w);
            }
            !now
        });
        let in_burst = self
            .faults
            .burst
            .is_some_and(|(t0, n)| c.tick >= t0 && c.tick < t0 + u64::from(n));
        match self.to_fw.fate(wire.len() - 2, in_burst) {
            Fate::Deliver => bytes.extend_from_slice(&wire),
            Fate::Drop => {}
            Fate::Corrupt(i, bit) => bytes.extend(inject::corrupt(&wire, i, bit)),
            Fate::Delay(d) => self.out_queue.push((c.tick + u64::from(d), wire)),
        }
        bytes
    }

    /// What the host's station answers to each segment of `bytes`.
    fn expected(&mut self, bytes: &[u8]) -> Vec<Option<Result<Frame, Refusal>>> {
        let mut buf = [0u8; MAX_WIRE];
        segments(bytes)
            .into_iter()
            .map(|seg| {
                let n = self.mirror.handle(seg, &mut NoMeter, &mut buf);
                buf.get(..n)
                    .map(|w| decode(w.get(1..n.saturating_sub(1)).unwrap_or(&[])))
            })
            .collect()
    }

    /// Writes `bytes` and reads `n` answers, one per segment, each within the timeout.
    fn exchange(&mut self, c: &Current, bytes: &[u8], n: usize) -> Result<Vec<Vec<u8>>, Error> {
        let t0 = Instant::now();
        if !bytes.is_empty() {
            self.link
                .send_by(bytes, t0 + self.timeout)
                .map_err(|e| Error::Link(format!("cannot write to the link: {e}")))?;
        }
        let mut answers = Vec::with_capacity(n);
        for _ in 0..n {
            match self.link.segment(self.timeout) {
                Ok(Some(a)) => answers.push(a),
                Ok(None) => {
                    return Err(Error::Link(format!(
                        "the firmware did not answer within {:?} at t = {} s",
                        self.timeout, c.t
                    )))
                }
                Err(e) => return Err(Error::Link(format!("the link at t = {} s: {e}", c.t))),
            }
        }
        if n > 0 {
            self.rtts.push(t0.elapsed().as_secs_f32() * 1e6);
        }
        Ok(answers)
    }

    /// Counts the firmware's answers that differ from the host's station's, before the way
    /// back.
    fn compare(&mut self, tick: u64, got: &[Vec<u8>], want: &[Option<Result<Frame, Refusal>>]) {
        for (got, want) in got.iter().zip(want) {
            let ok = matches!(
                (decode(got), want),
                (Ok(Frame::Command(a)), Some(Ok(Frame::Command(b)))) if same(&a, b)
            );
            if ok {
                continue;
            }
            self.report.mismatches += 1;
            if self.report.first_mismatch.is_none() {
                self.report.first_mismatch = Some(format!(
                    "tick {tick}: the firmware answered {:?}, the host's station {:?}",
                    decode(got),
                    want
                ));
            }
        }
    }

    /// The answers as they arrive: each with its fate on the way back, then the delayed ones
    /// now due.
    fn way_back(&mut self, tick: u64, answers: Vec<Vec<u8>>) -> Vec<Vec<u8>> {
        let mut arrived = Vec::new();
        for a in answers {
            match self.from_fw.fate(a.len(), false) {
                Fate::Deliver => arrived.push(a),
                Fate::Drop => {}
                Fate::Corrupt(i, bit) => {
                    let mut w = a;
                    if let Some(b) = w.get_mut(i) {
                        *b ^= 1 << bit;
                    }
                    arrived.push(w);
                }
                Fate::Delay(d) => self.in_queue.push((tick + u64::from(d), a)),
            }
        }
        self.in_queue.retain(|(due, a)| {
            let now = *due <= tick;
            if now {
                arrived.push(a.clone());
            }
            !now
        });
        arrived
    }

    /// The arrived answers sorted for the period of sequence number `seq`.
    fn sort(&mut self, arrived: &[Vec<u8>], seq: u32) -> Answers {
        let mut out = Answers::default();
        // a corrupted answer may split in two at a zero it gained
        for part in arrived.iter().flat_map(|a| segments(a)) {
            let Ok(Frame::Command(cmd)) = decode(part) else {
                self.report.refused_by_host += 1;
                continue;
            };
            // (a late answer carries an older, smaller count)
            let refused = u64::from(cmd.refused);
            self.report.refused_by_firmware = self.report.refused_by_firmware.max(refused);
            out.last = Some(cmd);
            if cmd.status != Status::Stopped && out.newest.is_none_or(|n| cmd.seq > n.seq) {
                out.newest = Some(cmd);
            }
            match cmd.status {
                Status::Stopped => out.stopped = Some(cmd),
                Status::Ok | Status::Fault if cmd.seq == seq => out.usable = Some(cmd),
                Status::Ok | Status::Fault => self.report.late += 1,
                Status::Holding => {}
            }
        }
        out
    }

    /// The torque of this period's usable answer.
    fn answered(&mut self, c: &Current, cmd: &Command, rec: &mut Recorder<'_>) -> Vector3<f64> {
        if self.held_run > 0 {
            let text = format!(
                "answers again at t = {} s after {} held period(s)",
                c.t, self.held_run
            );
            rec.note(c.time_ns, Level::Info, &text);
        }
        self.held_run = 0;
        if cmd.status == Status::Fault {
            self.report.firmware_faults += 1;
        }
        self.costs.add(cmd.cost);
        self.last_seq = cmd.seq;
        self.last_tau = torque(cmd);
        self.last_tau
    }

    /// The torque held without a usable answer: the newest received, zero once held as long
    /// as the firmware holds; `None` when the host stops too.
    fn held(
        &mut self,
        c: &Current,
        newest: Option<Command>,
        rec: &mut Recorder<'_>,
    ) -> Option<Vector3<f64>> {
        let ns = c.time_ns;
        if let Some(n) = newest.filter(|n| n.seq > self.last_seq) {
            self.last_seq = n.seq;
            self.last_tau = torque(&n);
        }
        self.report.held += 1;
        self.held_run += 1;
        let hold = u64::from(MAX_HOLD);
        if self.held_run == 1 {
            let text = format!(
                "no answer for t = {} s: the host applies the last torque it received",
                c.t
            );
            rec.note(ns, Level::Warning, &text);
        }
        if self.held_run > hold + 1 {
            // the firmware would have stopped, had it heard: the host stops too
            self.report.stop = Some(stop_at(c, "no_answer"));
            let text = format!(
                "no answer for {} periods at t = {} s: the host stops, the run ends",
                self.held_run, c.t
            );
            rec.note(ns, Level::Error, &text);
            return None;
        }
        if self.held_run <= hold {
            return Some(self.last_tau);
        }
        // held as long as the firmware holds: zero torque, as it stops
        if self.held_run == hold + 1 {
            let text = format!(
                "held {MAX_HOLD} periods at t = {} s: the host applies zero torque",
                c.t
            );
            rec.note(ns, Level::Warning, &text);
        }
        Some(Vector3::zeros())
    }

    /// The period's `/pil` message.
    fn pil_message(&self, c: &Current, answers: &Answers, exchanged: bool) -> Pil {
        let usable = answers.usable;
        let cmd = usable.or(answers.last);
        let counts = |f: fn(&inject::Counts) -> u64| {
            u32::try_from(f(&self.to_fw.counts) + f(&self.from_fw.counts)).unwrap_or(u32::MAX)
        };
        let narrow = |v: u64| u32::try_from(v).unwrap_or(u32::MAX);
        Pil {
            timestamp: skinbot_log::messages::time(c.time_ns),
            seq: seq_of(c.tick),
            status: usable.map_or("none", |u| status_name(u.status)).to_string(),
            code: cmd.map_or("", |u| code_name(&u)).to_string(),
            held: usable.is_none(),
            round_trip_us: if exchanged {
                self.rtts.last().copied().unwrap_or(0.0)
            } else {
                0.0
            },
            instructions: usable.map_or(0, |u| u.cost),
            refused: narrow(self.report.refused_by_firmware),
            dropped: counts(|k| k.dropped),
            corrupted: counts(|k| k.corrupted),
            delayed: counts(|k| k.delayed),
            late: narrow(self.report.late),
        }
    }

    /// The link's report, its counts and times filled in.
    pub(crate) fn finish(mut self, wall_s: f64) -> PilReport {
        let r = &mut self.report;
        r.to_firmware = self.to_fw.counts;
        r.from_firmware = self.from_fw.counts;
        r.wall_s = wall_s;
        (r.bytes_out, r.bytes_in) = (self.link.bytes_out, self.link.bytes_in);
        if self.costs.n > 0 {
            (r.cost_min, r.cost_max) = (self.costs.min, self.costs.max);
            r.cost_mean = self.costs.sum / self.costs.n as f64;
        }
        self.rtts.sort_by(f32::total_cmp);
        let rtts = &self.rtts;
        let pct = |p: f64| {
            rtts.get(((rtts.len() as f64 - 1.0) * p).round() as usize)
                .map_or(0.0, |v| f64::from(*v))
        };
        r.round_trip_median_us = pct(0.5);
        r.round_trip_p99_us = pct(0.99);
        self.report
    }
}

impl Source for Firmware<'_> {
    fn next(&mut self, sim: &Simulation, rec: &mut Recorder<'_>) -> Next {
        if !(self.keep_going)() {
            return Next::Interrupt;
        }
        let c = sim.current();
        let bytes = self.outgoing(&c);
        let want = self.expected(&bytes);
        self.report.segments_to_firmware += want.len() as u64;
        let got = match self.exchange(&c, &bytes, want.len()) {
            Ok(got) => got,
            Err(e) => {
                self.link_error = Some(e);
                return Next::End;
            }
        };
        self.report.exchanges += 1;
        self.compare(c.tick, &got, &want);
        let arrived = self.way_back(c.tick, got);
        let answers = self.sort(&arrived, seq_of(c.tick));
        if let Some(cmd) = answers.stopped {
            let code = Refusal::of(cmd.code).map_or("?", Refusal::name);
            self.report.stop = Some(stop_at(&c, code));
            let text = format!(
                "the firmware stopped at t = {} s ({code}): zero torque, the run ends",
                c.t
            );
            rec.note(c.time_ns, Level::Error, &text);
            return Next::End;
        }
        let tau = match answers.usable {
            Some(cmd) => self.answered(&c, &cmd, rec),
            None => match self.held(&c, answers.newest, rec) {
                Some(tau) => tau,
                None => return Next::End,
            },
        };
        let pil = self.pil_message(&c, &answers, !want.is_empty());
        rec.pil(c.tick, c.time_ns, &pil);
        Next::Drive(Actuation::Torque(tau))
    }
}

/// The sample's sequence number at `tick`: the tick + 1 (the configuration is 0).
fn seq_of(tick: u64) -> u32 {
    u32::try_from(tick + 1).unwrap_or(u32::MAX)
}

/// The stop at `c`'s period.
fn stop_at(c: &Current, code: &'static str) -> Stop {
    Stop {
        t: c.t,
        tick: c.tick,
        code,
    }
}
