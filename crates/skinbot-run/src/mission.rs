//! A mission walked: the phases run in order, an inspection's coverage measured from the
//! simulated sensor at every control sample, and the summary made. What `skinbot run` (with
//! or without a log) and a sweep's case do with a mission.

use std::time::Instant;

use skinbot_core::Fuselage;
use skinbot_scenario::Scenario;
/// What an observer sees of a sample (the simulator's, re-exported with the trait).
pub use skinbot_sim::gait::WalkSample;
use skinbot_sim::gait::{GaitError, PhaseReport, WalkObserver, Which};
use skinbot_sim::inspection::{Coverage, Grid, InspectionPlan};
use skinbot_sim::{ControllerKind, Mission};

use crate::walk::run_walk;
use crate::{InspectionSummary, WalkSummary};

/// Sees a mission's walk: every control sample and every phase's end, with the coverage
/// measured so far when the mission is an inspection.
pub trait MissionObserver {
    /// A control sample; returning false stops the walk (`GaitError::Interrupted`).
    fn sample(&mut self, _s: &WalkSample<'_>) -> bool {
        true
    }
    /// Phase `index` ended (or could not start); `coverage` is the inspection's grid and what
    /// the sensor has seen up to here.
    fn phase_end(
        &mut self,
        _index: usize,
        _start_ns: u64,
        _r: Result<&PhaseReport, &GaitError>,
        _coverage: Option<(&Grid, &Coverage)>,
    ) {
    }
}

/// Sees nothing.
impl MissionObserver for () {}

/// The coverage measured between the walk and the caller's observer.
struct Measured<'a> {
    inner: &'a mut dyn MissionObserver,
    coverage: Option<(&'a InspectionPlan, Coverage)>,
    fuselage: Fuselage<f64>,
}

impl WalkObserver for Measured<'_> {
    fn sample(&mut self, s: &WalkSample<'_>) -> bool {
        if let Some((plan, cov)) = self.coverage.as_mut() {
            // the sensor rides on the inner frame's foot: moving, or holding at the origin
            let inner = match s.phase.mover {
                Which::Inner => s.foot,
                Which::Outer => s.frame.origin,
            };
            cov.sample(&plan.grid, &self.fuselage, s.index, inner);
        }
        self.inner.sample(s)
    }

    fn phase_end(&mut self, index: usize, start_ns: u64, r: Result<&PhaseReport, &GaitError>) {
        let cov = self.coverage.as_ref().map(|(p, c)| (&p.grid, c));
        self.inner.phase_end(index, start_ns, r, cov);
    }
}

/// What a walk of a mission gives: its summary, and why it stopped before its end.
pub struct WalkOutcome {
    /// The summary (an inspection's coverage in it).
    pub summary: WalkSummary,
    /// Why the walk stopped early, if it did.
    pub failure: Option<GaitError>,
    /// What the sensor saw (every target cell), when the mission is an inspection.
    pub coverage: Option<Coverage>,
}

/// Walks the mission `m` of `s` with controller `kind`; `obs` sees every sample and phase.
pub fn walk(
    s: &Scenario,
    m: &Mission,
    kind: ControllerKind,
    obs: &mut dyn MissionObserver,
) -> WalkOutcome {
    let started = Instant::now();
    let mut measured = Measured {
        inner: obs,
        coverage: m.inspection.as_ref().map(|p| (p, p.coverage())),
        fuselage: m.walk.fuselage,
    };
    let (report, failure) = match run_walk(&m.walk, &m.phases, kind, &mut measured) {
        Ok(r) => (r, None),
        Err((r, e)) => (r, Some(e)),
    };
    let mut summary = WalkSummary::new(s, m, kind, &report, failure.as_ref());
    let mut coverage = None;
    if let Some((plan, mut cov)) = measured.coverage {
        cov.finish(&plan.grid, &m.walk.fuselage);
        let wall = started.elapsed().as_secs_f64();
        summary.inspection = Some(InspectionSummary::new(plan, &cov, &report, wall));
        coverage = Some(cov);
    }
    WalkOutcome {
        summary,
        failure,
        coverage,
    }
}
