//! The MCAP log of a run, in protobuf (the default) or JSON, both of which Foxglove opens as
//! they are. Channels and fields are documented in `docs/log.md`.
//!
//! The file is written under a temporary name and renamed when `Logger::finish` succeeded;
//! every time in it is simulation time in integer nanoseconds, so the same scenario gives
//! the same bytes. Four files: [`messages`] (skinbot's own messages), [`encoding`] (the two
//! encodings and the schemas), `writer` (the [`Logger`] and its writer thread), `scene` (the
//! 3D scene).

pub mod encoding;
mod file;
pub mod messages;
mod scene;
mod walk;
mod walk_scene;
mod wire;
mod writer;

pub use encoding::Encoding;
pub use messages::Level;
pub use writer::{LogSpec, Logger};

pub use crate::topics::TOPICS;

/// The robot as a URDF, for Foxglove's URDF layer (attached to every log and sent on
/// `/robot_description`).
pub const URDF: &str = include_str!("../../assets/skinbot.urdf");

/// Rate of `/tf` and `/joint_states` at most, Hz: the 3D view needs no more (the plots use
/// the full log rate).
pub(super) const TF_RATE_HZ: u64 = 50;
/// Rate of the `/scene` updates (the arm, the path since the last `/scene/path`), Hz.
pub(super) const SCENE_RATE_HZ: u64 = 10;
/// Rate of `/scene/path` (the whole travelled path), Hz.
pub(super) const PATH_RATE_HZ: u64 = 1;
/// Spacing of the points of the travelled path, ns (50 Hz).
pub(super) const PATH_SPACING_NS: u64 = 20_000_000;
/// Most points of the whole travelled path: beyond, every other point is dropped (the
/// spacing doubles), so a long run's `/scene/path` messages stay bounded.
pub(super) const MAX_PATH_POINTS: usize = 1000;
