//! A planned mission: the walk's parameters, its path, the phases planned along it, and the
//! inspection whose route the path is (skinbot-run plans a scenario's mission into one and
//! walks it; the log draws it).

use skinbot_core::SkinPoint;

use crate::gait::{phase_timing, Phase, Walk};
use crate::inspection::InspectionPlan;

/// A mission, planned.
#[derive(Clone, Debug)]
pub struct Mission {
    /// Everything the phases share.
    pub walk: Walk,
    /// The path walked (a drawn path as given, an inspection's route).
    pub path: Vec<SkinPoint<f64>>,
    /// The step asked for, m.
    pub step: f64,
    /// The planned phases.
    pub phases: Vec<Phase>,
    /// The inspection whose route the path is, when it is one.
    pub inspection: Option<InspectionPlan>,
}

impl Mission {
    /// A phase's duration, ns: the gait's own timing (its steps × its period; a mission whose
    /// timing the gait refuses is refused when it is read, so 0 is never reached).
    pub fn phase_ns(&self) -> u64 {
        phase_timing(&self.walk).map_or(0, |c| c.steps() * c.period_ns())
    }

    /// Control samples of the whole walk, and so log samples at decimation `every`.
    pub fn log_samples(&self, every: u64) -> u64 {
        let period = 1_000_000_000 / u64::from(self.walk.rate_hz.max(1));
        (self.phase_ns() / period * self.phases.len() as u64).div_ceil(every.max(1))
    }
}
