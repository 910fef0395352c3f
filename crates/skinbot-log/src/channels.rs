//! Every channel of a skinbot log, read back: each message decoded by its schema from either
//! encoding into one JSON value, so that a log written in protobuf and the same log written
//! in JSON give the same values. skinbot's messages are decoded into their types first (their
//! f32 fields are the log's f32s, widened); Foxglove's are in Foxglove's JSON conventions
//! (times as `{sec, nsec}`, enums as numbers, unset fields left out, bytes in base64).

use std::io::{BufReader, Read};
use std::path::Path;

use mcap::sans_io::{LinearReaderOptions, MessageReadEvent, MessageReader};
use serde_json::Value;

use crate::error::{Context, Error, Result};
use crate::messages::{
    Adhesion, Cartesian, Controller, Gait, JointState, PhaseEnd, Pil, RobotDescription,
};
use crate::reader::{decode, MAX_RECORD};

/// One channel of a log: its messages in log order.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// The topic.
    pub topic: String,
    /// The schema's name (`skinbot.Adhesion`, `foxglove.SceneUpdate`, ...).
    pub schema: String,
    /// Each message's log time, ns.
    pub times_ns: Vec<u64>,
    /// Each message, decoded.
    pub messages: Vec<Value>,
}

/// A skinbot message of type `M` as a JSON value.
fn typed<M>(encoding: &str, data: &[u8]) -> Result<Value>
where
    M: prost::Message + Default + serde::de::DeserializeOwned + serde::Serialize,
{
    Ok(serde_json::to_value(decode::<M>(encoding, data)?)?)
}

/// A Foxglove message of type `M` as a JSON value in Foxglove's conventions.
fn foxglove<M>(encoding: &str, data: &[u8]) -> Result<Value>
where
    M: prost::Message + Default + serde::Serialize,
{
    match encoding {
        "json" => serde_json::from_slice(data).map_err(|e| Error::Input(format!("bad JSON: {e}"))),
        "protobuf" => {
            let m = M::decode(data).map_err(|e| Error::Input(format!("bad protobuf: {e}")))?;
            let mut v = serde_json::to_value(m)?;
            crate::encoding::foxglove_json(&mut v);
            Ok(v)
        }
        other => Err(Error::Input(format!(
            "message encoding {other:?}: skinbot writes protobuf or json"
        ))),
    }
}

/// The message `data` of schema `schema` in `encoding`, decoded; `None` for a schema skinbot
/// does not write.
fn value(schema: &str, encoding: &str, data: &[u8]) -> Option<Result<Value>> {
    use foxglove::messages as fx;
    Some(match schema {
        "skinbot.JointState" => typed::<JointState>(encoding, data),
        "skinbot.Cartesian" => typed::<Cartesian>(encoding, data),
        "skinbot.Controller" => typed::<Controller>(encoding, data),
        "skinbot.Adhesion" => typed::<Adhesion>(encoding, data),
        "skinbot.RobotDescription" => typed::<RobotDescription>(encoding, data),
        "skinbot.Gait" => typed::<Gait>(encoding, data),
        "skinbot.PhaseEnd" => typed::<PhaseEnd>(encoding, data),
        "skinbot.Pil" => typed::<Pil>(encoding, data),
        "foxglove.FrameTransforms" => foxglove::<fx::FrameTransforms>(encoding, data),
        "foxglove.SceneUpdate" => foxglove::<fx::SceneUpdate>(encoding, data),
        "foxglove.Grid" => foxglove::<fx::Grid>(encoding, data),
        "foxglove.Log" => foxglove::<fx::Log>(encoding, data),
        "foxglove.JointStates" => foxglove::<fx::JointStates>(encoding, data),
        "foxglove.Event" => foxglove::<fx::Event>(encoding, data),
        _ => return None,
    })
}

/// Every channel of the log at `path` but those of `skip`, in the order of their first
/// message, each message decoded ([`Channel`]). The file is streamed once; an error names it
/// (and the message, for one that does not decode); a channel of a schema skinbot does not
/// write is refused.
pub fn read(path: &Path, skip: &[&str]) -> Result<Vec<Channel>> {
    let shown = path.display().to_string();
    let file = skinbot_files::open_regular(path)
        .map_err(|e| Error::Io(format!("cannot read {shown}: {e}")))?;
    let mut file = BufReader::with_capacity(1 << 16, file);
    let options = LinearReaderOptions::default().with_record_length_limit(MAX_RECORD);
    let mut reader = MessageReader::new_with_options(options);
    let mut channels: Vec<Channel> = Vec::new();
    while let Some(event) = reader.next_event() {
        let event =
            event.map_err(|e| Error::Input(format!("{shown}: not a valid MCAP file ({e})")))?;
        let m = match event {
            MessageReadEvent::ReadRequest(n) => {
                let got = file
                    .read(reader.insert(n.min(1 << 24)))
                    .map_err(|e| Error::Io(format!("cannot read {shown}: {e}")))?;
                reader.notify_read(got);
                if got == 0 {
                    return Err(Error::Input(format!(
                        "{shown}: truncated MCAP file (it ends before its footer)"
                    )));
                }
                continue;
            }
            MessageReadEvent::Message(m) => m,
        };
        let topic = m.channel.topic.as_str();
        if skip.contains(&topic) {
            continue;
        }
        let schema = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        let Some(v) = value(schema, &m.channel.message_encoding, &m.data) else {
            return Err(Error::Input(format!(
                "{shown}: channel {topic} has schema {schema:?}, which skinbot does not write (not a skinbot log)"
            )));
        };
        let v = v.with_context(|| format!("{shown}: {topic} at t = {} ns", m.log_time))?;
        let i = match channels.iter().position(|c| c.topic == topic) {
            Some(i) => i,
            None => {
                channels.push(Channel {
                    topic: topic.to_string(),
                    schema: schema.to_string(),
                    times_ns: Vec::new(),
                    messages: Vec::new(),
                });
                channels.len() - 1
            }
        };
        if let Some(c) = channels.get_mut(i) {
            c.times_ns.push(m.log_time);
            c.messages.push(v);
        }
    }
    Ok(channels)
}
