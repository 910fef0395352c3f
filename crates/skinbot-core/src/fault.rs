//! Faults reported by the model and the controllers at run time (parameter errors, found
//! at construction, are [`crate::ParamError`]).
//!
//! A fault is a small `Copy` enum with no heap data, so it can be returned from a control
//! loop on a microcontroller. Values in it are `f32` in SI units (angles in radians);
//! `Display` shows angles in degrees for people.

use core::fmt;

use crate::limit::AdhesionLimit;

/// A Cartesian axis, for faults that concern one component.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// x
    X,
    /// y
    Y,
    /// z
    Z,
}

impl Axis {
    /// The axes in x, y, z order.
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    /// Lower-case name (`"x"`, `"y"`, `"z"`).
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }
}

/// A fault: the model or a controller was asked for something outside its valid range.
///
/// What a caller should do: stop commanding new torques from this sample (hold the last
/// good torque for at most a few samples, or switch to a safe stop), report the fault, and
/// re-initialise the controller state before resuming. A fault is never returned together
/// with a torque.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Fault {
    /// An input was NaN or infinite. `input` names which one.
    NonFinite {
        /// Which input (for example `"q"`, `"qd"`, `"x_d"`).
        input: &'static str,
    },
    /// The pitch θp left the guarded range ±`limit` (radians). MODEL.md section 2.
    PitchOutOfRange {
        /// θp in radians.
        pitch: f32,
        /// The guard in radians (60° by default).
        limit: f32,
    },
    /// The radius r = k θs fell below `r_min` (metres): J is singular at r = 0.
    RadiusTooSmall {
        /// r in metres.
        r: f32,
        /// The guard in metres.
        r_min: f32,
    },
    /// The slide angle θs left the optional stroke limits (radians).
    SlideOutOfRange {
        /// θs in radians.
        theta_s: f32,
        /// Lower limit in radians.
        min: f32,
        /// Upper limit in radians.
        max: f32,
    },
    /// The tracking error reached the barrier: |e1| ≥ b on `axis` (metres). The barrier
    /// term of eq. (35) is undefined there.
    BarrierReached {
        /// The axis that reached its bound.
        axis: Axis,
        /// e1 on that axis in metres.
        error: f32,
        /// The bound b in metres.
        bound: f32,
    },
    /// The holder's suction cups let go: the adhesion margin is at or below 0 (MODEL.md
    /// section 9).
    AdhesionLost {
        /// The limit that set the margin.
        limit: AdhesionLimit,
        /// The margin (≤ 0).
        margin: f32,
    },
}

impl Fault {
    /// A short stable identifier of the kind (for logs and JSON).
    pub fn kind(&self) -> &'static str {
        match self {
            Fault::NonFinite { .. } => "non_finite",
            Fault::PitchOutOfRange { .. } => "pitch_out_of_range",
            Fault::RadiusTooSmall { .. } => "radius_too_small",
            Fault::SlideOutOfRange { .. } => "slide_out_of_range",
            Fault::BarrierReached { .. } => "barrier_reached",
            Fault::AdhesionLost { .. } => "adhesion_lost",
        }
    }

    /// The name of the guard a fault concerns (`pitch`, `radius`, `slide`, `barrier`, `input`).
    pub fn guard(&self) -> &'static str {
        match self {
            Fault::NonFinite { .. } => "input",
            Fault::PitchOutOfRange { .. } => "pitch",
            Fault::RadiusTooSmall { .. } => "radius",
            Fault::SlideOutOfRange { .. } => "slide",
            Fault::BarrierReached { .. } => "barrier",
            Fault::AdhesionLost { .. } => "adhesion",
        }
    }
}

const DEG: f32 = 180.0 / core::f32::consts::PI;

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Fault::NonFinite { input } => write!(f, "non-finite value in {input}"),
            Fault::PitchOutOfRange { pitch, limit } => {
                write!(f, "pitch {:.1}° outside ±{:.0}°", pitch * DEG, limit * DEG)
            }
            Fault::RadiusTooSmall { r, r_min } => {
                write!(f, "radius {r} m below r_min {r_min} m")
            }
            Fault::SlideOutOfRange { theta_s, min, max } => {
                write!(f, "slide θs {theta_s} rad outside [{min}, {max}] rad")
            }
            Fault::BarrierReached { axis, error, bound } => write!(
                f,
                "barrier reached on {}: |e1| = {} m ≥ b = {} m",
                axis.name(),
                error.abs(),
                bound
            ),
            Fault::AdhesionLost { limit, margin } => {
                write!(f, "adhesion lost ({limit}): margin {margin:.3} ≤ 0")
            }
        }
    }
}

impl core::error::Error for Fault {}
