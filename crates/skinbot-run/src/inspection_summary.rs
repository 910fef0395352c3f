//! What an inspection run reports (MODEL.md section 12), measured from the simulated sensor:
//! the keys `run --summary` adds to a mission's summary, and what the terminal prints.

use crate::WalkReport;
use serde::Serialize;
use skinbot_sim::inspection::{stripe_rows, Coverage, InspectionPlan, StripeCoverage};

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

/// A connected region of missed reachable cells.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct MissedRow {
    /// Axial extent, m.
    pub s: [f64; 2],
    /// Circumferential extent, °.
    pub phi_deg: [f64; 2],
    /// Cells.
    pub cells: usize,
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
    /// Covered target cells over target cells.
    pub coverage: f64,
    /// Covered reachable cells over reachable cells.
    pub reachable_coverage: f64,
    /// Covered cells seen during two stripes or more, over covered cells.
    pub overlap: f64,
    /// The target (keep-outs excluded), m².
    pub target_area_m2: f64,
    /// What the sensor saw of it, m².
    pub covered_area_m2: f64,
    /// Below `margin_min`, or cut off from the start by such skin, m².
    pub unreachable_area_m2: f64,
    /// Seen by no foothold (too near a keep-out): owed to a person, m².
    pub owed_area_m2: f64,
    /// Inside the keep-outs, m².
    pub keep_out_area_m2: f64,
    /// The missed reachable cells as connected regions, largest first.
    pub missed_regions: Vec<MissedRow>,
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
        let c = coverage.report(&plan.grid);
        let worst = report
            .phases
            .iter()
            .chain(report.failed.as_deref())
            .enumerate()
            .filter(|(_, p)| !p.adhesion_margin_min.is_nan())
            .min_by(|a, b| a.1.adhesion_margin_min.total_cmp(&b.1.adhesion_margin_min));
        InspectionSummary {
            coverage: c.coverage,
            reachable_coverage: c.reachable_coverage,
            overlap: c.overlap,
            target_area_m2: c.target_area_m2,
            covered_area_m2: c.covered_area_m2,
            unreachable_area_m2: c.unreachable_area_m2,
            owed_area_m2: c.owed_area_m2,
            keep_out_area_m2: c.keep_out_area_m2,
            missed_regions: c
                .missed_regions
                .iter()
                .map(|m| MissedRow {
                    s: m.s,
                    phi_deg: m.phi_deg,
                    cells: m.cells,
                })
                .collect(),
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
