//! The [`Logger`]: its channels, the messages of a sample, and the hand-over of batches to the
//! writer thread (`file`) and to the live view.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::Context;
use foxglove::messages::{Event, FrameTransforms, JointStates, KeyValuePair, Log, SceneUpdate};
use mcap::WriteOptions;
use skinbot_scenario::Mission;
use skinbot_scenario::Scenario;
use skinbot_sim::Sample;

use super::encoding::{Encoding, LogMessage};
use super::file::{write_batches, write_records, Batch, BATCHES, BATCH_BYTES};
use super::messages::*;
use super::scene::Scene3d;
use super::walk::WalkScene;
use super::*;
use crate::live::Live;
use crate::topics;
use skinbot_files::Output;

/// Where and how a run is logged.
#[derive(Clone, Copy, Debug)]
pub struct LogSpec<'a> {
    /// The MCAP file to write; none for a live view alone (`run --live --no-log`).
    pub path: Option<&'a Path>,
    /// Every `every`-th control tick is logged.
    pub every: u64,
    /// The message encoding.
    pub encoding: Encoding,
}

pub(super) struct Channels {
    pub(super) joint: u16,
    pub(super) cartesian: u16,
    pub(super) controller: u16,
    pub(super) adhesion: u16,
    pub(super) tf: u16,
    pub(super) scene_static: u16,
    pub(super) scene: u16,
    pub(super) scene_path: u16,
    pub(super) joint_states: u16,
    pub(super) robot_description: u16,
    pub(super) events: u16,
    pub(super) log: u16,
    /// `/gait` and `/gait/phase`, for a walk.
    pub(super) gait: Option<(u16, u16)>,
}

/// What a log holds: a run on the plane, or a walk on a fuselage.
#[derive(Clone, Copy)]
pub(super) enum Subject<'a> {
    Plane,
    Walk(&'a Mission),
}

/// Writes one run's MCAP log.
pub struct Logger {
    /// The MCAP writer runs on its own thread (compression is most of a logged run's time,
    /// profiled); messages reach it in order, in batches.
    sink: Option<std::sync::mpsc::SyncSender<Batch>>,
    /// Emptied batches coming back from the writer thread, to be filled again (no
    /// reallocation, no fresh pages in the loop).
    spare: std::sync::mpsc::Receiver<Batch>,
    thread: Option<std::thread::JoinHandle<anyhow::Result<()>>>,
    batch: Batch,
    pub(super) ch: Channels,
    /// The file being written (a temporary file until `finish` commits it).
    out: Option<Output>,
    seq: u32,
    every: u64,
    /// The 3D view's state: rates and the travelled path.
    pub(super) scene3d: Scene3d,
    /// The `/controller` message, reused (its name is set once).
    controller: Controller,
    /// The `/adhesion` message, reused (its limit's string is not reallocated).
    adhesion: Adhesion,
    /// A walk's 3D view and the mission time of the current phase's start (0 on the plane).
    pub(super) walk: Option<WalkScene>,
    pub(super) offset_ns: u64,
    encoding: Encoding,
    /// The live view the same messages go to (`run --live`).
    live: Option<Live>,
    error: Option<anyhow::Error>,
}

impl Logger {
    /// Opens `spec.path` (as a temporary file beside it until [`Logger::finish`]) and writes
    /// the header, schemas, channels, metadata and the scenario as an attachment. Samples are
    /// logged every `spec.every`-th control tick. Every message also goes to `live`.
    pub fn create(
        spec: LogSpec<'_>,
        scenario: &Scenario,
        controller: &'static str,
        live: Option<Live>,
    ) -> anyhow::Result<Self> {
        Self::open(spec, scenario, Subject::Plane, controller, live)
    }

    /// Opens the log of `subject` (see [`Logger::create`]).
    pub(super) fn open(
        spec: LogSpec<'_>,
        scenario: &Scenario,
        subject: Subject<'_>,
        controller: &'static str,
        live: Option<Live>,
    ) -> anyhow::Result<Self> {
        let file = spec.path.map(Output::create).transpose()?;
        let shown = spec
            .path
            .map_or("the live view".into(), |p| p.display().to_string());
        // on an error the Output is dropped, which removes its temporary file
        Self::start(file, scenario, subject, controller, spec, live)
            .with_context(|| format!("cannot write {shown}"))
    }

    fn start(
        file: Option<(Output, File)>,
        scenario: &Scenario,
        subject: Subject<'_>,
        controller: &'static str,
        spec: LogSpec<'_>,
        mut live: Option<Live>,
    ) -> anyhow::Result<Self> {
        let (every, encoding) = (spec.every.max(1), spec.encoding);
        let opts = WriteOptions::new()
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
            .compression_threads(0);
        let (out, mut w) = match file {
            Some((out, file)) => {
                let w = opts
                    .create(BufWriter::new(file))
                    .context("cannot start the MCAP file")?;
                (Some(out), Some(w))
            }
            None => (None, None),
        };
        // each channel in the file (its id) and in the live view (under the same id)
        let mut next_id = 0;
        let mut channel = |topic: &str, name: &str, data: Cow<'static, [u8]>| {
            let id = match w.as_mut() {
                Some(w) => {
                    let sid = w.add_schema(name, encoding.schema_encoding(), &data)?;
                    w.add_channel(sid, topic, encoding.message_encoding(), &BTreeMap::new())?
                }
                None => {
                    next_id += 1;
                    next_id
                }
            };
            if let Some(l) = live.as_mut() {
                let schema = crate::live::Schema {
                    name,
                    encoding: encoding.schema_encoding(),
                    data: &data,
                };
                l.add_channel(id, topic, schema, encoding.message_encoding())?;
            }
            anyhow::Ok(id)
        };
        macro_rules! ch {
            ($m:ty, $topic:expr) => {
                channel($topic, <$m>::NAME, <$m>::schema(encoding))?
            };
        }
        let ch = Channels {
            joint: ch!(JointState, topics::JOINT_STATE),
            cartesian: ch!(Cartesian, topics::CARTESIAN),
            controller: ch!(Controller, topics::CONTROLLER),
            adhesion: ch!(Adhesion, topics::ADHESION),
            tf: ch!(FrameTransforms, topics::TF),
            scene_static: ch!(SceneUpdate, topics::SCENE_STATIC),
            scene: ch!(SceneUpdate, topics::SCENE),
            scene_path: ch!(SceneUpdate, topics::SCENE_PATH),
            joint_states: ch!(JointStates, topics::JOINT_STATES),
            robot_description: ch!(RobotDescription, topics::ROBOT_DESCRIPTION),
            events: ch!(Event, topics::EVENTS),
            log: ch!(Log, topics::LOG),
            gait: match subject {
                Subject::Plane => None,
                Subject::Walk(_) => {
                    Some((ch!(Gait, topics::GAIT), ch!(PhaseEnd, topics::GAIT_PHASE)))
                }
            },
        };
        if let Some(w) = w.as_mut() {
            write_records(w, scenario, subject, controller, spec)?;
        }
        let (tx, rx) = std::sync::mpsc::sync_channel::<Batch>(BATCHES);
        let (back, spare) = std::sync::mpsc::sync_channel::<Batch>(BATCHES + 1);
        let (sink, thread) = match (w, &out) {
            (Some(w), Some(out)) => {
                let shown = out.target().display().to_string();
                let thread = std::thread::Builder::new()
                    .name("mcap-writer".into())
                    .spawn(move || {
                        write_batches(w, rx, back).with_context(|| format!("cannot write {shown}"))
                    })
                    .context("cannot start the log writer thread")?;
                (Some(tx), Some(thread))
            }
            _ => (None, None),
        };
        let mut lg = Logger {
            sink,
            spare,
            thread,
            batch: Batch::new(),
            ch,
            out,
            seq: 0,
            every,
            scene3d: Scene3d::default(),
            controller: Controller {
                controller: controller.to_string(),
                ..Default::default()
            },
            adhesion: Adhesion::default(),
            walk: match subject {
                Subject::Plane => None,
                Subject::Walk(m) => Some(WalkScene::new(m, scenario.name())),
            },
            offset_ns: 0,
            encoding,
            live,
            error: None,
        };
        match subject {
            Subject::Plane => lg.static_scene(scenario)?,
            Subject::Walk(m) => lg.walk_static_scene(m)?,
        }
        let ch = lg.ch.robot_description;
        lg.write(
            ch,
            0,
            &RobotDescription {
                data: URDF.to_string(),
            },
        )?;
        Ok(lg)
    }

    pub(super) fn write<M: LogMessage>(
        &mut self,
        channel: u16,
        ns: u64,
        msg: &M,
    ) -> anyhow::Result<()> {
        let start = self.batch.data.len();
        msg.encode_to(self.encoding, &mut self.batch.data)?;
        if let Some(live) = &self.live {
            live.publish(
                channel,
                ns,
                self.batch.data.get(start..).unwrap_or_default(),
            );
        }
        self.seq += 1;
        self.batch.push(channel, self.seq, ns);
        if self.batch.data.len() >= BATCH_BYTES {
            self.send()?;
        }
        Ok(())
    }

    fn send(&mut self) -> anyhow::Result<()> {
        if self.out.is_none() {
            // a live view alone: the messages went out as they were encoded
            self.batch.headers.clear();
            self.batch.data.clear();
            return Ok(());
        }
        let next = self.spare.try_recv().unwrap_or_else(|_| Batch::new());
        let batch = std::mem::replace(&mut self.batch, next);
        match &self.sink {
            Some(tx) if tx.send(batch).is_ok() => Ok(()),
            // the writer thread stopped: its error comes out of `finish`
            _ => Err(anyhow::anyhow!("the log writer stopped")),
        }
    }

    /// A message on `/log`.
    pub fn log(&mut self, ns: u64, level: Level, message: &str) -> anyhow::Result<()> {
        let m = Log {
            timestamp: Some(time(ns)),
            level: level as i32,
            message: message.to_string(),
            name: "skinbot".to_string(),
            file: String::new(),
            line: 0,
        };
        let ch = self.ch.log;
        self.write(ch, ns, &m)
    }

    /// An event on `/events`: a time range from `start_ns` to `end_ns` with its metadata
    /// (`kind` first), written at `end_ns`.
    pub fn event(
        &mut self,
        start_ns: u64,
        end_ns: u64,
        metadata: &[(&str, &str)],
    ) -> anyhow::Result<()> {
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
        let ch = self.ch.events;
        self.write(ch, end_ns, &e)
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
    pub(super) fn sample_logged(&mut self, s: &Sample<'_>) {
        if let Some(live) = self.live.as_mut() {
            live.pace(s.time_ns + self.offset_ns);
        }
        if let Err(e) = self.sample_inner(s) {
            self.error = Some(e);
        }
    }

    /// Whether logging has stopped on an error (kept for [`Logger::finish`]).
    pub(super) fn failed(&self) -> bool {
        self.error.is_some()
    }

    /// Keeps the first error of a sample's logging for [`Logger::finish`].
    pub(super) fn keep(&mut self, r: anyhow::Result<()>) {
        if let (Err(e), None) = (r, &self.error) {
            self.error = Some(e);
        }
    }

    /// Every `every`-th tick is logged.
    pub(super) fn every(&self) -> u64 {
        self.every
    }

    fn sample_inner(&mut self, s: &Sample<'_>) -> anyhow::Result<()> {
        let ns = s.time_ns + self.offset_ns;
        let ts = time(ns);
        let o = s.out;
        let (jc, cc, kc) = (self.ch.joint, self.ch.cartesian, self.ch.controller);
        self.write(
            jc,
            ns,
            &JointState {
                timestamp: ts,
                q: s.q.into(),
                qd: s.qd.into(),
                tau: o.tau.into(),
            },
        )?;
        self.write(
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
        k.phi = o.phi.into();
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
        let written = self.write(kc, ns, &k);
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
        let ac = self.ch.adhesion;
        let written = self.write(ac, ns, &m);
        self.adhesion = m;
        written?;
        if self.walk.is_some() {
            self.walk_scene_sample(s, ns)
        } else {
            self.scene_sample(s, ns)
        }
    }

    /// Finishes the file (summary, indexes) and renames it to its final name (none for a
    /// live view alone). A sample error met earlier is returned here; the partial file is
    /// then removed.
    pub fn finish(mut self) -> anyhow::Result<Option<PathBuf>> {
        let sent = match self.error.take() {
            Some(e) => Err(e),
            None => self.send(),
        };
        if let Some(live) = self.live.take() {
            live.stop();
        }
        if self.out.is_none() && self.thread.is_none() {
            return sent.map(|()| None);
        }
        drop(self.sink.take()); // closes the channel: the writer thread finishes the file
        let written = match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(anyhow::anyhow!("the log writer thread panicked")),
            None => Err(anyhow::anyhow!("the log writer was not running")),
        };
        // the writer's own error explains a failed send better than the send does
        let out = self.out.take();
        match (written.and(sent), out) {
            (Ok(()), Some(out)) => Ok(Some(out.commit()?)),
            (Ok(()), None) => Err(anyhow::anyhow!("the log was already finished")),
            // dropping the Output removes the temporary file
            (Err(e), _) => Err(e),
        }
    }
}

impl Drop for Logger {
    /// A logger dropped without [`Logger::finish`] (an error on the way) stops its writer,
    /// then its [`Output`] removes the temporary file: no half-written log is left behind.
    fn drop(&mut self) {
        if let Some(t) = self.thread.take() {
            drop(self.sink.take());
            let _ = t.join();
        }
        drop(self.out.take());
    }
}
