//! The MCAP log of a run: JSON messages (schema encoding `jsonschema`) that Foxglove opens
//! as they are. Channels and fields are documented in `docs/log.md`.
//!
//! The file is written under `<name>.partial` and renamed when `Writer::finish` succeeded;
//! every time in it is simulation time in integer nanoseconds, so the same scenario gives
//! the same bytes.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::Context;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions, Writer};
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;
use skinbot_sim::{Sample, Scenario};

/// Foxglove's JSON schemas, unchanged (MIT, see `schemas/foxglove/LICENSE`).
const FRAME_TRANSFORMS: &str = include_str!("../schemas/foxglove/FrameTransforms.json");
const SCENE_UPDATE: &str = include_str!("../schemas/foxglove/SceneUpdate.json");
const LOG: &str = include_str!("../schemas/foxglove/Log.json");
/// skinbot's own plot schemas.
const JOINT_STATE: &str = include_str!("../schemas/skinbot.JointState.json");
const CARTESIAN: &str = include_str!("../schemas/skinbot.Cartesian.json");
const CONTROLLER: &str = include_str!("../schemas/skinbot.Controller.json");

/// Topic names.
pub const TOPICS: [&str; 6] = [
    "/robot/joint_state",
    "/robot/cartesian",
    "/controller",
    "/tf",
    "/scene",
    "/log",
];

/// Rate of `/tf` at most, Hz: the 3D view needs no more (the plots use the full log rate).
const TF_RATE_HZ: u64 = 50;
/// Rate of the `/scene` updates (a new segment of the travelled path, the arm length), Hz.
const SCENE_RATE_HZ: u64 = 10;
/// Spacing of the points of the travelled path, ns (50 Hz).
const PATH_SPACING_NS: u64 = 20_000_000;

#[derive(Serialize, Clone, Copy)]
struct Time {
    sec: u32,
    nsec: u32,
}

fn time(ns: u64) -> Time {
    Time {
        sec: (ns / 1_000_000_000) as u32,
        nsec: (ns % 1_000_000_000) as u32,
    }
}

/// Logged values are rounded to f32 (7 significant digits, more than a plot or the 3D view
/// can show): it halves the JSON, and so the time a logged run takes (profiled). The summary
/// and the metrics are computed in f64 from the simulation, not from the log.
#[derive(Serialize, Clone, Copy)]
struct Xyz {
    x: f32,
    y: f32,
    z: f32,
}

fn xyz(x: f64, y: f64, z: f64) -> Xyz {
    Xyz {
        x: x as f32,
        y: y as f32,
        z: z as f32,
    }
}

impl From<Vector3<f64>> for Xyz {
    fn from(v: Vector3<f64>) -> Self {
        xyz(v.x, v.y, v.z)
    }
}

#[derive(Serialize, Clone, Copy)]
struct Joint {
    /// rotation θr
    r: f32,
    /// slide θs
    s: f32,
    /// pitch θp
    p: f32,
}

impl From<Vector3<f64>> for Joint {
    fn from(v: Vector3<f64>) -> Self {
        Joint {
            r: v.x as f32,
            s: v.y as f32,
            p: v.z as f32,
        }
    }
}

#[derive(Serialize)]
struct JointStateMsg {
    timestamp: Time,
    q: Joint,
    qd: Joint,
    tau: Joint,
}

#[derive(Serialize)]
struct CartesianMsg {
    timestamp: Time,
    x: Xyz,
    xdot: Xyz,
    x_d: Xyz,
    xdot_d: Xyz,
    e1: Xyz,
    e2: Xyz,
}

#[derive(Serialize)]
struct ControllerMsg {
    timestamp: Time,
    controller: &'static str,
    fx: Xyz,
    barrier: Xyz,
    phi: Xyz,
    damping: Xyz,
    switching: Xyz,
    f_true: Xyz,
    v1: f32,
    barrier_usage: Xyz,
    b: Xyz,
    minus_b: Xyz,
    theta_norm: f32,
    alpha_virtual: Xyz,
    slope_deg: f32,
}

#[derive(Serialize, Clone, Copy)]
struct Quat {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

impl From<UnitQuaternion<f64>> for Quat {
    fn from(q: UnitQuaternion<f64>) -> Self {
        Quat {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }
    }
}

const IDENTITY: Quat = Quat {
    x: 0.0,
    y: 0.0,
    z: 0.0,
    w: 1.0,
};

#[derive(Serialize)]
struct FrameTransform<'a> {
    timestamp: Time,
    parent_frame_id: &'a str,
    child_frame_id: &'a str,
    translation: Xyz,
    rotation: Quat,
}

#[derive(Serialize)]
struct FrameTransforms<'a> {
    transforms: Vec<FrameTransform<'a>>,
}

#[derive(Serialize, Clone, Copy)]
struct Color {
    r: f64,
    g: f64,
    b: f64,
    a: f64,
}

#[derive(Serialize, Clone, Copy)]
struct Pose {
    position: Xyz,
    orientation: Quat,
}

const ORIGIN: Pose = Pose {
    position: Xyz {
        x: 0.0,
        y: 0.0,
        z: 0.0,
    },
    orientation: IDENTITY,
};

#[derive(Serialize)]
struct Cube {
    pose: Pose,
    size: Xyz,
    color: Color,
}

#[derive(Serialize)]
struct Line {
    #[serde(rename = "type")]
    kind: u8,
    pose: Pose,
    thickness: f64,
    scale_invariant: bool,
    points: Vec<Xyz>,
    color: Color,
    colors: [Color; 0],
    indices: [u32; 0],
}

#[derive(Serialize)]
struct KeyValue {
    key: &'static str,
    value: String,
}

#[derive(Serialize)]
struct Entity<'a> {
    timestamp: Time,
    frame_id: &'a str,
    id: String,
    lifetime: Time,
    frame_locked: bool,
    metadata: Vec<KeyValue>,
    arrows: [u8; 0],
    cubes: Vec<Cube>,
    spheres: [u8; 0],
    cylinders: [u8; 0],
    lines: Vec<Line>,
    triangles: [u8; 0],
    texts: [u8; 0],
    models: [u8; 0],
}

impl<'a> Entity<'a> {
    fn new(ns: u64, frame_id: &'a str, id: &str) -> Self {
        Entity {
            timestamp: time(ns),
            frame_id,
            id: id.to_string(),
            lifetime: time(0),
            frame_locked: true,
            metadata: Vec::new(),
            arrows: [],
            cubes: Vec::new(),
            spheres: [],
            cylinders: [],
            lines: Vec::new(),
            triangles: [],
            texts: [],
            models: [],
        }
    }
}

#[derive(Serialize)]
struct SceneUpdate<'a> {
    deletions: [u8; 0],
    entities: Vec<Entity<'a>>,
}

#[derive(Serialize)]
struct LogMsg<'a> {
    timestamp: Time,
    level: u8,
    message: &'a str,
    name: &'a str,
    file: &'a str,
    line: u32,
}

/// Foxglove log levels.
#[derive(Clone, Copy)]
pub enum Level {
    /// INFO
    Info = 2,
    /// WARNING
    Warning = 3,
    /// ERROR
    Error = 4,
}

fn line(points: Vec<Xyz>, thickness: f64, color: Color) -> Line {
    Line {
        kind: 0,
        pose: ORIGIN,
        thickness,
        scale_invariant: true,
        points,
        color,
        colors: [],
        indices: [],
    }
}

struct Channels {
    joint: u16,
    cartesian: u16,
    controller: u16,
    tf: u16,
    scene: u16,
    log: u16,
}

/// Writes one run's MCAP log.
pub struct Logger {
    /// The MCAP writer runs on its own thread (compression is most of a logged run's time,
    /// profiled); messages reach it in order, in batches.
    sink: Option<std::sync::mpsc::SyncSender<Batch>>,
    thread: Option<std::thread::JoinHandle<anyhow::Result<()>>>,
    batch: Batch,
    ch: Channels,
    partial: PathBuf,
    target: PathBuf,
    seq: u32,
    every: u64,
    last_tf_ns: Option<u64>,
    last_scene_ns: Option<u64>,
    /// Points of the travelled path since the last scene update (the first is the last
    /// point of the previous segment, so segments join).
    path: Vec<Xyz>,
    segment: u32,
    last_path_ns: Option<u64>,
    controller: &'static str,
    error: Option<anyhow::Error>,
}

impl Logger {
    /// Opens `target` (as `target.partial` until [`Logger::finish`]) and writes the header,
    /// schemas, channels, metadata and the scenario as an attachment. Samples are logged every
    /// `every`-th control tick.
    pub fn create(
        target: &Path,
        scenario: &Scenario,
        controller: &'static str,
        every: u64,
    ) -> anyhow::Result<Self> {
        let mut partial = target.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        let file = File::create(&partial)
            .with_context(|| format!("cannot create {}", partial.display()))?;
        Self::start(file, partial.clone(), target, scenario, controller, every).inspect_err(|_| {
            let _ = std::fs::remove_file(&partial);
        })
    }

    fn start(
        file: File,
        partial: PathBuf,
        target: &Path,
        scenario: &Scenario,
        controller: &'static str,
        every: u64,
    ) -> anyhow::Result<Self> {
        let opts = WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .library(format!("skinbot {}", env!("CARGO_PKG_VERSION")))
            .chunk_size(Some(4 << 20))
            // level 1: most of a logged run's time is compression (profiled). zstd runs on
            // the writer thread itself (0 workers): more threads only contend for 2 cores, and
            // a fixed count keeps the bytes the same on every machine
            .compression_level(1)
            .compression_threads(0);
        let mut w = opts
            .create(BufWriter::new(file))
            .context("cannot start the MCAP file")?;
        let none = BTreeMap::new();
        let channel =
            |w: &mut Writer<_>, topic: &str, schema: &str, text: &str| -> anyhow::Result<u16> {
                let sid = w.add_schema(schema, "jsonschema", text.as_bytes())?;
                Ok(w.add_channel(sid, topic, "json", &none)?)
            };
        let ch = Channels {
            joint: channel(&mut w, TOPICS[0], "skinbot.JointState", JOINT_STATE)?,
            cartesian: channel(&mut w, TOPICS[1], "skinbot.Cartesian", CARTESIAN)?,
            controller: channel(&mut w, TOPICS[2], "skinbot.Controller", CONTROLLER)?,
            tf: channel(
                &mut w,
                TOPICS[3],
                "foxglove.FrameTransforms",
                FRAME_TRANSFORMS,
            )?,
            scene: channel(&mut w, TOPICS[4], "foxglove.SceneUpdate", SCENE_UPDATE)?,
            log: channel(&mut w, TOPICS[5], "foxglove.Log", LOG)?,
        };
        let sim = &scenario.simulation;
        let mut meta = BTreeMap::new();
        meta.insert(
            "skinbot_version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        );
        meta.insert("scenario".to_string(), scenario.name.clone());
        meta.insert("scenario_toml".to_string(), scenario.source.clone());
        meta.insert("description".to_string(), scenario.description.clone());
        meta.insert("controller".to_string(), controller.to_string());
        meta.insert("duration_s".to_string(), sim.duration_s.to_string());
        meta.insert(
            "control_rate_hz".to_string(),
            sim.control_rate_hz.to_string(),
        );
        meta.insert(
            "log_rate_hz".to_string(),
            (u64::from(sim.control_rate_hz) / every).to_string(),
        );
        meta.insert("substeps".to_string(), sim.substeps.to_string());
        w.write_metadata(&Metadata {
            name: "skinbot".to_string(),
            metadata: meta,
        })?;
        w.attach(&Attachment {
            log_time: 0,
            create_time: 0,
            name: format!("{}.toml", scenario.name),
            media_type: "application/toml".to_string(),
            data: std::borrow::Cow::Borrowed(scenario.source.as_bytes()),
        })?;
        let (tx, rx) = std::sync::mpsc::sync_channel::<Batch>(8);
        let thread = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || write_batches(w, rx))
            .context("cannot start the log writer thread")?;
        let mut lg = Logger {
            sink: Some(tx),
            thread: Some(thread),
            batch: Batch::default(),
            ch,
            partial,
            target: target.to_path_buf(),
            seq: 0,
            every: every.max(1),
            last_tf_ns: None,
            last_scene_ns: None,
            path: Vec::new(),
            segment: 0,
            last_path_ns: None,
            controller,
            error: None,
        };
        lg.static_scene(scenario)?;
        Ok(lg)
    }

    fn write<T: Serialize>(&mut self, channel: u16, ns: u64, msg: &T) -> anyhow::Result<()> {
        serde_json::to_writer(&mut self.batch.data, msg)?;
        self.seq += 1;
        self.batch.push(channel, self.seq, ns);
        if self.batch.data.len() >= BATCH_BYTES {
            self.send()?;
        }
        Ok(())
    }

    fn send(&mut self) -> anyhow::Result<()> {
        let batch = std::mem::take(&mut self.batch);
        match &self.sink {
            Some(tx) if tx.send(batch).is_ok() => Ok(()),
            // the writer thread stopped: its error comes out of `finish`
            _ => Err(anyhow::anyhow!("the log writer stopped")),
        }
    }

    /// A message on `/log`.
    pub fn log(&mut self, ns: u64, level: Level, message: &str) -> anyhow::Result<()> {
        let m = LogMsg {
            timestamp: time(ns),
            level: level as u8,
            message,
            name: "skinbot",
            file: "",
            line: 0,
        };
        let ch = self.ch.log;
        self.write(ch, ns, &m)
    }

    /// The surface and the desired path: sent once, kept until replaced.
    fn static_scene(&mut self, scenario: &Scenario) -> anyhow::Result<()> {
        use skinbot_core::reference::Trajectory;
        let sim = &scenario.simulation;
        let n = 600usize;
        let dur = sim.duration_s;
        let pts: Vec<Xyz> = (0..=n)
            .map(|i| {
                scenario
                    .reference
                    .sample(dur * i as f64 / n as f64)
                    .pos
                    .into()
            })
            .collect();
        let (lo, hi) = pts.iter().fold(
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), p| {
                (
                    lo.inf(&Vector3::new(p.x, p.y, p.z).cast::<f64>()),
                    hi.sup(&Vector3::new(p.x, p.y, p.z).cast::<f64>()),
                )
            },
        );
        let mut surface = Entity::new(0, "surface", "surface");
        // the plane z = 0 of the surface frame, under the whole workspace and the base
        let lo = lo.inf(&Vector3::zeros());
        let hi = hi.sup(&Vector3::zeros());
        let centre = (lo + hi) / 2.0;
        surface.cubes.push(Cube {
            pose: Pose {
                position: xyz(centre.x, centre.y, -0.005),
                orientation: IDENTITY,
            },
            size: xyz(hi.x - lo.x + 0.5, hi.y - lo.y + 0.5, 0.01),
            color: Color {
                r: 0.6,
                g: 0.65,
                b: 0.7,
                a: 0.5,
            },
        });
        surface.metadata.push(KeyValue {
            key: "what",
            value: "the equivalent inclined plane (aircraft skin), tilted by alpha about the world y axis".to_string(),
        });
        let mut desired = Entity::new(0, "surface", "desired_path");
        desired.lines.push(line(
            pts,
            2.0,
            Color {
                r: 0.2,
                g: 0.5,
                b: 1.0,
                a: 1.0,
            },
        ));
        let upd = SceneUpdate {
            deletions: [],
            entities: vec![surface, desired],
        };
        let ch = self.ch.scene;
        self.write(ch, 0, &upd)
    }

    /// Logs one control sample (every `every`-th tick is written). Errors are kept and
    /// returned by [`Logger::finish`]; after one, nothing more is written.
    pub fn sample(&mut self, s: &Sample<'_>) {
        if self.error.is_some() || s.tick % self.every != 0 {
            return;
        }
        if let Err(e) = self.sample_inner(s) {
            self.error = Some(e);
        }
    }

    fn sample_inner(&mut self, s: &Sample<'_>) -> anyhow::Result<()> {
        let ns = s.time_ns;
        let ts = time(ns);
        let o = s.out;
        let (jc, cc, kc, tc, sc) = (
            self.ch.joint,
            self.ch.cartesian,
            self.ch.controller,
            self.ch.tf,
            self.ch.scene,
        );
        self.write(
            jc,
            ns,
            &JointStateMsg {
                timestamp: ts,
                q: s.q.into(),
                qd: s.qd.into(),
                tau: o.tau.into(),
            },
        )?;
        self.write(
            cc,
            ns,
            &CartesianMsg {
                timestamp: ts,
                x: o.x.into(),
                xdot: o.xdot.into(),
                x_d: s.reference.pos.into(),
                xdot_d: s.reference.vel.into(),
                e1: o.e1.into(),
                e2: o.e2.into(),
            },
        )?;
        let controller = self.controller;
        self.write(
            kc,
            ns,
            &ControllerMsg {
                timestamp: ts,
                controller,
                fx: o.fx.into(),
                barrier: o.barrier.into(),
                phi: o.phi.into(),
                damping: o.damping.into(),
                switching: o.switching.into(),
                f_true: s.f_true.into(),
                v1: o.v1 as f32,
                barrier_usage: o.e1.abs().component_div(&s.bounds).into(),
                b: s.bounds.into(),
                minus_b: (-s.bounds).into(),
                theta_norm: o.theta_norm as f32,
                alpha_virtual: o.alpha.into(),
                slope_deg: s.slope.to_degrees() as f32,
            },
        )?;
        // world → surface (tilted by α about world y) → robot (point A, axes along the arm);
        // surface → reference (x_d, carries the barrier box)
        if self
            .last_tf_ns
            .is_none_or(|t| ns >= t + 1_000_000_000 / TF_RATE_HZ)
        {
            self.last_tf_ns = Some(ns);
            let tilt = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -s.slope);
            let arm = UnitQuaternion::from_euler_angles(0.0, -s.q.z, s.q.x);
            let tf = FrameTransforms {
                transforms: vec![
                    FrameTransform {
                        timestamp: ts,
                        parent_frame_id: "world",
                        child_frame_id: "surface",
                        translation: Vector3::zeros().into(),
                        rotation: tilt.into(),
                    },
                    FrameTransform {
                        timestamp: ts,
                        parent_frame_id: "surface",
                        child_frame_id: "robot",
                        translation: o.x.into(),
                        rotation: arm.into(),
                    },
                    FrameTransform {
                        timestamp: ts,
                        parent_frame_id: "surface",
                        child_frame_id: "reference",
                        translation: s.reference.pos.into(),
                        rotation: IDENTITY,
                    },
                ],
            };
            self.write(tc, ns, &tf)?;
        }
        if self.last_path_ns.is_none_or(|t| ns >= t + PATH_SPACING_NS) {
            self.path.push(o.x.into());
            self.last_path_ns = Some(ns);
        }
        if self
            .last_scene_ns
            .is_none_or(|t| ns >= t + 1_000_000_000 / SCENE_RATE_HZ)
        {
            self.last_scene_ns = Some(ns);
            // a new segment of the travelled path (kept: earlier segments stay in the scene)
            self.segment += 1;
            let mut pts = std::mem::take(&mut self.path);
            pts.push(o.x.into());
            let joint = pts.last().copied();
            let mut travelled =
                Entity::new(ns, "surface", &format!("travelled_path/{}", self.segment));
            travelled.lines.push(line(
                pts,
                2.0,
                Color {
                    r: 1.0,
                    g: 0.45,
                    b: 0.1,
                    a: 1.0,
                },
            ));
            // the arm, from point A back to the base (r along −x of the robot frame)
            let r = o.x.norm();
            let mut arm_line = Entity::new(ns, "robot", "arm");
            arm_line.lines.push(line(
                vec![Vector3::zeros().into(), xyz(-r, 0.0, 0.0)],
                3.0,
                Color {
                    r: 0.3,
                    g: 0.3,
                    b: 0.3,
                    a: 1.0,
                },
            ));
            let upd = SceneUpdate {
                deletions: [],
                entities: vec![travelled, arm_line],
            };
            self.write(sc, ns, &upd)?;
            self.path.extend(joint);
        }
        Ok(())
    }

    /// Finishes the file (summary, indexes) and renames it to its final name. A sample error
    /// met earlier is returned here; the partial file is then removed.
    pub fn finish(mut self) -> anyhow::Result<PathBuf> {
        let sent = match self.error.take() {
            Some(e) => Err(e),
            None => self.send(),
        };
        drop(self.sink.take()); // closes the channel: the writer thread finishes the file
        let written = match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(anyhow::anyhow!("the log writer thread panicked")),
            None => Err(anyhow::anyhow!("the log writer was not running")),
        };
        // the writer's own error explains a failed send better than the send does
        match written.and(sent) {
            Ok(()) => {
                std::fs::rename(&self.partial, &self.target).with_context(|| {
                    format!(
                        "cannot rename {} to {}",
                        self.partial.display(),
                        self.target.display()
                    )
                })?;
                Ok(self.target.clone())
            }
            Err(e) => {
                let _ = std::fs::remove_file(&self.partial);
                Err(e)
            }
        }
    }
}

impl Drop for Logger {
    /// A logger dropped without [`Logger::finish`] (an error on the way) stops its writer and
    /// removes the partial file: no half-written log is left behind.
    fn drop(&mut self) {
        if let Some(t) = self.thread.take() {
            drop(self.sink.take());
            let _ = t.join();
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}

/// Messages bound for the writer thread, in order.
#[derive(Default)]
struct Batch {
    headers: Vec<(MessageHeader, usize)>,
    data: Vec<u8>,
}

/// A batch is sent to the writer when it holds this many bytes of JSON.
const BATCH_BYTES: usize = 256 * 1024;

impl Batch {
    /// Records the header of the message just serialised onto the end of `data`.
    fn push(&mut self, channel_id: u16, sequence: u32, ns: u64) {
        let header = MessageHeader {
            channel_id,
            sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.headers.push((header, self.data.len()));
    }
}

/// The writer thread: writes every batch in order, then finishes and flushes the file.
fn write_batches(
    mut w: Writer<BufWriter<File>>,
    rx: std::sync::mpsc::Receiver<Batch>,
) -> anyhow::Result<()> {
    for batch in rx {
        let mut start = 0;
        for (header, end) in &batch.headers {
            let bytes = batch.data.get(start..*end).unwrap_or_default();
            w.write_to_known_channel(header, bytes)?;
            start = *end;
        }
    }
    w.finish().context("cannot finish the MCAP file")?;
    w.into_inner()
        .into_inner()
        .map_err(|e| anyhow::anyhow!("cannot flush the MCAP file: {}", e.error()))?;
    Ok(())
}
