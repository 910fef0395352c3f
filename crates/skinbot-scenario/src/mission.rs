//! `[mission]` to a walk to plan: every value through the type it builds. Reading plans
//! nothing: skinbot-run plans the footholds (and checks every one reachable) in `check` and
//! before a walk, naming the waypoint in its errors ([`ScenarioError::Mission`]).

use skinbot_core::{
    BlfGains, Fuselage, FuzzyBasis, Guards, RobotParams, SkinPoint, SmcGains, SuctionCups,
};

use crate::error::{At, ScenarioError};
use crate::inspection::RawInspection;
use crate::raw::{RawFrame, RawMission};
use skinbot_sim::gait::{check_path, phase_timing, FrameSpec, StepSpec, Walk};
use skinbot_sim::inspection::Inspection;
use skinbot_sim::plant::{Disturbance, Friction};

/// A mission as the file gives it, validated and not planned: the walk's parameters, the
/// drawn path or the inspection whose route the planner lays, the step.
#[derive(Clone, Debug)]
pub struct MissionSpec {
    /// Everything the phases share.
    pub walk: Walk,
    /// The drawn path (`mission.path`); empty for an inspection.
    pub path: Vec<SkinPoint<f64>>,
    /// The step asked for, m.
    pub step: f64,
    /// The inspection (`[inspection]`), validated.
    pub inspection: Option<Inspection>,
    /// The file as errors name it (with its `--set` overrides).
    pub file: String,
}

/// A frame of `[mission.inner]` or `[mission.outer]` (`table`): its mass and geometry by the
/// robot's rule book, with the robot's k and g and both frames' cups.
fn frame(
    f: &RawFrame,
    robot: &RobotParams<f64>,
    cups: SuctionCups<f64>,
    table: &str,
    at: &At<'_>,
) -> Result<FrameSpec, ScenarioError> {
    // the robot's rule book for the frame's own mass and geometry (its key is m, not m1)
    RobotParams::try_new(f.m, f.r1, f.length, robot.k(), robot.g(), 0.0)
        .map_err(|mut e| {
            if e.param == "m1" {
                e.param = "m";
            }
            e
        })
        .map_err(at.in_table(table))?;
    Ok(FrameSpec {
        m: f.m,
        r1: f.r1,
        length: f.length,
        cups,
    })
}

/// What a mission takes from the rest of the scenario.
pub(crate) struct Shared<'a> {
    /// `[robot]`: k and g.
    pub robot: &'a RobotParams<f64>,
    /// `[guards]`: the pitch guard.
    pub guards: &'a Guards<f64>,
    /// `[controller.blf]`.
    pub gains: BlfGains<f64>,
    /// `[controller.blf]`.
    pub fuzzy: FuzzyBasis<f64, 7>,
    /// `[controller.smc]`.
    pub smc: SmcGains<f64>,
    /// `[friction]`.
    pub friction: Friction,
    /// `[disturbance]`.
    pub disturbance: Disturbance,
    /// `[simulation] control_rate_hz`.
    pub rate_hz: u32,
    /// `[simulation] substeps`.
    pub substeps: u32,
    /// `[adhesion]`, both frames'.
    pub cups: SuctionCups<f64>,
    /// `[adhesion] stop_on_loss`.
    pub stop_on_adhesion_loss: bool,
}

/// The mission of `raw` with what it shares with the rest of the scenario.
pub(crate) fn mission(
    raw: &RawMission,
    inspection: Option<&RawInspection>,
    shared: Shared<'_>,
    at: &At<'_>,
) -> Result<MissionSpec, ScenarioError> {
    let fuselage = Fuselage::try_new(raw.radius).map_err(at.in_table("mission"))?;
    let step = StepSpec::try_new(
        (raw.stroke.0[0], raw.stroke.0[1]),
        raw.clearance,
        raw.step_durations.0,
        raw.settle_s,
        raw.tolerance,
    )
    .map_err(at.in_table("mission"))?;
    let path = drawn_path(raw, inspection.is_some(), at)?;
    let cups = shared.cups;
    let walk = walk(raw, fuselage, &step, shared, at)?;
    timed(&walk, at)?;
    let step = raw
        .step
        .unwrap_or_else(|| skinbot_sim::gait::max_step(&walk));
    let inspection = inspection
        .map(|raw_insp| crate::inspection::inspection(raw_insp, &walk, &cups, at))
        .transpose()?;
    Ok(MissionSpec {
        walk,
        path,
        step,
        inspection,
        file: at.file.to_string(),
    })
}

/// A mission's refusal that is not a single value's: `field` (after `mission.`) and why.
fn refused(at: &At<'_>, field: &str, message: String) -> ScenarioError {
    ScenarioError::Mission {
        file: at.file.to_string(),
        field: format!("mission.{field}"),
        message,
    }
}

/// The drawn path (`mission.path`, φ in degrees to radians): at least two points, or none
/// with an `[inspection]`, which plans its own.
fn drawn_path(
    raw: &RawMission,
    inspected: bool,
    at: &At<'_>,
) -> Result<Vec<SkinPoint<f64>>, ScenarioError> {
    if inspected {
        if !raw.path.is_empty() {
            return Err(refused(
                at,
                "path",
                format!(
                    "{} point(s): an [inspection] plans the path itself; leave mission.path out",
                    raw.path.len()
                ),
            ));
        }
        return Ok(Vec::new());
    }
    let path: Vec<SkinPoint<f64>> = raw
        .path
        .iter()
        .map(|p| SkinPoint {
            s: p.0[0],
            phi: p.0[1].to_radians(),
        })
        .collect();
    check_path(&path).map_err(at.in_table("mission"))?;
    Ok(path)
}

/// The walk of `raw`: its fuselage and step, its frames, and what it shares with the
/// scenario.
fn walk(
    raw: &RawMission,
    fuselage: Fuselage<f64>,
    step: &StepSpec,
    shared: Shared<'_>,
    at: &At<'_>,
) -> Result<Walk, ScenarioError> {
    let Shared {
        robot,
        guards,
        gains,
        fuzzy,
        smc,
        friction,
        disturbance,
        rate_hz,
        substeps,
        cups,
        stop_on_adhesion_loss,
    } = shared;
    Ok(Walk {
        fuselage,
        inner: frame(&raw.inner, robot, cups, "mission.inner", at)?,
        outer: frame(&raw.outer, robot, cups, "mission.outer", at)?,
        k: robot.k(),
        g: robot.g(),
        stroke: step.stroke(),
        pitch_max: guards.pitch_max(),
        gains,
        fuzzy,
        smc,
        friction,
        disturbance,
        rate_hz,
        substeps,
        clearance: step.clearance(),
        durations: step.durations(),
        settle_s: step.settle_s(),
        tolerance: step.tolerance(),
        stop_on_adhesion_loss,
        stop_on_skin_contact: raw.stop_on_skin_contact,
    })
}

/// A phase of the walk is a whole number of control periods, and the walk at most 1e9 RK4
/// steps ([`phase_timing`]'s rule), said of the durations and `settle_s` together.
fn timed(walk: &Walk, at: &At<'_>) -> Result<(), ScenarioError> {
    phase_timing(walk).map(|_| ()).map_err(|e| {
        refused(
            at,
            "step_durations",
            format!(
                "{:?} and settle_s = {}: a phase ({} s) must be a whole number of control periods ({} Hz): {e}",
                walk.durations,
                walk.settle_s,
                walk.durations.iter().sum::<f64>() + walk.settle_s,
                walk.rate_hz
            ),
        )
    })
}
