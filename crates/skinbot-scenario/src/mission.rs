//! `[mission]` to a walk to plan: every value through the type it builds. Reading plans
//! nothing: skinbot-run plans the footholds (and checks every one reachable) in `check` and
//! before a walk, naming the waypoint in its errors ([`ScenarioError::Mission`]).

use skinbot_core::{
    BlfGains, Fuselage, FuzzyBasis, Guards, Period, RobotParams, SkinPoint, SmcGains, SuctionCups,
};

use crate::error::{At, ScenarioError};
use crate::inspection::RawInspection;
use crate::raw::{RawFrame, RawMission};
use skinbot_sim::gait::{FrameSpec, Walk};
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
    let bad = |field: &str, message: String| ScenarioError::Mission {
        file: at.file.to_string(),
        field: format!("mission.{field}"),
        message,
    };
    let fuselage = Fuselage::try_new(raw.radius).map_err(at.in_table("mission"))?;
    let [lo, hi] = raw.stroke.0;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        return Err(bad(
            "stroke",
            format!("[{lo}, {hi}]: must be [r_min, r_max] m with 0 < r_min < r_max"),
        ));
    }
    let margins = 2.0 * skinbot_sim::gait::STROKE_MARGIN;
    if hi - lo <= margins {
        return Err(bad(
            "stroke",
            format!(
                "[{lo}, {hi}]: must be longer than {margins} m (a step keeps 1 cm inside each end)"
            ),
        ));
    }
    if inspection.is_some() && !raw.path.is_empty() {
        return Err(bad(
            "path",
            format!(
                "{} point(s): an [inspection] plans the path itself; leave mission.path out",
                raw.path.len()
            ),
        ));
    }
    if inspection.is_none() && raw.path.len() < 2 {
        return Err(bad(
            "path",
            format!(
                "{} point(s): at least 2 are needed, [[s, φ], ...]",
                raw.path.len()
            ),
        ));
    }
    for (i, d) in raw.step_durations.0.iter().enumerate() {
        Period::from_secs_f64(*d)
            .map_err(|e| bad(&format!("step_durations[{i}]"), format!("{d}: {e}")))?;
    }
    for (name, v, strict) in [
        ("clearance", raw.clearance, true),
        ("tolerance", raw.tolerance, true),
        ("settle_s", raw.settle_s, false),
    ] {
        if !(v.is_finite() && (v > 0.0 || (!strict && v == 0.0)) && v < 1e3) {
            let must = if strict {
                "> 0 and < 1000"
            } else {
                ">= 0 and < 1000"
            };
            return Err(bad(name, format!("{v}: must be finite and {must}")));
        }
    }
    let walk = Walk {
        fuselage,
        inner: frame(&raw.inner, robot, cups, "mission.inner", at)?,
        outer: frame(&raw.outer, robot, cups, "mission.outer", at)?,
        k: robot.k(),
        g: robot.g(),
        stroke: (lo, hi),
        pitch_max: guards.pitch_max(),
        gains,
        fuzzy,
        smc,
        friction,
        disturbance,
        rate_hz,
        substeps,
        clearance: raw.clearance,
        durations: raw.step_durations.0,
        settle_s: raw.settle_s,
        tolerance: raw.tolerance,
        stop_on_adhesion_loss,
        stop_on_skin_contact: raw.stop_on_skin_contact,
    };
    let path: Vec<SkinPoint<f64>> = raw
        .path
        .iter()
        .map(|p| SkinPoint {
            s: p.0[0],
            phi: p.0[1].to_radians(),
        })
        .collect();
    // a phase is a whole number of control periods, and the walk at most 1e9 RK4 steps
    skinbot_sim::gait::phase_timing(&walk).map_err(|e| {
        bad(
            "step_durations",
            format!(
                "{:?} and settle_s = {}: a phase ({} s) must be a whole number of control periods ({} Hz): {e}",
                raw.step_durations.0,
                raw.settle_s,
                raw.step_durations.0.iter().sum::<f64>() + raw.settle_s,
                rate_hz
            ),
        )
    })?;
    let step = raw
        .step
        .unwrap_or_else(|| skinbot_sim::gait::max_step(&walk));
    let inspection = inspection
        .map(|raw_insp| crate::inspection::inspection(raw_insp, &walk, &cups, at))
        .transpose()?;
    Ok(MissionSpec {
        walk,
        path: if inspection.is_some() {
            Vec::new()
        } else {
            path
        },
        step,
        inspection,
        file: at.file.to_string(),
    })
}
