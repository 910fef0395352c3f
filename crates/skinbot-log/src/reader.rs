//! A skinbot log read back: streamed once from the file through the `mcap` crate's sans-io
//! reader (never read whole, so a log of any length takes bounded memory), its messages
//! decoded from either encoding into skinbot's types, and checked to be a skinbot log.
//!
//! e1's range of a run, read back from its log:
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # let tmp = tempfile::tempdir()?;
//! # let log_path = tmp.path().join("paper.mcap");
//! # use skinbot_sim::{Actuation, ControllerKind, Metrics, Reference, SimConfig, Simulation};
//! # let about = skinbot_log::About { name: "paper", description: "", source: "", own_controller: "blf-fuzzy" };
//! # let reference = Reference::Sinusoid(skinbot_core::Sinusoid::paper());
//! # let timing = SimConfig::paper();
//! # let plane = skinbot_log::Plane { timing: &timing, reference: &reference, bounds: nalgebra::Vector3::repeat(0.005) };
//! # let spec = skinbot_log::LogSpec { path: Some(&log_path), every: 1, encoding: Default::default() };
//! # let mut log = skinbot_log::Logger::create(spec, &about, plane, "blf-fuzzy", None)?;
//! # let mut sim = Simulation::paper(ControllerKind::BlfFuzzy);
//! # let mut metrics = Metrics::new(sim.bounds());
//! # while sim.step_with(Actuation::Controller, &mut metrics, &mut |s| log.sample(s))? {}
//! # log.finish()?;
//! use skinbot_log::reader::{Item, Reader};
//!
//! let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
//! for item in Reader::open(&log_path)? {
//!     if let Item::Sample(sample) = item? {
//!         for (i, e) in sample.cartesian.e1.f64s().into_iter().enumerate() {
//!             (lo[i], hi[i]) = (lo[i].min(e), hi[i].max(e));
//!         }
//!     }
//! }
//! println!("e1 x in ({:.5}, {:.5}) m", lo[0], hi[0]);
//! // the log holds f32s: the run's own range, rounded
//! # for i in 0..3 {
//! #     let m = &metrics;
//! #     assert_eq!((lo[i], hi[i]), ((m.error_min[i] as f32).into(), (m.error_max[i] as f32).into()));
//! # }
//! # Ok(())
//! # }
//! ```

use std::io::{BufReader, Read};
use std::path::Path;

use mcap::sans_io::LinearReaderOptions;

use crate::encoding::{Encoding, LogMessage};
use crate::error::{Context, Error, Result};
pub use crate::logged_coverage::LoggedCoverage;
use crate::messages::{Cartesian, Controller, JointState, PhaseEnd, StaticMargin};
use crate::stream::Stream;
pub use crate::stream::MAX_RECORD;
use crate::topics;

/// Most phases a mission log may hold (the planner's own limit).
pub const MAX_PHASES: usize = skinbot_sim::gait::MAX_PHASES + 1;

/// Most angles of a static margin map read back (one a degree from 0° to 180° is written).
pub const MAX_MARGIN_ANGLES: usize = 3601;

/// Longest scenario name kept from a log's metadata.
const MAX_NAME: usize = 64;

/// One control sample: the three messages logged at its time.
#[derive(Clone, Debug, PartialEq)]
pub struct LoggedSample {
    /// Log time, ns.
    pub time_ns: u64,
    /// `/robot/joint_state`.
    pub joint: JointState,
    /// `/robot/cartesian`.
    pub cartesian: Cartesian,
    /// `/controller`.
    pub controller: Controller,
}

/// What a log holds, in log order.
#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    /// A control sample.
    Sample(LoggedSample),
    /// The end of a walk's phase (`/gait/phase`).
    PhaseEnd(PhaseEnd),
    /// A walk's static margin map (`/gait/margin`).
    Margin(StaticMargin),
    /// An inspection's every target cell at its end (`/inspection/coverage`).
    Coverage(Box<LoggedCoverage>),
}

/// The messages of one sample, gathered as they stream in.
#[derive(Default)]
struct Pending {
    time: Option<u64>,
    cartesian: Option<Cartesian>,
    joint: Option<JointState>,
    controller: Option<Controller>,
}

impl Pending {
    fn any(&self) -> bool {
        self.cartesian.is_some() || self.joint.is_some() || self.controller.is_some()
    }

    /// The sample, once its three messages are in.
    fn complete(&mut self, time_ns: u64) -> Option<LoggedSample> {
        if self.cartesian.is_none() || self.joint.is_none() || self.controller.is_none() {
            return None;
        }
        Some(LoggedSample {
            time_ns,
            joint: self.joint.take()?,
            cartesian: self.cartesian.take()?,
            controller: self.controller.take()?,
        })
    }
}

/// What the reader has seen so far.
#[derive(Default)]
struct Seen {
    pending: Pending,
    /// Messages of /robot/cartesian, /robot/joint_state and /controller.
    counts: [u64; 3],
    phases: usize,
    coverage: bool,
    margin: bool,
}

/// A skinbot log being read: an iterator of its [`Item`]s. An error (a file that is not MCAP,
/// a truncated one, a channel of the wrong schema, a sample with a message missing) names
/// the file and ends the iteration.
pub struct Reader {
    stream: Stream,
    seen: Seen,
    done: bool,
}

/// The schema skinbot writes on `topic`, for the topics the reader reads.
fn expected(topic: &str) -> Option<&'static str> {
    Some(match topic {
        topics::INSPECTION_COVERAGE => "foxglove.Grid",
        topics::GAIT_PHASE => PhaseEnd::NAME,
        topics::GAIT_MARGIN => StaticMargin::NAME,
        topics::CARTESIAN => Cartesian::NAME,
        topics::JOINT_STATE => JointState::NAME,
        topics::CONTROLLER => Controller::NAME,
        _ => return None,
    })
}

/// A message of a topic the reader reads, with where it is (for errors).
struct Msg<'m> {
    topic: &'m str,
    encoding: &'m str,
    time_ns: u64,
    data: &'m [u8],
    /// The file.
    shown: &'m str,
    /// The file, the topic and the time.
    at: String,
}

impl Msg<'_> {
    /// An error of the file's content.
    fn bad(&self, what: String) -> Error {
        Error::Input(format!("{}: {what}", self.shown))
    }

    /// The message decoded, its errors saying where.
    fn decode<M>(&self) -> Result<M>
    where
        M: prost::Message + Default + serde::de::DeserializeOwned,
    {
        Encoding::of_message(self.encoding)
            .and_then(|e| decode(e, self.data))
            .context(&self.at)
    }
}

impl Seen {
    /// The item `m` completes, if any.
    fn take(&mut self, shown: &str, m: &mcap::Message<'_>) -> Result<Option<Item>> {
        let topic = m.channel.topic.as_str();
        let Some(want) = expected(topic) else {
            return Ok(None);
        };
        let msg = Msg {
            topic,
            encoding: &m.channel.message_encoding,
            time_ns: m.log_time,
            data: &m.data,
            shown,
            at: format!("{shown}: {topic} at t = {} ns", m.log_time),
        };
        let schema = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        if topic == topics::INSPECTION_COVERAGE {
            return self.coverage(&msg, schema == want);
        }
        if schema != want {
            return Err(msg.bad(format!(
                "channel {topic} has schema {schema:?}, not {want} (not a skinbot log)"
            )));
        }
        match topic {
            topics::GAIT_PHASE => self.phase_end(&msg),
            topics::GAIT_MARGIN => self.margin(&msg),
            _ => self.sample_part(&msg),
        }
    }

    fn coverage(&mut self, m: &Msg<'_>, right_schema: bool) -> Result<Option<Item>> {
        if !right_schema || self.coverage {
            return Err(m.bad(format!(
                "channel {}: one message of schema foxglove.Grid (not a skinbot log)",
                m.topic
            )));
        }
        self.coverage = true;
        let c = Encoding::of_message(m.encoding)
            .and_then(|e| crate::logged_coverage::decode(e, m.data, m.time_ns))
            .context(&m.at)?;
        Ok(Some(Item::Coverage(Box::new(c))))
    }

    fn phase_end(&mut self, m: &Msg<'_>) -> Result<Option<Item>> {
        if self.phases >= MAX_PHASES {
            return Err(m.bad(format!("more than {MAX_PHASES} phases on {}", m.topic)));
        }
        self.phases += 1;
        Ok(Some(Item::PhaseEnd(m.decode()?)))
    }

    fn margin(&mut self, m: &Msg<'_>) -> Result<Option<Item>> {
        if self.margin {
            return Err(m.bad(format!(
                "channel {}: one message (not a skinbot log)",
                m.topic
            )));
        }
        self.margin = true;
        let v: StaticMargin = m.decode()?;
        let n = v.phi_deg.len();
        if n > MAX_MARGIN_ANGLES || v.margin.len() != n || v.limit.len() != n {
            return Err(Error::Input(format!(
                "{}: {n} angles, {} margins and {} limits: as many of each, at most {MAX_MARGIN_ANGLES}",
                m.at,
                v.margin.len(),
                v.limit.len()
            )));
        }
        Ok(Some(Item::Margin(v)))
    }

    /// A sample's message; the sample once its three are in.
    fn sample_part(&mut self, m: &Msg<'_>) -> Result<Option<Item>> {
        if self.pending.time != Some(m.time_ns) {
            if self.pending.any() {
                return Err(Error::Input(format!(
                    "{}: the messages of a sample are incomplete (not a skinbot log)",
                    m.at
                )));
            }
            self.pending.time = Some(m.time_ns);
        }
        match m.topic {
            topics::CARTESIAN => {
                self.pending.cartesian = Some(m.decode()?);
                self.counts[0] += 1;
            }
            topics::JOINT_STATE => {
                self.pending.joint = Some(m.decode()?);
                self.counts[1] += 1;
            }
            _ => {
                self.pending.controller = Some(m.decode()?);
                self.counts[2] += 1;
            }
        }
        Ok(self.pending.complete(m.time_ns).map(Item::Sample))
    }

    /// At the end: as many of each of a sample's messages.
    fn check_counts(&self, shown: &str) -> Result<()> {
        let [c, j, k] = self.counts;
        if c != j || c != k {
            return Err(Error::Input(format!(
                "{shown}: not a skinbot log (messages: {} {c}, {} {j}, {} {k})",
                topics::CARTESIAN,
                topics::JOINT_STATE,
                topics::CONTROLLER,
            )));
        }
        Ok(())
    }
}

impl Reader {
    /// Opens the log at `path` (a regular file).
    pub fn open(path: &Path) -> Result<Self> {
        Ok(Reader {
            stream: Stream::open(path)?,
            seen: Seen::default(),
            done: false,
        })
    }

    /// The next item, `None` at the end of the file.
    fn step(&mut self) -> Result<Option<Item>> {
        let seen = &mut self.seen;
        let shown = self.stream.shown.clone();
        match self.stream.until(|m| seen.take(&shown, m))? {
            Some(item) => Ok(Some(item)),
            None => {
                self.seen.check_counts(&self.stream.shown)?;
                Ok(None)
            }
        }
    }
}

impl Iterator for Reader {
    type Item = Result<Item>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let r = self.step();
        if !matches!(r, Ok(Some(_))) {
            self.done = true;
        }
        r.transpose()
    }
}

/// Decodes one of skinbot's messages in the channel's encoding.
pub(crate) fn decode<M>(encoding: Encoding, data: &[u8]) -> Result<M>
where
    M: prost::Message + Default + serde::de::DeserializeOwned,
{
    match encoding {
        Encoding::Protobuf => {
            M::decode(data).map_err(|e| Error::Input(format!("bad protobuf: {e}")))
        }
        Encoding::Json => {
            serde_json::from_slice(data).map_err(|e| Error::Input(format!("bad JSON: {e}")))
        }
    }
}

/// The first top-level record of the log at `path` that `pick` takes (chunks are skipped
/// whole, undecompressed); `None` when no record is taken or the log cannot be read.
fn first_record<T>(
    path: &Path,
    mut pick: impl FnMut(mcap::records::Record<'_>) -> Option<T>,
) -> Option<T> {
    let mut file = BufReader::new(skinbot_files::open_regular(path).ok()?);
    let options = LinearReaderOptions::default()
        .with_emit_chunks(true)
        .with_record_length_limit(MAX_RECORD);
    let mut reader = mcap::sans_io::LinearReader::new_with_options(options);
    while let Some(event) = reader.next_event() {
        match event.ok()? {
            mcap::sans_io::LinearReadEvent::ReadRequest(n) => {
                let got = file.read(reader.insert(n.min(1 << 24))).ok()?;
                reader.notify_read(got);
                if got == 0 {
                    return None;
                }
            }
            mcap::sans_io::LinearReadEvent::Record { opcode, data } => {
                if let Some(v) = mcap::parse_record(opcode, data).ok().and_then(&mut pick) {
                    return Some(v);
                }
            }
        }
    }
    None
}

/// The scenario named by the `skinbot` metadata record of the log at `path` (written before
/// the first chunk), printable and bounded; `None` when the log has no such record or cannot
/// be read.
pub fn scenario_name(path: &Path) -> Option<String> {
    first_record(path, |r| match r {
        mcap::records::Record::Metadata(m) if m.name == "skinbot" => {
            let name = m.metadata.get("scenario")?;
            Some(
                name.chars()
                    .filter(|c| !c.is_control())
                    .take(MAX_NAME)
                    .collect(),
            )
        }
        _ => None,
    })
}
