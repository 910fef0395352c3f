//! MCAP logs written by `skinbot run`, read back with the `mcap` crate (protobuf messages
//! decoded by prost-reflect from the descriptors in the file, JSON ones by serde_json) and
//! with an independent reader (the Python `mcap` and `protobuf` packages, with every message
//! validated against the JSON schema of its type) when `SKINBOT_PYTHON` names a Python that
//! has them (`scripts/test.sh` and `.ci/run` set it up; under `CI=true` it is required).

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use serde_json::Value;
use skinbot_workspace::{paper_scenario, python_reader, scratch, skinbot_with, workspace_root};

const TOPICS: [(&str, &str); 12] = [
    ("/robot/joint_state", "skinbot.JointState"),
    ("/robot/cartesian", "skinbot.Cartesian"),
    ("/controller", "skinbot.Controller"),
    ("/adhesion", "skinbot.Adhesion"),
    ("/tf", "foxglove.FrameTransforms"),
    ("/scene/static", "foxglove.SceneUpdate"),
    ("/scene", "foxglove.SceneUpdate"),
    ("/scene/path", "foxglove.SceneUpdate"),
    ("/joint_states", "foxglove.JointStates"),
    ("/robot_description", "skinbot.RobotDescription"),
    ("/events", "foxglove.Event"),
    ("/log", "foxglove.Log"),
];

struct Read {
    counts: BTreeMap<String, u64>,
    logs: Vec<String>,
    last_time: u64,
}

/// The fields the tests look at, from a message in either encoding: the timestamp (ns) and a
/// `/log` message's text. `descriptors` keeps each protobuf schema's message descriptor, read
/// from the file's FileDescriptorSet once.
fn fields(
    schema: &mcap::Schema,
    data: &[u8],
    descriptors: &mut HashMap<u16, prost_reflect::MessageDescriptor>,
) -> (Option<u64>, Option<String>) {
    if schema.encoding == "jsonschema" {
        let v: Value = serde_json::from_slice(data).expect("every message is JSON");
        let ts = v
            .get("timestamp")
            .map(|ts| ts["sec"].as_u64().unwrap() * 1_000_000_000 + ts["nsec"].as_u64().unwrap());
        return (ts, v["message"].as_str().map(str::to_string));
    }
    assert_eq!(schema.encoding, "protobuf");
    let d = descriptors.entry(schema.id).or_insert_with(|| {
        let pool =
            prost_reflect::DescriptorPool::decode(&*schema.data).expect("a FileDescriptorSet");
        pool.get_message_by_name(&schema.name)
            .expect("the schema's message is in its descriptors")
    });
    let m = prost_reflect::DynamicMessage::decode(d.clone(), data).expect("every message decodes");
    let ts = m.get_field_by_name("timestamp").map(|t| {
        let t = t.as_message().unwrap();
        let s = t.get_field_by_name("seconds").unwrap().as_i64().unwrap();
        let n = t.get_field_by_name("nanos").unwrap().as_i32().unwrap();
        s as u64 * 1_000_000_000 + n as u64
    });
    let text = m
        .get_field_by_name("message")
        .and_then(|v| v.as_str().map(str::to_string));
    (ts, text)
}

fn read_back(path: &Path) -> Read {
    read_back_as(path, "protobuf")
}

fn read_back_as(path: &Path, encoding: &str) -> Read {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section (seekable)");
    assert!(
        !summary.chunk_indexes.is_empty(),
        "chunk indexes for seeking"
    );
    let topics: HashMap<&str, &str> = TOPICS.into_iter().collect();
    let mut seen = BTreeMap::new();
    for ch in summary.channels.values() {
        let schema = ch.schema.as_ref().expect("every channel has a schema");
        assert_eq!(
            topics.get(ch.topic.as_str()),
            Some(&schema.name.as_str()),
            "{}",
            ch.topic
        );
        assert_eq!(ch.message_encoding, encoding);
        if encoding == "json" {
            assert_eq!(schema.encoding, "jsonschema");
            let doc: Value = serde_json::from_slice(&schema.data).expect("schema is JSON");
            assert_eq!(doc["type"], "object");
        } else {
            assert_eq!(schema.encoding, "protobuf");
        }
        seen.insert(ch.topic.clone(), 0u64);
    }
    assert_eq!(seen.len(), TOPICS.len(), "channels: {seen:?}");
    let mut logs = Vec::new();
    let mut last_per: HashMap<String, u64> = HashMap::new();
    let mut last_time = 0;
    let mut descriptors = HashMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        let (ts, text) = fields(schema, &m.data, &mut descriptors);
        assert_eq!(m.log_time, m.publish_time);
        let prev = last_per
            .insert(m.channel.topic.clone(), m.log_time)
            .unwrap_or(0);
        assert!(m.log_time >= prev, "{}: time went back", m.channel.topic);
        if let Some(ns) = ts {
            assert_eq!(ns, m.log_time, "timestamp field equals log_time");
        }
        if m.channel.topic == "/log" {
            logs.push(text.expect("a /log message has a text"));
        }
        *seen.get_mut(&m.channel.topic).unwrap() += 1;
        last_time = last_time.max(m.log_time);
    }
    let stats = summary.stats.expect("statistics");
    assert_eq!(stats.message_count, seen.values().sum::<u64>());
    Read {
        counts: seen,
        logs,
        last_time,
    }
}

fn python_check(log: &Path, every: u32) {
    python_check_with(log, every, &[]);
}

fn python_check_with(log: &Path, every: u32, more: &[&std::ffi::OsStr]) {
    let every = every.to_string();
    let mut args: Vec<&std::ffi::OsStr> = vec!["--every".as_ref(), every.as_ref()];
    args.extend_from_slice(more);
    python_reader(log, &args);
}

#[test]
fn paper_log_reads_back_with_every_channel_and_exact_counts() {
    let dir = scratch("mcap_paper");
    let paper = paper_scenario();
    let o = skinbot_with(
        &dir,
        "run",
        &paper,
        &["-o", "p100.mcap", "--log-rate", "100"],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(!dir.join("p100.mcap.partial").exists());
    let r = read_back(&dir.join("p100.mcap"));
    for t in [
        "/robot/joint_state",
        "/robot/cartesian",
        "/controller",
        "/adhesion",
    ] {
        assert_eq!(r.counts[t], 2000, "{t}: 20 s × 100 Hz");
    }
    assert_eq!(r.counts["/tf"], 1000, "/tf at min(log rate, 50 Hz)");
    assert_eq!(r.counts["/scene/static"], 1, "once at t = 0");
    assert_eq!(r.counts["/scene"], 200, "10 Hz updates");
    assert_eq!(r.counts["/scene/path"], 20, "1 Hz");
    assert_eq!(r.counts["/joint_states"], 1000, "as /tf");
    assert_eq!(r.counts["/robot_description"], 1);
    assert_eq!(r.counts["/events"], 1, "the run, no fault");
    assert!(r
        .logs
        .first()
        .unwrap()
        .starts_with("run start: scenario paper"));
    assert!(r.logs.last().unwrap().starts_with("run end: completed"));
    assert_eq!(
        r.last_time, 20_000_000_000,
        "the end message is at t = 20 s"
    );
    // metadata and the scenario attachment
    let bytes = std::fs::read(dir.join("p100.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let att = summary
        .attachment_indexes
        .first()
        .expect("scenario attached");
    let a = mcap::read::attachment(&bytes, att).unwrap();
    assert_eq!(a.name, "paper.toml");
    assert_eq!(&*a.data, std::fs::read(&paper).unwrap().as_slice());
    let urdf = summary
        .attachment_indexes
        .iter()
        .map(|i| mcap::read::attachment(&bytes, i).unwrap())
        .find(|a| a.name == "skinbot.urdf")
        .expect("the URDF attached");
    assert_eq!(
        &*urdf.data,
        std::fs::read(workspace_root().join("crates/skinbot-log/assets/skinbot.urdf"))
            .unwrap()
            .as_slice()
    );
    let mi = summary.metadata_indexes.first().expect("metadata");
    let md = mcap::read::metadata(&bytes, mi).unwrap();
    assert_eq!(md.name, "skinbot");
    assert_eq!(md.metadata["skinbot_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(md.metadata["scenario"], "paper");
    assert_eq!(md.metadata["encoding"], "protobuf");
    assert_eq!(
        md.metadata["scenario_toml"].as_bytes(),
        std::fs::read(&paper).unwrap().as_slice()
    );
    python_check(&dir.join("p100.mcap"), 10);
}

#[test]
fn default_log_is_full_rate_named_after_the_scenario_and_reproducible() {
    let dir = scratch("mcap_default");
    let paper = paper_scenario();
    let o = skinbot_with(&dir, "run", &paper, &[]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let r = read_back(&dir.join("paper.mcap"));
    assert_eq!(
        r.counts["/robot/cartesian"], 20_000,
        "default log rate = control rate"
    );
    assert_eq!(r.counts["/controller"], 20_000);
    assert_eq!(
        r.counts["/tf"], 1000,
        "the 3D view needs no more than 50 Hz"
    );
    std::fs::create_dir_all(dir.join("again")).unwrap();
    let o = skinbot_with(&dir.join("again"), "run", &paper, &[]);
    assert_eq!(o.code, 0);
    let (a, b) = (
        std::fs::read(dir.join("paper.mcap")).unwrap(),
        std::fs::read(dir.join("again/paper.mcap")).unwrap(),
    );
    assert!(
        a == b,
        "the same scenario must give the same file, byte for byte"
    );
    python_check(&dir.join("paper.mcap"), 50);
    // --no-log writes nothing; a log rate that does not divide the control rate is refused
    let empty = scratch("mcap_nolog");
    let o = skinbot_with(&empty, "run", &paper, &["--no-log"]);
    assert_eq!(o.code, 0);
    assert_eq!(std::fs::read_dir(&empty).unwrap().count(), 0);
    let o = skinbot_with(&empty, "run", &paper, &["--log-rate", "300"]);
    assert_eq!(o.code, 2);
    assert!(
        o.stderr
            .contains("--log-rate 300: must be a divisor of the control rate 1000 Hz"),
        "{}",
        o.stderr
    );
}

#[test]
fn a_faulted_run_still_finishes_a_valid_log_and_summary() {
    let dir = scratch("mcap_fault");
    let f = workspace_root().join("tests/fixtures/faulting.toml");
    let o = skinbot_with(
        &dir,
        "run",
        &f,
        &["--summary", "s.json", "--log-rate", "100"],
    );
    assert_eq!(o.code, 3, "{}", o.stderr);
    assert!(
        o.stderr.contains("the run ended in a fault: pitch"),
        "{}",
        o.stderr
    );
    let r = read_back(&dir.join("faulting.mcap"));
    assert!(
        r.logs
            .iter()
            .any(|l| l.starts_with("fault (pitch guard): pitch")),
        "{:?}",
        r.logs
    );
    assert!(r.logs.last().unwrap().starts_with("run end: ended early"));
    assert_eq!(r.counts["/events"], 2, "the fault and the run");
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s.json")).unwrap()).unwrap();
    assert_eq!(s["completed"], false);
    assert_eq!(s["faults"][0]["kind"], "pitch_out_of_range");
    let steps = s["periods"].as_u64().unwrap();
    assert!(steps > 0 && steps < 4000);
    assert!((s["faults"][0]["time_s"].as_f64().unwrap() - steps as f64 / 1000.0).abs() < 1e-9);
    assert_eq!(r.counts["/controller"], steps.div_ceil(10));
    for k in [
        "scenario",
        "controller",
        "duration_s",
        "periods",
        "completed",
        "error_min",
        "error_max",
        "error_rms",
        "barrier",
        "barrier_usage_max",
        "barrier_violations",
        "torque_max_abs",
        "torque_total_variation",
        "faults",
    ] {
        assert!(s.get(k).is_some(), "summary lacks {k}");
    }
    python_check(&dir.join("faulting.mcap"), 1);
}

#[test]
fn an_unwritable_log_is_an_io_error_and_leaves_nothing() {
    let dir = scratch("mcap_io");
    let paper = paper_scenario();
    let o = skinbot_with(&dir, "run", &paper, &["-o", "missing/dir/x.mcap"]);
    assert_eq!(o.code, 1, "I/O errors exit with 1: {}", o.stderr);
    skinbot_workspace::assert_one_line_error(&o);
    assert!(
        o.stderr
            .contains("cannot create missing/dir/x.mcap: No such file or directory"),
        "{}",
        o.stderr
    );
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

/// `--encoding json` writes the same messages as the default protobuf, readable by eye: the
/// same channels and counts, JSON schemas, and (Python reader) every message equal to the
/// protobuf log's, field by field.
#[test]
fn json_log_holds_the_same_messages_as_the_protobuf_log() {
    let dir = scratch("mcap_json");
    let paper = paper_scenario();
    let args = ["--log-rate", "100"];
    let o = skinbot_with(
        &dir,
        "run",
        &paper,
        &[&args[..], &["-o", "p.mcap"]].concat(),
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let o = skinbot_with(
        &dir,
        "run",
        &paper,
        &[&args[..], &["-o", "j.mcap", "--encoding", "json"]].concat(),
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let (p, j) = (
        read_back(&dir.join("p.mcap")),
        read_back_as(&dir.join("j.mcap"), "json"),
    );
    assert_eq!(p.counts, j.counts);
    assert_eq!(p.logs, j.logs);
    let (ps, js) = (
        std::fs::metadata(dir.join("p.mcap")).unwrap().len(),
        std::fs::metadata(dir.join("j.mcap")).unwrap().len(),
    );
    assert!(ps < js, "protobuf {ps} bytes, JSON {js}");
    // the JSON of a message is readable: field names as in docs/log.md
    let bytes = std::fs::read(dir.join("j.mcap")).unwrap();
    let first = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .find(|m| m.channel.topic == "/robot/cartesian")
        .unwrap();
    let v: Value = serde_json::from_slice(&first.data).unwrap();
    assert!(v["e1"]["x"].is_number(), "{v}");
    python_check_with(
        &dir.join("p.mcap"),
        10,
        &["--same-as".as_ref(), dir.join("j.mcap").as_os_str()],
    );
    python_check(&dir.join("j.mcap"), 10);
}
