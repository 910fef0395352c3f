//! The MCAP log of a run: JSON messages (schema encoding `jsonschema`) that Foxglove opens
//! as they are. Channels and fields are documented in `docs/log.md`.
//!
//! The file is written under `<name>.partial` and renamed when `Writer::finish` succeeded;
//! every time in it is simulation time in integer nanoseconds, so the same scenario gives
//! the same bytes. Three files: [`messages`] (what serde writes), `writer` (the
//! [`Logger`] and its writer thread), `scene` (the 3D scene).

mod messages;
mod scene;
mod writer;

pub use messages::Level;
pub use writer::Logger;

/// Foxglove's JSON schemas, unchanged (MIT, see `schemas/foxglove/LICENSE`).
pub(super) const FRAME_TRANSFORMS: &str =
    include_str!("../../schemas/foxglove/FrameTransforms.json");
pub(super) const SCENE_UPDATE: &str = include_str!("../../schemas/foxglove/SceneUpdate.json");
pub(super) const LOG: &str = include_str!("../../schemas/foxglove/Log.json");
/// skinbot's own plot schemas.
pub(super) const JOINT_STATE: &str = include_str!("../../schemas/skinbot.JointState.json");
pub(super) const CARTESIAN: &str = include_str!("../../schemas/skinbot.Cartesian.json");
pub(super) const CONTROLLER: &str = include_str!("../../schemas/skinbot.Controller.json");

pub use crate::topics::TOPICS;

/// Rate of `/tf` at most, Hz: the 3D view needs no more (the plots use the full log rate).
pub(super) const TF_RATE_HZ: u64 = 50;
/// Rate of the `/scene` updates (a new segment of the travelled path, the arm length), Hz.
pub(super) const SCENE_RATE_HZ: u64 = 10;
/// Spacing of the points of the travelled path, ns (50 Hz).
pub(super) const PATH_SPACING_NS: u64 = 20_000_000;
