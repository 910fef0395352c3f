//! A planned walk run phase after phase: each new holder stands where the last mover
//! ended.

use skinbot_sim::gait::{phase_timing, GaitError, Phase, PhaseReport, Walk, WalkObserver, Which};
use skinbot_sim::ControllerKind;

use crate::phase::run_phase;

/// What a walk did, phase by phase.
#[derive(Clone, Debug, PartialEq)]
pub struct WalkReport {
    /// Every phase that ended on its foothold, in order.
    pub phases: Vec<PhaseReport>,
    /// The phase that ran and failed (the walk stopped there), up to where it stopped.
    pub failed: Option<Box<PhaseReport>>,
}

impl WalkReport {
    /// How far the robot walked: the inner frame's steps added up, m (the outer frame
    /// follows it).
    pub fn distance(&self) -> f64 {
        self.phases
            .iter()
            .filter(|p| p.phase.mover == Which::Inner)
            .map(|p| p.step_length)
            .fold(0.0, |a, b| a + b)
    }
}

/// Runs the planned phases in order with `kind`: each new holder stands where the last
/// mover ended, each new mover starts at its own foothold; phase i starts at mission time
/// i × the phase's duration. `obs` sees every sample and every phase's end. On a failure,
/// the phases that ran come with it.
pub fn run_walk(
    w: &Walk,
    phases: &[Phase],
    kind: ControllerKind,
    obs: &mut dyn WalkObserver,
) -> Result<WalkReport, (WalkReport, GaitError)> {
    let mut done: Vec<PhaseReport> = Vec::with_capacity(phases.len());
    let timing = match phase_timing(w) {
        Ok(t) => t,
        Err(e) => {
            let report = WalkReport {
                phases: done,
                failed: None,
            };
            return Err((report, e.into()));
        }
    };
    let phase_ns = timing.steps() * timing.period_ns();
    for (i, planned) in phases.iter().enumerate() {
        let mut p = *planned;
        if let Some(last) = done.last() {
            // the last mover is the new holder, where it really ended; the last holder moves
            // from its foothold
            p.holder = w.fuselage.skin_point_of(&last.end);
            p.from = w.fuselage.point(&last.phase.holder);
        }
        let start_ns = phase_ns.saturating_mul(i as u64);
        let r = run_phase(w, i, &p, kind, start_ns, obs);
        obs.phase_end(i, start_ns, r.as_ref());
        match r {
            Ok(r) => match r.failure.clone() {
                None => done.push(r),
                Some(e) => {
                    let report = WalkReport {
                        phases: done,
                        failed: Some(Box::new(r)),
                    };
                    return Err((report, e));
                }
            },
            Err(e) => {
                let report = WalkReport {
                    phases: done,
                    failed: None,
                };
                return Err((report, e));
            }
        }
    }
    Ok(WalkReport {
        phases: done,
        failed: None,
    })
}
