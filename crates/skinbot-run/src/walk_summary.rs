//! A mission's summary: the phase table's rows and the walk's totals, as `run --summary`
//! writes them and the terminal and `compare` show them.

use serde::Serialize;
use skinbot_core::Fuselage;
use skinbot_scenario::Scenario;
use skinbot_sim::gait::{GaitError, PhaseReport, Which};
use skinbot_sim::ControllerKind;
use skinbot_sim::Mission;

use crate::WalkReport;

/// One row of the phase table.
#[derive(Serialize, Debug, Clone)]
pub struct PhaseRow {
    /// Phase index, from 0.
    pub index: usize,
    /// It ended on its foothold (false: the walk stopped in it, and the row is up to there).
    pub completed: bool,
    /// The frame that holds: `inner` or `outer`.
    pub holder: &'static str,
    /// The frame that moves.
    pub mover: &'static str,
    /// The holder's foothold: axial station, m.
    pub holder_s_m: f64,
    /// The holder's foothold: angle from the crown, °.
    pub holder_phi_deg: f64,
    /// Inclination of the holder's tangent plane, °.
    pub alpha_deg: f64,
    /// The mover's foothold: axial station, m.
    pub foothold_s_m: f64,
    /// The mover's foothold: angle from the crown, °.
    pub foothold_phi_deg: f64,
    /// Distance from the start to the foothold, m.
    pub step_length_m: f64,
    /// Simulation time it ran, s (its samples × the control period).
    pub elapsed_s: f64,
    /// e1 range over the phase (x, y, z in the holder's plane frame), m.
    pub e1_min_m: [f64; 3],
    /// e1 range over the phase, m.
    pub e1_max_m: [f64; 3],
    /// Smallest clearance of the foot to the skin over the travel segment, m.
    pub clearance_min: f64,
    /// The first touch of the skin before the lowering, phase time, s (none: null).
    pub skin_contact_s: Option<f64>,
    /// Angle between the holder's normal and the skin's at the landing, °.
    pub landing_tilt_deg: f64,
    /// The holder's smallest adhesion margin.
    pub adhesion_margin_min: f64,
    /// The limit that set it: detach, slip, tip or twist.
    pub adhesion_limit: &'static str,
    /// Where the foot ended: axial station, m.
    pub end_s_m: f64,
    /// Where the foot ended: angle from the crown, °.
    pub end_phi_deg: f64,
    /// Distance from where the foot ended to its foothold, m.
    pub end_error_m: f64,
}

impl PhaseRow {
    fn new(index: usize, p: &PhaseReport, fuselage: &Fuselage<f64>) -> Self {
        let end = fuselage.skin_point_of(&p.end);
        let other = match p.phase.mover {
            Which::Inner => Which::Outer,
            Which::Outer => Which::Inner,
        };
        let a = |v: nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        PhaseRow {
            index,
            completed: p.failure.is_none(),
            holder: other.name(),
            mover: p.phase.mover.name(),
            holder_s_m: p.phase.holder.s,
            holder_phi_deg: p.phase.holder.phi.to_degrees(),
            alpha_deg: p.alpha.to_degrees(),
            foothold_s_m: p.phase.to.s,
            foothold_phi_deg: p.phase.to.phi.to_degrees(),
            step_length_m: p.step_length,
            elapsed_s: p.elapsed_s,
            e1_min_m: a(p.error_min),
            e1_max_m: a(p.error_max),
            clearance_min: p.clearance_min,
            skin_contact_s: p.skin_contact.map(|(t, _)| t),
            landing_tilt_deg: p.landing_tilt.to_degrees(),
            adhesion_margin_min: p.adhesion_margin_min,
            adhesion_limit: p.adhesion_limit.map_or("", |(l, _)| l.name()),
            end_s_m: end.s,
            end_phi_deg: end.phi.to_degrees(),
            end_error_m: p.end_error,
        }
    }

    /// The largest |e1| of the phase, m.
    pub fn error_max_abs(&self) -> f64 {
        self.e1_min_m
            .iter()
            .chain(&self.e1_max_m)
            .fold(0.0, |m, v| m.max(v.abs()))
    }
}

/// A touch of the skin before a lowering.
#[derive(Serialize, Debug, Clone)]
pub struct SkinContact {
    /// The phase.
    pub phase: usize,
    /// Mission time of the first touch, s.
    pub time_s: f64,
    /// The deepest the foot went into the skin before its lowering, m (≥ 0; about 0 when the
    /// walk stopped at the touch).
    pub depth_m: f64,
}

/// The JSON summary of a mission (`skinbot run --summary FILE`).
#[derive(Serialize, Debug, Clone)]
pub struct WalkSummary {
    /// Scenario name.
    pub scenario: String,
    /// `blf-fuzzy` or `smc`.
    pub controller: &'static str,
    /// Always true: this is a mission's summary.
    pub mission: bool,
    /// Every planned phase ended on its foothold.
    pub completed: bool,
    /// A signal stopped the walk.
    pub interrupted: bool,
    /// Phases planned.
    pub phases_planned: usize,
    /// Steps taken: the phases that ended on their footholds.
    pub steps: usize,
    /// How far the robot walked: the inner frame's steps added up, m.
    pub distance_m: f64,
    /// Simulation time the phases that ran took, s (`duration_s` before: a plane run's
    /// `duration_s` is its scheduled duration).
    pub elapsed_s: f64,
    /// Smallest clearance over every travel segment, m.
    pub clearance_min: f64,
    /// Smallest adhesion margin of any holder.
    pub adhesion_margin_min: f64,
    /// The limit that set it.
    pub adhesion_limit: &'static str,
    /// The phase it was in.
    pub adhesion_phase: Option<usize>,
    /// Largest |e1| of any phase, m.
    pub error_max_abs_m: f64,
    /// Every touch of the skin before a lowering (a fault when `stop_on_skin_contact`).
    pub skin_contact: Vec<SkinContact>,
    /// The static margin map m_s(φ) of MODEL.md section 12, every 5° from 0° to 180°.
    pub static_margin: Vec<crate::MarginRow>,
    /// The phases that ran.
    pub phases: Vec<PhaseRow>,
    /// Why the walk stopped early (none: null).
    pub fault: Option<String>,
    /// An inspection's coverage and stripes (its keys beside the others; none for a drawn
    /// path).
    #[serde(flatten)]
    pub inspection: Option<crate::InspectionSummary>,
}

impl WalkSummary {
    /// The summary of a walk: its phases (the failed one too, up to where it stopped) and totals.
    pub fn new(
        s: &Scenario,
        m: &Mission,
        kind: ControllerKind,
        report: &WalkReport,
        failure: Option<&GaitError>,
    ) -> WalkSummary {
        let phases: Vec<PhaseRow> = report
            .phases
            .iter()
            .chain(report.failed.as_deref())
            .enumerate()
            .map(|(i, p)| PhaseRow::new(i, p, &m.walk.fuselage))
            .collect();
        let phase_s = m.phase_ns() as f64 * 1e-9;
        let skin_contact: Vec<SkinContact> = report
            .phases
            .iter()
            .chain(report.failed.as_deref())
            .enumerate()
            .filter_map(|(i, p)| {
                p.skin_contact.map(|(t, depth)| SkinContact {
                    phase: i,
                    time_s: phase_s * i as f64 + t,
                    depth_m: depth,
                })
            })
            .collect();
        let worst = phases
            .iter()
            .filter(|p| !p.adhesion_margin_min.is_nan())
            .min_by(|a, b| a.adhesion_margin_min.total_cmp(&b.adhesion_margin_min));
        WalkSummary {
            scenario: s.name().to_string(),
            controller: kind.name(),
            mission: true,
            completed: failure.is_none(),
            interrupted: matches!(failure, Some(GaitError::Interrupted { .. })),
            phases_planned: m.phases.len(),
            steps: report.phases.len(),
            distance_m: report.distance(),
            elapsed_s: phases.iter().fold(0.0, |t, p| t + p.elapsed_s),
            clearance_min: phases
                .iter()
                .map(|p| p.clearance_min)
                .fold(f64::INFINITY, f64::min),
            adhesion_margin_min: worst.map_or(f64::NAN, |p| p.adhesion_margin_min),
            adhesion_limit: worst.map_or("", |p| p.adhesion_limit),
            adhesion_phase: worst.map(|p| p.index),
            error_max_abs_m: phases
                .iter()
                .map(PhaseRow::error_max_abs)
                .fold(0.0, f64::max),
            skin_contact,
            static_margin: crate::margin::static_margin(&m.walk, 5.0),
            phases,
            fault: failure.map(|e| e.to_string()),
            inspection: None,
        }
    }
}
