//! The log's topic names, shared by the logger that writes them and `plot` that reads them
//! (and documented in `docs/log.md`).

/// Joint state q, q̇, τ (`skinbot.JointState`).
pub const JOINT_STATE: &str = "/robot/joint_state";
/// Cartesian x, ẋ, x_d, ẋ_d, e1, e2 (`skinbot.Cartesian`).
pub const CARTESIAN: &str = "/robot/cartesian";
/// The controller's terms (`skinbot.Controller`).
pub const CONTROLLER: &str = "/controller";
/// Frames for the 3D view (`foxglove.FrameTransforms`).
pub const TF: &str = "/tf";
/// The scene for the 3D view (`foxglove.SceneUpdate`).
pub const SCENE: &str = "/scene";
/// Log messages (`foxglove.Log`).
pub const LOG: &str = "/log";

/// Every topic, in channel order.
pub const TOPICS: [&str; 6] = [JOINT_STATE, CARTESIAN, CONTROLLER, TF, SCENE, LOG];
