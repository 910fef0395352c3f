//! The [`Logger`]: a log opened (its channels, the scenario's records, the writer thread),
//! the messages of a control sample, `/log` and `/events`, and the end of the file.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, SyncSender};
use std::thread::JoinHandle;

use foxglove::messages::{
    Event, FrameTransforms, Grid, JointStates, KeyValuePair, Log, SceneUpdate,
};
use mcap::{WriteOptions, Writer};
use skinbot_files::Output;
use skinbot_sim::Sample;

use crate::encoding::{Encoding, LogMessage};
use crate::error::{Context, Error, Io, Result};
use crate::file::{write_batches, write_records, Batch, BATCHES};
use crate::messages::*;
use crate::out::{Channels, Out};
use crate::scene::{static_scene, Scene3d};
use crate::sink::{Schema, Sink};
use crate::spec::{About, LogSpec, Plane, Subject};
use crate::walk_scene::WalkScene;
use crate::{topics, URDF};

/// Writes one run's MCAP log.
pub struct Logger {
    /// The channels, the batches and the writer thread, the live view.
    pub(crate) out: Out,
    every: u64,
    /// The 3D view's state: rates and the travelled path.
    pub(crate) scene3d: Scene3d,
    /// The `/controller` message, reused (its name is set once).
    controller: Controller,
    /// The `/adhesion` message, reused (its limit's string is not reallocated).
    adhesion: Adhesion,
    /// A walk's 3D view and the mission time of the current phase's start (0 on the plane).
    pub(crate) walk: Option<WalkScene>,
    pub(crate) offset_ns: u64,
    /// The first error of a sample's logging, returned by [`Logger::finish`].
    error: Option<Error>,
}

impl Logger {
    /// Opens `spec.path` (as a temporary file beside it until [`Logger::finish`]) for the log
    /// of a run of `plane` with `controller`, and writes the header, schemas, channels,
    /// metadata and the scenario `about` as an attachment. Samples are logged every
    /// `spec.every`-th control tick. Every message also goes to `live`.
    pub fn create(
        spec: LogSpec<'_>,
        about: &About<'_>,
        plane: Plane<'_>,
        controller: &'static str,
        live: Option<Box<dyn Sink>>,
    ) -> Result<Self> {
        let subject = Subject::Plane { plane, pil: false };
        Self::open(spec, about, subject, controller, live)
    }

    /// [`Logger::create`] for `skinbot pil`: the log has the `/pil` channel too
    /// ([`Logger::pil`]).
    pub fn create_pil(
        spec: LogSpec<'_>,
        about: &About<'_>,
        plane: Plane<'_>,
        controller: &'static str,
    ) -> Result<Self> {
        let subject = Subject::Plane { plane, pil: true };
        Self::open(spec, about, subject, controller, None)
    }

    /// Opens the log of `subject` (see [`Logger::create`]).
    pub(crate) fn open(
        spec: LogSpec<'_>,
        about: &About<'_>,
        subject: Subject<'_>,
        controller: &'static str,
        live: Option<Box<dyn Sink>>,
    ) -> Result<Self> {
        let file = spec.path.map(Output::create).transpose()?;
        let shown = spec
            .path
            .map_or("the live view".into(), |p| p.display().to_string());
        // on an error the Output is dropped, which removes its temporary file
        Self::start(file, about, subject, controller, spec, live)
            .with_context(|| format!("cannot write {shown}"))
    }

    /// Starts the log of `subject` in `file` (none: the live view alone): the channels, the
    /// records, the writer thread, then the static scene and the robot's description.
    fn start(
        file: Option<(Output, File)>,
        about: &About<'_>,
        subject: Subject<'_>,
        controller: &'static str,
        spec: LogSpec<'_>,
        mut live: Option<Box<dyn Sink>>,
    ) -> Result<Self> {
        let (every, encoding) = (spec.every.max(1), spec.encoding);
        let (out, mut w) = match file {
            Some((out, file)) => {
                let w = write_options()
                    .create(BufWriter::new(file))
                    .io()
                    .context("cannot start the MCAP file")?;
                (Some(out), Some(w))
            }
            None => (None, None),
        };
        let ch = ChannelAdder {
            w: w.as_mut(),
            live: live.as_mut(),
            encoding,
            next_id: 0,
        }
        .channels(subject)?;
        if let Some(w) = w.as_mut() {
            write_records(w, about, subject, controller, spec)?;
        }
        let (tx, rx) = std::sync::mpsc::sync_channel::<Batch>(BATCHES);
        let (back, spare) = std::sync::mpsc::sync_channel::<Batch>(BATCHES + 1);
        let (sink, thread) = match (w, &out) {
            (Some(w), Some(out)) => (Some(tx), Some(spawn_writer(w, out, rx, back)?)),
            _ => (None, None),
        };
        let mut lg = Logger {
            out: Out {
                sink,
                spare,
                thread,
                batch: Batch::new(),
                ch,
                out,
                seq: 0,
                encoding,
                live,
            },
            every,
            scene3d: Scene3d::default(),
            controller: Controller {
                controller: controller.to_string(),
                ..Default::default()
            },
            adhesion: Adhesion::default(),
            walk: match subject {
                Subject::Plane { .. } => None,
                Subject::Walk(m) => Some(WalkScene::new(m, about.name)),
            },
            offset_ns: 0,
            error: None,
        };
        lg.static_scene(subject)?;
        Ok(lg)
    }

    /// What is written once at t = 0: the static scene of `subject` (a walk's and its margin
    /// map, or the plane's) and the robot's description.
    fn static_scene(&mut self, subject: Subject<'_>) -> Result<()> {
        match (subject, self.walk.as_mut()) {
            (Subject::Walk(m), Some(w)) => {
                w.static_scene(&mut self.out, m)?;
                crate::walk_scene::static_margin(&mut self.out, m)?;
            }
            (Subject::Plane { plane, .. }, _) => static_scene(&mut self.out, &plane)?,
            (Subject::Walk(_), None) => {}
        }
        let ch = self.out.ch.robot_description;
        self.out.write(
            ch,
            0,
            &RobotDescription {
                data: URDF.to_string(),
            },
        )
    }

    /// Writes one message (for the modules that extend the logger).
    pub(crate) fn write<M: LogMessage>(&mut self, channel: u16, ns: u64, msg: &M) -> Result<()> {
        self.out.write(channel, ns, msg)
    }

    /// One PIL exchange on `/pil` (a log of [`Logger::create_pil`]; nothing otherwise), at
    /// the logged samples' rate: every `every`-th tick.
    pub fn pil(&mut self, tick: u64, ns: u64, m: &Pil) -> Result<()> {
        match self.out.ch.pil {
            Some(ch) if tick.is_multiple_of(self.every) => self.out.write(ch, ns, m),
            _ => Ok(()),
        }
    }

    /// A message on `/log`.
    pub fn log(&mut self, ns: u64, level: Level, message: &str) -> Result<()> {
        let m = Log {
            timestamp: Some(time(ns)),
            level: level as i32,
            message: message.to_string(),
            name: "skinbot".to_string(),
            file: String::new(),
            line: 0,
        };
        let ch = self.out.ch.log;
        self.out.write(ch, ns, &m)
    }

    /// An event on `/events`: a time range from `start_ns` to `end_ns` with its metadata
    /// (`kind` first), written at `end_ns`.
    pub fn event(&mut self, start_ns: u64, end_ns: u64, metadata: &[(&str, &str)]) -> Result<()> {
        let e = Event {
            start_time: Some(time(start_ns)),
            end_time: Some(time(end_ns)),
            metadata: metadata
                .iter()
                .map(|(k, v)| KeyValuePair {
                    key: k.to_string(),
                    value: v.to_string(),
                })
                .collect(),
        };
        let ch = self.out.ch.events;
        self.out.write(ch, end_ns, &e)
    }

    /// Logs one control sample (every `every`-th tick is written). Errors are kept and
    /// returned by [`Logger::finish`]; after one, nothing more is written.
    pub fn sample(&mut self, s: &Sample<'_>) {
        if self.error.is_some() || !s.tick.is_multiple_of(self.every) {
            return;
        }
        self.sample_logged(s);
    }

    /// Logs a sample already chosen by the decimation; errors are kept as by `sample`.
    pub(crate) fn sample_logged(&mut self, s: &Sample<'_>) {
        if let Some(live) = self.out.live.as_mut() {
            live.pace(s.time_ns + self.offset_ns);
        }
        if let Err(e) = self.sample_inner(s) {
            self.error = Some(e);
        }
    }

    /// Whether logging has stopped on an error (kept for [`Logger::finish`]).
    pub(crate) fn failed(&self) -> bool {
        self.error.is_some()
    }

    /// Keeps the first error of a sample's logging for [`Logger::finish`].
    pub fn keep(&mut self, r: Result<()>) {
        if let (Err(e), None) = (r, &self.error) {
            self.error = Some(e);
        }
    }

    /// Every `every`-th tick is logged.
    pub(crate) fn every(&self) -> u64 {
        self.every
    }

    fn sample_inner(&mut self, s: &Sample<'_>) -> Result<()> {
        let ns = s.time_ns + self.offset_ns;
        let ts = time(ns);
        let o = s.out;
        let (jc, cc, kc) = (
            self.out.ch.joint,
            self.out.ch.cartesian,
            self.out.ch.controller,
        );
        self.out.write(
            jc,
            ns,
            &JointState {
                timestamp: ts,
                q: s.q.into(),
                qd: s.qd.into(),
                tau: o.tau.into(),
            },
        )?;
        self.out.write(
            cc,
            ns,
            &Cartesian {
                timestamp: ts,
                x: o.x.into(),
                xdot: o.xdot.into(),
                x_d: s.reference.pos.into(),
                xdot_d: s.reference.vel.into(),
                e1: o.e1.into(),
                e2: o.e2.into(),
            },
        )?;
        let mut k = std::mem::take(&mut self.controller);
        k.timestamp = ts;
        k.fx = o.fx.into();
        k.barrier = o.barrier.into();
        k.estimate = o.estimate.into();
        k.damping = o.damping.into();
        k.switching = o.switching.into();
        k.f_true = s.f_true.into();
        k.v1 = s.v1() as f32;
        k.barrier_usage = o.e1.abs().component_div(&s.bounds).into();
        k.b = s.bounds.into();
        k.minus_b = (-s.bounds).into();
        k.theta_norm = s.theta_norm as f32;
        k.alpha_virtual = o.alpha.into();
        k.slope_deg = s.slope.to_degrees() as f32;
        let written = self.out.write(kc, ns, &k);
        self.controller = k;
        written?;
        let a = &s.adhesion;
        let mut m = std::mem::take(&mut self.adhesion);
        m.timestamp = ts;
        m.normal_force = a.normal_force as f32;
        m.margin = a.margin as f32;
        m.limit.clear();
        m.limit.push_str(a.limit.name());
        m.detach = a.detach as f32;
        m.slip = a.slip as f32;
        m.tip = a.tip as f32;
        m.twist = a.twist as f32;
        m.shear = a.shear as f32;
        m.force = a.force.into();
        m.moment = a.moment.into();
        let ac = self.out.ch.adhesion;
        let written = self.out.write(ac, ns, &m);
        self.adhesion = m;
        written?;
        match self.walk.as_mut() {
            Some(w) => w.sample(&mut self.out, &mut self.scene3d, s, ns),
            None => self.scene3d.sample(&mut self.out, s, ns),
        }
    }

    /// Finishes the file (summary, indexes) and renames it to its final name (none for a
    /// live view alone). A sample error met earlier is returned here; the partial file is
    /// then removed.
    pub fn finish(mut self) -> Result<Option<PathBuf>> {
        let error = self.error.take();
        self.out.finish(error)
    }
}

/// The MCAP file's options.
fn write_options() -> WriteOptions {
    WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .profile("")
        .library(format!("skinbot {}", env!("CARGO_PKG_VERSION")))
        // 512 KiB chunks: zstd level 1 keeps a 512 KiB window, and a chunk that fits in it
        // is compressed without the slower wrapped-window path (a tenth fewer instructions
        // than 4 MiB chunks, measured; the file is 0.2% larger)
        .chunk_size(Some(512 << 10))
        // level 1: most of a logged run's time is compression (profiled). zstd runs on
        // the writer thread itself (0 workers): more threads only contend for 2 cores, and
        // a fixed count keeps the bytes the same on every machine
        .compression_level(1)
        .compression_threads(0)
}

/// The thread that writes the batches from `rx` with `w` into the file `out`, and hands
/// each emptied one `back`.
fn spawn_writer(
    w: Writer<BufWriter<File>>,
    out: &Output,
    rx: Receiver<Batch>,
    back: SyncSender<Batch>,
) -> Result<JoinHandle<Result<()>>> {
    let shown = out.target().display().to_string();
    std::thread::Builder::new()
        .name("mcap-writer".into())
        .spawn(move || write_batches(w, rx, back).with_context(|| format!("cannot write {shown}")))
        .context("cannot start the log writer thread")
}

/// Adds a log's channels: each to the file (its schema, then the channel) and to the live
/// view under the same id (the live view alone numbers them from 1).
struct ChannelAdder<'a> {
    w: Option<&'a mut Writer<BufWriter<File>>>,
    live: Option<&'a mut Box<dyn Sink>>,
    encoding: Encoding,
    next_id: u16,
}

impl ChannelAdder<'_> {
    /// The channel of messages `M` on `topic`: its id.
    fn add<M: LogMessage>(&mut self, topic: &str) -> Result<u16> {
        let (name, data, encoding) = (M::NAME, M::schema(self.encoding), self.encoding);
        let id = match self.w.as_mut() {
            Some(w) => {
                let sid = w.add_schema(name, encoding.schema_encoding(), &data).io()?;
                w.add_channel(sid, topic, encoding.message_encoding(), &BTreeMap::new())
                    .io()?
            }
            None => {
                self.next_id += 1;
                self.next_id
            }
        };
        if let Some(l) = self.live.as_mut() {
            let schema = Schema {
                name,
                encoding: encoding.schema_encoding(),
                data: &data,
            };
            l.add_channel(id, topic, schema, encoding.message_encoding());
        }
        Ok(id)
    }

    /// The channels of a log of `subject`, added in this order (the file's channel ids).
    fn channels(mut self, subject: Subject<'_>) -> Result<Channels> {
        Ok(Channels {
            joint: self.add::<JointState>(topics::JOINT_STATE)?,
            cartesian: self.add::<Cartesian>(topics::CARTESIAN)?,
            controller: self.add::<Controller>(topics::CONTROLLER)?,
            adhesion: self.add::<Adhesion>(topics::ADHESION)?,
            tf: self.add::<FrameTransforms>(topics::TF)?,
            scene_static: self.add::<SceneUpdate>(topics::SCENE_STATIC)?,
            scene: self.add::<SceneUpdate>(topics::SCENE)?,
            scene_path: self.add::<SceneUpdate>(topics::SCENE_PATH)?,
            joint_states: self.add::<JointStates>(topics::JOINT_STATES)?,
            robot_description: self.add::<RobotDescription>(topics::ROBOT_DESCRIPTION)?,
            events: self.add::<Event>(topics::EVENTS)?,
            log: self.add::<Log>(topics::LOG)?,
            pil: match subject {
                Subject::Plane { pil: true, .. } => Some(self.add::<Pil>(topics::PIL)?),
                _ => None,
            },
            gait: match subject {
                Subject::Plane { .. } => None,
                Subject::Walk(_) => Some((
                    self.add::<Gait>(topics::GAIT)?,
                    self.add::<PhaseEnd>(topics::GAIT_PHASE)?,
                )),
            },
            coverage: match subject {
                Subject::Walk(m) if m.inspection.is_some() => Some((
                    self.add::<SceneUpdate>(topics::SCENE_COVERAGE)?,
                    self.add::<Grid>(topics::INSPECTION_COVERAGE)?,
                )),
                _ => None,
            },
            margin: match subject {
                Subject::Plane { .. } => None,
                Subject::Walk(_) => Some(self.add::<StaticMargin>(topics::GAIT_MARGIN)?),
            },
        })
    }
}
