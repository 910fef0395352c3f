//! `skinbot run --live`: the log's channels streamed to the Foxglove app over its WebSocket
//! protocol (`server`: subprotocol `foxglove.websocket.v1`), paced to wall-clock time × the
//! real-time factor, with the simulation time broadcast so that frame-locked entities and
//! plots follow it. The same encoded bytes go to the MCAP file and to the server.

use std::net::SocketAddr;
use std::time::Duration;
#[cfg(feature = "live")]
use std::time::Instant;

#[cfg(feature = "live")]
mod server;

/// How to stream a run live.
#[derive(Clone, Copy, Debug)]
pub struct LiveSpec {
    /// Where the server listens.
    pub addr: SocketAddr,
    /// Simulated seconds per wall-clock second.
    pub realtime_factor: f64,
}

/// A running live view.
#[cfg(feature = "live")]
pub struct Live {
    server: Option<server::Server>,
    factor: f64,
    /// Wall-clock time of simulation time 0 (set when the run starts).
    start: Option<Instant>,
    last_time_ns: Option<u64>,
}

/// A channel's schema, as the log writes it: its name, its encoding (`protobuf`,
/// `jsonschema`) and its data (a FileDescriptorSet, or a JSON schema's text).
#[derive(Clone, Copy, Debug)]
pub struct Schema<'a> {
    /// The schema's name (`skinbot.Cartesian`, `foxglove.SceneUpdate`).
    pub name: &'a str,
    /// Its encoding.
    pub encoding: &'a str,
    /// Its data.
    pub data: &'a [u8],
}

/// The simulation time is broadcast at most this often, ns (50 Hz).
#[cfg(feature = "live")]
const TIME_PERIOD_NS: u64 = 20_000_000;

#[cfg(feature = "live")]
impl Live {
    /// Starts the server on `spec.addr`.
    pub fn start(spec: LiveSpec) -> anyhow::Result<Self> {
        let name = format!("skinbot {}", env!("CARGO_PKG_VERSION"));
        let server = server::Server::start(spec.addr, &name)
            .map_err(|e| anyhow::anyhow!("--live-addr {}: cannot listen: {e}", spec.addr))?;
        Ok(Live {
            server: Some(server),
            factor: spec.realtime_factor,
            start: None,
            last_time_ns: None,
        })
    }

    /// The port the server listens on (the one asked for, or the one the system chose for 0).
    pub fn port(&self) -> u16 {
        self.server.as_ref().map_or(0, server::Server::port)
    }

    /// Advertises a channel: the MCAP channel `id`'s topic, schema and encoding.
    pub fn add_channel(
        &mut self,
        id: u16,
        topic: &str,
        schema: Schema<'_>,
        message_encoding: &str,
    ) -> anyhow::Result<()> {
        if let Some(s) = &self.server {
            s.advertise(
                id,
                topic,
                message_encoding,
                schema.name,
                schema.encoding,
                schema.data,
            );
        }
        Ok(())
    }

    /// Sends one encoded message of channel `id` at simulation time `ns`.
    pub fn publish(&self, id: u16, ns: u64, data: &[u8]) {
        if let Some(s) = &self.server {
            s.publish(id, ns, data);
        }
    }

    /// Waits until wall-clock time catches up with simulation time `ns` (× the factor) and
    /// broadcasts the time (at most every 20 ms of simulation time).
    pub fn pace(&mut self, ns: u64) {
        let start = *self.start.get_or_insert_with(Instant::now);
        // the factor is at least 1e-3 (checked), so this is at most 1e6 × the run's length
        let due =
            Duration::try_from_secs_f64(ns as f64 * 1e-9 / self.factor).unwrap_or(Duration::MAX);
        // in slices, so that a stop asked for by a signal is seen within 50 ms
        while let Some(wait) = due.checked_sub(start.elapsed()) {
            if skinbot_files::signals::stop_requested() || wait.is_zero() {
                break;
            }
            std::thread::sleep(wait.min(Duration::from_millis(50)));
        }
        if self.last_time_ns.is_none_or(|t| ns >= t + TIME_PERIOD_NS) {
            self.last_time_ns = Some(ns);
            if let Some(s) = &self.server {
                s.broadcast_time(ns);
            }
        }
    }

    /// Waits for the first client, for at most `timeout`; true when one is connected.
    pub fn wait_for_client(&self, timeout: Duration, stop: impl Fn() -> bool) -> bool {
        let until = Instant::now() + timeout;
        while self.server.as_ref().is_some_and(|s| s.client_count() == 0) {
            if stop() || Instant::now() >= until {
                return false;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        true
    }

    /// Unadvertises the channels and closes every connection, then the server.
    pub fn stop(mut self) {
        if let Some(s) = self.server.take() {
            s.stop();
        }
    }
}

/// Without the `live` feature, `--live` is refused.
#[cfg(not(feature = "live"))]
pub struct Live;

#[cfg(not(feature = "live"))]
#[allow(missing_docs, clippy::unused_self)]
impl Live {
    pub fn start(_: LiveSpec) -> anyhow::Result<Self> {
        anyhow::bail!("--live: this skinbot was built without the `live` feature")
    }
    pub fn port(&self) -> u16 {
        0
    }
    pub fn add_channel(&mut self, _: u16, _: &str, _: Schema<'_>, _: &str) -> anyhow::Result<()> {
        Ok(())
    }
    pub fn publish(&self, _: u16, _: u64, _: &[u8]) {}
    pub fn pace(&mut self, _: u64) {}
    pub fn wait_for_client(&self, _: Duration, _: impl Fn() -> bool) -> bool {
        false
    }
    pub fn stop(self) {}
}
