//! What an inspection run reports (MODEL.md section 12), measured from the simulated sensor:
//! the keys `run --summary` adds to a mission's summary, and what the terminal prints.

use crate::WalkReport;
use serde::Serialize;
use skinbot_sim::inspection::{
    stripe_rows, Coverage, CoverageReport, InspectionPlan, StripeCoverage,
};

/// Where the smallest adhesion margin was.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct MarginAt {
    /// The holder's station, m.
    pub s: f64,
    /// The holder's angle from the crown, °.
    pub phi_deg: f64,
    /// The phase.
    pub phase: usize,
}

/// One walked stripe interval.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct StripeRow {
    /// Its angle from the crown, °.
    pub phi_deg: f64,
    /// Its axial extent as walked, m.
    pub s: [f64; 2],
    /// Phases whose inner foothold lies on it.
    pub phases: usize,
    /// Their smallest adhesion margin.
    pub adhesion_margin_min: f64,
    /// Their smallest clearance, m.
    pub clearance_min: f64,
}

impl From<StripeCoverage> for StripeRow {
    fn from(s: StripeCoverage) -> Self {
        Self {
            phi_deg: s.phi_deg,
            s: s.s,
            phases: s.phases,
            adhesion_margin_min: s.adhesion_margin_min,
            clearance_min: s.clearance_min,
        }
    }
}

/// The inspection's part of a mission summary.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct InspectionSummary {
    /// What the sensor saw: the coverage, the areas, the missed regions (its keys first, as
    /// they are).
    #[serde(flatten)]
    pub seen: CoverageReport,
    /// The stripes' intervals as walked.
    pub stripes: Vec<StripeRow>,
    /// The planned path's length, m.
    pub path_m: f64,
    /// Wall-clock time of the run, s.
    pub wall_s: f64,
    /// Where the smallest adhesion margin was (none: no phase ran).
    pub adhesion_margin_min_at: Option<MarginAt>,
}

impl InspectionSummary {
    /// The summary of a walk of `plan` that ran `report` and saw `coverage`, in `wall_s`.
    pub fn new(
        plan: &InspectionPlan,
        coverage: &Coverage,
        report: &WalkReport,
        wall_s: f64,
    ) -> Self {
        let worst = report
            .phases
            .iter()
            .chain(report.failed.as_deref())
            .enumerate()
            .filter(|(_, p)| !p.adhesion_margin_min.is_nan())
            .min_by(|a, b| a.1.adhesion_margin_min.total_cmp(&b.1.adhesion_margin_min));
        InspectionSummary {
            seen: coverage.report(&plan.grid),
            stripes: stripe_rows(&plan.route, &plan.phase_stripe, &report.phases)
                .into_iter()
                .map(StripeRow::from)
                .collect(),
            path_m: plan.route.length,
            wall_s,
            adhesion_margin_min_at: worst.map(|(i, p)| MarginAt {
                s: p.phase.holder.s,
                phi_deg: p.phase.holder.phi.to_degrees(),
                phase: i,
            }),
        }
    }
}
