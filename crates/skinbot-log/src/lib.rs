//! The MCAP log of a skinbot run or walk, in protobuf (the default) or JSON, both of which
//! Foxglove opens as they are: every channel, field and unit is in `docs/log.md`.
//!
//! - Writing: a [`Logger`] opened on a run's scenario takes every control sample; the file
//!   goes through skinbot-files (a temporary renamed when [`Logger::finish`] succeeds), and
//!   every message can go to a live view too ([`Sink`], which skinbot-live implements).
//!   Every time in a log is simulation time in integer nanoseconds, so the same scenario
//!   gives the same bytes.
//! - Reading: [`reader`] streams a log once, in bounded memory, and yields its samples as
//!   typed values, from either encoding; [`channels`] reads every channel, each message as
//!   a JSON value that is the same from either encoding.
//! - Running: [`record`] runs a scenario (or walks a mission) with its log.
//!
//! The paper's run with its log, in a dozen lines:
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # std::env::set_current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))?;
//! # let tmp = tempfile::tempdir()?;
//! # let log_path = tmp.path().join("paper.mcap");
//! use std::path::Path;
//! use skinbot_log::{record, Encoding, LogSpec};
//! use skinbot_scenario::Scenario;
//!
//! let scenario = Scenario::load(Path::new("scenarios/paper.toml"))?;
//! let spec = LogSpec { path: Some(&log_path), every: 1, encoding: Encoding::Protobuf };
//! let (result, summary, log) =
//!     record::run(&scenario, scenario.kind(), Some(spec), None, |_sample| true)?;
//! assert!(result.completed && log.is_some());
//! println!("{}", summary.one_line()); // completed blf-fuzzy: ok after 20000 steps; ...
//! # assert_eq!(result.steps, 20_000);
//! # Ok(())
//! # }
//! ```
//!
//! The modules form a DAG: `topics`, `messages` ← `wire`, `encoding` ← `out` ← `scene` ←
//! `walk_scene` ← `writer` ← `walk` ← `record`; `reader` ← `channels` beside them. This crate depends on
//! skinbot-core, -sim and -scenario (what a log holds), and skinbot-files (how it is
//! written); it writes nothing to stdout or stderr.

#![deny(missing_docs)]

pub mod channels;
pub mod coverage_scene;
pub mod encoding;
mod error;
mod file;
mod logged_coverage;
pub mod messages;
mod out;
pub mod reader;
pub mod record;
mod scene;
mod sink;
mod spec;
pub mod topics;
mod walk;
mod walk_scene;
mod wire;
mod writer;

pub use encoding::Encoding;
pub use error::{Error, Result};
pub use messages::Level;
pub use sink::{Schema, Sink};
pub use spec::{decimation, default_every, LogSpec, INSPECTION_LOG_HZ};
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
