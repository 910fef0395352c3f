//! Every channel of a skinbot log, read back: each message decoded by its schema from either
//! encoding into one JSON value, so that a log written in protobuf and the same log written
//! in JSON give the same values. skinbot's messages are decoded into their types first (their
//! f32 fields are the log's f32s, widened); Foxglove's are in Foxglove's JSON conventions
//! (times as `{sec, nsec}`, enums as numbers, unset fields left out, bytes in base64).

use std::path::Path;

use serde_json::Value;

use crate::encoding::{Encoding, LogMessage};
use crate::error::{Context, Error, Io, Result};
use crate::messages::{
    Adhesion, Cartesian, Controller, Gait, JointState, PhaseEnd, Pil, RobotDescription,
    StaticMargin,
};
use crate::reader::decode;
use crate::stream::Stream;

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
fn typed<M>(encoding: Encoding, data: &[u8]) -> Result<Value>
where
    M: prost::Message + Default + serde::de::DeserializeOwned + serde::Serialize,
{
    serde_json::to_value(decode::<M>(encoding, data)?).io()
}

/// A Foxglove message of type `M` as a JSON value in Foxglove's conventions.
fn foxglove<M>(encoding: Encoding, data: &[u8]) -> Result<Value>
where
    M: prost::Message + Default + serde::Serialize,
{
    match encoding {
        Encoding::Json => {
            serde_json::from_slice(data).map_err(|e| Error::Input(format!("bad JSON: {e}")))
        }
        Encoding::Protobuf => {
            let m = M::decode(data).map_err(|e| Error::Input(format!("bad protobuf: {e}")))?;
            let mut v = serde_json::to_value(m).io()?;
            crate::encoding::foxglove_json(&mut v);
            Ok(v)
        }
    }
}

/// A schema's decoder into a JSON value.
type Decoder = fn(Encoding, &[u8]) -> Result<Value>;

/// The message `data` of schema `schema` in `encoding`, decoded; `None` for a schema skinbot
/// does not write.
fn value(schema: &str, encoding: Encoding, data: &[u8]) -> Option<Result<Value>> {
    use foxglove::messages as fx;
    let decoders: [(&str, Decoder); 15] = [
        (JointState::NAME, typed::<JointState>),
        (Cartesian::NAME, typed::<Cartesian>),
        (Controller::NAME, typed::<Controller>),
        (Adhesion::NAME, typed::<Adhesion>),
        (RobotDescription::NAME, typed::<RobotDescription>),
        (Gait::NAME, typed::<Gait>),
        (PhaseEnd::NAME, typed::<PhaseEnd>),
        (StaticMargin::NAME, typed::<StaticMargin>),
        (Pil::NAME, typed::<Pil>),
        (fx::FrameTransforms::NAME, foxglove::<fx::FrameTransforms>),
        (fx::SceneUpdate::NAME, foxglove::<fx::SceneUpdate>),
        (fx::Grid::NAME, foxglove::<fx::Grid>),
        (fx::Log::NAME, foxglove::<fx::Log>),
        (fx::JointStates::NAME, foxglove::<fx::JointStates>),
        (fx::Event::NAME, foxglove::<fx::Event>),
    ];
    let (_, decode) = decoders.iter().find(|(name, _)| *name == schema)?;
    Some(decode(encoding, data))
}

/// The channel of `topic` in `channels`, added (with `schema`) at its first message.
fn channel<'c>(channels: &'c mut Vec<Channel>, topic: &str, schema: &str) -> &'c mut Channel {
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
    &mut channels[i]
}

/// Every channel of the log at `path` but those of `skip`, in the order of their first
/// message, each message decoded ([`Channel`]). The file is streamed once; an error names it
/// (and the message, for one that does not decode); a channel of a schema skinbot does not
/// write is refused.
pub fn read(path: &Path, skip: &[&str]) -> Result<Vec<Channel>> {
    let mut stream = Stream::open(path)?;
    let shown = stream.shown.clone();
    let mut channels: Vec<Channel> = Vec::new();
    stream.until(|m| {
        let topic = m.channel.topic.as_str();
        if skip.contains(&topic) {
            return Ok(None::<()>);
        }
        let schema = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        let at = || format!("{shown}: {topic} at t = {} ns", m.log_time);
        let encoding = Encoding::of_message(&m.channel.message_encoding).with_context(at)?;
        let Some(v) = value(schema, encoding, &m.data) else {
            return Err(Error::Input(format!(
                "{shown}: channel {topic} has schema {schema:?}, which skinbot does not write (not a skinbot log)"
            )));
        };
        let v = v.with_context(at)?;
        let c = channel(&mut channels, topic, schema);
        c.times_ns.push(m.log_time);
        c.messages.push(v);
        Ok(None)
    })?;
    Ok(channels)
}
