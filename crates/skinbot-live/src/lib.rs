//! A live view of a run in Foxglove: the log's channels streamed over Foxglove's WebSocket
//! protocol (`server`: subprotocol `foxglove.websocket.v1`, on threads and tungstenite, no
//! async runtime), paced to wall-clock time × a real-time factor, with the simulation time
//! broadcast so that frame-locked entities and plots follow it.
//!
//! [`Live`] is a [`skinbot_log::Sink`]: handed to the logger, it receives the same encoded
//! bytes the MCAP file gets. Depends on skinbot-log (the sink it implements) alone; the
//! caller's wish to stop (a signal) reaches it as a callback, and it writes nothing to
//! stdout or stderr.

#![deny(missing_docs)]

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use skinbot_log::{Schema, Sink};

mod server;

/// How to stream a run live.
#[derive(Clone, Copy, Debug)]
pub struct LiveSpec {
    /// Where the server listens.
    pub addr: SocketAddr,
    /// Simulated seconds per wall-clock second (at least 10⁻³).
    pub realtime_factor: f64,
}

/// A running live view.
pub struct Live {
    server: Option<server::Server>,
    factor: f64,
    /// Wall-clock time of simulation time 0 (set when the run starts).
    start: Option<Instant>,
    last_time_ns: Option<u64>,
    /// True when the caller wants the run to stop: the pacing gives up waiting.
    stop: Box<dyn Fn() -> bool + Send>,
}

/// The simulation time is broadcast at most this often, ns (50 Hz).
const TIME_PERIOD_NS: u64 = 20_000_000;

impl Live {
    /// Starts the server on `spec.addr`. `stop` is asked while pacing: when it turns true,
    /// the view stops waiting for wall-clock time (the run then ends as its caller decides).
    pub fn start(
        spec: LiveSpec,
        stop: impl Fn() -> bool + Send + 'static,
    ) -> std::io::Result<Self> {
        let name = format!("skinbot {}", env!("CARGO_PKG_VERSION"));
        let server = server::Server::start(spec.addr, &name)?;
        Ok(Live {
            server: Some(server),
            factor: spec.realtime_factor.max(1e-3),
            start: None,
            last_time_ns: None,
            stop: Box::new(stop),
        })
    }

    /// The port the server listens on (the one asked for, or the one the system chose for 0).
    pub fn port(&self) -> u16 {
        self.server.as_ref().map_or(0, server::Server::port)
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
}

impl Sink for Live {
    /// Advertises a channel: the MCAP channel `id`'s topic, schema and encoding.
    fn add_channel(&mut self, id: u16, topic: &str, schema: Schema<'_>, message_encoding: &str) {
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
    }

    /// Sends one encoded message of channel `id` at simulation time `ns`.
    fn publish(&mut self, id: u16, ns: u64, data: &[u8]) {
        if let Some(s) = &self.server {
            s.publish(id, ns, data);
        }
    }

    /// Waits until wall-clock time catches up with simulation time `ns` (× the factor) and
    /// broadcasts the time (at most every 20 ms of simulation time).
    fn pace(&mut self, ns: u64) {
        let start = *self.start.get_or_insert_with(Instant::now);
        // the factor is at least 1e-3, so this is at most 1e6 × the run's length
        let due =
            Duration::try_from_secs_f64(ns as f64 * 1e-9 / self.factor).unwrap_or(Duration::MAX);
        // in slices, so that a stop asked for is seen within 50 ms
        while let Some(wait) = due.checked_sub(start.elapsed()) {
            if (self.stop)() || wait.is_zero() {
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

    /// Unadvertises the channels and closes every connection, then the server.
    fn close(mut self: Box<Self>) {
        if let Some(s) = self.server.take() {
            s.stop();
        }
    }
}
