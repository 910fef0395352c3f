//! Walking on a fuselage (MODEL.md section 10): the double-frame gait as a sequence of
//! phases, each a closed-loop run of the existing plant and controller in the holder's
//! plane frame, and the planner that places the footholds along an inspection path.
//!
//! Idealisations, as MODEL.md names them: each phase uses the joint model of sections 2-4
//! with the *mover's* mass and geometry, O at the holder's foothold, the α of the holder's
//! tangent plane and `gravity = "exact"`; the reversed serial chain (the outer frame moving
//! about the inner frame's joints) is not modelled. A phase starts at rest (q from the
//! inverse kinematics of the mover's foot in the new holder's frame) and the controller's
//! adaptive state is reset at every phase: the unknown dynamics change with the mover and
//! the plane, so what θ learnt in the last phase is not evidence for the next.
//!
//! The scenario's friction acts in every phase, and its disturbance is a function of the
//! mission's time (each phase's f_dis continues where the last one's stopped), on the axes
//! of the holder's plane frame.

use nalgebra::Vector3;
use skinbot_core::{
    AdhesionLimit, BlfGains, Fuselage, FuzzyBasis, MarginMap, ParamError, PlaneFrame, SkinPoint,
    SmcGains, SuctionCups,
};

use crate::plant::{Disturbance, Friction};
use crate::sample::{Sample, TimedFault};

/// One frame of the robot: what moves in a phase when it is the mover.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSpec {
    /// Mass, kg.
    pub m: f64,
    /// Distance from its foot to the fixed end of the ball screw, m.
    pub r1: f64,
    /// Sliding distance L, m.
    pub length: f64,
    /// Its suction cups (their holder mass is set per phase: the other frame's).
    pub cups: SuctionCups<f64>,
}

impl FrameSpec {
    /// The inner frame: the paper's 6 kg, r1 = 0.05 m, L = 0.2 m, MODEL.md's cups.
    pub fn paper_inner() -> Self {
        Self {
            m: 6.0,
            r1: 0.05,
            length: 0.2,
            cups: SuctionCups::paper(),
        }
    }

    /// The outer frame: 9 kg (section 9's holder mass), the same geometry and cups.
    pub fn paper_outer() -> Self {
        Self {
            m: 9.0,
            ..Self::paper_inner()
        }
    }
}

/// Which frame moves in a phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    /// The inner frame moves, the outer holds.
    Inner,
    /// The outer frame moves, the inner holds.
    Outer,
}

impl Which {
    /// `inner` or `outer`.
    pub fn name(self) -> &'static str {
        match self {
            Which::Inner => "inner",
            Which::Outer => "outer",
        }
    }

    /// The other frame.
    pub fn other(self) -> Self {
        match self {
            Which::Inner => Which::Outer,
            Which::Outer => Which::Inner,
        }
    }
}

/// Everything a walk needs besides its path. A reader builds it from validated parts: the
/// step's geometry and timing from a [`StepSpec`], each frame by the robot's rule book.
#[derive(Clone, Debug)]
pub struct Walk {
    /// The skin.
    pub fuselage: Fuselage<f64>,
    /// The inner frame.
    pub inner: FrameSpec,
    /// The outer frame.
    pub outer: FrameSpec,
    /// Ball-screw lead k, m/rad (shared).
    pub k: f64,
    /// Gravity, m/s².
    pub g: f64,
    /// The slide stroke: the range of r, m (MODEL.md: [0.10, 0.30]).
    pub stroke: (f64, f64),
    /// The pitch guard, rad.
    pub pitch_max: f64,
    /// The BLF controller's gains and fuzzy basis.
    pub gains: BlfGains<f64>,
    /// Fuzzy basis.
    pub fuzzy: FuzzyBasis<f64, 7>,
    /// The sliding-mode controller's gains (`compare` walks with both controllers).
    pub smc: SmcGains<f64>,
    /// Joint friction, in every phase.
    pub friction: Friction,
    /// The disturbance, a function of the mission's time.
    pub disturbance: Disturbance,
    /// Control rate, Hz.
    pub rate_hz: u32,
    /// RK4 steps per control period.
    pub substeps: u32,
    /// The clearance height h of a step, m.
    pub clearance: f64,
    /// Durations of the lift, the travel and the lowering, s.
    pub durations: [f64; 3],
    /// Time at rest after the lowering, s.
    pub settle_s: f64,
    /// How close to its foothold the mover must end, m.
    pub tolerance: f64,
    /// A holder's adhesion margin at or below 0 ends the walk (else it is reported).
    pub stop_on_adhesion_loss: bool,
    /// A foot touching the skin after lifting off and before its lowering ends the walk
    /// (else it is reported).
    pub stop_on_skin_contact: bool,
}

impl Walk {
    /// MODEL.md section 10's walk: R = 1.98 m, the paper's frames and controller gains, the
    /// stroke [0.10, 0.30] m, a 2 cm clearance, 1 s to lift, 2 s to travel, 1 s to lower,
    /// 1 s at rest, and the foot within 5 mm (the barrier b) of its foothold at the end; the
    /// paper's friction, no disturbance; a loss of adhesion or a touch of the skin stops it.
    pub fn paper() -> Self {
        Self {
            fuselage: Fuselage::paper(),
            inner: FrameSpec::paper_inner(),
            outer: FrameSpec::paper_outer(),
            k: 1.0,
            g: 9.81,
            stroke: (0.10, 0.30),
            pitch_max: 60f64.to_radians(),
            gains: BlfGains::paper(),
            fuzzy: FuzzyBasis::paper(),
            smc: SmcGains::paper(),
            friction: Friction::paper(),
            disturbance: Disturbance::default(),
            rate_hz: 1000,
            substeps: 1,
            clearance: 0.02,
            durations: [1.0, 2.0, 1.0],
            settle_s: 1.0,
            // the barrier b: the controller keeps |e1| below it, and the paper's BLF errors
            // are of a few mm (its steady state against gravity has no integral action)
            tolerance: 5e-3,
            stop_on_adhesion_loss: true,
            stop_on_skin_contact: true,
        }
    }

    /// The segment of a step at phase time `t`, s.
    pub fn segment(&self, t: f64) -> Segment {
        let [lift, travel, lower] = self.durations;
        if t < lift {
            Segment::Lift
        } else if t < lift + travel {
            Segment::Travel
        } else if t < lift + travel + lower {
            Segment::Lower
        } else {
            Segment::Settle
        }
    }

    /// The frame `which`.
    pub fn frame(&self, which: Which) -> &FrameSpec {
        match which {
            Which::Inner => &self.inner,
            Which::Outer => &self.outer,
        }
    }
}

/// The part of a step a time falls in (MODEL.md section 10's lift / travel / lower, then the
/// rest).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Segment {
    /// The foot rises by h along the holder's normal.
    Lift,
    /// The foot travels at h above the plane.
    Travel,
    /// The foot comes down onto its foothold.
    Lower,
    /// The foot rests on its foothold.
    Settle,
}

impl Segment {
    /// `lift`, `travel`, `lower` or `settle`.
    pub fn name(self) -> &'static str {
        match self {
            Segment::Lift => "lift",
            Segment::Travel => "travel",
            Segment::Lower => "lower",
            Segment::Settle => "settle",
        }
    }
}

/// One phase: `mover`'s foot goes from `from` (world, on the skin) to the foothold `to` while
/// the other frame holds at `holder`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phase {
    /// The frame that moves.
    pub mover: Which,
    /// The holder's foothold.
    pub holder: SkinPoint<f64>,
    /// The mover's foot at the start, world, m.
    pub from: Vector3<f64>,
    /// The mover's target foothold.
    pub to: SkinPoint<f64>,
}

/// What a phase did.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseReport {
    /// The phase as run.
    pub phase: Phase,
    /// Inclination of the holder's plane, rad.
    pub alpha: f64,
    /// Distance from the start to the target, m.
    pub step_length: f64,
    /// Simulation time it ran, s: its samples × the control period.
    pub elapsed_s: f64,
    /// e1 range over the phase, m.
    pub error_min: Vector3<f64>,
    /// e1 range over the phase, m.
    pub error_max: Vector3<f64>,
    /// Smallest clearance of the foot to the skin over the travel segment, m (for a phase
    /// that stopped before its travel, over its lift since the lift-off; 0 before it).
    pub clearance_min: f64,
    /// A touch of the skin (clearance < 0) between the lift-off and the lowering: the phase
    /// time of the first touch (s) and the deepest the foot went into the skin there (m). The lift-off is the first sample at which the foot
    /// is [`LIFT_OFF`] h above the skin; a foot still on the skin when the travel begins
    /// touches it there.
    pub skin_contact: Option<(f64, f64)>,
    /// Angle between the holder's normal and the skin's at the landing, rad.
    pub landing_tilt: f64,
    /// Smallest adhesion margin of the holder (0 without a sample).
    pub adhesion_margin_min: f64,
    /// The limit that set it, and the phase time, s.
    pub adhesion_limit: Option<(AdhesionLimit, f64)>,
    /// Where the foot ended, world, m.
    pub end: Vector3<f64>,
    /// Distance from the end to the target, m.
    pub end_error: f64,
    /// Why the phase did not end on its foothold (it stopped there); none when it did.
    pub failure: Option<GaitError>,
}

/// Why a walk cannot be planned or run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// A parameter of the walk (the message names it).
    #[error("{0}")]
    Param(#[from] ParamError),
    /// A foothold the joints cannot reach from its holder.
    #[error("waypoint {waypoint}: {reason}")]
    Reach {
        /// Index of the path waypoint (the segment's end) where the foothold lies.
        waypoint: usize,
        /// What is out of reach.
        reason: String,
    },
    /// A phase ended in a fault.
    #[error("phase {phase} ({mover} frame moving): {} at t = {:.3} s of the phase", fault.fault, fault.time_ns as f64 * 1e-9)]
    Fault {
        /// Phase index.
        phase: usize,
        /// The mover.
        mover: &'static str,
        /// The fault.
        fault: TimedFault,
    },
    /// A step longer than the stroke allows.
    #[error("a step of {step} m: at most {max} m (the stroke less 1 cm at each end), and > 0")]
    Step {
        /// The step asked for, m.
        step: f64,
        /// The longest the stroke allows, m.
        max: f64,
    },
    /// The moving foot touched the skin before its lowering (and the walk stops on it).
    #[error("phase {phase} ({mover} frame moving): skin contact: the foot touched the skin at t = {time_s:.3} s of the phase, before its lowering segment")]
    SkinContact {
        /// Phase index.
        phase: usize,
        /// The mover.
        mover: &'static str,
        /// Phase time of the first touch, s.
        time_s: f64,
    },
    /// The observer stopped the walk (a signal).
    #[error("phase {phase}: interrupted")]
    Interrupted {
        /// Phase index.
        phase: usize,
    },
    /// A phase ended away from its foothold.
    #[error("phase {phase}: the foot ended {error} m from its foothold (tolerance {tolerance} m)")]
    Missed {
        /// Phase index.
        phase: usize,
        /// Distance, m.
        error: f64,
        /// Tolerance, m.
        tolerance: f64,
    },
}

/// What an observer of a walk sees at each control sample.
#[derive(Clone, Copy, Debug)]
pub struct WalkSample<'a> {
    /// Phase index.
    pub index: usize,
    /// The phase as run (the holder where the last mover really ended).
    pub phase: &'a Phase,
    /// The holder's plane frame: the sample's x, x_d, e1 are in it.
    pub frame: &'a PlaneFrame<f64>,
    /// Mission time of the phase's start, ns: the sample's mission time is this plus its
    /// own `time_ns`.
    pub start_ns: u64,
    /// The step's segment.
    pub segment: Segment,
    /// The moving foot, world, m.
    pub foot: Vector3<f64>,
    /// Its clearance to the skin, m (< 0: inside).
    pub clearance: f64,
    /// The control sample, in the holder's plane frame.
    pub sample: &'a Sample<'a>,
}

/// Watches a walk: every control sample, and every phase's end.
pub trait WalkObserver {
    /// A control sample; returning false stops the walk (`GaitError::Interrupted`).
    fn sample(&mut self, _s: &WalkSample<'_>) -> bool {
        true
    }
    /// A phase ended: its report (with its `failure`, if any), or why it could not start. A
    /// failure ends the walk.
    fn phase_end(&mut self, _index: usize, _start_ns: u64, _r: Result<&PhaseReport, &GaitError>) {}
}

/// Watches nothing.
impl WalkObserver for () {}

/// The walk's static margin map m_s(φ) (MODEL.md section 12): each frame as the mover with
/// exact gravity and the stroke as its slide guard, each as the holder with its own cups and
/// mass, the mover's foot out at the far end of the stroke the gait uses.
pub fn margin_map(w: &Walk) -> Result<MarginMap<f64>, ParamError> {
    let inner = phase_model(w, &w.inner, 0.0)?;
    let outer = phase_model(w, &w.outer, 0.0)?;
    let inner_cups = w.inner.cups.with_holder_mass(w.inner.m)?;
    let outer_cups = w.outer.cups.with_holder_mass(w.outer.m)?;
    MarginMap::try_new(
        inner,
        inner_cups,
        outer,
        outer_cups,
        w.stroke.1 - STROKE_MARGIN,
    )
}

mod phase;
mod plan;
mod step;
pub use phase::{phase_model, phase_timing, step_reference, LIFT_OFF};
pub use plan::{max_step, passing_gap, plan, plan_segments, wrap, MAX_PHASES, STROKE_MARGIN};
pub use step::{check_path, StepSpec};
