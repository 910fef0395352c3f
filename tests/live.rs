//! `skinbot run --live`: a WebSocket client speaking Foxglove's protocol (tungstenite; it offers
//! the subprotocols `foxglove.sdk.v1` and `foxglove.websocket.v1`, and skinbot's server picks
//! the one it speaks, the published `foxglove.websocket.v1`) connects, subscribes to
//! `/robot/cartesian`, decodes what it receives with the schema the server advertised, and
//! sees the simulation time advance; the process then exits 0 with the same MCAP log as an
//! offline run.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use base64::Engine as _;
use prost::Message as _;
use prost_reflect::{DescriptorPool, DynamicMessage};
use serde_json::{json, Value};
use skinbot_workspace::{paper_scenario, scratch, skinbot_bin};
use tungstenite::client::IntoClientRequest;
use tungstenite::Message;

#[test]
fn a_foxglove_client_receives_the_run_live_and_the_log_is_the_offline_one() {
    let dir = scratch("live");
    let mut child = Command::new(skinbot_bin())
        .current_dir(&dir)
        .args(["run"])
        .arg(paper_scenario())
        .args(["-o", "live.mcap", "--live", "--realtime-factor", "20"])
        .args(["--live-addr", "127.0.0.1:0", "--live-wait", "30"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let first = lines.next().unwrap().unwrap();
    let url = first
        .split_whitespace()
        .find(|w| w.starts_with("ws://"))
        .unwrap_or_else(|| panic!("no URL in {first:?}"))
        .to_string();
    let mut req = url.as_str().into_client_request().unwrap();
    req.headers_mut().insert(
        "Sec-WebSocket-Protocol",
        "foxglove.websocket.v1, foxglove.sdk.v1".parse().unwrap(),
    );
    let (mut ws, resp) = tungstenite::connect(req).expect("the live view accepts a client");
    assert_eq!(
        resp.headers()["Sec-WebSocket-Protocol"],
        "foxglove.websocket.v1"
    );
    // a client that offers no protocol the server speaks is refused at the handshake
    let mut other = url.as_str().into_client_request().unwrap();
    other
        .headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    match tungstenite::connect(other) {
        Err(tungstenite::Error::Http(r)) => assert_eq!(r.status(), 400),
        Err(e) => panic!("refused, but not by HTTP: {e}"),
        Ok(_) => panic!("accepted a client without foxglove.websocket.v1"),
    }
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut cartesian: Option<(u64, DynamicMessage)> = None;
    let mut subscribed = false;
    let mut stamps = Vec::new();
    let mut times = Vec::new();
    let mut capabilities = Value::Null;
    let mut unadvertised = 0;
    let mut advertised = 0;
    while Instant::now() < deadline {
        let msg = match ws.read() {
            Ok(m) => m,
            Err(_) => break, // the server closed: the run is over
        };
        match msg {
            Message::Text(t) => {
                let v: Value = serde_json::from_str(&t).unwrap();
                if v["op"] == "serverInfo" {
                    capabilities = v["capabilities"].clone();
                }
                if v["op"] == "unadvertise" {
                    unadvertised = v["channelIds"].as_array().unwrap().len();
                }
                if v["op"] != "advertise" {
                    continue;
                }
                advertised += v["channels"].as_array().unwrap().len();
                if subscribed {
                    continue;
                }
                for ch in v["channels"].as_array().unwrap() {
                    if ch["topic"] == "/robot/cartesian" {
                        assert_eq!(ch["encoding"], "protobuf");
                        assert_eq!(ch["schemaName"], "skinbot.Cartesian");
                        let fds = base64::engine::general_purpose::STANDARD
                            .decode(ch["schema"].as_str().unwrap())
                            .unwrap();
                        let pool = DescriptorPool::decode(fds.as_slice()).unwrap();
                        let d = pool.get_message_by_name("skinbot.Cartesian").unwrap();
                        cartesian = Some((ch["id"].as_u64().unwrap(), DynamicMessage::new(d)));
                        let sub = json!({"op": "subscribe", "subscriptions": [{"id": 7, "channelId": ch["id"]}]});
                        ws.send(Message::Text(sub.to_string().into())).unwrap();
                        subscribed = true;
                    }
                }
            }
            Message::Binary(b) => match b.first() {
                Some(1) => {
                    let sub = u32::from_le_bytes(b[1..5].try_into().unwrap());
                    assert_eq!(sub, 7, "only what was subscribed");
                    let t = u64::from_le_bytes(b[5..13].try_into().unwrap());
                    let (_, proto) = cartesian.as_ref().unwrap();
                    let mut m = proto.clone();
                    m.merge(&b[13..]).expect("a skinbot.Cartesian");
                    let ts = m.get_field_by_name("timestamp").unwrap();
                    let ts = ts.as_message().unwrap();
                    let ns = ts.get_field_by_name("seconds").unwrap().as_i64().unwrap() as u64
                        * 1_000_000_000
                        + ts.get_field_by_name("nanos").unwrap().as_i32().unwrap() as u64;
                    assert_eq!(ns, t, "the message's timestamp is its log time");
                    stamps.push(t);
                }
                Some(2) => times.push(u64::from_le_bytes(b[1..9].try_into().unwrap())),
                _ => {}
            },
            Message::Close(_) => break,
            _ => {}
        }
    }
    let status = child.wait().unwrap();
    let rest: Vec<String> = lines.map_while(Result::ok).collect();
    assert!(status.success(), "exit {status:?}: {rest:?}");
    assert!(
        capabilities.as_array().unwrap().iter().any(|c| c == "time"),
        "{capabilities}"
    );
    assert!(stamps.len() > 100, "{} messages", stamps.len());
    // at the end, the server takes back every channel it gave
    assert!(
        advertised >= 8 && unadvertised == advertised,
        "{advertised} advertised, {unadvertised} taken back"
    );
    assert!(stamps.windows(2).all(|w| w[1] > w[0]), "timestamps advance");
    assert!(
        times.len() > 10 && times.windows(2).all(|w| w[1] > w[0]),
        "time advances"
    );
    // paced: 20 s of simulation at 20× take about a second between the first and last message
    let span = stamps.last().unwrap() - stamps.first().unwrap();
    assert!(span > 5_000_000_000, "{span} ns of simulation seen");
    // the log written alongside is the offline run's, byte for byte
    let o =
        skinbot_workspace::skinbot_with(&dir, "run", &paper_scenario(), &["-o", "offline.mcap"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(
        std::fs::read(dir.join("live.mcap")).unwrap()
            == std::fs::read(dir.join("offline.mcap")).unwrap(),
        "the live run's log differs from the offline one"
    );
}

/// Ctrl-C (SIGINT) during a live run stops it cleanly: exit 130, a one-line message, and a
/// finished, valid log up to the stop (no temporary file left).
#[test]
fn ctrl_c_ends_a_live_run_with_a_valid_log() {
    let dir = scratch("live_int");
    let mut child = Command::new(skinbot_bin())
        .current_dir(&dir)
        .args(["run"])
        .arg(paper_scenario())
        .args([
            "-o",
            "l.mcap",
            "--live",
            "--live-addr",
            "127.0.0.1:0",
            "--live-wait",
            "0",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    assert!(lines.next().unwrap().unwrap().starts_with("live: ws://"));
    assert!(lines
        .next()
        .unwrap()
        .unwrap()
        .starts_with("live: no client yet"));
    // the signal on an event: the log's first chunk of samples written (its temporary file
    // grown past its header), so that the run is well under way, whatever the machine's pace
    let t0 = Instant::now();
    let mut first_size = None;
    loop {
        let partial = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(Result::ok)
            .find(|e| e.file_name().to_string_lossy().ends_with(".partial"));
        let size = partial.and_then(|e| e.metadata().ok()).map(|m| m.len());
        match (first_size, size) {
            (None, Some(n)) => first_size = Some(n),
            (Some(n0), Some(n)) if n > n0 => break,
            _ => {}
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "the log never grew");
        std::thread::sleep(Duration::from_millis(10));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("stopped by a signal after"), "{stderr}");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["l.mcap"], "the log and nothing else");
    let bytes = std::fs::read(dir.join("l.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a finished file");
    let samples = summary
        .stats
        .unwrap()
        .channel_message_counts
        .values()
        .max()
        .copied();
    // samples up to the stop, which came before the run's end (20 000 samples at 1×)
    assert!(samples.is_some_and(|n| n > 0 && n < 20_000), "{samples:?}");
    let last_log = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/log")
        .last()
        .unwrap();
    let pool = DescriptorPool::decode(&*last_log.channel.schema.as_ref().unwrap().data).unwrap();
    let m = DynamicMessage::decode(
        pool.get_message_by_name("foxglove.Log").unwrap(),
        &*last_log.data,
    )
    .unwrap();
    let text = m
        .get_field_by_name("message")
        .unwrap()
        .as_str()
        .unwrap()
        .to_string();
    assert!(text.starts_with("run end: ended early"), "{text}");
}
