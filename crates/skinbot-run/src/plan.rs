//! A scenario's mission planned: the footholds along its drawn path, or an inspection's
//! route and its footholds, every foothold checked reachable, and the whole walk within the
//! run's limits. Errors name the file and the field, as the file's own checks do (`skinbot
//! check` plans; reading a scenario does not).

use skinbot_core::SkinPoint;
use skinbot_scenario::{MissionSpec, ScenarioError};
use skinbot_sim::gait::{self, GaitError, Phase, Walk};
use skinbot_sim::inspection::{InspectionError, InspectionPlan};
use skinbot_sim::timing::MAX_INTEGRATION_STEPS;
use skinbot_sim::Mission;

/// Plans the mission `m`.
pub fn mission(m: &MissionSpec) -> Result<Mission, ScenarioError> {
    let bad = |field: &str, message: String| ScenarioError::Mission {
        file: m.file.clone(),
        field: field.to_string(),
        message,
    };
    let (path, phases, inspection) = match &m.inspection {
        Some(insp) => {
            let (plan, phases) =
                InspectionPlan::new(&m.walk, insp.clone(), m.step).map_err(|e| match e {
                    InspectionError::Param(p) => ScenarioError::Param {
                        file: m.file.clone(),
                        table: "inspection".into(),
                        error: Box::new(p),
                        written: None,
                    },
                    InspectionError::Gait(g) => bad(
                        "inspection",
                        format!("the planned path cannot be walked: {g}"),
                    ),
                    other => bad("inspection", other.to_string()),
                })?;
            (plan.route.path.clone(), phases, Some(plan))
        }
        None => (m.path.clone(), drawn(&m.walk, &m.path, m.step, &bad)?, None),
    };
    within_limits(&m.walk, phases.len(), &bad)?;
    Ok(Mission {
        walk: m.walk.clone(),
        path,
        step: m.step,
        phases,
        inspection,
    })
}

/// The phases of a drawn path, its errors naming the waypoint.
fn drawn(
    walk: &Walk,
    path: &[SkinPoint<f64>],
    step: f64,
    bad: &dyn Fn(&str, String) -> ScenarioError,
) -> Result<Vec<Phase>, ScenarioError> {
    gait::plan(walk, path, step).map_err(|e| match e {
        GaitError::Reach { waypoint, reason } => bad(&format!("mission.path[{waypoint}]"), reason),
        GaitError::Step { step, max } => bad(
            "mission.step",
            format!("{step}: must be > 0 and at most {max} m (the stroke less 1 cm at each end)"),
        ),
        other => bad("mission.path", other.to_string()),
    })
}

/// At most [`MAX_INTEGRATION_STEPS`] RK4 steps and [`gait::MAX_PHASES`] phases in all.
fn within_limits(
    walk: &Walk,
    phases: usize,
    bad: &dyn Fn(&str, String) -> ScenarioError,
) -> Result<(), ScenarioError> {
    // (the phase's timing was checked when the file was read)
    let steps = gait::phase_timing(walk).map_or(0, |t| t.steps());
    let per_phase = steps * u64::from(walk.substeps);
    let rk4 = (phases as u64).saturating_mul(per_phase);
    if rk4 > MAX_INTEGRATION_STEPS {
        return Err(bad(
            "mission.path",
            format!(
                "{phases} phases of {per_phase} RK4 steps: {rk4} steps, at most {MAX_INTEGRATION_STEPS} per run (shorten the path or the phases)"
            ),
        ));
    }
    if phases > gait::MAX_PHASES {
        return Err(bad(
            "mission.path",
            format!("{phases} phases planned: at most {}", gait::MAX_PHASES),
        ));
    }
    Ok(())
}
