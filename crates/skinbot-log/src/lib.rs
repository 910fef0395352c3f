//! The MCAP log of a skinbot run or walk: the format, in protobuf (the default) or JSON, both
//! of which Foxglove opens as they are. Every channel, field and unit is in `docs/log.md`.
//!
//! - Writing: a [`Logger`] opened for a run on the [`Plane`] or a planned
//!   [`Mission`](skinbot_sim::Mission), and told [`About`] its scenario, takes every control
//!   sample (the simulator's [`Sample`](skinbot_sim::Sample)); the file goes through
//!   skinbot-files (a temporary renamed when [`Logger::finish`] succeeds), and every message
//!   can go to a live view too ([`Sink`], which skinbot-live implements). Every time in a log
//!   is simulation time in integer nanoseconds, so the same run gives the same bytes. What a
//!   walk's figures need (its static margin map) is logged with it.
//! - Reading: [`reader`] streams a log once, in bounded memory, and yields its samples, a
//!   walk's phases, its margin map and an inspection's coverage as typed values, from either
//!   encoding; [`channels`] reads every channel, each message as a JSON value that is the
//!   same from either encoding.
//!
//! Running a scenario with its log is skinbot-run's. The modules form a DAG: `topics`,
//! `messages` ← `wire` ← `encoding` ← `out` ← `scene` ← `coverage_scene`, `walk_scene` ←
//! `writer` ← `walk`; `file` writes the records besides messages; `stream` ← `reader` ←
//! `channels` read; `coverage_colour` is the coverage's colour scale, `spec` what a log is
//! asked to hold, `sink` the live view's side. This crate depends on skinbot-core and -sim
//! (what a log holds) and skinbot-files (how it is written, and the errors); it writes nothing
//! to stdout or stderr.

#![deny(missing_docs)]

pub mod channels;
pub mod coverage_colour;
mod coverage_scene;
pub mod encoding;
mod error;
mod file;
mod logged_coverage;
pub mod messages;
mod out;
pub mod reader;
mod scene;
mod sink;
mod spec;
mod stream;
pub mod topics;
mod walk;
mod walk_scene;
mod wire;
mod writer;

pub use encoding::Encoding;
pub use error::{Error, Result};
pub use messages::Level;
pub use sink::{Schema, Sink};
pub use spec::{About, LogSpec, Plane};
pub use topics::TOPICS;
pub use writer::Logger;

/// Most samples one log may hold: about 0.6 GB on disk at the measured ~300 B per sample
/// after zstd (0.7 GB with JSON). A longer run needs a lower log rate or no log.
pub const MAX_LOG_SAMPLES: u64 = 2_000_000;

/// Bytes per logged sample of a run on the plane, on disk, measured on the paper's protobuf
/// log (5.94 MB for 20 000 samples; its JSON log is 7.0 MB).
pub const PLANE_BYTES_PER_SAMPLE: u64 = 300;

/// Bytes per logged sample of a walk on disk, measured on the shipped walk's log (66.8 MB
/// for 170 000 samples: the plane's channels, `/gait` and the world scene).
pub const WALK_BYTES_PER_SAMPLE: u64 = 393;

/// Bytes per logged sample of an inspection at its default rate (20 Hz), measured on the
/// shipped barrel's log (106.2 MB for 148 200 samples: the scenes and the coverage mesh keep
/// their own rates, so a sample carries more of them).
pub const INSPECTION_BYTES_PER_SAMPLE: u64 = 717;

/// The robot as a URDF, for Foxglove's URDF layer (attached to every log and sent on
/// `/robot_description`).
pub const URDF: &str = include_str!("../assets/skinbot.urdf");

/// Rate of `/tf` and `/joint_states` at most, Hz: the 3D view needs no more (the plots use
/// the full log rate).
pub(crate) const TF_RATE_HZ: u64 = 50;
/// Rate of the `/scene` updates (the arm, the path since the last `/scene/path`), Hz.
pub(crate) const SCENE_RATE_HZ: u64 = 10;
/// Rate of `/scene/path` (the whole travelled path), Hz.
pub(crate) const PATH_RATE_HZ: u64 = 1;
/// Spacing of the points of the travelled path, ns (50 Hz).
pub(crate) const PATH_SPACING_NS: u64 = 20_000_000;
/// Most points of the whole travelled path: beyond, every other point is dropped (the
/// spacing doubles), so a long run's `/scene/path` messages stay bounded.
pub(crate) const MAX_PATH_POINTS: usize = 1000;
