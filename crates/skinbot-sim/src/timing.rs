//! The timing of a run: duration, control period and RK4 substeps, validated.

use skinbot_core::validate::{check, Limit};
use skinbot_core::{ParamError, Period};

/// Longest run, s (one day).
pub const MAX_DURATION_S: f64 = 86_400.0;

/// Most RK4 substeps per control period.
pub const MAX_SUBSTEPS: u32 = 1000;

/// Most RK4 steps in one run (control steps × substeps): about 15 minutes of one core at
/// the measured ~0.8 µs per closed-loop step. Longer studies are several runs.
pub const MAX_INTEGRATION_STEPS: u64 = 1_000_000_000;

/// Simulation timing, validated: a control period of whole nanoseconds, a duration of a
/// whole number of periods, and 1 to [`MAX_SUBSTEPS`] RK4 steps per period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    duration_s: f64,
    rate_hz: u32,
    period: Period,
    steps: u64,
    substeps: u32,
}

impl SimConfig {
    /// The paper's timing: 20 s at 1 kHz, one RK4 step per period.
    pub fn paper() -> Self {
        Self {
            duration_s: 20.0,
            rate_hz: 1000,
            period: Period::PAPER,
            steps: 20_000,
            substeps: 1,
        }
    }

    /// Validated construction. Errors name `duration`, `rate` or `substeps`.
    pub fn try_new(duration_s: f64, rate_hz: u32, substeps: u32) -> Result<Self, ParamError> {
        let period = Period::from_hz(rate_hz)?;
        check(
            "duration",
            duration_s,
            Limit::Within {
                lo: 0.0,
                hi: MAX_DURATION_S,
                lo_open: true,
                hi_open: false,
            },
        )?;
        let period_s = period.secs::<f64>();
        check("duration", duration_s, Limit::WholePeriods { period_s })?;
        check(
            "substeps",
            f64::from(substeps),
            Limit::Integer {
                lo: 1,
                hi: u64::from(MAX_SUBSTEPS),
            },
        )?;
        let steps = (duration_s * f64::from(rate_hz)).round() as u64;
        let max_s = MAX_INTEGRATION_STEPS as f64 / (f64::from(rate_hz) * f64::from(substeps));
        if steps.saturating_mul(u64::from(substeps)) > MAX_INTEGRATION_STEPS {
            return Err(
                ParamError::new("duration", duration_s, Limit::AtMost(max_s.floor()))
                    .because("at most 1e9 RK4 steps per run: control rate × substeps × duration"),
            );
        }
        Ok(Self {
            duration_s,
            rate_hz,
            period,
            steps,
            substeps,
        })
    }

    /// Duration, s.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Control rate, Hz.
    pub fn control_rate_hz(&self) -> u32 {
        self.rate_hz
    }

    /// The control period.
    pub fn period(&self) -> Period {
        self.period
    }

    /// The control period, ns.
    pub fn period_ns(&self) -> u64 {
        self.period.nanos()
    }

    /// Number of control steps, duration × rate.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// RK4 substeps per control period.
    pub fn substeps(&self) -> u32 {
        self.substeps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timing_is_validated() {
        let t = SimConfig::try_new(20.0, 1000, 1).unwrap();
        assert_eq!(t, SimConfig::paper());
        assert_eq!((t.steps(), t.period_ns()), (20_000, 1_000_000));
        assert_eq!(SimConfig::try_new(20.0, 3, 1).unwrap_err().param, "rate");
        let e = SimConfig::try_new(0.0005, 1000, 1).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("duration = 0.0005: must be a whole number"),
            "{e}"
        );
        assert_eq!(
            SimConfig::try_new(-1.0, 1000, 1).unwrap_err().param,
            "duration"
        );
        assert_eq!(
            SimConfig::try_new(1e6, 1000, 1).unwrap_err().param,
            "duration"
        );
        assert_eq!(
            SimConfig::try_new(1.0, 1000, 0).unwrap_err().param,
            "substeps"
        );
        assert_eq!(
            SimConfig::try_new(1.0, 1000, 1001).unwrap_err().param,
            "substeps"
        );
        assert_eq!(SimConfig::try_new(0.5, 2, 1000).unwrap().steps(), 1);
        // the whole run is bounded: 1e9 RK4 steps
        assert!(SimConfig::try_new(1000.0, 1_000_000, 1).is_ok());
        let e = SimConfig::try_new(86_400.0, 1_000_000, 1000).unwrap_err();
        assert_eq!(e.param, "duration");
        assert!(e.to_string().contains("<= 1"), "{e}");
        assert!(SimConfig::try_new(1001.0, 1_000_000, 1).is_err());
    }
}
