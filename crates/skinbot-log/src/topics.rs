//! The log's topic names, shared by the logger that writes them and `plot` that reads them
//! (and documented in `docs/log.md`).

/// Joint state q, q̇, τ (`skinbot.JointState`).
pub const JOINT_STATE: &str = "/robot/joint_state";
/// Cartesian x, ẋ, x_d, ẋ_d, e1, e2 (`skinbot.Cartesian`).
pub const CARTESIAN: &str = "/robot/cartesian";
/// The controller's terms (`skinbot.Controller`).
pub const CONTROLLER: &str = "/controller";
/// The holder's adhesion: wrench and margins (`skinbot.Adhesion`).
pub const ADHESION: &str = "/adhesion";
/// Frames for the 3D view (`foxglove.FrameTransforms`).
pub const TF: &str = "/tf";
/// What does not move, once at t = 0: the surface, the desired path, the barrier
/// (`foxglove.SceneUpdate`).
pub const SCENE_STATIC: &str = "/scene/static";
/// What moves, at 10 Hz: the arm and the travelled path since the last `/scene/path`
/// (`foxglove.SceneUpdate`).
pub const SCENE: &str = "/scene";
/// The whole travelled path so far, at 1 Hz (`foxglove.SceneUpdate`).
pub const SCENE_PATH: &str = "/scene/path";
/// The URDF's joint positions, in its units (`foxglove.JointStates`).
pub const JOINT_STATES: &str = "/joint_states";
/// The robot's URDF, once at t = 0 (`skinbot.RobotDescription`).
pub const ROBOT_DESCRIPTION: &str = "/robot_description";
/// The run and its faults as time ranges (`foxglove.Event`).
pub const EVENTS: &str = "/events";
/// Log messages (`foxglove.Log`).
pub const LOG: &str = "/log";

/// One exchange of processor in the loop at every logged sample (`skinbot.Pil`; `skinbot pil`
/// only).
pub const PIL: &str = "/pil";

/// A walk's state at every logged sample (`skinbot.Gait`; missions only).
pub const GAIT: &str = "/gait";
/// A walk's phases, one message at each phase's end (`skinbot.PhaseEnd`; missions only).
pub const GAIT_PHASE: &str = "/gait/phase";
/// A walk's static margin map, once at t = 0 (`skinbot.StaticMargin`; missions only): what
/// its margin figure is drawn from.
pub const GAIT_MARGIN: &str = "/gait/margin";

/// An inspection's target skin as a mesh coloured by coverage, the tiles that changed at
/// each phase's end (`foxglove.SceneUpdate`; inspections only).
pub const SCENE_COVERAGE: &str = "/scene/coverage";
/// An inspection's every target cell at its end: colour, passes, kind, overlap
/// (`foxglove.Grid`; inspections only).
pub const INSPECTION_COVERAGE: &str = "/inspection/coverage";

/// Every topic of a run's log, in channel order (a mission's log adds [`GAIT`] and
/// [`GAIT_PHASE`]).
pub const TOPICS: [&str; 12] = [
    JOINT_STATE,
    CARTESIAN,
    CONTROLLER,
    ADHESION,
    TF,
    SCENE_STATIC,
    SCENE,
    SCENE_PATH,
    JOINT_STATES,
    ROBOT_DESCRIPTION,
    EVENTS,
    LOG,
];
