//! Where a log's messages go besides the file: a live view (`run --live`), plugged into the
//! [`crate::Logger`] as a [`Sink`]. skinbot-live's Foxglove WebSocket server is one.

/// A channel's schema, as the log writes it.
#[derive(Clone, Copy, Debug)]
pub struct Schema<'a> {
    /// The schema's name (`skinbot.Cartesian`, `foxglove.SceneUpdate`).
    pub name: &'a str,
    /// Its encoding: `protobuf` or `jsonschema`.
    pub encoding: &'a str,
    /// Its data: a FileDescriptorSet, or a JSON schema's text.
    pub data: &'a [u8],
}

/// A receiver of every message the logger writes, as it writes it.
pub trait Sink: Send {
    /// A channel, before any of its messages: the log's channel `id`, its topic, its schema
    /// and its message encoding (`protobuf` or `json`).
    fn add_channel(&mut self, id: u16, topic: &str, schema: Schema<'_>, message_encoding: &str);
    /// One encoded message of channel `id`, at log time `ns`.
    fn publish(&mut self, id: u16, ns: u64, data: &[u8]);
    /// Called before each logged sample at log time `ns`: a live view waits here until
    /// wall-clock time catches up (its pacing).
    fn pace(&mut self, ns: u64);
    /// The log is finished (or abandoned): no more messages.
    fn close(self: Box<Self>);
}
