//! A Foxglove WebSocket server (protocol `foxglove.websocket.v1`,
//! <https://github.com/foxglove/ws-protocol/blob/main/docs/spec.md>) on the standard
//! library's TCP and tungstenite's WebSocket: threads, no async runtime.
//!
//! One thread accepts connections; each client has a thread of its own that owns its socket,
//! writes what the simulation queued for it and reads its `subscribe` and `unsubscribe`
//! requests. The simulation never waits for a client: each client's queue is bounded, and a
//! client that does not keep up loses messages (as in Foxglove's own servers) rather than
//! slowing the run.

use std::collections::BTreeMap;
use std::io::ErrorKind;
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TryRecvError};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use base64::Engine as _;
use serde_json::{json, Value};
use tungstenite::handshake::server::{ErrorResponse, Request, Response};
use tungstenite::{HandshakeError, Message, WebSocket};

/// The subprotocol this server speaks.
pub(super) const SUBPROTOCOL: &str = "foxglove.websocket.v1";
/// Frames queued for one client at most; beyond, its messages are dropped.
const QUEUE: usize = 4096;
/// How long a client's thread waits for input before it looks at its queue again.
const POLL: Duration = Duration::from_millis(5);
/// A client that takes this long to accept one write is dropped.
const WRITE_TIMEOUT: Duration = Duration::from_secs(5);
/// Longest a WebSocket handshake may take.
const HANDSHAKE: Duration = Duration::from_secs(5);

/// A message to one client.
enum Out {
    Text(String),
    Binary(Vec<u8>),
    Close,
}

/// One connected client: its queue and its subscriptions (channel id → subscription id).
struct Client {
    tx: SyncSender<Out>,
    subscriptions: Mutex<BTreeMap<u32, u32>>,
}

/// What the server's threads share.
struct Shared {
    /// The serverInfo message.
    info: String,
    /// Every channel advertised so far (its JSON object).
    channels: Mutex<Vec<Value>>,
    clients: Mutex<Vec<Arc<Client>>>,
    threads: Mutex<Vec<JoinHandle<()>>>,
    stop: AtomicBool,
}

/// A lock that a panicked thread does not poison for the others (the data stays valid: every
/// critical section is one push, one removal or one lookup).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// A running server.
pub(super) struct Server {
    shared: Arc<Shared>,
    port: u16,
    acceptor: Option<JoinHandle<()>>,
}

impl Server {
    /// Listens on `addr` and accepts clients until [`Server::stop`].
    pub(super) fn start(addr: SocketAddr, name: &str) -> std::io::Result<Self> {
        let listener = TcpListener::bind(addr)?;
        listener.set_nonblocking(true)?;
        let port = listener.local_addr()?.port();
        let session = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_millis());
        let info = json!({
            "op": "serverInfo",
            "name": name,
            "capabilities": ["time"],
            "metadata": {},
            "sessionId": session.to_string(),
        })
        .to_string();
        let shared = Arc::new(Shared {
            info,
            channels: Mutex::new(Vec::new()),
            clients: Mutex::new(Vec::new()),
            threads: Mutex::new(Vec::new()),
            stop: AtomicBool::new(false),
        });
        let s = Arc::clone(&shared);
        let acceptor = std::thread::Builder::new()
            .name("live-accept".into())
            .spawn(move || accept(&listener, &s))?;
        Ok(Server {
            shared,
            port,
            acceptor: Some(acceptor),
        })
    }

    /// The port it listens on.
    pub(super) fn port(&self) -> u16 {
        self.port
    }

    /// Clients connected (past the handshake).
    pub(super) fn client_count(&self) -> usize {
        lock(&self.shared.clients).len()
    }

    /// Advertises a channel to every client, now and on connection. `schema` is text for a
    /// JSON schema and bytes (sent in base64) for a protobuf FileDescriptorSet.
    pub(super) fn advertise(
        &self,
        id: u16,
        topic: &str,
        message_encoding: &str,
        schema_name: &str,
        schema_encoding: &str,
        schema: &[u8],
    ) {
        let schema_text = if schema_encoding == "protobuf" {
            base64::engine::general_purpose::STANDARD.encode(schema)
        } else {
            String::from_utf8_lossy(schema).into_owned()
        };
        let channel = json!({
            "id": id,
            "topic": topic,
            "encoding": message_encoding,
            "schemaName": schema_name,
            "schema": schema_text,
            "schemaEncoding": schema_encoding,
        });
        let text = json!({"op": "advertise", "channels": [&channel]}).to_string();
        // under the channels' lock, so that a client connecting now sees it exactly once
        let mut channels = lock(&self.shared.channels);
        channels.push(channel);
        for c in lock(&self.shared.clients).iter() {
            let _ = c.tx.try_send(Out::Text(text.clone()));
        }
    }

    /// Sends one message of channel `id`, logged at `ns`, to the clients subscribed to it.
    pub(super) fn publish(&self, id: u16, ns: u64, data: &[u8]) {
        for c in lock(&self.shared.clients).iter() {
            let Some(sub) = lock(&c.subscriptions).get(&u32::from(id)).copied() else {
                continue;
            };
            let mut frame = Vec::with_capacity(13 + data.len());
            frame.push(1);
            frame.extend_from_slice(&sub.to_le_bytes());
            frame.extend_from_slice(&ns.to_le_bytes());
            frame.extend_from_slice(data);
            let _ = c.tx.try_send(Out::Binary(frame));
        }
    }

    /// Tells every client the time, ns.
    pub(super) fn broadcast_time(&self, ns: u64) {
        let mut frame = vec![2];
        frame.extend_from_slice(&ns.to_le_bytes());
        for c in lock(&self.shared.clients).iter() {
            let _ = c.tx.try_send(Out::Binary(frame.clone()));
        }
    }

    /// Unadvertises the channels, closes every connection and ends the threads.
    pub(super) fn stop(mut self) {
        let ids: Vec<Value> = lock(&self.shared.channels)
            .iter()
            .map(|c| c["id"].clone())
            .collect();
        let bye = json!({"op": "unadvertise", "channelIds": ids}).to_string();
        for c in lock(&self.shared.clients).iter() {
            // a client whose queue is full gets neither: the stop below closes it anyway
            let _ = c.tx.try_send(Out::Text(bye.clone()));
            let _ = c.tx.try_send(Out::Close);
        }
        self.shared.stop.store(true, Ordering::SeqCst);
        if let Some(a) = self.acceptor.take() {
            let _ = a.join();
        }
        let threads = std::mem::take(&mut *lock(&self.shared.threads));
        for t in threads {
            let _ = t.join();
        }
    }
}

/// The acceptor thread: one thread a client, until the server stops.
fn accept(listener: &TcpListener, shared: &Arc<Shared>) {
    while !shared.stop.load(Ordering::SeqCst) {
        match listener.accept() {
            Ok((stream, _)) => {
                let s = Arc::clone(shared);
                let t = std::thread::Builder::new()
                    .name("live-client".into())
                    .spawn(move || serve(stream, &s));
                if let Ok(t) = t {
                    lock(&shared.threads).push(t);
                }
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => std::thread::sleep(POLL * 4),
            Err(_) => std::thread::sleep(POLL * 4),
        }
    }
}

/// The WebSocket handshake, accepting only clients that offer [`SUBPROTOCOL`].
fn handshake(stream: TcpStream) -> Option<WebSocket<TcpStream>> {
    let choose = |req: &Request, mut resp: Response| -> Result<Response, ErrorResponse> {
        let offered = req
            .headers()
            .get_all("Sec-WebSocket-Protocol")
            .iter()
            .filter_map(|v| v.to_str().ok())
            .flat_map(|v| v.split(','))
            .any(|p| p.trim() == SUBPROTOCOL);
        if !offered {
            let mut refusal = ErrorResponse::new(Some(format!(
                "this server speaks the subprotocol {SUBPROTOCOL} only"
            )));
            *refusal.status_mut() = tungstenite::http::StatusCode::BAD_REQUEST;
            return Err(refusal);
        }
        resp.headers_mut().insert(
            "Sec-WebSocket-Protocol",
            tungstenite::http::HeaderValue::from_static(SUBPROTOCOL),
        );
        Ok(resp)
    };
    let until = Instant::now() + HANDSHAKE;
    let mut step = tungstenite::accept_hdr(stream, choose);
    loop {
        match step {
            Ok(ws) => return Some(ws),
            Err(HandshakeError::Interrupted(mid)) if Instant::now() < until => {
                step = mid.handshake();
            }
            Err(_) => return None,
        }
    }
}

/// A client's thread: the handshake, the server's greeting, then its queue out and its
/// requests in, until either side closes or the server stops.
fn serve(stream: TcpStream, shared: &Arc<Shared>) {
    let setup = stream
        .set_nonblocking(false)
        .and_then(|()| stream.set_read_timeout(Some(POLL)))
        // a client that reads nothing for this long is dropped (its queue is full by then)
        .and_then(|()| stream.set_write_timeout(Some(WRITE_TIMEOUT)));
    if setup.is_err() {
        return;
    }
    let _ = stream.set_nodelay(true);
    let Some(mut ws) = handshake(stream) else {
        return;
    };
    let (tx, rx) = sync_channel(QUEUE);
    let me = Arc::new(Client {
        tx,
        subscriptions: Mutex::new(BTreeMap::new()),
    });
    {
        // the greeting and every channel so far, queued before any later advertise can be
        let channels = lock(&shared.channels);
        let _ = me.tx.try_send(Out::Text(shared.info.clone()));
        if !channels.is_empty() {
            let text = json!({"op": "advertise", "channels": *channels}).to_string();
            let _ = me.tx.try_send(Out::Text(text));
        }
        lock(&shared.clients).push(Arc::clone(&me));
    }
    converse(&mut ws, &rx, &me, &shared.stop);
    lock(&shared.clients).retain(|c| !Arc::ptr_eq(c, &me));
}

/// Whether an I/O error is a read timing out (the socket's poll), not the connection ending.
fn timed_out(e: &tungstenite::Error) -> bool {
    matches!(e, tungstenite::Error::Io(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut))
}

/// Writes the client's queue and reads its requests until the connection ends, the server
/// queues a close or `stop` is set (the queue is written first, then the close handshake).
fn converse(ws: &mut WebSocket<TcpStream>, rx: &Receiver<Out>, me: &Client, stop: &AtomicBool) {
    loop {
        let mut closing = stop.load(Ordering::SeqCst);
        loop {
            let msg = match rx.try_recv() {
                Ok(Out::Text(t)) => Message::Text(t.into()),
                Ok(Out::Binary(b)) => Message::Binary(b.into()),
                Ok(Out::Close) => {
                    closing = true;
                    break;
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => return,
            };
            if ws.write(msg).is_err() {
                return;
            }
        }
        if ws.flush().is_err() {
            return;
        }
        if closing {
            let _ = ws.close(None);
            // the close handshake: read until the client answers or the socket ends
            let until = Instant::now() + Duration::from_secs(1);
            while Instant::now() < until {
                match ws.read() {
                    Err(e) if !timed_out(&e) => break,
                    _ => {}
                }
            }
            return;
        }
        match ws.read() {
            Ok(Message::Text(t)) => request(&t, me),
            Ok(Message::Close(_)) => {
                let _ = ws.flush();
                return;
            }
            Ok(_) => {}
            Err(e) if timed_out(&e) => {}
            Err(_) => return,
        }
    }
}

/// A client's JSON request: `subscribe` and `unsubscribe` change what it receives; anything
/// else is ignored, as the protocol allows.
fn request(text: &str, me: &Client) {
    let Ok(v) = serde_json::from_str::<Value>(text) else {
        return;
    };
    let mut subs = lock(&me.subscriptions);
    match v["op"].as_str() {
        Some("subscribe") => {
            for s in v["subscriptions"].as_array().into_iter().flatten() {
                let id = s["id"].as_u64().and_then(|i| u32::try_from(i).ok());
                let ch = s["channelId"].as_u64().and_then(|i| u32::try_from(i).ok());
                if let (Some(id), Some(ch)) = (id, ch) {
                    // a subscription id is the client's; a reused one moves to this channel
                    subs.retain(|_, sub| *sub != id);
                    subs.insert(ch, id);
                }
            }
        }
        Some("unsubscribe") => {
            for id in v["subscriptionIds"].as_array().into_iter().flatten() {
                if let Some(id) = id.as_u64() {
                    subs.retain(|_, sub| u64::from(*sub) != id);
                }
            }
        }
        _ => {}
    }
}
