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

/// The kinds of [`Fault`], in one table: each kind's stable name (logs, JSON), the guard it
/// concerns, and its code on the processor-in-the-loop link (`firmware/PROTOCOL.md`), which
/// the firmware, the protocol and its host all read from here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultKind {
    /// [`Fault::NonFinite`].
    NonFinite,
    /// [`Fault::PitchOutOfRange`].
    PitchOutOfRange,
    /// [`Fault::RadiusTooSmall`].
    RadiusTooSmall,
    /// [`Fault::SlideOutOfRange`].
    SlideOutOfRange,
    /// [`Fault::BarrierReached`].
    BarrierReached,
    /// [`Fault::AdhesionLost`].
    AdhesionLost,
}

/// (kind, name, guard, code on the link).
const KINDS: [(FaultKind, &str, &str, u8); 6] = [
    (FaultKind::NonFinite, "non_finite", "input", 1),
    (FaultKind::PitchOutOfRange, "pitch_out_of_range", "pitch", 2),
    (FaultKind::RadiusTooSmall, "radius_too_small", "radius", 3),
    (FaultKind::SlideOutOfRange, "slide_out_of_range", "slide", 4),
    (FaultKind::BarrierReached, "barrier_reached", "barrier", 5),
    (FaultKind::AdhesionLost, "adhesion_lost", "adhesion", 6),
];

impl FaultKind {
    /// Every kind, in the order of their codes.
    pub const ALL: [FaultKind; 6] = [
        FaultKind::NonFinite,
        FaultKind::PitchOutOfRange,
        FaultKind::RadiusTooSmall,
        FaultKind::SlideOutOfRange,
        FaultKind::BarrierReached,
        FaultKind::AdhesionLost,
    ];

    /// The kind's row of the table.
    fn row(self) -> (FaultKind, &'static str, &'static str, u8) {
        let i = self as usize;
        // (the table's rows are in the enum's order: tested)
        KINDS.get(i).copied().unwrap_or(KINDS[0])
    }

    /// Its stable name (`barrier_reached`, ...).
    pub fn name(self) -> &'static str {
        self.row().1
    }

    /// The guard it concerns (`input`, `pitch`, `radius`, `slide`, `barrier`, `adhesion`).
    pub fn guard(self) -> &'static str {
        self.row().2
    }

    /// Its code on the PIL link (1 to 6; 0 is no fault).
    pub fn code(self) -> u8 {
        self.row().3
    }

    /// The kind of link code `code`.
    pub fn of_code(code: u8) -> Option<FaultKind> {
        KINDS.iter().find(|r| r.3 == code).map(|r| r.0)
    }
}

impl Fault {
    /// The fault's kind.
    pub fn fault_kind(&self) -> FaultKind {
        match self {
            Fault::NonFinite { .. } => FaultKind::NonFinite,
            Fault::PitchOutOfRange { .. } => FaultKind::PitchOutOfRange,
            Fault::RadiusTooSmall { .. } => FaultKind::RadiusTooSmall,
            Fault::SlideOutOfRange { .. } => FaultKind::SlideOutOfRange,
            Fault::BarrierReached { .. } => FaultKind::BarrierReached,
            Fault::AdhesionLost { .. } => FaultKind::AdhesionLost,
        }
    }

    /// A short stable identifier of the kind (for logs and JSON).
    pub fn kind(&self) -> &'static str {
        self.fault_kind().name()
    }

    /// The name of the guard a fault concerns (`pitch`, `radius`, `slide`, `barrier`, `input`,
    /// `adhesion`).
    pub fn guard(&self) -> &'static str {
        self.fault_kind().guard()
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The table has a row a kind, in the kind's own order, with codes 1 to 6 and names and
    /// guards each once: what the firmware sends is what its host reads back.
    #[test]
    fn the_fault_table_is_one_row_a_kind() {
        for (i, k) in FaultKind::ALL.iter().enumerate() {
            assert_eq!(KINDS[i].0, *k, "row {i}");
            assert_eq!(k.code(), i as u8 + 1);
            assert_eq!(FaultKind::of_code(k.code()), Some(*k));
            for other in &FaultKind::ALL[i + 1..] {
                assert_ne!(k.name(), other.name());
                assert_ne!(k.guard(), other.guard());
            }
        }
        assert_eq!(FaultKind::of_code(0), None);
        assert_eq!(FaultKind::of_code(7), None);
        let f = Fault::BarrierReached {
            axis: Axis::Y,
            error: 0.006,
            bound: 0.005,
        };
        assert_eq!((f.kind(), f.guard()), ("barrier_reached", "barrier"));
        assert_eq!(f.fault_kind().code(), 5);
    }
}
