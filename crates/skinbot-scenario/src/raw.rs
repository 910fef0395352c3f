//! The TOML scenario as serde reads it: field names, types and defaults, and nothing else.
//! Every default is taken from the validated type's own `paper()` value, so the paper's
//! numbers are written down once, in the crate that owns them.

use serde::Deserialize;
use skinbot_core::{BlfGains, FuzzyBasis, Guards, RobotParams, Sinusoid, SmcGains};

use skinbot_sim::initial::Initial;
use skinbot_sim::plant::{Disturbance, Friction};
use skinbot_sim::timing::SimConfig;

pub use crate::arr::Arr;

pub(crate) type V3 = Arr<3>;

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub robot: RawRobot,
    #[serde(default)]
    pub guards: RawGuards,
    pub surface: Option<RawSurface>,
    #[serde(default)]
    pub reference: RawReference,
    #[serde(default)]
    pub controller: RawController,
    #[serde(default)]
    pub friction: RawFriction,
    #[serde(default)]
    pub disturbance: RawDisturbance,
    #[serde(default)]
    pub initial: RawInitial,
    #[serde(default)]
    pub simulation: RawSimulation,
    #[serde(default)]
    pub adhesion: RawAdhesion,
    pub mission: Option<RawMission>,
    pub inspection: Option<crate::inspection::RawInspection>,
}

/// The `[mission]` table: a walk on a fuselage (MODEL.md section 10) instead of `[reference]`.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawMission {
    /// m
    pub radius: f64,
    /// [s (m), φ (°)] per point
    pub path: Vec<Arr<2>>,
    /// m (default: the longest the stroke allows)
    pub step: Option<f64>,
    /// m
    pub clearance: f64,
    /// lift, travel, lower (s)
    pub step_durations: Arr<3>,
    /// s
    pub settle_s: f64,
    /// m
    pub tolerance: f64,
    /// [r_min, r_max] (m)
    pub stroke: Arr<2>,
    pub inner: RawFrame,
    pub outer: RawFrame,
    pub stop_on_skin_contact: bool,
}

impl Default for RawMission {
    fn default() -> Self {
        let w = skinbot_sim::gait::Walk::paper();
        Self {
            radius: w.fuselage.radius(),
            path: Vec::new(),
            step: None,
            clearance: w.clearance,
            step_durations: Arr(w.durations),
            settle_s: w.settle_s,
            tolerance: w.tolerance,
            stroke: Arr([w.stroke.0, w.stroke.1]),
            inner: RawFrame::of(&w.inner),
            outer: RawFrame::of(&w.outer),
            stop_on_skin_contact: w.stop_on_skin_contact,
        }
    }
}

/// `[mission.inner]`, `[mission.outer]`: a frame's mass and geometry.
#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFrame {
    /// kg
    pub m: f64,
    /// m
    pub r1: f64,
    /// m
    #[serde(alias = "L")]
    pub length: f64,
}

impl RawFrame {
    fn of(f: &skinbot_sim::gait::FrameSpec) -> Self {
        Self {
            m: f.m,
            r1: f.r1,
            length: f.length,
        }
    }
}

/// The `[adhesion]` table: the holder's suction cups (MODEL.md section 9 defaults) and
/// whether losing adhesion stops the run.
#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawAdhesion {
    /// a whole number, checked by the core's rule book
    pub cups: f64,
    /// m
    pub cup_diameter: f64,
    /// Pa
    pub vacuum: f64,
    pub friction: f64,
    /// m
    pub ring_radius: f64,
    /// kg
    pub holder_mass: f64,
    pub stop_on_loss: bool,
}

impl Default for RawAdhesion {
    fn default() -> Self {
        let c = skinbot_core::SuctionCups::<f64>::paper();
        Self {
            cups: f64::from(c.count()),
            cup_diameter: (c.cup_area() * 4.0 / std::f64::consts::PI).sqrt(),
            vacuum: c.vacuum(),
            friction: c.friction(),
            ring_radius: c.ring_radius(),
            holder_mass: c.holder_mass(),
            stop_on_loss: true,
        }
    }
}

/// The `[robot]` table: the same field names as [`RobotParams`], `L` accepted for `length`,
/// α in degrees; a field left out takes the paper's value.
#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(deny_unknown_fields, default)]
pub struct RawRobot {
    /// kg
    pub m1: f64,
    /// m
    pub r1: f64,
    /// m
    #[serde(alias = "L")]
    pub length: f64,
    /// m/rad
    pub k: f64,
    /// m/s²
    pub g: f64,
    /// degrees
    pub alpha_deg: f64,
    /// `paper` (eq. 4 as printed) or `exact` (MODEL.md section 8)
    pub gravity: RawGravity,
}

/// `gravity = "paper" | "exact"` in the `[robot]` table.
#[derive(Deserialize, Debug, Clone, Copy, Default, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum RawGravity {
    /// eq. (4) as printed
    #[default]
    Paper,
    /// MODEL.md section 8
    Exact,
}

impl Default for RawRobot {
    fn default() -> Self {
        let p = RobotParams::<f64>::paper();
        Self {
            m1: p.m1(),
            r1: p.r1(),
            length: p.length(),
            k: p.k(),
            g: p.g(),
            alpha_deg: p.alpha().to_degrees(),
            gravity: RawGravity::Paper,
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawGuards {
    pub pitch_max_deg: f64,
    pub r_min: f64,
    pub slide: Option<Arr<2>>,
}

impl Default for RawGuards {
    fn default() -> Self {
        let g = Guards::<f64>::paper();
        Self {
            pitch_max_deg: g.pitch_max().to_degrees(),
            r_min: g.r_min(),
            slide: g.slide().map(|(a, b)| Arr([a, b])),
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSurface {
    pub alpha_deg: Option<f64>,
    /// [[time_s, alpha_deg], ...]
    pub schedule: Option<Vec<Arr<2>>>,
}

#[derive(Deserialize, Debug)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub(crate) enum RawReference {
    Sinusoid {
        offset: V3,
        amplitude: V3,
        period_s: V3,
        #[serde(default)]
        phase_deg: V3,
    },
    Hold {
        position: V3,
    },
    Waypoints {
        points: Vec<V3>,
        durations: Vec<f64>,
    },
}

impl Default for RawReference {
    fn default() -> Self {
        let s = Sinusoid::<f64>::paper();
        RawReference::Sinusoid {
            offset: s.offset().into(),
            amplitude: s.amplitude().into(),
            period_s: Arr(s.period().map(|p| p.secs::<f64>())),
            phase_deg: s.phase().map(f64::to_degrees).into(),
        }
    }
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawController {
    #[serde(default)]
    pub kind: RawKind,
    #[serde(default)]
    pub blf: RawBlf,
    #[serde(default)]
    pub smc: RawSmc,
}

#[derive(Deserialize, Debug, Default, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawKind {
    #[default]
    BlfFuzzy,
    Smc,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawBlf {
    pub k1: V3,
    pub k2: V3,
    pub b: V3,
    pub l: f64,
    pub gamma: f64,
    pub a: f64,
    pub centres: Arr<7>,
    pub width: f64,
}

impl Default for RawBlf {
    fn default() -> Self {
        let g = BlfGains::<f64>::paper();
        let f = FuzzyBasis::<f64, 7>::paper();
        Self {
            k1: g.k1.into(),
            k2: g.k2.into(),
            b: g.b.into(),
            l: g.l,
            gamma: g.gamma,
            a: g.a,
            centres: Arr(*f.centres()),
            width: f.width(),
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawSmc {
    pub lambda: V3,
    pub ks: V3,
    pub gamma: V3,
    pub delta: V3,
}

impl Default for RawSmc {
    fn default() -> Self {
        let g = SmcGains::<f64>::paper();
        Self {
            lambda: g.lambda.into(),
            ks: g.ks.into(),
            gamma: g.gamma.into(),
            delta: g.delta.into(),
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawFriction {
    pub coulomb: V3,
    pub smoothing_velocity: f64,
}

impl Default for RawFriction {
    fn default() -> Self {
        let f = Friction::paper();
        Self {
            coulomb: f.coulomb().into(),
            smoothing_velocity: f.smoothing_velocity(),
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDisturbance {
    pub terms: Vec<RawTerm>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTerm {
    pub amplitude: V3,
    pub omega: V3,
    #[serde(default)]
    pub phase_deg: V3,
}

impl Default for RawDisturbance {
    fn default() -> Self {
        Self {
            terms: Disturbance::paper()
                .terms()
                .iter()
                .map(|t| RawTerm {
                    amplitude: t.amplitude().into(),
                    omega: t.omega().into(),
                    phase_deg: t.phase().map(f64::to_degrees).into(),
                })
                .collect(),
        }
    }
}

/// Either offsets from the reference or an explicit joint state; without the table, the
/// paper's offsets.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawInitial {
    pub position_offset: Option<V3>,
    pub velocity_offset: Option<V3>,
    pub q: Option<V3>,
    pub qd: Option<V3>,
}

impl Default for RawInitial {
    fn default() -> Self {
        Self {
            position_offset: Some(Arr(Initial::PAPER_POSITION_OFFSET)),
            velocity_offset: None,
            q: None,
            qd: None,
        }
    }
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawSimulation {
    pub duration_s: f64,
    pub control_rate_hz: u32,
    pub substeps: u32,
}

impl Default for RawSimulation {
    fn default() -> Self {
        let s = SimConfig::paper();
        Self {
            duration_s: s.duration_s(),
            control_rate_hz: s.control_rate_hz(),
            substeps: s.substeps(),
        }
    }
}
