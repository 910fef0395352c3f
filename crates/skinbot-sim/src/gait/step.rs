//! The geometry and timing of a walk's steps as the rule book checks them ([`StepSpec`]), and
//! a drawn path's length ([`check_path`]).

use skinbot_core::validate::{check, check_count, Limit};
use skinbot_core::{ParamError, Period, SkinPoint};

use super::STROKE_MARGIN;

/// The geometry and timing of a walk's steps, validated: the values of a
/// [`Walk`](super::Walk) that no other validated type owns (its frames are
/// [`RobotParams`](skinbot_core::RobotParams)', its rate and substeps
/// [`SimConfig`](crate::timing::SimConfig)'s, and whether a phase of these durations is a
/// whole number of control periods is [`phase_timing`](super::phase_timing)'s to say).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSpec {
    stroke: (f64, f64),
    clearance: f64,
    durations: [f64; 3],
    settle_s: f64,
    tolerance: f64,
}

/// Longest clearance and tolerance (m) and settling time (s) of a step.
const STEP_MAX: f64 = 1e3;

impl StepSpec {
    /// Validated: the stroke 0 < r_min and r_max more than 2 [`STROKE_MARGIN`] beyond it;
    /// each step duration a [`Period`] (a whole number of nanoseconds); the clearance and the
    /// tolerance in (0, 1000) m; `settle_s` in [0, 1000) s. Errors name the scenario's keys:
    /// `stroke[1]`, `step_durations[2]`, `clearance`, `tolerance`, `settle_s`.
    pub fn try_new(
        stroke: (f64, f64),
        clearance: f64,
        durations: [f64; 3],
        settle_s: f64,
        tolerance: f64,
    ) -> Result<Self, ParamError> {
        check("stroke", stroke.0, Limit::POSITIVE).map_err(|e| e.at(0))?;
        let shortest = Limit::Above(nanometres(stroke.0 + 2.0 * STROKE_MARGIN));
        check("stroke", stroke.1, shortest).map_err(|e| {
            e.at(1)
                .because("stroke[0] + 2 cm: a step keeps 1 cm inside each end")
        })?;
        for (i, d) in durations.iter().enumerate() {
            Period::from_secs_f64(*d).map_err(|mut e| {
                e.param = "step_durations";
                e.at(i)
            })?;
        }
        let open = Limit::Within {
            lo: 0.0,
            hi: STEP_MAX,
            lo_open: true,
            hi_open: true,
        };
        check("clearance", clearance, open)?;
        check("tolerance", tolerance, open)?;
        let rest = Limit::Within {
            lo: 0.0,
            hi: STEP_MAX,
            lo_open: false,
            hi_open: true,
        };
        check("settle_s", settle_s, rest)?;
        Ok(Self {
            stroke,
            clearance,
            durations,
            settle_s,
            tolerance,
        })
    }

    /// The slide stroke: the range of r, m.
    pub fn stroke(&self) -> (f64, f64) {
        self.stroke
    }

    /// The clearance height h of a step, m.
    pub fn clearance(&self) -> f64 {
        self.clearance
    }

    /// Durations of the lift, the travel and the lowering, s.
    pub fn durations(&self) -> [f64; 3] {
        self.durations
    }

    /// Time at rest after the lowering, s.
    pub fn settle_s(&self) -> f64 {
        self.settle_s
    }

    /// How close to its foothold the mover must end, m.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }
}

/// `x` m rounded to the nanometre: a bound of `r_min` + 2 cm reads as written (0.1 + 0.02 is
/// 0.12000000000000001 in binary), and nothing finer matters to a stroke. Past 1e299 m, `x`.
fn nanometres(x: f64) -> f64 {
    let nm = x * 1e9;
    if nm.is_finite() {
        nm.round() / 1e9
    } else {
        x
    }
}

/// A drawn path's rule: at least two points (a walk goes from one to the next). The planner
/// refuses a shorter path too; this is the rule for a reader to check before it plans.
pub fn check_path(path: &[SkinPoint<f64>]) -> Result<(), ParamError> {
    check_count("path", path.len(), 2, u32::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::Walk;

    /// The step of `w`, through the rule book.
    fn step_of(w: &Walk) -> Result<StepSpec, ParamError> {
        StepSpec::try_new(w.stroke, w.clearance, w.durations, w.settle_s, w.tolerance)
    }

    #[test]
    fn the_paper_walk_has_a_valid_step() {
        let w = Walk::paper();
        let s = step_of(&w).unwrap();
        assert_eq!(
            (s.stroke(), s.clearance(), s.durations(), s.settle_s()),
            ((0.10, 0.30), 0.02, [1.0, 2.0, 1.0], 1.0)
        );
        assert_eq!(s.tolerance(), 5e-3);
    }

    #[test]
    fn a_bad_step_is_refused_naming_its_key() {
        let refused = |edit: fn(&mut Walk), says: &str| {
            let mut w = Walk::paper();
            edit(&mut w);
            assert_eq!(step_of(&w).unwrap_err().to_string(), says);
        };
        refused(
            |w| w.stroke = (0.0, 0.3),
            "stroke[0] = 0: must be finite and > 0",
        );
        // 2 cm more than r_min, written as 0.12 and not 0.12000000000000001
        refused(
            |w| w.stroke = (0.1, 0.11),
            "stroke[1] = 0.11: must be finite and > 0.12 \
             (stroke[0] + 2 cm: a step keeps 1 cm inside each end)",
        );
        refused(
            |w| w.stroke = (0.1, 0.12),
            "stroke[1] = 0.12: must be finite and > 0.12 \
             (stroke[0] + 2 cm: a step keeps 1 cm inside each end)",
        );
        refused(
            |w| w.durations[1] = 1.5e-9,
            "step_durations[1] = 1.5e-9: must be a whole number of nanoseconds, from 1e-9 to 1000000 s",
        );
        refused(
            |w| w.clearance = 0.0,
            "clearance = 0: must be finite, in (0, 1000)",
        );
        refused(
            |w| w.tolerance = 1e3,
            "tolerance = 1000: must be finite, in (0, 1000)",
        );
        refused(
            |w| w.settle_s = -1.0,
            "settle_s = -1: must be finite, in [0, 1000)",
        );
        refused(
            |w| w.settle_s = f64::NAN,
            "settle_s = NaN: must be finite, in [0, 1000)",
        );
        // at rest for no time at all is a step
        let mut w = Walk::paper();
        w.settle_s = 0.0;
        w.stroke = (0.1, 0.1201);
        assert!(step_of(&w).is_ok());
    }

    #[test]
    fn a_path_has_two_points_at_least() {
        let p = SkinPoint { s: 0.0, phi: 0.0 };
        assert_eq!(
            check_path(&[p]).unwrap_err().to_string(),
            "path = 1 values: must be at least 2 values"
        );
        assert!(check_path(&[p, p]).is_ok());
    }
}
