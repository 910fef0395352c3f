//! One phase of the walk as a model: the mover's frame on the holder's plane, the phase's
//! timing and the step's reference (skinbot-run runs it).

use nalgebra::Vector3;
use skinbot_core::{Gravity, Guards, Model, ParamError, Period, RobotParams, Waypoints};

use super::{FrameSpec, Walk};
use crate::timing::SimConfig;

/// The foot has lifted off once it is this fraction of h above the skin: before, a
/// clearance below 0 is the foot still resting on its foothold (the plant has no contact
/// forces, and the controller's error at the start is of a fraction of a millimetre).
pub const LIFT_OFF: f64 = 0.01;

/// The model of a phase: the mover's frame on the holder's plane, exact gravity, the stroke
/// as the slide guard.
pub fn phase_model(w: &Walk, mover: &FrameSpec, alpha: f64) -> Result<Model<f64>, ParamError> {
    // on the level first, then on the skin's slope: beyond 90° (under the belly) only the
    // exact potential holds (MODEL.md section 12)
    let params = RobotParams::try_new(mover.m, mover.r1, mover.length, w.k, w.g, 0.0)?
        .with_gravity(Gravity::Exact)?
        .with_alpha(alpha)?;
    let guards = Guards::try_new(
        w.pitch_max,
        1e-3,
        Some((w.stroke.0 / w.k, w.stroke.1 / w.k)),
    )?;
    Model::try_new(params, guards)
}

/// A phase's timing: the step's durations and the settling time at the walk's rate and
/// substeps.
pub fn phase_timing(w: &Walk) -> Result<SimConfig, ParamError> {
    let moving: f64 = w.durations.iter().sum();
    SimConfig::try_new(moving + w.settle_s, w.rate_hz, w.substeps)
}

/// The step's reference in the holder's plane frame: lift by h, travel at h above the start,
/// lower onto the target; rest-to-rest quintic segments.
pub fn step_reference(
    w: &Walk,
    start: Vector3<f64>,
    target: Vector3<f64>,
) -> Result<Waypoints<f64, 64>, ParamError> {
    let up = Vector3::new(0.0, 0.0, w.clearance);
    let high = Vector3::new(target.x, target.y, start.z + w.clearance);
    let d: Result<Vec<Period>, ParamError> = w
        .durations
        .iter()
        .map(|s| Period::from_secs_f64(*s))
        .collect();
    Waypoints::try_new(&[start, start + up, high, target], &d?)
}
