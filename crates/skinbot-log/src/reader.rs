//! A skinbot log read back: streamed once from the file through the `mcap` crate's sans-io
//! reader (never read whole, so a log of any length takes bounded memory), its messages
//! decoded from either encoding into skinbot's types, and checked to be a skinbot log.
//!
//! e1's range of a run, read back from its log:
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # std::env::set_current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))?;
//! # let tmp = tempfile::tempdir()?;
//! # let log_path = tmp.path().join("paper.mcap");
//! # let s = skinbot_scenario::Scenario::load(std::path::Path::new("scenarios/paper.toml"))?;
//! # let spec = skinbot_log::LogSpec { path: Some(&log_path), every: 1, encoding: Default::default() };
//! # let (_, summary, _) = skinbot_log::record::run(&s, s.kind(), Some(spec), None, |_| true)?;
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
//! #     assert_eq!((lo[i], hi[i]), ((summary.error_min[i] as f32).into(), (summary.error_max[i] as f32).into()));
//! # }
//! # Ok(())
//! # }
//! ```

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use mcap::sans_io::{LinearReaderOptions, MessageReadEvent, MessageReader};

use crate::error::{Context, Error, Result};
pub use crate::logged_coverage::LoggedCoverage;
use crate::messages::{Cartesian, Controller, JointState, PhaseEnd};
use crate::topics;

/// Largest MCAP record read, bytes: skinbot's largest is the scenario attachment (at most
/// 1 MiB) and its chunks are 512 KiB.
pub const MAX_RECORD: usize = 32 << 20;

/// Most phases a mission log may hold (the planner's own limit).
pub const MAX_PHASES: usize = skinbot_sim::gait::MAX_PHASES + 1;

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

/// A skinbot log being read: an iterator of its [`Item`]s. An error (a file that is not MCAP,
/// a truncated one, a channel of the wrong schema, a sample with a message missing) names
/// the file and ends the iteration.
pub struct Reader {
    file: BufReader<File>,
    reader: MessageReader,
    shown: String,
    pending: Pending,
    /// Messages of /robot/cartesian, /robot/joint_state and /controller.
    counts: [u64; 3],
    phases: usize,
    coverage_seen: bool,
    done: bool,
}

impl Reader {
    /// Opens the log at `path` (a regular file).
    pub fn open(path: &Path) -> Result<Self> {
        let file = skinbot_files::open_regular(path)
            .map_err(|e| Error::Io(format!("cannot read {}: {e}", path.display())))?;
        // no record, and no chunk buffer, larger than MAX_RECORD: a corrupt or crafted size
        // field is an error, not an allocation of exabytes
        let options = LinearReaderOptions::default().with_record_length_limit(MAX_RECORD);
        Ok(Reader {
            file: BufReader::with_capacity(1 << 16, file),
            reader: MessageReader::new_with_options(options),
            shown: path.display().to_string(),
            pending: Pending::default(),
            counts: [0; 3],
            phases: 0,
            coverage_seen: false,
            done: false,
        })
    }

    fn bad(&self, what: String) -> Error {
        Error::Input(format!("{}: {what}", self.shown))
    }

    /// The next item, `None` at the end of the file.
    fn step(&mut self) -> Result<Option<Item>> {
        while let Some(event) = self.reader.next_event() {
            let event = event.map_err(|e| self.bad(format!("not a valid MCAP file ({e})")))?;
            let m = match event {
                MessageReadEvent::ReadRequest(n) => {
                    let buf = self.reader.insert(n.min(1 << 24));
                    let got = self
                        .file
                        .read(buf)
                        .map_err(|e| Error::Io(format!("cannot read {}: {e}", self.shown)))?;
                    self.reader.notify_read(got);
                    if got == 0 {
                        return Err(
                            self.bad("truncated MCAP file (it ends before its footer)".into())
                        );
                    }
                    continue;
                }
                MessageReadEvent::Message(m) => m,
            };
            let encoding = m.channel.message_encoding.clone();
            let topic = m.channel.topic.as_str();
            let schema = m.channel.schema.as_ref().map(|s| s.name.as_str());
            let at = format!("{}: {topic} at t = {} ns", self.shown, m.log_time);
            let expected = match topic {
                topics::INSPECTION_COVERAGE => "foxglove.Grid",
                topics::GAIT_PHASE => "skinbot.PhaseEnd",
                topics::CARTESIAN => "skinbot.Cartesian",
                topics::JOINT_STATE => "skinbot.JointState",
                topics::CONTROLLER => "skinbot.Controller",
                _ => continue,
            };
            let wrong_schema = schema != Some(expected);
            if topic == topics::INSPECTION_COVERAGE {
                if wrong_schema || self.coverage_seen {
                    return Err(self.bad(format!(
                        "channel {topic}: one message of schema {expected} (not a skinbot log)"
                    )));
                }
                self.coverage_seen = true;
                let c =
                    crate::logged_coverage::decode(&encoding, &m.data, m.log_time).context(&at)?;
                return Ok(Some(Item::Coverage(Box::new(c))));
            }
            if topic == topics::GAIT_PHASE {
                if wrong_schema {
                    return Err(self.bad(format!(
                        "channel {topic} has schema {:?}, not {expected} (not a skinbot log)",
                        schema.unwrap_or("")
                    )));
                }
                if self.phases >= MAX_PHASES {
                    return Err(self.bad(format!(
                        "more than {MAX_PHASES} phases on {}",
                        topics::GAIT_PHASE
                    )));
                }
                self.phases += 1;
                let e: PhaseEnd = decode(&encoding, &m.data).context(&at)?;
                return Ok(Some(Item::PhaseEnd(e)));
            }
            let time = m.log_time;
            if self.pending.time != Some(time) {
                let p = &self.pending;
                if p.cartesian.is_some() || p.joint.is_some() || p.controller.is_some() {
                    return Err(Error::Input(format!(
                        "{at}: the messages of a sample are incomplete (not a skinbot log)"
                    )));
                }
                self.pending.time = Some(time);
            }
            if wrong_schema {
                return Err(self.bad(format!(
                    "channel {topic} has schema {:?}, not {expected} (not a skinbot log)",
                    schema.unwrap_or("")
                )));
            }
            match topic {
                topics::CARTESIAN => {
                    self.pending.cartesian = Some(decode(&encoding, &m.data).context(&at)?);
                    self.counts[0] += 1;
                }
                topics::JOINT_STATE => {
                    self.pending.joint = Some(decode(&encoding, &m.data).context(&at)?);
                    self.counts[1] += 1;
                }
                _ => {
                    self.pending.controller = Some(decode(&encoding, &m.data).context(&at)?);
                    self.counts[2] += 1;
                }
            }
            let p = &mut self.pending;
            if let (Some(_), Some(_), Some(_)) = (&p.cartesian, &p.joint, &p.controller) {
                let (Some(cartesian), Some(joint), Some(controller)) =
                    (p.cartesian.take(), p.joint.take(), p.controller.take())
                else {
                    continue;
                };
                return Ok(Some(Item::Sample(LoggedSample {
                    time_ns: time,
                    joint,
                    cartesian,
                    controller,
                })));
            }
        }
        let [c, j, k] = self.counts;
        if c != j || c != k {
            return Err(self.bad(format!(
                "not a skinbot log (messages: {} {c}, {} {j}, {} {k})",
                topics::CARTESIAN,
                topics::JOINT_STATE,
                topics::CONTROLLER,
            )));
        }
        Ok(None)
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
pub(crate) fn decode<M>(encoding: &str, data: &[u8]) -> Result<M>
where
    M: prost::Message + Default + serde::de::DeserializeOwned,
{
    match encoding {
        "protobuf" => M::decode(data).map_err(|e| Error::Input(format!("bad protobuf: {e}"))),
        "json" => serde_json::from_slice(data).map_err(|e| Error::Input(format!("bad JSON: {e}"))),
        other => Err(Error::Input(format!(
            "message encoding {other:?}: skinbot writes protobuf or json"
        ))),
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

/// The scenario the log at `path` was run from: its TOML attachment (the effective scenario,
/// `--set` overrides included; written at the start, after the chunk of the channels).
/// `None` when the log has none or cannot be read.
pub fn scenario_source(path: &Path) -> Option<String> {
    first_record(path, |r| match r {
        mcap::records::Record::Attachment { header, data, .. }
            if header.media_type == "application/toml" =>
        {
            String::from_utf8(data.into_owned()).ok()
        }
        _ => None,
    })
}
